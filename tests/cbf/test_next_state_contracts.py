"""The next-state check and the speed scaling against hand-computed answers: the rows and
boxes of every re-solve (a spy on ``SafetyFilter._solve`` checks them against the buffer cap
of the module docstring in a box halved per re-solve), which rows the check compares (padding
rows at ``q`` or at ``q⁺``, rows a step bound proves, barriers that opt out, the documented
``≤``/``≥`` boundaries), the state and context it evaluates them at (``robot.step`` for a robot
that has one), the proofs of ``next_value_bound`` and the counters ``next_state_proven`` and
``short_accepted`` against the number of events a test causes, the summed solve time, and the
box scale ``s = min(velocity_scale, max(near_velocity_scale, min_b s_b))`` with its limiter.
(Written against the survivors of the mutation run, docs/mutation.md.)"""

import logging

import numpy as np
import pytest

from kinova_splat.cbf import Barrier, BarrierValue, FilterConfig, SafetyFilter, StepContext
from kinova_splat.nav.robots import DoubleIntegrator
from tests.cbf.test_filter import _Wall
from tests.cbf.test_filter_contracts import _Curved

GAMMA, DT, TOL = 10.0, 0.02, 2e-4  # the default α(h) = γh, the period, the speed's _STEP_TOL


class _Probe(Barrier):
    """Rows with given values and gradients: ``h_at(q)`` [m] at the state the probe was
    first evaluated at (the step's ``q``), ``h_next(q)`` anywhere else (``q⁺``); ``live`` /
    ``live_next`` the rows' valid flags there (None: all live).  ``lam``: the step bound
    (a number, None, or a function of the value); ``nvb``: ``next_value_bound``'s answer
    (a function of the value, or None).  Every evaluation's context is recorded."""

    name = "probe"

    def __init__(
        self, grad, h_at, h_next=None, live=None, live_next=None, lam=None, nvb=None, **kw
    ):
        super().__init__(**kw)
        self.grad = np.atleast_2d(np.asarray(grad, float))
        self.h_at, self.h_next = h_at, h_next if h_next is not None else h_at
        self.live, self.live_next = live, live_next
        self.lam, self.nvb = lam, nvb
        self.q_at = None
        self.seen: list[tuple[np.ndarray, StepContext]] = []  # (q, ctx) of every compute
        self.bound_ctx: list[StepContext] = []  # the contexts step_bound was asked in

    def n_rows(self):
        return self.grad.shape[0]

    def compute(self, ctx):
        q = ctx.robot.q.copy()
        if self.q_at is None:
            self.q_at = q
        self.seen.append((q, ctx))
        at = np.array_equal(q, self.q_at)
        h = np.asarray(self.h_at if at else self.h_next, float).copy()
        live = self.live if at else self.live_next
        return BarrierValue(h, self.grad.copy(), None if live is None else np.array(live, bool))

    def step_bound(self, ctx, value):
        self.bound_ctx.append(ctx)
        return self.lam(ctx, value) if callable(self.lam) else self.lam

    def next_value_bound(self, ctx, value, u):
        return None if self.nvb is None else np.asarray(self.nvb(ctx, value), float)


def _at_home(robot):
    q = robot.configuration("home")
    q[0] = 0.0
    return q


def _cfg(**kw):
    return FilterConfig(weighting="identity", **kw)


def _spy(f, timings=None):
    """Record every problem ``f._solve`` is given; with ``timings``, report those solve
    times [ms] in turn instead of the measured ones."""
    seen, real = [], f._solve

    def solve(p, *a, **kw):
        seen.append(p)
        sol = real(p, *a, **kw)
        if timings is not None:
            sol = (*sol[:5], timings[len(seen) - 1])
        return sol

    f._solve = solve
    return seen


def _reach(A, lo, hi):
    """``max_{lo ≤ u ≤ hi} A_i u`` per row, entry by entry."""
    out = []
    for row in A:
        out.append(sum(max(a * h, a * lo_) for a, lo_, h in zip(row, lo, hi)))
    return np.array(out)


