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

Adding a barrier is one new file: subclass :class:`Barrier`, implement :meth:`Barrier.n_rows`
and :meth:`Barrier.compute` (value and gradient at the robot's current state).

>>> from kinova_splat.robot.model import RobotModel
>>> from kinova_splat.cbf.joint_limits import JointLimitBarrier
>>> robot = RobotModel.gen3(); robot.update(robot.configuration("home"))
>>> rows = JointLimitBarrier(robot).rows(robot)
>>> rows.A.shape == (rows.b.size, robot.nv)
True
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np

from kinova_splat._validate import as_array
from kinova_splat.errors import ShapeError


@dataclass(frozen=True)
class BarrierValue:
    """Values ``h`` [m] and gradients ``grad = ∂h/∂q`` [m, nv] of one barrier's rows."""

    h: np.ndarray  # [m]
    grad: np.ndarray  # [m, nv]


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
    valid: np.ndarray | None = None  # [m] bool (padding rows False)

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


class Barrier(ABC):
    """A (multi-row) control barrier function ``h(q) ≥ 0`` of the arm.

    Subclasses implement :meth:`n_rows` and :meth:`compute`; the robot's kinematics have
    been updated at the current ``q`` (``robot.update(q)``) before :meth:`compute` is called.
    """

    name: str = "barrier"

    def __init__(self, alpha: ClassK | None = None, soft: bool = False, buffer: float = 0.0):
        self.alpha = alpha if alpha is not None else LinearClassK()
        self.soft = soft
        self.buffer = float(buffer)  # sampled-data buffer: the rows enforce h ≥ buffer

    @abstractmethod
    def n_rows(self) -> int:
        """Number of rows (fixed for the lifetime of the barrier, padding included)."""

    @abstractmethod
    def compute(self, robot) -> BarrierValue:
        """Values [m] and gradients [m, nv] at the robot's current state."""

    def row_names(self) -> tuple[str, ...]:
        return tuple(f"{self.name}[{i}]" for i in range(self.n_rows()))

    def valid_rows(self) -> np.ndarray | None:
        """Mask [m] of rows that carry a barrier in the last :meth:`compute` (None = all)."""
        return None

    def value(self, robot, q) -> BarrierValue:
        """Convenience: ``robot.update(q)`` then :meth:`compute`."""
        robot.update(q)
        return self.compute(robot)

    def rows(self, robot) -> Constraint:
        """The CBF rows ``∇hᵀ u ≥ −α(h − buffer)`` at the robot's current state."""
        v = self.compute(robot)
        valid = self.valid_rows()
        if valid is None:
            return Constraint(
                v.grad,
                -self.alpha(v.h - self.buffer),
                v.h,
                self.row_names(),
                self.soft,
                np.ones(v.h.size, dtype=bool),
            )
        b = np.where(valid, -self.alpha(np.where(valid, v.h, 0.0) - self.buffer), -1e20)
        return Constraint(v.grad, b, v.h, self.row_names(), self.soft, valid.copy())
