"""The filter's defined behaviour when the QP fails, field by field: the fallback's result
and its logged event, the brake of a robot with acceleration input, the least-violating
recovery command, the cold retry with a larger budget, and the buffers dropped for a step.
(Written against the survivors of the mutation run, docs/mutation.md.)"""

import logging
import time

import numpy as np
import pytest

from kinova_splat.cbf import Barrier, BarrierValue, Constraint, FilterConfig, SafetyFilter
from kinova_splat.nav.robots import DoubleIntegrator
from tests.cbf.test_filter import _Wall


def _soft_row(robot, name="look"):
    A = np.zeros((1, robot.nu))
    A[0, 1] = 1.0
    return Constraint.checked(A, [0.1], [0.2], [name], soft=True, nv=robot.nu)


def test_the_fallback_result_is_complete_and_logged(robot, caplog):
    q = robot.configuration("home")
    f = SafetyFilter(robot, [_Wall(q[0] + 0.05, drift=-20.0, label="wall")])
    soft = _soft_row(robot)
    t0 = time.time()
    w0 = time.perf_counter()
    with caplog.at_level(logging.WARNING):
        res = f.solve(q, np.ones(robot.nv), soft_rows=soft, frontier_distance=0.7)
    wall_ms = (time.perf_counter() - w0) * 1e3
    assert res.fallback and res.status == "PROXQP_MAX_ITER_REACHED"
    nv = robot.nv
    np.testing.assert_array_equal(res.u, np.zeros(nv))
    assert res.slack.shape == (1,) and not np.any(res.slack)
    assert res.multipliers.shape == (2,) and not np.any(res.multipliers)
    assert res.box_multipliers.shape == (nv + 1,) and not np.any(res.box_multipliers)
    assert res.names == ("wall[0]", "look") and res.active == ()
    np.testing.assert_allclose(res.h, [0.05, 0.2])
    assert res.h_min == pytest.approx(0.05)
    assert res.xi == pytest.approx(f.slack.weight(0.7)) and res.xi > 0
    assert res.frontier_distance == 0.7
    assert res.solve_ms == 0.0 and res.iterations == 0
    assert 0.005 < res.step_ms <= wall_ms + 1e-6
    assert set(res.values) == {"wall"}
    ev = f.events[-1]
    assert len(f.events) == 1 and ev.status == res.status and ev.h_min == res.h_min
    assert t0 - 1 <= ev.time <= time.time() + 1
    assert "braking (u = 0)" in ev.message and ev.message in caplog.text
    assert "min hard h = 0.05" in ev.message


class _AccelWall(Barrier):
    """h = c − p₀ of a double integrator, with a drift the acceleration box cannot meet."""

    name = "accel_wall"
    next_state_check = False

    def __init__(self, c, **kw):
        super().__init__(**kw)
        self.c = c

    def n_rows(self):
        return 1

    def compute(self, ctx):
        g = np.zeros((1, ctx.robot.nu))
        g[0, 0] = -1.0
        return BarrierValue(np.array([self.c - ctx.robot.q[0]]), g, drift=np.array([-50.0]))


def test_a_robot_with_acceleration_input_brakes_with_its_own_brake(caplog):
    robot = DoubleIntegrator(radius=0.1, a_max=1.0)
    x = np.r_[0.0, 0.0, 0.0, 0.4, -2.0, 0.0]
    f = SafetyFilter(robot, [_AccelWall(0.5)], config=FilterConfig(dt=0.05, weighting="identity"))
    with caplog.at_level(logging.WARNING):
        res = f.solve(x, np.zeros(3))
    assert res.fallback
    robot.update(x)
    np.testing.assert_allclose(res.u, robot.brake(0.05))
    assert not np.allclose(res.u, 0.0)
    assert "braking (robot.brake)" in caplog.text


class _TiltedWall(_Wall):
    """h = c − (q₀ + 0.01 q₁): violated beyond what the box can repair."""

    def compute(self, ctx):
        g = np.zeros((1, ctx.robot.nu))
        g[0, 0], g[0, 1] = -1.0, -0.01
        q = ctx.robot.q
        return BarrierValue(np.array([self.c - q[0] - 0.01 * q[1]]), g)


def test_recovery_pushes_every_helpful_joint_to_its_bound(robot, caplog):
    """Outside the safe set with a row no command of the box can satisfy, the recovery QP
    (violation weight ≫ command weight) takes every joint that helps the row to its
    bound, inside the box: here joint 0 and, with a gradient of 0.01, joint 1 as well; an
    unboxed solve clipped afterwards would leave joint 1 near 0."""
    q = robot.configuration("home")
    f = SafetyFilter(robot, [_TiltedWall(q[0] + 0.01 * q[1] - 1.0)])
    with caplog.at_level(logging.WARNING):
        res = f.solve(q, np.ones(robot.nv))
    assert res.fallback and "recovering" in caplog.text
    np.testing.assert_allclose(res.u[:2], f.u_lo[:2], rtol=1e-6)
    np.testing.assert_allclose(res.u[2:], 0.0, atol=1e-6)
    assert np.all((res.u >= f.u_lo - 1e-12) & (res.u <= f.u_hi + 1e-12))


