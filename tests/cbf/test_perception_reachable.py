"""The ``"reachable"`` threshold mode of the perception row (issue 27, item 2): ``I_ref`` is
the best EIG, over the step's mask, of the current view and the views the camera reaches by
turning within the horizon, so the threshold ``κ I_ref`` is attainable by construction."""

import numpy as np
import pytest

from kinova_splat.cbf.barriers.perception import PerceptionBarrier, PerceptionConfig
from kinova_splat.cbf.interface import MapView, StepContext
from tests.cbf.test_perception import U_TOWARD, prior_of, spread_prior

OFFSETS = [
    np.array([0.4, 0.0, 0.2, 0.0, 0.0, 0.0, 0.3]),
    np.array([-0.3, 0.2, 0.0, -0.4, 0.1, 0.3, 0.0]),
    np.array([0.0, -0.2, 0.3, 0.2, -0.3, 0.0, -0.5]),
]


@pytest.fixture(scope="module")
def world(shelf_map):
    return MapView(shelf_map, prior_of(*spread_prior(len(shelf_map))))


def _bar(robot, **kw):
    return PerceptionBarrier(robot, PerceptionConfig(info_threshold_mode="reachable", **kw))


def _angle(Ta, Tb):
    return float(np.arccos(np.clip(Ta[:3, 2] @ Tb[:3, 2], -1.0, 1.0)))


@pytest.mark.parametrize("k", range(len(OFFSETS)))
def test_the_reference_is_the_best_of_the_views_within_reach(robot, world, k):
    """``I_ref`` is the current view's EIG or one of the four turned views' (each turned
    by its axis's reachable angle), never less than the current view's, and ``h_p`` lies
    in ``[−κ, 1 − κ]``."""
    bar = _bar(robot)
    q = robot.configuration("home") + OFFSETS[k]
    v = bar.compute(StepContext.at(robot, q, U_TOWARD, world))
    T = robot.camera_pose(q)
    angles = bar.turn_angles(robot)
    assert np.all(angles > 0) and np.all(angles <= np.pi / 4)
    views = bar.reachable_views(T, angles)
    assert len(views) == 4
    for j, V in enumerate(views):  # turned about x (first two) and y, by its angle
        assert _angle(T, V) == pytest.approx(angles[j // 2], abs=1e-9)
        np.testing.assert_allclose(V[:3, 3], T[:3, 3], atol=1e-12)  # turned, not moved
    eigs = [v.info.eig] + [bar.eig(V)[0] for V in views]  # the step's mask is held
    assert v.info.eig_ref == pytest.approx(max(eigs), rel=1e-12)
    assert v.info.eig_ref >= v.info.eig
    kappa = bar.config.info_ratio
    assert -kappa - 1e-12 <= v.h[0] <= 1.0 - kappa + 1e-12
    assert bar.threshold() == pytest.approx(kappa * v.info.eig_ref)


def test_the_gradient_is_the_eigs_over_the_held_reference(robot, world):
    """Away from the goal ``h_p = EIG / I_ref − κ`` (``I_ref ≥ EIG`` is the divisor), with
    ``I_ref``, the mask and the view's support held during the step: the analytic gradient
    is the row's own central difference over the joints (``gradient="fd"``, the same
    reference)."""
    # float64 and a tiny step stay on one smooth piece of the rasteriser, at generic states
    kw = dict(precision="float64", fd_eps=1e-8)
    rng = np.random.default_rng(3)
    checked = 0
    for _ in range(3):
        q = robot.configuration("home") + rng.uniform(-0.1, 0.1, robot.nu)
        v = _bar(robot, **kw).compute(StepContext.at(robot, q, U_TOWARD, world))
        w = _bar(robot, gradient="fd", **kw).compute(StepContext.at(robot, q, U_TOWARD, world))
        ref = v.info.eig_ref
        assert w.info.eig_ref == pytest.approx(ref, rel=1e-12)
        if ref <= PerceptionConfig().ref_floor:
            continue
        assert v.h[0] == pytest.approx(v.info.eig / ref - PerceptionConfig().info_ratio, rel=1e-12)
        err = np.linalg.norm(v.grad - w.grad) / np.linalg.norm(w.grad)
        assert err < 1e-3, (err, v.grad, w.grad)
        checked += 1
    assert checked >= 2


def test_the_threshold_is_met_at_the_best_view_and_fades_at_the_goal(robot, world):
    """At the best of the views within reach the step's threshold is met (``EIG ≥ κ
    I_ref``), whatever the map; at the goal the ask fades to 0 as in the goal mode."""
    bar = _bar(robot)
    q = robot.configuration("home") + OFFSETS[1]
    v = bar.compute(StepContext.at(robot, q, U_TOWARD, world))
    T = robot.camera_pose(q)
    best = max([T, *bar.reachable_views(T, bar.turn_angles(robot))], key=lambda V: bar.eig(V)[0])
    assert bar.eig(best)[0] - bar.config.info_ratio * v.info.eig_ref >= 0.0
    at_goal = bar.compute(StepContext.at(robot, q, U_TOWARD, world, goal=T))
    assert at_goal.h[0] == pytest.approx(at_goal.info.eig / at_goal.info.eig_ref, rel=1e-12)
    assert at_goal.h[0] >= 0.0


def test_following_the_row_meets_its_threshold(robot, world):
    """Closed loop on the kinematic arm: from states whose view holds less than κ of the
    best view within reach (``h_p < 0``), steps along the row's gradient over the input
    box at the reference's speed share (the LP optimum of ``∇h_pᵀ u``) reach ``h_p ≥ 0``
    within the horizon, the reference recomputed at every step."""
    c = PerceptionConfig(info_threshold_mode="reachable")
    lo, hi = robot.control_bounds()
    umax = np.maximum(np.abs(np.asarray(lo, float)), np.asarray(hi, float)) * c.occupancy_speed
    rng = np.random.default_rng(3)
    tried = 0
    for _ in range(40):
        q = robot.configuration("home") + rng.uniform(-0.6, 0.6, robot.nu)
        bar = _bar(robot)
        v = bar.compute(StepContext.at(robot, q, U_TOWARD, world))
        if v.h[0] >= 0 or v.info.eig_ref <= bar.config.ref_floor:
            continue
        tried += 1
        hs = [v.h[0]]
        for _ in range(c.horizon):
            q = q + np.sign(v.grad[0]) * umax * c.dt
            v = bar.compute(StepContext.at(robot, q, np.zeros(robot.nu), world))
            hs.append(v.h[0])
            if v.h[0] >= 0:
                break
        robot.update(q)
        assert max(hs) >= 0.0, hs
        if tried == 3:
            break
    assert tried == 3  # the property was exercised
