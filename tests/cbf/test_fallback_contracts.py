"""What the filter sends to the solver and what it does when a solve fails, against hand
computations: the QP's matrices against the formula of the module docstring, the step
context every barrier sees, the buffer-free bounds of a dropped buffer (a nonlinear
``α``, the slack's hard mode, padding rows), the cold retry's budget and the counters of
retries, the recovery command against the closed-form minimiser of its QP, the brake and
its logged message, the check of a solver's point, a box that changes between warm solves,
and the solve times in milliseconds of a fake clock.  Solver failures are forced with a
spy on ``SafetyFilter._solve`` that records the problems it is given.
(Written against the survivors of the mutation run, docs/mutation.md.)"""

import logging

import numpy as np
import pytest

import kinova_splat.cbf.filter as filter_module
from kinova_splat.cbf import (
    Barrier,
    BarrierValue,
    Constraint,
    FilterConfig,
    SafetyFilter,
    SlackWeight,
)
from kinova_splat.cbf.barrier import PowerClassK
from kinova_splat.errors import InfeasibleQPError
from kinova_splat.nav.robots import DoubleIntegrator
from tests.cbf.test_filter_contracts import _AccelWall

BIG = 1e20
GAMMA = 10.0  # the default α(h) = 10 h
EPS_U, W_REC = 1e-6, 1e4  # the recovery QP's command and violation weights (_recovery)
MAX_ITER = "PROXQP_MAX_ITER_REACHED"


class _Linear(Barrier):
    """``h = h0 + a·(q − q0)``: a linear row with gradient ``a`` and value ``h0`` at ``q0``
    (exact in discrete time, so no next-state check)."""

    name = "lin"
    next_state_check = False

    def __init__(self, a, h0, q0, **kw):
        super().__init__(**kw)
        self.a, self.h0, self.q0 = np.asarray(a, float), float(h0), np.asarray(q0, float)

    def n_rows(self):
        return 1

    def compute(self, ctx):
        d = ctx.robot.q - self.q0
        moved = d != 0  # (an infinite gradient entry of a joint that did not move: no NaN)
        h = self.h0 + self.a[moved] @ d[moved]
        return BarrierValue(np.array([h]), self.a[None, :].copy())


class _Padded(_Linear):
    """A live linear row and a padding row (``valid`` False) with a nonzero gradient."""

    name = "padded"

    def n_rows(self):
        return 2

    def compute(self, ctx):
        v = super().compute(ctx)
        grad = np.vstack([v.grad, np.ones_like(v.grad)])
        return BarrierValue(np.r_[v.h, np.inf], grad, valid=np.array([True, False]))


def _e(robot, j, s=1.0):
    a = np.zeros(robot.nu)
    a[j] = s
    return a


def _lin(robot, q, j, h0, s=1.0, **kw):
    """A linear row on joint ``j`` (``∂h/∂q_j = s``) with value ``h0`` at ``q``."""
    kw.setdefault("label", f"lin{j}")
    return _Linear(_e(robot, j, s), h0, q, **kw)


def _cfg(**kw):
    kw.setdefault("weighting", "identity")
    kw.setdefault("speed", "fixed")
    return FilterConfig(**kw)


def _spy(f, fail=lambda call: True, status=MAX_ITER):
    """Replace ``f._solve`` by a recorder of ``(problem, kwargs)`` that raises an
    :class:`InfeasibleQPError` on the calls ``fail(call index)`` selects (and solves the
    others for real)."""
    calls = []
    real = f._solve

    def solve(p, **kw):
        calls.append((p, kw))
        if fail(len(calls) - 1):
            raise InfeasibleQPError("forced", p, status)
        return real(p, **kw)

    f._solve = solve
    return calls


def _events(caplog, level=logging.WARNING):
    return [r.getMessage() for r in caplog.records if r.levelno == level]


# ------------------------------------------------------------------ the QP as sent


