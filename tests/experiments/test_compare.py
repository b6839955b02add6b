"""A short end-to-end compare: files, schema, resume."""

import csv
import json

import numpy as np
import pytest

from kinova_splat.experiments.compare import run_compare
from kinova_splat.experiments.report import load_results
from kinova_splat.experiments.shelf import quick_config

SCHEMA = {
    "scene",
    "selector",
    "controller",
    "seed",
    "psnr",
    "ssim",
    "depth_rmse",
    "min_h_env_map",
    "min_clearance_true",
    "contacts",
    "qp_solve_ms_median",
    "frames",
    "steps",
    "wall_s",
    "task_reached",
    "task_end_error",
    "task_held",
    "task_limited_by",
}


@pytest.fixture(scope="module")
def tiny():
    cfg = quick_config()
    cfg.views_per_iteration = 1
    cfg.n_candidates = 4
    cfg.max_steps_per_view = 40
    cfg.max_steps_task = 40
    cfg.heldout_views = 2
    return cfg


@pytest.mark.slow
def test_compare_writes_results_logs_report_and_resumes(tmp_path, tiny):
    out = tmp_path / "cmp"
    report = run_compare(
        out, tiny, selectors=["random"], controllers=["safety_only", "splat_cbf"], seeds=[0]
    )
    rows = load_results(out / "results.jsonl")
    assert len(rows) == 2
    for r in rows:
        assert SCHEMA <= set(r), SCHEMA - set(r)
        assert r["frames"] >= 3 + 1 and r["steps"] > 0
        assert r["contacts"] == 0
        assert 0.0 < r["ssim"] <= 1.0 and r["psnr"] > 0
        assert (out / "steps" / f"{r['run_id']}.csv").exists()
        assert (out / "evals" / f"{r['run_id']}.csv").exists()
        assert (out / "runlogs" / f"{r['run_id']}.npz").exists()
    # paired: one plan, the same goals and frame budget; only Splat-CBF has the perception row
    assert (out / "plans" / "random_0.json").exists()
    by = {r["controller"]: r for r in rows}
    assert by["safety_only"]["frames"] == by["splat_cbf"]["frames"]
    assert by["safety_only"]["views_selected"] == by["splat_cbf"]["views_selected"] >= 1
    from kinova_splat.runlog import RunLog

    logs = {c: RunLog.load(out / "runlogs" / f"random_{c}_0.npz") for c in by}
    np.testing.assert_array_equal(
        logs["safety_only"].selected_views, logs["splat_cbf"].selected_views
    )
    steps = {c: list(csv.DictReader(open(out / "steps" / f"random_{c}_0.csv"))) for c in by}
    view_steps = [s for s in steps["splat_cbf"] if s["phase"].startswith("view")]
    assert view_steps and all(np.isfinite(float(s["h_p"])) for s in view_steps)
    assert "h_p" not in steps["safety_only"][0]
    assert np.isfinite(by["splat_cbf"]["delta_p_share"])
    none = by["safety_only"]["delta_p_share"]  # NaN is written to JSON as null
    assert none is None or not np.isfinite(none)
    text = report.read_text()
    assert "| random | safety_only | 1 |" in text and "| random | splat_cbf | 1 |" in text
    assert "## Paired differences" in text and "| random | PSNR [dB] | 1 |" in text
    assert "## The paper's Kinova table beside ours" in text and "| random | PSNR | 15.78 |" in text
    assert (out / "signals.png").exists() and (out / "trajectories.png").exists()
    cfg = json.loads((out / "config.json").read_text())
    assert cfg["protocol"]["iterations"] == 1

    # an interrupted compare: drop the last row (as if killed mid-run), resume redoes only it
    lines = (out / "results.jsonl").read_text().splitlines()
    (out / "results.jsonl").write_text(lines[0] + "\n" + lines[1][:20])  # truncated last write
    first = json.loads(lines[0])
    run_compare(
        out,
        tiny,
        selectors=["random"],
        controllers=["safety_only", "splat_cbf"],
        seeds=[0],
        resume=True,
    )
    rows2 = load_results(out / "results.jsonl")
    assert [r["run_id"] for r in rows2] == [first["run_id"], json.loads(lines[1])["run_id"]]
    assert rows2[0]["wall_s"] == first["wall_s"]  # the finished run was not redone
