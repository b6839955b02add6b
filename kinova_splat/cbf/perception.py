"""The active-perception barrier (paper §III-B): information gain near the predicted path.

Trajectory mask
---------------
:class:`TrajectoryMask` rolls the nominal command out over a short horizon,
``q_τ = q + τ·dt·u_ref`` (τ = 0..H, position limits clipped), takes the camera-frame
positions ``p̄_τ`` and gives each a radius

    r_τ = r_min + β₁ exp(−β₂ min_i ρ_i(p̄_τ)),   ρ_i(p) = ‖μ_i − p‖ − c_ε σ_i − r_rob

(the AV@R clearance of the environment barrier, ``σ_i = max scale``; the minimum is
taken over the ``k`` nearest means).  The masked set is every Gaussian whose mean lies
in the union of the balls ``B(p̄_τ, r_τ)`` — larger where the path runs close to the map.

Barrier
-------
``h_p(q) = EIG(q) − I_c``, the expected information gain of the current wrist view
about the masked Gaussians minus a threshold.  The EIG here is FisherRF's
``Σ_j H_obs[j] / (H_prior[j] + λ)`` restricted to the **appearance parameters** (colour
and opacity) of the masked Gaussians, over RGB and depth (see
:mod:`kinova_splat.splat.eig_grad`): their observed Fisher information is a function of
the compositing weights alone, which is what makes an exact, first-order (reverse
mode) camera-pose gradient possible; the geometry parameters would need image-space
second derivatives.  The FisherRF *selector* scores views with all parameters.

``∂h_p/∂q = (∂EIG/∂ξ) · J_cam(q)`` with ``ξ`` the camera twist (right perturbation,
camera frame) and ``J_cam`` Pinocchio's LOCAL Jacobian of the camera frame.
``gradient="fd"`` instead differentiates ``h_p`` by central finite differences over the
joints (the paper's approach; ``2·nv`` EIG evaluations), for comparison and tests.
The map, the prior and the mask are held fixed during one control step.

The row is soft: ``∇h_pᵀ u + δ_p ≥ −γ_p h_p`` with slack cost ``½ ξ_k δ_p²`` (see
:class:`~kinova_splat.cbf.slack.SlackWeight`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from kinova_splat.cbf.barrier import Barrier, BarrierValue, ClassK
from kinova_splat.cbf.environment import avar_factor
from kinova_splat.errors import KinovaSplatError, UnknownNameError
from kinova_splat.splat.gaussian_map import GaussianMap


@dataclass
class PerceptionConfig:
    horizon: int = 10  # H: rollout steps
    dt: float = 0.05  # [s] rollout step
    r_min: float = 0.10  # [m] minimum look-ahead radius
    beta1: float = 0.15  # [m] radius gain
    beta2: float = 10.0  # [1/m] decay of the radius with clearance
    r_rob: float = 0.05  # [m] radius of the camera body in ρ
    epsilon: float = 0.3  # AV@R level of ρ
    k_nearest: int = 8  # neighbours searched for min ρ
    info_threshold: float = 0.0  # I_c (EIG units)
    resolution: tuple[int, int] = (40, 30)  # EIG render size (W, H)
    weight_rgb: float = 1.0
    weight_depth: float = 1.0
    damping: float = 1e-6  # λ regularising the prior
    gradient: str = "analytic"  # "analytic" or "fd"
    fd_eps: float = 1e-4  # [rad] joint step of the FD gradient
    max_masked: int = 20000  # cap on the masked set (nearest to the path kept)


@dataclass
class MaskResult:
    index: np.ndarray  # [M] masked Gaussian indices
    centers: np.ndarray  # [H+1, 3] predicted camera positions
    radii: np.ndarray  # [H+1]
    min_rho: np.ndarray  # [H+1]


class TrajectoryMask:
    """Gaussians near the camera's predicted path (see the module docstring)."""

    def __init__(self, config: PerceptionConfig | None = None):
        self.config = config or PerceptionConfig()
        self.c_eps = avar_factor(self.config.epsilon)
        self._tree: cKDTree | None = None
        self._means = np.zeros((0, 3))
        self._sigma = np.zeros(0)

    def set_map(self, gmap: GaussianMap) -> None:
        self._means = gmap.means
        self._sigma = gmap.max_sigma()
        self._tree = cKDTree(self._means) if len(gmap) else None

    def rollout(self, robot, q, u_ref) -> np.ndarray:
        c = self.config
        lim = robot.limited
        out = np.empty((c.horizon + 1, 3))
        for t in range(c.horizon + 1):
            qt = q + t * c.dt * u_ref
            qt[lim] = np.clip(qt[lim], robot.q_lower[lim], robot.q_upper[lim])
            out[t] = robot.camera_pose(qt)[:3, 3]
        robot.update(q)  # leave the model at the current state
        return out

    def compute(self, robot, q, u_ref) -> MaskResult:
        c = self.config
        P = self.rollout(robot, np.asarray(q, float), np.asarray(u_ref, float))
        if self._tree is None:
            z = np.zeros(len(P))
            return MaskResult(np.zeros(0, dtype=np.int64), P, z + c.r_min, z + np.inf)
        k = min(c.k_nearest, len(self._means))
        d, idx = self._tree.query(P, k=k)
        d, idx = d.reshape(len(P), k), idx.reshape(len(P), k)
        rho = d - self.c_eps * self._sigma[idx] - c.r_rob
        min_rho = rho.min(axis=1)
        radii = c.r_min + c.beta1 * np.exp(-c.beta2 * np.maximum(min_rho, 0.0))
        hits = self._tree.query_ball_point(P, radii)
        index = np.unique(np.concatenate([np.asarray(h, dtype=np.int64) for h in hits]))
        if len(index) > c.max_masked:  # keep those nearest to the path
            dist = np.min(np.linalg.norm(self._means[index, None] - P[None], axis=2), axis=1)
            index = np.sort(index[np.argsort(dist)[: c.max_masked]])
        return MaskResult(index, P, radii, min_rho)


