"""Small pieces of the perception row against their definitions (mutation testing, issue
31): the prior it reads (the map's Fisher prior rescaled to the row's resolution, the
means' columns only where the prior has them), the reachable views (the camera turned by
±a about its own x and y axes), the turn angles' π/4 cap, the rollout's stretch, and the
swept volume of a robot without sphere paths (a ball of ``r_rob`` along the camera
path)."""

import numpy as np
import pytest

from kinova_splat.cbf.barriers.perception import (
    PerceptionBarrier,
    PerceptionConfig,
    TrajectoryMask,
)
from kinova_splat.cbf.interface import MapView, StepContext
from kinova_splat.nav.ground import Unicycle
from kinova_splat.splat.info.fisher import param_columns
from kinova_splat.splat.info.occupancy_gain import swept_voxels
from kinova_splat.splat.mapping.occupancy import OccupancyGrid
from tests.cbf.test_perception import U_TOWARD, prior_of, spread_prior


def test_the_prior_is_the_maps_rescaled_to_the_rows_resolution(robot, shelf_map):
    prior = prior_of(*spread_prior(len(shelf_map)))
    prior.pixels = 320 * 240  # the prior's reference image: not the row's
    world = MapView(shelf_map, prior)
    bar = PerceptionBarrier(robot, PerceptionConfig(resolution=(64, 48)))
    bar.compute(StepContext.at(robot, robot.configuration("home"), U_TOWARD, world))
    scale = prior.scale_for(64 * 48)
    assert scale != 1.0  # the rescaling matters at this resolution
    cols = param_columns(prior.params)
    np.testing.assert_allclose(bar.prior_color, prior.H[:, cols["colors"]] / scale, rtol=1e-12)
    op = prior.H[:, cols["opacity_logits"]][:, 0] / scale
    np.testing.assert_allclose(bar.prior_opacity, op, rtol=1e-12)
    if "means" in cols:
        np.testing.assert_allclose(bar.prior_means, prior.H[:, cols["means"]] / scale, rtol=1e-12)


def test_reachable_views_turn_the_camera_about_its_own_axes(robot):
    import pinocchio as pin

    bar = PerceptionBarrier(robot)
    T = robot.camera_pose(robot.configuration("home"))
    views = bar.reachable_views(T, np.array([0.2, 0.35]))
    assert len(views) == 4
    for V, (axis, a) in zip(views, [(0, 0.2), (0, -0.2), (1, 0.35), (1, -0.35)]):
        np.testing.assert_allclose(V[:3, 3], T[:3, 3], atol=1e-12)  # a pure turn
        rel = T[:3, :3].T @ V[:3, :3]
        w = pin.log3(rel)
        want = np.zeros(3)
        want[axis] = a
        np.testing.assert_allclose(w, want, atol=1e-12)


def test_turn_angles_are_capped_at_a_quarter_turn(robot):
    bar = PerceptionBarrier(robot, PerceptionConfig(horizon=200, occupancy_speed=1.0))
    robot.update(robot.configuration("home"))
    np.testing.assert_allclose(bar.turn_angles(robot), [np.pi / 4, np.pi / 4], rtol=0)


def test_stretch_of_the_rollout(robot):
    c = PerceptionConfig()
    tm = TrajectoryMask(c)
    robot.update(robot.configuration("home"))
    assert tm.stretch(robot, np.zeros(robot.nu)) == 1.0  # at rest: nothing to stretch
    v = robot.camera_jacobian(reference="world")[:3] @ U_TOWARD
    travel = float(np.linalg.norm(v)) * c.horizon * c.dt
    slow = 0.1 * U_TOWARD
    want = min(c.min_lookahead / (0.1 * travel), c.max_stretch)
    assert 1.0 < tm.stretch(robot, slow) == pytest.approx(want, rel=1e-12)
    fast = U_TOWARD * (2 * c.min_lookahead / travel)
    assert tm.stretch(robot, fast) == 1.0
    assert TrajectoryMask(PerceptionConfig(min_lookahead=0.0)).stretch(robot, slow) == 1.0


def test_swept_volume_of_a_robot_without_sphere_paths():
    robot = Unicycle(camera_height=0.3)
    g = OccupancyGrid(lower=(-1.0, -1.0, 0.0), upper=(1.5, 1.0, 0.8), voxel=0.05)
    x = np.array([0.0, 0.0, 0.0])
    u = np.array([0.5, 0.3])
    world = MapView(occupancy=g)
    bar = PerceptionBarrier(
        robot, PerceptionConfig(occupancy_weight=0.5, info_threshold_mode="run")
    )
    ctx = StepContext.at(robot, x, u, world)
    m = bar.mask.compute(robot, u, world)
    got = bar.swept_mask(ctx, m)
    c = bar.config
    want = swept_voxels(
        g, np.asarray(m.path, float), np.full(len(m.path), c.r_rob), c.occupancy_margin
    )
    np.testing.assert_array_equal(got.flat, want.flat)
    assert len(got) > 0
