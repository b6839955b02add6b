"""The perception row's occupancy information term (issue 27): the swept volume of the
robot's spheres, the value the row adds, its joint gradient against the row's own joint
differences, the goal reference that includes it, and the paper's row without it."""

import numpy as np
import pytest

from kinova_splat.cbf.barriers.perception import PerceptionBarrier, PerceptionConfig
from kinova_splat.cbf.interface import MapView, StepContext
from kinova_splat.errors import ConfigError
from kinova_splat.splat.info.occupancy_gain import swept_voxels
from kinova_splat.splat.mapping.occupancy import OccupancyGrid
from tests.cbf.test_perception import U_TOWARD, prior_of, spread_prior


def _grid(robot):
    """Unknown space around the Gen3, a slab of it known free, one occupied wall."""
    g = OccupancyGrid(lower=(-0.6, -0.9, 0.0), upper=(1.2, 0.9, 1.3), voxel=0.04)
    robot.update(robot.configuration("home"))
    c = robot.sphere_centers()
    g.mark_free_box(c.mean(axis=0), np.array([0.15, 0.15, 0.15]))
    wall = (slice(40, 42), slice(0, 45), slice(0, 32))
    g.log_odds[wall] = 3.0
    g.touched[wall] = True
    return g


@pytest.fixture(scope="module")
def occ_world(robot, shelf_map):
    return MapView(shelf_map, prior_of(*spread_prior(len(shelf_map))), occupancy=_grid(robot))


def _row(robot, **kw):
    return PerceptionBarrier(robot, PerceptionConfig(precision="float64", **kw))


def _ctx(robot, q, world, goal=None):
    return StepContext.at(robot, q, U_TOWARD, world, goal=goal)


def test_swept_volume_is_the_spheres_along_the_rollout(robot, occ_world):
    row = _row(robot, occupancy_weight=1.0)
    q = robot.configuration("home")
    c = _ctx(robot, q, occ_world)
    m = row.select(c)
    mask = row._occ_mask
    moving = np.asarray(robot.spheres.moving, bool)
    P = robot.sphere_path(m.stretch * U_TOWARD, row.config.horizon, row.config.dt)[:, moving]
    r = np.tile(robot.spheres.radius[moving], len(P))
    ref = swept_voxels(occ_world.occupancy, P.reshape(-1, 3), r, row.config.occupancy_margin)
    np.testing.assert_array_equal(mask.flat, ref.flat)
    assert len(mask) > 100
    np.testing.assert_array_equal(robot.q, q)  # the rollout leaves the state alone
    # the first point of the rollout is the current configuration
    np.testing.assert_allclose(P[0], robot.sphere_centers()[moving])


def _h_occ_by_definition(row, robot, T, world, goal=None, kappa=None):
    """h_occ from the row's public pieces: the best of the current, the turned and the
    goal views as the reference, the bounded scale with the floor."""
    grid = world.occupancy
    I = row.occupancy_info(T, grid).value
    views = row.reachable_views(T, row.turn_angles(robot)) + ([goal] if goal is not None else [])
    ref = max([I] + [row.occupancy_info(V, grid).value for V in views])
    k = row.config.info_ratio if kappa is None else kappa
    return (I - k * ref) / max(ref, I, row.config.occupancy_floor), I, ref


def test_row_is_the_weighted_share_of_its_two_parts(robot, occ_world, shelf_map):
    q = robot.configuration("home") + np.array([0.05, -0.05, 0.0, 0.1, 0.0, -0.1, 0.0])
    paper = _row(robot, info_threshold_mode="run")
    half = _row(robot, occupancy_weight=0.5, info_threshold_mode="run")
    vp = paper.compute(_ctx(robot, q, occ_world))
    assert vp.info.occ_voxels == 0 and np.isnan(vp.info.h_occ) and paper._occ_mask is None
    vh = half.compute(_ctx(robot, q, occ_world))
    T = robot.camera_pose()
    h_occ, I, ref = _h_occ_by_definition(half, robot, T, occ_world)
    assert vh.info.occ_info == pytest.approx(I) and vh.info.occ_ref == pytest.approx(ref)
    assert vh.info.h_occ == pytest.approx(h_occ, rel=1e-12)
    assert ref > I > 0.0 and h_occ < 0.0  # a turned view sees more of the swept volume
    assert vh.h[0] == pytest.approx(0.5 * vp.h[0] + 0.5 * h_occ, rel=1e-9)
    assert vh.info.eig == pytest.approx(vp.info.eig, rel=1e-12)
    # without a grid the term is absent whatever its share
    bare = half.compute(_ctx(robot, q, MapView(shelf_map, occ_world.fisher_prior)))
    assert bare.info.occ_voxels == 0 and bare.h[0] == pytest.approx(vp.h[0], rel=1e-12)