def test_a_slow_problem_is_retried_cold_with_the_larger_budget(robot, caplog):
    """With one iteration allowed, the first solve stops at MAX_ITER; the cold retry with
    retry_iter_factor × the budget solves it (its iterations exceed the first budget),
    counted."""
    q = robot.configuration("home")
    cfg = FilterConfig(max_iter=1, retry_iter_factor=200, next_state_check=False)
    f = SafetyFilter(robot, [_Wall(q[0] + 0.01)], config=cfg)
    u_ref = np.r_[1.0, 0.5, np.zeros(5)]
    with caplog.at_level(logging.INFO):
        res = f.solve(q, u_ref)
    assert not res.fallback and f.retries == 1
    line = [r for r in caplog.records if "cold retry" in r.getMessage()][0].getMessage()
    iters = int(line.rsplit("(", 1)[1].split()[0])
    assert 1 < iters <= 200
    assert "MAX_ITER" in line
    # the command meets the row: −u₀ ≥ −γ·0.01
    assert -res.u[0] >= -10.0 * 0.01 - 1e-6


def test_dropped_buffers_are_counted_per_step_and_named(robot, caplog):
    q = robot.configuration("home")
    walls = [
        _Wall(q[0] + 0.05, buffer=1.0, label="upper"),
        _Wall(q[0] - 0.05, sign=-1.0, buffer=1.0, label="lower"),
    ]
    f = SafetyFilter(robot, walls)
    with caplog.at_level(logging.INFO):
        f.solve(q, np.r_[1.0, np.zeros(6)])
        res = f.solve(q, np.r_[1.0, np.zeros(6)])
    assert f.relaxations == 2 and not res.fallback
    lines = [r.getMessage() for r in caplog.records if "buffers of" in r.getMessage()]
    assert len(lines) == 2 and "buffers of wall[0], wall[0] dropped" in lines[0]
    assert "dropped for this step" in lines[0]


class _Curved(Barrier):
    """h = c − q₀ − k q₀²: the row's first-order prediction misses the next state by
    exactly k (u₀ dt)², so the next-state check's shortfall is known in closed form.  No
    step bound (the check is needed at every step) and no next-value bound."""

    name = "curved"

    def __init__(self, c, k, **kw):
        super().__init__(**kw)
        self.c, self.k = c, k

    def n_rows(self):
        return 1

    def step_bound(self, ctx, value):
        return None

    def compute(self, ctx):
        q0 = ctx.robot.q[0]
        g = np.zeros((1, ctx.robot.nu))
        g[0, 0] = -(1.0 + 2.0 * self.k * q0)
        return BarrierValue(np.array([self.c - q0 - self.k * q0**2]), g)


def _curved_filter(robot, k, **cfg):
    """At q₀ = 0 with h = u_max/γ: the row and the box bind together (u₀ = u_max), so the
    check's shortfall at box share s is k (s u_max dt)² − (1 − s) u_max dt."""
    q = robot.configuration("home")
    q[0] = 0.0
    config = FilterConfig(weighting="identity", next_state_iters=4, **cfg)
    u_max = robot.control_bounds()[1][0]
    return SafetyFilter(robot, [_Curved(u_max / 10.0, k)], config=config), q, u_max


def test_next_state_check_halves_the_box_until_the_discrete_condition_holds(robot):
    """k = 1e-3: the full box falls short by k (u_max dt)² > 1e-7 (the tolerance), half of
    it keeps the condition: one re-solve, u₀ = u_max/2, and h(q + u·dt) ≥ h + dt·b."""
    f, q, u_max = _curved_filter(robot, 1e-3)
    dt = f.config.dt
    assert 1e-3 * (u_max * dt) ** 2 > 1e-7
    res = f.solve(q, np.r_[5.0, np.zeros(6)])
    assert not res.fallback and res.next_state_resolves == 1
    assert res.u[0] == pytest.approx(0.5 * u_max, rel=1e-4)
    bar = f.barriers[0]
    h0 = bar.evaluate(robot, q).h[0]
    h1 = bar.evaluate(robot, q + dt * res.u).h[0]
    assert h1 >= h0 - dt * 10.0 * h0 - 1e-7
    assert f.short_accepted == 0 and f.next_state_proven == 0


