"""The risk-aware Gaussian-splat barrier (paper §III-A), for every sphere of the arm.

For collision sphere ``s`` (centre ``p_s(q)``, radius ``r_s`` + ``margin``) and Gaussian ``i``
(mean ``μ_i``, ``σ_i² = λ_max(Σ_i)``), the distance is modelled as ``N(‖μ_i − p_s‖, σ_i²)`` and
its lower-tail AV@R is closed form (:func:`avar_factor`)::

    ρ_si = ‖μ_i − p_s‖ − c_ε σ_i − r_s,      c_ε = φ(Φ⁻¹(ε)) / ε

The composite barrier is the log-sum-exp soft-min over every pair (one smooth hard row)::

    h = −(1/β) log Σ_{s,i} exp(−β ρ_si),     min ρ − ln(M)/β ≤ h ≤ min ρ

and ``∂h/∂q = Σ_s g_sᵀ J_s`` with ``g_s = Σ_i w_si n_si`` (softmax weights ``w``, unit vectors
``n_si = (p_s − μ_i)/‖p_s − μ_i‖``, sphere Jacobians ``J_s``).  ``mode="per_sphere"`` gives one
row per sphere (soft-min over that sphere's Gaussians) instead; spheres whose nearest
clearance exceeds ``activation`` get an inactive padding row.

Pruning and its error bound
---------------------------
Only pairs with ``ρ_si ≤ ρ_min + Δ`` are summed (found with :class:`GaussianGridIndex`).  Each
dropped term is ``< e^{−βΔ}`` relative to the largest one, so with ``M_far ≤ S·N`` dropped
terms the summed value ``h_kept`` satisfies ``h ≤ h_kept ≤ h + ε``,
``ε = (1/β) log(1 + M_far e^{−βΔ})``.  The barrier reports ``h_kept − ε`` (with ``M_far = S·N``),
a lower bound on the exact ``h`` within ``ε`` of it, so pruning never makes the row less
conservative.  ``Δ`` is chosen from ``prune_tol``: ``ε ≤ prune_tol``.

>>> import numpy as np
>>> from kinova_splat.robot.model import RobotModel
>>> from kinova_splat.splat.gaussian_map import GaussianMap
>>> robot = RobotModel.gen3(); robot.update(robot.configuration("home"))
>>> g = GaussianMap.from_arrays(np.array([[0.6, 0.0, 0.5]]), np.full((1, 3), 0.01),
...                             np.full((1, 3), 0.5), np.full(1, 0.9))
>>> bar = EnvironmentBarrier(robot, g)
>>> v = bar.compute(robot); v.h.shape, v.grad.shape
((1,), (1, 7))
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.special import logsumexp
from scipy.stats import norm

from kinova_splat.cbf._kinematics import (
    cross,
    joint_transforms,
    projected_point_jacobians,
    support_mask,
)
from kinova_splat.cbf.barrier import Barrier, BarrierValue, ClassK
from kinova_splat.cbf.spatial_index import GaussianGridIndex
from kinova_splat.errors import ShapeError, UnknownNameError


def avar_factor(epsilon: float) -> float:
    """``c_ε = φ(Φ⁻¹(ε)) / ε``: AV@R_ε of N(m, σ²) (lower tail) is ``m − c_ε σ``."""
    if not 0.0 < epsilon < 1.0:
        raise ShapeError(f"epsilon must lie in (0, 1), got {epsilon}")
    return float(norm.pdf(norm.ppf(epsilon)) / epsilon)


def prune_delta(beta: float, n_terms: int, tol: float) -> float:
    """Smallest cut ``Δ`` with ``(1/β) log(1 + n_terms e^{−βΔ}) ≤ tol``."""
    return float(np.log(max(n_terms, 1) / np.expm1(beta * tol)) / beta) if n_terms else 0.0


def prune_bound(beta: float, n_far: int, delta: float) -> float:
    """``(1/β) log(1 + n_far e^{−βΔ})``: the most pruning can raise the soft-min."""
    return float(np.log1p(n_far * np.exp(-beta * delta)) / beta)


def composite_reference(centers, radii, means, sigmas, c_eps: float, beta: float):
    """Unpruned composite ``h`` and ``∂h/∂p_s`` [S, 3] by brute force (the slow reference)."""
    diff = centers[:, None, :] - means[None, :, :]  # [S, N, 3]
    d = np.linalg.norm(diff, axis=2)
    rho = d - c_eps * sigmas[None, :] - radii[:, None]
    h = -logsumexp(-beta * rho) / beta
    w = np.exp(-beta * (rho - h))  # softmax weights, sum to 1
    g = np.einsum("sn,snk->sk", w / np.maximum(d, 1e-12), diff)
    return float(h), g, rho


@dataclass(frozen=True)
class EnvironmentInfo:
    """Diagnostics of the last :meth:`EnvironmentBarrier.compute`."""

    min_rho: float  # exact min clearance ρ over all pairs [m] (margin included)
    per_sphere_min: np.ndarray  # [S] (inf where pruned)
    n_terms: int  # pairs summed
    prune_error_bound: float  # ε subtracted from h [m]
    delta: float  # cut Δ [m]


class EnvironmentBarrier(Barrier):
    """AV@R soft-min clearance of the arm's spheres to a :class:`GaussianMap`.

    Parameters: ``epsilon`` (AV@R level), ``beta`` [1/m], ``margin`` [m] added to every sphere
    radius, ``buffer`` [m] sampled-data buffer of the row (see :mod:`.barrier`), ``mode``
    ``"composite"`` (one row) or ``"per_sphere"``, ``prune_tol`` [m] (pruning error bound),
    ``activation`` [m] (per-sphere mode only), ``cell`` [m] (voxel size of the index).
    """

    name = "environment"

    def __init__(
        self,
        robot,
        gaussian_map,
        epsilon: float = 0.3,
        beta: float = 300.0,
        margin: float = 0.01,
        mode: str = "composite",
        prune_tol: float = 1e-4,
        activation: float = 0.3,
        cell: float = 0.04,
        alpha: ClassK | None = None,
        buffer: float = 0.01,
    ):
        super().__init__(alpha, buffer=buffer)
        if mode not in ("composite", "per_sphere"):
            raise UnknownNameError(f"unknown mode {mode!r}; use 'composite' or 'per_sphere'")
        self.mode = mode
        self.epsilon, self.beta = float(epsilon), float(beta)
        self.c_eps = avar_factor(self.epsilon)
        self.margin = float(margin)
        self.prune_tol = float(prune_tol)
        self.activation = float(activation)
        sp = robot.spheres
        self.radii = sp.radius + self.margin  # [S]
        self.n_spheres = self.radii.size
        self._joint_ids = sp.joint_id
        self._offsets = sp.offset
        self._mask = support_mask(robot, sp.joint_id)
        self._order = np.arange(self.n_spheres, dtype=np.int64)
        self._valid = np.ones(self.n_rows(), dtype=bool)
        self.info: EnvironmentInfo | None = None
        self.index = GaussianGridIndex(
            gaussian_map.means, self.c_eps * gaussian_map.max_sigma(), cell=cell
        )
        self._set_delta()

    # ------------------------------------------------------------------ map updates
    def _set_delta(self) -> None:
        n_terms = self.n_spheres * len(self.index) if self.mode == "composite" else len(self.index)
        self._n_far = n_terms
        self.delta = prune_delta(self.beta, n_terms, self.prune_tol)
        self.prune_error = prune_bound(self.beta, n_terms, self.delta) if n_terms else 0.0

    def add_gaussians(self, gaussian_map) -> None:
        """Append Gaussians (no full index rebuild unless the append buffer is large)."""
        self.index.append(gaussian_map.means, self.c_eps * gaussian_map.max_sigma())
        self._set_delta()

    def set_map(self, gaussian_map) -> None:
        """Replace the map (full index rebuild: use after Gaussians moved or were pruned)."""
        self.index = GaussianGridIndex(
            gaussian_map.means, self.c_eps * gaussian_map.max_sigma(), cell=self.index.cell
        )
        self._set_delta()

    # ------------------------------------------------------------------ barrier
    def n_rows(self) -> int:
        return 1 if self.mode == "composite" else self.n_spheres

    def row_names(self) -> tuple[str, ...]:
        return (
            ("environment",)
            if self.mode == "composite"
            else tuple(f"environment[sphere {s}]" for s in range(self.n_spheres))
        )

    def valid_rows(self):
        return self._valid

    def sphere_centers(self, robot) -> np.ndarray:
        """World centres [S, 3] of the spheres at the robot's current state."""
        T = joint_transforms(robot)[self._joint_ids]  # [S, 4, 4]
        return (T[:, :3, :3] @ self._offsets[:, :, None])[:, :, 0] + T[:, :3, 3]

    def compute(self, robot) -> BarrierValue:
        P = self.sphere_centers(robot)
        return self.compute_at(P, robot.data.J)

    def compute_at(self, P: np.ndarray, J_world: np.ndarray) -> BarrierValue:
        """Barrier at sphere centres ``P`` [S, 3] with Pinocchio's ``data.J`` [6, nv]."""
        nv = J_world.shape[1]
        if len(self.index) == 0:
            self._valid[:] = False
            self.info = EnvironmentInfo(np.inf, np.full(self.n_spheres, np.inf), 0, 0.0, self.delta)
            return BarrierValue(np.full(self.n_rows(), np.inf), np.zeros((self.n_rows(), nv)))
        if self.mode == "composite":
            U, S, G, cnt, smin = self.index.composite(P, self.radii, self.delta, self.beta)
            tot = S.sum()
            h = U - np.log(tot) / self.beta - self.prune_error
            g = G / tot  # [S, 3] = ∂h/∂p_s
            grad = (g @ J_world[:3] + cross(P, g) @ J_world[3:]) * self._mask
            self._valid[:] = True
            self.info = EnvironmentInfo(
                float(smin.min()), smin, int(cnt.sum()), self.prune_error, self.delta
            )
            return BarrierValue(np.array([h]), grad.sum(axis=0)[None, :])
        best = self.index.nearest(P, self.radii, self.delta, self.activation, True, self._order)
        # visit the closest spheres first next time (tighter running minimum, earlier stops)
        self._order = np.argsort(best, kind="stable").astype(np.int64)
        finite = np.isfinite(best)
        S, G, cnt = self.index.accumulate(P, self.radii, best, self.delta, self.beta)
        h = np.full(self.n_spheres, np.inf)
        g = np.zeros((self.n_spheres, 3))
        h[finite] = best[finite] - np.log(S[finite]) / self.beta - self.prune_error
        g[finite] = G[finite] / S[finite, None]
        grad = projected_point_jacobians(J_world, P, g, self._mask)
        self._valid[:] = finite
        m = float(best[finite].min()) if finite.any() else np.inf
        self.info = EnvironmentInfo(m, best, int(cnt.sum()), self.prune_error, self.delta)
        return BarrierValue(h, grad)

    def reference(self, robot, gaussian_map) -> float:
        """Unpruned composite ``h`` by brute force over every pair (slow; for tests)."""
        P = self.sphere_centers(robot)
        h, _, _ = composite_reference(
            P, self.radii, gaussian_map.means, gaussian_map.max_sigma(), self.c_eps, self.beta
        )
        return h


__all__ = [
    "EnvironmentBarrier",
    "EnvironmentInfo",
    "avar_factor",
    "composite_reference",
    "prune_bound",
    "prune_delta",
]
