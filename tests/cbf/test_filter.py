"""SafetyFilter: pass-through, fallback, typed errors, soft rows and slack weight."""

import logging

import numpy as np
import pytest

from kinova_splat.cbf import (
    Barrier,
    BarrierValue,
    Constraint,
    FilterConfig,
    JointLimitBarrier,
    SafetyFilter,
    SlackWeight,
)
from kinova_splat.errors import ConfigError, InfeasibleQPError, ShapeError, UnknownNameError

from .helpers import hard_filter


class _Wall(Barrier):
    """h = c − q₀ (a linear test barrier on joint 0)."""

    name = "wall"

    def __init__(self, c, sign=1.0, drift=None, **kw):
        super().__init__(**kw)
        self.c, self.sign, self.drift = c, sign, drift

    def n_rows(self):
        return 1

    def compute(self, ctx):
        g = np.zeros((1, ctx.robot.nu))
        g[0, 0] = -self.sign
        h = np.array([self.sign * (self.c - ctx.robot.q[0])])
        return BarrierValue(h, g, drift=None if self.drift is None else np.array([self.drift]))


@pytest.mark.parametrize("weighting", ["identity", "operational"])
def test_equals_nominal_when_no_row_active(robot, shelf_map, weighting):
    f = hard_filter(robot, shelf_map, config=FilterConfig(weighting=weighting))
    rng = np.random.default_rng(0)
    q = robot.configuration("home")
    for _ in range(5):
        u_ref = rng.uniform(-0.05, 0.05, robot.nv)
        res = f.solve(q, u_ref)
        assert not res.fallback and res.active == ()
        np.testing.assert_allclose(res.u, u_ref, atol=1e-7)
        assert res.slack.size == 0 and res.solve_ms > 0


def test_mass_matrix_is_the_inverse_of_pinocchios_minverse(robot):
    import pinocchio as pin

    q = robot.configuration("home") + 0.1
    M = robot.mass_matrix(q)
    np.testing.assert_allclose(M, M.T, atol=1e-12)
    assert np.linalg.eigvalsh(M).min() > 0
    Minv = pin.computeMinverse(robot.model, robot.model.createData(), q)
    Minv = np.triu(Minv) + np.triu(Minv, 1).T
    np.testing.assert_allclose(M @ Minv, np.eye(robot.nv), atol=1e-8)


def test_operational_weighting_is_oscbfs_objective(robot):
    """OSCBF's velocity objective ``‖W_j N du‖² + ‖W_o J du‖²`` with the dynamically
    consistent null space: a deviation along ``M⁻¹Jᵀy`` (the dynamically consistent task
    directions) costs its weighted camera twist alone, one in the kinematic null space of
    ``J`` (``J k = 0``) costs ``w_j² ‖k‖²`` alone, and the two add (M-orthogonal)."""
    cfg = FilterConfig(
        weighting="operational",
        task_weight=3.0,
        rotation_weight=2.0,
        joint_weight=0.5,
        pinv_damping=1e-6,
    )
    f = SafetyFilter(robot, [], config=cfg)
    rng = np.random.default_rng(3)
    W2 = np.r_[[9.0] * 3, [4.0] * 3]
    for _ in range(3):
        q = robot.configuration("home") + rng.normal(size=robot.nq) * 0.2
        robot.update(q)
        P = f.cost_matrix()
        np.testing.assert_allclose(P, P.T, atol=1e-12)
        J = robot.camera_jacobian(reference="world")
        M = robot.mass_matrix()
        y = rng.normal(size=6)
        task = np.linalg.solve(M, J.T @ y)
        assert task @ P @ task == pytest.approx(np.sum(W2 * (J @ task) ** 2), rel=1e-6)
        k = np.linalg.svd(J)[2][-1]  # J k = 0 (7 joints, 6 task rows)
        assert k @ P @ k == pytest.approx(0.25 * k @ k, rel=1e-6)
        both = task + k
        assert both @ P @ both == pytest.approx(task @ P @ task + k @ P @ k, rel=1e-6)
        # the plain pseudo-inverse's projector would charge the task direction in the
        # null space too: the M-weighting is what makes the cross term vanish
        Np = np.eye(robot.nv) - np.linalg.pinv(J) @ J
        assert np.linalg.norm(Np @ task) > 1e-3 * np.linalg.norm(task)


