"""The trajectory mask against brute force (mutation testing, issue 31): the balls' centres
(the rolled-out camera path, then points along the optical axis), each ball's clearance
``min ρ`` over *every* Gaussian (the k-d tree's k nearest suffice), its radius, the
masked set, the cap on it (the Gaussians nearest to the balls' centres kept), and the
empty map."""

import numpy as np
import pytest

from kinova_splat.cbf.barriers.environment import avar_factor
from kinova_splat.cbf.barriers.perception import PerceptionConfig, TrajectoryMask
from kinova_splat.cbf.interface import MapView
from kinova_splat.splat.gaussian_map import GaussianMap
from tests.cbf.test_perception import U_TOWARD


def _brute(robot, u, world, c):
    s = TrajectoryMask(c).stretch(robot, u)
    path = robot.camera_path(s * np.asarray(u, float), c.horizon, c.dt)
    T = robot.camera_pose()
    P = np.vstack([path] + [T[:3, 3] + d * T[:3, 2] for d in c.view_lookahead])
    means, sigma = world.gmap.means, world.max_sigma()
    D = np.linalg.norm(means[None] - P[:, None], axis=2)  # [B, N]
    rho = D - avar_factor(c.epsilon) * sigma[None] - c.r_rob
    min_rho = rho.min(axis=1)
    radii = c.r_min + c.beta1 * np.exp(-c.beta2 * np.maximum(min_rho, 0.0))
    inside = np.flatnonzero((D <= radii[:, None]).any(axis=0))
    return path, P, min_rho, radii, inside, D


def test_mask_against_brute_force(robot, shelf_map):
    world = MapView(shelf_map)
    c = PerceptionConfig(k_nearest=len(shelf_map))  # the tree's k nearest: every Gaussian
    robot.update(robot.configuration("home"))
    m = TrajectoryMask(c).compute(robot, U_TOWARD, world)
    path, P, min_rho, radii, inside, _ = _brute(robot, U_TOWARD, world, c)
    np.testing.assert_allclose(m.path, path, atol=1e-12)
    np.testing.assert_allclose(m.centers, P, atol=1e-12)
    assert len(P) == c.horizon + 1 + len(c.view_lookahead)
    np.testing.assert_allclose(m.min_rho, min_rho, atol=1e-9)
    np.testing.assert_allclose(m.radii, radii, atol=1e-9)
    np.testing.assert_array_equal(m.index, inside)
    assert len(m.index) > 0
    # the default k = 8 nearest give the same clearances (ρ grows with the distance less σ)
    d = TrajectoryMask(PerceptionConfig()).compute(robot, U_TOWARD, world)
    np.testing.assert_allclose(d.min_rho, min_rho, atol=1e-9)


def test_the_cap_keeps_the_gaussians_nearest_to_the_balls(robot, shelf_map):
    world = MapView(shelf_map)
    robot.update(robot.configuration("home"))
    full = TrajectoryMask(PerceptionConfig()).compute(robot, U_TOWARD, world)
    n = len(full.index)
    assert n > 10
    cap = n // 3
    m = TrajectoryMask(PerceptionConfig(max_masked=cap)).compute(robot, U_TOWARD, world)
    assert len(m.index) == cap and np.all(np.diff(m.index) > 0)
    means = shelf_map.means
    dist = np.linalg.norm(means[full.index, None] - full.centers[None], axis=2).min(axis=1)
    want = np.sort(full.index[np.argsort(dist, kind="stable")[:cap]])
    np.testing.assert_array_equal(m.index, want)
    # a cap equal to the size keeps all
    same = TrajectoryMask(PerceptionConfig(max_masked=n)).compute(robot, U_TOWARD, world)
    np.testing.assert_array_equal(same.index, full.index)


def test_empty_map_masks_nothing_with_the_minimum_balls(robot):
    world = MapView(GaussianMap.empty())
    c = PerceptionConfig()
    robot.update(robot.configuration("home"))
    m = TrajectoryMask(c).compute(robot, U_TOWARD, world)
    assert m.index.size == 0 and m.index.dtype == np.int64
    assert len(m.centers) == c.horizon + 1 + len(c.view_lookahead)
    np.testing.assert_array_equal(m.radii, np.full(len(m.centers), c.r_min))
    assert np.all(np.isinf(m.min_rho)) and m.path is not None and len(m.path) == c.horizon + 1


def test_paper_mask_without_look_ahead_points(robot, shelf_map):
    """``view_lookahead = ()``: the balls are the path alone (the paper's mask)."""
    world = MapView(shelf_map)
    robot.update(robot.configuration("home"))
    m = TrajectoryMask(PerceptionConfig(view_lookahead=())).compute(robot, U_TOWARD, world)
    np.testing.assert_array_equal(m.centers, m.path)
    assert len(m.centers) == PerceptionConfig().horizon + 1


@pytest.mark.parametrize("d", [0.15, 0.3])
def test_look_ahead_points_lie_on_the_optical_axis(robot, shelf_map, d):
    world = MapView(shelf_map)
    robot.update(robot.configuration("home"))
    c = PerceptionConfig(view_lookahead=(d,))
    m = TrajectoryMask(c).compute(robot, U_TOWARD, world)
    T = robot.camera_pose()
    np.testing.assert_allclose(m.centers[-1], T[:3, 3] + d * T[:3, 2], atol=1e-12)
