"""The occupancy part of the perception row assembled from its pieces (mutation testing,
issue 31): its gradient is the occupancy gain's own pose gradient through the camera
Jacobian, less the goal fade's, over the bounded scale (the row's analytic and
finite-difference modes share that assembly, so only this catches an error in it); the
soft walls' edge is the mean turn angle clipped to [0.02, π/4]."""

import numpy as np
import pytest

from kinova_splat.cbf.interface import MapView
from tests.cbf.test_perception import prior_of, spread_prior
from tests.cbf.test_perception_occupancy import _ctx, _grid, _h_occ_by_definition, _row


@pytest.fixture(scope="module")
def occ_only(robot):
    return MapView(occupancy=_grid(robot))


@pytest.mark.parametrize("mode", ["run", "goal"])
def test_occupancy_gradient_from_its_pieces(robot, occ_only, mode):
    q = robot.configuration("home") + np.array([0.05, -0.05, 0.0, 0.1, 0.0, -0.1, 0.0])
    robot.update(q)
    goal = None
    if mode == "goal":  # a goal 6 cm away: inside the fade, κ and its gradient move
        goal = robot.camera_pose().copy()
        goal[:3, 3] += np.array([0.06, 0.0, 0.0])
    row = _row(robot, occupancy_weight=1.0, info_threshold_mode=mode, goal_radius=0.1)
    v = row.compute(_ctx(robot, q, occ_only, goal))
    robot.update(q)
    T = robot.camera_pose()
    kappa, dkappa = row.config.info_ratio, np.zeros(robot.nu)
    if goal is not None:
        kappa, dkappa, _ = row._goal_fade(robot, T, goal)
        assert 0 < kappa < row.config.info_ratio and np.any(dkappa)
    h_occ, value, ref = _h_occ_by_definition(row, robot, T, occ_only, goal, kappa)
    assert value > 0 and ref > 0
    occ = row.occupancy_info(T, occ_only.occupancy, with_grad=True)
    g = occ.grad @ robot.camera_jacobian(reference="local")
    scale = max(ref, value, row.config.occupancy_floor)
    assert v.info.h_occ == pytest.approx(h_occ, rel=1e-12)
    np.testing.assert_allclose(v.grad[0], (g - dkappa * ref) / scale, rtol=1e-9, atol=1e-14)
    assert v.info.occ_visible == occ.n_visible


def test_soft_wall_edge_is_the_clipped_mean_turn(robot, occ_only):
    q = robot.configuration("home")
    for kw, want in (
        ({"occupancy_speed": 0.01}, 0.02),  # a tiny turn: the lower clip
        ({"horizon": 60}, np.pi / 4),  # a long horizon: every angle at its π/4 cap
        ({}, None),
    ):
        row = _row(robot, occupancy_weight=1.0, info_threshold_mode="run", **kw)
        row.compute(_ctx(robot, q, occ_only))
        robot.update(q)
        mean = float(np.mean(row.turn_angles(robot)))
        expect = float(np.clip(mean, 0.02, np.pi / 4)) if want is None else want
        assert row._occ_edge == pytest.approx(expect, rel=1e-12)
        if want is None:
            assert 0.02 < expect < np.pi / 4  # the default sits between the clips


def test_occupancy_part_needs_the_gaussian_map_not(robot, shelf_map):
    """With a Gaussian map as well, the occupancy part is the same (it reads the grid
    only), and the row is the weighted share of the two parts."""
    grid = _grid(robot)
    both = MapView(shelf_map, prior_of(*spread_prior(len(shelf_map))), occupancy=grid)
    q = robot.configuration("home")
    a = _row(robot, occupancy_weight=1.0, info_threshold_mode="run").compute(
        _ctx(robot, q, MapView(occupancy=grid))
    )
    b = _row(robot, occupancy_weight=1.0, info_threshold_mode="run").compute(_ctx(robot, q, both))
    assert b.info.h_occ == pytest.approx(a.info.h_occ, rel=1e-12)
    assert b.h[0] == pytest.approx(a.info.h_occ, rel=1e-12)  # share 1: the occupancy part


def test_nothing_unknown_to_see_gives_a_zero_occupancy_part(robot):
    """Every voxel known free: no view holds occupancy information, the divisor is the
    floor and the part is 0 (finite, with a finite gradient)."""
    from kinova_splat.splat.mapping.occupancy import OccupancyGrid

    g = OccupancyGrid(lower=(-0.6, -0.9, 0.0), upper=(1.2, 0.9, 1.3), voxel=0.04)
    g.mark_free_box((0.3, 0.0, 0.65), (0.9, 0.9, 0.65))
    q = robot.configuration("home")
    row = _row(robot, occupancy_weight=1.0, info_threshold_mode="run")
    v = row.compute(_ctx(robot, q, MapView(occupancy=g)))
    assert v.info.occ_info == 0.0 and v.info.occ_ref == 0.0
    assert v.info.h_occ == 0.0 and np.all(np.isfinite(v.grad))


def test_visibility_model_follows_the_row_and_its_edge(robot):
    row = _row(robot, occupancy_weight=1.0, occupancy_near=0.12, occupancy_far=1.7)
    a = row.visibility(0.1)
    assert (a.near, a.far, a.edge) == (0.12, 1.7, 0.1)
    assert (a.width, a.height) == tuple(row.config.resolution)
    np.testing.assert_array_equal(a.K, row.base_camera_K())
    assert row.visibility(0.1) is a  # the same edge: the cached model
    b = row.visibility(0.3)
    assert b.edge == 0.3 and b is not a


def test_without_the_term_the_occupancy_info_is_empty(robot):
    row = _row(robot)  # occupancy_weight 0: no swept volume
    T = robot.camera_pose(robot.configuration("home"))
    occ = row.occupancy_info(T, None)
    assert occ.value == 0.0 and occ.grad is None and occ.n_visible == 0
    assert occ.visibility.shape == (0,) and occ.occluded.shape == (0,)
    assert occ.occluded.dtype == bool
    g = row.occupancy_info(T, None, with_grad=True)
    assert g.grad.shape == (6,) and not g.grad.any()