def test_operational_is_the_default_and_identity_an_option(robot):
    q = robot.configuration("home")
    robot.update(q)
    assert FilterConfig().weighting == "operational"
    ident = SafetyFilter(robot, [], config=FilterConfig(weighting="identity"))
    np.testing.assert_array_equal(ident.cost_matrix(), np.eye(robot.nv))
    assert not np.allclose(SafetyFilter(robot, []).cost_matrix(), np.eye(robot.nv))


def test_active_row_is_enforced_and_reported(robot):
    q = robot.configuration("home")
    f = SafetyFilter(robot, [_Wall(q[0] + 0.001)])
    res = f.solve(q, np.r_[1.0, np.zeros(6)])
    # h = 0.001, γ = 10: u₀ ≤ 0.01
    assert res.u[0] == pytest.approx(0.01, abs=1e-6)
    assert res.active == ("wall[0]",) and res.multipliers[0] > 0


def test_infeasible_qp_inside_the_safe_set_brakes(robot, caplog):
    q = robot.configuration("home")
    # h = 0.05 ≥ 0 but a drift of −20 asks for u₀ ≤ −19.5 rad/s, beyond the box, and there
    # is no buffer to drop: the brake
    f = SafetyFilter(robot, [_Wall(q[0] + 0.05, drift=-20.0)])
    with caplog.at_level(logging.WARNING):
        res = f.solve(q, np.ones(robot.nv))
    assert res.fallback and np.all(res.u == 0) and len(f.events) == 1
    assert "braking" in caplog.text and f.relaxations == 0


def test_a_buffer_ask_beyond_the_box_is_capped(robot):
    """h = 0.05 inside a 1.0 buffer asks u₀ ≤ −9.5 rad/s; capped at half the box."""
    q = robot.configuration("home")
    f = SafetyFilter(robot, [_Wall(q[0] + 0.05, buffer=1.0)])
    res = f.solve(q, np.ones(robot.nv))
    assert not res.fallback and f.relaxations == 0
    assert res.u[0] == pytest.approx(0.5 * f.u_lo[0], rel=1e-6)  # −u₀ ≥ ½ max(−u₀)


def test_conflicting_buffers_are_dropped_not_braked(robot, caplog):
    """Two walls on joint 0 whose buffers ask for opposite motion: each capped ask is
    feasible alone, not together; the filter drops the buffers for the step (rows
    ``A u ≥ −α(h)``, feasible with every h ≥ 0) instead of braking."""
    q = robot.configuration("home")
    walls = [
        _Wall(q[0] + 0.05, buffer=1.0, label="upper"),
        _Wall(q[0] - 0.05, sign=-1.0, buffer=1.0, label="lower"),
    ]
    f = SafetyFilter(robot, walls)
    with caplog.at_level(logging.INFO):
        res = f.solve(q, np.r_[1.0, np.zeros(6)])
    assert not res.fallback and f.relaxations == 1 and "buffers of" in caplog.text
    # the buffer-free rows: −u₀ ≥ −γ·0.05 and u₀ ≥ −γ·0.05, so u₀ = 0.5 (the nominal, clipped)
    assert res.u[0] == pytest.approx(0.5, abs=1e-6)


def test_infeasible_qp_outside_the_safe_set_recovers(robot, caplog):
    q = robot.configuration("home")
    # h = −1 and γ = 10 demand u₀ ≤ −10 rad/s, beyond the velocity box: infeasible
    f = SafetyFilter(robot, [_Wall(q[0] - 1.0)])
    with caplog.at_level(logging.WARNING):
        res = f.solve(q, np.ones(robot.nv))
    assert res.fallback and len(f.events) == 1 and "recovering" in caplog.text
    # the least-violating command: joint 0 at full speed toward h > 0, nothing else moves
    np.testing.assert_allclose(res.u[0], f.u_lo[0], rtol=1e-6)
    np.testing.assert_allclose(res.u[1:], 0.0, atol=1e-6)
    assert np.all((res.u >= f.u_lo - 1e-12) & (res.u <= f.u_hi + 1e-12))


