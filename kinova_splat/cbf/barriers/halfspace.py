"""Known planar geometry as a barrier: the robot's spheres stay above each known plane.

The mounting surface (a scene's planes, e.g. the floor) is known before any observation,
unlike the rest of the scene, which only the Gaussian map knows.  For a plane with unit
normal ``n`` and offset ``d`` (points ``x`` with ``n·x = d``; the safe side is
``n·x > d``) the sphere clearances are ``ρ_s = n·p_s − d − r_s − margin`` and the row is
their log-sum-exp soft-min ``h = −(1/β) log Σ_s exp(−β ρ_s)`` (one smooth row per plane, as
the environment barrier; ``h ≤ min ρ``).  Spheres no input moves are ignored.

By configuration (``BarrierSpec("halfspace")``) the planes are the scene's
(:class:`~kinova_splat.cbf.registry.SceneInfo`); ``planes=[[normal, offset], ...]`` lists
them explicitly.

>>> from kinova_splat.robot.model import RobotModel
>>> from kinova_splat.cbf.interface import StepContext
>>> robot = RobotModel.gen3()
>>> b = HalfSpaceBarrier(robot, planes=[((0, 0, 1), 0.0)])
>>> float(b.compute(StepContext.at(robot, robot.configuration("home"))).h[0]) > 0.05
True
"""

from __future__ import annotations

import numpy as np

from kinova_splat._validate import as_array, check_scalar
from kinova_splat.cbf.barrier import Barrier, BarrierValue, ClassK
from kinova_splat.cbf.interface import StepContext
from kinova_splat.cbf.registry import register_barrier
from kinova_splat.errors import ParameterError, ShapeError


@register_barrier("halfspace")
class HalfSpaceBarrier(Barrier):
    """The robot's spheres on the positive side of each plane (see the module docstring)."""

    def __init__(
        self,
        robot,
        planes=(((0.0, 0.0, 1.0), 0.0),),
        margin: float = 0.01,
        beta: float = 300.0,
        alpha: ClassK | dict | None = None,
        buffer: float = 0.005,
        label: str | None = None,
    ):
        super().__init__(alpha, buffer=buffer, label=label)
        normals, offsets = [], []
        for k, plane in enumerate(planes):
            if len(plane) != 2:
                raise ShapeError(f"planes[{k}]: expected (normal [3], offset), got {plane!r}")
            n = as_array(f"planes[{k}] normal", plane[0], (3,))
            norm = float(np.linalg.norm(n))
            if norm < 1e-9:
                raise ParameterError(f"planes[{k}] normal: must be non-zero")
            # the plane n·x = d given with any |n|: unit normal n/|n|, offset d/|n| (as the
            # unknown-space row's plane rule reads it)
            normals.append(n / norm)
            offsets.append(float(plane[1]) / norm)
        self.normals = np.array(normals).reshape(-1, 3)
        self.offsets = np.array(offsets)
        self.beta = check_scalar("beta", beta, lo=0.0, lo_open=True)
        check_scalar("margin", margin, lo=0.0)
        self.radii = robot.spheres.radius + float(margin)
        self._moving = robot.spheres.moving
        self._bodies = robot.spheres.body[self._moving]
        self._names = tuple(f"halfspace[plane{k}]" for k in range(len(offsets)))

    @classmethod
    def from_spec(cls, robot, scene, planes="scene", **params) -> HalfSpaceBarrier:
        """``planes="scene"`` (default): the scene's known planes."""
        return cls(robot, planes=scene.resolve_planes(planes), **params)

    def n_rows(self) -> int:
        return len(self.offsets)

    def row_names(self) -> tuple[str, ...]:
        return self._names

    def step_bound(self, ctx: StepContext, value: BarrierValue) -> float | None:
        """The soft-min of 1-Lipschitz clearances is 1-Lipschitz in the sphere positions:
        ``h`` drops by at most the largest sphere displacement of one period."""
        bound = getattr(ctx.robot, "sphere_step_bound", None)
        return None if bound is None else float(np.max(bound(ctx.dt), initial=0.0))

    def compute(self, ctx: StepContext) -> BarrierValue:
        robot = ctx.robot
        P = robot.sphere_centers()[self._moving]  # [S, 3]
        radii = self.radii[self._moving]
        h = np.empty(self.n_rows())
        grad = np.empty((self.n_rows(), robot.nu))
        for k, (n, d) in enumerate(zip(self.normals, self.offsets)):
            rho = P @ n - d - radii
            m = rho.min()
            w = np.exp(-self.beta * (rho - m))
            tot = w.sum()
            h[k] = m - np.log(tot) / self.beta
            g = (w / tot)[:, None] * n[None, :]  # ∂h/∂p_s [S, 3]
            grad[k] = robot.point_rows(self._bodies, P, g).sum(axis=0)
        return BarrierValue(h, grad)
