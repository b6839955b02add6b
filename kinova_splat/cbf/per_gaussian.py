"""Baseline for comparison only: one CBF row per nearby (sphere, Gaussian) pair.

This is the SAFER-Splat design (one constraint per nearby Gaussian) transplanted to the arm,
with the same per-pair clearance as the composite barrier,
``ρ_si = ‖μ_i − p_s‖ − c_ε σ_i − r_s``, so that a comparison isolates the cost of
"one row per Gaussian" against the one-row soft-min of
:class:`~kinova_splat.cbf.environment.EnvironmentBarrier`.  SAFER-Splat itself uses a
ball-to-ellipsoid distance, ``h = d² − r²``, a second-order CBF and Clarabel; those are not
reproduced.  Every pair with ``ρ ≤ activation`` gets a row (found with a SciPy KD-tree over
the means), so the number of rows, and the QP size, changes from step to step.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from kinova_splat.cbf._kinematics import joint_transforms, projected_point_jacobians, support_mask
from kinova_splat.cbf.barrier import Barrier, BarrierValue, ClassK
from kinova_splat.cbf.environment import avar_factor


class PerGaussianBarrier(Barrier):
    """One row ``ρ_si ≥ 0`` per pair within ``activation`` [m] (variable row count)."""

    name = "per_gaussian"

    def __init__(
        self,
        robot,
        gaussian_map,
        epsilon: float = 0.3,
        margin: float = 0.01,
        activation: float = 0.1,
        alpha: ClassK | None = None,
        buffer: float = 0.01,
    ):
        super().__init__(alpha, buffer=buffer)
        self.c_eps = avar_factor(epsilon)
        self.means = np.asarray(gaussian_map.means)
        self.cs = self.c_eps * gaussian_map.max_sigma()
        self.tree = cKDTree(self.means)
        self.radii = robot.spheres.radius + float(margin)
        self.activation = float(activation)
        self._joint_ids = robot.spheres.joint_id
        self._offsets = robot.spheres.offset
        self._mask = support_mask(robot, robot.spheres.joint_id)
        self._m = 0

    def n_rows(self) -> int:
        return self._m

    def row_names(self) -> tuple[str, ...]:
        return tuple(f"gaussian[{i}]" for i in range(self._m))

    def compute(self, robot) -> BarrierValue:
        T = joint_transforms(robot)[self._joint_ids]
        P = (T[:, :3, :3] @ self._offsets[:, :, None])[:, :, 0] + T[:, :3, 3]  # [S, 3]
        reach = self.activation + self.radii + (self.cs.max() if self.cs.size else 0.0)
        lists = self.tree.query_ball_point(P, reach)
        s_idx = np.repeat(np.arange(P.shape[0]), [len(x) for x in lists])
        g_idx = np.fromiter((i for x in lists for i in x), dtype=np.int64, count=s_idx.size)
        diff = P[s_idx] - self.means[g_idx]
        d = np.linalg.norm(diff, axis=1)
        rho = d - self.cs[g_idx] - self.radii[s_idx]
        keep = rho <= self.activation
        s_idx, diff, d, rho = s_idx[keep], diff[keep], d[keep], rho[keep]
        n = diff / np.maximum(d, 1e-12)[:, None]
        grad = projected_point_jacobians(robot.data.J, P[s_idx], n, self._mask[s_idx])
        self._m = rho.size
        return BarrierValue(rho, grad)
