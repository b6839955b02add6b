"""Known-free-space barrier: the robot's spheres stay in space known to be free.

The environment barrier (:mod:`.environment`) keeps the arm clear of the Gaussians of the
online map, and so treats space no wrist frame has seen as free.  This barrier closes that
gap with the occupancy grid of the map view (``ctx.world.occupancy``, an
:class:`~kinova_splat.splat.mapping.occupancy.OccupancyGrid`).

Obstacle cells
--------------
Every grid voxel that is UNKNOWN or OCCUPIED (``grid.state() != FREE``), except

* voxels known to be free (they are FREE in the grid: observed free, or marked with
  ``mark_free_spheres`` / ``mark_free_box``, see ``docs/scenes.md``, "Known space");
* voxels entirely on the non-safe side of a known plane (``n·c + ½v‖n‖₁ ≤ d`` for the
  voxel centre ``c``: all eight corners below the plane, e.g. under the floor; the
  half-space barrier covers those);

plus, with ``outside=True`` (default), a one-voxel shell of cells around the grid box
(space outside the box is never observed; the frontier also counts it as unknown), with the
same plane rule.

The row
-------
For moving sphere ``s`` (centre ``p_s``, radius ``r_s``) and obstacle cell ``c`` (centre
``c_c``), the clearance is measured to the cell's circumscribed ball (conservative, smooth)::

    ρ_sc = ‖p_s − c_c‖ − r_s − margin − ½√3·v

and the single hard row is the log-sum-exp soft-min over every pair, minus the pruning
error bound, exactly as the composite environment barrier (the same
:class:`~kinova_splat.cbf.spatial_index.GaussianGridIndex` kernel with a per-point offset
``½√3·v``, the same :func:`~.environment.prune_delta` / :func:`~.environment.prune_bound`)::

    h = −(1/β) log Σ_{s,c} exp(−β ρ_sc) − ε,     ε = (1/β) log(1 + S·N e^{−βΔ}) ≤ prune_tol

over the *boundary* obstacle cells (below), so the reported ``h`` is a lower bound on the
exact soft-min over those cells, within ``ε`` of it (``h ≤ h_exact ≤ h + 2ε``, the second
``ε`` being the most the pruned terms can weigh).

**Boundary cells.**  Only obstacle cells with a face neighbour that is not an obstacle
cell are in the index: the unknown volume's interior never is.  This loses nothing for
safety: for a sphere centre ``p`` outside every obstacle cell, the nearest obstacle centre
can always be replaced by a face neighbour at least as near (step along the axis of the
largest coordinate difference: ``‖p − c'‖² = ‖p − c‖² − 2v|d_k| + v² ≤ ‖p − c‖²`` since
``|d_k| ≥ v/2``), until a boundary cell is reached; so every sphere's minimum clearance
``min ρ`` is exactly the one over all obstacle cells, and the soft-min over fewer terms
is still below it (``h ≤ min ρ``).  Forward invariance keeps the centres outside the
obstacle cells (they start in known-free space).  The index shrinks from every unknown
voxel (≈ 1e6 at 2 cm over the Gen3's reach) to the surface of the known region (≈ 1e5),
which makes rebuilding it after a frame cheap.

Spheres no input moves are left out (as the half-space barrier does).  The gradient is
``Σ_s g_sᵀ J_s`` with ``g_s = ∂h/∂p_s`` from the kernel (``robot.point_rows``).

A sphere centre *inside* the obstacle region (a start volume not marked, a grid cell that
turned occupied) has clearance ``−d_b − r_s − margin − ½√3·v`` (``d_b``: distance to the
nearest boundary centre), and the row takes the smaller of that and the soft-min, with the
gradient toward that boundary cell: the row is negative there, and the way out is
through the nearest surface of the known region.

**Per-sphere rows** (``mode="per_sphere"``).  One row per moving sphere, each its own
soft-min over the cells (the environment barrier's per-sphere mode: the same kernel,
``Δ`` and ``ε`` for ``N`` terms a row), live within ``activation`` of the cells (padding
rows beyond).  The single composite row sees one sphere at a time: where two spheres are
near the edge of known space its gradient jumps between them as they trade places, and
the filter's command, the projection of the nominal onto that one half-space, turns back
and forth with it (issue 27: 41–47 % of the camera's steps reversed direction on the
default shelf).  With a row per sphere the QP holds every nearby sphere's half-space at
once.  The centre-inside rule is the same per row.

**Nearest-boundary rows** (``mode="nearest"``).  One row per moving sphere with its exact
clearance to the obstacle region, the union of the obstacle cubes, not to their
circumscribed balls and not a soft-min over cells::

    ρ_s = min_c dist(p_s, cube_c) − r_s − margin,     ∂ρ_s/∂p_s = (p_s − x_s) / ‖p_s − x_s‖

(``x_s``: the nearest point of the nearest cube).  The minimum over the *boundary* cells
is the distance to the whole region: a point of the region's surface nearest to ``p_s``
touches a cell that is not an obstacle, and among the eight cells around it a path of
face neighbours leads from that cell to any obstacle cell holding the point, so some
obstacle cell holding it has a non-obstacle face neighbour.  The nearest cube is found
exactly from the nearest cell centre ``d₀`` (a cube holds the ball of radius ``v/2``
around its centre and lies in the ball of radius ``½√3·v``, so only centres within
``d₀ + (½√3 − ½)·v`` can be nearer; ``_CellIndex.box_nearest``).  The value is a
distance to a set: 1-Lipschitz in the centres (the same one-period bound as the other
modes), and never below the circumscribed-ball clearance (``dist(p, cube) ≥ ‖p − c‖ −
½√3·v``), so the row is up to ``(½√3 − ½)·v`` less conservative.  Its gradient is the
wall's normal all along a flat wall of voxels, where the ball clearance has a bump per
voxel and the soft-min a weight per cell: the direction the filter projects on does not
turn from one step to the next there.  Live within ``activation``; the centre-inside rule
is the same (minus the depth to the nearest boundary centre, less ``½√3·v``).  There is
no pruning (``prune_tol`` is unused) and no next-value shortcut (the filter evaluates
``h(q + u·dt)``).

**The k nearest cubes** (``mode="nearest", nearest_k=k``).  ``k`` rows per moving sphere:
its ``k`` smallest clearances to single obstacle cubes, in order (row ``(s, 0)`` is the
``nearest`` row).  With one cube a sphere's row takes the gradient of whichever cube is
nearest, and where two faces of known space meet in a concave corner that cube changes as
the sphere crosses the corner's medial axis: the half-space the QP sees flips from one
step to the next and, with a nominal that pushes into the corner, so does the command
(the camera reversed on 47–73 % of its steps in the test of
``tests/cbf/test_unknown_space_nearest_k.py``).  With the ``k`` nearest cubes every face
near the sphere is a row at every step, so the QP holds them together (0–5 % there).  The
``j``-th smallest of 1-Lipschitz distances is 1-Lipschitz (the same step bound), row
``(s, 0)`` is the exact clearance, and each row is one cube's distance, smooth outside the
cube (ties apart), so the next-state check's ``h(q + u·dt)`` of a row is that order
statistic at the next state.  Found exactly from the ``k`` nearest centres: they give
``k`` cubes within ``c_k − v/2`` (``c_k`` the ``k``-th centre distance), and a cube that
near has its centre within ``c_k + (½√3 − ½)·v`` (``_CellIndex.box_nearest_k``).  Rows
past the last cube or beyond ``activation`` are padding.

The index is built once per grid state (``world.shared``, keyed on the grid's
``revision``, which every integrated frame and every known-free marking bumps; only the
newest one is kept), so the grid may be updated between map versions (the shelf protocol
integrates wrist frames into the grid alone while the arm moves).

No grid (``ctx.world.occupancy is None``) or no obstacle cell: the barrier is inactive (one
padding row, ``valid=False``, ``h = +inf``).

>>> import numpy as np
>>> from kinova_splat.robot.model import RobotModel
>>> from kinova_splat.cbf.interface import MapView, StepContext
>>> from kinova_splat.splat.mapping.occupancy import OccupancyGrid
>>> robot = RobotModel.gen3()
>>> grid = OccupancyGrid(lower=(-0.6, -0.6, 0.0), upper=(0.9, 0.6, 1.2), voxel=0.05)
>>> ctx = StepContext.at(robot, robot.configuration("home"), world=MapView(occupancy=grid))
>>> bar = UnknownSpaceBarrier(robot)
>>> float(bar.compute(ctx).h[0]) < 0          # everything unknown: not safe
True
>>> grid.mark_free_box((0.15, 0.0, 0.6), (0.45, 0.45, 0.55)) > 0
True
>>> ctx.world.update(ctx.world.gmap)          # the grid changed: a new map version
>>> float(bar.compute(ctx).h[0]) > 0
True
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from kinova_splat._validate import as_array, check_scalar
from kinova_splat.cbf.barrier import Barrier, BarrierValue, ClassK, Diagnostics
from kinova_splat.cbf.barriers.environment import (
    prune_bound,
    prune_delta,
    softmin_next_value,
    softmin_scale_bound,
)
from kinova_splat.cbf.interface import MapView, StepContext
from kinova_splat.cbf.registry import register_barrier
from kinova_splat.cbf.spatial_index import GaussianGridIndex
from kinova_splat.errors import ShapeError, UnknownNameError
from kinova_splat.splat.mapping.occupancy import FREE

SQRT3_2 = 0.5 * np.sqrt(3.0)
MODES = ("composite", "per_sphere", "nearest")


def _planes(planes) -> tuple[np.ndarray, np.ndarray]:
    """Unit normals [P, 3] and offsets [P] of ``[(normal, offset), ...]``."""
    normals, offsets = [], []
    for k, plane in enumerate(planes):
        if len(plane) != 2:
            raise ShapeError(f"planes[{k}]: expected (normal [3], offset), got {plane!r}")
        n = as_array(f"planes[{k}] normal", plane[0], (3,))
        norm = float(np.linalg.norm(n))
        if norm < 1e-9:
            raise ShapeError(f"planes[{k}] normal: must be non-zero")
        normals.append(n / norm)
        offsets.append(float(plane[1]) / norm)
    return np.array(normals, float).reshape(-1, 3), np.array(offsets, float)


def obstacle_mask(grid, normals: np.ndarray, offsets: np.ndarray, outside: bool = True):
    """(mask, lower): every obstacle cell of ``grid`` (see the module docstring) as a
    boolean array (padded by one shell with ``outside``) and the world corner of its
    first cell."""
    v = grid.voxel
    obst = grid.state() != FREE
    lower = np.asarray(grid.lower, float)
    if outside:
        obst = np.pad(obst, 1, constant_values=True)
        lower = lower - v
    if len(normals):
        # the voxel's corner farthest along n is c + (v/2)·sign(n): below the plane iff ≤ d
        # (separable in the three axes: one broadcast sum per plane, no cell list)
        axes = [lower[a] + (np.arange(obst.shape[a]) + 0.5) * v for a in range(3)]
        for n, d in zip(normals, offsets):
            top = (
                n[0] * axes[0][:, None, None]
                + n[1] * axes[1][None, :, None]
                + n[2] * axes[2][None, None, :]
                + 0.5 * v * float(np.abs(n).sum())
            )
            obst &= top > d
    return obst, lower


def obstacle_cells(
    grid,
    normals: np.ndarray,
    offsets: np.ndarray,
    outside: bool = True,
    boundary: bool = True,
    mask=None,
) -> np.ndarray:
    """Centres [N, 3] of the *boundary* obstacle cells of ``grid`` (module docstring):
    obstacle cells with at least one face neighbour that is not an obstacle cell (beyond
    the array every cell counts as an obstacle).  For a point outside every obstacle cell
    the nearest boundary centre is as near as the nearest obstacle centre of any kind.
    ``boundary=False``: every obstacle cell.  ``mask``: a precomputed
    :func:`obstacle_mask` result."""
    obst, lower = mask if mask is not None else obstacle_mask(grid, normals, offsets, outside)
    if not boundary:
        return np.ascontiguousarray(lower + (np.argwhere(obst) + 0.5) * grid.voxel)
    pad = np.pad(obst, 1, constant_values=True)
    interior = obst.copy()
    for axis in range(3):
        for lo, hi in ((0, -2), (2, None)):
            sl = [slice(1, -1)] * 3
            sl[axis] = slice(lo, hi)
            interior &= pad[tuple(sl)]
    idx = np.argwhere(obst & ~interior)
    return np.ascontiguousarray(lower + (idx + 0.5) * grid.voxel)


@dataclass(frozen=True)
class UnknownSpaceInfo(Diagnostics):
    """Diagnostics of one :meth:`UnknownSpaceBarrier.compute`."""

    min_rho: float  # exact min clearance ρ over all pairs [m] (margin and ½√3·v included)
    per_sphere_min: np.ndarray  # [S] per moving sphere (inf where above the pruning cut)
    n_terms: int  # pairs summed
    n_cells: int  # obstacle cells in the index
    prune_error_bound: float  # ε subtracted from h [m]
    delta: float  # cut Δ [m]
    # (U, per-moving-sphere sums, pruned mass) for softmin_scale_bound; None when a
    # centre inside the obstacle region set h
    softmin: tuple | None = None
    n_pairs: int = 0  # pairs before pruning (moving spheres × indexed cells)
    path: str = "composite"  # "composite" | "per_sphere" | "nearest"
    n_inside: int = 0  # per-sphere rows whose value an inside centre set

    def branches(self) -> frozenset[str]:
        """``inactive`` (no grid, no obstacle cell), ``inside`` (a centre inside the
        obstacle region set h), else ``softmin``; per-sphere rows: ``per_sphere`` (with
        ``inside`` when a centre is inside); with ``pruned`` when the cut left out
        pairs."""
        if self.n_cells == 0:
            return frozenset({"inactive"})
        if self.path in ("per_sphere", "nearest"):
            out = {self.path} | ({"inside"} if self.n_inside else set())
        else:
            out = {"softmin" if self.softmin is not None else "inside"}
        if self.n_terms < self.n_pairs:
            out.add("pruned")
        return frozenset(out)

    def log(self) -> dict[str, float]:
        return {
            "unknown_min_rho": self.min_rho,
            "unknown_terms": float(self.n_terms),
            "unknown_cells": float(self.n_cells),
            "unknown_prune_bound": self.prune_error_bound,
        }


@register_barrier("unknown_space")
class UnknownSpaceBarrier(Barrier):
    """Soft-min clearance of the robot's moving spheres to the non-free cells of the
    occupancy grid of the step context (see the module docstring).

    Parameters: ``mode`` (``"composite"``: one row; ``"per_sphere"``: a row per moving
    sphere, live within ``activation`` [m]; ``"nearest"``: a row per moving sphere with its
    exact clearance to the obstacle cubes; with ``nearest_k`` = k > 1 the clearances to its
    k nearest cubes, k rows a sphere), ``beta`` [1/m], ``margin`` [m] added to every
    sphere radius, ``buffer`` [m] sampled-data buffer of the row, ``prune_tol`` [m]
    (pruning error bound), ``planes`` (known planes ``[(normal, offset), ...]``, safe side
    ``n·x > offset``; by configuration the scene's), ``outside`` (a shell of obstacle cells
    around the grid box), ``cell`` [m] (voxel size of the index; None: twice the grid's
    voxel).  Inactive without a grid.
    """

    candidate_check = True
    branches = ("softmin", "inside", "pruned", "inactive", "per_sphere", "nearest")
    spec_params = (
        "beta",
        "mode",
        "activation",
        "nearest_k",
        "margin",
        "prune_tol",
        "planes",
        "outside",
        "cell",
        "alpha",
        "buffer",
        "label",
    )

    def __init__(
        self,
        robot,
        beta: float = 300.0,
        margin: float = 0.005,
        prune_tol: float = 1e-4,
        planes=(),
        outside: bool = True,
        cell: float | None = None,
        alpha: ClassK | dict | None = None,
        buffer: float = 0.005,
        label: str | None = None,
        mode: str = "composite",
        activation: float = 0.3,
        nearest_k: int = 1,
    ):
        super().__init__(alpha, buffer=buffer, label=label)
        if mode not in MODES:
            raise UnknownNameError(f"unknown mode {mode!r}; use one of {list(MODES)}")
        self.mode = mode
        self.activation = check_scalar("activation", activation, lo=0.0, lo_open=True)
        if isinstance(nearest_k, bool) or not isinstance(nearest_k, (int, np.integer)):
            raise ShapeError(f"nearest_k must be an integer ≥ 1, got {nearest_k!r}")
        if nearest_k < 1 or (nearest_k > 1 and mode != "nearest"):
            raise ShapeError(
                f"nearest_k must be ≥ 1, and above 1 only with mode='nearest' "
                f"(got {nearest_k} with mode={mode!r})"
            )
        self.nearest_k = int(nearest_k)
        self.beta = float(beta)
        self.margin = float(margin)
        self.prune_tol = float(prune_tol)
        self.normals, self.offsets = _planes(planes)
        self.outside = bool(outside)
        self.cell = None if cell is None else float(cell)
        sp = robot.spheres
        self._moving = np.asarray(sp.moving, bool)
        self._bodies = np.asarray(sp.body)[self._moving]
        self.radii = np.asarray(sp.radius, float)[self._moving] + self.margin  # [S]
        self.n_spheres = int(self.radii.size)
        self._version: tuple | None = None
        self.index: GaussianGridIndex | None = None
        self.cells: _CellIndex | None = None
        self.delta = 0.0
        self.prune_error = 0.0

    @classmethod
    def from_spec(cls, robot, scene, planes="scene", **params) -> UnknownSpaceBarrier:
        """``planes="scene"`` (default): the scene's known planes (``SceneInfo.planes``)."""
        return cls(robot, planes=scene.resolve_planes(planes), **params)

    # ------------------------------------------------------------------ map updates
    def cells_of(self, grid, boundary: bool = True) -> np.ndarray:
        """Centres [N, 3] of this barrier's obstacle cells of ``grid`` (the boundary cells
        the index holds; ``boundary=False``: every obstacle cell)."""
        return obstacle_cells(grid, self.normals, self.offsets, self.outside, boundary)

    def index_of(self, world: MapView, grid) -> _CellIndex:
        """The index over the boundary obstacle-cell centres (per-point offset ``½√3·v``)
        and the obstacle mask, built once per map version and grid state and shared by
        barriers with the same parameters."""
        cell = 2.0 * grid.voxel if self.cell is None else self.cell
        key = (
            "unknown_space_cells",
            id(grid),
            getattr(grid, "revision", 0),
            self.outside,
            cell,
            self.normals.tobytes(),
            self.offsets.tobytes(),
        )

        def build() -> _CellIndex:
            mask = obstacle_mask(grid, self.normals, self.offsets, self.outside)
            c = obstacle_cells(grid, self.normals, self.offsets, self.outside, mask=mask)
            idx = GaussianGridIndex(c, np.full(len(c), SQRT3_2 * grid.voxel), cell=cell)
            return _CellIndex(idx, c, mask[0], grid.lower, grid.voxel, int(self.outside))

        return world.shared(key, build, tag=("unknown_space_cells", id(grid)))

    def _refresh(self, world: MapView, grid) -> GaussianGridIndex:
        key = (world.token, world.version, id(grid), getattr(grid, "revision", 0))
        if key != self._version or self.index is None:
            self.cells = self.index_of(world, grid)
            self.index = self.cells.index
            n_terms = len(self.index) * (1 if self.mode == "per_sphere" else self.n_spheres)
            if self.mode == "nearest":  # exact minimum: no soft-min, nothing pruned
                self.delta, self.prune_error = 0.0, 0.0
            else:
                self.delta = prune_delta(self.beta, n_terms, self.prune_tol)
                self.prune_error = prune_bound(self.beta, n_terms, self.delta) if n_terms else 0.0
            self._version = key
        return self.index

    # ------------------------------------------------------------------ barrier
    def n_rows(self) -> int:
        return 1 if self.mode == "composite" else self.n_spheres * self.nearest_k

    def row_names(self) -> tuple[str, ...]:
        if self.mode == "composite":
            return ("unknown_space",)
        if self.nearest_k > 1:
            return tuple(
                f"unknown_space[sphere {s}, cube {j}]"
                for s in range(self.n_spheres)
                for j in range(self.nearest_k)
            )
        return tuple(f"unknown_space[sphere {s}]" for s in range(self.n_spheres))

    def _inactive(self, nu: int, n_cells: int) -> BarrierValue:
        info = UnknownSpaceInfo(
            np.inf, np.full(self.n_spheres, np.inf), 0, n_cells, 0.0, self.delta, path=self.mode
        )
        m = self.n_rows()
        return BarrierValue(np.full(m, np.inf), np.zeros((m, nu)), np.zeros(m, bool), info=info)

    def step_bound(self, ctx: StepContext, value: BarrierValue) -> float | None:
        """The soft-min of 1-Lipschitz clearances is 1-Lipschitz in the sphere positions:
        ``h`` drops by at most the largest sphere displacement of one period."""
        bound = getattr(ctx.robot, "sphere_step_bound", None)
        return None if bound is None else float(np.max(bound(ctx.dt), initial=0.0))

    def next_value_bound(self, ctx: StepContext, value: BarrierValue, u) -> np.ndarray | None:
        """:func:`~.environment.softmin_step_bound` with the moving spheres' displacement
        bounds under the command ``u``; None where a centre inside the obstacle region set
        ``h``, where a sphere could move as far as its own radius (a centre could then
        pass into the region's interior, whose cells are not indexed), or where a centre
        could leave the grid box (beyond it everything counts as inside, and the shell
        cells there may be left out: ``outside=False``, or below a known plane).

        Why that suffices: with the bound ``≥ 0`` every sphere keeps its radius from every
        indexed cell centre at ``q + u·dt``; a centre that stays in the box and moves less
        than its radius cannot have crossed a face between a non-obstacle and an obstacle
        cell (such a cell is indexed, and the crossing point lies within ``½√3·v`` of its
        centre), so it is not inside at ``q + u·dt`` and the value there is the soft-min the
        bound bounds."""
        info = value.info
        if not isinstance(info, UnknownSpaceInfo) or info.path == "nearest":
            return None
        out = softmin_next_value(
            ctx.robot, ctx.dt, u, info.softmin, self.prune_error, self.beta, self._moving
        )
        if out is None:
            return None
        bound, lam = out
        if np.any(lam >= self.radii):
            return None
        grid = ctx.world.occupancy
        P = ctx.robot.sphere_centers()[self._moving]
        lo = np.asarray(grid.lower, float)
        hi = lo + np.asarray(grid.shape, float) * grid.voxel
        if np.any(np.minimum(P - lo, hi - P).min(axis=1) <= lam):
            return None
        return np.array([bound])

    def scale_bound(self, ctx: StepContext, value: BarrierValue, tol: float, lam):
        """:func:`~.environment.softmin_scale_bound` over the moving spheres' own
        displacement bounds; the default where a centre inside the obstacle region set
        ``h``."""
        info = value.info
        bound = getattr(ctx.robot, "sphere_step_bound", None)
        if not isinstance(info, UnknownSpaceInfo) or info.softmin is None or bound is None:
            return super().scale_bound(ctx, value, tol, lam)
        U, sums, pruned = info.softmin
        lam_s = bound(ctx.dt)[self._moving]
        return softmin_scale_bound(U, sums, pruned, self.prune_error, lam_s, self.beta, tol)

    def values(self, ctx: StepContext) -> tuple[np.ndarray, np.ndarray | None]:
        """The row's value without its gradient (the same numbers as :meth:`compute`)."""
        if self.mode != "composite":
            v = self.compute(ctx)
            return v.h, v.valid
        grid = ctx.world.occupancy
        if grid is None or self.n_spheres == 0:
            return np.full(1, np.inf), np.zeros(1, bool)
        index = self._refresh(ctx.world, grid)
        if len(index) == 0:
            return np.full(1, np.inf), np.zeros(1, bool)
        P = np.ascontiguousarray(ctx.robot.sphere_centers()[self._moving])
        U, S, _, _, _ = index.composite(P, self.radii, self.delta, self.beta)
        h = U - np.log(S.sum()) / self.beta - self.prune_error
        cells = self.cells
        assert cells is not None  # set by _refresh
        inside = cells.inside(P)
        if inside.any():
            k = np.flatnonzero(inside)
            d, _ = cells.nearest(P[k])
            h = min(h, float(np.min(-d - self.radii[k] - SQRT3_2 * cells.voxel)))
        return np.array([h]), None

    def compute(self, ctx: StepContext) -> BarrierValue:
        robot = ctx.robot
        grid = ctx.world.occupancy
        if grid is None or self.n_spheres == 0:
            return self._inactive(robot.nu, 0)
        index = self._refresh(ctx.world, grid)
        if len(index) == 0:
            return self._inactive(robot.nu, 0)
        P = np.ascontiguousarray(robot.sphere_centers()[self._moving])
        if self.mode == "per_sphere":
            return self._per_sphere(ctx, index, P)
        if self.mode == "nearest":
            return self._nearest(ctx, P) if self.nearest_k == 1 else self._nearest_k(ctx, P)
        U, S, G, cnt, smin = index.composite(P, self.radii, self.delta, self.beta)
        tot = S.sum()
        h = U - np.log(tot) / self.beta - self.prune_error
        g = G / tot  # [S, 3] = ∂h/∂p_s
        cells = self.cells
        assert cells is not None  # set by _refresh
        inside = cells.inside(P)
        softmin: tuple | None = (float(U), S, float(np.expm1(self.beta * self.prune_error)))
        if inside.any():
            # a centre inside the obstacle region (only the boundary is indexed): its
            # clearance is minus the depth to the nearest boundary centre, less its radius
            # and the cell ball; the gradient points out toward that cell
            k = np.flatnonzero(inside)
            d, c = cells.nearest(P[k])
            rho_in = -d - self.radii[k] - SQRT3_2 * cells.voxel
            j = int(np.argmin(rho_in))
            if rho_in[j] < h:
                h = float(rho_in[j])
                softmin = None
                g = np.zeros_like(P)
                g[k[j]] = (c[j] - P[k[j]]) / max(d[j], 1e-12)
            smin = smin.copy()
            smin[k] = np.minimum(smin[k], rho_in)
        grad = robot.point_rows(self._bodies, P, g).sum(axis=0)
        info = UnknownSpaceInfo(
            float(smin.min()),
            smin,
            int(cnt.sum()),
            len(index),
            self.prune_error,
            self.delta,
            softmin,
            self.n_spheres * len(index),
        )
        return BarrierValue(np.array([h]), grad[None, :], np.ones(1, dtype=bool), info=info)

    def _per_sphere(self, ctx: StepContext, index, P: np.ndarray) -> BarrierValue:
        """One row per moving sphere (module docstring, "Per-sphere rows")."""
        best = index.nearest(P, self.radii, self.delta, self.activation, True)
        live = np.isfinite(best)
        S, G, cnt = index.accumulate(P, self.radii, best, self.delta, self.beta)
        h = np.full(self.n_spheres, np.inf)
        g = np.zeros((self.n_spheres, 3))
        h[live] = best[live] - np.log(S[live]) / self.beta - self.prune_error
        g[live] = G[live] / S[live, None]
        smin = best.copy()
        cells = self.cells
        assert cells is not None  # set by _refresh
        inside = cells.inside(P)
        n_inside = 0  # rows an inside centre set
        if inside.any():  # as in the composite row, per sphere
            k = np.flatnonzero(inside)
            d, c = cells.nearest(P[k])
            rho_in = -d - self.radii[k] - SQRT3_2 * cells.voxel
            take = rho_in < h[k]
            kk = k[take]
            h[kk] = rho_in[take]
            g[kk] = (c[take] - P[kk]) / np.maximum(d[take], 1e-12)[:, None]
            n_inside = int(take.sum())
            live[k] = True
            smin[k] = np.minimum(smin[k], rho_in)
        grad = ctx.robot.point_rows(self._bodies, P, g)
        info = UnknownSpaceInfo(
            float(smin.min()) if smin.size else np.inf,
            smin,
            int(cnt.sum()),
            len(index),
            self.prune_error,
            self.delta,
            None,
            int(live.sum()) * len(index),
            path="per_sphere",
            n_inside=n_inside,
        )
        return BarrierValue(h, np.where(live[:, None], grad, 0.0), live, info=info)

    def _nearest(self, ctx: StepContext, P: np.ndarray) -> BarrierValue:
        """One row per moving sphere, its exact clearance to the obstacle cubes (module
        docstring, "Nearest-boundary rows")."""
        cells = self.cells
        assert cells is not None  # set by _refresh
        inside = cells.inside(P)
        h = np.full(self.n_spheres, np.inf)
        g = np.zeros((self.n_spheres, 3))
        smin = np.full(self.n_spheres, np.inf)
        out = np.flatnonzero(~inside)
        if out.size:
            d, x, _ = cells.box_nearest(P[out])
            rho = d - self.radii[out]
            smin[out] = rho
            near = rho < self.activation
            k = out[near]
            h[k] = rho[near]
            g[k] = (P[k] - x[near]) / np.maximum(d[near], 1e-12)[:, None]
        n_inside = 0
        if inside.any():  # the composite row's inside rule, per sphere
            k = np.flatnonzero(inside)
            d, c = cells.nearest(P[k])
            rho_in = -d - self.radii[k] - SQRT3_2 * cells.voxel
            h[k] = smin[k] = rho_in
            g[k] = (c - P[k]) / np.maximum(d, 1e-12)[:, None]
            n_inside = int(k.size)
        live = np.isfinite(h)
        grad = ctx.robot.point_rows(self._bodies, P, g)
        info = UnknownSpaceInfo(
            float(smin.min()) if smin.size else np.inf,
            smin,
            int(out.size),  # one exact minimum per sphere outside the region
            len(cells.centres),
            0.0,
            0.0,
            None,
            int(out.size),
            path="nearest",
            n_inside=n_inside,
        )
        return BarrierValue(h, np.where(live[:, None], grad, 0.0), live, info=info)

    def _nearest_k(self, ctx: StepContext, P: np.ndarray) -> BarrierValue:
        """``nearest_k`` rows per moving sphere: its ``k`` smallest clearances to single
        obstacle cubes, in order (module docstring, "The k nearest cubes"); row ``(s, 0)`` is
        the ``nearest`` row of sphere ``s``."""
        cells = self.cells
        assert cells is not None  # set by _refresh
        K = self.nearest_k
        inside = cells.inside(P)
        h = np.full((self.n_spheres, K), np.inf)
        g = np.zeros((self.n_spheres, K, 3))
        smin = np.full(self.n_spheres, np.inf)
        out = np.flatnonzero(~inside)
        if out.size:
            d, x, _ = cells.box_nearest_k(P[out], K)
            rho = d - self.radii[out][:, None]
            smin[out] = rho[:, 0]
            live = rho < self.activation  # inf (fewer than K cubes) is never live
            h[out] = np.where(live, rho, np.inf)
            diff = P[out][:, None, :] - x
            g[out] = np.where(live[..., None], diff / np.maximum(d, 1e-12)[..., None], 0.0)
        n_inside = 0
        if inside.any():  # the composite row's inside rule, in the sphere's first row
            k = np.flatnonzero(inside)
            d, c = cells.nearest(P[k])
            rho_in = -d - self.radii[k] - SQRT3_2 * cells.voxel
            h[k, 0] = smin[k] = rho_in
            g[k, 0] = (c - P[k]) / np.maximum(d, 1e-12)[:, None]
            n_inside = int(k.size)
        rows, dirs = h.reshape(-1), g.reshape(-1, 3)
        live = np.isfinite(rows)
        grad = ctx.robot.point_rows(np.repeat(self._bodies, K), np.repeat(P, K, axis=0), dirs)
        info = UnknownSpaceInfo(
            float(smin.min()) if smin.size else np.inf,
            smin,
            int(out.size),
            len(cells.centres),
            0.0,
            0.0,
            None,
            int(out.size),
            path="nearest",
            n_inside=n_inside,
        )
        return BarrierValue(rows, np.where(live[:, None], grad, 0.0), live, info=info)


