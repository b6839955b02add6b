"""What :meth:`PerceptionBarrier.compute` assembles (mutation testing, issue 31): the row
of every threshold mode and scale against its formula, the drift of a robot whose camera
moves at zero input against differences along its dynamics (the bicycle), the analytic
gradient taken from the EIG's own gradient, the floors of the goal reference and of the
divisor, and the diagnostics the step logs carry."""

import numpy as np
import pytest

from kinova_splat.cbf.barriers.perception import PerceptionBarrier, PerceptionConfig
from kinova_splat.cbf.interface import MapView, StepContext
from kinova_splat.nav.ground import Bicycle
from kinova_splat.splat.mapping.occupancy import OccupancyGrid
from tests.cbf.test_perception import U_TOWARD, prior_of, spread_prior
from tests.nav import test_perception_ground as ground


@pytest.fixture(scope="module")
def world(shelf_map):
    return MapView(shelf_map, prior_of(*spread_prior(len(shelf_map))))


def _at(robot, q, world, goal=None, **kw):
    bar = PerceptionBarrier(robot, PerceptionConfig(**kw))
    return bar, bar.compute(StepContext.at(robot, q, U_TOWARD, world, goal=goal))


def test_absolute_row_is_the_eig_less_the_threshold(robot, world):
    q = robot.configuration("home")
    for thr in (0.0, 7.5):
        _, v = _at(robot, q, world, info_threshold_mode="absolute", info_threshold=thr)
        assert v.info.eig > 0
        assert v.h[0] == pytest.approx(v.info.eig - thr, rel=1e-12, abs=1e-12)


@pytest.mark.parametrize("h_scale", ["bounded", "reference"])
def test_goal_row_against_its_formula_and_its_analytic_gradient(robot, world, h_scale):
    """``h_p = (EIG − κ I_ref) / scale`` with the scale of ``h_scale``; the gradient is the
    EIG's own pose gradient through the camera Jacobian, less the fade's, over the scale
    (beyond ``goal_radius`` the fade is constant: κ)."""
    home = robot.configuration("home")
    goal = robot.camera_pose(home)
    q = home + np.array([0.4, 0.0, 0.0, 0.0, 0.0, 0.0, 0.3])
    bar, v = _at(robot, q, world, goal, info_threshold_mode="goal", h_scale=h_scale)
    c, ref, eig = bar.config, v.info.eig_ref, v.info.eig
    scale = max(ref, eig, c.ref_floor) if h_scale == "bounded" else ref
    assert v.h[0] == pytest.approx((eig - c.info_ratio * ref) / scale, rel=1e-12)
    robot.update(q)
    sup = bar.support(robot.camera_pose())
    e, g_xi = bar._eig_on(sup, robot.camera_pose(), with_grad=True)
    assert e == pytest.approx(eig, rel=1e-12)
    want = (g_xi @ robot.camera_jacobian(reference="local")) / scale
    np.testing.assert_allclose(v.grad[0], want, rtol=1e-10, atol=1e-14)
    assert v.drift is None  # the arm's camera does not move at zero input


def test_floors_of_the_goal_reference_and_of_the_divisor(robot, world):
    """A goal view that sees none of the mask: the bounded scale keeps ``I_ref = 0`` (the
    goal view satisfies the row) and divides by ``ref_floor``; the reference scale floors
    ``I_ref`` itself."""
    home = robot.configuration("home")
    away = home.copy()
    away[0] += np.pi  # the base turned round: the views look away from the map
    goal = robot.camera_pose(away)
    q = away + np.array([0.0, 0.4, 0.0, 0.3, 0.0, 0.0, 0.0])  # beyond goal_radius
    bar, v = _at(robot, q, world, goal, info_threshold_mode="goal")
    dist = np.linalg.norm(robot.camera_pose(q)[:3, 3] - goal[:3, 3])
    assert dist > bar.config.goal_radius
    assert v.info.eig == 0.0 and v.info.eig_ref == 0.0
    assert v.h[0] == 0.0 and np.all(np.isfinite(v.grad))
    bar, w = _at(robot, q, world, goal, info_threshold_mode="goal", h_scale="reference")
    assert w.info.eig_ref == bar.config.ref_floor
    assert w.h[0] == pytest.approx(-bar.config.info_ratio, rel=1e-12)


def test_diagnostics_are_the_rows_own_numbers(robot, world):
    grid = OccupancyGrid(lower=(-0.6, -0.6, 0.0), upper=(0.9, 0.6, 1.2), voxel=0.05)
    grid.mark_free_box((0.15, 0.0, 0.6), (0.3, 0.3, 0.3))
    w = MapView(world.gmap, world.fisher_prior, occupancy=grid)
    q = robot.configuration("home")
    bar, v = _at(robot, q, w, info_threshold_mode="run")
    info = v.info
    assert info.h == v.h[0]
    assert info.masked == len(info.mask.index) > 0
    assert info.grad_norm == pytest.approx(float(np.linalg.norm(v.grad)), rel=1e-12)
    robot.update(q)
    T = robot.camera_pose()
    sup = bar.support(T)
    assert info.in_view == len(sup.gmap) > 0 and info.masked_in_view == sup.n_masked_in_view
    d = bar.frontier_distance(grid, info.mask, T)
    assert np.isfinite(d) and info.frontier_distance == d
    assert 0.0 < info.compute_ms < 6e4 and 0.0 <= info.occ_ms <= info.compute_ms
    assert (info.occ_info, info.occ_ref, info.occ_voxels, info.occ_visible) == (0.0, 0.0, 0, 0)
    assert np.isnan(info.h_occ)  # the occupancy term is off
    # without a grid the frontier is infinitely far
    _, v2 = _at(robot, q, world, info_threshold_mode="run")
    assert v2.info.frontier_distance == float("inf")