def test_the_qp_matrices_follow_the_docstring(robot, capfd):
    """Hard rows ``A_h u ≥ b_h`` (a padding row: a zero row with no lower bound), soft rows
    ``A_s u + δ ≥ b_s``, no upper bounds, the box ``u_lo ≤ u ≤ u_hi, δ ≥ 0`` and the cost
    ``½‖u − u_ref‖² + ½ξ‖δ‖²`` (identity weighting, fixed ξ), with the solution meeting it."""
    q = robot.configuration("home")
    nv = robot.nu
    bars = [_lin(robot, q, 0, 0.05, s=-1.0), _Padded(_e(robot, 2, -1.0), 0.3, q)]
    f = SafetyFilter(robot, bars, slack=SlackWeight(mode="fixed", xi_fixed=7.0), config=_cfg())
    A_s = np.zeros((2, nv))
    A_s[0, 1], A_s[1, 3] = 1.0, -1.0
    soft = Constraint.checked(A_s, [0.2, 0.1], [0.0, 0.0], ["s0", "s1"], soft=True, nv=nv)
    u_ref = np.linspace(-0.3, 0.3, nv)
    res = f.solve(q, u_ref, soft_rows=soft)
    p = f.last_problem
    H = np.zeros((nv + 2, nv + 2))
    H[:nv, :nv] = np.eye(nv)
    H[nv:, nv:] = 7.0 * np.eye(2)
    np.testing.assert_array_equal(p.H, H)
    np.testing.assert_array_equal(p.g, np.r_[-u_ref, 0.0, 0.0])
    C = np.zeros((5, nv + 2))
    C[0, 0], C[1, 2] = -1.0, -1.0  # the live rows; row 2 is padding: all zero
    C[3:, :nv], C[3:, nv:] = A_s, np.eye(2)
    np.testing.assert_array_equal(p.C, C)
    np.testing.assert_allclose(p.l, [-GAMMA * 0.05, -GAMMA * 0.3, -BIG, 0.2, 0.1])
    np.testing.assert_array_equal(p.u, np.full(5, BIG))
    lo, hi = robot.control_bounds()
    np.testing.assert_array_equal(p.l_box, np.r_[lo, 0.0, 0.0])
    np.testing.assert_array_equal(p.u_box, np.r_[hi, BIG, BIG])
    assert p.names == ("lin[0]", "padded[0]", "padded[1]", "s0", "s1") and p.n_soft == 2
    assert not res.fallback and res.xi == 7.0
    x = np.r_[res.u, res.slack]
    assert np.all(p.C @ x >= p.l - 1e-6)
    # the optimum by hand: the hard row (u₀ ≤ γh = 0.5) is inactive at u_ref₀ = −0.3; each
    # soft row trades ½(u − u_ref)² against ½ξδ²: u = u_ref + ξ/(1 + ξ)·(b − A u_ref)/A
    # (to 2e-4: proxsuite stops on the primal and dual residuals, not on the duality gap,
    # and here returns u₁ = 0.150066 for 0.15 after 3 iterations)
    assert res.u[0] == pytest.approx(u_ref[0], abs=1e-7)
    np.testing.assert_allclose(res.u[1], u_ref[1] + 7.0 / 8.0 * (0.2 - u_ref[1]), atol=2e-4)
    np.testing.assert_allclose(res.u[3], u_ref[3] - 7.0 / 8.0 * (0.1 + u_ref[3]), atol=2e-4)
    # both soft rows bind (λ = ξδ > 0): active, even where the solver's point leaves them
    # a little above their bound (here by 2e-5 and 8e-5 > active_tol)
    assert res.active == ("s0", "s1") and np.all(res.multipliers[3:] > 0.05)
    assert capfd.readouterr().out == ""  # the solver runs quietly


def test_the_constraints_are_flagged_hard_and_soft(robot):
    q = robot.configuration("home")
    soft_bar = _lin(robot, q, 1, 0.2, soft=True, label="look")
    f = SafetyFilter(robot, [_lin(robot, q, 0, 0.05, s=-1.0), soft_bar], config=_cfg())
    robot.update(q)
    hard, soft, values = f.constraints(f.context(np.zeros(robot.nu)))
    assert hard.soft is False and soft.soft is True
    assert hard.names == soft.names == ("lin[0]",) and hard.m == soft.m == 1
    assert hard.b[0] == pytest.approx(-GAMMA * 0.05) and soft.b[0] == pytest.approx(-GAMMA * 0.2)
    assert set(values) == {"lin0", "look"}


class _Recorder(_Linear):
    """A linear row that records the step context it is given."""

    def compute(self, ctx):
        self.seen = ctx
        return super().compute(ctx)


def test_the_step_context_defaults_and_what_the_barriers_see(robot):
    q = robot.configuration("home")
    rec = _Recorder(_e(robot, 0, -1.0), 0.5, q, label="rec")
    f = SafetyFilter(robot, [rec], config=_cfg(dt=0.03))
    u = np.full(robot.nu, 0.1)
    ctx = f.context(u)
    assert ctx.robot is robot and ctx.world is f.world and ctx.dt == 0.03
    np.testing.assert_array_equal(ctx.u_ref, u)
    assert ctx.motion == 0 and ctx.perceive is True and ctx.goal is None
    goal = np.arange(7.0)
    f.solve(q, u, motion=3, goal=goal)
    seen = rec.seen
    np.testing.assert_array_equal(seen.u_ref, u)
    assert seen.motion == 3 and seen.perceive is True and seen.goal is goal


