"""Barrier base class and the typed QP pieces every barrier produces.

A barrier is a function ``h(q)`` (one or more rows) with ``h ≥ 0`` on the safe set.  For
the velocity-controlled arm ``q̇ = u`` the CBF condition ``ḣ ≥ −α(h)`` is linear in ``u``::

    ∇h(q)ᵀ u ≥ −α(h(q))          i.e. the row  A u ≥ b,  A = ∇hᵀ,  b = −α(h)

with ``α`` an extended class-K function (:class:`LinearClassK` by default).

Discrete time
-------------
The plant holds ``u`` for ``dt`` (``ShelfEnv.control_dt`` = 0.02 s).  For a barrier that is
linear in ``q`` (joint limits) the row gives ``h_{k+1} ≥ (1 − γ·dt)·h_k``, so ``γ·dt ≤ 1``
keeps ``h ≥ 0`` exactly.  For the nonlinear barriers the first-order prediction is off by
``O(‖u·dt‖²·curvature)`` plus the PD tracking lag of the simulator; each barrier therefore
carries a small ``margin`` (m or rad) subtracted from ``h`` so that the executed motion keeps
the *unmargined* clearance positive.  The defaults (γ = 10 s⁻¹, so γ·dt = 0.2; margins and
buffers of 5–10 mm) are what the forward-invariance test exercises.

Sampled-data buffer: a barrier's rows may enforce ``h ≥ buffer`` instead of ``h ≥ 0``
(``b = −α(h − buffer)``).  Between two samples ``h`` can then drop by the second-order term
``½ L ‖u dt‖²`` (``L`` the curvature of ``h`` along the motion) without going below 0, which is
the sampled-data CBF construction (the buffer must exceed that one-step decrease).  ``h``
itself, as reported, is unchanged.  With ``α(h) = γh`` a one-step second-order decrease ``e``
settles ``h`` at ``buffer − e/(γ dt)``, so ``h`` stays ≥ 0 when ``e ≤ γ·dt·buffer`` (2 mm for
the defaults; the soft-min of several surfaces has curvature up to ~β/4, which makes ``e`` of a
few mm at joint speeds of ~0.7 rad/s and dt = 0.02 s).

Interface
---------
A barrier's :meth:`Barrier.compute` receives one :class:`~kinova_splat.cbf.interface.StepContext`
(the robot at its current state through the :class:`~kinova_splat.cbf.interface.RobotState`
protocol, the reference command, the :class:`~kinova_splat.cbf.interface.MapView`, the
control period) and returns a :class:`BarrierValue`: values, gradients with respect to the
control input, which rows are live, an optional drift term ``L_f h`` (zero for
velocity-controlled robots) and typed diagnostics (:class:`Diagnostics`).

Adding a barrier is one new file: subclass :class:`Barrier`, implement :meth:`Barrier.n_rows`
and :meth:`Barrier.compute`, and register it with
:func:`~kinova_splat.cbf.registry.register_barrier`; it can then be listed by name (with its
parameters) in a controller's configuration, from any module, with no edit to ``cbf/``.

>>> from kinova_splat.robot.model import RobotModel
>>> from kinova_splat.cbf.barriers.joint_limits import JointLimitBarrier
>>> from kinova_splat.cbf.interface import StepContext
>>> robot = RobotModel.gen3()
>>> ctx = StepContext.at(robot, robot.configuration("home"))
>>> rows, value = JointLimitBarrier(robot).rows(ctx)
>>> rows.A.shape == (rows.b.size, robot.nu)
True
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np

from kinova_splat._validate import as_array
from kinova_splat.cbf.interface import MapView, StepContext
from kinova_splat.errors import ConfigError, ShapeError


class Diagnostics:
    """Typed diagnostics of one barrier evaluation (subclasses are dataclasses).

    :meth:`log` gives the scalar fields a controller writes to its per-step log;
    :meth:`branches` names the branches of the barrier's code that produced the value
    (a barrier with several ways of computing ``h`` declares them in ``Barrier.branches``),
    so that a test can check that a finite-difference check visited the branch it claims
    (``tests/cbf/helpers.py``, ``fd_check_branch``)."""

    def log(self) -> dict[str, float]:
        return {}

    def branches(self) -> frozenset[str]:
        return frozenset()


@dataclass(frozen=True)
class BarrierValue:
    """One evaluation of a barrier's rows.

    ``h`` [m] values; ``grad`` [m, nu] = ``∂h/∂x · g(x)`` (the gradient along the inputs;
    ``∂h/∂q`` for a velocity-controlled arm); ``valid`` [m] bool (False: a padding row that
    carries no barrier this step; None: all live); ``drift`` [m] ``∂h/∂x · f(x)`` of a
    control-affine plant ``ẋ = f(x) + g(x) u`` (None: zero); ``info``: typed diagnostics.
    """

    h: np.ndarray  # [m]
    grad: np.ndarray  # [m, nu]
    valid: np.ndarray | None = None  # [m] bool
    drift: np.ndarray | None = None  # [m]
    info: Diagnostics | None = None

    def live_h(self) -> np.ndarray:
        """Values of the live rows only."""
        return self.h if self.valid is None else self.h[self.valid]


@dataclass(frozen=True)
class Constraint:
    """Linear rows ``A u ≥ b`` (hard) or ``A u + δ ≥ b`` (soft, one slack per row).

    ``h`` carries the barrier values the rows were built from; ``names`` one label per row.
    Rows whose ``valid`` flag is False are padding (kept so that QP dimensions stay fixed)
    and are dropped by the filter's checks.
    """

    A: np.ndarray  # [m, nv]
    b: np.ndarray  # [m]
    h: np.ndarray  # [m]
    names: tuple[str, ...]
    soft: bool = False
    valid: np.ndarray = None  # type: ignore[assignment]  # [m] bool (None: all rows live)

    def __post_init__(self) -> None:
        if self.valid is None:
            object.__setattr__(self, "valid", np.ones(self.A.shape[0], dtype=bool))

    @classmethod
    def checked(
        cls, A, b, h=None, names=None, soft: bool = False, nv: int | None = None
    ) -> Constraint:
        """Build from user input, validating shapes and finiteness (:class:`ShapeError`).

        The barriers build their rows directly (trusted, no checks on the hot path).
        """
        A = as_array("A", A, (None, nv))
        m = A.shape[0]
        b = as_array("b", b, (m,))
        h = np.full(m, np.nan) if h is None else as_array("h", h, (m,), finite=False)
        names = tuple(f"row[{i}]" for i in range(m)) if names is None else tuple(names)
        if len(names) != m:
            raise ShapeError(f"Constraint: {len(names)} names for {m} rows")
        return cls(A, b, h, names, soft, np.ones(m, dtype=bool))

    @property
    def m(self) -> int:
        return self.A.shape[0]

    @staticmethod
    def stack(parts: list[Constraint], nv: int, soft: bool = False) -> Constraint:
        """All rows of ``parts`` in order (an empty [0, nv] constraint when none)."""
        if not parts:
            return Constraint(
                np.zeros((0, nv)), np.zeros(0), np.zeros(0), (), soft, np.zeros(0, bool)
            )
        return Constraint(
            np.vstack([p.A for p in parts]),
            np.concatenate([p.b for p in parts]),
            np.concatenate([p.h for p in parts]),
            tuple(n for p in parts for n in p.names),
            soft,
            np.concatenate([p.valid for p in parts]),
        )


class ClassK(ABC):
    """An extended class-K function ``α`` (strictly increasing, ``α(0) = 0``)."""

    @abstractmethod
    def __call__(self, h: np.ndarray) -> np.ndarray: ...


@dataclass(frozen=True)
class LinearClassK(ClassK):
    """``α(h) = γ h`` [1/s].  With a plant period ``dt`` keep ``γ·dt < 1``."""

    gamma: float = 10.0

    def __call__(self, h):
        return self.gamma * np.asarray(h)


@dataclass(frozen=True)
class PowerClassK(ClassK):
    """``α(h) = γ · sign(h) · |h|^p`` (p > 0; p < 1 brakes harder near the boundary)."""

    gamma: float = 5.0
    power: float = 1.0

    def __call__(self, h):
        h = np.asarray(h)
        return self.gamma * np.sign(h) * np.abs(h) ** self.power


@dataclass(frozen=True)
class TanhClassK(ClassK):
    """``α(h) = γ · s · tanh(h / s)``: linear near 0, saturates at ``γ·s`` far from it."""

    gamma: float = 5.0
    scale: float = 0.1

    def __call__(self, h):
        return self.gamma * self.scale * np.tanh(np.asarray(h) / self.scale)


CLASS_K = {"linear": LinearClassK, "power": PowerClassK, "tanh": TanhClassK}


def make_class_k(spec) -> ClassK | None:
    """A class-K function from a configuration value: None, a :class:`ClassK`, or a dict
    ``{"kind": "linear" | "power" | "tanh", **parameters}``."""
    if spec is None or isinstance(spec, ClassK):
        return spec
    if not isinstance(spec, dict) or spec.get("kind") not in CLASS_K:
        raise ConfigError(
            f"alpha: expected {{'kind': one of {sorted(CLASS_K)}, ...}}, got {spec!r}"
        )
    kw = {k: v for k, v in spec.items() if k != "kind"}
    try:
        return CLASS_K[spec["kind"]](**kw)
    except TypeError as exc:
        raise ConfigError(f"alpha {spec!r}: {exc}") from exc


class Barrier(ABC):
    """A (multi-row) control barrier function ``h(x) ≥ 0`` of a robot.

    Subclasses implement :meth:`n_rows` and :meth:`compute`; the robot has been updated at
    the current state before :meth:`compute` is called.  ``name`` is the registry name (set
    by :func:`~kinova_splat.cbf.registry.register_barrier`); ``label`` names this instance in
    logs (``h_<label>``, default: the name).  ``candidate_check``: the barrier is a static
    check of a configuration (candidate views must satisfy it with a margin).
    """

    name: str = "barrier"
    candidate_check: bool = False
    # the ways the barrier computes h (its info's ``branches()`` name those taken); a test
    # checks the gradient on every one of them (tests/cbf/test_branches.py)
    branches: tuple[str, ...] = ()
    # the filter's next-state check evaluates the rows again at q + u·dt and compares them
    # row by row: False for rows that are exact in discrete time (linear in q) or whose row
    # set is re-selected every step
    next_state_check: bool = True

    def __init__(
        self,
        alpha: ClassK | dict | None = None,
        soft: bool = False,
        buffer: float = 0.0,
        label: str | None = None,
    ):
        alpha = make_class_k(alpha)
        self.alpha = alpha if alpha is not None else LinearClassK()
        self.soft = soft
        self.buffer = float(buffer)  # sampled-data buffer: the rows enforce h ≥ buffer
        self.label = label or self.name

    @classmethod
    def from_spec(cls, robot, scene, **params) -> Barrier:
        """Build from configuration: the robot, what the scene declares as known
        (:class:`~kinova_splat.cbf.registry.SceneInfo`) and the spec's parameters."""
        return cls(robot, **params)

    @abstractmethod
    def n_rows(self) -> int:
        """Number of rows (fixed for the lifetime of the barrier, padding included)."""

    @abstractmethod
    def compute(self, ctx: StepContext) -> BarrierValue:
        """Values [m] and gradients [m, nu] at the robot's current state."""

    def next_value_bound(self, ctx: StepContext, value: BarrierValue, u) -> np.ndarray | None:
        """A proven lower bound [m] on every row's value at ``q + u·dt`` (the command ``u``
        held for ``ctx.dt``), from the state of ``value`` alone; None (the default): no such
        bound, the filter's next-state check evaluates the rows there."""
        return None

    def values(self, ctx: StepContext) -> tuple[np.ndarray, np.ndarray | None]:
        """``(h [m], valid [m] or None)`` at the robot's current state: :meth:`compute`
        without the gradient, for the filter's next-state check, which compares values only.
        Default: :meth:`compute`'s; a barrier whose gradient costs much overrides it (the
        values must be the ones :meth:`compute` reports)."""
        v = self.compute(ctx)
        return v.h, v.valid

    def row_names(self) -> tuple[str, ...]:
        return tuple(f"{self.name}[{i}]" for i in range(self.n_rows()))

    def step_bound(self, ctx: StepContext, value: BarrierValue) -> float | None:
        """Upper bound [units of h] on how much ``h`` can decrease in one control period
        under any command of the full input box (None: no bound, the row's own discrete-time
        guarantee is relied on, e.g. a linear row).  The filter's speed scaling uses it
        (see :mod:`kinova_splat.cbf.filter`, "Speed").

        Default, for a barrier that gives none of its own: twice the first-order drop of its
        live rows, ``2 · dt · max_k Σ_i |∂h_k/∂u_i| · max(−lo_i, hi_i)`` (an estimate, not a
        proof: the next-state check is what holds the step), so that a new barrier slows the
        robot near its boundary like the built-in ones."""
        grad = value.grad if value.valid is None else value.grad[value.valid]
        if grad.size == 0:
            return None
        lo, hi = ctx.robot.control_bounds()
        return float(2.0 * ctx.dt * np.max(np.abs(grad) @ np.maximum(-lo, hi)))

    def scale_bound(
        self, ctx: StepContext, value: BarrierValue, tol: float, lam: float | None
    ) -> float | None:
        """The largest share ``s`` of the full input box under which this barrier proves
        ``h(q⁺) ≥ tol`` for one period whatever the command (None: no bound; above 1: the
        full box), given ``lam`` = :meth:`step_bound` at this step.  Default:
        ``(min live h − tol) / lam``.  The filter's speed scaling uses it."""
        h = value.live_h()
        h = h[np.isfinite(h)]
        if lam is None or lam <= 0 or h.size == 0:
            return None
        return (float(h.min()) - tol) / lam

    def evaluate(self, robot, q, world: MapView | None = None, u_ref=None) -> BarrierValue:
        """Convenience: ``robot.update(q)`` and :meth:`compute` in a fresh context."""
        return self.compute(StepContext.at(robot, q, u_ref, world))

    def rows(self, ctx: StepContext) -> tuple[Constraint, BarrierValue]:
        """The CBF rows ``∇hᵀ u ≥ −α(h − buffer) − L_f h`` at the current state, and the value."""
        v = self.compute(ctx)
        valid = v.valid
        if valid is None:
            b = -self.alpha(v.h - self.buffer)
            if v.drift is not None:
                b = b - v.drift
            return Constraint(
                v.grad, b, v.h, self.row_names(), self.soft, np.ones(v.h.size, dtype=bool)
            ), v
        b = np.where(valid, -self.alpha(np.where(valid, v.h, 0.0) - self.buffer), -1e20)
        if v.drift is not None:
            b = np.where(valid, b - v.drift, b)
        return Constraint(v.grad, b, v.h, self.row_names(), self.soft, valid.copy()), v