def test_infeasible_qp_can_raise_with_the_problem(robot):
    q = robot.configuration("home")
    f2 = SafetyFilter(robot, [_Wall(q[0] - 1.0)], config=FilterConfig(raise_on_failure=True))
    with pytest.raises(InfeasibleQPError) as ei:
        f2.solve(q, np.ones(robot.nv))
    assert ei.value.problem is not None and ei.value.problem.C.shape[1] == robot.nv
    assert ei.value.problem.names == ("wall[0]",)


def test_bad_inputs_raise(robot):
    f = SafetyFilter(robot, [JointLimitBarrier(robot)])
    q = robot.configuration("home")
    with pytest.raises(ShapeError):
        f.solve(q, np.full(robot.nv, np.nan))
    with pytest.raises(ShapeError):
        f.solve(q[:3], np.zeros(robot.nv))
    with pytest.raises(ShapeError):
        f.solve(np.r_[q[:-1], np.inf], np.zeros(robot.nv))
    with pytest.raises(ShapeError):
        f.solve(q, np.zeros(robot.nv + 1))
    with pytest.raises(ShapeError):
        f.solve(q, np.zeros(robot.nv), soft_rows=Constraint.checked(np.ones((1, 3)), [0.0]))
    with pytest.raises(UnknownNameError):
        SafetyFilter(robot, [], config=FilterConfig(weighting="bogus"))
    with pytest.raises(UnknownNameError):
        SlackWeight(mode="bogus")
    with pytest.raises(ConfigError):  # two barriers, one label: their logs would collide
        SafetyFilter(robot, [_Wall(0.0), _Wall(1.0)])


def _perception_row(robot, b):
    A = np.zeros((1, robot.nv))
    A[0, 1] = 1.0  # "perception wants u₁ ≥ b"
    return Constraint.checked(A, [b], names=["perception"])


def test_soft_row_slack_and_kkt(robot):
    q = robot.configuration("home")

    # a hard wall forbids u₁ > 0 (h = 0 on joint 1 via a custom barrier), perception wants u₁ ≥ 0.2
    class Wall1(_Wall):
        def compute(self, ctx):
            g = np.zeros((1, ctx.robot.nu))
            g[0, 1] = -1.0
            return BarrierValue(np.array([0.0]), g)

    f = SafetyFilter(robot, [Wall1(0.0)], slack=SlackWeight(mode="fixed", xi_fixed=10.0))
    res = f.solve(q, np.zeros(robot.nv), soft_rows=_perception_row(robot, 0.2))
    assert res.slack[0] == pytest.approx(0.2, abs=1e-6) and res.u[1] == pytest.approx(0, abs=1e-6)
    lam_p = res.multipliers[-1]
    assert lam_p == pytest.approx(10.0 * res.slack[0], rel=1e-4)  # λ_p = ξ δ*
    # a nominal command that already satisfies the soft row passes with zero slack
    f3 = SafetyFilter(robot, [], slack=SlackWeight(mode="fixed"))
    u_ref = np.r_[0.0, 0.3, np.zeros(robot.nv - 2)]
    res3 = f3.solve(q, u_ref, soft_rows=_perception_row(robot, 0.2))
    assert res3.slack[0] == pytest.approx(0, abs=1e-6)
    np.testing.assert_allclose(res3.u, u_ref, atol=1e-6)
    # against the cost alone (KKT: P u = λ a, ξ δ = λ, aᵀu + δ = b):
    # δ* = b / (1 + ξ aᵀP⁻¹a), i.e. 0.2/(1 + ξ) for the identity cost
    res4 = f3.solve(q, np.zeros(robot.nv), soft_rows=_perception_row(robot, 0.2))
    a = _perception_row(robot, 0.2).A[0]
    robot.update(q)
    aPa = a @ np.linalg.solve(f3.cost_matrix(), a)
    assert res4.slack[0] == pytest.approx(0.2 / (1 + f3.slack.xi_fixed * aPa), rel=1e-4)
    f4 = SafetyFilter(robot, [], SlackWeight(mode="fixed"), FilterConfig(weighting="identity"))
    res5 = f4.solve(q, np.zeros(robot.nv), soft_rows=_perception_row(robot, 0.2))
    assert res5.slack[0] == pytest.approx(0.2 / (1 + f4.slack.xi_fixed), rel=1e-4)
    # hard mode: the perception row becomes hard and the conflict is infeasible -> brake,
    # without the 10x iteration budget of a slowly converging feasible problem
    f2 = SafetyFilter(robot, [Wall1(0.0)], slack=SlackWeight(mode="hard"))
    budgets = []
    solve = f2._solve

    def recording(p, cold=False, max_iter=None, eps_abs=None):
        budgets.append(max_iter)
        return solve(p, cold=cold, max_iter=max_iter, eps_abs=eps_abs)

    f2._solve = recording
    res2 = f2.solve(q, np.zeros(robot.nv), soft_rows=_perception_row(robot, 0.2))
    assert res2.fallback and res2.slack.size == 0
    assert len(budgets) >= 2 and max(b or 0 for b in budgets) <= f2.config.max_iter