def test_a_hard_barrier_after_a_skipped_soft_one_keeps_its_rows(robot):
    """``perceive=False`` leaves out the soft barriers, not the ones after them."""
    q = robot.configuration("home")
    look = _Recorder(_e(robot, 1, 1.0), 0.2, q, soft=True, label="look")
    wall = _Recorder(_e(robot, 0, -1.0), 0.01, q, label="wall")
    f = SafetyFilter(robot, [look, wall], config=_cfg())
    res = f.solve(q, np.r_[1.0, np.zeros(robot.nu - 1)], perceive=False)
    assert not hasattr(look, "seen") and wall.seen.perceive is False
    assert res.names == ("lin[0]",) and set(res.values) == {"wall"}
    assert res.u[0] == pytest.approx(GAMMA * 0.01, abs=1e-7)


# ------------------------------------------------------------------ dropped buffers, retry


def test_dropped_buffers_use_the_buffer_free_bound_of_a_nonlinear_alpha(robot, caplog):
    """``α(h) = 5·sign(h)·|h|^½``, ``h = 0.04``, buffer 0.03: the row asks
    ``A u ≥ −α(h − 0.03) = −0.5``; dropped, ``A u ≥ −α(0.04) = −1``.  A padding row keeps
    its ``−1e20``.  The relaxed problem is retried cold with 10× the budget and logged."""
    q = robot.configuration("home")
    alpha = PowerClassK(gamma=5.0, power=0.5)
    bar = _Padded(_e(robot, 0, -1.0), 0.04, q, alpha=alpha, buffer=0.03, label="pw")
    f = SafetyFilter(robot, [bar], config=_cfg(next_state_check=False))
    calls = _spy(f, fail=lambda i: i == 0)
    with caplog.at_level(logging.INFO):
        res = f.solve(q, np.r_[5.0, np.zeros(robot.nu - 1)])
    assert len(calls) == 2 and not res.fallback
    np.testing.assert_allclose(calls[0][0].l, [-0.5, -BIG])
    np.testing.assert_allclose(calls[1][0].l, [-1.0, -BIG])
    assert calls[0][1] == {} and calls[1][1] == {"cold": True, "max_iter": 2000, "eps_abs": 1e-7}
    assert f.relaxations == 1 and f.retries == 1 and f.last_problem is calls[1][0]
    info = _events(caplog, logging.INFO)
    assert info[0] == "safety QP: forced; buffers of padded[0] dropped for this step"
    assert info[1] == f"safety QP: forced, solved on a cold retry ({res.iterations} iterations)"
    assert res.u[0] == pytest.approx(1.0, abs=1e-7)  # the dropped row −u₀ ≥ −1 binds


def test_hard_mode_drops_safety_buffers_and_brakes_on_a_violated_perception_row(robot, caplog):
    """Slack mode "hard": the perception row is a hard row with its own bound as the
    buffer-free one; the wall's buffer is dropped (``−γ(h − β) → −γh``).  The perception
    row is violated (``h < 0``) but every safety row holds, so the fallback brakes (the
    recovery is for violated safety rows only)."""
    q = robot.configuration("home")
    wall = _lin(robot, q, 0, 0.05, s=-1.0, buffer=0.02, label="wall")
    f = SafetyFilter(robot, [wall], slack=SlackWeight(mode="hard"), config=_cfg())
    look = Constraint.checked(_e(robot, 1)[None], [0.5], [-0.1], ["look"], soft=True, nv=7)
    calls = _spy(f)
    with caplog.at_level(logging.INFO):
        res = f.solve(q, np.zeros(robot.nu), soft_rows=look)
    assert [c[0].names for c in calls] == [("lin[0]", "look")] * 2
    np.testing.assert_allclose(calls[0][0].l, [-GAMMA * 0.03, 0.5])
    np.testing.assert_allclose(calls[1][0].l, [-GAMMA * 0.05, 0.5])
    assert res.fallback and res.h_min == pytest.approx(-0.1)
    np.testing.assert_array_equal(res.u, np.zeros(robot.nu))
    assert _events(caplog) == ["forced; braking (u = 0). min hard h = -0.1"]