# ------------------------------------------------------------------ re-solves
def test_each_re_solve_halves_the_box_and_caps_the_buffer_rows_in_it(robot):
    """A curved row that falls short in every box (four re-solves) and a buffered probe with
    two small-gradient rows and a padding row: each problem's box is 2⁻ᵏ·limits, its curved
    row asks −u₀ ≥ −γc, each buffered row max(−γh, min(γ(buffer − h), ½ max_box A_i u))
    with the reach of *that* box, and the padding row carries no bound."""
    q = _at_home(robot)
    lo, hi = robot.control_bounds()
    u_max = hi[0]
    curved = _Curved(u_max / GAMMA, 1e4)
    g = np.zeros((3, robot.nu))
    g[0, 1], g[0, 2] = 0.01, -0.02
    g[1, 3], g[1, 5] = 0.015, -0.005
    h = np.array([0.01, 0.02, np.inf])
    buf = _Probe(g, h, live=[True, True, False], buffer=0.05)
    buf.next_state_check = False
    f = SafetyFilter(robot, [curved, buf], config=_cfg(speed="fixed"))
    probs = _spy(f)
    res = f.solve(q, np.r_[5.0, np.zeros(6)])
    assert not res.fallback and res.next_state_resolves == 4 and f.relaxations == 0
    assert len(probs) == 5
    raw = GAMMA * (0.05 - h[:2])  # 0.4, 0.3: above what the box allows the rows
    safe = -GAMMA * h[:2]
    for k, p in enumerate(probs):
        s = 0.5**k
        np.testing.assert_array_equal(p.l_box, s * lo)
        np.testing.assert_array_equal(p.u_box, s * hi)
        assert p.l[0] == pytest.approx(-u_max, rel=1e-12)
        cap = np.maximum(safe, np.minimum(raw, 0.5 * _reach(g[:2], s * lo, s * hi)))
        assert np.all(cap < raw) and np.all(cap > 0)  # the cap decides
        np.testing.assert_allclose(p.l[1:3], cap, rtol=1e-12)
        assert p.l[3] == -1e20
        np.testing.assert_array_equal(p.C[1:3], g[:2])


def test_solve_ms_sums_the_solves_of_the_check(robot):
    """The reported QP time is the sum over the first solve and every re-solve (here with
    solve times fixed by the spy: 1, 2, 4, 8, 16 ms)."""
    q = _at_home(robot)
    u_max = robot.control_bounds()[1][0]
    for k, n, total in ((1e4, 4, 31.0), (1e-3, 1, 3.0)):
        f = SafetyFilter(robot, [_Curved(u_max / GAMMA, k)], config=_cfg())
        _spy(f, timings=[1.0, 2.0, 4.0, 8.0, 16.0])
        res = f.solve(q, np.r_[5.0, np.zeros(6)])
        assert not res.fallback and res.next_state_resolves == n
        assert res.solve_ms == total


def test_the_least_short_safe_command_is_the_first_of_equals_and_named(robot, caplog):
    """Every box leaves probe[1] short by the same 0.008 (h = 0.01 → 0 exactly, target
    0.01·(1 − γ·dt)) with h(q⁺) = 0 exactly (≥ 0 admits it): the first command, the
    nominal of the full box (the least intervention), is taken; the log names the short
    row and its gap; every such step is counted (two steps, two nominals)."""
    q = _at_home(robot)
    probe = _Probe(np.zeros((2, robot.nu)), [0.5, 0.01], [0.5, 0.0])
    f = SafetyFilter(robot, [probe], config=_cfg())
    for n, u0 in ((1, 1.0), (2, 0.9)):
        u_ref = np.r_[u0, np.zeros(6)]
        probe.q_at = None
        with caplog.at_level(logging.INFO):
            res = f.solve(q, u_ref)
        assert not res.fallback and res.next_state_resolves == 4
        np.testing.assert_allclose(res.u, u_ref, atol=1e-8)
        assert f.short_accepted == n
    lines = [r.getMessage() for r in caplog.records if "next-state check" in r.getMessage()]
    assert len(lines) == 2
    assert "'probe[1]' short of its row's target by 0.008" in lines[0]


def test_a_shortfall_of_exactly_the_tolerance_passes(robot):
    """h = 0 at q and −next_state_tol at q⁺: the shortfall is exactly the tolerance, which
    the condition h(q⁺) ≥ h + dt·b₀ − tol admits: no re-solve."""
    q = _at_home(robot)
    probe = _Probe(np.zeros((1, robot.nu)), [0.0], [-1e-7])
    f = SafetyFilter(robot, [probe], config=_cfg(next_state_tol=1e-7))
    res = f.solve(q, np.r_[1.0, np.zeros(6)])
    assert not res.fallback and res.next_state_resolves == 0 and f.short_accepted == 0
    assert len(probe.seen) == 2  # the step and q⁺