class PerceptionBarrier(Barrier):
    """Soft barrier ``h_p = EIG − I_c`` of the wrist view over the trajectory mask.

    Call :meth:`set_map` after every map update (with the prior's appearance
    information) and :meth:`prepare` with the nominal command before each filter solve.
    """

    name = "perception"

    def __init__(self, robot, config: PerceptionConfig | None = None, alpha: ClassK | None = None):
        super().__init__(alpha, soft=True)
        self.config = config or PerceptionConfig()
        if self.config.gradient not in ("analytic", "fd"):
            raise UnknownNameError(
                f"unknown gradient mode {self.config.gradient!r}; use 'analytic' or 'fd'"
            )
        self.robot = robot
        self.mask = TrajectoryMask(self.config)
        self.gmap = GaussianMap.empty()
        self.prior_color = np.zeros((0, 3))
        self.prior_opacity = np.zeros(0)
        self.K = None
        self.last: dict = {}
        self._w_color = np.zeros(0)
        self._w_opacity = np.zeros(0)

    # ------------------------------------------------------------------ inputs
    def set_map(
        self, gmap: GaussianMap, prior_color: np.ndarray, prior_opacity: np.ndarray, K=None
    ) -> None:
        """The current map, its prior Fisher information of colour [N, 3] and opacity [N]."""
        if prior_color.shape != (len(gmap), 3) or prior_opacity.shape != (len(gmap),):
            raise KinovaSplatError("set_map: prior shapes must be [N, 3] and [N] for a map of N")
        self.gmap = gmap
        self.prior_color, self.prior_opacity = prior_color, prior_opacity
        self.mask.set_map(gmap)
        if K is not None:
            self.K = np.asarray(K, float)

    def prepare(self, q, u_ref) -> MaskResult:
        """Compute the trajectory mask for this step and the EIG weights of the masked set."""
        m = self.mask.compute(self.robot, q, u_ref)
        lam = self.config.damping
        n = len(self.gmap)
        self._w_color = np.zeros(n)
        self._w_opacity = np.zeros(n)
        if len(m.index):
            self._w_color[m.index] = np.sum(1.0 / (self.prior_color[m.index] + lam), axis=1)
            self._w_opacity[m.index] = 1.0 / (self.prior_opacity[m.index] + lam)
        self.last = {"mask": m, "masked": int(len(m.index))}
        return m

    # ------------------------------------------------------------------ value and gradient
    def _camera(self, T):
        from kinova_splat.sim.camera import Camera, intrinsics_from_fovy

        w, h = self.config.resolution
        K = intrinsics_from_fovy(42.0, w, h) if self.K is None else self.K
        return Camera(K, w, h, T)

    def eig(self, T_world_cam, with_grad: bool = False):
        """EIG of the view ``T_world_cam`` over the masked set (and ∂/∂ξ [6] if asked)."""
        from kinova_splat.splat.eig_grad import appearance_eig

        c = self.config
        return appearance_eig(
            self.gmap,
            self._camera(T_world_cam),
            self._w_color,
            self._w_opacity,
            weight_rgb=c.weight_rgb,
            weight_depth=c.weight_depth,
            with_grad=with_grad,
        )

    def n_rows(self) -> int:
        return 1

    def compute(self, robot) -> BarrierValue:
        c = self.config
        T = robot.frame_pose(robot.camera_frame)
        if not self._w_color.any() and not self._w_opacity.any():
            self.last.update(eig=0.0, h=-c.info_threshold)
            return BarrierValue(np.array([-c.info_threshold]), np.zeros((1, robot.nv)))
        if c.gradient == "analytic":
            eig, g_xi = self.eig(T, with_grad=True)
            grad = g_xi @ robot.camera_jacobian(reference="local")
        else:
            eig, _ = self.eig(T)
            q0 = robot._q.copy()
            grad = np.zeros(robot.nv)
            for i in range(robot.nv):
                dq = np.zeros(robot.nv)
                dq[i] = c.fd_eps
                ep, _ = self.eig(robot.camera_pose(q0 + dq))
                em, _ = self.eig(robot.camera_pose(q0 - dq))
                grad[i] = (ep - em) / (2 * c.fd_eps)
            robot.update(q0)
        h = eig - c.info_threshold
        self.last.update(eig=float(eig), h=float(h))
        return BarrierValue(np.array([h]), grad[None, :])
