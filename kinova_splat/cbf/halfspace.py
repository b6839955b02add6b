"""Known planar geometry as a barrier: the arm's spheres stay above a plane.

The mounting surface (a scene's planes, e.g. the floor) is known before any observation,
unlike the rest of the scene, which only the Gaussian map knows.  For a plane with unit
normal ``n`` and offset ``d`` (points ``x`` with ``n·x = d``; the safe side is
``n·x > d``) the sphere clearances are ``ρ_s = n·p_s − d − r_s − margin`` and the barrier
is their log-sum-exp soft-min ``h = −(1/β) log Σ_s exp(−β ρ_s)`` (one smooth row, as the
environment barrier; ``h ≤ min ρ``).  Spheres of links no joint moves are ignored.

>>> from kinova_splat.robot.model import RobotModel
>>> robot = RobotModel.gen3(); robot.update(robot.configuration("home"))
>>> b = HalfSpaceBarrier(robot, normal=(0, 0, 1), offset=0.0)
>>> float(b.compute(robot).h[0]) > 0.05
True
"""

from __future__ import annotations

import numpy as np

from kinova_splat._validate import as_array
from kinova_splat.cbf._kinematics import cross, joint_transforms, support_mask
from kinova_splat.cbf.barrier import Barrier, BarrierValue, ClassK
from kinova_splat.errors import ShapeError


class HalfSpaceBarrier(Barrier):
    """The robot's barrier spheres on the positive side of a plane (see the module docstring)."""

    name = "halfspace"

    def __init__(
        self,
        robot,
        normal=(0.0, 0.0, 1.0),
        offset: float = 0.0,
        margin: float = 0.01,
        beta: float = 300.0,
        alpha: ClassK | None = None,
        buffer: float = 0.005,
        label: str = "plane",
    ):
        super().__init__(alpha, buffer=buffer)
        n = as_array("normal", normal, (3,))
        if np.linalg.norm(n) < 1e-9:
            raise ShapeError("normal: must be non-zero")
        self.normal = n / np.linalg.norm(n)
        self.offset = float(offset)
        self.beta = float(beta)
        sp = robot.spheres
        self.radii = sp.radius + float(margin)
        self._joint_ids, self._offsets = sp.joint_id, sp.offset
        self._mask = support_mask(robot, sp.joint_id)
        self._names = (f"halfspace[{label}]",)

    def n_rows(self) -> int:
        return 1

    def row_names(self) -> tuple[str, ...]:
        return self._names

    def compute(self, robot) -> BarrierValue:
        T = joint_transforms(robot)[self._joint_ids]
        P = (T[:, :3, :3] @ self._offsets[:, :, None])[:, :, 0] + T[:, :3, 3]  # [S, 3]
        rho = P @ self.normal - self.offset - self.radii
        moving = self._mask.any(axis=1)
        rho, P = rho[moving], P[moving]
        m = rho.min()
        w = np.exp(-self.beta * (rho - m))
        tot = w.sum()
        h = m - np.log(tot) / self.beta
        g = (w / tot)[:, None] * self.normal[None, :]  # ∂h/∂p_s [S, 3]
        # data.J [6, nv]: each joint's spatial velocity at the world origin, so a point p moves
        # with J_v + J_ω × p and g·(J_v + J_ω × p) = g·J_v + (p × g)·J_ω (supporting joints only)
        J = robot.data.J
        grad = (g @ J[:3] + cross(P, g) @ J[3:]) * self._mask[moving]
        return BarrierValue(np.array([h]), grad.sum(axis=0)[None, :])