def test_every_step_that_needs_the_cold_retry_counts_it(robot, caplog):
    """One iteration allowed: each step's warm solve stops at MAX_ITER and its cold retry
    (200 iterations) solves it; the retry's larger budget is for that solve only."""
    q = robot.configuration("home")
    cfg = _cfg(max_iter=1, retry_iter_factor=200, next_state_check=False)
    f = SafetyFilter(robot, [_lin(robot, q, 0, 0.01, s=-1.0)], config=cfg)
    calls = _spy(f, fail=lambda i: False)
    with caplog.at_level(logging.INFO):
        for u_ref in (np.r_[1.0, 0.5, np.zeros(5)], np.r_[-0.7, 0.0, 0.9, np.zeros(4)]):
            res = f.solve(q, u_ref)
            assert not res.fallback
            np.testing.assert_allclose(res.u, np.minimum(u_ref, [0.1, *[9] * 6]), atol=1e-6)
    assert f.retries == 2
    assert [c[1] for c in calls] == [{}, {"cold": True, "max_iter": 200, "eps_abs": 1e-7}] * 2
    assert len([m for m in _events(caplog, logging.INFO) if "cold retry" in m]) == 2


# ------------------------------------------------------------------ recovery and brake


def test_recovery_is_the_minimiser_of_its_qp(robot, capfd, caplog):
    """Two violated rows (``h = −0.01`` on joint 0, ``h = −0.02`` on joint 1), reachable in
    the box: ``min ½ε‖u‖² + ½w‖s‖²`` with ``s_i = b_i − a_i u_i`` gives
    ``u_i = b_i·w/(w + ε)/a_i``, i.e. ``−u₀ = 0.1·w/(w + ε)``, ``u₁ = 0.2·w/(w + ε)``.
    Nothing is printed (the solvers run quietly)."""
    q = robot.configuration("home")
    bars = [_lin(robot, q, 0, -0.01, s=-1.0), _lin(robot, q, 1, -0.02)]
    f = SafetyFilter(robot, bars, config=_cfg())
    _spy(f)
    with caplog.at_level(logging.WARNING):
        res = f.solve(q, np.zeros(robot.nu))
    r = W_REC / (W_REC + EPS_U)
    np.testing.assert_allclose(res.u[:2], [-0.1 * r, 0.2 * r], rtol=1e-6)
    np.testing.assert_allclose(res.u[2:], 0.0, atol=1e-9)
    assert res.fallback and res.h_min == pytest.approx(-0.02)
    assert _events(caplog) == ["forced; recovering (least-violating command). min hard h = -0.02"]
    assert capfd.readouterr().out == ""


def test_recovery_after_dropped_buffers_uses_the_dropped_bounds(robot, caplog):
    """``h = −0.01`` with buffer 0.02: the row first asks ``−u₀ ≥ γ·0.03``; both solves
    fail, so the recovery works on the relaxed row ``−u₀ ≥ γ·0.01``: ``u₀ = −0.1·w/(w+ε)``."""
    q = robot.configuration("home")
    f = SafetyFilter(robot, [_lin(robot, q, 0, -0.01, s=-1.0, buffer=0.02)], config=_cfg())
    calls = _spy(f)
    with caplog.at_level(logging.INFO):
        res = f.solve(q, np.zeros(robot.nu))
    np.testing.assert_allclose([c[0].l[0] for c in calls], [0.3, 0.1])
    assert res.fallback and f.relaxations == 1
    np.testing.assert_allclose(res.u[0], -0.1 * W_REC / (W_REC + EPS_U), rtol=1e-6)
    np.testing.assert_allclose(res.u[1:], 0.0, atol=1e-9)


def test_recovery_pushes_up_to_the_upper_bound_of_the_box(robot):
    """``h = q₀ + 0.01 q₁ − c = −1``: no command of the box repairs it; the recovery takes
    both helpful joints to their upper bounds (an unboxed minimiser clipped afterwards
    would leave joint 1 near 0.01·u₀), never beyond them."""
    q = robot.configuration("home")
    a = np.r_[1.0, 0.01, np.zeros(5)]
    f = SafetyFilter(robot, [_Linear(a, -1.0, q)], config=_cfg())
    res = f.solve(q, np.zeros(robot.nu))
    assert res.fallback and res.status == MAX_ITER
    np.testing.assert_allclose(res.u[:2], f.u_hi[:2], rtol=1e-7)
    np.testing.assert_allclose(res.u[2:], 0.0, atol=1e-7)
    assert np.all(res.u <= f.u_hi) and np.all(res.u >= f.u_lo)


