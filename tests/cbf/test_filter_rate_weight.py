"""The command-rate weight of the filter (``FilterConfig.rate_weight``, cbf/filter.py,
"Command rate"): the cost tracks ``(u_ref + ρ u_last) / (1 + ρ)``, ``u_last`` resets at a
new motion, ρ = 0 is the paper's filter exactly, and the hard rows hold as without it."""

import numpy as np
import pytest

from kinova_splat.cbf.barrier import Barrier, BarrierValue
from kinova_splat.cbf.barriers.joint_limits import JointLimitBarrier
from kinova_splat.cbf.filter import FilterConfig, SafetyFilter
from kinova_splat.cbf.interface import MapView
from kinova_splat.errors import InfeasibleQPError, KinovaSplatError
from tests.cbf.helpers import assert_joint_limit_invariant


def _filter(robot, rho, weighting="identity"):
    cfg = FilterConfig(weighting=weighting, speed="fixed", rate_weight=rho)
    return SafetyFilter(robot, [JointLimitBarrier(robot)], config=cfg)


def test_the_cost_tracks_the_blend_with_the_last_command(robot):
    """Far from every limit (no active row, inside the box) the QP's optimum is the
    blended reference itself: a reference implementation of the rule."""
    q = robot.configuration("home")
    rng = np.random.default_rng(0)
    rho = 1.5
    f = _filter(robot, rho)
    u1_ref, u2_ref = rng.uniform(-0.05, 0.05, (2, robot.nu))
    u1 = f.solve(q, u1_ref).u
    np.testing.assert_allclose(u1, u1_ref / (1 + rho), atol=1e-7)  # u_last = 0 at a start
    u2 = f.solve(q, u2_ref).u
    np.testing.assert_allclose(u2, (u2_ref + rho * u1) / (1 + rho), atol=1e-7)
    # a new motion starts from rest again
    u3 = f.solve(q, u2_ref, motion=1).u
    np.testing.assert_allclose(u3, u2_ref / (1 + rho), atol=1e-7)


def test_zero_weight_is_the_filter_without_it(robot):
    q = robot.configuration("home")
    rng = np.random.default_rng(1)
    a, b = (
        _filter(robot, 0.0, "operational"),
        SafetyFilter(robot, [JointLimitBarrier(robot)], config=FilterConfig(speed="fixed")),
    )
    for _ in range(5):
        u_ref = rng.uniform(-0.5, 0.5, robot.nu)
        np.testing.assert_array_equal(a.solve(q, u_ref).u, b.solve(q, u_ref).u)


def test_a_constant_reference_is_reached_geometrically(robot):
    """Steady reference, nothing active: the error after k steps is (ρ/(1+ρ))^k of it."""
    q = robot.configuration("home")
    rho = 1.0
    f = _filter(robot, rho)
    u_ref = np.full(robot.nu, 0.02)
    for k in range(1, 8):
        u = f.solve(q, u_ref).u
        np.testing.assert_allclose(u_ref - u, (rho / (1 + rho)) ** k * u_ref, atol=1e-7)


@pytest.mark.parametrize("rho", [1.0, 4.0])
def test_the_joint_limits_stay_invariant(robot, rho):
    """Driven into a joint's upper limit, the filtered plant never crosses it."""
    assert_joint_limit_invariant(robot, FilterConfig(rate_weight=rho), push=1.0)


def test_a_negative_weight_is_refused(robot):
    with pytest.raises(KinovaSplatError, match="rate_weight"):
        _filter(robot, -0.1)


def test_approach_rollouts_do_not_carry_a_command_over(robot):
    """Each approach rollout of the goal plan is a motion of its own: the same rollout run
    twice, after another one, ends at the same configuration."""
    from kinova_splat.cbf.nominal import NominalController
    from kinova_splat.experiments.shelf import approach_rollout
    from kinova_splat.sim.shelf_env import ShelfEnv

    env = ShelfEnv()
    r = env.robot
    f = SafetyFilter(r, [JointLimitBarrier(r)], config=FilterConfig(rate_weight=3.0))
    nominal = NominalController(env.model, r, dt=env.control_dt)
    q0 = r.configuration("home")
    T = r.camera_pose(q0).copy()
    T[:3, 3] += (0.05, 0.05, -0.03)
    T_other = r.camera_pose(q0).copy()
    T_other[:3, 3] += (-0.06, 0.0, 0.05)
    a = approach_rollout(f, nominal, r, q0, T, 12, 1e-4)
    approach_rollout(f, nominal, r, q0, T_other, 12, 1e-4)
    b = approach_rollout(f, nominal, r, q0, T, 12, 1e-4)
    # equal up to the QP's tolerance (proxsuite warm-starts from the last solve)
    np.testing.assert_allclose(a[0], b[0], atol=1e-8)
    assert abs(a[1] - b[1]) < 1e-8


class _Push(Barrier):
    """One hard row on joint 0 with value ``h``.  At h = −1 it asks ``u₀`` for more than
    the box allows, so the QP fails and the recovery command pushes joint 0 to the box's
    edge (a non-zero fallback command); at a small negative h the QP is feasible."""

    name = "push"
    next_state_check = False

    def __init__(self):
        super().__init__(buffer=0.0)
        self.h = 1.0

    def n_rows(self):
        return 1

    def compute(self, ctx):
        g = np.zeros((1, ctx.robot.nu))
        g[0, 0] = 1.0
        return BarrierValue(np.array([self.h]), g)


def test_after_a_fallback_the_blend_starts_from_its_command(robot):
    push = _Push()
    cfg = FilterConfig(weighting="identity", speed="fixed", velocity_scale=0.3, rate_weight=2.0)
    f = SafetyFilter(robot, [push], None, cfg, MapView())
    q = robot.configuration("home")
    u_ref = np.full(robot.nu, 0.05)
    push.h = -1.0
    fb = f.solve(q, u_ref)
    assert fb.fallback and abs(fb.u[0]) > 0.1  # a recovery command, not the brake
    push.h = 1.0
    u = f.solve(q, u_ref).u
    np.testing.assert_allclose(u, (u_ref + 2.0 * fb.u) / 3.0, atol=1e-7)


def test_after_a_next_state_fallback_the_blend_starts_from_its_command(robot):
    """The same when the next-state check is what fails (here forced: the check raises as
    when no re-solve keeps h(q + u·dt) on target), outside the safe set (a recovery)."""
    push = _Push()
    cfg = FilterConfig(weighting="identity", speed="fixed", velocity_scale=0.3, rate_weight=2.0)
    f = SafetyFilter(robot, [push], None, cfg, MapView())
    q = robot.configuration("home")
    u_ref = np.full(robot.nu, 0.05)
    real = f._next_state

    def fail(ctx, q, prob, *args):
        raise InfeasibleQPError("next-state check failed (forced)", prob, "forced")

    push.h = -0.01  # violated, but the QP can meet its rate: only the check fails
    f._next_state = fail
    fb = f.solve(q, u_ref)
    assert fb.fallback and abs(fb.u[0]) > 0.1
    f._next_state = real
    push.h = 1.0
    u = f.solve(q, u_ref).u
    np.testing.assert_allclose(u, (u_ref + 2.0 * fb.u) / 3.0, atol=1e-7)
