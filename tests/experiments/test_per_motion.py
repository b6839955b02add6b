"""The per-motion paired protocol (kinova_splat/experiments/per_motion.py): both branches
start every motion from one state, the restore is complete, and the statistics are the
paired t / Wilcoxon / minimum-detectable-effect of their definitions."""

import math

import numpy as np
import pytest
import scipy.stats as sstats

from kinova_splat.experiments.per_motion import (
    Z_MDE,
    per_motion_pairs,
    restore,
    snapshot,
    summarise,
)
from kinova_splat.experiments.shelf import ShelfRun, plan_goals, quick_config


@pytest.fixture(scope="module")
def cfg():
    return quick_config()


@pytest.fixture(scope="module")
def rows(cfg):
    return per_motion_pairs("random", 0, cfg)


def test_each_motion_starts_both_branches_from_the_lead_state(rows):
    motions = sorted({r["motion"] for r in rows})
    assert len(motions) >= 3
    by = {(r["motion"], r["controller"]): r for r in rows}
    for k in motions:
        so, sc = by[(k, "safety_only")], by[(k, "splat_cbf")]
        np.testing.assert_allclose(so["start_cam"], sc["start_cam"], atol=1e-12)
        assert so["lead"] == sc["lead"] == ("safety_only", "splat_cbf")[k % 2]
        if k + 1 in motions:  # the next motion starts where this motion's lead ended
            np.testing.assert_allclose(
                by[(k + 1, "safety_only")]["start_cam"], by[(k, so["lead"])]["end_cam"], atol=1e-9
            )
    # the first motion's start is the shared initial map's home: both saw the same frames
    assert by[(0, "safety_only")]["start_cam"] == by[(0, "splat_cbf")]["start_cam"]
    assert all(r["contacts"] == 0 for r in rows)


def test_restore_replays_a_motion_exactly(cfg):
    """A motion run twice from one snapshot on the same run object gives the same steps,
    map and grid: nothing the motion changed survives the restore (map, mapper state,
    grid and its caches, the arm).  A restore that missed the grid or the mapper would
    replay the motion in a different map (more known space, other Gaussians)."""
    plan = plan_goals("random", 1, cfg)
    run = ShelfRun("random", "safety_only", 1, cfg)
    run.initial_map()
    cam0 = run.robot.camera_pose(run.env.q_ref)[:3, 3]
    goals = [np.asarray(T, float) for gs in plan.goals for T in gs]
    T = max(goals, key=lambda G: np.linalg.norm(G[:3, 3] - cam0))  # the longest motion
    snap = snapshot(run)
    out = []
    for rep in range(2):
        restore(run, snap, revision=1000 + rep)
        n = len(run.steps)
        run.move_with_looks(T, "view1.0")
        out.append(
            (
                np.array([[s["cam_x"], s["cam_y"], s["cam_z"]] for s in run.steps[n:]]),
                run.mapper.gmap.means.copy(),
                run.grid.log_odds.copy(),
            )
        )
    (p0, m0, g0), (p1, m1, g1) = out
    assert len(p0) > 10
    # equal up to the QP's tolerance: the solver's warm start is not part of the state
    np.testing.assert_allclose(p0, p1, atol=1e-7)
    assert m0.shape == m1.shape  # the same Gaussians, placed alike up to render noise
    np.testing.assert_allclose(m0, m1, atol=1e-4)
    changed = int(np.sum(g0 != snap.grid["log_odds"]))  # the voxels the motion's frames set
    assert changed > 1000
    assert np.sum(g0 != g1) <= 0.001 * changed  # a depth-edge pixel may land one voxel over
    # the look-at views' generator is part of the state: both branches draw alike
    draws = []
    for rep in range(2):
        restore(run, snap, revision=3000 + rep)
        draws.append(run.look_rng.random(4))
    np.testing.assert_array_equal(draws[0], draws[1])
    # and the snapshot itself was not touched by either motion
    restore(run, snap, revision=2000)
    np.testing.assert_array_equal(run.grid.log_odds, snap.grid["log_odds"])
    assert run.grid.revision == 2000


def _rows(diffs, metric="psnr"):
    out = []
    for k, d in enumerate(diffs):
        base = 10.0 + k
        for c, v in (("safety_only", base), ("splat_cbf", base + d)):
            out.append(
                {
                    "selector": "random",
                    "seed": k // 3,
                    "motion": k,
                    "phase": "view1.0",
                    "controller": c,
                    metric: v,
                }
            )
    return out


def test_summary_is_paired_t_wilcoxon_and_mde():
    d = np.array([0.3, -0.1, 0.25, 0.05, 0.4, -0.2, 0.15])
    rows = _rows(d)
    rows.append(
        {
            "selector": "random",
            "seed": 9,
            "motion": 99,
            "phase": "view1.0",
            "controller": "splat_cbf",
            "psnr": 50.0,
        }
    )  # unpaired: left out
    rows.append(
        {
            "selector": "random",
            "seed": 9,
            "motion": 98,
            "phase": "task",
            "controller": "splat_cbf",
            "psnr": 50.0,
        }
    )
    s = next(x for x in summarise(rows) if x["metric"] == "psnr")
    assert s["n"] == len(d)
    assert s["mean"] == pytest.approx(d.mean())
    sd = d.std(ddof=1)
    assert s["sd"] == pytest.approx(sd)
    t = sstats.t.ppf(0.975, len(d) - 1)
    assert s["half"] == pytest.approx(t * sd / math.sqrt(len(d)))
    assert s["p"] == pytest.approx(sstats.wilcoxon(d).pvalue)
    z = sstats.norm.ppf(0.975) + sstats.norm.ppf(0.8)
    assert Z_MDE == pytest.approx(z, abs=1e-4)
    assert s["mde"] == pytest.approx(z * sd / math.sqrt(len(d)), rel=1e-4)


def test_summary_of_identical_branches_is_zero():
    s = next(x for x in summarise(_rows([0.0] * 5)) if x["metric"] == "psnr")
    assert s["mean"] == 0.0 and s["p"] == 1.0 and s["mde"] == 0.0


def test_command_writes_rows_as_each_seed_ends_and_resumes(tmp_path, monkeypatch):
    """``kinova-splat per-motion`` on the tiny protocol, 2 local workers: pairs.jsonl holds
    both branches of every motion of both seeds, per_motion.md the pooled table;
    ``--resume`` with every seed done runs nothing and keeps the rows."""
    from kinova_splat.cli import main
    from kinova_splat.results import load_results

    from .test_parallel import TINY

    args = [*TINY, "--selectors", "random", "--seeds", "0,1", "--out", str(tmp_path)]
    assert main(["per-motion", *args, "--jobs", "2"]) == 0
    out = tmp_path / "per_motion"
    rows = load_results(out / "pairs.jsonl")
    assert {r["seed"] for r in rows} == {0, 1}
    for seed in (0, 1):
        mine = [r for r in rows if r["seed"] == seed]
        motions = {r["motion"] for r in mine}
        assert len(mine) == 2 * len(motions) and len(motions) >= 2  # a view and the task
    text = (out / "per_motion.md").read_text()
    assert "Minimum detectable PSNR effect" in text
    import kinova_splat.experiments.per_motion as pm

    def fail(*a, **k):
        raise AssertionError("resume reran a seed")

    monkeypatch.setattr(pm, "per_motion_pairs", fail)
    assert main(["per-motion", *args, "--jobs", "1", "--resume"]) == 0
    assert load_results(out / "pairs.jsonl") == rows