def test_adaptive_slack_weight_law():
    w = SlackWeight(mode="adaptive", xi_min=1.0, xi_max=50.0, leak=0.5, mu=2.0, a=1.0, d0=0.1)
    assert w.weight(np.inf) == pytest.approx(1.0)
    xs = []
    for _ in range(10):
        w.observe(0.3)
        xs.append(w.weight(np.inf))
    assert all(b >= a for a, b in zip(xs, xs[1:])) and 1.0 < xs[-1] <= 50.0
    # δ̄ converges to δ/(1 − λ) = 0.6
    assert w.integrated == pytest.approx(0.6, rel=1e-2)
    w.reset()
    near, far = w.weight(0.01), w.weight(1.0)
    assert near > far > 1.0  # frontier proximity raises ξ
    for _ in range(50):
        w.observe(0.0)
        x = w.weight(np.inf)
    assert x == pytest.approx(1.0, abs=1e-6)  # decays back to ξ_min
    w2 = SlackWeight(xi_min=1, xi_max=5)
    w2.observe(1e6)
    assert w2.weight(0.0) <= 5.0
    with pytest.raises(ShapeError):
        w2.weight(float("nan"))


def test_adaptive_weight_protects_perception_after_repeated_relaxation(robot):
    q = robot.configuration("home")
    f = SafetyFilter(robot, [], slack=SlackWeight(mode="adaptive", xi_min=0.1, xi_max=100.0))
    # nominal u₁ = 0 conflicts only with the cost: perception relaxes early, less later
    slacks = [
        f.solve(q, np.zeros(robot.nv), soft_rows=_perception_row(robot, 0.2)).slack[0]
        for _ in range(20)
    ]
    assert slacks[0] > slacks[-1] > 0


def test_adaptive_speed_scaling_is_safe_for_one_period_in_the_far_regime(robot, shelf_map):
    """speed="adaptive": where s > near_velocity_scale, every command of the box keeps every
    distance barrier ≥ 0 after one period (h drops by at most s·Λ ≤ h)."""
    from kinova_splat.cbf import MapView

    cfg = FilterConfig(speed="adaptive", velocity_scale=1.0)
    f = hard_filter(robot, shelf_map, config=cfg)
    world = MapView(shelf_map)
    env_bar = next(b for b in f.barriers if b.label == "environment")
    rng = np.random.default_rng(3)
    home = robot.configuration("home")
    checked, scales = 0, []
    for _ in range(40):
        q = home + rng.normal(size=7) * 0.4
        res = f.solve(q, np.zeros(7))
        scales.append(res.speed_scale)
        if res.speed_scale <= cfg.near_velocity_scale:
            continue
        h0 = res.values["environment"].h[0]
        for _ in range(5):
            u = rng.uniform(f.u_lo, f.u_hi)
            h1 = env_bar.evaluate(robot, q + u * cfg.dt, world).h[0]
            assert h1 >= 0.0 or h0 < 0
            checked += 1
    assert checked >= 50
    assert max(scales) == 1.0 and min(scales) < 1.0  # full speed away, slower when near
    with pytest.raises(UnknownNameError):
        SafetyFilter(robot, [], config=FilterConfig(speed="warp"))


