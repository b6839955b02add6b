"""Splat-CBF controller in the shelf with the online map: safety of whole episodes, slack
and KKT of the perception row, the hard-perception ablation's infeasibility handling."""

import numpy as np
import pytest

from kinova_splat.cbf.barrier import LinearClassK
from kinova_splat.cbf.filter import FilterConfig
from kinova_splat.cbf.nominal import NominalController
from kinova_splat.cbf.registry import default_specs
from kinova_splat.cbf.splat_cbf import ControllerConfig, SplatCBFController
from kinova_splat.nbv import look_at_pose
from kinova_splat.sim.shelf_env import ShelfEnv
from kinova_splat.splat.mapping import MapperConfig, OnlineMapper
from kinova_splat.splat.mapping.occupancy import OccupancyGrid

pytestmark = pytest.mark.slow  # the module's shelf fixture maps three views (~25 s)

START_OFFSETS = (  # three close views around home (the paper's setting: start views offsets)
    (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    (0.3, 0.0, 0.0, 0.0, 0.0, -0.1, 0.0),
    (-0.3, 0.0, 0.0, 0.0, 0.0, -0.1, 0.0),
)


@pytest.fixture(scope="module")
def shelf():
    """A shelf env and the online map (+ occupancy grid) of the three start views."""
    env = ShelfEnv()
    mapper = OnlineMapper(MapperConfig(), seed=0)
    grid = OccupancyGrid()
    home = env.robot.configuration("home")
    for off in START_OFFSETS:
        env.reset(home + np.asarray(off))
        frame = env.render_rgbd()
        mapper.integrate(frame)
        grid.integrate(frame)
    env.reset(home)
    yield env, mapper, grid
    env.close()


def make_controller(shelf, perception=None, **kw):
    """Splat-CBF's barriers as the paper has them (the defaults less the unknown-space row,
    whose own episodes are tests/experiments/test_unknown_space_episodes.py) with
    ``perception`` parameters (a dict)."""
    env, mapper, grid = shelf
    specs = [s for s in default_specs("splat_cbf") if s.name != "unknown_space"]
    specs[-1].params.update(perception or {})
    ctrl = SplatCBFController(
        env.robot,
        ControllerConfig(barriers=specs, filter_config=FilterConfig(), **kw),
        occupancy=grid,
    )
    ctrl.update_map(mapper.gmap, mapper.fisher_prior)
    return ctrl


def hard_rows(res, ctrl):
    """Values of the live rows of every hard safety barrier of the controller."""
    return np.concatenate([res.values[b.label].live_h() for b in ctrl.hard])


GOALS = {  # camera eye offsets from the target (a view into the shelf and a low side view)
    "front": np.array([-0.32, 0.12, 0.06]),
    "side": np.array([-0.30, -0.20, -0.05]),
}


@pytest.mark.parametrize(
    "slack_mode,goal", [("adaptive", "front"), ("adaptive", "side"), ("fixed", "front")]
)
def test_episode_keeps_hard_rows_and_has_no_contacts(shelf, slack_mode, goal):
    env, mapper, grid = shelf
    robot = env.robot
    env.reset("home")
    ctrl = make_controller(shelf, slack_mode=slack_mode)
    nominal = NominalController(env.model, robot, dt=env.control_dt)
    T_goal = look_at_pose(env.target + GOALS[goal], env.target)
    ctrl.start_motion()
    err0 = np.linalg.norm(robot.camera_pose(env.q_ref)[:3, 3] - T_goal[:3, 3])
    h_min, contacts, relaxed = np.inf, 0, 0
    for _ in range(120):
        q = env.q_ref
        u_ref = nominal.compute(q, position=T_goal[:3, 3], rotation=T_goal[:3, :3])
        res, log = ctrl.step(q, u_ref)
        assert not res.fallback
        h = hard_rows(res, ctrl)
        h = h[np.isfinite(h)]
        h_min = min(h_min, float(h.min()))
        assert np.isfinite(log["h_p"]) and log["masked"] >= 0
        relaxed += log["delta_p"] > 1e-9
        env.step(res.u)
        contacts += len(env.contacts())
    assert h_min >= 0.0
    assert contacts == 0
    cam = robot.camera_pose(env.q_ref)
    assert np.linalg.norm(cam[:3, 3] - T_goal[:3, 3]) < err0  # the task progresses


def _state(shelf):
    env = shelf[0]
    q = env.robot.configuration("home") + np.array([0.05, 0.1, 0.0, 0.15, 0.0, 0.1, 0.0])
    return q, np.array([0.0, 0.3, 0.0, 0.2, 0.0, 0.1, 0.0])


def test_no_conflict_means_no_slack(shelf):
    # κ < 1: the view starts inside the perception safe set; u_ref = 0 satisfies every row
    ctrl = make_controller(shelf, perception={"info_ratio": 0.5})
    q, _ = _state(shelf)
    res, log = ctrl.step(q, np.zeros(7))
    assert log["h_p"] == pytest.approx(0.5) and log["eig"] > 0
    assert log["delta_p"] == 0.0 and np.allclose(res.u, 0.0, atol=1e-9)
    # a command along ∇h_p also satisfies the perception row: untouched, no slack
    A = ctrl.filter.last_problem.C[-1, :7]
    u_ref = 0.05 * A / np.linalg.norm(A)
    res2, log2 = ctrl.step(q, u_ref)
    assert log2["delta_p"] == 0.0
    np.testing.assert_allclose(res2.u, u_ref, atol=1e-7)


@pytest.mark.parametrize("slack_mode", ["adaptive", "fixed"])
def test_relaxed_perception_obeys_kkt(shelf, slack_mode):
    # κ = 3: h_p = −2 at the first step, the row asks for more than the cost allows
    ctrl = make_controller(shelf, slack_mode=slack_mode, perception={"info_ratio": 3.0})
    q, u_ref = _state(shelf)
    for _ in range(3):  # the adaptive weight changes with the integrated slack
        res, log = ctrl.step(q, u_ref)
        assert log["h_p"] < 0 and log["delta_p"] > 1e-6
        lam_p = log["lambda_p"]
        np.testing.assert_allclose(lam_p, res.xi * log["delta_p"], rtol=1e-5, atol=1e-8)
        h = hard_rows(res, ctrl)
        assert np.all(h[np.isfinite(h)] >= 0)


def test_hard_perception_conflict_brakes(shelf):
    # Constructed conflict: a threshold whose CBF row asks for twice the rate of EIG gain
    # that the velocity box (a hard constraint) can deliver at this state.
    q, u_ref = _state(shelf)
    probe = make_controller(shelf, perception={"info_ratio": 2.0})
    probe.step(q, u_ref)
    A = probe.filter.last_problem.C[-1, :7]
    max_rate = float(np.abs(A) @ probe.filter.u_hi)  # max of ∇h_p·u over the (symmetric) box
    gamma = 10.0
    kappa = 1.0 + 2.0 * max_rate / gamma  # h_p = 1 − κ at the first step: b_p = 2·max_rate
    alpha = {"kind": "linear", "gamma": gamma}
    ctrl = make_controller(shelf, {"info_ratio": kappa, "alpha": alpha}, slack_mode="hard")
    assert ctrl.barrier("perception").alpha == LinearClassK(gamma)
    res, log = ctrl.step(q, u_ref)
    # the hard ablation: infeasible QP -> the documented brake (u = 0), logged
    assert res.fallback and log["fallback"] == 1
    np.testing.assert_array_equal(res.u, np.zeros(7))
    assert len(ctrl.filter.events) == 1 and "braking" in ctrl.filter.events[0].message
    assert log["fallback_reason"] == ctrl.filter.events[0].message  # the step log's reason
    # braking is safe: every hard safety row holds at the state (ḣ = 0 under u = 0)
    h = hard_rows(res, ctrl)
    assert np.all(h[np.isfinite(h)] >= 0)
    # the same conflict with the soft row: feasible, the perception row relaxed, u in the box
    soft = make_controller(shelf, {"info_ratio": kappa, "alpha": alpha})
    res2, log2 = soft.step(q, u_ref)
    assert not res2.fallback and log2["delta_p"] > 0 and log2["fallback_reason"] == ""
    assert np.all(np.abs(res2.u) <= soft.filter.u_hi + 1e-9)


def test_blocked_means_the_camera_is_held_even_when_the_arm_moves_in_the_null_space(shelf):
    """A hard row that holds the camera still (``±J_v u ≥ 0``) leaves the 7th joint's null
    space free: with the operational-space cost the arm keeps moving there (‖u‖ well
    above 10 % of ‖u_ref‖), yet the camera stands still, which the log counts as blocked."""
    from kinova_splat.cbf.barrier import Barrier, BarrierValue
    from kinova_splat.cbf.registry import BarrierSpec, register_barrier

    @register_barrier("test_camera_lock")
    class CameraLock(Barrier):
        def __init__(self, robot, label=None):
            super().__init__(LinearClassK(10.0), label=label)

        def n_rows(self):
            return 6

        def compute(self, ctx):
            Jv = ctx.robot.camera_jacobian(reference="world")[:3]
            return BarrierValue(np.zeros(6), np.vstack([Jv, -Jv]))

    env = shelf[0]
    ctrl = SplatCBFController(
        env.robot, ControllerConfig(barriers=[BarrierSpec("test_camera_lock", {"label": "lock"})])
    )
    q = env.robot.configuration("home")
    env.robot.update(q)
    J = env.robot.camera_jacobian(reference="world")
    k = np.linalg.svd(J)[2][-1]  # the null space of the camera's twist
    u_ref = 0.2 * k + np.linalg.pinv(J[:3]) @ np.array([0.05, 0.0, 0.0])
    res, log = ctrl.step(q, u_ref, perceive=False)
    assert np.linalg.norm(J[:3] @ res.u) < 1e-6  # the camera is held ...
    assert np.linalg.norm(res.u) > 0.3 * np.linalg.norm(u_ref)  # ... the arm is not
    # blocked_by names the barrier by its label, not by its rows' names (test_camera_lock[i])
    assert log["blocked"] == 1 and log["blocked_by"] == "lock"
    # the same lock with a nominal inside the null space: nothing is blocked
    res2, log2 = ctrl.step(q, 0.2 * k, perceive=False)
    assert log2["blocked"] == 0 and np.allclose(res2.u, 0.2 * k, atol=1e-6)