def test_a_non_finite_recovery_command_is_not_used(robot, caplog):
    """A violated row with an infinite gradient entry: proxsuite reports the recovery QP
    solved with a NaN command; the filter brakes instead (a fallback meets the box)."""
    q = robot.configuration("home")
    a = np.r_[-1.0, np.inf, np.zeros(5)]
    f = SafetyFilter(robot, [_Linear(a, -0.01, q)], config=_cfg())
    _spy(f)
    with caplog.at_level(logging.WARNING):
        res = f.solve(q, np.zeros(robot.nu))
    assert res.fallback
    np.testing.assert_array_equal(res.u, np.zeros(robot.nu))
    assert _events(caplog) == ["forced; braking (u = 0). min hard h = -0.01"]


def test_a_row_exactly_on_its_boundary_brakes(robot, caplog):
    """``h = 0`` (with a buffer): inside the safe set, so the brake, not the recovery."""
    q = robot.configuration("home")
    f = SafetyFilter(robot, [_lin(robot, q, 0, 0.0, s=-1.0, buffer=0.01)], config=_cfg())
    _spy(f)
    with caplog.at_level(logging.WARNING):
        res = f.solve(q, np.r_[1.0, np.zeros(robot.nu - 1)])
    assert res.fallback and res.h_min == 0.0
    np.testing.assert_array_equal(res.u, np.zeros(robot.nu))
    assert _events(caplog) == ["forced; braking (u = 0). min hard h = 0"]


def test_a_failure_without_hard_rows_brakes_with_h_min_inf(robot, caplog):
    q = robot.configuration("home")
    f = SafetyFilter(robot, [_lin(robot, q, 1, 0.2, soft=True, label="look")], config=_cfg())
    _spy(f)
    with caplog.at_level(logging.WARNING):
        res = f.solve(q, np.zeros(robot.nu))
    assert res.fallback and res.h_min == np.inf and res.names == ("lin[0]",)
    assert f.events[-1].h_min == np.inf
    assert _events(caplog) == ["forced; braking (u = 0). min hard h = inf"]


def test_the_brake_of_an_acceleration_robot_is_logged_as_such(caplog):
    robot = DoubleIntegrator(radius=0.1, a_max=1.0)
    x = np.r_[0.0, 0.0, 0.0, 0.4, -2.0, 0.0]
    f = SafetyFilter(robot, [_AccelWall(0.5)], config=FilterConfig(dt=0.05, weighting="identity"))
    with caplog.at_level(logging.WARNING):
        res = f.solve(x, np.zeros(3))
    assert res.fallback and res.h_min == pytest.approx(0.5)
    assert _events(caplog) == [
        f"safety QP not solved: {res.status}; braking (robot.brake). min hard h = 0.5"
    ]


# ------------------------------------------------------------------ the solver's point


@pytest.mark.parametrize("j, u0", [(0, 5.0), (0, -5.0), (1, 5.0)])
def test_a_loose_solver_point_is_not_returned(robot, caplog, j, u0):
    """With ``eps_abs = 1e-3`` proxsuite stops with a point that violates the row
    (``u_ref₀ = 5`` against ``−u₀ ≥ −0.1``), the lower box (``u_ref₀ = −5``) or the upper
    box (``u_ref₁ = 5``) by more than ``feasibility_tol``: the filter does not return it
    (status CHECK_FAILED, brake), and with ``raise_on_failure`` raises with the problem."""
    q = robot.configuration("home")
    u_ref = u0 * _e(robot, j)

    def make(**kw):
        cfg = _cfg(eps_abs=1e-3, next_state_check=False, **kw)
        return SafetyFilter(robot, [_lin(robot, q, 0, 0.01, s=-1.0)], config=cfg)

    f = make()
    with caplog.at_level(logging.WARNING):
        res = f.solve(q, u_ref)
    if not res.fallback:  # a point within the tolerance is fine
        p = f.last_problem
        assert np.all(p.C[:, : robot.nu] @ res.u >= p.l - 1e-6)
        assert np.all((res.u >= f.u_lo - 1e-6) & (res.u <= f.u_hi + 1e-6))
    assert res.fallback and res.status == "CHECK_FAILED"
    np.testing.assert_array_equal(res.u, np.zeros(robot.nu))
    msg = _events(caplog)[0]
    assert msg.startswith("safety QP returned a point violating its rows by ")
    assert float(msg.split(" by ")[1].split(";")[0]) > 1e-6
    f2 = make(raise_on_failure=True)
    with pytest.raises(InfeasibleQPError) as ei:
        f2.solve(q, u_ref)
    assert ei.value.status == "CHECK_FAILED" and ei.value.problem is f2.last_problem


class _Share(_Linear):
    """A far row whose scale bound is set by the test: the box share of the step."""

    share = 1.0

    def scale_bound(self, ctx, value, tol, lam):
        return self.share


