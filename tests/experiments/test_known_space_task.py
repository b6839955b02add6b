"""The task pose and declared known space (docs/protocol.md, "Why no shelf run reaches the task
pose"): the task motion stops short because its posture swings the upper arm into the
column above the robot's mount, which no wrist frame can observe.  A scene that declares
that column known free (a ``known_free`` box site, docs/scenes.md) opens exactly that:
the same protocol then reaches the task pose, with no contact and every hard row kept."""

import numpy as np
import pytest

from kinova_splat.experiments.shelf import ShelfRun, quick_config
from kinova_splat.sim.shelf_env import DEFAULT_SCENE

COLUMN = '<site name="known_free_column" type="box" pos="0.1 0 0.7" size="0.35 0.35 0.45"/>'


@pytest.fixture(scope="module")
def scene_with_column(tmp_path_factory):
    text = DEFAULT_SCENE.read_text()
    anchor = '<site name="robot_mount"'
    assert text.count(anchor) == 1
    path = tmp_path_factory.mktemp("scene") / "shelf_known_column.xml"
    path.write_text(text.replace(anchor, COLUMN + "\n    " + anchor))
    return path


def _run(scene):
    cfg = quick_config(scene)
    cfg.heldout_views = 2
    run = ShelfRun("random", "safety_only", 0, cfg)
    return run, run.run()


@pytest.mark.slow
def test_a_declared_known_free_column_opens_the_task_pose(scene_with_column):
    run, row = _run(scene_with_column)
    assert row["task_reached"], row["task_end_error"]
    assert row["contacts"] == 0
    assert any(b.label == "unknown_space" for b in run.ctrl.hard)
    for b in run.ctrl.hard:  # every hard row of the controller, unknown space included
        h = np.array([s[f"h_{b.label}"] for s in run.steps], dtype=float)
        assert np.nanmin(h) >= -1e-6, b.label


@pytest.mark.slow
def test_without_it_the_same_protocol_stops_short_limited_by_unknown_space():
    """The control of the test above (the diagnosis of docs/protocol.md): on the shelf as
    shipped the task motion ends short, limited by the unknown-space row.  Should the
    shipped protocol ever reach the task pose, this diagnosis and its docs are stale."""
    _, row = _run(DEFAULT_SCENE)
    assert not row["task_reached"]
    assert row["task_end_error"] > 0.05
    assert row["task_limited_by"] == "unknown_space"
    assert row["contacts"] == 0
