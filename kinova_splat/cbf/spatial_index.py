"""A voxel-grid index over Gaussian means for the environment barrier's hot path.

The index keeps the Gaussians sorted by voxel (a dense grid over their bounding box, CSR
``cell_start``) and answers, in compiled loops (numba), the two queries the composite AV@R
barrier needs for a set of robot spheres (centres ``p_s``, radii ``r_s``), where each Gaussian
carries ``c_i = c_ε σ_i`` and the clearance is ``ρ_si = ‖μ_i − p_s‖ − c_i − r_s``:

1. :meth:`GaussianGridIndex.nearest`: the exact ``min_i ρ_si`` per sphere, by rings of
   voxels around the sphere, stopped as soon as no unvisited voxel can beat the current
   best or the threshold (global running minimum + Δ, or a fixed activation distance);
2. :meth:`GaussianGridIndex.accumulate`: for each sphere with a reference ``m_s``, the sums
   ``Σ exp(−β(ρ_si − m_s))`` and ``Σ exp(−β(ρ_si − m_s)) n_si`` (``n`` the unit vector from
   ``μ_i`` to ``p_s``) over the Gaussians with ``ρ_si ≤ m_s + Δ``.  Only voxels whose box is
   within ``m_s + Δ + c_max + r_s`` of the sphere are visited.

Appending Gaussians does not rebuild the main grid: new Gaussians go to a small buffer grid
(rebuilt on append, O(B log B)); the buffer is merged into the main grid (one full rebuild)
only when it exceeds ``merge_fraction`` of the main grid, so the amortised cost per appended
Gaussian is O(log N) and a control step never triggers a rebuild.
"""

from __future__ import annotations

import numba as nb
import numpy as np
from scipy.ndimage import distance_transform_cdt

from kinova_splat._validate import as_array
from kinova_splat.errors import ShapeError

_INF = np.inf


@nb.njit(cache=True, inline="always")
def _voxel_of(lo, cell, px, py, pz):
    """Voxel indices (may lie outside the grid) of the point p."""
    ix = int(np.floor((px - lo[0]) / cell))
    iy = int(np.floor((py - lo[1]) / cell))
    iz = int(np.floor((pz - lo[2]) / cell))
    return ix, iy, iz


@nb.njit(cache=True, fastmath=False)
def _nearest_kernel(
    lo,
    cell,
    dims,
    start,
    means,
    cs,
    cmax,
    empty_rings,
    centers,
    radii,
    best,
    order,
    U,
    delta,
    dact,
    per_sphere,
):
    nx, ny, nz = dims[0], dims[1], dims[2]
    for oi in range(order.shape[0]):
        s = order[oi]
        px, py, pz = centers[s, 0], centers[s, 1], centers[s, 2]
        r = radii[s]
        bs = best[s]
        ix, iy, iz = _voxel_of(lo, cell, px, py, pz)
        # Chebyshev distance from the sphere's voxel to the grid: rings below it are empty
        k0 = max(0, -ix, ix - nx + 1, -iy, iy - ny + 1, -iz, iz - nz + 1)
        kmax = max(ix, nx - 1 - ix, iy, ny - 1 - iy, iz, nz - 1 - iz)
        if k0 == 0:  # inside the grid: rings closer than the nearest occupied voxel are empty
            k0 = empty_rings[(ix * ny + iy) * nz + iz]
        k = k0
        while k <= kmax:
            limit = dact if per_sphere else U + delta
            if bs < limit:
                limit = bs
            if (k - 1) * cell - cmax - r > limit:
                break
            for dz in range(-k, k + 1):
                cz = iz + dz
                if cz < 0 or cz >= nz:
                    continue
                for dy in range(-k, k + 1):
                    cy = iy + dy
                    if cy < 0 or cy >= ny:
                        continue
                    face = (dz == -k) or (dz == k) or (dy == -k) or (dy == k)
                    step = 1 if face else 2 * k
                    if step == 0:
                        step = 1
                    dx = -k
                    while dx <= k:
                        cx = ix + dx
                        if 0 <= cx < nx:
                            c = (cx * ny + cy) * nz + cz
                            for j in range(start[c], start[c + 1]):
                                ex = means[j, 0] - px
                                ey = means[j, 1] - py
                                ez = means[j, 2] - pz
                                rho = np.sqrt(ex * ex + ey * ey + ez * ez) - cs[j] - r
                                if rho < bs:
                                    bs = rho
                        dx += step
            k += 1
        best[s] = bs
        if not per_sphere and bs < U:
            U = bs
    return U


