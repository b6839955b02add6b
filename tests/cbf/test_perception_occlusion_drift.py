"""The perception row's occupancy term where occlusion and drift matter (issue 31, the
survivors of ``_occupancy_part`` and ``occupancy_info``): known-occupied voxels between the
camera and the swept volume hide what lies behind them — in the row's value, its
reference, the ``gradient="fd"`` differences (occlusion held) and the analytic gradient;
an explicit soft-wall angle is the one used; a row that has not selected a step yet has
no occupancy information; and on the bicycle (a camera that moves at zero input) the
occupancy part's rate inside the goal fade matches differences along the dynamics."""

import numpy as np
import pytest

from kinova_splat.cbf.barriers.perception import PerceptionBarrier, PerceptionConfig
from kinova_splat.cbf.interface import MapView, StepContext
from kinova_splat.nav.ground import Bicycle
from kinova_splat.splat.info.occupancy_gain import Visibility, occupancy_gain
from kinova_splat.splat.mapping.occupancy import OccupancyGrid
from tests.cbf.test_perception import U_TOWARD
from tests.cbf.test_perception_occupancy import _grid, _h_occ_by_definition
from tests.nav import test_perception_ground as ground


def _row(robot, **kw):
    kw = {"occupancy_weight": 1.0, "info_threshold_mode": "run", **kw}
    return PerceptionBarrier(robot, PerceptionConfig(precision="float64", **kw))


@pytest.fixture(scope="module")
def plate_world(robot):
    """The occupancy test grid with an occupied plate 5 cm thick across the home view's
    frustum, at the depth of the nearest third of the swept voxels the view sees."""
    q = robot.configuration("home")
    robot.update(q)
    g = _grid(robot)
    T = robot.camera_pose()
    row = _row(robot)
    row.select(StepContext.at(robot, q, U_TOWARD, MapView(occupancy=g)))
    m = row._occ_mask
    p = (m.centers - T[:3, 3]) @ T[:3, :3]
    V, _ = row.visibility(row._occ_edge).of(p)
    z0 = float(np.percentile(p[V > 0.5, 2], 30))
    ijk = np.argwhere(np.ones(g.shape, bool))
    pc = (g.centers(ijk) - T[:3, 3]) @ T[:3, :3]
    z = pc[:, 2]
    plate = (z > z0) & (z < z0 + 0.05) & (np.abs(pc[:, 0]) < z) & (np.abs(pc[:, 1]) < z)
    sel = tuple(ijk[plate].T)
    g.log_odds[sel] = 3.0
    g.touched[sel] = True
    return MapView(occupancy=g)


def test_occupied_voxels_hide_what_lies_behind_them(robot, plate_world):
    q = robot.configuration("home")
    grid = plate_world.occupancy
    row = _row(robot)
    v = row.compute(StepContext.at(robot, q, U_TOWARD, plate_world))
    T = robot.camera_pose(q)
    marched = row.occupancy_info(T, grid)
    blind = row.occupancy_info(T, None)  # no grid to march: nothing occluded
    assert marched.occluded.any() and not blind.occluded.any()
    assert marched.value < 0.9 * blind.value
    # the row marches its step's grid, for its value and for every reference view
    assert v.info.occ_info == pytest.approx(marched.value, rel=1e-12)
    h_occ, _, ref = _h_occ_by_definition(row, robot, T, plate_world)
    assert v.info.occ_ref == pytest.approx(ref, rel=1e-12)
    assert v.info.h_occ == pytest.approx(h_occ, rel=1e-12)
    assert v.info.occ_visible == marched.n_visible
    assert v.info.occ_ms > 0.0