def test_a_box_that_changes_between_warm_solves_is_applied(robot):
    """Adaptive speed, the share set by a barrier: the box shrinks (1 → ½ with the command
    at the upper bound, ½ → ¼ at the lower one) between warm solves of the same rows and
    cost; the solution is on the new box each step, with no retry needed."""
    q = robot.configuration("home")
    bar = _Share(_e(robot, 0, -1.0), 100.0, q)
    f = SafetyFilter(
        robot, [bar], config=FilterConfig(weighting="identity", near_velocity_scale=0.1)
    )
    lo, hi = robot.control_bounds()
    for share, u0 in ((1.0, 5.0), (0.5, 5.0), (0.5, -5.0), (0.25, -5.0)):
        bar.share = share
        res = f.solve(q, np.r_[u0, np.zeros(robot.nu - 1)])
        assert not res.fallback and res.speed_scale == share
        assert res.u[0] == pytest.approx(share * (hi[0] if u0 > 0 else lo[0]), abs=1e-7)
    assert f.retries == 0 and f.relaxations == 0


# ------------------------------------------------------------------ times


class _Clock:
    """A fake ``time`` module for filter.py: ``perf_counter`` advances by ``tick`` per
    call and by whatever the test adds to ``now``."""

    def __init__(self, tick):
        self.now, self.tick, self.calls = 1000.0, tick, 0

    def perf_counter(self):
        self.calls += 1
        self.now += self.tick
        return self.now

    @staticmethod
    def time():
        import time

        return time.time()


def test_solve_times_are_milliseconds_of_the_clock(robot, monkeypatch):
    """One tick (1 s) per clock read: the QP's update and solve lie between two reads
    (1000 ms); the step spans every read of the step, from the first to the last."""
    q = robot.configuration("home")
    f = SafetyFilter(robot, [_lin(robot, q, 0, 0.5, s=-1.0)], config=_cfg(next_state_check=False))
    clock = _Clock(tick=1.0)
    monkeypatch.setattr(filter_module, "time", clock)
    res = f.solve(q, np.zeros(robot.nu))
    assert not res.fallback and res.solve_ms == 1000.0
    assert clock.calls >= 4 and res.step_ms == 1000.0 * (clock.calls - 1)


def test_the_fallback_step_time_is_milliseconds_of_the_clock(robot, monkeypatch):
    """The clock stands still except in the two (failing) solves, 0.25 s each: 500 ms."""
    q = robot.configuration("home")
    f = SafetyFilter(robot, [_lin(robot, q, 0, 0.5, s=-1.0)], config=_cfg())
    clock = _Clock(tick=0.0)
    monkeypatch.setattr(filter_module, "time", clock)
    calls = _spy(f)
    real = f._solve

    def slow(p, **kw):
        clock.now += 0.25
        return real(p, **kw)

    f._solve = slow
    res = f.solve(q, np.zeros(robot.nu))
    assert res.fallback and len(calls) == 2
    assert res.step_ms == 500.0 and res.solve_ms == 0.0


# ------------------------------------------------------------------ cost


class _NoInertia:
    """The Gen3 without ``mass_matrix``: the filter then uses the damped pseudo-inverse."""

    def __init__(self, robot):
        self._robot = robot

    def __getattr__(self, name):
        if name == "mass_matrix":
            raise AttributeError(name)
        return getattr(self._robot, name)


def _oscbf_P(J, Jbar, w_o, w_j):
    N = np.eye(J.shape[1]) - Jbar @ J
    P = w_j**2 * N.T @ N + J.T @ np.diag(np.asarray(w_o) ** 2) @ J
    return 0.5 * (P + P.T) + 1e-9 * np.eye(J.shape[1])


@pytest.mark.parametrize("inertia", [True, False])
def test_the_cost_of_a_task_frame_is_the_docstrings_formula(robot, inertia):
    """``P = w_j² NᵀN + Jᵀ W_o² J`` (+1e-9 I), ``N = I − J̄J``, ``J`` the world-aligned
    Jacobian of ``task_frame``; ``J̄ = M⁻¹Jᵀ(JM⁻¹Jᵀ + d²I)⁻¹`` or, without inertias,
    ``Jᵀ(JJᵀ + d²I)⁻¹``.  A large damping ``d = 0.3`` makes ``d²`` visible."""
    cfg = FilterConfig(
        task_frame="bracelet_link", task_weight=2.0, rotation_weight=0.5, pinv_damping=0.3
    )
    rob = robot if inertia else _NoInertia(robot)
    f = SafetyFilter(rob, [], config=cfg)
    q = robot.configuration("home") + 0.2
    robot.update(q)
    J = robot.frame_jacobian("bracelet_link", reference="world")
    assert not np.allclose(J, robot.camera_jacobian(reference="world"))
    d2 = 0.09 * np.eye(6)
    if inertia:
        MinvJt = np.linalg.solve(robot.mass_matrix(), J.T)
        Jbar = MinvJt @ np.linalg.inv(J @ MinvJt + d2)
    else:
        Jbar = J.T @ np.linalg.inv(J @ J.T + d2)
    P = _oscbf_P(J, Jbar, [2.0] * 3 + [0.5] * 3, 1.0)
    np.testing.assert_allclose(f.cost_matrix(), P, rtol=0, atol=1e-11)


