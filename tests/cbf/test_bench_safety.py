import json

import pytest


@pytest.mark.slow
def test_bench_safety_quick_json(tmp_path):
    from kinova_splat.bench import run_suite

    path = tmp_path / "safety.json"
    suite = run_suite("safety", quick=True, json_path=str(path))
    data = json.loads(path.read_text())
    assert data["suite"] == "safety"
    names = {r["name"] for r in data["results"]}
    assert {
        "safety_step",
        "per_gaussian_step",
        "qp_solve",
        "panda_safety_step",
        "no_env_step",
        "safety_step_all",
        "safety_step_all_full_check",
        "unknown_space_compute",
        "safety_step_all_nearest",
        "unknown_space_nearest_compute",
        "free_space_speed",
    } <= names
    assert all(r["n"] >= 200 and r["median_ms"] > 0 for r in data["results"])
    assert {
        "per_gaussian_over_composite",
        "per_gaussian_env_over_composite_env",
        "safety_step_all_over_full_check",
        "nearest_over_composite_compute",
        "safety_step_all_nearest_over_composite",
    } <= set(data["ratios"])
    assert len([r for r in suite.results if r.name == "safety_step"]) == 3
    # the unknown-space row is a part of the whole step; the free-space figure is a share
    # of the joint-velocity limit, next to a safe minimum h
    assert 0 < data["ratios"]["unknown_space_share"] < 1
    fs = suite.get("free_space_speed")
    assert 0 < fs.extra["median_fraction"] <= 1 + 1e-9 and fs.extra["free_steps"] > 0
    assert fs.extra["min_h"] >= -1e-6
    # the figure beside the JSON: the speed share against the true clearance
    fig = tmp_path / "safety_free_space_speed.png"
    assert fig.stat().st_size > 10_000
