"""The ``"goal_held"`` threshold mode of the perception row (issue 27, "no chatter"): the
goal view's EIG taken at the first step after a map update or a motion's start and held
until the next, where the ``"goal"`` mode takes it over each step's own mask."""

import numpy as np
import pytest

from kinova_splat.cbf.barriers.perception import PerceptionBarrier, PerceptionConfig
from kinova_splat.cbf.interface import MapView, StepContext
from tests.cbf.test_perception import U_TOWARD, prior_of, spread_prior


@pytest.fixture
def world(shelf_map):
    return MapView(shelf_map, prior_of(*spread_prior(len(shelf_map))))


@pytest.fixture
def barrier_factory(robot):
    return lambda **kw: PerceptionBarrier(robot, PerceptionConfig(**kw))


def _steps(robot, bar, world, goal, motion=0, n=4):
    """``n`` steps along a joint path toward ``home`` (the mask follows the camera)."""
    home = robot.configuration("home")
    out = []
    for k in range(n):
        q = home + (1.0 - k / n) * np.array([0.4, 0.0, 0.2, 0.0, 0.0, 0.0, 0.3])
        out.append(bar.compute(StepContext.at(robot, q, U_TOWARD, world, goal=goal, motion=motion)))
    return out


def test_held_reference_is_the_goal_views_eig_at_the_first_step_and_stays(
    robot, barrier_factory, world
):
    goal = robot.camera_pose(robot.configuration("home"))
    held = barrier_factory(info_threshold_mode="goal_held")
    every = barrier_factory(info_threshold_mode="goal")
    vh, ve = _steps(robot, held, world, goal), _steps(robot, every, world, goal)
    # the first step: both take the goal view's EIG over that step's mask
    assert vh[0].info.eig_ref == pytest.approx(ve[0].info.eig_ref, rel=1e-12)
    # the goal mode's reference follows the mask; the held one does not move
    refs_every = [v.info.eig_ref for v in ve]
    assert max(refs_every) - min(refs_every) > 1e-6 * max(refs_every)
    assert all(v.info.eig_ref == vh[0].info.eig_ref for v in vh)
    # the same row formula with the held reference (κ fades as in the goal mode)
    for v, w in zip(vh, ve):
        ref, scale = v.info.eig_ref, max(v.info.eig_ref, v.info.eig, held.config.ref_floor)
        kappa_eff = (v.info.eig - v.h[0] * scale) / ref
        kappa_goal = (
            w.info.eig - w.h[0] * max(w.info.eig_ref, w.info.eig, every.config.ref_floor)
        ) / w.info.eig_ref
        assert kappa_eff == pytest.approx(kappa_goal, rel=1e-9, abs=1e-12)


def test_held_reference_is_taken_again_at_a_new_motion_and_a_new_map(robot, barrier_factory, world):
    goal = robot.camera_pose(robot.configuration("home"))
    held = barrier_factory(info_threshold_mode="goal_held")
    first = _steps(robot, held, world, goal, motion=0)[-1].info.eig_ref
    # a new motion starting at home (the last one started elsewhere): taken again there
    home = robot.configuration("home")
    again = held.compute(StepContext.at(robot, home, U_TOWARD, world, goal=goal, motion=1))
    fresh = barrier_factory(info_threshold_mode="goal")
    want = fresh.compute(StepContext.at(robot, home, U_TOWARD, world, goal=goal, motion=1))
    assert again.info.eig_ref == pytest.approx(want.info.eig_ref, rel=1e-12)
    assert first != pytest.approx(want.info.eig_ref, rel=1e-6)  # retaken, not kept
    # a map update (a new version of the world) forgets it as well
    held.reference = 123.0
    world.update(world.gmap, world.fisher_prior)
    v = _steps(robot, held, world, goal, motion=1, n=1)[0]
    assert v.info.eig_ref != 123.0


def test_at_the_goal_the_held_row_is_satisfied(robot, barrier_factory, world):
    """Within ``goal_radius`` the ask fades to 0 as in the goal mode, whatever the held
    reference: at the goal ``h_p = EIG / scale ≥ 0``."""
    home = robot.configuration("home")
    goal = robot.camera_pose(home)
    held = barrier_factory(info_threshold_mode="goal_held")
    _steps(robot, held, world, goal)  # holds a reference taken away from the goal
    v = held.compute(StepContext.at(robot, home, U_TOWARD, world, goal=goal, motion=0))
    assert v.h[0] >= 0.0 and v.info.eig > 0
