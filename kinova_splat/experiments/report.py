"""Reports of a comparison run: the paper-style table (mean ± 95% CI) and plots.

A run directory holds

* ``results.jsonl``: one JSON object per finished run (selector × controller × seed),
  appended as soon as the run ends;
* ``steps/<run_id>.csv``: the per-control-step log of that run (columns such as
  ``t, h_environment, h_self_collision, h_joint_limits, h_singularity, h_unknown_space,
  h_p, delta_p, xi, eig, blocked, solve_ms, cam_x, cam_y, cam_z``);
* ``evals/<run_id>.csv``: reconstruction quality after each planning iteration
  (``frames, psnr, ssim, depth_rmse, depth_median, depth_inlier_rmse, completeness``);
* ``plans/``, ``runlogs/``, ``maps/``: the goal plans, replayable run logs and final maps;
  ``failures.jsonl``: runs that raised;
* ``config.json``: the configuration used (docs/protocol.md, "Files", lists every file
  and column).

:func:`write_report` turns these into ``report.md`` and PNG plots beside it.
The 95% confidence interval of a mean over ``n`` seeds is ``t_{0.975, n−1} · s / √n``
(Student t; none for a single seed).
"""

from __future__ import annotations

import csv
import json
import math
from collections import Counter, defaultdict
from pathlib import Path

import numpy as np
from scipy import stats as sstats

from kinova_splat.errors import KinovaSplatError
from kinova_splat.results import load_results

TABLE_METRICS = [
    ("psnr", "PSNR [dB] ↑", 2),
    ("ssim", "SSIM ↑", 3),
    ("depth_rmse", "Depth RMSE [m] ↓", 3),
    ("depth_median", "Depth median error [m] ↓", 4),
    ("depth_inlier_rmse", "Depth inlier RMSE [m] ↓", 4),
    ("completeness", "completeness ↑", 3),
    ("min_h_env_map", "min h_env (map) [m] ↑", 3),
    ("min_clearance_true", "min clearance (true) [m] ↑", 3),
    ("contacts", "contacts ↓", 0),
    ("qp_solve_ms_median", "QP solve [ms] ↓", 3),
]


def mean_ci(values) -> tuple[float, float]:
    """Mean and half-width of the 95% CI (NaN half-width for one value)."""
    v = np.asarray([x for x in values if x is not None and np.isfinite(x)], dtype=float)
    if len(v) == 0:
        return math.nan, math.nan
    if len(v) == 1:
        return float(v[0]), math.nan
    half = sstats.t.ppf(0.975, len(v) - 1) * v.std(ddof=1) / math.sqrt(len(v))
    return float(v.mean()), float(half)


def group(rows: list[dict], keys=("selector", "controller")) -> dict[tuple, list[dict]]:
    out: dict[tuple, list[dict]] = defaultdict(list)
    for r in rows:
        out[tuple(r.get(k) for k in keys)].append(r)
    return dict(sorted(out.items(), key=lambda kv: tuple(str(x) for x in kv[0])))


def _fmt(mean: float, half: float, digits: int) -> str:
    if math.isnan(mean):
        return "–"
    if math.isnan(half):
        return f"{mean:.{digits}f}"
    return f"{mean:.{digits}f} ± {half:.{digits}f}"


def markdown_table(rows: list[dict], metrics=TABLE_METRICS, keys=("selector", "controller")) -> str:
    """The paper-style table: one line per (selector, controller), mean ± 95% CI over seeds."""
    head = [k for k in keys] + ["seeds"] + [m[1] for m in metrics]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for key, rs in group(rows, keys).items():
        cells = [str(k) for k in key] + [str(len(rs))]
        for name, _, digits in metrics:
            cells.append(_fmt(*mean_ci([r.get(name) for r in rs]), digits))
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def read_csv(path: Path) -> dict[str, np.ndarray]:
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        return {}
    out = {}
    for k in rows[0]:
        try:
            out[k] = np.array([float(r[k]) if r[k] not in ("", None) else np.nan for r in rows])
        except ValueError:
            out[k] = np.array([r[k] for r in rows])
    return out


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


MAX_LINES = 8  # runs drawn per time-series plot; above it, one seed per group


