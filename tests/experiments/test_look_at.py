"""Look-at views of the space that holds the arm (issue 27, "goals that grow known space"):
where the known space holds it, views that see that space, and the protocol's retry."""

import numpy as np
import pytest

from kinova_splat.experiments.shelf import (
    ShelfRun,
    blocking_space,
    look_at_views,
    quick_config,
)
from kinova_splat.splat.info.occupancy_gain import swept_voxels


@pytest.fixture(scope="module")
def run():
    r = ShelfRun("random", "safety_only", 0, quick_config())
    r.env.reset("home")
    return r


def _known_except_pocket(run, centre, half=0.1):
    """Everything known free except a cube of unknown voxels around ``centre``."""
    g = run.grid
    g.log_odds[:] = -g.clamp
    g.touched[:] = True
    lo = np.floor((centre - half - g.lower) / g.voxel).astype(int)
    hi = np.floor((centre + half - g.lower) / g.voxel).astype(int)
    sl = tuple(slice(max(a, 0), b + 1) for a, b in zip(lo, hi))
    g.touched[sl] = False
    g.log_odds[sl] = 0.0
    g.revision += 1
    run.ctrl.update_map(run.mapper.gmap, run.mapper.fisher_prior)


def test_blocking_space_is_the_nearest_unknown_to_the_nearest_spheres(run):
    robot = run.robot
    q = run.env.q_ref.copy()
    robot.update(q)
    P = robot.sphere_centers()[np.asarray(robot.spheres.moving, bool)]
    centre = P[-1] + np.array([0.0, 0.25, 0.0])  # beside the wrist
    _known_except_pocket(run, centre)
    pts = blocking_space(run.ctrl, robot, q, n_spheres=3)
    assert pts.shape == (3, 3)
    # every point is a boundary cell of the pocket (within a voxel of its faces)
    assert np.all(np.abs(pts - centre).max(axis=1) <= 0.1 + run.grid.voxel)


def test_look_at_views_see_the_pocket_moving_only_the_wrist(run):
    robot, cfg = run.robot, run.cfg
    q = run.env.q_ref.copy()
    robot.update(q)
    T = robot.camera_pose(q)
    # a pocket 0.5 m from the camera, 60° off its optical axis: out of view, in reach of a
    # wrist turn
    side = np.cross(T[:3, 2], [0.0, 0.0, 1.0])
    side /= np.linalg.norm(side)
    centre = T[:3, 3] + 0.5 * (0.5 * T[:3, 2] + np.sqrt(0.75) * side)
    _known_except_pocket(run, centre, half=0.08)
    pts = centre[None]
    views = look_at_views(run.env, run.ctrl, np.random.default_rng(0), cfg, q, pts, None)
    assert views, "no wrist configuration sees the pocket"
    scores = [s for s, _, _ in views]
    assert scores == sorted(scores, reverse=True) and scores[-1] > np.log(2)
    mask = swept_voxels(run.grid, pts, np.array([cfg.look_radius]), 0.0)
    assert scores[0] <= mask.total
    for _, qv, Tv in views:
        np.testing.assert_array_equal(qv[: robot.nq - cfg.look_joints], q[: robot.nq - 3])
        np.testing.assert_allclose(Tv, robot.camera_pose(qv), atol=1e-12)
    # the best view looks toward the pocket
    _, _, Tb = views[0]
    d = centre - Tb[:3, 3]
    assert Tb[:3, 2] @ d / np.linalg.norm(d) > np.cos(np.radians(30))
    # without unknown space there is nothing to look at
    run.grid.touched[:] = True
    run.grid.log_odds[:] = -run.grid.clamp
    run.grid.revision += 1
    assert look_at_views(run.env, run.ctrl, np.random.default_rng(0), cfg, q, pts, None) == []
