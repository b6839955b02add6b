"""``kinova-splat viz``: a static page of the scene, and of a saved run."""

from __future__ import annotations

import numpy as np

from kinova_splat.cli import main
from kinova_splat.runlog import RunLog


def test_viz_writes_a_static_page(tmp_path, capsys):
    out = tmp_path / "scene.html"
    assert main(["viz", "--config", "home", "--html", str(out), "--density", "200"]) == 0
    assert str(out) in capsys.readouterr().out
    html = out.read_text()
    assert "MeshCat.Viewer" in html and len(html) > 500_000


def test_viz_playback(tmp_path, robot, meshcat_commands):
    s = np.linspace(0, 1, 6)[:, None]
    q = (1 - s) * robot.configuration("home") + s * robot.configuration("retract")
    log = RunLog(t=s[:, 0], q=q, joint_names=robot.joint_names).save(tmp_path / "run.json")
    out = tmp_path / "run.html"
    argv = ["viz", "--playback", str(log), "--html", str(out), "--density", "0"]
    assert main(argv) == 0
    cmds = meshcat_commands(out.read_text())
    assert [c["type"] for c in cmds].count("set_animation") == 1
    assert any(c["path"].endswith("/paths/executed") for c in cmds)


def test_viz_reports_a_bad_log(tmp_path, capsys):
    bad = tmp_path / "run.json"
    bad.write_text("[]")
    assert main(["viz", "--playback", str(bad), "--html", str(tmp_path / "x.html")]) == 2
    assert "format" in capsys.readouterr().err
