"""Unknown space as an obstacle for the ground robot (issue 28, item 1): the arm's
unknown-space row over the grid's cells in the robot's height band, the start volumes
(the turning disk and the camera's blind radius), the swept-volume rule and the nominal
that drives only toward what the camera faces."""

from __future__ import annotations

import math

import numpy as np
import pytest

from kinova_splat.cbf.filter import FilterConfig, SafetyFilter
from kinova_splat.cbf.interface import MapView, StepContext
from kinova_splat.errors import ConfigError
from kinova_splat.nav.ground import Unicycle
from kinova_splat.nav.perception_nav import (
    GroundNavConfig,
    RouteFollower,
    blind_radius,
    block_unknown_near,
    drive_half_angle,
    height_band,
    look_point,
    near_unknown_radius,
    plan_route,
    turning_radius,
    unknown_space_rows,
)
from kinova_splat.splat.mapping.occupancy import FREE, OCCUPIED, UNKNOWN, OccupancyGrid

CFG = GroundNavConfig(unknown_space=True)


def _robot():
    return Unicycle(radius=0.2, v_max=0.3, omega_max=1.0, height=0.3, camera_height=0.35)


def _grid():
    return OccupancyGrid(lower=(-1.0, -1.0, 0.0), upper=(3.0, 1.0, 0.8), voxel=0.1)


def test_mark_free_cylinder_marks_the_centres_inside_and_nothing_else():
    g = _grid()
    n = g.mark_free_cylinder([0.52, -0.13], 0.37, 0.1, 0.5)
    idx = np.argwhere(np.ones(g.shape, bool))
    c = g.centers(idx)
    inside = (
        (np.hypot(c[:, 0] - 0.52, c[:, 1] + 0.13) <= 0.37) & (c[:, 2] >= 0.1) & (c[:, 2] <= 0.5)
    )
    free = g.state()[tuple(idx.T)] == FREE
    np.testing.assert_array_equal(free, inside)
    assert n == int(inside.sum()) > 0
    rev = g.revision
    assert g.mark_free_cylinder([0.52, -0.13], 0.37, 0.1, 0.5) == n
    assert g.revision == rev  # nothing changed: the rows keep their cell index
    assert g.mark_free_cylinder([0.0, 0.0], 0.0, 0.1, 0.5) == 0
    assert g.mark_free_cylinder([0.0, 0.0], 0.3, 0.5, 0.1) == 0


def test_the_row_sees_only_the_cells_of_the_height_band():
    """Everything unknown except a free slab of the band around the robot: the floor's
    layer and the layers above the band are unknown too, yet each sphere's row is its
    exact lateral clearance to the slab's edge (brute force over the band's cells)."""
    robot = _robot()
    robot.update(np.array([0.0, 0.0, 0.0]))
    lo, hi = height_band(CFG, robot)
    assert (lo, hi) == pytest.approx((0.1, 0.5))
    g = _grid()
    g.mark_free_box([0.15, 0.05, 0.3], [0.45, 0.4, 0.2 + 1e-6], cover="center")
    (bar,) = unknown_space_rows(CFG, robot)
    v = bar.compute(StepContext(robot, np.zeros(2), MapView(occupancy=g), 0.1))
    P = robot.sphere_centers()
    # brute force: every non-free cell of the band's layers (1..4), as a cube
    st = g.state()
    idx = np.argwhere(st != FREE)
    idx = idx[(idx[:, 2] >= 1) & (idx[:, 2] <= 4)]
    C = g.centers(idx)
    for s, p in enumerate(P):
        x = np.clip(p, C - 0.05, C + 0.05)
        d = np.linalg.norm(x - p, axis=1).min() - bar.radii[s]
        assert d < bar.activation  # a live row
        assert v.h[s * bar.nearest_k] == pytest.approx(d, abs=1e-9)
    # a cube of the floor's layer right under the robot changes nothing
    g.log_odds[10, 10, 0] = 2.0
    g.touched[10, 10, 0] = True
    g.revision += 1
    v2 = bar.compute(StepContext(robot, np.zeros(2), MapView(occupancy=g), 0.1))
    np.testing.assert_allclose(v2.h, v.h)


