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

so the reported ``h`` is a lower bound on the exact soft-min over ALL obstacle cells, within
``ε`` of it (``h ≤ h_exact ≤ h + 2ε``, the second ``ε`` being the most the pruned terms can
weigh).  No restriction of the obstacle cells is made beyond the pruning of the index:
every obstacle cell of the grid is in the index (the kernel only visits the voxels near
the spheres, so its cost does not grow with the unknown volume far away).

Spheres no input moves are left out (as the half-space barrier does).  The gradient is
``Σ_s g_sᵀ J_s`` with ``g_s = ∂h/∂p_s`` from the kernel (``robot.point_rows``).

The index is built once per map version and grid state (``world.shared``): the controller
integrates a frame into the grid before it calls ``world.update(...)``, so every new map
version rebuilds it; marking known-free space bumps the grid's ``known_revision``, which
is part of the cache key.  **Change the grid, then update the map view.**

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

import numpy as np

from kinova_splat._validate import as_array
from kinova_splat.cbf.barrier import Barrier, BarrierValue, ClassK, Diagnostics
from kinova_splat.cbf.barriers.environment import prune_bound, prune_delta
from kinova_splat.cbf.interface import MapView, StepContext
from kinova_splat.cbf.registry import register_barrier
from kinova_splat.cbf.spatial_index import GaussianGridIndex
from kinova_splat.errors import ShapeError
from kinova_splat.splat.mapping.occupancy import FREE

SQRT3_2 = 0.5 * np.sqrt(3.0)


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


def obstacle_cells(
    grid, normals: np.ndarray, offsets: np.ndarray, outside: bool = True
) -> np.ndarray:
    """Centres [N, 3] of the obstacle cells of ``grid`` (see the module docstring).

    UNKNOWN or OCCUPIED voxels (and, with ``outside``, a one-voxel shell around the box),
    less those entirely on the non-safe side of a plane ``(normals [P, 3] unit, offsets)``.
    """
    v = grid.voxel
    obst = grid.state() != FREE
    lower = np.asarray(grid.lower, float)
    if outside:
        obst = np.pad(obst, 1, constant_values=True)
        lower = lower - v
    idx = np.argwhere(obst)
    c = lower + (idx + 0.5) * v
    if len(normals):
        # the voxel's corner farthest along n is c + (v/2)·sign(n): below the plane iff ≤ d
        top = c @ normals.T + 0.5 * v * np.abs(normals).sum(axis=1)[None, :]
        c = c[~np.any(top <= offsets[None, :], axis=1)]
    return np.ascontiguousarray(c)


@dataclass(frozen=True)
class UnknownSpaceInfo(Diagnostics):
    """Diagnostics of one :meth:`UnknownSpaceBarrier.compute`."""

    min_rho: float  # exact min clearance ρ over all pairs [m] (margin and ½√3·v included)
    per_sphere_min: np.ndarray  # [S] per moving sphere (inf where above the pruning cut)
    n_terms: int  # pairs summed
    n_cells: int  # obstacle cells in the index
    prune_error_bound: float  # ε subtracted from h [m]
    delta: float  # cut Δ [m]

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

    Parameters: ``beta`` [1/m], ``margin`` [m] added to every sphere radius, ``buffer`` [m]
    sampled-data buffer of the row, ``prune_tol`` [m] (pruning error bound), ``planes``
    (known planes ``[(normal, offset), ...]``, safe side ``n·x > offset``; by configuration
    the scene's), ``outside`` (a shell of obstacle cells around the grid box), ``cell`` [m]
    (voxel size of the index; None: twice the grid's voxel).  Inactive without a grid.
    """

    candidate_check = True
    spec_params = (
        "beta",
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
    ):
        super().__init__(alpha, buffer=buffer, label=label)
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
        self.delta = 0.0
        self.prune_error = 0.0

    @classmethod
    def from_spec(cls, robot, scene, planes="scene", **params) -> UnknownSpaceBarrier:
        """``planes="scene"`` (default): the scene's known planes (``SceneInfo.planes``)."""
        return cls(robot, planes=scene.resolve_planes(planes), **params)

    # ------------------------------------------------------------------ map updates
    def cells_of(self, grid) -> np.ndarray:
        """Centres [N, 3] of this barrier's obstacle cells of ``grid``."""
        return obstacle_cells(grid, self.normals, self.offsets, self.outside)

    def index_of(self, world: MapView, grid) -> GaussianGridIndex:
        """The index over the obstacle-cell centres (per-point offset ``½√3·v``), built once
        per map version and grid state and shared by barriers with the same parameters."""
        cell = 2.0 * grid.voxel if self.cell is None else self.cell
        key = (
            "unknown_space_cells",
            id(grid),
            getattr(grid, "known_revision", 0),
            self.outside,
            cell,
            self.normals.tobytes(),
            self.offsets.tobytes(),
        )

        def build() -> GaussianGridIndex:
            c = self.cells_of(grid)
            return GaussianGridIndex(c, np.full(len(c), SQRT3_2 * grid.voxel), cell=cell)

        return world.shared(key, build)

    def _refresh(self, world: MapView, grid) -> GaussianGridIndex:
        key = (id(world), world.version, id(grid), getattr(grid, "known_revision", 0))
        if key != self._version or self.index is None:
            self.index = self.index_of(world, grid)
            n_terms = self.n_spheres * len(self.index)
            self.delta = prune_delta(self.beta, n_terms, self.prune_tol)
            self.prune_error = prune_bound(self.beta, n_terms, self.delta) if n_terms else 0.0
            self._version = key
        return self.index

    # ------------------------------------------------------------------ barrier
    def n_rows(self) -> int:
        return 1

    def row_names(self) -> tuple[str, ...]:
        return ("unknown_space",)

    def _inactive(self, nu: int, n_cells: int) -> BarrierValue:
        info = UnknownSpaceInfo(
            np.inf, np.full(self.n_spheres, np.inf), 0, n_cells, 0.0, self.delta
        )
        return BarrierValue(np.full(1, np.inf), np.zeros((1, nu)), np.zeros(1, bool), info=info)

    def step_bound(self, ctx: StepContext, value: BarrierValue) -> float | None:
        """The soft-min of 1-Lipschitz clearances is 1-Lipschitz in the sphere positions:
        ``h`` drops by at most the largest sphere displacement of one period."""
        bound = getattr(ctx.robot, "sphere_step_bound", None)
        return None if bound is None else float(np.max(bound(ctx.dt), initial=0.0))

    def compute(self, ctx: StepContext) -> BarrierValue:
        robot = ctx.robot
        grid = ctx.world.occupancy
        if grid is None or self.n_spheres == 0:
            return self._inactive(robot.nu, 0)
        index = self._refresh(ctx.world, grid)
        if len(index) == 0:
            return self._inactive(robot.nu, 0)
        P = np.ascontiguousarray(robot.sphere_centers()[self._moving])
        U, S, G, cnt, smin = index.composite(P, self.radii, self.delta, self.beta)
        tot = S.sum()
        h = U - np.log(tot) / self.beta - self.prune_error
        g = G / tot  # [S, 3] = ∂h/∂p_s
        grad = robot.point_rows(self._bodies, P, g).sum(axis=0)
        info = UnknownSpaceInfo(
            float(smin.min()), smin, int(cnt.sum()), len(index), self.prune_error, self.delta
        )
        return BarrierValue(np.array([h]), grad[None, :], np.ones(1, dtype=bool), info=info)


__all__ = ["UnknownSpaceBarrier", "UnknownSpaceInfo", "obstacle_cells"]