def _plotted_step_files(run_dir: Path, rows: list[dict] | None) -> tuple[list[Path], str]:
    """Step CSVs to draw, and a title suffix: all runs, or with more than ``MAX_LINES``
    runs only those of the lowest seed in ``rows`` (one line per selector × controller ×
    tag); ``rows=None`` reads ``results.jsonl``."""
    files = sorted((run_dir / "steps").glob("*.csv"))
    if len(files) <= MAX_LINES:
        return files, ""
    if rows is None:
        path = run_dir / "results.jsonl"
        rows = load_results(path) if path.exists() else []
    if not rows:
        return files, ""
    seed = min(r["seed"] for r in rows)
    keep = {r["run_id"] for r in rows if r["seed"] == seed}
    return [f for f in files if f.stem in keep], f" (seed {seed})"


def plot_step_signals(
    run_dir: Path,
    out: Path,
    signals=("h_environment", "h_p", "delta_p", "xi"),
    rows: list[dict] | None = None,
) -> Path | None:
    """``h_s``, ``h_p``, ``δ_p``, ``ξ`` over time, one line per run (see
    :func:`_plotted_step_files` for many runs)."""
    files, suffix = _plotted_step_files(run_dir, rows)
    if not files:
        return None
    plt = _plt()
    fig, axes = plt.subplots(len(signals), 1, figsize=(8, 2.1 * len(signals)), sharex=True)
    for f in files:
        d = read_csv(f)
        if "t" not in d:
            continue
        for ax, s in zip(axes, signals):
            if s in d and np.isfinite(d[s]).any():
                ax.plot(d["t"], d[s], lw=0.8, label=f.stem)
    for ax, s in zip(axes, signals):
        ax.set_ylabel(s)
        ax.grid(alpha=0.3)
    axes[0].axhline(0.0, color="k", lw=0.6)
    axes[-1].set_xlabel("time [s]")
    axes[0].set_title(f"barrier signals{suffix}", fontsize=9)
    if len(files) <= MAX_LINES and axes[0].get_legend_handles_labels()[0]:
        axes[0].legend(fontsize=6, ncol=2)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def plot_quality_vs_frames(run_dir: Path, out: Path) -> Path | None:
    """Held-out PSNR against integrated frames, mean per (selector, controller)."""
    files = sorted((run_dir / "evals").glob("*.csv"))
    if not files:
        return None
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6, 4))
    by: dict[str, list] = defaultdict(list)
    for f in files:
        d = read_csv(f)
        if "frames" in d and "psnr" in d:
            by["_".join(f.stem.split("_")[:2])].append(d)
    for label, ds in sorted(by.items()):
        n = min(len(d["frames"]) for d in ds)
        frames = ds[0]["frames"][:n]
        psnr = np.mean([d["psnr"][:n] for d in ds], axis=0)
        ax.plot(frames, psnr, marker="o", ms=3, label=label)
    ax.set_xlabel("frames integrated")
    ax.set_ylabel("held-out PSNR [dB]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def plot_trajectories(run_dir: Path, out: Path, rows: list[dict] | None = None) -> Path | None:
    """Camera paths seen from above and from the side (see :func:`_plotted_step_files`)."""
    files, suffix = _plotted_step_files(run_dir, rows)
    if not files:
        return None
    plt = _plt()
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4))
    for f in files:
        d = read_csv(f)
        if not {"cam_x", "cam_y", "cam_z"} <= set(d):
            continue
        a.plot(d["cam_x"], d["cam_y"], lw=0.8, label=f.stem)
        b.plot(d["cam_x"], d["cam_z"], lw=0.8)
    a.set(xlabel="x [m]", ylabel="y [m]", title=f"camera path, top view{suffix}", aspect="equal")
    b.set(xlabel="x [m]", ylabel="z [m]", title=f"side view{suffix}", aspect="equal")
    for ax in (a, b):
        ax.grid(alpha=0.3)
    if len(files) <= MAX_LINES:
        b.legend(*a.get_legend_handles_labels(), fontsize=6, loc="center left",
                 bbox_to_anchor=(1.02, 0.5))  # fmt: skip
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


PROTOCOL_METRICS = [
    ("views_reached", "views reached", 1),
    ("views_selected", "views selected", 1),
    ("task_reached", "task reached (share)", 2),
    ("task_end_error", "task end error [m]", 3),
    ("blocked_steps", "blocked steps", 0),
    ("reversal_share", "reversing steps (share) ↓", 2),
    ("camera_extent_x", "camera extent x [m]", 2),
    ("camera_extent_y", "camera extent y [m]", 2),
    ("camera_extent_z", "camera extent z [m]", 2),
    ("known_free_m3", "known free at the end [m³]", 3),
    ("info_gain_per_frame", "EIG per motion frame ↑", 0),
    ("path_gain_per_frame", "EIG along the path per frame ↑", 0),
    ("delta_p_share", "share δ_p > 0", 2),
    ("xi_min", "ξ min", 1),
    ("xi_max", "ξ max", 1),
]