@nb.njit(cache=True, fastmath=False, inline="always")
def _box_sums(
    lo, cell, dims, start, means, cs, empty_rings, px, py, pz, r, m, thr, R, beta, bmin, barg
):
    """The voxel-box traversal shared by :func:`_accumulate_kernel` and
    :func:`_composite_kernel`, for one sphere (centre p, radius r).

    Visits the voxels whose box is within ``R`` of p (skipping runs of empty voxels along
    z with ``empty_rings``) and sums, over their Gaussians with ``ρ = ‖p − μ‖ − c − r ≤
    thr``, ``e = exp(−β(ρ − m))`` and ``e (p − μ)/‖p − μ‖``.  Returns ``(Σ e, Σ e n
    (3 values), count, min(bmin, ρ), its sorted index (else barg))``."""
    nx, ny, nz = dims[0], dims[1], dims[2]
    x0 = max(0, int(np.floor((px - R - lo[0]) / cell)))
    x1 = min(nx - 1, int(np.floor((px + R - lo[0]) / cell)))
    y0 = max(0, int(np.floor((py - R - lo[1]) / cell)))
    y1 = min(ny - 1, int(np.floor((py + R - lo[1]) / cell)))
    z0 = max(0, int(np.floor((pz - R - lo[2]) / cell)))
    z1 = min(nz - 1, int(np.floor((pz + R - lo[2]) / cell)))
    ssum = 0.0
    gx = 0.0
    gy = 0.0
    gz = 0.0
    cnt = 0
    R2 = R * R
    for cx in range(x0, x1 + 1):
        bx0 = lo[0] + cx * cell
        qx = 0.0 if bx0 <= px <= bx0 + cell else min(abs(px - bx0), abs(px - bx0 - cell))
        for cy in range(y0, y1 + 1):
            by0 = lo[1] + cy * cell
            qy = 0.0 if by0 <= py <= by0 + cell else min(abs(py - by0), abs(py - by0 - cell))
            dxy = qx * qx + qy * qy
            if dxy > R2:
                continue
            base = (cx * ny + cy) * nz
            cz = z0
            while cz <= z1:
                c = base + cz
                e = empty_rings[c]
                if e > 0:  # every voxel within Chebyshev distance e − 1 is empty: skip them
                    cz += e
                    continue
                cz += 1
                bz0 = lo[2] + (cz - 1) * cell
                qz = 0.0 if bz0 <= pz <= bz0 + cell else min(abs(pz - bz0), abs(pz - bz0 - cell))
                if dxy + qz * qz > R2:
                    continue
                for j in range(start[c], start[c + 1]):
                    ex = px - means[j, 0]
                    ey = py - means[j, 1]
                    ez = pz - means[j, 2]
                    d = np.sqrt(ex * ex + ey * ey + ez * ez)
                    rho = d - cs[j] - r
                    if rho <= thr:
                        if rho < bmin:
                            bmin = rho
                            barg = j
                        e = np.exp(-beta * (rho - m))
                        ssum += e
                        cnt += 1
                        if d > 1e-12:
                            w = e / d
                            gx += w * ex
                            gy += w * ey
                            gz += w * ez
    return ssum, gx, gy, gz, cnt, bmin, barg


