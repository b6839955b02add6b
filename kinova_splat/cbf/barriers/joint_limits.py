"""Joint-position limits as barriers: ``q_max − q − m ≥ 0`` and ``q − q_min − m ≥ 0``.

Only joints with finite limits get rows (continuous joints have none: no ±inf ever reaches
the QP).  Velocity limits are not a barrier: the filter puts them in the QP's box bounds.
The rows are linear in ``q``, so with ``α(h) = γh`` and ``γ·dt ≤ 1`` the discrete plant
``q ← q + u·dt`` keeps them exactly (see :mod:`kinova_splat.cbf.barrier`).
"""

from __future__ import annotations

import numpy as np

from kinova_splat.cbf.barrier import Barrier, BarrierValue, ClassK
from kinova_splat.cbf.interface import StepContext
from kinova_splat.cbf.registry import register_barrier


@register_barrier("joint_limits")
class JointLimitBarrier(Barrier):
    """Upper and lower position limits of the limited joints.

    Needs a jointed robot: ``q``, ``q_lower``, ``q_upper``, ``limited``, ``joint_names``.

    >>> from kinova_splat.robot.model import RobotModel
    >>> robot = RobotModel.gen3()
    >>> JointLimitBarrier(robot).n_rows()   # joints 2, 4, 6 of the Gen3 are limited
    6
    """

    candidate_check = True
    next_state_check = False  # linear in q: the row is exact in discrete time (γ·dt ≤ 1)

    def __init__(self, robot, margin: float = 0.01, alpha: ClassK | dict | None = None, label=None):
        super().__init__(alpha, label=label)
        self.margin = float(margin)  # [rad]
        self.index = np.flatnonzero(robot.limited)
        self.lower = robot.q_lower[self.index] + self.margin
        self.upper = robot.q_upper[self.index] - self.margin
        k, nv = self.index.size, robot.nu
        self._grad = np.zeros((2 * k, nv))
        self._grad[np.arange(k), self.index] = -1.0  # d(upper − q)/dq
        self._grad[k + np.arange(k), self.index] = 1.0  # d(q − lower)/dq
        self._names = tuple(
            [f"joint_upper[{robot.joint_names[i]}]" for i in self.index]
            + [f"joint_lower[{robot.joint_names[i]}]" for i in self.index]
        )

    def n_rows(self) -> int:
        return 2 * self.index.size

    def step_bound(self, ctx: StepContext, value: BarrierValue) -> float | None:
        """None: the rows are linear in ``q``, exact in discrete time (no slow-down)."""
        return None

    def row_names(self) -> tuple[str, ...]:
        return self._names

    def compute(self, ctx: StepContext) -> BarrierValue:
        q = ctx.robot.q[self.index]
        return BarrierValue(np.concatenate([self.upper - q, q - self.lower]), self._grad.copy())