# Paired differences Splat-CBF − Safety-Only (the sign a better Splat-CBF gives: +1 / −1)
PAIRED_METRICS = [
    ("psnr", "PSNR [dB]", 3, +1),
    ("ssim", "SSIM", 4, +1),
    ("depth_rmse", "Depth RMSE [m]", 4, -1),
    ("depth_median", "Depth median [m]", 4, -1),
    ("depth_inlier_rmse", "Depth inlier RMSE [m]", 4, -1),
    ("completeness", "completeness", 4, +1),
    ("info_gain_per_frame", "EIG per motion frame", 0, +1),
    ("path_gain_per_frame", "EIG along the path per frame", 0, +1),
    ("min_h_env_map", "min h_env [m]", 4, +1),
    ("views_reached", "views reached", 2, +1),
    ("known_free_m3", "known free [m³]", 4, +1),
    ("occupancy_info_nats", "occupancy information of the motions [nats]", 0, +1),
    ("time_to_task_s", "time to the task pose [s]", 3, -1),
    ("reversal_share", "reversing steps (share)", 3, -1),
]

# The paper's Kinova table (Table "armkinova": Isaac Sim shelf, its published values):
# selector, controller, PSNR, SSIM, depth RMSE, min h_env, median QP solve [ms]
_PAPER_ROWS = [
    ("random", "safety_only", 15.78, 0.649, 0.413, 0.126, 0.94),
    ("random", "splat_cbf", 16.85, 0.682, 0.381, 0.136, 1.13),
    ("cover", "safety_only", 17.08, 0.712, 0.376, 0.089, 0.91),
    ("cover", "splat_cbf", 17.96, 0.737, 0.355, 0.138, 1.15),
    ("fisherrf", "safety_only", 16.69, 0.667, 0.401, 0.077, 0.96),
    ("fisherrf", "splat_cbf", 16.87, 0.681, 0.393, 0.132, 1.18),
]
PAPER_KINOVA = {
    (sel, ctrl): dict(zip(("psnr", "ssim", "depth_rmse", "min_h_env_map", "qp"), values))
    for sel, ctrl, *values in _PAPER_ROWS
}


def paired_stats(d) -> dict:
    """Statistics of paired differences ``d``: n, mean, the 95% CI half-width (paired
    Student t, :func:`mean_ci`), the two-sided Wilcoxon signed-rank p-value (NaN below 2
    pairs; 1 when every difference is 0) and the sample sd (NaN below 2)."""
    d = np.asarray(d, float)
    mean, half = mean_ci(d)
    p = sd = math.nan
    if len(d) >= 2:
        p = 1.0 if np.all(d == 0) else float(sstats.wilcoxon(d).pvalue)
        sd = float(np.std(d, ddof=1))
    return {"n": len(d), "mean": mean, "half": half, "p": p, "sd": sd}


def paired_differences(
    rows: list[dict], metric: str, a: str = "splat_cbf", b: str = "safety_only"
) -> dict[str, dict]:
    """Per selector: the differences ``a − b`` of ``metric`` over the seeds both ran
    (paired by seed), their mean, the 95% CI half-width (paired Student t), and the
    two-sided Wilcoxon signed-rank p-value (NaN below 2 pairs; 1 when every difference
    is 0)."""
    by: dict[tuple, float] = {}
    for r in rows:
        v = r.get(metric)
        if v is None or not np.isfinite(float(v)):
            continue
        by[(r.get("selector"), r.get("controller"), r.get("seed"))] = float(v)
    out: dict[str, dict] = {}
    for sel in sorted({k[0] for k in by}, key=str):
        seeds = sorted(
            {k[2] for k in by if k[0] == sel and (sel, a, k[2]) in by and (sel, b, k[2]) in by}
        )
        d = np.array([by[(sel, a, s)] - by[(sel, b, s)] for s in seeds])
        st = paired_stats(d)
        del st["sd"]
        out[sel] = {**st, "diffs": d.tolist()}
    return out