@nb.njit(cache=True, fastmath=False)
def _accumulate_kernel(
    lo,
    cell,
    dims,
    start,
    means,
    cs,
    cmax,
    empty_rings,
    centers,
    radii,
    mref,
    delta,
    beta,
    S,
    G,
    count,
):
    for s in range(centers.shape[0]):
        m = mref[s]
        if not np.isfinite(m):
            continue
        px, py, pz = centers[s, 0], centers[s, 1], centers[s, 2]
        r = radii[s]
        thr = m + delta
        R = thr + cmax + r
        if R < 0.0:
            continue
        ssum, gx, gy, gz, cnt, _, _ = _box_sums(
            lo, cell, dims, start, means, cs, empty_rings, px, py, pz, r, m, thr, R, beta, _INF, -1
        )
        S[s] += ssum
        G[s, 0] += gx
        G[s, 1] += gy
        G[s, 2] += gz
        count[s] += cnt


@nb.njit(cache=True, fastmath=False)
def _composite_kernel(
    lo,
    cell,
    dims,
    start,
    means,
    cs,
    cmax,
    empty_rings,
    centers,
    radii,
    U,
    delta,
    beta,
    S,
    G,
    count,
    smin,
    sarg,
):
    """One pass for the composite barrier with a known upper bound ``U ≥ min ρ``.

    Sums ``exp(−β(ρ − U))`` and its ``n``-weighted version over pairs with ``ρ ≤ U + Δ`` and
    records each sphere's exact minimum (``smin``, ``sarg``) when it is ``≤ U + Δ``.
    """
    nx, ny, nz = dims[0], dims[1], dims[2]
    thr = U + delta
    for s in range(centers.shape[0]):
        px, py, pz = centers[s, 0], centers[s, 1], centers[s, 2]
        r = radii[s]
        R = thr + cmax + r
        if R < 0.0:
            continue
        ix, iy, iz = _voxel_of(lo, cell, px, py, pz)
        if 0 <= ix < nx and 0 <= iy < ny and 0 <= iz < nz:
            k = empty_rings[(ix * ny + iy) * nz + iz]
            if (k - 1) * cell > R:  # nothing within R of this sphere
                continue
        ssum, gx, gy, gz, cnt, bmin, barg = _box_sums(
            lo, cell, dims, start, means, cs, empty_rings, px, py, pz, r, U, thr, R, beta,
            smin[s], sarg[s],
        )  # fmt: skip
        S[s] += ssum
        G[s, 0] += gx
        G[s, 1] += gy
        G[s, 2] += gz
        count[s] += cnt
        smin[s] = bmin
        sarg[s] = barg


@nb.njit(cache=True)
def _pair_rho(means, cs, j, p, r):
    ex = p[0] - means[j, 0]
    ey = p[1] - means[j, 1]
    ez = p[2] - means[j, 2]
    return np.sqrt(ex * ex + ey * ey + ez * ez) - cs[j] - r


MAX_VOXELS = 8e6  # the largest dense grid an index builds


def grid_cell(lo: np.ndarray, hi: np.ndarray, cell: float) -> float:
    """The finest ``cell · 1.5^k`` (k = 0, 1, …) whose grid over the box ``[lo, hi]`` has at
    most :data:`MAX_VOXELS` voxels: a spread-out map coarsens its grid instead of allocating
    gigabytes.  A box or cell that is not finite (or a cell ≤ 0) is a :class:`ShapeError`;
    for any other the loop ends within 200 coarsenings (1.5²⁰⁰ ≈ 1e35)."""
    if not (np.isfinite(lo).all() and np.isfinite(hi).all() and np.isfinite(cell) and cell > 0):
        from kinova_splat.errors import ShapeError

        raise ShapeError(f"grid_cell: need a finite box and cell > 0, got {lo}, {hi}, {cell}")
    for _ in range(200):
        if np.prod(np.floor((hi - lo) / cell) + 1) <= MAX_VOXELS:
            return cell
        cell *= 1.5
    raise AssertionError("unreachable: a finite box fits 200 coarsenings")  # pragma: no cover


