"""`SafetyFilter`: one proxsuite QP per control step over joint velocities (+ perception slack).

::

    min_{u, δ}  ½ (u − u_ref)ᵀ P (u − u_ref) + ½ ξ ‖δ‖²
    s.t.        A_h u ≥ b_h                 hard CBF rows (joint limits, self, singularity, scene)
                A_s u + δ ≥ b_s             soft rows (e.g. perception), one slack each
                −v_max ≤ u ≤ v_max,  δ ≥ 0  box bounds

The filter works on any robot of the :class:`~kinova_splat.cbf.interface.RobotState`
protocol (``u`` has ``robot.nu`` entries, the box is ``velocity_scale · control_bounds()``).
Each step it builds one :class:`~kinova_splat.cbf.interface.StepContext` (the robot at
``q``, ``u_ref``, the filter's :class:`~kinova_splat.cbf.interface.MapView`, ``dt``) and
asks every barrier for its rows; :attr:`FilterResult.values` holds each barrier's
:class:`~kinova_splat.cbf.barrier.BarrierValue` (values, live rows, typed diagnostics) by
its label.  The slack weight's frontier cue ``d_k`` is the smallest ``frontier_distance``
any soft barrier's diagnostics report (inf: none).

``P`` is the operational-space weighting of OSCBF (``weighting="operational"``, the
default), ``P = Nᵀ W_jᵀ W_j N + Jᵀ W_oᵀ W_o J`` with ``J`` the task-frame Jacobian
(world-aligned, linear rows first), ``N = I − J̄J`` the dynamically consistent null-space
projector, ``J̄ = M⁻¹Jᵀ(JM⁻¹Jᵀ + d²I)⁻¹`` (``M`` the joint-space inertia from Pinocchio's
CRBA; ``d = pinv_damping`` keeps it bounded at singularities; a robot without
``mass_matrix`` uses the damped pseudo-inverse ``Jᵀ(JJᵀ + d²I)⁻¹``): the filter prefers
to change the command in the null space of the task over changing the camera's twist.
OSCBF's weights are all 1 (``task_weight``, ``rotation_weight``, ``joint_weight``).
``weighting="identity"`` is the plain ``‖u − u_ref‖²``.  ``ξ`` comes from
:class:`~kinova_splat.cbf.slack.SlackWeight` (mode ``"hard"``: soft rows are made hard).

The QP object is built once and re-used (only numeric values change; it is rebuilt when the
number of rows changes), warm-started from the previous solution.

Speed (sampled-data robustness)
-------------------------------
The plant holds ``u`` for ``dt``; the CBF rows are first order, so along a curved barrier
``h`` can fall below the row's prediction by a second-order term, quadratic in ``u``.  Two
mechanisms make the step safe at the arm's full speed (``speed="adaptive"``, the default,
``velocity_scale = 1``):

*Speed scaling.*  The box is scaled each step by

    s = min(velocity_scale, max(near_velocity_scale, min_b s_b))

with ``s_b`` (:meth:`~kinova_splat.cbf.barrier.Barrier.scale_bound`) the largest share of
the box under which barrier ``b`` proves ``h_b(q⁺) ≥ tol`` whatever the command: by default
``(h_b − tol) / Λ_b``, the composite soft-mins (environment, unknown space) bounding each
sphere's own displacement instead (``environment.softmin_scale_bound``, docs/barriers.md).
``Λ_b`` (:meth:`~kinova_splat.cbf.barrier.Barrier.step_bound`) bounds how much
barrier ``b`` can drop in one period under *any* command of the full box: for the
distance barriers (environment, unknown space, planes, per-Gaussian) the largest sphere
displacement of one period (their soft-min is 1-Lipschitz in the sphere positions; the
displacement bound is the robot's ``sphere_step_bound``), for self-collision the sum of
the witness points' displacements, for the singularity row a first-order estimate.  While
``s > near_velocity_scale`` this is a proof for one period: ``h_{k+1} ≥ h_k − s·Λ ≥ 0``
whatever the QP returns.  So the arm uses its full joint-velocity limits where nothing is
within one period's reach and slows to ``near_velocity_scale`` (0.3) of the limits near
obstacles, where the plant's tracking lag (the reference is clipped to the measured state
± ``ShelfEnv.max_tracking_error``) stays within the rows' buffers.

*Next-state check* (``next_state_check``, default on).  Every solved command is checked
against the discrete-time CBF condition of every hard row at the model's next state
``q⁺ = q + u·dt`` (``robot.step(q, u, dt)`` for a robot that has one: a state that is not
the integral of its input, e.g. the unicycle's pose under ``(v, ω)``, which steps along
its exact arc):

    h(q⁺) ≥ h(q) + dt·b₀ − next_state_tol

with ``b₀`` the row's bound without its sampled-data buffer (``−α(h)``).  For
``α(h) = γh`` this is ``h(q⁺) ≥ (1 − γ·dt)·h(q) − tol``, which keeps ``h ≥ −tol/(γ·dt)``
(−5e-7 m with the defaults) step by step on the model, as reported (a pruned soft-min
reports a lower bound on its exact value, whose jumps as terms cross the cut are below
``ε/N``).  Rows whose step bound already proves it
(``dt·b₀ ≤ −s·Λ_b``), rows whose
:meth:`~kinova_splat.cbf.barrier.Barrier.next_value_bound` for the solved command proves
the target (the composite soft-mins: each sphere's displacement bound under that command,
so a slow sphere near the obstacle and a fast one far from it are told apart) and rows
that are exact in discrete time (joint limits) are not evaluated again, so the check costs
nothing far from obstacles; the rows it does evaluate are evaluated without their
gradients (:meth:`~kinova_splat.cbf.barrier.Barrier.values`).  A command that falls short
is solved again in a box half the size (the shortfall is quadratic in ``u``), up to
``next_state_iters`` times.  If a gap remains, the command with the smallest gap whose
next state keeps every checked ``h ≥ 0`` is taken (logged, ``short_accepted``): a gap that
does not shrink with the box — a kink where a soft-min's nearest cell changes, a pruned
term crossing its cut — had the arm braked at one state for 33 steps in a row (1e-6 short
at every box size), while the safe set itself is kept at the model's next state.  Only
when no re-solve keeps ``h(q⁺) ≥ 0``: the fallback below (status
``NEXT_STATE_CHECK``).

Measured (``tests/cbf/test_forward_invariance.py``, ground-truth shelf, nominal asking for
the full joint speeds): without the check ``min h = −0.019`` (seeds 0–3); with it, and with
``near_velocity_scale = 1`` (no slow-down near obstacles), the model step holds but the
plant's clipped reference does not (4/25 episodes with ``min h`` down to −0.016); with both
(the defaults) every episode keeps ``h ≥ 0``.  ``speed="fixed"`` keeps
``velocity_scale · limits`` always.  Joint limits need neither: their rows are linear,
exact with ``γ·dt ≤ 1``.

Buffers and feasibility
-----------------------
Inside a row's buffer (``0 ≤ h < buffer``) the row asks ``h`` to grow; a row with a small
gradient could then ask for more than the box allows.  That ask is capped at half of what
the box allows the row alone (never below the buffer-free ``−α(h)``).  If a solve still
fails, it is repeated once with every buffer dropped (``A u ≥ −α(h)``: with every ``h ≥ 0``
the brake satisfies all rows of a velocity-controlled robot, so this problem is feasible),
counted in :attr:`SafetyFilter.relaxations`.  The same holds for each re-solve of the
next-state check: the caps are per row, so several rows inside their buffers can be met
together in the full box and not in a halved one (per-sphere rows at the edge of known
space); such a re-solve, when its cold retry fails too, is relaxed and retried once more,
and if even that fails the check ends with the least short command found so far (below),
else the fallback.

proxsuite reports an infeasible problem as ``MAX_ITER_REACHED`` rather than as infeasible;
the first solve therefore gets ``max_iter`` (200) iterations and a ``MAX_ITER_REACHED`` is
retried once from a cold start with ``retry_iter_factor`` times the budget and the
tolerance ``retry_eps_abs`` (the first solve's 1e-9 lies at the residuals' floor for some
problems with rows of very different norms); any other
failure once from a cold start; :attr:`SafetyFilter.retries` counts them.

Failure and fallback
--------------------
A solve that is infeasible, fails, or returns a point that violates a row or bound by more
than ``feasibility_tol`` raises :class:`~kinova_splat.errors.InfeasibleQPError` (carrying the
:class:`QPProblem`) inside :meth:`SafetyFilter.solve`.  Unless ``raise_on_failure`` is set,
the filter then logs the event (``logging`` and :attr:`SafetyFilter.events`) and returns the
documented fallback, flagged ``fallback=True``:

* inside the safe set (every hard ``h ≥ 0``): **zero joint velocity** (brake).  For a
  velocity-controlled arm ``u = 0`` gives ``ḣ = 0`` for every barrier, so it satisfies every
  CBF row ``ḣ ≥ −α(h)``; the QP can then only have failed numerically.  A robot whose input
  is an acceleration (``u = 0`` keeps it moving) provides ``brake(dt)``, the strongest
  deceleration its box allows, which the filter returns instead;
* outside it (some ``h < 0``, e.g. after a map update put new Gaussians inside a sphere's
  margin, where braking would hold the arm in the violation for ever): the **recovery**
  command, the minimiser of the squared row violations within the velocity box (an always
  feasible QP), which drives the violated rows back toward ``h ≥ 0``; if even that fails,
  the brake.

The filter never returns a command it has not checked: a solved command satisfies every
row and bound to ``feasibility_tol``; a fallback command satisfies the velocity box.

Soft rows' trust (``soft_trust``, off by default: the paper's filter)
----------------------------------------------------------------------
A soft row is a linearisation: near a ridge of its ``h`` (the perception row near the
view of most information, with ``h < 0`` and ξ at its cap) the QP follows its gradient to
the edge of the input box, lands beyond the ridge, and the next gradient sends it back:
a two-cycle of the closed loop (docs/protocol.md, "The soft row's two-cycle").  With
``soft_trust`` each soft row's demanded rate ``b`` is capped by a trust rate, as a
trust-region method caps a step whose model failed: the cap is inf at the first step of a
motion and after a map update (the row's value is not comparable across them); where the
last command promised the row a rise (``A u + L_f h > 0``) and the step delivered less
than a quarter of it (``ρ = Δh / ((A u + L_f h)·dt) < ¼``; in the two-cycle ``ρ ≤ 0``),
the cap becomes half the promised rate; where it delivered at least ¾, the cap doubles
(back to inf in a few steps).  It changes soft rows only: the hard rows, their checks
and every safety property stay as they are.

Soft rows in command units (``soft_scale``, ``"raw"`` by default: the paper's filter).
The slack cost ``½ ξ δ²`` weighs a soft row's deficit in the row's own units: for the
perception row a rate of the dimensionless ``h_p``, whose gradient over the arm's joints
has a norm of about 25 per radian, about 30 in the cost's metric (``‖a‖_{P⁻¹}``).  Against
the command's cost ``½ (u − u_ref)ᵀ P (u − u_ref)`` the row is then about ξ·900 times
stiffer than the tracking (2·10⁴ at ξ = 23): in effect a hard row, ``ḣ_p ≥ −α(h_p)``,
whose normal turns with the camera.  At the edge of known space, with the nominal far
outside the box, that pinned row and the active unknown-space rows leave the optimum at
a vertex, and a normal turned by a few degrees moves it to the opposite vertex: the
camera reversed on 23 % of the steps of one wall_bracket run (docs/protocol.md, "The
stiff soft row").  With ``soft_scale = "command"`` each soft row's slack weight is
``ξ / max(‖a‖²_{P⁻¹}, 1)``: the deficit is priced as the command change (in the cost's
metric) that would remove it, so ξ reads "tracking cost per unit of command the row
asks for", whatever units ``h`` is written in (a row scaled by any factor gives the same
command; tested), and a row never becomes stiffer than the paper's.  Only the slacks'
weights change: every hard row, check and fallback is the same.

Command rate.  With ``rate_weight`` ρ > 0 the cost also penalises the change from the
last returned command, ``½ρ (u − u_last)ᵀ P (u − u_last)``: the QP tracks the blended
reference ``(u_ref + ρ u_last) / (1 + ρ)`` with the same ``P`` (so the slack weight ξ
keeps its scale).  ``u_last`` is zero at the first step of a motion (``motion`` changes)
and after a fallback (its command).  Only the cost changes: every row, check and
fallback is the same, so every safety property holds as without it.  Against the
reversals at the edge of known space (docs/protocol.md, "Where Splat-CBF reverses"):
there the active set changes at the grid frames' period, and each change moves the
optimum from one side of the last command to the other.

Reference in the box.  With ``reference_in_box = "always"`` the nominal is scaled by the largest
factor in (0, 1] that puts it inside this step's input box (the speed scale's box)
before the cost is built, so its direction is kept.  A nominal far outside the box (the
shelf protocol's asks 2.3 rad/s where the box near known space allows 0.39) puts the
cost's target far away: the optimum is then the vertex of the active rows and the box
that lies furthest along it, and as the rows of nearby unknown cells come and go the
optimum jumps between vertices on either side of the boundary, step after step (the
camera reversed on 17 % of the steps of test/wall_bracket, seed 0; docs/protocol.md,
"Where Splat-CBF reverses").  ``"held"`` scales it only at a step that follows one of
the same motion whose optimum had an active hard row (a motion held at a boundary), so a
free motion keeps the component-wise clip of the paper's filter.  Only the cost changes,
as for the command rate.

>>> from kinova_splat.robot.model import RobotModel
>>> from kinova_splat.cbf.barriers.joint_limits import JointLimitBarrier
>>> robot = RobotModel.gen3()
>>> f = SafetyFilter(robot, [JointLimitBarrier(robot)])
>>> res = f.solve(robot.configuration("home"), np.zeros(7))
>>> float(abs(res.u).max()), res.fallback
(0.0, False)
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
import proxsuite

from kinova_splat._validate import as_array, check_scalar
from kinova_splat.cbf.barrier import Barrier, BarrierValue, Constraint
from kinova_splat.cbf.interface import MapView, StepContext
from kinova_splat.cbf.slack import SlackWeight
from kinova_splat.errors import ConfigError, InfeasibleQPError, KinovaSplatError, UnknownNameError

log = logging.getLogger(__name__)
_BIG = 1e20  # proxsuite's "no bound"
_STEP_TOL = 2e-4  # [m] slack of the speed scaling for pruning bounds (2 × prune_tol)
_PX = proxsuite.proxqp


@dataclass
class FilterConfig:
    # "operational" (default; OSCBF's velocity-control objective) or "identity"
    weighting: str = "operational"
    task_frame: str | None = None  # operational weighting frame (default: camera frame)
    task_weight: float = 1.0  # W_o = diag(task_weight · I₃, rotation_weight · I₃)
    rotation_weight: float = 1.0
    joint_weight: float = 1.0  # W_j = joint_weight · I (null space)
    pinv_damping: float = 1e-3  # damping of J⁺ [m]
    # the input box, as a share of the robot's limits (see "Speed" in the module docstring):
    # speed="adaptive" (default): s·limits with
    # s = min(velocity_scale, max(near_velocity_scale, min_b scale_bound_b)),
    # scale_bound_b by default (h_b − tol)/Λ_b;
    # speed="fixed": velocity_scale·limits always
    speed: str = "adaptive"
    velocity_scale: float = 1.0
    near_velocity_scale: float = 0.3
    eps_abs: float = 1e-9  # proxsuite absolute tolerance
    # proxsuite iterations.  Safety-only shelf steps: median 11, p90 17, max 91 (400 bench
    # states).  A strong perception row (|∇h_p| ≈ 50) against a small fixed slack weight took
    # ~150 from a cold start and more when warm-started: with 200, 12 steps of one ablation
    # run fell back to the brake; with 1000, none did.  An infeasible problem (which proxsuite
    # reports as MAX_ITER, not as infeasible) cost 13 s at 1000 and 60 ms at 200, so the
    # first solve gets 200 and a MAX_ITER is retried cold with retry_iter_factor (10) x 200
    max_iter: int = 200
    feasibility_tol: float = 1e-6  # accepted row/bound violation of a returned command
    active_tol: float = 1e-6  # a row with A u − b below this is reported active
    retry_iter_factor: int = 10  # MAX_ITER on a feasible problem: one cold retry with 10x
    # ... and this absolute tolerance (the residuals' floor: a recorded unknown-space step,
    # 97 rows of norms 1e-3 to 12, stalled with its dual residual at 1.4e-9 after 2,459
    # iterations at 1e-9 and solved in 16 at 1e-8; 1e-7 moves the command by under 1e-6)
    retry_eps_abs: float = 1e-7
    raise_on_failure: bool = False  # True: let InfeasibleQPError propagate
    recovery_weight: float = 1e4  # row-violation weight of the recovery QP (see _fallback)
    dt: float = 0.02  # [s] control period (StepContext.dt; ShelfEnv.control_dt)
    # next-state check (see "Next-state check" in the module docstring): the returned
    # command must satisfy every hard row's discrete-time condition at q + u·dt
    next_state_check: bool = True
    next_state_iters: int = 4  # re-solves with tightened rows before the brake
    next_state_tol: float = 1e-7  # [units of h] accepted shortfall of h(q + u dt)
    # the check's shortcuts: proven next-value bounds and value-only evaluation (False:
    # every checked barrier is computed in full at q + u·dt, slower; the decisions of one
    # check are the same, later values differ in the last digits through the soft-mins'
    # warm start, below their pruning bound)
    next_state_bounds: bool = True
    # trust region of the soft rows (module docstring, "Soft rows' trust"): False is the
    # paper's filter
    soft_trust: bool = False
    # command-rate weight ρ (module docstring, "Command rate"): 0 is the paper's filter
    rate_weight: float = 0.0
    # the soft rows' slack weight (module docstring, "Soft rows in command units"): "raw"
    # (the paper's ½ξδ²) or "command" (ξ / max(‖a‖²_{P⁻¹}, 1) per row)
    soft_scale: str = "raw"
    # scale u_ref uniformly into this step's input box before the QP (its direction kept):
    # "off" (the paper's filter), "always", or "held" (only after a step of the same
    # motion whose optimum had an active hard row); module docstring, "Reference in the box"
    reference_in_box: str = "off"


@dataclass(frozen=True)
class QPProblem:
    """The QP as sent to proxsuite: ``min ½xᵀHx + gᵀx, l ≤ Cx ≤ u, l_box ≤ x ≤ u_box``."""

    H: np.ndarray
    g: np.ndarray
    C: np.ndarray
    l: np.ndarray
    u: np.ndarray
    l_box: np.ndarray
    u_box: np.ndarray
    names: tuple[str, ...]
    n_soft: int


@dataclass(frozen=True)
class FilterResult:
    """What one :meth:`SafetyFilter.solve` returns."""

    u: np.ndarray  # [nv] command (rad/s)
    slack: np.ndarray  # [n_soft] δ* ≥ 0
    multipliers: np.ndarray  # [m] λ ≥ 0 per row (hard rows first, then soft)
    box_multipliers: np.ndarray  # [nv + n_soft]
    names: tuple[str, ...]  # [m] row names
    active: tuple[str, ...]  # names of active rows
    h: np.ndarray  # [m] barrier values of the rows (inf for padding)
    h_min: float  # min h over valid hard rows
    xi: float  # slack weight used
    solve_ms: float  # QP update + solve
    step_ms: float  # whole step: kinematics, barriers, QP
    status: str
    iterations: int
    fallback: bool
    values: dict[str, BarrierValue] = field(default_factory=dict)  # per barrier, by label
    frontier_distance: float = float("inf")  # d_k the slack weight used [m]
    speed_scale: float = 1.0  # s: the input box of this step is s · control_bounds()
    speed_limiter: str = ""  # label of the barrier that set s ("" when none did)
    next_state_resolves: int = 0  # re-solves the next-state check needed (0: passed at once)


REFERENCE_IN_BOX = ("off", "always", "held")  # FilterConfig.reference_in_box
SOFT_SCALES = ("raw", "command")  # FilterConfig.soft_scale


@dataclass
class FilterEvent:
    time: float
    status: str
    message: str
    h_min: float


@dataclass
class _StepRecord:
    """Per-solve state shared by the stages of one :meth:`SafetyFilter.solve`:
    ``b_safe`` (the hard rows' bounds without their buffers, ``−α(h)``), ``b_raw`` (the
    hard rows' bounds before buffer capping) and ``bounds`` (each barrier's step bound,
    evaluated once: speed scaling and the next-state check both ask)."""

    b_safe: np.ndarray = field(default_factory=lambda: np.zeros(0))
    b_raw: np.ndarray = field(default_factory=lambda: np.zeros(0))
    bounds: dict[tuple[str, int], float | None] = field(default_factory=dict)
    hardened: bool = False  # the slack's hard mode made soft rows hard in this solve


class SafetyFilter:
    """CBF-QP safety filter of a robot (see the module docstring).

    ``world`` is the map view the barriers read (a fresh empty one by default; a controller
    shares its own and updates it after every integrated frame).
    """

    def __init__(
        self,
        robot,
        barriers: list[Barrier],
        slack: SlackWeight | None = None,
        config: FilterConfig | None = None,
        world: MapView | None = None,
    ):
        self.robot = robot
        self.barriers = list(barriers)
        labels = [b.label for b in self.barriers]
        dup = sorted({x for x in labels if labels.count(x) > 1})
        if dup:
            raise ConfigError(f"barrier labels must be unique; repeated: {dup} (set 'label')")
        self.slack = slack if slack is not None else SlackWeight()
        self.config = config or FilterConfig()
        self.world = world if world is not None else MapView()
        c = self.config
        if c.weighting not in ("identity", "operational"):
            raise UnknownNameError(
                f"unknown weighting {c.weighting!r}; use 'identity' or 'operational'"
            )
        if c.speed not in ("adaptive", "fixed"):
            raise UnknownNameError(f"unknown speed mode {c.speed!r}; use 'adaptive' or 'fixed'")
        check_scalar("velocity_scale", c.velocity_scale, lo=0.0, lo_open=True)
        check_scalar("near_velocity_scale", c.near_velocity_scale, lo=0.0, lo_open=True)
        check_scalar("rate_weight", c.rate_weight, lo=0.0)
        if c.soft_scale not in SOFT_SCALES:
            raise UnknownNameError(f"unknown soft_scale {c.soft_scale!r}; use one of {SOFT_SCALES}")
        if c.reference_in_box not in REFERENCE_IN_BOX:
            raise UnknownNameError(
                f"unknown reference_in_box {c.reference_in_box!r}; use one of {REFERENCE_IN_BOX}"
            )
        self.task_frame = c.task_frame
        if self.task_frame is not None:
            robot.frame_id(self.task_frame)
        self._lo, self._hi = robot.control_bounds()
        self.u_lo, self.u_hi = c.velocity_scale * self._lo, c.velocity_scale * self._hi
        self._soft_barriers = [b for b in self.barriers if b.soft]
        # the soft rows' last step (key, names, h, valid, promised rate, cap): soft_trust
        self._trust: tuple | None = None
        # the last returned command and its motion (rate_weight)
        self._u_last: tuple[int, np.ndarray] | None = None
        self._held: tuple[int, bool] | None = None  # (motion, a hard row was active)
        self.events: list[FilterEvent] = []
        self.retries = 0  # solves that needed the cold retry
        self.relaxations = 0  # solves whose buffers were dropped after a failure
        self.short_accepted = 0  # next-state checks passed on h(q⁺) ≥ 0 alone (see docstring)
        self.next_state_proven = 0  # barriers whose next-state check a bound proved (per solve)
        self._step = _StepRecord()  # what one solve derives and later stages read
        self._qp: Any = None
        self._dims: tuple[int, int] | None = None
        self.last_problem: QPProblem | None = None

    # ------------------------------------------------------------------ cost
    def cost_matrix(self) -> np.ndarray:
        """``P`` [nv, nv] at the robot's current state."""
        nv = self.robot.nu
        if self.config.weighting == "identity":
            return np.eye(nv)
        c = self.config
        if self.task_frame is None:
            J = self.robot.camera_jacobian(reference="world")  # [6, nv]
        else:
            J = self.robot.frame_jacobian(self.task_frame, reference="world")
        mass = getattr(self.robot, "mass_matrix", None)
        d2I = c.pinv_damping**2 * np.eye(J.shape[0])
        if mass is not None:  # OSCBF: the dynamically consistent inverse M⁻¹Jᵀ(JM⁻¹Jᵀ)⁻¹
            MinvJt = np.linalg.solve(mass(), J.T)
            Jbar = MinvJt @ np.linalg.inv(J @ MinvJt + d2I)
        else:  # a robot without inertias: the damped pseudo-inverse
            Jbar = J.T @ np.linalg.inv(J @ J.T + d2I)
        N = np.eye(nv) - Jbar @ J
        w_o = np.array([c.task_weight] * 3 + [c.rotation_weight] * 3) ** 2
        P = c.joint_weight**2 * N.T @ N + J.T @ (w_o[:, None] * J)
        return 0.5 * (P + P.T) + 1e-9 * np.eye(nv)

    # ------------------------------------------------------------------ rows
    def context(self, u_ref, motion: int = 0, perceive: bool = True, goal=None) -> StepContext:
        """The step context at the robot's current state."""
        return StepContext(self.robot, u_ref, self.world, self.config.dt, motion, perceive, goal)

    def constraints(
        self, ctx: StepContext, extra_soft: Constraint | None = None
    ) -> tuple[Constraint, Constraint, dict[str, BarrierValue]]:
        """Hard and soft rows in the context, and every barrier's value by label."""
        nv = self.robot.nu
        hard: list[Constraint] = []
        soft: list[Constraint] = []
        values: dict[str, BarrierValue] = {}
        safe: list[np.ndarray] = []  # per hard barrier: its rows' b without the buffer
        for b in self.barriers:
            if b.soft and not ctx.perceive:
                continue  # no frame will be integrated: no perception row this step
            rows, v = b.rows(ctx)
            (soft if b.soft else hard).append(rows)
            values[b.label] = v
            if not b.soft:
                h0 = np.where(rows.valid, rows.h, 0.0)
                rate = b.alpha(h0 - b.buffer) - b.alpha(h0) if b.buffer else 0.0
                safe.append(np.where(rows.valid, rows.b + rate, rows.b))
        if extra_soft is not None:
            soft.append(extra_soft)
        self._n_safety = sum(c.m for c in hard)  # rows of safety barriers (first in `hard`)
        if self.slack.hard:
            self._step.hardened = any(c.m for c in soft)
            safe += [c.b for c in soft]
            hard, soft = hard + soft, []
        self._step.b_safe = np.concatenate(safe) if safe else np.zeros(0)
        return Constraint.stack(hard, nv), Constraint.stack(soft, nv, soft=True), values

    def _cap_buffer_rows(self, hard: Constraint, lo=None, hi=None) -> Constraint:
        """Inside a row's sampled-data buffer (``0 ≤ h < buffer``) the row asks ``h`` to
        grow at ``α(buffer − h)``; cap that ask at half of what the input box allows the row
        alone (``½ max_{u ∈ box} A_i u``), never below the buffer-free ``−α(h)``, so that a
        row with a small gradient cannot make the QP infeasible by itself."""
        b, bs = hard.b, self._step.b_safe
        self._step.b_raw = b
        over = hard.valid & (b > bs) & (b > 0)
        if not over.any():
            return hard
        A = hard.A[over]
        lo = self.u_lo if lo is None else lo
        hi = self.u_hi if hi is None else hi
        reach = np.maximum(A * hi, A * lo).sum(axis=1)
        b = b.copy()
        b[over] = np.maximum(bs[over], np.minimum(b[over], 0.5 * reach))
        return replace(hard, b=b)

    # ------------------------------------------------------------------ solve
    def solve(
        self,
        q,
        u_ref,
        soft_rows: Constraint | None = None,
        frontier_distance: float | None = None,
        motion: int = 0,
        perceive: bool = True,
        goal=None,
    ) -> FilterResult:
        """Filter ``u_ref`` [nu] at state ``q``; see the module docstring for the fallback.

        ``soft_rows``: extra soft rows for this step; ``frontier_distance``: override of the
        slack weight's cue (default: from the soft barriers' diagnostics); ``motion``: the
        controller's motion counter (:attr:`StepContext.motion`); ``perceive``: False leaves
        the soft barriers out of this step (:attr:`StepContext.perceive`); ``goal``: the
        motion's goal camera pose (:attr:`StepContext.goal`).
        """
        t0 = time.perf_counter()
        robot = self.robot
        q = robot.check_q(q)
        u_ref = as_array("u_ref", u_ref, (robot.nu,))
        if soft_rows is not None:
            if not isinstance(soft_rows, Constraint):
                raise KinovaSplatError("soft_rows must be a Constraint (see Constraint.checked)")
            soft_rows = Constraint.checked(
                soft_rows.A, soft_rows.b, soft_rows.h, soft_rows.names, True, robot.nu
            )
        robot.update(q)
        ctx = self.context(u_ref, motion, perceive, goal)
        self._step = _StepRecord()
        hard, soft, values = self.constraints(ctx, soft_rows)
        if self.config.speed == "fixed":  # the box of the constructor
            scale, limiter = self.config.velocity_scale, ""
        else:
            scale, limiter = self.speed_scale(ctx, values)
            self.u_lo, self.u_hi = scale * self._lo, scale * self._hi
        if frontier_distance is None and not self._soft_barriers:
            frontier_distance = np.inf
        elif frontier_distance is None:
            cues = [
                getattr(values[b.label].info, "frontier_distance", np.inf)
                for b in self._soft_barriers
                if b.label in values
            ]
            frontier_distance = float(min(cues, default=np.inf))
        xi = self.slack.weight(frontier_distance) if soft.m else 0.0
        hard = self._cap_buffer_rows(hard)
        trust = self._trust_cap(ctx, soft) if self.config.soft_trust and soft.m else None
        if trust is not None:
            soft = replace(soft, b=np.where(soft.valid, np.minimum(soft.b, trust), soft.b))
        else:
            self._trust = None
        if self._reference_into_box(motion):
            u_ref = self._into_box(u_ref)
        prob = self._build(self._rate_target(u_ref, motion), hard, soft, xi)
        self.last_problem = prob
        try:
            try:
                x, z, zb, status, iters, t_qp = self._solve(prob)
            except InfeasibleQPError as first:
                prob, hard = self._relaxed(prob, hard, first)
                self.last_problem = prob
                x, z, zb, status, iters, t_qp = self._retry(prob, first)
        except InfeasibleQPError as exc:
            if self.config.raise_on_failure:
                raise
            res = self._fallback(exc, hard, soft, xi, t0, values, frontier_distance)
            self._remember(motion, res.u, held=True)
            return replace(res, speed_scale=scale, speed_limiter=limiter)
        nv = robot.nu
        checks = 0
        if self.config.next_state_check:
            try:
                x, z, zb, status, iters, t_qp, checks = self._next_state(
                    ctx, q, prob, hard, values, scale, (x, z, zb, status, iters, t_qp)
                )
            except InfeasibleQPError as exc:
                if self.config.raise_on_failure:
                    raise
                res = self._fallback(exc, hard, soft, xi, t0, values, frontier_distance)
                self._remember(motion, res.u, held=True)
                return replace(res, speed_scale=scale, speed_limiter=limiter)
        u, delta = x[:nv].copy(), np.maximum(x[nv:], 0.0)
        if soft.m:
            self.slack.observe(delta)
        if trust is not None:
            self._trust = (
                self._trust_key(ctx),
                soft.names,
                soft.h.copy(),
                soft.valid.copy(),
                soft.A @ u + self._soft_drift(values, soft.m),
                trust,
            )
        lam = np.maximum(-z, 0.0)  # proxsuite: z < 0 on an active lower bound
        rows = np.concatenate([hard.A @ u, soft.A @ u + delta]) - prob.l
        valid = np.concatenate([hard.valid, soft.valid])
        act = np.flatnonzero(valid & ((rows < self.config.active_tol) | (lam > 1e-9)))
        active = tuple(prob.names[i] for i in act)
        self._remember(motion, u, held=bool(np.any(act < hard.m)))
        hv = hard.h[hard.valid]
        return FilterResult(
            u,
            delta,
            lam,
            zb,
            prob.names,
            active,
            np.concatenate([hard.h, soft.h]),
            float(hv.min()) if hv.size else np.inf,
            xi,
            t_qp,
            (time.perf_counter() - t0) * 1e3,
            status,
            iters,
            False,
            values,
            frontier_distance,
            scale,
            limiter,
            checks,
        )

    def _remember(self, motion: int, u: np.ndarray, held: bool) -> None:
        """What the next step of the same motion reads of this one: the returned command
        (the rate blend's ``u_last``) and whether a hard row held it (``"held"`` mode).
        A fallback counts as held: its command is the brake or the least-violating one."""
        self._u_last = (motion, np.array(u, float, copy=True))
        self._held = (motion, bool(held))

    def _reference_into_box(self, motion: int) -> bool:
        mode = self.config.reference_in_box
        if mode == "always":
            return True
        held = self._held
        return mode == "held" and held is not None and held[0] == motion and held[1]

    def _into_box(self, u_ref: np.ndarray) -> np.ndarray:
        """``u_ref`` scaled by the largest factor in (0, 1] that puts it in the input box
        ``[u_lo, u_hi]`` (its direction kept); unchanged when it is inside."""
        with np.errstate(divide="ignore", invalid="ignore"):
            over = np.where(
                u_ref > 0, u_ref / self.u_hi, np.where(u_ref < 0, u_ref / self.u_lo, 0.0)
            )
        r = float(np.max(over, initial=0.0))
        return u_ref / r if r > 1.0 else u_ref

    def _rate_target(self, u_ref: np.ndarray, motion: int) -> np.ndarray:
        """The reference the QP's cost tracks: ``u_ref``, or with ``rate_weight`` ρ the blend
        ``(u_ref + ρ u_last) / (1 + ρ)`` (module docstring, "Command rate"; ``u_last`` = 0
        at a new motion)."""
        rho = float(self.config.rate_weight)
        if rho <= 0.0:
            return u_ref
        last = self._u_last
        u_last = last[1] if last is not None and last[0] == motion else np.zeros_like(u_ref)
        return (u_ref + rho * u_last) / (1.0 + rho)

    def _soft_drift(self, values: dict[str, BarrierValue], m: int) -> np.ndarray:
        """The soft rows' drift terms ``L_f h`` [m] (zero for rows without one, and for
        extra soft rows given to :meth:`solve`), in the rows' order."""
        parts = []
        for b in self._soft_barriers:
            v = values.get(b.label)
            if v is not None:
                parts.append(np.zeros(v.h.size) if v.drift is None else np.asarray(v.drift, float))
        d = np.concatenate(parts) if parts else np.zeros(0)
        return np.concatenate([d, np.zeros(m - d.size)])

    @staticmethod
    def _trust_key(ctx: StepContext) -> tuple:
        return (ctx.world.token, ctx.world.version, ctx.motion)

    def _trust_cap(self, ctx: StepContext, soft: Constraint) -> np.ndarray:
        """Each soft row's cap on its demanded rate this step (module docstring, "Soft
        rows' trust"): inf at the first step of a motion or after a map update; half the
        rate the last command promised where the step delivered less than a quarter of
        it; the last cap doubled where it delivered at least 3/4."""
        cap = np.full(soft.m, np.inf)
        last = self._trust
        if last is None or last[0] != self._trust_key(ctx) or last[1] != soft.names:
            return cap
        _, _, h0, valid0, promised, cap0 = last
        cap = cap0.copy()
        got = (soft.h - h0) / self.config.dt
        asked = soft.valid & valid0 & (promised > 1e-9)
        short = asked & (got < 0.25 * promised)
        cap[short] = 0.5 * promised[short]
        kept = asked & (got >= 0.75 * promised)
        cap[kept] *= 2.0
        return cap

    def _relaxed(self, prob: QPProblem, hard: Constraint, exc: InfeasibleQPError):
        """After a failed solve: the problem with every hard row's buffer dropped (rows
        ``A u ≥ −α(h)``; with every ``h ≥ 0`` the brake ``u = 0`` satisfies all of them for a
        velocity-controlled robot, so the problem is feasible), logged; unchanged when no
        row carries a buffer above its buffer-free bound."""
        bs = self._step.b_safe
        over = hard.valid & (hard.b > bs)
        if not over.any():
            return prob, hard
        b = np.where(over, bs, hard.b)
        self._step.b_raw = b
        lo = prob.l.copy()
        lo[: hard.m] = np.where(hard.valid, b, lo[: hard.m])
        log.info(
            "safety QP: %s; buffers of %s dropped for this step",
            exc,
            ", ".join(n for n, o in zip(hard.names, over) if o),
        )
        self.relaxations += 1
        return replace(prob, l=lo), replace(hard, b=b)

    def _retry(self, prob: QPProblem, first: InfeasibleQPError):
        """Solve again from a cold, freshly built QP (``retry_iter_factor`` × the budget
        after ``MAX_ITER_REACHED``: a feasible but slowly converging problem)."""
        self._dims = None
        budget = self.config.max_iter
        # a MAX_ITER is retried with a larger budget (a feasible but slowly converging
        # problem), except in the slack's hard mode with soft rows made hard: there a
        # conflict of the perception row with the safety rows is the expected cause, and a
        # 10x budget per step only delays the documented brake (measured: the hard arm of
        # the ablation took 38 min for one run)
        eps = None
        if first.status == "PROXQP_MAX_ITER_REACHED" and not self._step.hardened:
            budget *= self.config.retry_iter_factor
            eps = max(self.config.eps_abs, self.config.retry_eps_abs)
        sol = self._solve(prob, cold=True, max_iter=budget, eps_abs=eps)
        self.retries += 1
        log.info("safety QP: %s, solved on a cold retry (%d iterations)", first, sol[4])
        return sol

    # ------------------------------------------------------------------ next-state check
    def _rows_to_check(
        self, ctx: StepContext, values: dict[str, BarrierValue], hard: Constraint, scale: float
    ) -> list[tuple[Barrier, slice, np.ndarray]]:
        """``(barrier, its rows in the hard stack, rows to check)`` for the next-state check.

        A live row needs no check when the barrier's step bound proves it: ``h`` drops by at
        most ``s·Λ`` in one period, so ``dt·b₀ ≤ −s·Λ`` already gives ``h_{k+1} ≥ h + dt·b₀``
        (``b₀`` the row's bound without its buffer).
        """
        out = []
        start, dt = 0, self.config.dt
        for b in self.barriers:
            if b.soft:
                continue
            v = values[b.label]
            sl = slice(start, start + v.h.size)
            start += v.h.size
            if not b.next_state_check or v.h.size == 0:
                continue
            need = hard.valid[sl].copy()
            lam = self._step_bound(b, ctx, v)
            if lam is not None:
                need &= dt * self._step.b_safe[sl] > -scale * lam
            if need.any():
                out.append((b, sl, need))
        return out

    def _shortfall(self, ctx, q, u, hard: Constraint, checks, values) -> tuple[np.ndarray, float]:
        """Per hard row, ``max(0, h + dt·b − h(q + u·dt))`` over the rows of ``checks``, and
        the smallest checked ``h(q + u·dt)`` (inf: none).  A barrier whose
        :meth:`~kinova_splat.cbf.barrier.Barrier.next_value_bound` proves every checked
        row's target (and ``h ≥ 0``) for this ``u`` is not evaluated at ``q + u·dt``."""
        robot, dt = self.robot, self.config.dt
        short = np.zeros(hard.m)
        h_next = np.inf
        step = getattr(robot, "step", None)
        fast = self.config.next_state_bounds
        if fast and step is None:  # the bounds are for q + u·dt
            todo = []
            for b, sl, need in checks:
                lb = b.next_value_bound(ctx, values[b.label], u)
                if lb is not None:
                    target = hard.h[sl] + dt * self._step.b_safe[sl]
                    ok = np.where(need, lb, np.inf)
                    if np.all(ok >= target) and ok.min() >= 0.0:
                        self.next_state_proven += 1
                        h_next = min(h_next, float(ok.min()))
                        continue
                todo.append((b, sl, need))
            checks = todo
            if not checks:
                return short, h_next
        robot.update(q + dt * u if step is None else step(q, u, dt))
        try:
            ctx1 = StepContext(robot, ctx.u_ref, ctx.world, dt, ctx.motion)
            for b, sl, need in checks:
                if fast:  # values only: no gradient is needed here
                    h1, valid1 = b.values(ctx1)
                else:
                    v1 = b.compute(ctx1)
                    h1, valid1 = v1.h, v1.valid
                live1 = np.ones(h1.size, bool) if valid1 is None else valid1
                # the discrete CBF condition of h ≥ 0: the row less its sampled-data buffer
                # (which stays as robustness to the plant's tracking lag)
                h0 = np.where(need, hard.h[sl], 0.0)
                target = h0 + dt * self._step.b_safe[sl]
                gap = np.where(need & live1, target - h1, 0.0)
                short[sl] = np.maximum(gap, 0.0)
                checked = h1[need & live1]
                if checked.size:
                    h_next = min(h_next, float(checked.min()))
        finally:
            robot.update(q)
        return short, h_next

    def _next_state(self, ctx, q, prob: QPProblem, hard: Constraint, values, scale, sol):
        """The next-state check of a solved command (see the module docstring).

        Returns the (possibly re-solved) solution tuple plus the number of re-solves; raises
        :class:`InfeasibleQPError` (status ``NEXT_STATE_CHECK``) when ``h(q + u·dt)`` still
        falls short after ``next_state_iters`` re-solves, each in a box half the size of the
        one before (the shortfall is the second-order term, quadratic in the command).
        """
        c = self.config
        checks = self._rows_to_check(ctx, values, hard, scale)
        if not checks:
            return (*sol, 0)
        nv = self.robot.nu
        t_total = sol[5]
        best = None  # (worst shortfall, sol) of the commands whose h(q⁺) stays ≥ 0
        for it in range(c.next_state_iters + 1):
            short, h_next = self._shortfall(ctx, q, sol[0][:nv], hard, checks, values)
            worst = float(short.max(initial=0.0))
            if worst <= c.next_state_tol:
                return (*sol[:5], t_total, it)
            if h_next >= 0.0 and (best is None or worst < best[0]):
                best = (worst, sol)
            if it == c.next_state_iters:
                break
            f = 0.5 ** (it + 1)
            box_lo, box_hi = f * self.u_lo, f * self.u_hi
            capped = self._cap_buffer_rows(replace(hard, b=self._step.b_raw), box_lo, box_hi)
            lo = prob.l.copy()
            lo[: hard.m] = np.where(hard.valid, capped.b, lo[: hard.m])
            l_box, u_box = prob.l_box.copy(), prob.u_box.copy()
            l_box[:nv], u_box[:nv] = box_lo, box_hi
            shrunk = replace(prob, l=lo, l_box=l_box, u_box=u_box)
            resolved = self._resolve(shrunk, capped)
            if resolved is None:  # no command in this box: the least short one, or the fallback
                break
            sol = resolved
            t_total += sol[5]
        row = hard.names[int(np.argmax(short))]
        if best is not None:
            # a gap that does not shrink with the box (a kink where a soft-min's nearest
            # cell changes, a pruned term crossing its cut) would otherwise brake the arm at
            # the same state step after step: the command whose next state keeps every
            # checked h ≥ 0 with the smallest gap is taken, and logged
            self.short_accepted += 1
            log.info(
                "next-state check: %r short of its row's target by %.3g after %d re-solves; "
                "taken (every checked h(q + u·dt) ≥ 0)",
                row,
                best[0],
                c.next_state_iters,
            )
            return (*best[1][:5], t_total, c.next_state_iters)
        raise InfeasibleQPError(
            f"next-state check: h(q + u·dt) of {row!r} below its row's target by {worst:.3g} "
            f"after {c.next_state_iters} re-solves",
            prob,
            "NEXT_STATE_CHECK",
        )

    def _resolve(self, shrunk: QPProblem, capped: Constraint):
        """A re-solve of the next-state check: the solve, a cold retry, then the same with
        every buffer dropped (module docstring, "Buffers and feasibility"); None when all
        three fail."""
        try:
            return self._solve(shrunk)
        except InfeasibleQPError as exc:
            try:
                return self._retry(shrunk, exc)
            except InfeasibleQPError as again:
                relaxed, _ = self._relaxed(shrunk, capped, again)
                try:
                    return self._retry(relaxed, again)
                except InfeasibleQPError:
                    return None

    def _step_bound(self, b: Barrier, ctx: StepContext, v: BarrierValue) -> float | None:
        """``b.step_bound`` at this step, evaluated once (speed scaling and the next-state
        check both ask; the cache is keyed by the value object of this step)."""
        key = (b.label, id(v))
        if key not in self._step.bounds:
            self._step.bounds[key] = b.step_bound(ctx, v)
        return self._step.bounds[key]

    def speed_scale(self, ctx: StepContext, values: dict[str, BarrierValue]) -> tuple[float, str]:
        """The box scale ``s`` of this step and the label of the barrier that set it."""
        c = self.config
        if c.speed == "fixed":
            return c.velocity_scale, ""
        s, limiter = c.velocity_scale, ""
        for b in self.barriers:
            if b.soft:
                continue
            v = values[b.label]
            bound = b.scale_bound(ctx, v, _STEP_TOL, self._step_bound(b, ctx, v))
            if bound is None:
                continue
            s_b = max(c.near_velocity_scale, bound)
            if s_b < s:
                s, limiter = s_b, b.label
        return s, limiter

    def _build(self, u_ref, hard: Constraint, soft: Constraint, xi: float) -> QPProblem:
        nv, ns = self.robot.nu, soft.m
        n, m = nv + ns, hard.m + ns
        P = self.cost_matrix()
        H = np.zeros((n, n))
        H[:nv, :nv] = P
        H[nv:, nv:] = np.diag(xi * self._soft_row_weights(P, soft))
        g = np.zeros(n)
        g[:nv] = -P @ u_ref
        C = np.zeros((m, n))
        C[: hard.m, :nv] = np.where(hard.valid[:, None], hard.A, 0.0)
        C[hard.m :, :nv] = soft.A
        C[hard.m :, nv:] = np.eye(ns)
        lo = np.concatenate([np.where(hard.valid, hard.b, -_BIG), soft.b])
        up = np.full(m, _BIG)
        l_box = np.concatenate([self.u_lo, np.zeros(ns)])
        u_box = np.concatenate([self.u_hi, np.full(ns, _BIG)])
        return QPProblem(H, g, C, lo, up, l_box, u_box, hard.names + soft.names, ns)

    def _soft_row_weights(self, P: np.ndarray, soft: Constraint) -> np.ndarray:
        """Each soft row's share of ξ (module docstring, "Soft rows in command units"): 1
        for the paper's rows (``soft_scale = "raw"``); with ``"command"``
        ``1 / max(‖a‖²_{P⁻¹}, 1)``, so a row whose rate changes by ``‖a‖_{P⁻¹}`` per unit
        of command (in the cost's metric) weighs its slack in that unit."""
        w = np.ones(soft.m)
        if self.config.soft_scale == "command" and soft.m:
            A = np.where(soft.valid[:, None], soft.A, 0.0)
            # P⁻¹ through the pseudo-inverse: P can be singular where no null-space or
            # task weight covers a direction (a row wholly along it keeps the paper's
            # weight; a nearly singular P, e.g. joint_weight = 0, softens it instead)
            n2 = np.einsum("ij,jk,ik->i", A, np.linalg.pinv(P, hermitian=True), A)
            w = 1.0 / np.maximum(n2, 1.0)
        return w

    def _solve(
        self,
        p: QPProblem,
        cold: bool = False,
        max_iter: int | None = None,
        eps_abs: float | None = None,
    ):
        n, m = p.H.shape[0], p.C.shape[0]
        t0 = time.perf_counter()
        if self._dims != (n, m):
            qp = _PX.dense.QP(n, 0, m, True)
            s = qp.settings
            # eps_abs (the MAX_ITER retry's tolerance) applies to a freshly built QP, which
            # the retry always asks for (_dims reset); a cold solve puts it back after
            eps = self.config.eps_abs if eps_abs is None else float(eps_abs)
            s.eps_abs, s.eps_rel = eps, 0.0
            # stop on the duality gap too: without it a warm start from the last step's
            # point and multipliers passes the residual test at once when only a bound moved
            # (H, g, C unchanged; e.g. the speed share's box), and returns the stale point
            s.check_duality_gap = True
            s.eps_duality_gap_abs, s.eps_duality_gap_rel = eps, 0.0
            s.max_iter = self.config.max_iter if max_iter is None else int(max_iter)
            s.initial_guess = (
                _PX.InitialGuess.NO_INITIAL_GUESS
                if cold
                else _PX.InitialGuess.WARM_START_WITH_PREVIOUS_RESULT
            )
            s.verbose = False
            qp.init(p.H, p.g, None, None, p.C, p.l, p.u, p.l_box, p.u_box)
            self._qp, self._dims = qp, (n, m)
        else:
            qp = self._qp
            qp.update(p.H, p.g, None, None, p.C, p.l, p.u, p.l_box, p.u_box)
        qp.solve()
        if cold:
            qp.settings.initial_guess = _PX.InitialGuess.WARM_START_WITH_PREVIOUS_RESULT
            qp.settings.max_iter = self.config.max_iter
            qp.settings.eps_abs = self.config.eps_abs
            qp.settings.eps_duality_gap_abs = self.config.eps_abs
        t_qp = (time.perf_counter() - t0) * 1e3
        r = qp.results
        status = str(r.info.status).split(".")[-1]
        x = np.array(r.x)
        if r.info.status != _PX.QPSolverOutput.PROXQP_SOLVED:
            self._dims = None  # start the next solve from scratch
            raise InfeasibleQPError(f"safety QP not solved: {status}", p, status)
        tol = self.config.feasibility_tol
        viol = max(
            float(np.max(p.l - p.C @ x, initial=0.0)),
            float(np.max(p.l_box - x, initial=0.0)),
            float(np.max(x - p.u_box, initial=0.0)),
        )
        if not np.all(np.isfinite(x)) or viol > tol:
            self._dims = None
            raise InfeasibleQPError(
                f"safety QP returned a point violating its rows by {viol:.3g}", p, "CHECK_FAILED"
            )
        z = np.array(r.z)
        return x, z[:m], z[m:], status, int(r.info.iter), t_qp

    def _recovery(self, hard: Constraint) -> np.ndarray | None:
        """The command that violates the hard rows least (always-feasible QP), or None.

        ``min_u,s ½ ε‖u‖² + ½ w‖s‖²  s.t.  A u + s ≥ b,  s ≥ 0,  u_lo ≤ u ≤ u_hi``.
        """
        nv, m = self.robot.nu, hard.m
        if m == 0:
            return None
        n = nv + m
        H = np.zeros((n, n))
        H[:nv, :nv] = 1e-6 * np.eye(nv)
        H[nv:, nv:] = self.config.recovery_weight * np.eye(m)
        C = np.hstack([hard.A, np.eye(m)])
        lb = np.concatenate([self.u_lo, np.zeros(m)])
        ub = np.concatenate([self.u_hi, np.full(m, _BIG)])
        qp = _PX.dense.QP(n, 0, m, True)
        qp.settings.eps_abs, qp.settings.max_iter, qp.settings.verbose = 1e-9, 2000, False
        qp.init(H, np.zeros(n), None, None, C, hard.b, np.full(m, _BIG), lb, ub)
        qp.solve()
        if qp.results.info.status != _PX.QPSolverOutput.PROXQP_SOLVED:
            return None
        u = np.clip(np.array(qp.results.x[:nv]), self.u_lo, self.u_hi)
        return u if np.all(np.isfinite(u)) else None

    def _fallback(
        self,
        exc: InfeasibleQPError,
        hard: Constraint,
        soft: Constraint,
        xi: float,
        t0: float,
        values: dict[str, BarrierValue],
        frontier_distance: float,
    ) -> FilterResult:
        """Brake (u = 0) inside the safe set; outside it, the least-violating command.

        With every safety ``h ≥ 0`` braking keeps ``ḣ = 0``: safe.  Once some ``h < 0`` (for
        instance a map update put a new Gaussian inside a sphere's margin) braking would hold
        the arm there for ever, so the filter returns the command of :meth:`_recovery`,
        which pushes the violated rows back toward feasibility within the velocity box.
        """
        self._trust = None  # no command of the filter's own: nothing promised
        hv = hard.h[hard.valid]
        h_min = float(hv.min()) if hv.size else np.inf
        n_s = getattr(self, "_n_safety", hard.m)
        hs = hard.h[:n_s][hard.valid[:n_s]]  # safety rows only (not a hardened perception row)
        brake = getattr(self.robot, "brake", None)  # a robot with acceleration input
        u = np.zeros(self.robot.nu) if brake is None else np.asarray(brake(self.config.dt))
        action = "braking (u = 0)" if brake is None else "braking (robot.brake)"
        if hs.size and hs.min() < 0:
            rec = self._recovery(hard)
            if rec is not None:
                u, action = rec, "recovering (least-violating command)"
        msg = f"{exc}; {action}. min hard h = {h_min:.4g}"
        log.warning(msg)
        self.events.append(FilterEvent(time.time(), exc.status, msg, h_min))
        nv = self.robot.nu
        m = hard.m + soft.m
        return FilterResult(
            u,
            np.zeros(soft.m),
            np.zeros(m),
            np.zeros(nv + soft.m),
            hard.names + soft.names,
            (),
            np.concatenate([hard.h, soft.h]),
            h_min,
            xi,
            0.0,
            (time.perf_counter() - t0) * 1e3,
            exc.status,
            0,
            True,
            values,
            frontier_distance,
        )