def test_a_unicycle_driven_into_unseen_space_stops_at_its_edge():
    """Forward invariance in closed loop: the nominal drives at full speed toward space no
    frame has seen; every sphere keeps its margin to every non-free cube of the band at
    every step, and the robot comes to rest short of the edge."""
    robot = _robot()
    x = np.array([0.0, 0.0, 0.0])
    robot.update(x)
    g = _grid()
    g.mark_free_box([0.25, 0.0, 0.3], [0.75, 0.6, 0.2 + 1e-6], cover="center")  # to x = 1
    bars = unknown_space_rows(CFG, robot)
    filt = SafetyFilter(robot, bars, config=FilterConfig(weighting="identity", dt=0.1),
                        world=MapView(occupancy=g))  # fmt: skip
    edge = 1.0
    for _ in range(80):
        res = filt.solve(x, np.array([0.3, 0.0]))
        assert not res.fallback
        x = robot.step(x, res.u, 0.1)
        robot.update(x)
        front = robot.sphere_centers()[:, 0].max() + robot.spheres.radius.max()
        assert front <= edge + 1e-9
    assert front > edge - 0.05  # it went most of the way, not safe by standing still
    assert abs(res.u[0]) < 1e-3


def test_blind_radius_puts_the_lowest_cell_ball_at_the_view_edge():
    robot = _robot()
    band = height_band(CFG, robot)
    v = 0.1
    R = blind_radius(robot, band, v, CFG.fovy)
    d = R - abs(robot.camera_offset)
    z_bottom = band[0] + 0.5 * v - 0.5 * math.sqrt(3) * v
    angle = math.atan2(robot.camera_height - z_bottom, d)
    assert angle == pytest.approx(math.radians(CFG.fovy) / 2 + robot.camera_pitch)
    assert turning_radius(robot) == pytest.approx(np.max(np.abs(robot.spheres.offset)) + 0.2)


def test_the_blind_radius_of_the_frame_is_where_the_free_test_first_clears_the_lowest_cell():
    """With the frame's rows, the blind radius is the free test's own: on an exact floor
    image from the robot's camera, the band's lowest cell straight ahead is cleared 5 cm
    beyond it and not 5 cm short of it."""
    from kinova_splat.camera import Camera, RGBDFrame, intrinsics_from_fovy

    robot = _robot()
    band = height_band(CFG, robot)
    R = blind_radius(robot, band, CFG.voxel, CFG.fovy, CFG.height)
    assert R > blind_radius(robot, band, CFG.voxel, CFG.fovy)  # the footprint and a pixel
    w, h, hc = CFG.width, CFG.height, robot.camera_height
    T = np.eye(4)
    T[:3, :3] = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])
    T[:3, 3] = (0.0, 0.0, hc)
    K = intrinsics_from_fovy(CFG.fovy, w, h)
    dy = (np.arange(h)[:, None] + 0.5 - K[1, 2]) / K[1, 1] * np.ones((1, w))
    with np.errstate(divide="ignore"):
        depth = np.minimum(np.where(dy > 0, hc / dy, np.inf), 3.0).astype(np.float32)
    z0 = band[0] + 0.5 * CFG.voxel
    for d, free in ((R + 0.05, True), (R - 0.05, False)):
        # a grid whose lowest band cell straight ahead is centred d away
        lo = (d - 0.5 * CFG.voxel - 20 * CFG.voxel, -0.55, 0.0)
        g = OccupancyGrid(lower=lo, upper=(lo[0] + 3.0, 0.55, 0.6), voxel=CFG.voxel, stride=1)
        g.integrate(RGBDFrame(np.zeros((h, w, 3), np.uint8), depth, Camera(K, w, h, T)))
        assert bool(g.state_at(np.array([[d, 0.0, z0]]))[0] == FREE) is free, d


def test_the_nominal_drives_only_toward_what_the_camera_faces():
    robot = _robot()
    phi = math.atan(math.tan(math.radians(30)) * 80 / 60)  # the horizontal half view
    assert drive_half_angle(CFG) == pytest.approx(phi)
    # with the robot: at this heading error the swept corridor's edge at the blind radius
    # lies on the edge of the view
    half = drive_half_angle(CFG, robot)
    R = blind_radius(robot, height_band(CFG, robot), CFG.voxel, CFG.fovy, CFG.height)
    edge = half + math.atan2(float(np.max(robot.spheres.radius)), R)
    assert 0.0 < half < phi and edge == pytest.approx(phi)
    gated = RouteFollower(
        robot, goal=[3.0, 0.0], lookahead=0.6, goal_tol=0.2, drive_half_angle=half
    )
    free = RouteFollower(robot, goal=[3.0, 0.0], lookahead=0.6, goal_tol=0.2)
    for f in (gated, free):
        f.set_route(np.array([[0.0, 0.0], [0.0, 2.0]]), to_goal=False)
    side = np.array([0.0, 0.0, np.pi / 2 - 1.2 * half])  # the route just outside the view
    assert gated(side)[0] == 0.0 and free(side)[0] > 0.0
    assert gated(side)[1] == pytest.approx(free(side)[1])  # it turns the same way
    ahead = np.array([0.0, 0.0, np.pi / 2 - 0.5 * half])  # inside: as before
    np.testing.assert_allclose(gated(ahead), free(ahead))


