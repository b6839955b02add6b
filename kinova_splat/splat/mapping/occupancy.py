"""Observed space and the map frontier, from posed depth images.

The unknown-space barrier needs to know which space the camera has observed to be free,
and the adaptive perception slack (paper §III-C) a frontier cue ``d_k``: by default the free
run ahead of the motion to the first voxel not known free (:meth:`free_at`), with the
paper's ``frontier_mode = "path"`` the distance from the predicted path to the
*frontier*, the boundary between space seen to be free and space never observed
(:meth:`distance_to_frontier`).  :class:`OccupancyGrid` keeps that knowledge
as a voxel grid over a workspace box, updated from every integrated RGB-D frame:

* **free** evidence is projective, tested per pixel ray (:func:`_clear_by_rays`): a voxel
  gets ``log_odds += l_free`` (``l_free < 0``) when its bounding ball (radius
  ``½√3·voxel``) lies in front of the camera, inside the image, and every pixel whose
  footprint meets the ball measured a surface beyond the ball's far side within that
  footprint (pixels without a return count as depth 0, so a voxel beside a hole or the
  image border is not cleared).  Free space is therefore never claimed where a ray did
  not reach, and a ray bundle that diverges with distance leaves no unknown holes in
  observed space (ray casting per pixel did: at 2 cm voxels a 40×30 ray set left 1–2 % of
  the voxels inside observed free space unknown).  The test it replaced compared the
  ball's deepest point with the minimum depth over a square window rounded up to a few
  sizes; for a voxel just above the floor that window reached nearer floor pixels the
  ball does not meet, leaving holes in the lowest layer seen by a ground robot;
* **occupied** evidence: the voxel holding the surface point of each valid depth pixel
  (every ``stride``-th) gets ``log_odds += l_occ``;
* a voxel is **unknown** while no ray touched it, **occupied** when its log-odds is
  positive and **free** when negative; log-odds are clamped to ``±clamp``;
* **frontier** voxels are free voxels with at least one unknown face neighbour (voxels
  outside the box count as unknown);
* :meth:`distance_to_frontier` is the Euclidean distance from query points to the
  nearest frontier voxel centre (a k-d tree over the frontier, rebuilt lazily after
  each update); with no frontier it is ``inf``.

Pixels without a depth return (0) mark nothing.

>>> import numpy as np
>>> grid = OccupancyGrid(lower=(-0.5, -0.5, 0.0), upper=(0.5, 0.5, 1.0), voxel=0.05)
>>> grid.state_counts()["unknown"] == grid.shape[0] * grid.shape[1] * grid.shape[2]
True
"""

from __future__ import annotations

from typing import Any

import numba as nb
import numpy as np
from scipy.spatial import cKDTree

from kinova_splat._validate import as_array
from kinova_splat.camera import RGBDFrame
from kinova_splat.errors import KinovaSplatError

UNKNOWN, FREE, OCCUPIED = 0, 1, 2


