"""Second-order (relative-degree-2) CBF rows from any position barrier: the exponential CBF.

On a robot whose input acts on the acceleration (the sphere with double-integrator dynamics
of :mod:`kinova_splat.nav.robots`: state ``(p, v)``, ``ṗ = v``, ``v̇ = u``) a barrier ``h(p)``
has relative degree 2: ``ḣ = ∇hᵀv`` does not depend on ``u``, so a first-order row
``ḣ ≥ −α(h)`` constrains nothing.  The higher-order CBF (exponential CBF; SAFER-Splat's
published form with ``α₁ = α``, ``α₂ = β``) enforces instead

    ψ₁ = ḣ + α₁ h ≥ 0,           the row  ψ̇₁ ≥ −α₂(ψ₁),
    ψ̇₁ = ∇hᵀu + vᵀ∇²h v + α₁ ∇hᵀv,

i.e. ``∇hᵀ u ≥ −α₂(ψ₁) − vᵀ∇²h v − α₁ ∇hᵀv``, linear in ``u``.  With ``h(p₀) ≥ 0`` and
``ψ₁(x₀) ≥ 0`` both sets are forward invariant in continuous time (``ψ₁ ≥ 0`` gives
``ḣ ≥ −α₁ h``).

:class:`SecondOrderBarrier` wraps any first-order barrier **unchanged** (the composite AV@R
environment barrier, the known planes, a polytope cover): the inner barrier is evaluated on
the robot's first-order view ``robot.kinematic()`` (a sphere at ``p`` with velocity input,
whose Jacobian is the identity), so its ``grad`` is ``∂h/∂p``.  The curvature term
``vᵀ∇²h v`` is a central difference of that gradient along ``v``:

    vᵀ∇²h v ≈ ‖v‖ · (∇h(p + η v̂) − ∇h(p − η v̂))ᵀ v / (2η),     error O(η² ‖∇³h‖ ‖v‖²)

(two more evaluations of the inner barrier per step; ``η = fd_step``, 1e-4 m by default).
A barrier that knows its curvature exactly provides ``curvature(ctx, value, w)``
(``wᵀ∇²h w`` per row, or None) and that is used instead: the composite environment barrier
does (:meth:`~kinova_splat.cbf.barriers.environment.EnvironmentBarrier.curvature`), since a
difference of its *pruned* gradient amplifies the pruned terms' jumps (up to
``expm1(β·prune_tol)`` of the soft-min's mass) by ``1/η``.  The difference keeps every other
barrier usable as it is.  ``tests/nav/test_second_order.py`` checks the term against the
analytic Hessian of one Gaussian and the whole row against finite differences of ``ψ₁``
along the dynamics.

Feasibility: at a ridge of the soft-min (two surfaces at about the same distance) the
curvature holds ``−β`` times the weighted variance of ``n_iᵀv``, so at speed the row can ask
more deceleration of ``ḣ`` than the box gives although ``h`` and ``ψ₁`` are large; the QP is
then infeasible and the filter brakes (``robot.brake``, logged).  The benchmark reports
those steps (``fallbacks``).

The row's reported ``h`` is ``ψ₁`` (what the QP row keeps non-negative); the position
barrier's own values are in the diagnostics (:class:`SecondOrderInfo`: ``h``, ``hdot``,
``curvature``, the inner barrier's diagnostics).

A robot used with this barrier provides ``kinematic()`` (a
:class:`~kinova_splat.cbf.interface.RobotState` at its position with velocity input) and
``velocity`` (``ṗ`` [nu]); its inputs are the accelerations of those coordinates.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from kinova_splat._validate import check_scalar
from kinova_splat.cbf.barrier import Barrier, BarrierValue, ClassK, Diagnostics, LinearClassK
from kinova_splat.cbf.interface import StepContext
from kinova_splat.cbf.registry import BarrierSpec, build_barrier, register_barrier
from kinova_splat.errors import ConfigError


@dataclass(frozen=True)
class SecondOrderInfo(Diagnostics):
    """The position barrier behind the second-order rows, per row."""

    h: np.ndarray  # [m] h(p) of the inner barrier
    hdot: np.ndarray  # [m] ∇hᵀv
    curvature: np.ndarray  # [m] vᵀ∇²h v (central difference)
    inner: Diagnostics | None = None
    # how vᵀ∇²h v was found: "exact" (the inner barrier's own), "difference" (central
    # difference of its gradient), "at_rest" (v = 0: the term is 0)
    curvature_from: str = "difference"

    def branches(self) -> frozenset[str]:
        return frozenset({f"{self.curvature_from}_curvature"})

    def log(self) -> dict[str, float]:
        h = self.h[np.isfinite(self.h)]
        out = {"h0_min": float(h.min()) if h.size else np.inf}
        if self.inner is not None:
            out.update(self.inner.log())
        return out


@register_barrier("second_order")
class SecondOrderBarrier(Barrier):
    """Exponential-CBF rows of ``inner`` for a robot with acceleration input (module docstring).

    ``alpha1`` [1/s]: the rate of ``ψ₁ = ḣ + α₁h``; ``alpha`` (class K, default linear with
    γ = 1): ``α₂`` of the row ``ψ̇₁ ≥ −α₂(ψ₁)``; ``fd_step`` [m]: ``η`` of the curvature term.
    In a configuration: ``BarrierSpec("second_order", {"inner": {"name": "environment",
    "params": {...}}, "alpha1": 5.0})``.
    """

    next_state_check = False  # the check integrates q + u·dt: not this robot's dynamics
    branches = ("exact_curvature", "difference_curvature", "at_rest_curvature")

    def __init__(
        self,
        inner: Barrier,
        alpha1: float = 5.0,
        alpha: ClassK | dict | None = None,
        fd_step: float = 1e-4,
        label: str | None = None,
    ):
        super().__init__(alpha if alpha is not None else LinearClassK(1.0), label=label)
        if not isinstance(inner, Barrier):
            raise ConfigError(f"second_order: inner must be a Barrier, got {type(inner).__name__}")
        if inner.soft:
            raise ConfigError("second_order: the inner barrier must be a hard (safety) barrier")
        check_scalar("alpha1", alpha1, lo=0.0, lo_open=True)
        check_scalar("fd_step", fd_step, lo=0.0, lo_open=True)
        self.inner = inner
        self.alpha1 = float(alpha1)
        self.fd_step = float(fd_step)
        if label is None:
            self.label = inner.label

    @classmethod
    def from_spec(cls, robot, scene, inner=None, alpha1=5.0, alpha=None, fd_step=1e-4, label=None):
        if inner is None:
            raise ConfigError("second_order: needs inner={'name': ..., 'params': {...}}")
        spec = inner if isinstance(inner, BarrierSpec) else BarrierSpec(**inner)
        kin = robot.kinematic() if hasattr(robot, "kinematic") else robot
        return cls(build_barrier(spec, kin, scene), alpha1, alpha, fd_step, label)

    def n_rows(self) -> int:
        return self.inner.n_rows()

    def row_names(self) -> tuple[str, ...]:
        return self.inner.row_names()

    def compute(self, ctx: StepContext) -> BarrierValue:
        robot: Any = ctx.robot  # a robot with kinematic() and velocity (module docstring)
        kin = robot.kinematic()
        v = np.asarray(robot.velocity, dtype=float)
        kctx = StepContext(kin, v, ctx.world, ctx.dt, ctx.motion, ctx.perceive, ctx.goal)
        val = self.inner.compute(kctx)
        live = np.ones(val.h.size, bool) if val.valid is None else val.valid.copy()
        G = val.grad  # [m, nu] = ∂h/∂p (the kinematic view's Jacobian is the identity)
        hdot = G @ v
        curv = np.zeros(val.h.size)
        speed = float(np.linalg.norm(v))
        exact = getattr(self.inner, "curvature", None)
        exact = None if exact is None or speed == 0.0 else exact(kctx, val, v)
        source = "at_rest"
        if exact is not None:
            curv = np.where(live, exact, 0.0)
            source = "exact"
        elif speed > 0.0:
            source = "difference"
            p = kin.q
            step = self.fd_step * v / speed
            try:
                kin.update(p + step)
                plus = self.inner.compute(kctx)
                kin.update(p - step)
                minus = self.inner.compute(kctx)
            finally:
                kin.update(p)
            for other in (plus, minus):
                if other.valid is not None:
                    live &= other.valid
            d = (plus.grad - minus.grad) @ v
            curv = np.where(live, d * speed / (2.0 * self.fd_step), 0.0)
        h0 = np.where(live, val.h, np.inf)
        psi = np.where(live, hdot + self.alpha1 * val.h, np.inf)
        drift = np.where(live, curv + self.alpha1 * hdot, 0.0)
        info = SecondOrderInfo(h0, np.where(live, hdot, 0.0), curv, val.info, source)
        return BarrierValue(psi, np.where(live[:, None], G, 0.0), live, drift, info)

    def step_bound(self, ctx: StepContext, value: BarrierValue) -> float | None:
        return None  # no one-period proof: the second-order row is what holds the step


__all__ = ["SecondOrderBarrier", "SecondOrderInfo"]