# ------------------------------------------------------------------ which rows are checked
def test_a_row_that_is_padding_at_the_next_state_is_not_compared(robot):
    """probe[1] is live at q and padding at q⁺ (its value there, −1, carries no barrier):
    only probe[0] is compared, and it holds."""
    q = _at_home(robot)
    probe = _Probe(np.zeros((2, robot.nu)), [0.5, 0.5], [0.5, -1.0], live_next=[True, False])
    f = SafetyFilter(robot, [probe], config=_cfg())
    res = f.solve(q, np.r_[1.0, np.zeros(6)])
    assert not res.fallback and res.next_state_resolves == 0 and f.short_accepted == 0
    assert len(probe.seen) == 2


def test_a_row_that_is_padding_at_q_is_not_compared_whatever_the_step_bound(robot):
    """probe[1] is padding at q (no row this step) and live at q⁺; a step bound that
    proves nothing (inf) leaves probe[0] to be checked, but the padding row asks nothing."""
    q = _at_home(robot)
    probe = _Probe(
        np.zeros((2, robot.nu)), [0.5, np.inf], [0.5, 0.3], live=[True, False], lam=np.inf
    )
    f = SafetyFilter(robot, [probe], config=_cfg(speed="fixed"))
    res = f.solve(q, np.r_[1.0, np.zeros(6)])
    assert not res.fallback and res.next_state_resolves == 0 and f.short_accepted == 0
    assert len(probe.seen) == 2  # probe[0] was checked at q⁺


def test_rows_the_step_bound_proves_are_neither_compared_nor_counted(robot):
    """probe[0] is _Curved's row (k = 1e4: short in every box, h(q⁺) ≥ 0 in the last two);
    probe[1] (h = 1) is proven by the step bound Λ = 0.1 (dt·b₀ = −0.2 ≤ −Λ) while probe[0]
    (dt·b₀ = −0.028) is not.  Its value at q⁺ (−1) must then neither make a gap nor count
    as min h(q⁺): the least short safe command, u₀ = u_max/16, is taken."""
    q = _at_home(robot)
    u_max = robot.control_bounds()[1][0]
    c, k = u_max / GAMMA, 1e4

    class _Two(_Probe):
        def compute(self, ctx):
            v = super().compute(ctx)
            q0 = ctx.robot.q[0]
            h = v.h.copy()
            h[0] = c - q0 - k * q0**2
            grad = v.grad.copy()
            grad[0, 0] = -(1.0 + 2.0 * k * q0)
            return BarrierValue(h, grad)

    probe = _Two(np.zeros((2, robot.nu)), [0.0, 1.0], [0.0, -1.0], lam=0.1)
    assert DT * -GAMMA * 1.0 <= -0.1 < DT * -GAMMA * c
    f = SafetyFilter(robot, [probe], config=_cfg(speed="fixed"))
    res = f.solve(q, np.r_[5.0, np.zeros(6)])
    assert not res.fallback and res.next_state_resolves == 4 and f.short_accepted == 1
    assert res.u[0] == pytest.approx(u_max / 16, rel=1e-4)


def test_a_step_bound_exactly_at_the_proof_boundary_proves_the_row(robot):
    """Λ with dt·b₀ = −s·Λ exactly (s = 1, fixed speed): the docstring's dt·b₀ ≤ −s·Λ
    proves the row, so it is not evaluated at q⁺; the bound is asked in the step's own
    context."""
    q = _at_home(robot)
    u_ref = np.r_[1.0, np.zeros(6)]

    def lam(ctx, value):  # −s·Λ = −(dt·γh) equals the filter's dt·(−γh) bit for bit
        return float(ctx.dt * (GAMMA * value.h[0]))

    probe = _Probe(np.zeros((1, robot.nu)), [0.37], lam=lam)
    f = SafetyFilter(robot, [probe], config=_cfg(speed="fixed"))
    res = f.solve(q, u_ref)
    assert not res.fallback and res.next_state_resolves == 0
    assert len(probe.seen) == 1  # the step's own evaluation, none at q + u·dt
    (ctx,) = probe.bound_ctx
    assert isinstance(ctx, StepContext) and ctx.robot is robot and ctx.dt == DT
    np.testing.assert_array_equal(ctx.u_ref, u_ref)


