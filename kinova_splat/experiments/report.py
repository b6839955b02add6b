"""Reports of a comparison run: the paper-style table (mean ± 95% CI) and plots.

A run directory holds

* ``results.jsonl``: one JSON object per finished run (selector × controller × seed),
  appended as soon as the run ends;
* ``steps/<run_id>.csv``: the per-control-step log of that run (columns such as
  ``t, h_environment, h_self_collision, h_joint_limits, h_singularity, h_p, delta_p, xi,
  eig, solve_ms, cam_x, cam_y, cam_z``);
* ``evals/<run_id>.csv``: reconstruction quality after each planning iteration
  (``frames, psnr, ssim, depth_rmse``);
* ``config.json``: the configuration used.

:func:`write_report` turns these into ``report.md`` and PNG plots beside it.
The 95% confidence interval of a mean over ``n`` seeds is ``t_{0.975, n−1} · s / √n``
(Student t; none for a single seed).
"""

from __future__ import annotations

import csv
import json
import math
from collections import defaultdict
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
    extra = [("steps", "steps", 0), ("frames", "frames", 0), ("wall_s", "wall [s]", 1)]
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
