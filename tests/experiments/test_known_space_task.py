"""The task pose and the installation volume (docs/protocol.md, "Why no shelf run reaches the
task pose" and "The installation volume"): the task posture swings the upper arm into the
column above the robot's mount, which no wrist frame can prove free (free evidence needs a
depth return behind a voxel, and nothing but open space lies behind that column).  The
robot's volume at its upright configuration (Kinova's zero, ``vertical``), inflated by the
start clearance, is known free where the scene keeps it clear: that robot-relative rule,
the same for every scene, opens exactly that column; without it the same protocol stops
short, limited by the unknown-space row."""

import numpy as np
import pytest

from kinova_splat.experiments.shelf import (
    KNOWN_SPACE_VOXEL,
    ShelfRun,
    mark_installation_volume,
    mark_start_volume,
    quick_config,
)
from kinova_splat.experiments.start_views import make_grid
from kinova_splat.sim.shelf_env import DEFAULT_SCENE, ShelfEnv

SCENES = DEFAULT_SCENE.parent / "test"


def _run(scene, **overrides):
    cfg = quick_config(scene)
    cfg.heldout_views = 2
    for k, v in overrides.items():
        setattr(cfg, k, v)
    run = ShelfRun("random", "safety_only", 0, cfg)
    return run, run.run()


@pytest.mark.slow
def test_the_installation_volume_opens_the_task_pose():
    run, row = _run(DEFAULT_SCENE)
    assert row["installation_marked"] == "vertical"
    assert row["task_reached"], row["task_end_error"]
    assert row["contacts"] == 0
    assert any(b.label == "unknown_space" for b in run.ctrl.hard)
    for b in run.ctrl.hard:  # every hard row of the controller, unknown space included
        h = np.array([s[f"h_{b.label}"] for s in run.steps], dtype=float)
        assert np.nanmin(h) >= -1e-6, b.label


@pytest.mark.slow
def test_without_it_the_same_protocol_stops_short_limited_by_unknown_space():
    """The control of the test above (the diagnosis of docs/protocol.md): with no
    installation state the task motion ends short, held by the unknown-space row."""
    _, row = _run(DEFAULT_SCENE, installation_states=())
    assert row["installation_marked"] == ""
    assert not row["task_reached"]
    assert row["task_end_error"] > 0.05
    assert row["task_limited_by"] == "unknown_space"
    assert row["contacts"] == 0


def test_installation_volume_is_the_inflated_spheres_at_the_named_posture():
    """The rule marks exactly what the start-volume rule marks at that posture (a fresh
    grid each way), and the upright volume reaches high above the mount."""
    env = ShelfEnv(DEFAULT_SCENE)
    a = make_grid(env, voxel=KNOWN_SPACE_VOXEL)
    assert mark_installation_volume(env, a, ("vertical",), 0.06) == ["vertical"]
    env.reset(env.robot.configuration("vertical"))
    b = make_grid(env, voxel=KNOWN_SPACE_VOXEL)
    mark_start_volume(env, b, 0.06, boxes=False)
    free_a = a.state_counts()["free"]
    assert free_a > 0
    assert free_a == b.state_counts()["free"]
    # the upright arm's volume reaches high above the mount: the column the task needs
    env.robot.update(env.robot.configuration("vertical"))
    top = env.robot.sphere_centers()[:, 2].max()
    assert top - env.robot.T_world_base[2, 3] > 0.9


def test_a_posture_the_scene_does_not_keep_clear_is_not_marked(caplog):
    """test/overhang: a slab over the mount, which the upright arm would pierce (true
    clearance < 0): that posture is skipped with a warning and no cell changes."""
    env = ShelfEnv(SCENES / "overhang.xml")
    grid = make_grid(env, voxel=KNOWN_SPACE_VOXEL)
    before = grid.state_counts()["free"]
    with caplog.at_level("WARNING"):
        assert mark_installation_volume(env, grid, ("vertical",), 0.06) == []
    assert "vertical" in caplog.text and "not marked" in caplog.text
    assert grid.state_counts()["free"] == before
    # a posture that scene keeps clear is still marked
    assert mark_installation_volume(env, grid, ("retract", "vertical"), 0.06) == ["retract"]
    assert grid.state_counts()["free"] > before


def test_installation_path_marks_the_swept_volume_to_home_or_nothing(caplog):
    """``installation_path``: on the shelf the joint-linear path vertical → home is marked
    (every sampled posture's inflated spheres, so the midpoint's spheres are free, and
    more than the two end postures); on test/wall_bracket a posture of that path has less
    than start_clearance (0.054 m < 0.06 m): only the posture is marked, with a warning."""
    env = ShelfEnv(DEFAULT_SCENE)
    robot = env.robot
    home, up = robot.configuration("home"), robot.configuration("vertical")
    g = make_grid(env, voxel=KNOWN_SPACE_VOXEL)
    assert mark_installation_volume(env, g, ("vertical",), 0.06, path_to=home) == [
        "vertical",
        "vertical->path",
    ]
    ends = make_grid(env, voxel=KNOWN_SPACE_VOXEL)
    mark_installation_volume(env, ends, ("vertical",), 0.06)
    env.reset(home)
    mark_start_volume(env, ends, 0.06, boxes=False)
    assert g.state_counts()["free"] > ends.state_counts()["free"]
    mid = robot.sphere_centers(0.5 * (up + home)).copy()
    idx, inside = g.index_of(mid)
    assert inside.all()
    assert np.all(g.state()[tuple(idx.T)] == 1)  # FREE
    env = ShelfEnv(SCENES / "wall_bracket.xml")
    w = make_grid(env, voxel=KNOWN_SPACE_VOXEL)
    with caplog.at_level("WARNING"):
        marked = mark_installation_volume(
            env, w, ("vertical",), 0.06, path_to=env.robot.configuration("home")
        )
    assert marked == ["vertical"]
    assert "installation path" in caplog.text
