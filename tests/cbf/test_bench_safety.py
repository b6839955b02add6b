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
    } <= names
    assert all(r["n"] >= 200 and r["median_ms"] > 0 for r in data["results"])
    assert {"per_gaussian_over_composite", "per_gaussian_env_over_composite_env"} <= set(
        data["ratios"]
    )
    assert len([r for r in suite.results if r.name == "safety_step"]) == 3