def test_a_barrier_that_opts_out_is_not_checked(robot):
    """next_state_check = False (rows exact in discrete time): a row that the check would
    find short (_Curved, k = 1e-3) is neither evaluated at q⁺ nor re-solved for."""
    q = _at_home(robot)
    u_max = robot.control_bounds()[1][0]

    class _Opted(_Curved):
        next_state_check = False
        calls = 0

        def compute(self, ctx):
            type(self).calls += 1
            return super().compute(ctx)

    f = SafetyFilter(robot, [_Opted(u_max / GAMMA, 1e-3)], config=_cfg())
    res = f.solve(q, np.r_[5.0, np.zeros(6)])
    assert not res.fallback and res.next_state_resolves == 0
    assert res.u[0] == pytest.approx(u_max, rel=1e-6)
    assert _Opted.calls == 1


def test_hard_barriers_after_a_soft_one_are_checked_and_scaled(robot):
    """A soft barrier listed first is skipped by the check and the speed scaling, not the
    hard barriers after it: the curved row (k = 1e-3) still needs its one re-solve, and a
    wall with the default step bound Λ = 2·dt·u_max still sets s = (h − tol)/Λ."""
    q = _at_home(robot)
    lo, hi = robot.control_bounds()
    u_max = hi[0]
    look = _Probe(np.zeros((1, robot.nu)), [5.0], soft=True, label="look")
    f = SafetyFilter(robot, [look, _Curved(u_max / GAMMA, 1e-3)], config=_cfg())
    res = f.solve(q, np.r_[5.0, np.zeros(6)])
    assert not res.fallback and res.next_state_resolves == 1
    assert res.u[0] == pytest.approx(0.5 * u_max, rel=1e-4)

    look = _Probe(np.zeros((1, robot.nu)), [5.0], soft=True, label="look")
    fast = _Probe(np.zeros((1, robot.nu)), [0.5], lam=1e-3, label="fast")
    wall = _Wall(0.03, label="wall")
    f = SafetyFilter(robot, [look, fast, wall], config=_cfg(near_velocity_scale=0.01))
    res = f.solve(q, np.zeros(7))
    lam = 2 * DT * u_max
    s = (0.03 - TOL) / lam
    assert 0.3 < s < 1.0
    assert res.speed_scale == pytest.approx(s, rel=1e-9) and res.speed_limiter == "wall"
    np.testing.assert_allclose(f.last_problem.l_box[:7], s * lo, rtol=1e-9)


# ------------------------------------------------------------------ state and context
def test_a_robot_with_its_own_step_is_checked_at_that_step(caplog):
    """A double integrator (x = (p, v), u = a): the rows are evaluated at
    robot.step(x, u, dt) = (p + dt·v, v + dt·u), in a context with the step's u_ref, map
    view, period and motion counter (dt = 0.05, motion = 3 here)."""
    r = DoubleIntegrator(radius=0.1, a_max=2.0)
    x = np.r_[0.0, 0.0, 0.0, 0.5, 0.0, 0.0]
    u_ref = np.r_[0.3, 0.0, 0.0]
    probe = _Probe(np.zeros((1, 3)), [0.75], [0.74])
    f = SafetyFilter(r, [probe], config=_cfg(dt=0.05))
    res = f.solve(x, u_ref, motion=3)
    assert not res.fallback and res.next_state_resolves == 0
    np.testing.assert_allclose(res.u, u_ref, atol=1e-8)
    assert len(probe.seen) == 2
    q1, ctx1 = probe.seen[1]
    np.testing.assert_allclose(q1, [0.025, 0.0, 0.0, 0.5 + 0.05 * 0.3, 0.0, 0.0], atol=1e-9)
    assert ctx1.robot is r and ctx1.world is f.world
    assert ctx1.dt == 0.05 and ctx1.motion == 3
    np.testing.assert_array_equal(ctx1.u_ref, u_ref)
    np.testing.assert_array_equal(r.q, x)  # restored


def test_next_state_context_on_the_arm(robot):
    """On the arm (no robot.step): q⁺ = q + u·dt, the context carries u_ref, dt, motion."""
    q = _at_home(robot)
    u_ref = np.r_[0.4, 0.0, -0.2, 0.0, 0.0, 0.0, 0.0]
    probe = _Probe(np.zeros((1, robot.nu)), [0.5])
    f = SafetyFilter(robot, [probe], config=_cfg(dt=0.04))
    res = f.solve(q, u_ref, motion=2)
    assert not res.fallback and len(probe.seen) == 2
    q1, ctx1 = probe.seen[1]
    np.testing.assert_allclose(q1, q + 0.04 * u_ref, atol=1e-9)
    assert ctx1.dt == 0.04 and ctx1.motion == 2
    np.testing.assert_array_equal(ctx1.u_ref, u_ref)