def test_next_state_check_holds_the_discrete_condition_at_full_speed(robot, shelf_map):
    """Every command the filter returns at full speed satisfies, at q + u·dt, the discrete
    CBF condition h⁺ ≥ h + dt·b₀ of every checked row (b₀ = −α(h), no buffer); the same
    states without the check (and without the environment row's buffer) violate it, so the
    test can fail."""
    from kinova_splat.cbf import BarrierSpec, MapView, StepContext, build_barriers

    def shortfalls(check: bool) -> tuple[float, int]:
        cfg = FilterConfig(velocity_scale=1.0, next_state_check=check)
        world = MapView(shelf_map)
        # the environment row without its sampled-data buffer: only the check protects it
        specs = [BarrierSpec("self_collision"), BarrierSpec("environment", {"buffer": 0.0})]
        f = SafetyFilter(robot, build_barriers(specs, robot), config=cfg, world=world)
        rng = np.random.default_rng(7)
        home = robot.configuration("home")
        env_bar = next(b for b in f.barriers if b.label == "environment")
        worst, n, states = -np.inf, 0, 0
        while states < 60:  # states near the shelf: 0 < h_env < 3 cm
            q = home + rng.normal(size=7) * 0.4
            if not 0.0 < env_bar.evaluate(robot, q, world).h[0] < 0.03:
                continue
            states += 1
            u_ref = rng.choice([-1.0, 1.0], 7) * robot.v_max  # full speed, every joint
            res = f.solve(q, u_ref)
            if res.fallback:
                continue
            robot.update(q + res.u * cfg.dt)
            ctx1 = StepContext(robot, u_ref, world, cfg.dt)
            for b in f.barriers:
                if not b.next_state_check:
                    continue
                v0, v1 = res.values[b.label], b.compute(ctx1)
                live = v0.live_h()
                if live.size == 0 or not np.all(live >= 0):
                    continue
                target = v0.h - cfg.dt * b.alpha(v0.h)
                worst = max(worst, float(np.max(target - v1.h)))
                n += 1
        return worst, n

    worst, n = shortfalls(True)
    assert n >= 100 and worst <= 1e-6
    worst_off, _ = shortfalls(False)
    assert worst_off > 1e-4


class _WantU1(Barrier):
    """A soft row that asks for u₁ ≥ 0.5 (h = −0.05, ∂h/∂q₁ = 1, α(h) = 10 h)."""

    name = "want_u1"

    def n_rows(self):
        return 1

    def compute(self, ctx):
        g = np.zeros((1, ctx.robot.nu))
        g[0, 1] = 1.0
        return BarrierValue(np.array([-0.05]), g)


def test_soft_barriers_are_left_out_when_no_frame_will_be_integrated(robot):
    from kinova_splat.cbf.barrier import LinearClassK

    q = robot.configuration("home")
    soft = _WantU1(alpha=LinearClassK(10.0), soft=True)
    f = SafetyFilter(robot, [soft], slack=SlackWeight(mode="fixed", xi_fixed=10.0))
    u_ref = np.zeros(robot.nv)
    on = f.solve(q, u_ref)
    assert "want_u1" in on.values and on.slack.size == 1
    assert on.u[1] > 0.1  # the row pulls (δ* and u₁ share the ask of 0.5)
    off = f.solve(q, u_ref, perceive=False)
    assert "want_u1" not in off.values and off.slack.size == 0
    np.testing.assert_allclose(off.u, u_ref, atol=1e-9)
