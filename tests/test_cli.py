import json

import numpy as np
from PIL import Image

from kinova_splat.cli import main
from kinova_splat.splat.ply import read_ply


def test_info_prints_robot_and_scene(capsys):
    assert main(["info"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["robot"]["joints"][0] == "joint_1" and info["robot"]["barrier_spheres"] > 0
    assert "board_0" in info["scene"]["scene_geoms"]


def test_render_writes_rgb_and_colour_mapped_depth(tmp_path):
    assert (
        main(
            [
                "render",
                "--config",
                "home",
                "--out",
                str(tmp_path),
                "--width",
                "80",
                "--height",
                "60",
            ]
        )
        == 0
    )
    rgb = np.asarray(Image.open(tmp_path / "wrist_rgb.png"))
    depth = np.asarray(Image.open(tmp_path / "wrist_depth.png"))
    assert rgb.shape == (60, 80, 3) and depth.shape == (60, 80, 3)
    assert rgb.std() > 5 and depth.std() > 5  # not blank
    assert main(["render", "--eye=-0.5,-1,1.2", "--out", str(tmp_path), "--name", "ext"]) == 0
    assert (tmp_path / "ext_rgb.png").exists()


def test_bad_configuration_is_a_clean_error(tmp_path, capsys):
    assert main(["render", "--config", "nowhere", "--out", str(tmp_path)]) == 2
    assert "available" in capsys.readouterr().err


def test_demo_writes_views_and_a_loadable_ground_truth_map(tmp_path):
    assert main(["demo", "--out", str(tmp_path), "--density", "500"]) == 0
    summary = json.loads((tmp_path / "summary.json").read_text())
    g = read_ply(tmp_path / "ground_truth.ply")
    assert len(g) == summary["ground_truth_gaussians"] > 1000
    for i in range(len(summary["views"])):
        assert (tmp_path / f"wrist_{i:02d}_rgb.png").exists()
    assert (tmp_path / "views.png").exists()