class _Grid:
    """One dense voxel grid (CSR over voxels) of a fixed set of Gaussians."""

    def __init__(self, means: np.ndarray, cs: np.ndarray, cell: float):
        n = means.shape[0]
        self.n = n
        if n == 0:
            self.lo = np.zeros(3)
            self.dims = np.ones(3, dtype=np.int64)
            self.start = np.zeros(2, dtype=np.int64)
            self.means = np.zeros((0, 3))
            self.cs = np.zeros(0)
            self.ids = np.zeros(0, dtype=np.int64)
            self.cell = cell
            self.cmax = 0.0
            self.empty_rings = np.zeros(1, dtype=np.int64)
            return
        lo = means.min(axis=0) - 1e-6
        hi = means.max(axis=0) + 1e-6
        cell = grid_cell(lo, hi, cell)
        dims = (np.floor((hi - lo) / cell) + 1).astype(np.int64)
        ijk = np.floor((means - lo) / cell).astype(np.int64)
        np.clip(ijk, 0, dims - 1, out=ijk)
        lin = (ijk[:, 0] * dims[1] + ijk[:, 1]) * dims[2] + ijk[:, 2]
        order = np.argsort(lin, kind="stable")
        counts = np.bincount(lin, minlength=int(np.prod(dims)))
        self.start = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
        self.means = np.ascontiguousarray(means[order])
        self.cs = np.ascontiguousarray(cs[order])
        self.ids = order.astype(np.int64)
        self.lo, self.dims, self.cell = lo, dims, float(cell)
        self.cmax = float(cs.max())
        # Chebyshev (chessboard) distance, in voxels, from each voxel to the nearest occupied one
        empty = (counts == 0).reshape(tuple(dims))
        self.empty_rings = (
            distance_transform_cdt(empty, metric="chessboard").astype(np.int64).ravel()
        )

    def args(self):
        return (
            self.lo,
            self.cell,
            self.dims,
            self.start,
            self.means,
            self.cs,
            self.cmax,
            self.empty_rings,
        )