# ------------------------------------------------------------------ construction, inputs


def test_the_constructor_checks_its_speeds_and_fills_its_defaults(robot):
    from kinova_splat.cbf import MapView
    from kinova_splat.errors import ParameterError, UnknownNameError

    for name in ("velocity_scale", "near_velocity_scale"):
        for bad in (0.0, -0.5):
            with pytest.raises(ParameterError, match=f"^{name}: "):
                SafetyFilter(robot, [], config=FilterConfig(**{name: bad}))
    from kinova_splat.errors import ConfigError

    with pytest.raises(ConfigError, match=r"^barrier labels must be unique; repeated: \['a'\]"):
        SafetyFilter(robot, [_Linear(np.zeros(7), 1.0, np.zeros(7), label="a")] * 2)
    with pytest.raises(UnknownNameError, match="^unknown weighting 'oscbf'; use 'identity'"):
        SafetyFilter(robot, [], config=FilterConfig(weighting="oscbf"))
    with pytest.raises(UnknownNameError, match="^unknown speed mode 'slow'; use 'adaptive'"):
        SafetyFilter(robot, [], config=FilterConfig(speed="slow"))
    with pytest.raises(UnknownNameError, match="unknown frame 'nowhere'"):
        SafetyFilter(robot, [], config=FilterConfig(task_frame="nowhere"))
    f = SafetyFilter(robot, [], config=FilterConfig(velocity_scale=0.5))
    assert isinstance(f.world, MapView) and f.last_problem is None and f.task_frame is None
    lo, hi = robot.control_bounds()
    np.testing.assert_array_equal(f.u_lo, 0.5 * lo)
    np.testing.assert_array_equal(f.u_hi, 0.5 * hi)
    world = MapView()
    assert SafetyFilter(robot, [], world=world).world is world


def test_solve_names_its_bad_inputs(robot):
    from kinova_splat.errors import KinovaSplatError, ShapeError

    f = SafetyFilter(robot, [], config=_cfg())
    q = robot.configuration("home")
    with pytest.raises(ShapeError, match="^u_ref"):
        f.solve(q, np.zeros(robot.nu + 1))
    with pytest.raises(KinovaSplatError, match=r"^soft_rows must be a Constraint \(see Con"):
        f.solve(q, np.zeros(robot.nu), soft_rows=np.zeros((1, robot.nu)))


# ------------------------------------------------------------------ the solved result


class _Cue(_Linear):
    """A soft row whose diagnostics report a frontier distance."""

    def compute(self, ctx):
        from types import SimpleNamespace

        v = super().compute(ctx)
        return BarrierValue(v.h, v.grad, info=SimpleNamespace(frontier_distance=self.d))


