"""The perception row at its edges (issue 31, survivors of ``perception.py``): a mask of a
single Gaussian, a view that sees nothing on a camera that drifts, a camera that does not
move, an empty map (+inf clearance) and one without a prior, a prior without the means'
columns or with a subset of parameters for the full EIG, the channel weights reaching
every EIG kernel, the gradient returned only when asked, the fade's drift rate, and the
mode error naming the valid modes."""

import numpy as np
import pytest

from kinova_splat.cbf.barriers.perception import (
    THRESHOLD_MODES,
    MaskResult,
    PerceptionBarrier,
    PerceptionConfig,
    TrajectoryMask,
)
from kinova_splat.cbf.interface import MapView, StepContext
from kinova_splat.errors import UnknownNameError
from kinova_splat.nav.ground import Bicycle
from kinova_splat.splat.gaussian_map import GaussianMap
from kinova_splat.splat.info.fisher import FisherPrior, n_columns
from kinova_splat.splat.mapping.occupancy import OccupancyGrid
from tests.cbf.test_perception import U_TOWARD, prior_of, spread_prior
from tests.nav import test_perception_ground as ground


def _bar(robot, **kw):
    return PerceptionBarrier(robot, PerceptionConfig(precision="float64", **kw))


def _one_gaussian_ahead(robot, params=None):
    """A map of one Gaussian 0.4 m along the home view's optical axis, with a prior."""
    T = robot.camera_pose(robot.configuration("home"))
    mean = T[:3, 3] + 0.4 * T[:3, 2]
    g = GaussianMap.from_arrays(mean[None], np.full((1, 3), 0.03), [[0.6, 0.4, 0.2]], [0.8])
    prior = FisherPrior(1) if params is None else FisherPrior(1, params=params)
    prior.H = np.full((1, n_columns(prior.params)), 0.05)
    return MapView(g, prior), T


def test_a_mask_of_one_gaussian_has_its_information(robot):
    world, T = _one_gaussian_ahead(robot)
    q = robot.configuration("home")
    ctx = StepContext.at(robot, q, U_TOWARD, world)
    rng, app = _bar(robot), _bar(robot, geometry_eig="none")
    assert len(rng.select(ctx).index) == 1 and len(app.select(ctx).index) == 1
    e_rng, e_app = rng.eig(T)[0], app.eig(T)[0]
    assert e_app > 0 and e_rng > e_app  # the one Gaussian's range adds to its appearance


def test_a_view_that_sees_nothing_on_a_drifting_camera(robot):
    """The bicycle turned away from the map: no masked Gaussian in view, so the EIG and
    its gradient are zero, the diagnostics count nothing, and the row still has a drift
    term (zero here: run mode, no fade) because the camera moves at zero input."""
    bike = Bicycle(**ground.CAM)
    x = np.array([0.0, 0.0, np.pi, 0.4])  # the map lies along +x
    b = ground._barrier(bike, info_threshold_mode="run")
    v = b.compute(StepContext.at(bike, x, np.zeros(2), ground.small_world()))
    assert v.info.eig == 0.0 and v.info.in_view == 0 and v.info.masked_in_view == 0
    assert v.drift is not None and v.drift.shape == (1,) and v.drift[0] == 0.0


def test_a_camera_that_does_not_move_looks_for_the_frontier_along_its_axis(robot, shelf_map):
    """u_ref = 0: the predicted path is one point, and d_k runs along the optical axis."""
    grid = OccupancyGrid(lower=(-0.6, -0.6, 0.0), upper=(0.9, 0.6, 1.2), voxel=0.05)
    grid.mark_free_box((0.15, 0.0, 0.6), (0.3, 0.3, 0.3))
    world = MapView(shelf_map, prior_of(*spread_prior(len(shelf_map))), occupancy=grid)
    q = robot.configuration("home")
    b = _bar(robot, info_threshold_mode="run")
    v = b.compute(StepContext.at(robot, q, np.zeros(7), world))
    T = robot.camera_pose(q)
    assert np.ptp(v.info.mask.path, axis=0).max() == 0.0
    d = b.frontier_distance(grid, v.info.mask, T)
    assert np.isfinite(d) and v.info.frontier_distance == d