def test_next_state_check_takes_the_least_short_command_that_stays_safe(robot, caplog):
    """k = 1e4: every box of the four re-solves falls short; at shares 1/2 and 1/4
    h(q + u·dt) < 0, at 1/8 and 1/16 it stays ≥ 0, and the least short of those (1/16) is
    taken, counted and logged."""
    f, q, u_max = _curved_filter(robot, 1e4)
    dt = f.config.dt
    for s, safe in ((0.5, False), (0.25, False), (0.125, True), (0.0625, True)):
        h1 = u_max / 10 - s * u_max * dt - 1e4 * (s * u_max * dt) ** 2
        assert (h1 >= 0) == safe
    with caplog.at_level(logging.INFO):
        res = f.solve(q, np.r_[5.0, np.zeros(6)])
    assert not res.fallback and res.next_state_resolves == 4 and f.short_accepted == 1
    assert res.u[0] == pytest.approx(u_max / 16, rel=1e-4)
    line = [r.getMessage() for r in caplog.records if "next-state check" in r.getMessage()][0]
    assert "'curved[0]' short of its row's target" in line and "after 4 re-solves" in line
    assert "taken" in line


class _Cliff(_Wall):
    """h = c − q₀ at the state it was first evaluated at, −1 anywhere else: no command
    keeps h(q + u·dt) ≥ 0."""

    def compute(self, ctx):
        v = super().compute(ctx)
        if not hasattr(self, "q_at"):
            self.q_at = ctx.robot.q.copy()
        if not np.array_equal(ctx.robot.q, self.q_at):
            return BarrierValue(np.array([-1.0]), v.grad)
        return v

    def step_bound(self, ctx, value):
        return None


def test_a_next_state_check_no_command_passes_brakes_with_its_status(robot, caplog):
    q = robot.configuration("home")
    f = SafetyFilter(robot, [_Cliff(q[0] + 0.5)], config=FilterConfig(weighting="identity"))
    with caplog.at_level(logging.WARNING):
        res = f.solve(q, np.r_[1.0, np.zeros(6)])
    assert res.fallback and res.status == "NEXT_STATE_CHECK"
    np.testing.assert_array_equal(res.u, np.zeros(robot.nu))
    assert "below its row's target" in caplog.text and "after 4 re-solves" in caplog.text
    assert f.short_accepted == 0
    f2 = SafetyFilter(
        robot,
        [_Cliff(q[0] + 0.5)],
        config=FilterConfig(weighting="identity", raise_on_failure=True),
    )
    from kinova_splat.errors import InfeasibleQPError

    with pytest.raises(InfeasibleQPError) as ei:
        f2.solve(q, np.r_[1.0, np.zeros(6)])
    assert ei.value.status == "NEXT_STATE_CHECK" and ei.value.problem is not None


def test_a_row_its_step_bound_proves_is_not_checked(robot):
    """A linear row with a step bound: dt·b ≤ −Λ proves h(q⁺) ≥ h + dt·b for any command
    of the box, so the check does not evaluate it (no re-solve, nothing counted)."""

    class _Bounded(_Wall):
        calls = 0

        def step_bound(self, ctx, value):
            return 1e-6

        def compute(self, ctx):
            type(self).calls += 1
            return super().compute(ctx)

    q = robot.configuration("home")
    f = SafetyFilter(robot, [_Bounded(q[0] + 0.5)], config=FilterConfig(weighting="identity"))
    res = f.solve(q, np.r_[1.0, np.zeros(6)])
    assert not res.fallback and res.next_state_resolves == 0
    assert _Bounded.calls == 1  # the step's own evaluation, none at q + u·dt


def test_a_recorded_problem_that_stalls_at_the_tight_tolerance_is_solved_on_the_retry(robot):
    """A Splat-CBF step of wall_bracket (97 unknown-space rows of norms 1e-3 to 12 and the
    perception row; recorded): the first solve's 1e-9 lies below its dual residual's floor
    (proxsuite stops at MAX_ITER), the cold retry at ``retry_eps_abs`` solves it, and its
    command matches an interior-point solve (clarabel) and meets every row."""
    import pathlib

    import qpsolvers

    from kinova_splat.cbf.filter import QPProblem
    from kinova_splat.errors import InfeasibleQPError

    d = np.load(pathlib.Path(__file__).parent / "data" / "qp_stalls_at_1e-9.npz")
    prob = QPProblem(d["H"], d["g"], d["C"], d["l"], d["u"], d["lb"], d["ub"], (), 1)
    f = SafetyFilter(robot, [], config=FilterConfig(next_state_check=False))
    with pytest.raises(InfeasibleQPError) as first:
        f._solve(prob, cold=True)
    assert first.value.status == "PROXQP_MAX_ITER_REACHED"
    x = f._retry(prob, first.value)[0]
    ref = qpsolvers.solve_qp(
        d["H"], d["g"], G=-d["C"], h=-d["l"], lb=d["lb"], ub=d["ub"], solver="clarabel"
    )
    np.testing.assert_allclose(x[:-1], ref[:-1], atol=1e-6)  # the command [rad/s]
    assert abs(x[-1] - ref[-1]) < 1e-4  # the slack, at clarabel's own accuracy
    assert np.all(d["C"] @ x >= d["l"] - 1e-9)
    assert f.retries == 1
