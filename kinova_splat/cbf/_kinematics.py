"""Vectorised point Jacobians from Pinocchio's world-frame joint Jacobians.

After ``pin.computeJointJacobians`` (``RobotModel.update``), ``data.J`` [6, nv] holds, for
every dof, the spatial twist in the WORLD frame (linear part = velocity of the point at the
world origin).  The velocity of a point ``p`` rigidly attached to joint ``j`` is then
``Σ_k (v_k + ω_k × p) q̇_k`` over the dofs ``k`` that support ``j``.  Projecting on a
direction ``n`` gives ``nᵀ J_p = nᵀ J_v + (p × n)ᵀ J_ω`` (masked), which is all the
barriers need: no per-point Pinocchio calls.
"""

from __future__ import annotations

import numpy as np


def joint_transforms(robot) -> np.ndarray:
    """World poses [njoints, 4, 4] of every joint (``data.oMi``) after ``robot.update``."""
    return np.array([M.homogeneous for M in robot.data.oMi.tolist()])


def support_mask(robot, joint_ids) -> np.ndarray:
    """Boolean [k, nv]: dof ``c`` moves joint ``joint_ids[i]``."""
    m = robot.model
    mask = np.zeros((len(joint_ids), robot.nv), dtype=bool)
    for i, j in enumerate(joint_ids):
        for s in list(m.supports[int(j)])[1:]:
            jm = m.joints[s]
            mask[i, jm.idx_v : jm.idx_v + jm.nv] = True
    return mask


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise cross product of [k, 3] arrays (np.cross is slow on small arrays)."""
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    out[..., 0] = a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1]
    out[..., 1] = a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2]
    out[..., 2] = a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]
    return out


def projected_point_jacobians(
    J_world: np.ndarray, P: np.ndarray, N: np.ndarray, mask: np.ndarray
) -> np.ndarray:
    """Rows [k, nv]: ``n_iᵀ J_{p_i}`` for points ``P`` [k, 3], directions ``N`` [k, 3].

    ``J_world`` is ``data.J`` [6, nv]; ``mask`` [k, nv] from :func:`support_mask`.
    """
    return (N @ J_world[:3] + cross(P, N) @ J_world[3:]) * mask


def point_jacobians(J_world: np.ndarray, P: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """Translational Jacobians [k, 3, nv] of points ``P`` [k, 3] (see module docstring)."""
    Jv, Jw = J_world[:3], J_world[3:]  # [3, nv]
    # ω × p = −p × ω = −[p]× ω
    wxp = np.empty((P.shape[0], 3, Jw.shape[1]))
    wxp[:, 0] = Jw[1][None] * P[:, 2:3] - Jw[2][None] * P[:, 1:2]
    wxp[:, 1] = Jw[2][None] * P[:, 0:1] - Jw[0][None] * P[:, 2:3]
    wxp[:, 2] = Jw[0][None] * P[:, 1:2] - Jw[1][None] * P[:, 0:1]
    return (Jv[None] + wxp) * mask[:, None, :]
