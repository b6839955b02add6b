"""Baseline for comparison only: one CBF row per nearby (sphere, Gaussian) pair.

This is the SAFER-Splat design (one constraint per nearby Gaussian) transplanted to the arm,
with the same per-pair clearance as the composite barrier,
``ρ_si = ‖μ_i − p_s‖ − c_ε σ_i − r_s``, so that a comparison isolates the cost of
"one row per Gaussian" against the one-row soft-min of
:class:`~kinova_splat.cbf.barriers.environment.EnvironmentBarrier`.  SAFER-Splat itself uses a
ball-to-ellipsoid distance, ``h = d² − r²``, a second-order CBF and Clarabel; those are not
reproduced.  Every pair with ``ρ ≤ activation`` gets a row (found with a SciPy KD-tree over
the means, the map view's shared tree), so the number of rows, and the QP size, changes from
step to step.
"""

from __future__ import annotations

import numpy as np

from kinova_splat.cbf.barrier import Barrier, BarrierValue, ClassK
from kinova_splat.cbf.barriers.environment import avar_factor
from kinova_splat.cbf.interface import StepContext
from kinova_splat.cbf.registry import register_barrier


@register_barrier("per_gaussian")
class PerGaussianBarrier(Barrier):
    """One row ``ρ_si ≥ 0`` per pair within ``activation`` [m] (variable row count)."""

    next_state_check = False  # rows are re-selected every step: no row-by-row comparison

    def __init__(
        self,
        robot,
        epsilon: float = 0.3,
        margin: float = 0.01,
        activation: float = 0.1,
        alpha: ClassK | dict | None = None,
        buffer: float = 0.01,
        label: str | None = None,
    ):
        super().__init__(alpha, buffer=buffer, label=label)
        self.c_eps = avar_factor(epsilon)
        self.radii = robot.spheres.radius + float(margin)
        self.activation = float(activation)
        self._bodies = robot.spheres.body
        self._m = 0

    def n_rows(self) -> int:
        return self._m

    def row_names(self) -> tuple[str, ...]:
        return tuple(f"gaussian[{i}]" for i in range(self._m))

    def step_bound(self, ctx: StepContext, value: BarrierValue) -> float | None:
        """The soft-min of 1-Lipschitz clearances is 1-Lipschitz in the sphere positions:
        ``h`` drops by at most the largest sphere displacement of one period."""
        bound = getattr(ctx.robot, "sphere_step_bound", None)
        return None if bound is None else float(np.max(bound(ctx.dt), initial=0.0))

    def compute(self, ctx: StepContext) -> BarrierValue:
        robot, world = ctx.robot, ctx.world
        P = robot.sphere_centers()  # [S, 3]
        tree = world.kdtree()
        if tree is None:
            self._m = 0
            return BarrierValue(np.zeros(0), np.zeros((0, robot.nu)))
        means = world.gmap.means
        cs = self.c_eps * world.max_sigma()
        reach = self.activation + self.radii + cs.max()
        lists = tree.query_ball_point(P, reach)
        s_idx = np.repeat(np.arange(P.shape[0]), [len(x) for x in lists])
        g_idx = np.fromiter((i for x in lists for i in x), dtype=np.int64, count=s_idx.size)
        diff = P[s_idx] - means[g_idx]
        d = np.linalg.norm(diff, axis=1)
        rho = d - cs[g_idx] - self.radii[s_idx]
        keep = rho <= self.activation
        s_idx, diff, d, rho = s_idx[keep], diff[keep], d[keep], rho[keep]
        n = diff / np.maximum(d, 1e-12)[:, None]
        grad = robot.point_rows(self._bodies[s_idx], P[s_idx], n)
        self._m = rho.size
        return BarrierValue(rho, grad)
