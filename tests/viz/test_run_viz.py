"""``kinova-splat run --viz``: one real (tiny) run watched live, its map PLY and scene.html."""

from __future__ import annotations

import json

import numpy as np
import pytest

from kinova_splat.cli import main
from kinova_splat.experiments import shelf
from kinova_splat.experiments.report import load_results
from kinova_splat.runlog import RunLog
from kinova_splat.splat.ply import read_ply
from kinova_splat.viz import live

ROOT = "/meshcat/kinova_splat"
_QUICK = shelf.quick_config


def tiny_config(scene=shelf.DEFAULT_SCENE):
    cfg = _QUICK(scene)
    cfg.views_per_iteration = 1
    cfg.n_candidates = 4
    cfg.max_steps_per_view = 40
    cfg.max_steps_task = 40
    cfg.heldout_views = 2
    return cfg


@pytest.mark.slow
def test_run_command_with_live_viewer_writes_map_and_scene_page(
    tmp_path, monkeypatch, capsys, meshcat_commands
):
    monkeypatch.setattr(shelf, "quick_config", tiny_config)
    seen = []

    class Spy(live.LiveRunViewer):  # the live viewer run_compare starts, with a record
        def notify(self, run, event, **data):
            seen.append(event)
            super().notify(run, event, **data)

        def close(self):
            self.final = meshcat_commands(self.viewer.static_html())
            Spy.last = self
            super().close()

    monkeypatch.setattr(live, "LiveRunViewer", Spy)
    args = ["run", "--selector", "random", "--controller", "splat_cbf", "--seed", "0"]
    rc = main([*args, "--quick", "--viz", "--out", str(tmp_path), "--name", "one"])
    assert rc == 0
    printed = capsys.readouterr().out
    assert "meshcat (live): http://127.0.0.1:" in printed
    assert json.loads(printed.strip().splitlines()[-1])["run_id"] == "random_splat_cbf_0"

    out = tmp_path / "one"
    rows = load_results(out / "results.jsonl")
    assert [r["run_id"] for r in rows] == ["random_splat_cbf_0"]
    for sub in ("steps/random_splat_cbf_0.csv", "evals/random_splat_cbf_0.csv", "report.md"):
        assert (out / sub).exists(), sub

    # the live viewer saw the run's events and drew them
    assert seen.count("step") == rows[0]["steps"] and seen.count("map") == rows[0]["frames"]
    assert seen.count("views") == 1 and seen[-1] == "end"
    spy = Spy.last
    assert spy.draws["arm"] >= rows[0]["steps"] // 3 and spy.draws["map"] == rows[0]["frames"]
    objects = {c["path"] for c in spy.final if c["type"] == "set_object"}
    assert {f"{ROOT}/map", f"{ROOT}/paths/executed", f"{ROOT}/views/selected/0"} <= objects

    # the final map, as PLY
    gmap = read_ply(out / "maps" / "random_splat_cbf_0.ply")
    assert len(gmap) == rows[0]["gaussians"]

    # scene.html: scene, arm at the last q, map, path, views; linked from the report
    assert "(scene.html)" in (out / "report.md").read_text()
    cmds = meshcat_commands((out / "scene.html").read_text())
    objects = {c["path"]: c for c in cmds if c["type"] == "set_object"}
    assert any(p.startswith(f"{ROOT}/scene/") for p in objects)
    assert f"{ROOT}/robot/bracelet_link/bracelet_link_c0/shape" in objects
    pts = objects[f"{ROOT}/map"]["object"]["geometries"][0]["data"]["attributes"]["position"]
    assert len(pts["array"].data) == min(len(gmap), 50_000) * 3 * 4
    assert f"{ROOT}/paths/executed" in objects and f"{ROOT}/views/selected/0" in objects
    log = RunLog.load(out / "runlogs" / "random_splat_cbf_0.npz")
    tr = {c["path"]: c["matrix"] for c in cmds if c["type"] == "set_transform"}
    robot = spy.viewer.robot
    robot.update_geometry(log.q[-1])
    M = np.array(tr[f"{ROOT}/robot/bracelet_link/bracelet_link_c0"]).reshape(4, 4)
    np.testing.assert_allclose(
        M.T, robot.geometry_pose(robot.link_geoms["bracelet_link"][0]), atol=1e-6
    )


def test_run_command_arguments():
    from kinova_splat.cli import build_parser

    a = build_parser().parse_args(["run"])
    assert (a.selector, a.controller, a.seed, a.out, a.name) == (
        "fisherrf",
        "splat_cbf",
        0,
        "runs",
        "single",
    )
    assert not a.viz and not a.quick and not hasattr(a, "seeds")
    with pytest.raises(SystemExit):
        build_parser().parse_args(["run", "--controller", "nominal"])
