"""Grids in parallel: ``--jobs 2`` and a Dask LocalCluster give the serial run's rows and
files; a failing run (or a worker process that dies) is recorded and the others kept."""

from __future__ import annotations

import csv
import json
import os
from dataclasses import dataclass

import pytest

from kinova_splat.cli import main
from kinova_splat.config import apply_overrides
from kinova_splat.experiments.compare import run_grid
from kinova_splat.experiments.parallel import Job, RunsFailedError
from kinova_splat.experiments.shelf import quick_config
from kinova_splat.results import load_results

# quick_config() cut further: 2 selectors x 1 controller x 1 seed, a few seconds per run
TINY_SETS = [
    "width=40",
    "height=30",
    "iterations=1",
    "views_per_iteration=1",
    "n_candidates=4",
    "max_steps_per_view=20",
    "max_steps_task=20",
    "heldout_views=1",
]
TINY = ["--quick", *[a for s in TINY_SETS for a in ("--set", s)]]
GRID = [*TINY, "--selectors", "random,cover", "--controllers", "safety_only", "--seeds", "0"]
TIMING = {"wall_s", "qp_solve_ms_median", "plan_s", "fisher_prior_s"}  # fields that measure time
STEP_TIMING = {"solve_ms", "step_ms"}  # columns of steps/*.csv that measure time


def rows_by_id(out) -> dict:
    rows = load_results(out / "results.jsonl")
    return {r["run_id"]: {k: v for k, v in r.items() if k not in TIMING} for r in rows}


def csv_rows(path, drop=()) -> list[dict]:
    with open(path) as f:
        return [{k: v for k, v in r.items() if k not in drop} for r in csv.DictReader(f)]


def assert_same_runs(a, b) -> None:
    ra, rb = rows_by_id(a), rows_by_id(b)
    assert sorted(ra) == sorted(rb) == ["cover_safety_only_0", "random_safety_only_0"]
    assert ra == rb
    for rid in ra:
        assert csv_rows(a / "steps" / f"{rid}.csv", STEP_TIMING) == csv_rows(
            b / "steps" / f"{rid}.csv", STEP_TIMING
        )
        assert csv_rows(a / "evals" / f"{rid}.csv") == csv_rows(b / "evals" / f"{rid}.csv")
        assert (b / "runlogs" / f"{rid}.npz").exists() and (b / "maps" / f"{rid}.ply").exists()
    assert json.loads((a / "config.json").read_text()) == json.loads(
        (b / "config.json").read_text()
    )
    assert (b / "report.md").exists()


@pytest.fixture(scope="module")
def serial(tmp_path_factory):
    root = tmp_path_factory.mktemp("grid")
    assert main(["compare", *GRID, "--out", str(root), "--name", "serial"]) == 0
    return root / "serial"


@pytest.mark.slow
def test_jobs_2_gives_the_serial_rows(serial, tmp_path):
    assert main(["compare", *GRID, "--jobs", "2", "--out", str(tmp_path), "--name", "p"]) == 0
    assert_same_runs(serial, tmp_path / "p")


@pytest.mark.slow
def test_dask_local_cluster_gives_the_serial_rows(serial, tmp_path):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster:
        args = ["compare", *GRID, "--cluster", cluster.scheduler_address]
        assert main([*args, "--out", str(tmp_path), "--name", "d"]) == 0
    assert_same_runs(serial, tmp_path / "d")


@pytest.mark.slow
def test_ablation_on_2_jobs_writes_its_config_and_table(tmp_path):
    from kinova_splat.config import load_config
    from kinova_splat.experiments.compare import AblationConfig

    modes = '--set=modes=[{"mode": "adaptive"}, {"mode": "fixed", "xi": 0.5}]'
    args = ["ablation", *TINY, modes, "--selector", "random", "--jobs", "2"]
    assert main([*args, "--out", str(tmp_path), "--name", "abl"]) == 0
    out = tmp_path / "abl"
    ids = sorted(r["run_id"] for r in load_results(out / "results.jsonl"))
    assert ids == ["random_splat_cbf_0_adaptive", "random_splat_cbf_0_fixed0.5"]
    cfg = load_config(AblationConfig, out / "config.json")
    assert [m.tag for m in cfg.modes] == ["adaptive", "fixed0.5"] and cfg.protocol.width == 40
    assert "| fixed0.5 |" in (out / "ablation.md").read_text()


@dataclass
class Deadly:
    """A config that kills the process rebuilding it, unless that is the test's own."""

    parent_pid: int
    scene: str = "unused.xml"

    def __post_init__(self):
        if os.getpid() != self.parent_pid:
            os._exit(3)


@pytest.mark.slow
def test_failures_are_recorded_and_the_other_runs_kept(tmp_path):
    cfg = apply_overrides(quick_config(), TINY_SETS)
    good = Job("random", "safety_only", 0, "", cfg)
    bad = Job("random", "nope", 0, "", cfg)  # ShelfRun raises UnknownNameError in the worker
    dies = Job("cover", "safety_only", 0, "", Deadly(os.getpid()))  # kills its worker
    with pytest.raises(RunsFailedError, match="2 of 3 runs failed") as e:
        run_grid(tmp_path, [dies, good, bad], workers=2)
    assert [r["run_id"] for r in load_results(tmp_path / "results.jsonl")] == [good.run_id]
    assert (tmp_path / "steps" / f"{good.run_id}.csv").exists()
    failures = {f["run_id"]: f for f in load_results(tmp_path / "failures.jsonl")}
    assert sorted(failures) == sorted([bad.run_id, dies.run_id])
    assert "UnknownNameError" in failures[bad.run_id]["traceback"]
    assert "died" in failures[dies.run_id]["error"]
    assert {f.run_id for f in e.value.failures} == set(failures)

    # --resume: the finished run is kept, the failed ones are tried again (serially here)
    wall = load_results(tmp_path / "results.jsonl")[0]["wall_s"]
    with pytest.raises(RunsFailedError, match="1 of 1 runs failed"):
        run_grid(tmp_path, [good, bad], resume=True)
    rows = load_results(tmp_path / "results.jsonl")
    assert [r["run_id"] for r in rows] == [good.run_id] and rows[0]["wall_s"] == wall
    assert [f["run_id"] for f in load_results(tmp_path / "failures.jsonl")] == [bad.run_id]