@pytest.mark.parametrize("mode", ["absolute", "goal"])
def test_bicycle_drift_and_rate_match_differences_along_its_dynamics(mode):
    """The drift of the row on a robot whose camera moves at zero input (the kinematic
    bicycle at speed): ``∇h·u + drift`` against a central difference of ``h`` along
    ``robot.step`` (the step's mask, support and reference held), in the absolute mode
    with a non-zero threshold and in the goal mode inside the fade."""
    world = ground.small_world()
    robot = Bicycle(**ground.CAM)
    kw = {"info_threshold_mode": mode}
    if mode == "absolute":
        kw["info_threshold"] = 3.0
    else:
        kw["goal_radius"] = 0.3
    for x in ground._bicycle_states():
        b = ground._barrier(robot, **kw)
        goal = None
        if mode == "goal":
            goal = robot.camera_pose(x + np.array([0.1 * np.cos(x[2]), 0.1 * np.sin(x[2]), 0, 0]))
        v = b.compute(StepContext.at(robot, x, np.zeros(2), world, goal=goal))
        if mode == "absolute":
            assert v.h[0] == pytest.approx(v.info.eig - 3.0, rel=1e-12)
        drift = float(v.drift[0])
        scale = abs(drift) + float(np.linalg.norm(v.grad))
        assert abs(drift) > 1e-2 * scale
        for u in ground.BICYCLE_U:
            fd = ground._h_along(b, robot, x, u, goal)
            assert float(v.grad[0] @ u) + drift == pytest.approx(fd, rel=1e-5, abs=1e-6 * scale)


def test_goal_row_gradient_inside_the_fade(robot, world):
    """Within ``goal_radius`` κ falls with the distance to the goal: the gradient is the
    EIG's less ``∂κ/∂u · I_ref``, over the scale."""
    home = robot.configuration("home")
    q = home + np.array([0.0, 0.05, 0.0, 0.05, 0.0, 0.0, 0.0])
    robot.update(q)
    goal = robot.camera_pose().copy()
    goal[:3, 3] += np.array([0.0, 0.0, 0.06])
    bar, v = _at(robot, q, world, goal, info_threshold_mode="goal", goal_radius=0.1)
    robot.update(q)
    T = robot.camera_pose()
    kappa, dkappa, _ = bar._goal_fade(robot, T, goal)
    assert 0 < kappa < bar.config.info_ratio and np.any(dkappa)
    ref, eig = v.info.eig_ref, v.info.eig
    scale = max(ref, eig, bar.config.ref_floor)
    assert v.h[0] == pytest.approx((eig - kappa * ref) / scale, rel=1e-12)
    _, g_xi = bar._eig_on(bar.support(T), T, with_grad=True)
    want = (g_xi @ robot.camera_jacobian(reference="local") - dkappa * ref) / scale
    np.testing.assert_allclose(v.grad[0], want, rtol=1e-10, atol=1e-14)


def test_the_row_is_the_weighted_share_of_its_parts_gradient_and_drift_too():
    """``h_p = (1 − w) h_eig + w h_occ`` for the value, the gradient and the drift (the
    bicycle: its camera moves at zero input); the parts are the rows with w = 0 and 1."""
    from kinova_splat.splat.mapping.occupancy import OccupancyGrid as Grid

    robot = Bicycle(**ground.CAM)
    gw = ground.small_world()
    grid = Grid(lower=(-0.5, -1.0, 0.0), upper=(2.0, 1.0, 0.8), voxel=0.05)
    grid.mark_free_box((0.0, 0.0, 0.3), (0.3, 0.3, 0.3))
    w = MapView(gw.gmap, gw.fisher_prior, occupancy=grid)
    x = ground._bicycle_states()[0]
    parts, rows = {}, {}
    for share in (0.0, 0.5, 1.0):
        b = ground._barrier(robot, info_threshold_mode="run", occupancy_weight=share)
        rows[share] = b
        parts[share] = b.compute(StepContext.at(robot, x, np.array([0.3, 0.2]), w))
    p0, ph, p1 = parts[0.0], parts[0.5], parts[1.0]
    assert ph.info.occ_voxels > 0 and np.isfinite(ph.info.h_occ)
    assert ph.h[0] == pytest.approx(0.5 * p0.h[0] + 0.5 * ph.info.h_occ, rel=1e-9)
    # the occupancy part's gradient and drift, from the occupancy gain itself (run mode:
    # no fade), over its bounded scale
    robot.update(x)
    T = robot.camera_pose()
    occ = rows[0.5].occupancy_info(T, grid, with_grad=True)
    scale = max(ph.info.occ_ref, ph.info.occ_info, rows[0.5].config.occupancy_floor)
    g_occ = occ.grad @ robot.camera_jacobian(reference="local") / scale
    d_occ = float(occ.grad @ robot.camera_drift(reference="local")) / scale
    assert d_occ != 0.0 and np.any(g_occ)
    np.testing.assert_allclose(ph.grad[0], 0.5 * p0.grad[0] + 0.5 * g_occ, rtol=1e-9, atol=1e-14)
    assert ph.drift[0] == pytest.approx(0.5 * p0.drift[0] + 0.5 * d_occ, rel=1e-9)
    assert p1.drift[0] == pytest.approx(d_occ, rel=1e-9)
    assert ph.info.occ_voxels == p1.info.occ_voxels and ph.info.occ_visible == p1.info.occ_visible