def paired_table(rows: list[dict], metrics=PAIRED_METRICS) -> str:
    """Markdown: per selector and metric, Splat-CBF − Safety-Only (mean ± 95% CI, paired
    t), the Wilcoxon p-value and the pairs; "better" when the CI excludes 0 on the good
    side, "worse" on the other, "–" otherwise."""
    lines = [
        "| selector | metric | pairs | Splat-CBF − Safety-Only | Wilcoxon p | verdict |",
        "|---|---|---|---|---|---|",
    ]
    for name, label, digits, sign in metrics:
        for sel, r in paired_differences(rows, name).items():
            if r["n"] == 0:
                continue
            lo = r["mean"] - r["half"] if np.isfinite(r["half"]) else math.nan
            hi = r["mean"] + r["half"] if np.isfinite(r["half"]) else math.nan
            verdict = "–"
            if np.isfinite(lo) and (sign * lo > 0 if sign > 0 else sign * hi > 0):
                verdict = "better"
            elif np.isfinite(lo) and (sign * hi < 0 if sign > 0 else sign * lo < 0):
                verdict = "worse"
            p = "–" if math.isnan(r["p"]) else f"{r['p']:.3g}"
            lines.append(
                f"| {sel} | {label} | {r['n']} | {_fmt(r['mean'], r['half'], digits)} "
                f"| {p} | {verdict} |"
            )
    return "\n".join(lines)