# ------------------------------------------------------------------ next-value bounds
def _proving(h):
    """A probe whose next_value_bound is exactly the target h + dt·b₀ = h − dt·γh of its
    live row (the boundary of ≥), with a padding row beside it."""

    def nvb(ctx, value):
        return np.r_[value.h[0] + ctx.dt * -(GAMMA * (value.h[0] - 0.0)), -5.0]

    return nvb


@pytest.mark.parametrize("h", [0.3, 0.0])
def test_a_next_value_bound_at_the_target_proves_the_row_and_is_counted(robot, h):
    """lb = target exactly (and lb = 0 exactly for h = 0): proven without evaluating the
    rows at q⁺, one count per proving solve; the padding row's bound (−5) is not read.
    With next_state_bounds=False the bound is not used: the rows are evaluated."""
    q = _at_home(robot)
    probe = _Probe(np.zeros((2, robot.nu)), [h, np.inf], live=[True, False], nvb=_proving(h))
    f = SafetyFilter(robot, [probe], config=_cfg())
    for n in (1, 2, 3):
        probe.q_at = None
        res = f.solve(q, np.r_[1.0, np.zeros(6)])
        assert not res.fallback and res.next_state_resolves == 0
        assert f.next_state_proven == n and len(probe.seen) == n
    probe = _Probe(np.zeros((2, robot.nu)), [h, np.inf], live=[True, False], nvb=_proving(h))
    f = SafetyFilter(robot, [probe], config=_cfg(next_state_bounds=False))
    res = f.solve(q, np.r_[1.0, np.zeros(6)])
    assert not res.fallback and f.next_state_proven == 0 and len(probe.seen) == 2


# ------------------------------------------------------------------ speed scaling
def test_the_speed_limiter_is_empty_unless_a_barrier_lowers_the_scale(robot):
    """No step bound: s = velocity_scale, limiter ''.  near_velocity_scale = 1: a wall's
    bound (0.53) is raised to 1 = velocity_scale, which no barrier lowered: limiter ''."""
    q = _at_home(robot)
    f = SafetyFilter(robot, [_Probe(np.zeros((1, robot.nu)), [0.5])], config=_cfg())
    res = f.solve(q, np.zeros(7))
    assert res.speed_scale == 1.0 and res.speed_limiter == ""
    f = SafetyFilter(robot, [_Wall(0.03, label="wall")], config=_cfg(near_velocity_scale=1.0))
    res = f.solve(q, np.zeros(7))
    assert res.speed_scale == 1.0 and res.speed_limiter == ""


def test_speed_scale_of_a_fixed_filter_is_its_velocity_scale(robot):
    """speed='fixed': speed_scale returns (velocity_scale, '') whatever the barriers."""
    q = _at_home(robot)
    f = SafetyFilter(
        robot, [_Wall(0.03, label="wall")], config=_cfg(speed="fixed", velocity_scale=0.8)
    )
    robot.update(q)
    ctx = f.context(np.zeros(7))
    _, _, values = f.constraints(ctx)
    assert f.speed_scale(ctx, values) == (0.8, "")


def test_speed_scale_reads_the_step_bound_of_the_values_it_is_given(robot):
    """Two calls at two states (no solve between, both value sets alive): each call's s is
    (h − tol)/Λ of its own values, Λ = h/2 here (s = 2 − 2·tol/h)."""
    q = _at_home(robot)
    probe = _Probe(np.zeros((1, robot.nu)), [0.5], [0.1], lam=lambda ctx, v: 0.5 * v.h[0])
    f = SafetyFilter(robot, [probe], config=_cfg(near_velocity_scale=0.01, velocity_scale=5.0))
    got = []
    keep = []  # both value sets stay alive (their ids stay distinct)
    for x in (q, q + 0.1):
        robot.update(x)
        ctx = f.context(np.zeros(7))
        _, _, values = f.constraints(ctx)
        keep.append(values)
        got.append(f.speed_scale(ctx, values))
    robot.update(q)
    assert got[0] == (pytest.approx(2 - 2 * TOL / 0.5), "probe")
    assert got[1] == (pytest.approx(2 - 2 * TOL / 0.1), "probe")