def test_the_solved_result_field_by_field(robot):
    """Rows ``u₀ ≤ γ·0.01`` (active, λ = u_ref₀ − 0.1), ``u₂ ≤ γ·0.3`` (inactive) and a
    soft row on joint 1 whose cue (0.4 m) sets ξ; ``u_ref₃`` beyond the box (its bound's
    multiplier u_ref₃ − hi₃); ``u_ref₄`` exactly on the box (active at λ = 0)."""
    q = robot.configuration("home")
    lo, hi = robot.control_bounds()
    look = _Cue(_e(robot, 1), 0.02, q, soft=True, label="look")
    look.d = 0.4
    bars = [_lin(robot, q, 0, 0.01, s=-1.0), _lin(robot, q, 2, 0.3, s=-1.0), look]
    for bar, name in zip(bars, ("w0", "w2", "look")):
        bar.name = name  # the rows' names
    f = SafetyFilter(robot, bars, config=_cfg(next_state_check=False))
    xi = SlackWeight().weight(0.4)
    calls = []
    real = f._solve

    def spy(p, **kw):
        calls.append(sol := real(p, **kw))
        return sol

    f._solve = spy
    u_ref = np.r_[0.5, -1.0, 0.0, hi[3] + 1.0, hi[4], 0.0, 0.0]
    res = f.solve(q, u_ref)
    assert not res.fallback and len(calls) == 1 and f.last_problem is not None
    assert res.status == "PROXQP_SOLVED" and res.iterations == calls[0][4] > 0
    assert res.frontier_distance == 0.4 and res.xi == pytest.approx(xi)
    assert res.speed_scale == 1.0 and res.speed_limiter == "" and res.next_state_resolves == 0
    np.testing.assert_allclose(res.h, [0.01, 0.3, 0.02])
    assert res.h_min == pytest.approx(0.01)
    np.testing.assert_allclose(res.u[[0, 3, 4]], [0.1, hi[3], hi[4]], atol=1e-6)
    # the soft row −(…) trades ½(u₁ + 1)² against ½ξδ² at b = −γ·0.02
    assert res.u[1] == pytest.approx(-1.0 + xi / (1 + xi) * (-0.2 + 1.0), abs=2e-4)
    np.testing.assert_allclose(res.multipliers[:2], [0.4, 0.0], atol=1e-5)
    assert res.box_multipliers.shape == (robot.nu + 1,)
    assert abs(res.box_multipliers[3]) == pytest.approx(1.0, abs=1e-5)
    assert res.names == ("w0[0]", "w2[0]", "look[0]") and set(res.values) == {
        "lin0",
        "lin2",
        "look",
    }
    assert res.active == ("w0[0]", "look[0]")


def test_an_active_row_without_multiplier_is_reported(robot):
    """``u_ref`` exactly on the row (``u₀ = γh``): the row binds at λ = 0; it is active."""
    q = robot.configuration("home")
    f = SafetyFilter(robot, [_lin(robot, q, 0, 0.01, s=-1.0)], config=_cfg())
    res = f.solve(q, np.r_[0.1, np.zeros(robot.nu - 1)])
    assert not res.fallback and res.multipliers[0] < 1e-9
    assert res.active == ("lin[0]",)


def test_no_soft_rows_no_slack_weight_and_fixed_speed(robot):
    """Without soft rows ξ is 0 (whatever the slack's mode); ``speed="fixed"`` keeps the
    constructor's box whatever a barrier's scale bound says, and names no limiter; the
    step's motion counter defaults to 0."""
    q = robot.configuration("home")
    rec = _Recorder(_e(robot, 0, -1.0), 100.0, q, label="rec")
    bar = _Share(_e(robot, 1, -1.0), 100.0, q, label="share")
    bar.share = 0.5
    f = SafetyFilter(robot, [rec, bar], slack=SlackWeight(mode="fixed"), config=_cfg())
    res = f.solve(q, np.r_[5.0, np.zeros(robot.nu - 1)])
    assert res.xi == 0.0 and res.speed_scale == 1.0 and res.speed_limiter == ""
    assert res.u[0] == pytest.approx(robot.control_bounds()[1][0], abs=1e-7)
    assert rec.seen.motion == 0


class _ShareCliff(_Share):
    """A scale-setting row whose value is −1 anywhere but the state it was first seen at:
    no command passes the next-state check."""

    next_state_check = True

    def compute(self, ctx):
        v = super().compute(ctx)
        if not hasattr(self, "q_at"):
            self.q_at = ctx.robot.q.copy()
        if not np.array_equal(ctx.robot.q, self.q_at):
            return BarrierValue(np.array([-1.0]), v.grad)
        return v

    def step_bound(self, ctx, value):
        return None


@pytest.mark.parametrize("where", ["qp", "next_state"])
def test_a_fallback_reports_the_steps_box_and_cue(robot, where):
    """A fallback (the QP forced to fail, or the next-state check failing) of an adaptive
    step keeps the step's box share and limiter, its slack weight and frontier cue and
    every barrier's value."""
    q = robot.configuration("home")
    cliff = _ShareCliff(_e(robot, 0, -1.0), 0.5, q, label="cliff")
    cliff.share = 0.4
    look = _Cue(_e(robot, 1), 0.02, q, soft=True, label="look")
    look.d = 0.3
    f = SafetyFilter(
        robot, [cliff, look], config=FilterConfig(weighting="identity", near_velocity_scale=0.1)
    )
    if where == "qp":
        _spy(f)
    res = f.solve(q, np.r_[1.0, np.zeros(robot.nu - 1)])
    assert res.fallback
    assert res.status == (MAX_ITER if where == "qp" else "NEXT_STATE_CHECK")
    assert res.speed_scale == 0.4 and res.speed_limiter == "cliff"
    assert res.frontier_distance == 0.3 and res.xi == pytest.approx(SlackWeight().weight(0.3))
    assert set(res.values) == {"cliff", "look"}