def paper_table(rows: list[dict]) -> str:
    """Markdown: the paper's Kinova values beside ours (means over seeds), and whether our
    paired difference Splat-CBF − Safety-Only goes the paper's way: "yes" / "no" when its
    95% CI excludes 0 on the paper's side / the other side, else "n.s." with the sign of
    our mean difference."""
    metrics = [("psnr", "PSNR"), ("ssim", "SSIM"), ("depth_rmse", "Depth RMSE")]
    metrics += [("min_h_env_map", "min h_env")]
    ours: dict[tuple, float] = {}
    for key, rs in group(rows).items():
        for m, _ in metrics:
            ours[tuple(key) + (m,)] = mean_ci([r.get(m) for r in rs])[0]
    lines = [
        "| selector | metric | paper Safety-Only | paper Splat-CBF | ours Safety-Only "
        "| ours Splat-CBF | ours paired Δ | paper's direction |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for m, label in metrics:
        paired = paired_differences(rows, m)
        for sel in ("random", "cover", "fisherrf"):
            if (sel, "safety_only", m) not in ours or (sel, "splat_cbf", m) not in ours:
                continue
            pa, pb = PAPER_KINOVA[(sel, "safety_only")][m], PAPER_KINOVA[(sel, "splat_cbf")][m]
            oa, ob = ours[(sel, "safety_only", m)], ours[(sel, "splat_cbf", m)]
            d = paired.get(sel, {"n": 0})
            verdict, delta = "–", "–"
            if d["n"]:
                sign = np.sign(pb - pa)
                lo, hi = d["mean"] - d["half"], d["mean"] + d["half"]
                delta = _fmt(d["mean"], d["half"], 4)
                if np.isfinite(d["half"]) and (lo > 0 or hi < 0):
                    verdict = "yes" if np.sign(d["mean"]) == sign else "no"
                else:
                    same = "same" if np.sign(d["mean"]) == sign else "opposite"
                    verdict = f"n.s. ({same} sign)"
            lines.append(
                f"| {sel} | {label} | {pa} | {pb} | {oa:.3f} | {ob:.3f} | {delta} | {verdict} |"
            )
    return "\n".join(lines)


def task_notes(rows: list[dict]) -> list[str]:
    """Report lines on the task motions that did not reach the task pose: how many ended
    limited by which barriers (``task_limited_by``: the barriers holding the camera at the
    last step, else the one that set the speed scale), how many of them were held there
    (``task_held``), and the range of their end error.  Rows written before these fields
    existed count as "not recorded"."""
    done = [r for r in rows if r.get("task_reached") is not None]
    missed = [r for r in done if not r["task_reached"]]
    if not missed:
        return []
    recorded = [r for r in missed if "task_limited_by" in r]
    limited = Counter(r["task_limited_by"] or "nothing (the budget ran out)" for r in recorded)
    if len(recorded) < len(missed):
        limited["not recorded"] = len(missed) - len(recorded)
    held = [bool(r["task_held"]) for r in missed if "task_held" in r]
    ends = [r.get("task_end_error") for r in missed]
    err = [float(e) for e in ends if e is not None and np.isfinite(float(e))]
    parts = ", ".join(f"{k} in {v}" for k, v in sorted(limited.items()))
    held_part = f" (the camera held there in {sum(held)} of {len(held)})" if held else ""
    span = f"; the camera ended {min(err):.3f}–{max(err):.3f} m from the task pose" if err else ""
    note = (
        f"{len(missed)} of {len(done)} task motions did not reach the task pose; at their "
        f"last step they were limited by {parts}{held_part}{span}."
    )
    if any("unknown_space" in str(r.get("task_limited_by")) for r in missed):
        note += (
            "  Limited by `unknown_space`: the arm's way runs through space no frame has seen "
            'free (docs/protocol.md, "Why no shelf run reaches the task pose").'
        )
    return [note, ""]


def view_notes(rows: list[dict]) -> list[str]:
    """A report line on the runs that selected no view (``views_selected == 0``): how many,
    and how many candidates their goal plans kept (``candidates_kept``; rows written before
    that field count as "not recorded")."""
    done = [r for r in rows if r.get("views_selected") is not None]
    none = [r for r in done if int(r["views_selected"]) == 0]
    if not none:
        return []
    kept = [int(r["candidates_kept"]) for r in none if r.get("candidates_kept") is not None]
    note = f"{len(none)} of {len(done)} runs selected no view"
    if not kept:
        return [note + " (their candidates were not recorded).", ""]
    partial = f" (recorded for {len(kept)})" if len(kept) < len(none) else ""
    if any(kept):
        return [note + f": their goal plans kept {min(kept)}–{max(kept)} candidates{partial}.", ""]
    note += (
        f": their goal plans kept no candidate{partial}.  A candidate is kept only when it "
        "passes the plan's checks (an IK solution, a filtered approach that leaves the "
        "planned state, the hard rows at its end): here none did, so the comparison has no "
        'views on this scene (docs/protocol.md, "Start views around the robot").'
    )
    return [note, ""]


def write_report(run_dir: str | Path, title: str = "kinova_splat comparison") -> Path:
    """Write ``report.md`` and its plots into ``run_dir``; returns the report path."""
    run_dir = Path(run_dir)
    rows = load_results(run_dir / "results.jsonl")
    if not rows:
        raise KinovaSplatError(f"{run_dir}: no results.jsonl rows to report")
    cfg_path = run_dir / "config.json"
    config = json.loads(cfg_path.read_text()) if cfg_path.exists() else {}
    plots = {
        "Barrier signals over time": plot_step_signals(run_dir, run_dir / "signals.png", rows=rows),
        "Reconstruction quality vs frames": plot_quality_vs_frames(
            run_dir, run_dir / "psnr_vs_frames.png"
        ),
        "Camera trajectories": plot_trajectories(run_dir, run_dir / "trajectories.png", rows=rows),
    }
    lines = [f"# {title}", "", f"{len(rows)} runs; mean ± 95% CI over seeds (Student t).", ""]
    lines += [markdown_table(rows), ""]
    lines += ["## Protocol", "", markdown_table(rows, PROTOCOL_METRICS), ""]
    lines += view_notes(rows)
    lines += task_notes(rows)
    controllers = {r.get("controller") for r in rows}
    if {"splat_cbf", "safety_only"} <= controllers:
        lines += [
            "## Paired differences",
            "",
            "Both controllers of a (selector, seed) visit the same goals with the same frame "
            "budget (the goal plan); each pair's difference counts once.  Mean ± 95% CI "
            "(paired Student t) and the two-sided Wilcoxon signed-rank p-value.",
            "",
            paired_table(rows),
            "",
            "## The paper's Kinova table beside ours",
            "",
            "Paper: Isaac Sim shelf, Immediate3DGS mapping (its Table of the Kinova "
            "evaluation); ours: this run's scene and mapper, means over seeds.",
            "",
            paper_table(rows),
            "",
        ]
    extra = [("steps", "steps", 0), ("frames", "frames", 0), ("wall_s", "wall [s]", 1)]
    extra += [("plan_s", "goal plan [s]", 1), ("fisher_prior_s", "FisherRF prior [s]", 2)]
    lines += ["## Effort", "", markdown_table(rows, extra), ""]
    for name, p in plots.items():
        if p is not None:
            lines += [f"## {name}", "", f"![{name}]({p.name})", ""]
    lines += [
        "## Configuration",
        "",
        "```json",
        json.dumps(config, indent=2, default=str),
        "```",
        "",
    ]
    out = run_dir / "report.md"
    out.write_text("\n".join(lines))
    return out