class OccupancyGrid:
    """Log-odds voxel grid of observed free and occupied space (see the module docstring)."""

    def __init__(
        self,
        lower=(-0.3, -0.8, 0.0),
        upper=(1.2, 0.8, 1.3),
        voxel: float = 0.03,
        l_free: float = -0.4,
        l_occ: float = 0.85,
        clamp: float = 5.0,
        stride: int = 2,
    ):
        self.lower = as_array("lower", lower, (3,))
        self.upper = as_array("upper", upper, (3,))
        if np.any(self.upper <= self.lower) or voxel <= 0:
            raise KinovaSplatError("OccupancyGrid: need upper > lower and voxel > 0")
        self.voxel = float(voxel)
        self.shape = tuple(int(np.ceil(v)) for v in (self.upper - self.lower) / self.voxel)
        self.log_odds = np.zeros(self.shape, dtype=np.float32)
        self.touched = np.zeros(self.shape, dtype=bool)
        self.l_free, self.l_occ, self.clamp, self.stride = (
            float(l_free),
            float(l_occ),
            float(clamp),
            int(stride),
        )
        self._tree: Any = None  # cKDTree, False (computed, empty) or None (stale)
        self.revision = 0  # bumped by every change (a frame, marked known-free space)
        self._frontier: np.ndarray = np.zeros((0, 3))

    # ------------------------------------------------------------------ indexing
    def index_of(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Voxel indices [N, 3] of points [N, 3] and a mask of those inside the box."""
        idx = np.floor((np.asarray(points) - self.lower) / self.voxel).astype(np.int64)
        inside = np.all((idx >= 0) & (idx < np.array(self.shape)), axis=1)
        return idx, inside

    def centers(self, idx: np.ndarray) -> np.ndarray:
        return self.lower + (np.asarray(idx) + 0.5) * self.voxel

    def state(self) -> np.ndarray:
        """int8 grid of UNKNOWN (0), FREE (1), OCCUPIED (2)."""
        s = np.zeros(self.shape, dtype=np.int8)
        s[self.touched & (self.log_odds < 0)] = FREE
        s[self.touched & (self.log_odds > 0)] = OCCUPIED
        return s

    def state_counts(self) -> dict[str, int]:
        s = self.state()
        return {
            "unknown": int((s == UNKNOWN).sum()),
            "free": int((s == FREE).sum()),
            "occupied": int((s == OCCUPIED).sum()),
        }

    def free_volume(self) -> float:
        """The known-free volume [m³] (FREE voxels times the voxel's volume)."""
        return float(self.state_counts()["free"] * self.voxel**3)

    def copy_state(self) -> dict:
        """A deep copy of everything a frame or a marking changes (evidence, caches,
        revision), for :meth:`load_state`."""
        import copy

        return copy.deepcopy(self.__dict__)

    def load_state(self, state: dict, revision: int) -> None:
        """Put this grid (in place: its users keep their reference) in the state
        ``state`` of :meth:`copy_state`, with ``revision`` as its revision: pass one no
        user of either grid has seen, so no cached index of another state survives."""
        import copy

        self.__dict__.update(copy.deepcopy(state))
        self.revision = int(revision)

    def entropy(self) -> float:
        """Σ over voxels of the binary entropy [nats] of the occupancy probability
        ``σ(log_odds)`` (an unknown voxel holds ln 2); what a frame lowers it by is the
        information it gave about occupancy."""
        p = 1.0 / (1.0 + np.exp(-self.log_odds[self.touched].astype(np.float64)))
        p = np.clip(p, 1e-12, 1.0 - 1e-12)
        seen = -(p * np.log(p) + (1.0 - p) * np.log1p(-p))
        return float(seen.sum() + (self.touched.size - int(self.touched.sum())) * np.log(2.0))

    def state_at(self, points: np.ndarray) -> np.ndarray:
        """State of the voxels holding ``points`` [N, 3] (UNKNOWN outside the box)."""
        idx, inside = self.index_of(as_array("points", points, (None, 3)))
        out = np.zeros(len(idx), dtype=np.int8)
        s = self.state()
        out[inside] = s[tuple(idx[inside].T)]
        return out

    # ------------------------------------------------------------------ updates
    def integrate(self, frame: RGBDFrame) -> None:
        """Update the grid from one posed depth image (see the module docstring)."""
        cam = frame.camera
        depth = np.asarray(frame.depth, dtype=np.float64)
        sub = np.zeros_like(depth)
        sub[:: self.stride, :: self.stride] = depth[:: self.stride, :: self.stride]
        ends = cam.backproject(sub)
        if len(ends) == 0:
            return
        oidx, o_in = self.index_of(ends)
        occ = np.unique(np.ravel_multi_index(tuple(oidx[o_in].T), self.shape))
        # a voxel holding a surface point of this frame is not also cleared by it
        free = np.setdiff1d(self._free_evidence(cam, depth), occ)
        flat = self.log_odds.reshape(-1)
        touched = self.touched.reshape(-1)
        for lin, delta in ((free, self.l_free), (occ, self.l_occ)):
            flat[lin] = np.clip(flat[lin] + delta, -self.clamp, self.clamp)
            touched[lin] = True
        self._tree = None
        self.revision += 1

    def _free_evidence(self, cam, depth: np.ndarray) -> np.ndarray:
        """Flat indices of the voxels that lie wholly in front of the measured surface
        along every pixel ray that meets them (:func:`_clear_by_rays`)."""
        d = np.where(np.isfinite(depth) & (depth > 0), depth, 0.0)
        valid = cam.backproject(d)
        if len(valid) == 0:
            return np.zeros(0, dtype=np.int64)
        pts = np.vstack([valid, cam.position[None]])
        i0 = np.maximum(np.floor((pts.min(0) - self.lower) / self.voxel).astype(np.int64), 0)
        i1 = np.minimum(
            np.floor((pts.max(0) - self.lower) / self.voxel).astype(np.int64),
            np.array(self.shape) - 1,
        )
        if np.any(i1 < i0):
            return np.zeros(0, dtype=np.int64)
        axes = [np.arange(a, b + 1) for a, b in zip(i0, i1)]
        ijk = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 3)
        R, t = cam.T_world_cam[:3, :3], cam.T_world_cam[:3, 3]
        pc = (self.centers(ijk) - t) @ R  # camera frame
        r = 0.5 * np.sqrt(3.0) * self.voxel
        front = pc[:, 2] > r + 1e-9
        ijk, pc = ijk[front], np.ascontiguousarray(pc[front])
        K = cam.K
        free = _clear_by_rays(
            pc, r, float(K[0, 0]), float(K[1, 1]), float(K[0, 2]), float(K[1, 2]), d
        )
        return np.ravel_multi_index(tuple(ijk[free].T), self.shape)

    # ------------------------------------------------------------------ frontier
    def frontier(self) -> np.ndarray:
        """Centres [F, 3] of the frontier voxels (free with an unknown face neighbour)."""
        if self._tree is None:
            s = self.state()
            unknown = np.pad(s == UNKNOWN, 1, constant_values=True)
            near_unknown = np.zeros(self.shape, dtype=bool)
            core = (slice(1, -1),) * 3
            for axis in range(3):
                for shift in (-1, 1):
                    near_unknown |= np.roll(unknown, shift, axis=axis)[core]
            idx = np.argwhere((s == FREE) & near_unknown)
            self._frontier = self.centers(idx)
            self._tree = cKDTree(self._frontier) if len(idx) else None
            if self._tree is None:
                self._tree = False  # computed, empty
        return self._frontier

    def distance_to_frontier(self, points: np.ndarray) -> np.ndarray:
        """Distance [N] in m from each point [N, 3] to the nearest frontier voxel centre."""
        p = as_array("points", points, (None, 3))
        self.frontier()
        if self._tree is False:
            return np.full(len(p), np.inf)
        d, _ = self._tree.query(p)
        return d

    def free_at(self, points: np.ndarray) -> np.ndarray:
        """Bool [N]: the voxel holding each point is known free (False outside the box)."""
        idx, inside = self.index_of(as_array("points", points, (None, 3)))
        out = np.zeros(len(idx), dtype=bool)
        ii = tuple(idx[inside].T)
        out[inside] = self.touched[ii] & (self.log_odds[ii] < 0)
        return out

    # ------------------------------------------------------------------ known free space
    # Space known to be free without observation (the robot's own start volume, volumes a
    # scene declares).  Marked voxels get the most-free log-odds ``−clamp`` and count as
    # touched, so :meth:`state` reports them FREE and :meth:`frontier` treats them as
    # observed free; there is no separate mask.  Later frames update them like any voxel:
    # occupied evidence still wins (with the defaults, 6 occupied hits, −5 + 6·0.85 > 0).
    def _mark_free(self, lo: np.ndarray, hi: np.ndarray, inside_fn) -> int:
        """Mark FREE the voxels of the index box spanned by world points ``lo``..``hi`` for
        which ``inside_fn(centres [n, 3]) -> bool [n]``; returns how many were marked."""
        i0 = np.maximum(np.floor((lo - self.lower) / self.voxel).astype(np.int64), 0)
        i1 = np.minimum(
            np.floor((hi - self.lower) / self.voxel).astype(np.int64), np.array(self.shape) - 1
        )
        if np.any(i1 < i0):
            return 0
        axes = [np.arange(a, b + 1) for a, b in zip(i0, i1)]
        idx = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
        idx = idx[inside_fn(self.centers(idx))]
        if len(idx) == 0:
            return 0
        sel = tuple(idx.T)
        # the revision (which makes the rows rebuild their cell indices) moves only when a
        # voxel changes: a body re-marking space it already made free costs nothing later
        if not (self.touched[sel].all() and np.all(self.log_odds[sel] == -self.clamp)):
            self.log_odds[sel] = -self.clamp
            self.touched[sel] = True
            self._tree = None
            self.revision += 1
        return int(len(idx))

    def mark_free_spheres(self, centers, radii, cover: str = "inside") -> int:
        """Mark as known FREE the voxels covered by spheres ``centers`` [S, 3], ``radii`` [S].

        ``cover="inside"`` (default): voxels whose whole cube lies inside a sphere (its
        farthest corner within the radius: ``‖|c − p| + v/2‖ ≤ r``), so only space the
        spheres really occupy is marked; use it for the robot's collision spheres at its start
        configuration (the start is collision-free for that sphere model, so nothing else is
        inside them).  ``cover="center"``: voxels whose centre lies within ``r`` (marks parts
        of voxels outside the spheres: an obstacle may sit up to ``½√3·v`` from them).
        Returns the number of voxels marked (already-free ones included).
        """
        P = as_array("centers", centers, (None, 3))
        r = as_array("radii", radii, (P.shape[0],))
        if cover not in ("inside", "center"):
            raise KinovaSplatError(f"cover: 'inside' or 'center', got {cover!r}")
        half = 0.5 * self.voxel if cover == "inside" else 0.0
        keep = r > 0
        P, r = P[keep], r[keep]
        if len(P) == 0:
            return 0
        # every sphere's index box at once (offsets over the largest box, masked per
        # sphere): the self-filter calls this at every control step
        shape = np.array(self.shape)
        i0 = np.maximum(np.floor((P - r[:, None] - self.lower) / self.voxel).astype(np.int64), 0)
        i1 = np.minimum(
            np.floor((P + r[:, None] - self.lower) / self.voxel).astype(np.int64), shape - 1
        )
        k = int(np.max(i1 - i0, initial=-1)) + 1
        if k <= 0:
            return 0
        off = np.stack(np.meshgrid(*[np.arange(k)] * 3, indexing="ij"), -1).reshape(-1, 3)
        idx = i0[:, None, :] + off[None]  # [S, k³, 3]
        ok = np.all(idx <= i1[:, None, :], axis=2)
        far = np.abs(self.centers(idx) - P[:, None, :]) + half
        ok &= np.einsum("sij,sij->si", far, far) <= (r * r)[:, None]
        n = int(ok.sum())
        if n == 0:
            return 0
        sel = tuple(idx[ok].T)
        if not (self.touched[sel].all() and np.all(self.log_odds[sel] == -self.clamp)):
            self.log_odds[sel] = -self.clamp
            self.touched[sel] = True
            self._tree = None
            self.revision += 1
        return n

    def mark_free_cylinder(self, center_xy, radius: float, z_lo: float, z_hi: float) -> int:
        """Mark as known FREE the voxels whose centre lies in the vertical cylinder of
        ``radius`` [m] about ``center_xy`` [2], between heights ``z_lo`` and ``z_hi`` [m]
        (a ground robot's turning disk over its height band; a voxel marked by its centre
        reaches ``½√3·voxel`` beyond the cylinder, so the caller needs that much clearance
        beyond it).  Returns the number of voxels marked."""
        c = as_array("center_xy", center_xy, (2,))
        r = float(radius)
        if not (np.isfinite(r) and np.isfinite(z_lo) and np.isfinite(z_hi)):
            raise KinovaSplatError("mark_free_cylinder: radius and heights must be finite")
        if r <= 0 or z_hi <= z_lo:
            return 0
        lo = np.array([c[0] - r, c[1] - r, z_lo])
        hi = np.array([c[0] + r, c[1] + r, z_hi])

        def inside(p):
            d2 = (p[:, 0] - c[0]) ** 2 + (p[:, 1] - c[1]) ** 2
            return (d2 <= r * r) & (p[:, 2] >= z_lo) & (p[:, 2] <= z_hi)

        return self._mark_free(lo, hi, inside)

    def mark_free_box(self, center, half_size, R=None, cover: str = "inside") -> int:
        """Mark as known FREE the voxels of the box ``center`` [3], half-extents ``half_size``
        [3] along the columns of the rotation ``R`` [3, 3] (world from box; identity if None).

        ``cover="inside"`` (default): voxels whose whole cube lies inside the box (for box
        axis ``i``: ``|R_iᵀ(c − center)| + (v/2) Σ_j |R_ji| ≤ half_i``); ``"center"``: voxels
        whose centre lies inside.  Returns the number of voxels marked.
        """
        c0 = as_array("center", center, (3,))
        hs = as_array("half_size", half_size, (3,))
        Rm = np.eye(3) if R is None else as_array("R", R, (3, 3))
        if cover not in ("inside", "center"):
            raise KinovaSplatError(f"cover: 'inside' or 'center', got {cover!r}")
        if np.any(hs <= 0):
            return 0
        pad = 0.5 * self.voxel * np.abs(Rm).sum(axis=0) if cover == "inside" else np.zeros(3)
        ext = np.abs(Rm) @ hs  # world half-extents of the box's bounding box

        def inside(c):
            loc = np.abs((c - c0) @ Rm)  # box coordinates
            return np.all(loc + pad <= hs, axis=1)

        return self._mark_free(c0 - ext, c0 + ext, inside)


@nb.njit(cache=True)
def _min_table(depth):  # pragma: no cover - compiled
    """2-D sparse table of ``depth`` [H, W]: ``T[i, j, v, u]`` is the minimum over the
    ``2^i × 2^j`` block (rows × columns) starting at ``(v, u)`` (so any rectangle's minimum
    is four lookups)."""
    H, W = depth.shape
    LI, LJ = 1, 1
    while (1 << LI) <= H:
        LI += 1
    while (1 << LJ) <= W:
        LJ += 1
    T = np.empty((LI, LJ, H, W), dtype=np.float64)
    T[0, 0] = depth
    for j in range(1, LJ):
        w = 1 << (j - 1)
        for v in range(H):
            for u in range(W - (1 << j) + 1):
                T[0, j, v, u] = min(T[0, j - 1, v, u], T[0, j - 1, v, u + w])
    for i in range(1, LI):
        h = 1 << (i - 1)
        for j in range(LJ):
            for v in range(H - (1 << i) + 1):
                for u in range(W - (1 << j) + 1):
                    T[i, j, v, u] = min(T[i - 1, j, v, u], T[i - 1, j, v + h, u])
    return T


@nb.njit(cache=True, inline="always")
def _rect_min(T, v0, v1, u0, u1):  # pragma: no cover - compiled
    """Minimum of the table's image over rows ``v0..v1`` and columns ``u0..u1``."""
    i = 0
    while (1 << (i + 1)) <= v1 - v0 + 1:
        i += 1
    j = 0
    while (1 << (j + 1)) <= u1 - u0 + 1:
        j += 1
    vb, ub = v1 - (1 << i) + 1, u1 - (1 << j) + 1
    return min(min(T[i, j, v0, u0], T[i, j, v0, ub]), min(T[i, j, vb, u0], T[i, j, vb, ub]))


@nb.njit(cache=True)
def _clear_by_rays(pc, r, fx, fy, cx, cy, depth):  # pragma: no cover - compiled
    """Which voxels (bounding balls of radius ``r`` centred at ``pc`` [N, 3], camera
    frame) a depth image [H, W] (z-depth, 0 = no return) shows to be free.

    Pixel (u, v) measures the z-depth ``d`` along the ray ``s·((u + ½ − cx)/fx,
    (v + ½ − cy)/fy, 1)``, and its surface may fill the pixel's footprint: within
    δ = (z + r)·½√(fx⁻² + fy⁻²) of that ray at the ball's depths.  So the pixel bears on
    the ball when its ray passes within ``r + δ`` of the centre, and then clears it only
    if ``d`` exceeds the deepest point of the ball within its footprint, bounded by
    ``min(z + r, s_far + δ·sin θ)``: ``s_far`` the far root of the inflated ball along the
    ray, θ the ray's angle to the optical axis (a point of the ball within δ of the ray has
    its foot on the ray inside the inflated ball, and lies at most δ·sin θ deeper).
    A voxel is free when every pixel that bears on it clears it; a pixel outside the
    image or without a return clears nothing, and a ball that reaches the camera is not
    cleared.  A voxel whose whole pixel square lies beyond ``z + r`` (the minimum over the
    square from a sparse table, :func:`_min_table`) is free without the per-pixel loop:
    that bound is never below the per-ray one (same result, 27.5 → 14.7 ms a 160 × 120
    shelf frame at 2 cm voxels; the window test it replaced took 6.7 ms).
    """
    H, W = depth.shape
    n = pc.shape[0]
    out = np.zeros(n, dtype=np.bool_)
    T = _min_table(depth)
    hd = 0.5 * np.sqrt(1.0 / (fx * fx) + 1.0 / (fy * fy))
    fmax = max(fx, fy)
    for i in range(n):
        x, y, z = pc[i, 0], pc[i, 1], pc[i, 2]
        ri = r + (z + r) * hd
        if z <= ri:
            continue
        tx, ty = x / z, y / z
        # projected radius [px] of the inflated ball (bound of |Δ(x/z)| for |Δp| <= ri)
        rho = fmax * ri * np.sqrt(1.0 + tx * tx + ty * ty) / (z - ri) + 1.0
        uc, vc = fx * tx + cx, fy * ty + cy
        u0, u1 = int(np.floor(uc - rho)), int(np.floor(uc + rho))
        v0, v1 = int(np.floor(vc - rho)), int(np.floor(vc + rho))
        if u0 < 0 or v0 < 0 or u1 >= W or v1 >= H:
            continue  # the ball may reach beyond the image: no evidence there
        # every pixel of the square beyond the ball's deepest point (z + r, the bound the
        # per-ray test never exceeds): free without the per-pixel test
        if _rect_min(T, v0, v1, u0, u1) > z + r:
            out[i] = True
            continue
        cc = x * x + y * y + z * z - ri * ri
        ok = True
        for v in range(v0, v1 + 1):
            dy = (v + 0.5 - cy) / fy
            for u in range(u0, u1 + 1):
                dx = (u + 0.5 - cx) / fx
                a = dx * dx + dy * dy + 1.0
                b = dx * x + dy * y + z
                disc = b * b - a * cc
                if disc < 0.0:
                    continue  # this pixel's ray misses the ball
                sin_t = np.sqrt((dx * dx + dy * dy) / a)
                far = min((b + np.sqrt(disc)) / a + (ri - r) * sin_t, z + r)
                dp = depth[v, u]
                if not (dp > far):
                    ok = False
                    break
            if not ok:
                break
        out[i] = ok
    return out