def test_turn_angles_are_the_largest_turn_over_the_input_box(robot):
    """Σ_i |J_ωᵢ| u_max,i is attained at a vertex of the box: brute force over all 2⁷."""
    import itertools

    row = _row(robot, occupancy_weight=1.0)
    robot.update(robot.configuration("home") + 0.2)
    J = robot.camera_jacobian(reference="local")[3:5]
    lo, hi = robot.control_bounds()
    best = np.zeros(2)
    for signs in itertools.product((0, 1), repeat=robot.nu):
        u = np.where(np.array(signs, bool), hi, lo) * row.config.occupancy_speed
        best = np.maximum(best, J @ u)
    T = row.config.horizon * row.config.dt
    np.testing.assert_allclose(row.turn_angles(robot), np.minimum(best * T, np.pi / 4))


def test_joint_gradient_matches_the_rows_joint_differences(robot, occ_world):
    """Analytic (twist gradient through the LOCAL camera Jacobian) against the row's
    ``gradient="fd"`` (central differences over the joints, mask and occlusion held), over
    the grid alone (the Gaussian part has its own test)."""
    occ_world = MapView(occupancy=occ_world.occupancy)
    kw = dict(occupancy_weight=1.0, info_threshold_mode="run", fd_eps=1e-6)
    ana, fd = _row(robot, **kw), _row(robot, gradient="fd", **kw)
    rng = np.random.default_rng(4)
    home = robot.configuration("home")
    checked = 0
    for _ in range(3):
        q = home + rng.uniform(-0.15, 0.15, 7)
        va = ana.compute(_ctx(robot, q, occ_world))
        vf = fd.compute(_ctx(robot, q, occ_world))
        assert va.h[0] == pytest.approx(vf.h[0], rel=1e-12)
        assert va.info.h_occ == pytest.approx(vf.info.h_occ, rel=1e-12)
        if va.info.occ_info <= 1e-3:
            continue
        err = np.linalg.norm(va.grad - vf.grad) / np.linalg.norm(vf.grad)
        assert err < 1e-3, (err, va.grad, vf.grad)
        checked += 1
    assert checked >= 2


def test_goal_view_counts_among_the_reachable_views(robot, occ_world):
    q = robot.configuration("home")
    goal = robot.camera_pose(q + np.array([0.0, 0.3, 0.0, 0.3, 0.0, 0.3, 0.0]))
    robot.update(q)
    row = _row(robot, occupancy_weight=1.0)
    v = row.compute(_ctx(robot, q, occ_world, goal))
    T = robot.camera_pose()
    kappa, _ = row._goal_fade_position(T, goal)  # the goal mode's κ, faded near the goal
    h_occ, _, ref = _h_occ_by_definition(row, robot, T, occ_world, goal, kappa)
    assert v.info.occ_ref == pytest.approx(ref)
    assert v.info.h_occ == pytest.approx(h_occ, rel=1e-12)


def test_a_step_along_the_gradient_raises_the_occupancy_part(robot, occ_world):
    """The row's (joint) gradient of its occupancy part turns the camera toward what the
    reachable views see: a small step along it raises h_occ."""
    world = MapView(occupancy=occ_world.occupancy)
    row = _row(robot, occupancy_weight=1.0, info_threshold_mode="run")
    q = robot.configuration("home") + np.array([0.05, -0.05, 0.0, 0.1, 0.0, -0.1, 0.0])
    v = row.compute(_ctx(robot, q, world))
    g = v.grad[0]
    assert np.linalg.norm(g) > 0
    ref = v.info.occ_ref
    q1 = q + 0.01 * g / np.linalg.norm(g)
    robot.update(q1)
    I1 = row.occupancy_info(robot.camera_pose(), world.occupancy).value
    assert I1 > v.info.occ_info
    assert (I1 - row.config.info_ratio * ref) > (v.info.occ_info - row.config.info_ratio * ref)


def test_bad_occupancy_parameters_are_config_errors(robot):
    for kw in (
        {"occupancy_weight": -1.0},
        {"occupancy_weight": np.nan},
        {"occupancy_margin": -0.1},
    ):
        with pytest.raises(ConfigError, match=list(kw)[0]):
            _row(robot, **kw)
