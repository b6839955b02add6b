"""The self-filter (:func:`~kinova_splat.experiments.shelf.mark_body_free`): the voxels
the robot's spheres occupy become known free at every step, never an obstacle's."""

import numpy as np

from kinova_splat.experiments.shelf import mark_body_free, workspace_box
from kinova_splat.metrics import path_extent, reversal_share
from kinova_splat.splat.mapping.occupancy import OccupancyGrid


def _inside_points(rng, centers, radii, shrink, n=40):
    """Uniform points in each sphere shrunk by ``shrink`` (skipped where nothing is left)."""
    out = []
    for c, r in zip(centers, radii - shrink):
        if r <= 0:
            continue
        d = rng.normal(size=(n, 3))
        d /= np.linalg.norm(d, axis=1, keepdims=True)
        out.append(c + d * (r * rng.uniform(size=(n, 1)) ** (1 / 3)))
    return np.concatenate(out)


def test_swept_volume_is_free_after_a_motion(env):
    """Along a joint-space path, every point deeper than one voxel diagonal inside a
    sphere at any step lies in a FREE voxel (such a voxel's cube is inside the sphere);
    a step in contact marks nothing; re-marking space already free leaves the grid's
    revision alone (the rows do not rebuild their indices for it)."""
    robot = env.robot
    grid = OccupancyGrid(*workspace_box(env), voxel=0.02)
    q0 = robot.configuration("home")
    q1 = q0 + np.array([0.4, -0.2, 0.3, 0.3, -0.2, 0.2, 0.1])
    rng = np.random.default_rng(0)
    pts = []
    for s in np.linspace(0.0, 1.0, 15):
        q = (1 - s) * q0 + s * q1
        assert mark_body_free(robot, grid, q, in_contact=False) > 0
        pts.append(
            _inside_points(rng, robot.sphere_centers(), robot.spheres.radius, np.sqrt(3) * 0.02)
        )
    pts = np.concatenate(pts)
    assert len(pts) > 1000
    assert grid.free_at(pts).all()
    rev = grid.revision
    assert mark_body_free(robot, grid, q1, in_contact=False) > 0
    assert grid.revision == rev
    before = grid.state().copy()
    assert mark_body_free(robot, grid, q0 - 0.5, in_contact=True) == -1
    np.testing.assert_array_equal(grid.state(), before)


def test_self_filter_never_frees_scene_geometry(env):
    """At contact-free configurations of the shelf scene (many close to the shelf), no
    voxel holding a point of the scene's surfaces (the ground-truth map's means) becomes
    free; the check is not vacuous: the same spheres inflated by 5 cm would free some."""
    from kinova_splat.sim.ground_truth import sample_scene_gaussians

    robot = env.robot
    surf = sample_scene_gaussians(env.model, env.scene_geoms, density=4000).means
    rng = np.random.default_rng(1)
    tested = 0
    grid = OccupancyGrid(*workspace_box(env), voxel=0.02)
    fat = OccupancyGrid(*workspace_box(env), voxel=0.02)
    for _ in range(300):
        q = robot.random_configuration(rng)
        env.reset(q)
        if env.contacts():
            continue
        robot.update(env.q_ref)
        P = robot.sphere_centers()
        near = np.linalg.norm(P[:, None] - surf[None], axis=2).min() < 0.15
        if not near:
            continue
        tested += 1
        mark_body_free(robot, grid, env.q_ref, in_contact=False)
        fat.mark_free_spheres(P, robot.spheres.radius + 0.05)
    env.reset(robot.configuration("home"))
    assert tested >= 20
    assert not grid.free_at(surf).any()
    vacuous = int(fat.free_at(surf).sum())
    assert vacuous > 0


def test_reversal_share_and_extent():
    rng = np.random.default_rng(0)
    line = np.cumsum(np.tile([[0.001, 0.0, 0.0]], (50, 1)), axis=0)
    assert reversal_share(line) == 0.0
    zig = line.copy()
    zig[1::2, 1] += 0.01  # every step turns by more than 90°
    assert reversal_share(zig) > 0.9
    # turning around between two goals (two segments) is not chatter
    back = np.concatenate([line, line[-2::-1]])
    seg = np.r_[np.zeros(50), np.ones(49)]
    assert 0.0 < reversal_share(back) < 0.05
    assert reversal_share(back, seg) == 0.0
    still = np.zeros((20, 3)) + rng.normal(size=(20, 3)) * 1e-6
    assert np.isnan(reversal_share(still))
    np.testing.assert_allclose(path_extent(zig), [0.049, 0.01, 0.0], atol=1e-12)


def test_episode_specs_carry_the_unknown_space_mode(robot):
    """The episodes harness builds the rows it is given, the unknown-space row in the
    requested mode (the suites of docs/barriers.md are rerun per mode)."""
    from kinova_splat.cbf.registry import SceneInfo, build_barriers
    from kinova_splat.experiments.episodes import specs_of

    specs = specs_of("joint_limits,unknown_space", "nearest")
    assert [s.name for s in specs] == ["joint_limits", "unknown_space"]
    bars = build_barriers(specs, robot, SceneInfo())
    assert bars[1].mode == "nearest" and bars[1].n_rows() > 1
    # the controllers' default row: each sphere's three nearest cubes
    (default,) = build_barriers(specs_of("unknown_space"), robot, SceneInfo())
    assert default.mode == "nearest" and default.nearest_k == 3
    (composite,) = build_barriers(specs_of("unknown_space", "composite"), robot, SceneInfo())
    assert composite.mode == "composite"
