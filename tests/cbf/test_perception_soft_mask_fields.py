"""The soft mask changes only which Gaussians are masked and their weights: the balls, the
clearances, the path and the stretch are the binary mask's; the binary mask computes no
weights (no division by its zero band); a band of any width and a mask of one Gaussian
get their smoothstep weights.  Written against mutation survivors of the sixth pass
(issue 31)."""

import warnings

import numpy as np
import pytest

from kinova_splat.cbf.barriers.perception import PerceptionConfig, TrajectoryMask
from kinova_splat.cbf.interface import MapView
from kinova_splat.splat.gaussian_map import GaussianMap
from tests.cbf.test_perception import U_TOWARD, prior_of, spread_prior
from tests.cbf.test_perception_mask_contracts import _brute


@pytest.fixture(scope="module")
def world(shelf_map):
    return MapView(shelf_map, prior_of(*spread_prior(len(shelf_map))))


def _smoothstep_weights(radii, D, band):
    t = np.clip((radii[:, None] + band - D) / band, 0.0, 1.0)
    return np.max(t * t * (3 - 2 * t), axis=0)


@pytest.mark.parametrize("band", [0.02, 1.0])
def test_a_band_keeps_the_balls_path_and_stretch_of_the_binary_mask(robot, world, band):
    robot.update(robot.configuration("home"))
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the binary mask divides by nothing
        binary = TrajectoryMask(PerceptionConfig()).compute(robot, U_TOWARD, world)
    soft = TrajectoryMask(PerceptionConfig(mask_band=band)).compute(robot, U_TOWARD, world)
    for name in ("centers", "radii", "min_rho", "path"):
        np.testing.assert_array_equal(getattr(soft, name), getattr(binary, name), err_msg=name)
    assert soft.stretch == binary.stretch
    assert set(binary.index) <= set(soft.index) and len(soft.index) > len(binary.index)
    *_, radii, _, D = _brute(robot, U_TOWARD, world, PerceptionConfig(mask_band=band))
    w = _smoothstep_weights(radii, D, band)
    np.testing.assert_allclose(soft.weight, w[soft.index], rtol=0, atol=1e-12)
    assert np.any(soft.weight < 1.0)


def test_a_mask_of_one_gaussian_in_the_band_has_its_partial_weight(robot):
    """One Gaussian placed just beyond the edge of the first look-ahead ball: masked with
    its smoothstep weight strictly between 0 and 1."""
    q = robot.configuration("home")
    robot.update(q)
    T = robot.camera_pose(q)
    band = 0.05
    c = PerceptionConfig(mask_band=band)
    for extra in np.linspace(0.01, 0.2, 20):  # along the optical axis, beyond the balls
        mean = T[:3, 3] + (max(c.view_lookahead) + c.r_min + extra) * T[:3, 2]
        g = GaussianMap.from_arrays(mean[None], np.full((1, 3), 0.005), [[0.5] * 3], [0.8])
        world = MapView(g, prior_of(*spread_prior(1)))
        *_, radii, _, D = _brute(robot, U_TOWARD, world, c)
        w = _smoothstep_weights(radii, D, band)[0]
        if 0.0 < w < 1.0:
            break
    else:
        pytest.fail("no distance put the Gaussian in the band")
    m = TrajectoryMask(c).compute(robot, U_TOWARD, world)
    np.testing.assert_array_equal(m.index, [0])
    assert m.weight[0] == pytest.approx(w, abs=1e-12)


def test_a_capped_soft_mask_keeps_the_nearest_with_their_own_weights(robot, world):
    """``max_masked`` below the soft mask's size: the kept Gaussians are the nearest to the
    path (as for the binary mask) and each keeps the weight the uncapped mask gives it
    (the ball's pairs only are evaluated; the cap selects rows of both arrays alike)."""
    robot.update(robot.configuration("home"))
    band = 0.05
    full = TrajectoryMask(PerceptionConfig(mask_band=band)).compute(robot, U_TOWARD, world)
    cap = len(full.index) // 3
    assert cap > 10
    m = TrajectoryMask(PerceptionConfig(mask_band=band, max_masked=cap)).compute(
        robot, U_TOWARD, world
    )
    assert len(m.index) == cap and np.all(np.diff(m.index) > 0)
    means = world.gmap.means
    dist = np.linalg.norm(means[full.index, None] - full.centers[None], axis=2).min(axis=1)
    np.testing.assert_array_equal(m.index, np.sort(full.index[np.argsort(dist)[:cap]]))
    pos = np.searchsorted(full.index, m.index)
    np.testing.assert_array_equal(m.weight, full.weight[pos])