class _CellIndex:
    """The boundary-cell index of one grid state, with the obstacle mask it came from
    (to tell centres inside the obstacle region) and a k-d tree built on first use."""

    def __init__(self, index, centres, mask, grid_lower, voxel, pad: int):
        self.index, self.centres, self.mask = index, centres, mask
        self.grid_lower, self.voxel, self.pad = np.asarray(grid_lower, float), float(voxel), pad
        self._tree: Any = None

    def inside(self, points: np.ndarray) -> np.ndarray:
        """bool [N]: the point's voxel is an obstacle cell (outside the mask: True); voxels
        indexed as the grid indexes them (``OccupancyGrid.index_of``), shifted by the pad."""
        idx = np.floor((points - self.grid_lower) / self.voxel).astype(np.int64) + self.pad
        ok = np.all((idx >= 0) & (idx < np.array(self.mask.shape)), axis=1)
        out = np.ones(len(points), dtype=bool)
        out[ok] = self.mask[tuple(idx[ok].T)]
        return out

    def _kdtree(self):
        from scipy.spatial import cKDTree

        if self._tree is None:
            self._tree = cKDTree(self.centres)
        return self._tree

    def nearest(self, points: np.ndarray):
        """(distance [N], centre [N, 3]) of the nearest boundary cell centre."""
        d, i = self._kdtree().query(points)
        return d, self.centres[i]

    def box_nearest(self, points: np.ndarray):
        """(distance [N], nearest point [N, 3], cubes compared) of each point to the
        union of the boundary cells' cubes (exact; module docstring, "Nearest-boundary
        rows"): the first of :meth:`box_nearest_k`.  For points outside the obstacle
        region."""
        d, x, n = self.box_nearest_k(points, 1)
        return d[:, 0], x[:, 0], n

    def box_nearest_k(self, points: np.ndarray, k: int):
        """(distance [N, k], nearest point [N, k, 3], cubes compared) of each point to its
        ``k`` nearest boundary cubes, nearest first (inf and zeros past the last cube).
        Exact: the ``k`` nearest centres give ``k`` cubes within ``c_k − v/2`` (a cube holds
        the ball of radius ``v/2`` around its centre), and a cube that near has its centre
        within ``c_k + (½√3 − ½)·v``.  For points outside the obstacle region."""
        tree = self._kdtree()
        n, kk = len(points), min(int(k), len(self.centres))
        half = 0.5 * self.voxel
        ck, _ = tree.query(points, k=kk)
        ck = np.asarray(ck, float).reshape(n, kk)[:, -1]
        lists = tree.query_ball_point(points, ck + (SQRT3_2 - 0.5) * self.voxel + 1e-12)
        counts = np.fromiter((len(ix) for ix in lists), np.int64, n)
        idx = np.fromiter((i for ix in lists for i in ix), np.int64, int(counts.sum()))
        owner = np.repeat(np.arange(n), counts)
        C = self.centres[idx]
        X = np.clip(points[owner], C - half, C + half)
        dist = np.linalg.norm(points[owner] - X, axis=1)
        order = np.lexsort((dist, owner))
        owner, dist, X = owner[order], dist[order], X[order]
        rank = np.arange(owner.size) - np.searchsorted(owner, np.arange(n))[owner]
        keep = rank < k
        D = np.full((n, k), np.inf)
        XX = np.zeros((n, k, 3))
        D[owner[keep], rank[keep]] = dist[keep]
        XX[owner[keep], rank[keep]] = X[keep]
        return D, XX, int(idx.size)


__all__ = ["UnknownSpaceBarrier", "UnknownSpaceInfo", "obstacle_cells", "obstacle_mask"]