def test_an_empty_map_is_infinitely_clear_and_needs_no_prior(robot):
    robot.update(robot.configuration("home"))
    m = TrajectoryMask(PerceptionConfig()).compute(robot, U_TOWARD, MapView(GaussianMap.empty()))
    assert np.all(m.min_rho == np.inf)
    for geometry in ("range", "none", "full"):
        b = _bar(robot, geometry_eig=geometry, info_threshold_mode="run")
        v = b.compute(StepContext.at(robot, robot.q, U_TOWARD, MapView(GaussianMap.empty())))
        assert v.info.eig == 0.0 and np.all(v.grad == 0.0) and np.isfinite(v.h[0])


def test_priors_without_the_means_or_with_a_subset_for_the_full_eig(robot):
    """A prior of colours and opacities only serves the appearance EIG; a prior of some
    parameters serves the full EIG over exactly those (the renderer's Fisher is asked for
    the prior's columns)."""
    world, T = _one_gaussian_ahead(robot, params=("opacity_logits", "colors"))
    q = robot.configuration("home")
    b = _bar(robot, geometry_eig="none")
    b.select(StepContext.at(robot, q, U_TOWARD, world))
    assert b.eig(T)[0] > 0
    full = _bar(robot, geometry_eig="full")
    full.select(StepContext.at(robot, q, U_TOWARD, world))
    assert full.full_params == ("opacity_logits", "colors")
    assert np.isfinite(full.eig(T)[0]) and full.eig(T)[0] > 0


@pytest.mark.parametrize("geometry", ["none", "full"])
def test_the_channel_weights_reach_the_eig(robot, shelf_map, geometry):
    """The observed Fisher is ``w_rgb · H_rgb + w_depth · H_depth``: the EIG is linear in
    the two weights (``E(2, 1) + E(1, 2) = 3 E(1, 1)``) and they are not interchangeable."""
    world = MapView(shelf_map, prior_of(*spread_prior(len(shelf_map))))
    q = robot.configuration("home") + 0.05
    ctx = StepContext.at(robot, q, U_TOWARD, world)
    T = robot.camera_pose(q)
    e = {}
    for wr, wd in ((1.0, 1.0), (2.0, 1.0), (1.0, 2.0)):
        b = _bar(robot, geometry_eig=geometry, weight_rgb=wr, weight_depth=wd)
        b.select(ctx)
        e[wr, wd] = b.eig(T)[0]
    assert e[2.0, 1.0] + e[1.0, 2.0] == pytest.approx(3 * e[1.0, 1.0], rel=1e-6)
    assert e[2.0, 1.0] != pytest.approx(e[1.0, 2.0], rel=1e-3)


def test_the_gradient_comes_only_when_asked(robot, shelf_map):
    world = MapView(shelf_map, prior_of(*spread_prior(len(shelf_map))))
    q = robot.configuration("home") + 0.05
    b = _bar(robot)
    b.select(StepContext.at(robot, q, U_TOWARD, world))
    T = robot.camera_pose(q)
    e0, g0 = b.eig(T)
    e1, g1 = b.eig(T, with_grad=True)
    assert g0 is None and g1.shape == (6,) and np.any(g1 != 0) and e0 == pytest.approx(e1)


def test_the_fade_has_no_drift_rate_without_a_drifting_camera_or_beyond_its_radius(robot):
    q = robot.configuration("home")
    T = robot.camera_pose(q)
    near = T.copy()
    near[:3, 3] += np.array([0.0, 0.0, 0.05])
    b = _bar(robot, goal_radius=0.1)
    kappa, grad, rate = b._goal_fade(robot, T, near)  # inside the fade, the arm
    assert 0 < kappa < b.config.info_ratio and np.any(grad) and rate == 0.0
    bike = Bicycle(**ground.CAM)
    x = ground._bicycle_states()[0]
    far = bike.camera_pose(x + np.array([1.0, 0.0, 0.0, 0.0]))
    kb = ground._barrier(bike, goal_radius=0.1)
    kappa, grad, rate = kb._goal_fade(bike, bike.camera_pose(x), far)
    assert kappa == kb.config.info_ratio and not np.any(grad) and rate == 0.0


def test_defaults_of_a_mask_result():
    m = MaskResult(np.array([3, 5]), np.zeros((4, 3)), np.ones(4), np.ones(4))
    assert m.path is m.centers and m.stretch == 1.0
    np.testing.assert_array_equal(m.weight, [1.0, 1.0])


def test_an_unknown_threshold_mode_names_the_valid_ones(robot):
    with pytest.raises(UnknownNameError, match="info_threshold_mode 'x'") as e:
        PerceptionBarrier(robot, info_threshold_mode="x")
    assert all(mode in str(e.value) for mode in THRESHOLD_MODES)
