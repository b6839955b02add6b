import json
import math

import numpy as np
import pytest
from scipy import stats

from kinova_splat.errors import KinovaSplatError
from kinova_splat.experiments.report import (
    load_results,
    markdown_table,
    mean_ci,
    task_notes,
    view_notes,
    write_report,
)


def test_mean_ci_matches_the_t_interval():
    v = [1.0, 2.0, 4.0]
    m, h = mean_ci(v)
    assert m == pytest.approx(7 / 3)
    assert h == pytest.approx(stats.t.ppf(0.975, 2) * np.std(v, ddof=1) / math.sqrt(3))
    assert math.isnan(mean_ci([5.0])[1]) and mean_ci([5.0])[0] == 5.0
    assert math.isnan(mean_ci([])[0])


def test_table_groups_by_selector_and_controller(tmp_path):
    rows = [
        {
            "selector": "random",
            "controller": "safety_only",
            "seed": s,
            "psnr": 15.0 + s,
            "ssim": 0.6,
        }
        for s in range(3)
    ] + [{"selector": "cover", "controller": "splat_cbf", "seed": 0, "psnr": 18.0, "ssim": 0.7}]
    table = markdown_table(rows)
    assert "| random | safety_only | 3 | 16.00 ± " in table
    assert "| cover | splat_cbf | 1 | 18.00 |" in table


def test_truncated_jsonl_line_is_ignored_and_report_is_written(tmp_path):
    p = tmp_path / "results.jsonl"
    p.write_text(
        json.dumps({"selector": "random", "controller": "safety_only", "psnr": 1.0}) + '\n{"selec'
    )
    assert len(load_results(p)) == 1
    (tmp_path / "steps").mkdir()
    (tmp_path / "steps" / "random_safety_only_0.csv").write_text(
        "t,h_environment,h_p,delta_p,xi,cam_x,cam_y,cam_z\n0,0.1,0,0,1,0,0,0\n0.02,0.09,0.1,0,1,0.1,0,0.1\n"
    )
    (tmp_path / "evals").mkdir()
    (tmp_path / "evals" / "random_safety_only_0.csv").write_text(
        "frames,psnr,ssim,depth_rmse\n3,10,0.5,0.2\n9,12,0.6,0.1\n"
    )
    out = write_report(tmp_path)
    text = out.read_text()
    assert "signals.png" in text and (tmp_path / "signals.png").stat().st_size > 1000
    assert (tmp_path / "psnr_vs_frames.png").exists() and (tmp_path / "trajectories.png").exists()
    with pytest.raises(KinovaSplatError):
        write_report(tmp_path / "empty")


def test_paired_differences_match_scipy_and_the_verdicts():
    from scipy import stats

    from kinova_splat.experiments.report import paired_differences, paired_table, paper_table

    rng = np.random.default_rng(0)
    a = rng.normal(15.0, 0.5, 8)
    d = rng.normal(0.4, 0.1, 8)  # Splat-CBF better by 0.4 dB in every pair
    rows = [
        {"selector": "random", "controller": "safety_only", "seed": s, "psnr": a[s]}
        for s in range(8)
    ] + [
        {"selector": "random", "controller": "splat_cbf", "seed": s, "psnr": a[s] + d[s]}
        for s in range(8)
        if s != 7  # an unpaired run does not count
    ]
    r = paired_differences(rows, "psnr")["random"]
    assert r["n"] == 7
    ci = stats.ttest_rel(a[:7] + d[:7], a[:7]).confidence_interval(0.95)
    assert r["mean"] == pytest.approx(d[:7].mean())
    assert r["mean"] - r["half"] == pytest.approx(ci.low) and r["mean"] + r[
        "half"
    ] == pytest.approx(ci.high)
    assert r["p"] == pytest.approx(stats.wilcoxon(d[:7]).pvalue)
    assert "| random | PSNR [dB] | 7 |" in paired_table(rows) and "| better |" in paired_table(rows)
    assert "| random | PSNR | 15.78 | 16.85 |" in paper_table(rows) and "| yes |" in paper_table(
        rows
    )
    # reversed: worse, against the paper's direction
    flipped = [dict(x, psnr=-x["psnr"]) for x in rows]
    assert "| worse |" in paired_table(flipped) and "| no |" in paper_table(flipped)


def test_task_notes_count_the_missed_task_motions_by_what_limited_them():
    rows = [
        {"task_reached": False, "task_limited_by": "unknown_space", "task_held": True,
         "task_end_error": 0.116},
        {"task_reached": False, "task_limited_by": "unknown_space", "task_held": False,
         "task_end_error": 0.105},
        {"task_reached": False, "task_limited_by": "", "task_held": False,
         "task_end_error": 0.2},
        {"task_reached": True, "task_limited_by": "", "task_held": False,
         "task_end_error": 0.01},
    ]  # fmt: skip
    (note, blank) = task_notes(rows)
    assert blank == ""
    assert note.startswith("3 of 4 task motions did not reach the task pose")
    assert "nothing (the budget ran out) in 1, unknown_space in 2" in note
    assert "(the camera held there in 1 of 3)" in note
    assert "0.105–0.200 m" in note and "Why no shelf run reaches the task pose" in note
    # nothing missed, or nothing limited by unknown space: no note, or no pointer
    assert task_notes(rows[3:]) == []
    assert "Why no shelf run" not in task_notes(rows[2:])[0]
    # rows from before these fields: counted as not recorded, no held count
    old = [{"task_reached": False}, {"task_reached": False, "task_end_error": None}, {}]
    (note, _) = task_notes(old)
    assert note == (
        "2 of 2 task motions did not reach the task pose; at their last step they were "
        "limited by not recorded in 2."
    )


def test_view_notes_name_the_runs_that_selected_no_view():
    rows = [
        {"views_selected": 0, "candidates_kept": 0},
        {"views_selected": 0, "candidates_kept": 0},
        {"views_selected": 9, "candidates_kept": 48},
    ]
    (note, blank) = view_notes(rows)
    assert blank == ""
    assert note.startswith("2 of 3 runs selected no view: their goal plans kept no candidate")
    assert "Start views around the robot" in note
    assert view_notes(rows[2:]) == []  # every run selected views: no note
    # rows from before the field: counted, not explained
    old = view_notes([{"views_selected": 0}, {"views_selected": 3}])
    assert old[0] == "1 of 2 runs selected no view (their candidates were not recorded)."
    part = view_notes([{"views_selected": 0, "candidates_kept": 0}, {"views_selected": 0}])
    assert "kept no candidate (recorded for 1)" in part[0]
