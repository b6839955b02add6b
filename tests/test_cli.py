import json

import numpy as np
import pytest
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


# ---------------------------------------------------------------------------- configuration
def _config_of(argv):
    from kinova_splat.cli import _grid_config, build_parser

    args = build_parser().parse_args(argv)
    return _grid_config(args, argv[0])


def test_run_configuration_precedence(tmp_path):
    """defaults -> --quick -> --config -> shorthand flags -> --set (in order)."""
    cfg = _config_of(["compare"])
    assert cfg.protocol.width == 160 and cfg.seeds == [0, 1] and cfg.selectors is None
    cfg = _config_of(["compare", "--quick"])
    assert cfg.protocol.width == 80 and cfg.protocol.mapper.fisher_resolution == (40, 30)
    f = tmp_path / "c.toml"
    f.write_text("seeds = [5]\niterations = 4\n[protocol]\nheight = 30\n")
    cfg = _config_of(["compare", "--quick", "--config", str(f)])
    assert (cfg.protocol.width, cfg.protocol.height, cfg.protocol.iterations) == (80, 30, 4)
    assert cfg.seeds == [5]
    cfg = _config_of(
        ["compare", "--quick", "--config", str(f), "--iterations", "2", "--seeds", "1-2"]
        + ["--set", "iterations=3", "--set", "filter.velocity_scale=0.5"]
        + ["--set", "protocol.mapper.fisher_resolution=[20,15]", "--selectors", "random"]
    )
    assert cfg.protocol.iterations == 3 and cfg.seeds == [1, 2] and cfg.selectors == ["random"]
    assert cfg.protocol.filter.velocity_scale == 0.5
    assert cfg.protocol.mapper.fisher_resolution == (20, 15)
    cfg = _config_of(["compare", "--scene", "scenes/shelf.xml", "--controllers", "splat_cbf"])
    assert cfg.protocol.scene == "scenes/shelf.xml" and cfg.controllers == ["splat_cbf"]
    run = _config_of(["run", "--selector", "cover", "--seed", "4"])
    assert (run.selectors, run.controllers, run.seeds) == (["cover"], ["splat_cbf"], [4])
    one = tmp_path / "one.json"  # the flags' defaults do not override a file
    one.write_text(json.dumps({"selectors": ["cover"], "controllers": ["safety_only"]}))
    run = _config_of(["run", "--config", str(one)])
    assert (run.selectors, run.controllers, run.seeds) == (["cover"], ["safety_only"], [0])
    run = _config_of(["run", "--config", str(one), "--controller", "splat_cbf"])
    assert run.controllers == ["splat_cbf"]
    abl = _config_of(["ablation", "--set", 'modes=[{"mode": "hard"}]', "--seeds", "0,3"])
    assert [m.tag for m in abl.modes] == ["hard"] and abl.seeds == [0, 3]


def test_print_config_prints_what_config_json_holds(capsys):
    assert main(["compare", "--quick", "--set", "filter.velocity_scale=0.5", "--print-config"]) == 0
    printed = json.loads(capsys.readouterr().out)
    assert printed["protocol"]["filter"]["velocity_scale"] == 0.5
    assert printed["protocol"]["width"] == 80 and printed["protocol"]["scene"] == "scenes/shelf.xml"


@pytest.mark.parametrize("command", ["compare", "run", "ablation"])
def test_unknown_keys_are_a_one_line_error_with_exit_2(tmp_path, capsys, command):
    out = ["--out", str(tmp_path)]
    assert main([command, "--set", "filter.velocity=0.5", *out]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("kinova-splat: error: unknown key 'protocol.filter.velocity'")
    assert "valid keys at 'protocol.filter':" in err and "velocity_scale" in err
    assert len(err.splitlines()) == 1 and "Traceback" not in err

    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"protocol": {"mapper": {"n_iter": 2}}}))
    assert main([command, "--config", str(bad), *out]) == 2
    err = capsys.readouterr().err.strip()
    assert "unknown key 'protocol.mapper.n_iter'" in err and "n_iters" in err
    assert len(err.splitlines()) == 1

    assert main([command, "--set", "width=wide", *out]) == 2
    assert "protocol.width: expected int, got str 'wide'" in capsys.readouterr().err

    # barrier lists: parameters inside a spec and barrier names are checked up front too
    assert main([command, "--set", "barriers.splat_cbf.perception.info_ratoi=0.9", *out]) == 2
    err = capsys.readouterr().err
    assert "unknown parameter(s) ['info_ratoi']" in err and "info_ratio" in err
    assert main([command, "--set", 'barriers.splat_cbf.0.name="nope"', *out]) == 2
    assert "unknown barrier 'nope'; available:" in capsys.readouterr().err
    assert not (tmp_path / "compare").exists() and not (tmp_path / "ablation").exists()


def test_failed_runs_are_recorded_and_exit_1(tmp_path, capsys):
    args = ["compare", "--quick", "--set", "filter.weighting=bogus", "--selectors", "random"]
    args += ["--controllers", "safety_only", "--seeds", "0", "--out", str(tmp_path)]
    assert main(args) == 1
    err = capsys.readouterr().err
    assert "1 of 1 runs failed (random_safety_only_0)" in err
    (failure,) = [json.loads(x) for x in (tmp_path / "compare" / "failures.jsonl").open()]
    assert "unknown weighting 'bogus'" in failure["traceback"]
    assert main([*args[:-2], "--set", "scene=nowhere.xml", "--out", str(tmp_path)]) == 2
    assert "no scene file 'nowhere.xml'" in capsys.readouterr().err


@pytest.mark.slow
def test_compare_reruns_from_its_config_json(tmp_path):
    from tests.experiments.test_parallel import GRID, assert_same_runs

    assert main(["compare", *GRID, "--out", str(tmp_path), "--name", "a"]) == 0
    written = json.loads((tmp_path / "a" / "config.json").read_text())
    assert written["protocol"]["scene"] == "scenes/shelf.xml"  # portable: relative to the cwd
    assert written["selectors"] == ["random", "cover"] and written["protocol"]["width"] == 40
    config = str(tmp_path / "a" / "config.json")
    assert main(["compare", "--config", config, "--out", str(tmp_path), "--name", "b"]) == 0
    assert_same_runs(tmp_path / "a", tmp_path / "b")


def test_jobs_default_to_the_cpu_cores_and_to_one_for_viz_or_a_cluster():
    from kinova_splat.cli import _scale, build_parser, default_jobs

    parse = build_parser().parse_args
    assert default_jobs() >= 1
    assert _scale(parse(["compare"]))["workers"] == default_jobs()
    assert _scale(parse(["compare", "--viz"]))["workers"] == 1
    assert _scale(parse(["compare", "--cluster", "tcp://127.0.0.1:1"]))["workers"] == 1
    assert _scale(parse(["ablation", "--jobs", "3"]))["workers"] == 3
