import numpy as np
import pytest

from kinova_splat.errors import UnknownNameError
from kinova_splat.nbv import SelectionContext, make_selector, sample_view_poses, solve_camera_ik
from kinova_splat.nbv.candidates import ViewCandidate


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
        lim = robot.limited
        assert np.all(q[lim] >= robot.q_lower[lim]) and np.all(q[lim] <= robot.q_upper[lim])
        Tc = robot.camera_pose(q)
        assert np.linalg.norm(Tc[:3, 3] - T[:3, 3]) < 3e-3
        assert Tc[:3, 2] @ T[:3, 2] > np.cos(0.03)
    assert solved >= 10


def test_random_selector_is_reproducible_and_valid(robot):
    cands = [ViewCandidate(np.zeros(7), None, np.zeros(3)) for _ in range(20)]
    a = make_selector("random", seed=3).select(cands, 3, SelectionContext())
    b = make_selector("random", seed=3).select(cands, 3, SelectionContext())
    c = make_selector("random", seed=4).select(cands, 3, SelectionContext())
    assert a == b and len(set(a)) == 3 and a != c
    assert make_selector("random").select(cands[:2], 3, SelectionContext()) in ([0, 1], [1, 0])
    with pytest.raises(UnknownNameError, match="available"):
        make_selector("oracle")