def test_joint_differences_hold_the_steps_occlusion(robot, plate_world):
    """``gradient="fd"``: central differences over the joints with this step's occlusion
    held, equal to the analytic gradient (which holds it too) where the plate hides part of
    the swept volume; its value marches the grid as the analytic row's does."""
    kw = {"fd_eps": 1e-6}
    ana, fd = _row(robot, **kw), _row(robot, gradient="fd", **kw)
    home = robot.configuration("home")
    rng = np.random.default_rng(7)
    checked = 0
    for dq in [np.zeros(7)] + [rng.uniform(-0.05, 0.05, 7) for _ in range(2)]:
        q = home + dq
        va = ana.compute(StepContext.at(robot, q, U_TOWARD, plate_world))
        vf = fd.compute(StepContext.at(robot, q, U_TOWARD, plate_world))
        T = robot.camera_pose(q)
        occ = ana.occupancy_info(T, plate_world.occupancy)
        assert vf.info.occ_info == pytest.approx(occ.value, rel=1e-12)
        if not occ.occluded.any() or occ.value <= 1e-3:
            continue
        err = np.linalg.norm(va.grad - vf.grad) / np.linalg.norm(vf.grad)
        assert err < 1e-3, (err, va.grad, vf.grad)
        checked += 1
    assert checked >= 2


def test_an_explicit_soft_wall_angle_is_the_one_used(robot, plate_world):
    q = robot.configuration("home")
    row = _row(robot)
    row.select(StepContext.at(robot, q, U_TOWARD, plate_world))
    T = robot.camera_pose(q)
    grid = plate_world.occupancy
    edge = 2.0 * row._occ_edge + 0.1
    c = row.config
    vis = Visibility(row.base_camera_K(), *c.resolution, c.occupancy_near, c.occupancy_far, edge)
    want = occupancy_gain(row._occ_mask, T, vis, grid).value
    got = row.occupancy_info(T, grid, edge=edge).value
    assert got == pytest.approx(want, rel=1e-12)
    assert got != pytest.approx(row.occupancy_info(T, grid).value, rel=1e-6)


def test_a_row_that_has_selected_nothing_has_no_occupancy_information(robot, plate_world):
    row = _row(robot)
    occ = row.occupancy_info(robot.camera_pose(robot.configuration("home")), None)
    assert occ.value == 0.0 and occ.n_visible == 0 and occ.grad is None


def test_bicycle_occupancy_rate_inside_the_goal_fade(robot):
    """ω = 1 (the row is its occupancy part), goal mode with the goal 10 cm ahead (inside
    the fade): ``∇h·u + drift`` against a central difference of ``h_occ`` along
    ``robot.step`` (occlusion, reference and divisor of the step held, κ following the
    camera's distance to the goal)."""
    bike = Bicycle(**ground.CAM)
    grid = OccupancyGrid(lower=(-0.5, -1.0, 0.0), upper=(2.0, 1.0, 0.8), voxel=0.05)
    grid.mark_free_box((0.0, 0.0, 0.3), (0.3, 0.3, 0.3))
    gw = ground.small_world()
    world = MapView(gw.gmap, gw.fisher_prior, occupancy=grid)
    tau = 1e-6
    checked = seen = 0
    for x in ground._bicycle_states():
        row = ground._barrier(
            bike, occupancy_weight=1.0, info_threshold_mode="goal", goal_radius=0.3
        )
        goal = bike.camera_pose(x + np.array([0.1 * np.cos(x[2]), 0.1 * np.sin(x[2]), 0, 0]))
        v = row.compute(StepContext.at(bike, x, np.zeros(2), world, goal=goal))
        T = bike.camera_pose(x)
        occ = row.occupancy_info(T, grid)
        kappa0, _ = row._goal_fade_position(T, goal)
        assert 0.0 < kappa0 < row.config.info_ratio  # inside the fade
        assert v.info.occ_visible == occ.n_visible
        seen += occ.n_visible
        ref, c = v.info.occ_ref, row.config
        scale = max(ref, occ.value, c.occupancy_floor)
        if occ.value <= 1e-3:
            continue

        def h(Tq, occ=occ, ref=ref, scale=scale, row=row, goal=goal):
            val = row.occupancy_info(Tq, None, occlusion=occ.occluded).value
            return (val - row._goal_fade_position(Tq, goal)[0] * ref) / scale

        drift = float(v.drift[0])
        assert drift != 0.0
        for u in ground.BICYCLE_U:
            fd = (
                h(bike.camera_pose(bike.step(x, u, tau)))
                - h(bike.camera_pose(bike.step(x, u, -tau)))
            ) / (2 * tau)
            size = abs(drift) + float(np.linalg.norm(v.grad))
            assert float(v.grad[0] @ u) + drift == pytest.approx(fd, rel=1e-4, abs=1e-5 * size)
        checked += 1
    assert checked >= 2 and seen > 0