class GaussianGridIndex:
    """Main grid + append buffer over Gaussian means ``[N, 3]`` with per-Gaussian ``c_i``.

    >>> import numpy as np
    >>> pts = np.random.default_rng(0).uniform(0, 1, (1000, 3))
    >>> idx = GaussianGridIndex(pts, np.full(1000, 0.01))
    >>> idx.append(np.array([[0.5, 0.5, 2.0]]), np.array([0.01]))
    >>> len(idx), idx.n_buffer, idx.full_rebuilds
    (1001, 1, 1)
    """

    def __init__(
        self, means, cs, cell: float = 0.04, merge_fraction: float = 0.1, min_merge: int = 4096
    ):
        means = as_array("means", means, (None, 3))
        cs = as_array("cs", cs, (means.shape[0],))
        if cell <= 0:
            raise ShapeError("cell must be positive")
        self.cell = float(cell)
        self.merge_fraction = float(merge_fraction)
        self.min_merge = int(min_merge)
        self.full_rebuilds = 0
        self.buffer_rebuilds = 0
        self._hint: tuple[int, int, int] | None = (
            None  # (grid, sphere, sorted index) of the last minimising pair
        )
        self._all_means = means.copy()
        self._all_cs = cs.copy()
        self._rebuild_main()

    def __len__(self) -> int:
        return self._all_means.shape[0]

    @property
    def n_main(self) -> int:
        return self._main.n

    @property
    def n_buffer(self) -> int:
        return self._buf.n

    @property
    def cmax(self) -> float:
        return max(self._main.cmax, self._buf.cmax)

    def _rebuild_main(self) -> None:
        self._main = _Grid(self._all_means, self._all_cs, self.cell)
        self._buf = _Grid(np.zeros((0, 3)), np.zeros(0), self.cell)
        self.full_rebuilds += 1

    def append(self, means, cs) -> None:
        """Add Gaussians; the main grid is rebuilt only when the buffer outgrows it."""
        means = as_array("means", means, (None, 3))
        cs = as_array("cs", cs, (means.shape[0],))
        if means.shape[0] == 0:
            return
        self._all_means = np.concatenate([self._all_means, means])
        self._all_cs = np.concatenate([self._all_cs, cs])
        self._hint = None
        nb_ = self._buf.n + means.shape[0]
        if nb_ > max(self.min_merge, self.merge_fraction * self._main.n):
            self._rebuild_main()
        else:
            start = self._main.n
            self._buf = _Grid(self._all_means[start:], self._all_cs[start:], self.cell)
            self._buf.ids = self._buf.ids + start
            self.buffer_rebuilds += 1

    def grids(self):
        return [g for g in (self._main, self._buf) if g.n > 0]

    def nearest(
        self, centers, radii, delta: float, dact: float = _INF, per_sphere: bool = False, order=None
    ) -> np.ndarray:
        """Per-sphere ``min_i ρ_si`` [S] (``+inf`` where pruned: larger than the threshold).

        Composite mode (``per_sphere=False``): spheres whose minimum exceeds the running
        global minimum + ``delta`` may be reported as ``+inf`` (they contribute nothing).
        Per-sphere mode: minima above ``dact`` may be reported as ``+inf``.
        """
        S = centers.shape[0]
        best = np.full(S, _INF)
        order = np.arange(S, dtype=np.int64) if order is None else np.asarray(order, dtype=np.int64)
        U = _INF
        for g in self.grids():
            U = _nearest_kernel(*g.args(), centers, radii, best, order, U, delta, dact, per_sphere)
        if per_sphere:
            best[best > dact] = _INF
        else:
            best[best > U + delta] = _INF
        return best

    def composite(self, centers, radii, delta: float, beta: float):
        """Composite soft-min pieces in one pass (warm-started by the last minimising pair).

        Returns ``(U, S [S], G [S, 3], count [S], smin [S])`` with ``S_s = Σ exp(−β(ρ − U))`` and
        ``G_s = Σ exp(−β(ρ − U)) n`` over the pairs with ``ρ ≤ U + Δ``, where ``U ≥ min ρ``
        is the clearance of the pair that was closest at the previous call (re-found exactly
        by :meth:`nearest` on the first call or after a map change), and ``smin`` the exact
        per-sphere minima (``+inf`` where above ``U + Δ``).
        """
        grids = self.grids()
        U = np.inf
        hint = self._hint
        if hint is not None and hint[1] < centers.shape[0]:
            gi, s, j = hint
            U = _pair_rho(grids[gi].means, grids[gi].cs, j, centers[s], radii[s])
        if not np.isfinite(U):
            U = float(np.min(self.nearest(centers, radii, delta)))
        out = self._composite_pass(grids, centers, radii, U, delta, beta)
        m = float(out[3].min(initial=np.inf))
        if m < U - delta:
            # the hinted pair was far from the closest one (the robot jumped, e.g. a new
            # trial): terms exp(β(U − ρ)) would overflow and the window U + Δ would hold far
            # more pairs than needed; the exact minimum of this pass is the new reference
            out = self._composite_pass(grids, centers, radii, m, delta, beta)
            U = m
        return (U, *out)

    def _composite_pass(self, grids, centers, radii, U, delta, beta):
        n = centers.shape[0]
        Ssum, G = np.zeros(n), np.zeros((n, 3))
        cnt = np.zeros(n, dtype=np.int64)
        smin = np.full(n, np.inf)
        best_val, best = np.inf, None
        for gi, g in enumerate(grids):
            sarg = np.full(n, -1, dtype=np.int64)
            before = smin.copy()
            _composite_kernel(*g.args(), centers, radii, U, delta, beta, Ssum, G, cnt, smin, sarg)
            improved = smin < before
            if improved.any():
                s = int(np.argmin(np.where(improved, smin, np.inf)))
                if smin[s] < best_val:
                    best_val, best = smin[s], (gi, s, int(sarg[s]))
        if best is not None:
            self._hint = best
        return Ssum, G, cnt, smin

    def accumulate(self, centers, radii, mref, delta: float, beta: float):
        """``(S [S], G [S, 3], count [S])``: sums over Gaussians with ρ ≤ mref + delta."""
        n = centers.shape[0]
        Ssum, G, cnt = np.zeros(n), np.zeros((n, 3)), np.zeros(n, dtype=np.int64)
        for g in self.grids():
            _accumulate_kernel(*g.args(), centers, radii, mref, delta, beta, Ssum, G, cnt)
        return Ssum, G, cnt