def test_unknown_space_on_the_bicycle_is_refused():
    with pytest.raises(ConfigError, match="second-order"):
        GroundNavConfig(robot="bicycle", unknown_space=True)
    assert unknown_space_rows(GroundNavConfig(), _robot()) == []


# ---------------------------------------------------------------- the "near" planner
def _room(nx=60, ny=40, h=0.1):
    """A walled 6 × 4 m room, all seen free, with a 0.4 m unknown square at (4.0, 2.0)."""
    occ = np.full((nx, ny), FREE, dtype=np.int8)
    occ[0, :] = occ[-1, :] = occ[:, 0] = occ[:, -1] = OCCUPIED
    occ[38:42, 18:22] = UNKNOWN
    return occ, h, np.zeros(2)


def test_block_unknown_near_marks_exactly_the_unknown_columns_within_the_radius():
    occ, h, org = _room()
    xy, R = np.array([3.5, 2.05]), 0.57  # no cell centre on the circle
    out = block_unknown_near(occ, h, org, xy, R)
    ij = np.argwhere(np.ones_like(occ, bool))
    d = np.linalg.norm(org + (ij + 0.5) * h - xy, axis=1).reshape(occ.shape)
    expect = occ.copy()
    expect[(occ == UNKNOWN) & (d <= R)] = OCCUPIED
    np.testing.assert_array_equal(out, expect)
    assert np.any((occ == UNKNOWN) & (d > R) & (out == UNKNOWN))  # the far part stays
    np.testing.assert_array_equal(block_unknown_near(occ, h, org, [-5.0, -5.0], R), occ)


def test_a_route_held_short_by_near_unknown_space_goes_to_a_look_point_first():
    """The goal lies in an unknown square: with the robot beside it, the "near" planner
    blocks the square, the route ends at the robot, and the route goes instead to the
    passable cell nearest that end from which every near unknown column is beyond the
    radius (brute force over the room's cells); from afar it goes to the goal."""
    robot = _robot()
    occ, h, org = _room()
    R = near_unknown_radius(CFG, robot)
    goal = np.array([3.9, 2.0])  # in the square, nearer its side facing the robot
    x = np.array([3.5, 2.0, 0.0])  # the whole square within the radius
    route, to_goal, look = plan_route(CFG, robot, occ, h, org, x, goal)
    assert not to_goal and look is not None
    np.testing.assert_allclose(route[-1], look, atol=1e-9)
    occ_plan = block_unknown_near(occ, h, org, x[:2], R)
    from kinova_splat.nav.astar import plan_2d

    end = plan_2d(
        occ_plan,
        h,
        org,
        x[:2],
        goal,
        0.2,
        unknown="free",
        unreachable="closest",
        clearance_cost=CFG.plan_clearance_cost,
        clearance_range=CFG.plan_clearance_range,
    )[-1]
    assert np.linalg.norm(end - x[:2]) <= 2 * h  # held at the robot
    ij = np.argwhere(occ == UNKNOWN)
    cells = org + (ij + 0.5) * h
    B = cells[np.linalg.norm(cells - end, axis=1) <= R]
    assert len(B)
    assert np.min(np.linalg.norm(B - look, axis=1)) >= R + 0.5 * h - 1e-9
    np.testing.assert_allclose(
        look_point(CFG, robot, occ, occ_plan, h, org, x[:2], end), look, atol=1e-12
    )
    # from 2 m away the square is beyond the radius: the route goes to the goal itself
    far = plan_route(CFG, robot, occ, h, org, np.array([1.5, 2.0, 0.0]), goal)
    assert far[1] and far[2] is None
    # the optimistic planner goes to the goal from beside it too
    opt = plan_route(
        GroundNavConfig(unknown_space=True, plan_unknown="free"), robot, occ, h, org, x, goal
    )
    assert opt[1] and opt[2] is None


def test_the_start_scan_turns_in_place_for_its_steps_then_follows_the_route():
    robot = _robot()
    f = RouteFollower(robot, goal=[3.0, 0.0], lookahead=0.6, goal_tol=0.2)
    f.set_route(np.array([[0.0, 0.0], [3.0, 0.0]]), to_goal=True)
    x = np.zeros(3)
    plain = f(x)
    f.start_scan(3)
    for _ in range(3):
        np.testing.assert_allclose(f(x), [0.0, 0.5 * robot.omega_max])
    np.testing.assert_allclose(f(x), plain)
    assert plain[0] > 0.0
