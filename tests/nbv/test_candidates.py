import numpy as np
import pinocchio as pin
import pytest

from kinova_splat.errors import BackendUnavailableError, UnknownNameError
from kinova_splat.nbv import SelectionContext, make_selector, sample_view_poses, solve_camera_ik
from kinova_splat.nbv.candidates import ViewCandidate
from kinova_splat.robot import RobotModel

TOL_POS, TOL_ROT = 2e-3, 2e-2  # solve_camera_ik's defaults: [m], [rad] between optical axes


def _assert_reaches(robot, q, T):
    """``q`` is within the limits (continuous joints in [-pi, pi]) and Pinocchio's camera
    pose at ``q`` is within the tolerances of ``T`` (position, viewing direction)."""
    lim = robot.limited
    assert np.all(q[lim] >= robot.q_lower[lim]) and np.all(q[lim] <= robot.q_upper[lim])
    assert np.all(np.abs(q[~lim]) <= np.pi)
    Tc = robot.camera_pose(q)
    assert np.linalg.norm(Tc[:3, 3] - T[:3, 3]) < TOL_POS
    assert Tc[:3, 2] @ T[:3, 2] > np.cos(TOL_ROT)


def test_sampled_views_look_into_the_region():
    rng = np.random.default_rng(0)
    lo, hi = np.array([0.6, -0.3, 0.1]), np.array([0.9, 0.3, 0.9])
    for T, target in sample_view_poses(
        rng, 50, lo, hi, max_angle=np.deg2rad(40), d_min=0.3, d_max=0.4
    ):
        assert np.all(target >= lo) and np.all(target <= hi)
        z = T[:3, 2]
        ray = target - T[:3, 3]
        assert 0.3 - 1e-9 <= np.linalg.norm(ray) <= 0.4 + 1e-9
        np.testing.assert_allclose(z, ray / np.linalg.norm(ray), atol=1e-12)
        assert z[0] >= np.cos(np.deg2rad(40)) - 1e-9  # within the cone around +x
        assert T[:3, 1] @ [0, 0, 1] <= 1e-9  # image y (down) never points up
        np.testing.assert_allclose(T[:3, :3].T @ T[:3, :3], np.eye(3), atol=1e-12)


def test_camera_ik_reaches_the_pose_within_limits(robot):
    rng = np.random.default_rng(1)
    poses = sample_view_poses(rng, 15, [0.62, -0.3, 0.15], [0.85, 0.3, 0.85])
    seeds = [robot.configuration("home"), robot.configuration("retract")]
    solved = 0
    for T, _ in poses:
        q = solve_camera_ik(robot, T, seeds)
        if q is None:
            continue
        solved += 1
        _assert_reaches(robot, q, T)
    assert solved >= 10


_MOUNT = pin.SE3(pin.rpy.rpyToMatrix(0.3, -0.2, 2.0), np.array([0.4, -0.7, 0.25])).homogeneous


@pytest.mark.parametrize("T_world_base", [None, _MOUNT], ids=["base_at_origin", "mounted"])
def test_camera_ik_solves_reachable_random_targets(T_world_base):
    """Targets = camera poses of random configurations within the limits (seeded); all are
    solved from the three named seeds, also for a robot whose base is not at the origin
    (the MuJoCo model is shared by both robots, the base pose is not)."""
    robot = RobotModel.gen3(T_world_base)
    rng = np.random.default_rng(7)
    seeds = [robot.configuration(n) for n in ("home", "retract", "vertical")]
    targets = [robot.camera_pose(robot.random_configuration(rng)) for _ in range(20)]
    for T in targets:
        T_before = robot.camera_pose()  # at the configuration of the last update
        q = solve_camera_ik(robot, T, seeds)
        np.testing.assert_array_equal(robot.camera_pose(), T_before)  # robot state untouched
        assert q is not None
        _assert_reaches(robot, q, T)


def test_camera_ik_returns_none_for_an_unreachable_target(robot):
    T = np.eye(4)
    T[:3, 3] = [3.0, 0.0, 0.5]  # the Gen3 reaches about 0.9 m
    seeds = [robot.configuration("home"), robot.configuration("retract")]
    assert solve_camera_ik(robot, T, seeds, iters=50) is None


def test_camera_ik_needs_a_mujoco_model():
    panda = RobotModel.load("franka_panda")  # URDF-described: no MJCF for mink
    with pytest.raises(BackendUnavailableError, match="MJCF"):
        solve_camera_ik(panda, panda.camera_pose(panda.configuration("home")), [])


def test_random_selector_is_reproducible_and_valid(robot):
    cands = [ViewCandidate(np.zeros(7), None, np.zeros(3)) for _ in range(20)]
    a = make_selector("random", seed=3).select(cands, 3, SelectionContext())
    b = make_selector("random", seed=3).select(cands, 3, SelectionContext())
    c = make_selector("random", seed=4).select(cands, 3, SelectionContext())
    assert a == b and len(set(a)) == 3 and a != c
    assert make_selector("random").select(cands[:2], 3, SelectionContext()) in ([0, 1], [1, 0])
    with pytest.raises(UnknownNameError, match="available"):
        make_selector("oracle")
