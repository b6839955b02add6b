"""Singularity barrier: manipulability of the camera frame above a tolerance.

``h(q) = √det(J Jᵀ) − tol`` with ``J`` the 6×nv camera-frame Jacobian (world-aligned).
Its gradient uses ``∂m/∂q_k = m · tr((J Jᵀ)⁻¹ (∂J/∂q_k) Jᵀ)`` and the closed-form derivative
of the geometric Jacobian of a chain of revolute joints: with joint axes ``z_j`` and origins
``o_j`` (world) and the frame origin ``p``, column ``j`` is ``[z_j × (p − o_j); z_j]`` and

* for ``k ≤ j`` (joint k moves joint j): ``∂J_j/∂q_k = [z_k × (z_j × (p − o_j)); z_k × z_j]``
* for ``k > j``: ``∂J_j/∂q_k = [z_j × (z_k × (p − o_k)); 0]``.

This holds for revolute joints in one serial chain, which :class:`SingularityBarrier`
checks at construction.
"""

from __future__ import annotations

from typing import cast

import numba as nb
import numpy as np

from kinova_splat.cbf.barrier import Barrier, BarrierValue, ClassK
from kinova_splat.cbf.interface import ArmState, StepContext
from kinova_splat.cbf.registry import register_barrier
from kinova_splat.errors import KinovaSplatError


@register_barrier("singularity")
class SingularityBarrier(Barrier):
    """``√det(J Jᵀ) − tol ≥ 0`` for a frame (default: the robot's camera frame).

    Needs an arm on Pinocchio: ``model`` (for the chain check) and ``frame_jacobian``.
    """

    def __init__(
        self,
        robot,
        tol: float = 1e-3,
        frame: str | None = None,
        alpha: ClassK | dict | None = None,
        label: str | None = None,
    ):
        super().__init__(alpha, label=label)
        self.tol = float(tol)
        self.frame = frame or robot.camera_frame
        self._fid = robot.frame_id(self.frame)
        m = robot.model
        jid = m.frames[self._fid].parentJoint
        chain = list(m.supports[jid])[1:]  # joints from the base to the frame's joint
        for j in chain:
            if m.joints[j].nv != 1 or not m.joints[j].shortname().startswith("JointModelR"):
                raise KinovaSplatError(
                    f"SingularityBarrier supports revolute chains only; joint {m.names[j]} is "
                    f"{m.joints[j].shortname()}"
                )
        self._chain = np.array(chain)
        self._cols = np.array([m.joints[j].idx_v for j in chain])

    def n_rows(self) -> int:
        return 1

    def step_bound(self, ctx: StepContext, value: BarrierValue) -> float | None:
        """First order only (not a proof): ``2 · Σ_i |∂h/∂q_i| v_max,i dt``."""
        lo, hi = ctx.robot.control_bounds()
        return float(2.0 * np.abs(value.grad[0]) @ np.maximum(-lo, hi) * ctx.dt)

    def compute(self, ctx: StepContext) -> BarrierValue:
        robot = cast(ArmState, ctx.robot)
        J = robot.frame_jacobian(self._fid, reference="world")  # [6, nv] LOCAL_WORLD_ALIGNED
        man, g = _manipulability_grad(np.ascontiguousarray(J[:, self._cols]))
        grad = np.zeros((1, robot.nu))
        grad[0, self._cols] = g
        return BarrierValue(np.array([man - self.tol]), grad)


@nb.njit(cache=True)
def _manipulability_grad(Jc):
    """``m = √det(J Jᵀ)`` and ``∂m/∂q`` [n] of a revolute chain (see the module docstring)."""
    n = Jc.shape[1]
    A = Jc @ Jc.T
    det = np.linalg.det(A)
    man = np.sqrt(max(det, 0.0))
    g = np.zeros(n)
    if man <= 0.0:
        return man, g
    X = np.linalg.solve(A, Jc)  # A⁻¹ J [6, n]; ∂m/∂q_k = m Σ_ab X_ab (∂J/∂q_k)_ab
    for k in range(n):
        zk = Jc[3:, k]
        vk = Jc[:3, k]  # z_k × (p − o_k)
        acc = 0.0
        for j in range(n):
            zj = Jc[3:, j]
            if k <= j:
                vj = Jc[:3, j]
                lin0 = zk[1] * vj[2] - zk[2] * vj[1]
                lin1 = zk[2] * vj[0] - zk[0] * vj[2]
                lin2 = zk[0] * vj[1] - zk[1] * vj[0]
                ang0 = zk[1] * zj[2] - zk[2] * zj[1]
                ang1 = zk[2] * zj[0] - zk[0] * zj[2]
                ang2 = zk[0] * zj[1] - zk[1] * zj[0]
                acc += X[0, j] * lin0 + X[1, j] * lin1 + X[2, j] * lin2
                acc += X[3, j] * ang0 + X[4, j] * ang1 + X[5, j] * ang2
            else:
                lin0 = zj[1] * vk[2] - zj[2] * vk[1]
                lin1 = zj[2] * vk[0] - zj[0] * vk[2]
                lin2 = zj[0] * vk[1] - zj[1] * vk[0]
                acc += X[0, j] * lin0 + X[1, j] * lin1 + X[2, j] * lin2
        g[k] = man * acc
    return man, g
