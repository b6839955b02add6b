"""The active-perception navigation experiments (paper §IV-B, §IV-C, §IV-D) as grids of
episodes (:func:`~kinova_splat.nav.perception_nav.run_episode`), their files and reports.

Commands (``kinova-splat nav-perception``, ``nav-ablation``, ``nav-ackermann``) each run one
grid of (arm, seed) episodes into an output folder:

* ``results.jsonl``: one row per episode (:data:`~kinova_splat.nav.perception_nav.
  ROW_FIELDS`), appended and flushed as each episode ends, so an interruption loses
  only the episodes in flight; ``--resume`` skips the (robot, arm, seed) already there
  (a second run into the same folder without it refuses);
* ``steps/<robot>_<arm>_s<seed>.csv``: the per-step log of each episode
  (:data:`~kinova_splat.nav.perception_nav.STEP_FIELDS`) and ``routes/...json`` its
  replanned routes;
* ``report.md``: per arm, the mean over seeds with its 95 % confidence interval (Student
  t) of every metric, the paper's values beside them, and the figures:
  ``trajectories.png`` (each arm's path over the scene's ground-truth occupancy, coloured
  by ``δ_p > 0``: the paper's figure ``fig:exp2explain``), ``uncertainty.png`` (the map's
  uncertainty reduction and coverage over time per arm: the insets of
  ``fig:slack_weight_comparison``) and ``barriers.png`` (``h_s``, ``h_p``, ``δ_p``, ``ξ``
  over time: ``fig:ackermann_hs``).  Figures are named by their LaTeX labels.

Episodes run in worker processes (``jobs``; ``forkserver`` start, one numba thread each),
each finished episode is recorded by the parent as it arrives.
"""

from __future__ import annotations

import csv
import json
import math
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import asdict, replace
from pathlib import Path
from typing import Any

import numpy as np

from kinova_splat.errors import ConfigError
from kinova_splat.nav.perception_nav import STEP_FIELDS, GroundNavConfig, run_episode
from kinova_splat.nav.safety_nav import _init_worker  # one numba thread per worker
from kinova_splat.results import append_result, load_results

# the paper's published values (§IV-B text and fig:exp2explain, §IV-C text,
# tab:ackermann_results); measured in the paper's own environments (InteriorGS for §IV-B/C,
# a physical Ackermann robot for §IV-D), not in this toolkit's scenes
PAPER_PERCEPTION: dict[str, dict[str, float]] = {
    "splat_cbf": dict(
        time_to_goal=74.0,
        path_length=16.6,
        mean_speed=0.212,
        mean_h_s=0.724,
        mean_h_p=0.005,
        delta_p_zero_share=0.41,
    ),
    "caap": dict(time_to_goal=82.0, path_length=16.9, mean_h_p=-0.275, delta_p_zero_share=0.33),
    "passive": dict(time_to_goal=103.0, path_length=16.4),
}
PAPER_ABLATION: dict[
    str, float | None
] = {  # time to goal [s]; the hard constraint fails to reach the goal
    "hard": None,
    "fixed_0.05": 308.0,
    "fixed_0.25": 75.0,
    "fixed_0.5": 130.0,
    "fixed_2": 342.0,
    "splat_cbf": 68.0,
}
PAPER_ACKERMANN: dict[str, Any] = dict(
    path_length=28.2,
    route_reference=24.8,
    min_h_s=0.046,
    mean_h_s=0.492,
    compute_s=30.1,
    conflict_share=0.242,
    xi=(0.02, 0.36, 0.49),
    coverage=0.91,
)
ABLATION_WEIGHTS = (0.05, 0.25, 0.5, 2.0)

_METRICS = (
    ("reached", "reached [%]", 100.0),
    ("time_to_goal", "time to goal [s]", 1.0),
    ("path_length", "path [m]", 1.0),
    ("mean_speed", "mean speed [m/s]", 1.0),
    ("mean_h_s", "mean h_s [m]", 1.0),
    ("min_h_s", "min h_s [m]", 1.0),
    ("mean_h_p", "mean h_p", 1.0),
    ("delta_p_zero_share", "δ_p = 0 [% of steps]", 100.0),
    ("uncertainty_reduction_share", "uncertainty reduction [%]", 100.0),
    ("coverage", "coverage [%]", 100.0),
    ("contacts", "contact steps", 1.0),
    ("fallbacks", "fallback steps", 1.0),
    ("escapes", "deadlock escapes", 1.0),
    ("compute_s", "computation [s]", 1.0),
    ("online_s", "online total [s]", 1.0),
    ("wall_s", "wall [s]", 1.0),
)


# ---------------------------------------------------------------------------- grids
def perception_grid(methods, seeds, quick: bool = False, **overrides) -> list[GroundNavConfig]:
    """§IV-B: every method on the unicycle, one episode per seed."""
    return [
        _quick(GroundNavConfig(method=m, seed=s, **overrides), quick)
        for m in methods
        for s in seeds
    ]


def ablation_grid(seeds, quick: bool = False, weights=ABLATION_WEIGHTS, **overrides):
    """§IV-C: Splat-CBF with the adaptive slack, each fixed ``w_p`` and the hard row.  The
    step budget is 5 × the ground-truth route's travel time (the paper's slowest fixed
    weight took 342 s against 68 s adaptive: the default 3× would cut such runs short)."""
    arms: list[dict[str, Any]] = [dict(slack="adaptive")]
    arms += [dict(slack="fixed", w_p=float(w)) for w in weights]
    arms += [dict(slack="hard")]
    overrides = {"budget_factor": ABLATION_BUDGET, **overrides}
    return [
        _quick(GroundNavConfig(method="splat_cbf", seed=s, **a, **overrides), quick)
        for a in arms
        for s in seeds
    ]


ABLATION_BUDGET = 5.0


def ackermann_grid(seeds, quick: bool = False, **overrides) -> list[GroundNavConfig]:
    """§IV-D: Splat-CBF on the kinematic bicycle (second-order safety row)."""
    return [
        _quick(GroundNavConfig(robot="bicycle", method="splat_cbf", seed=s, **overrides), quick)
        for s in seeds
    ]


QUICK_STEPS = 60


def _quick(cfg: GroundNavConfig, quick: bool) -> GroundNavConfig:
    """``--quick``: at most :data:`QUICK_STEPS` steps (fewer when ``--max-steps`` says so)."""
    if not quick:
        return cfg
    cap = QUICK_STEPS if cfg.max_steps is None else min(QUICK_STEPS, cfg.max_steps)
    return replace(cfg, max_steps=cap)


# ---------------------------------------------------------------------------- running
def _tag(row_or_cfg) -> str:
    if isinstance(row_or_cfg, dict):
        robot, arm, seed = row_or_cfg["robot"], row_or_cfg["arm"], row_or_cfg["seed"]
    else:
        robot, arm, seed = row_or_cfg.robot, row_or_cfg.arm, row_or_cfg.seed
    return f"{robot}_{arm}_s{int(seed)}"


def _key(row_or_cfg) -> tuple:
    """What makes two episodes the same for ``--resume``: robot, arm, seed and step cap
    (a ``--quick`` episode is not the full one)."""
    if isinstance(row_or_cfg, dict):
        cap = row_or_cfg.get("max_steps")
    else:
        cap = row_or_cfg.max_steps
    return (_tag(row_or_cfg), None if cap is None else int(cap))


def _task(fields: dict):
    cfg = GroundNavConfig(**fields)
    ep = run_episode(cfg)
    return ep.row, ep.steps, ep.routes


def write_steps(path: Path, steps: list[dict]) -> None:
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(STEP_FIELDS))
        w.writeheader()
        for s in steps:
            w.writerow(s)


def read_steps(path: Path) -> dict[str, np.ndarray]:
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    out = {}
    for k in STEP_FIELDS:
        vals = [r[k] for r in rows]
        if k == "fallback":
            out[k] = np.array([v == "True" for v in vals])
        else:
            out[k] = np.array([float(v) for v in vals])
    return out


def run_grid(
    configs: list[GroundNavConfig],
    out,
    kind: str,
    resume: bool = False,
    jobs: int = 1,
    progress: bool = True,
) -> Path:
    """Run every episode of ``configs`` into ``out`` (module docstring) and write the
    report of ``kind`` (``"perception"``, ``"ablation"`` or ``"ackermann"``)."""
    from tqdm import tqdm

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    res_path = out / "results.jsonl"
    if res_path.exists() and not resume:
        raise ConfigError(f"{res_path} exists: pass --resume to continue it or choose --out")
    old = load_results(res_path)
    scenes = {str(r.get("scene", "indoor")) for r in old} | {c.scene for c in configs}
    if len(scenes) > 1:
        raise ConfigError(
            f"{out} holds episodes of scene(s) {sorted(scenes - {configs[0].scene})}: one "
            "folder per scene (choose another --out)"
        )
    done = {_key(r) for r in old}
    todo = [c for c in configs if _key(c) not in done]
    (out / "config.json").write_text(
        json.dumps(dict(kind=kind, episodes=[asdict(c) for c in configs]), indent=1, default=str)
    )
    (out / "steps").mkdir(exist_ok=True)
    (out / "routes").mkdir(exist_ok=True)

    def record(value) -> None:
        row, steps, routes = value
        write_steps(out / "steps" / f"{_tag(row)}.csv", steps)
        (out / "routes" / f"{_tag(row)}.json").write_text(json.dumps(routes))
        append_result(res_path, row)

    bar = tqdm(total=len(todo), desc=f"nav-{kind} episodes", unit="ep", disable=not progress)
    try:
        if jobs <= 1:
            for c in todo:
                bar.set_postfix_str(_tag(c))
                record(_task(asdict(c)))
                bar.update()
        else:
            import multiprocessing as mp

            ctx = mp.get_context("forkserver")
            with ProcessPoolExecutor(jobs, mp_context=ctx, initializer=_init_worker) as ex:
                futs = [ex.submit(_task, asdict(c)) for c in todo]
                for f in as_completed(futs):
                    record(f.result())
                    bar.update()
    finally:
        bar.close()
    write_report(out, kind)
    return out


# ---------------------------------------------------------------------------- report
def mean_ci(values) -> tuple[float, float, int]:
    """Mean and the half-width of its 95 % Student-t confidence interval over the finite
    values (nan half-width for fewer than two)."""
    from scipy import stats

    v = np.asarray([x for x in values if x is not None and np.isfinite(x)], float)
    if v.size == 0:
        return math.nan, math.nan, 0
    if v.size == 1:
        return float(v[0]), math.nan, 1
    half = float(stats.t.ppf(0.975, v.size - 1) * v.std(ddof=1) / math.sqrt(v.size))
    return float(v.mean()), half, int(v.size)


def _fmt(m: float, h: float, n: int, scale: float) -> str:
    if not np.isfinite(m):
        return "–"
    digits = 3 if abs(m * scale) < 10 else 1
    s = f"{m * scale:.{digits}f}"
    if np.isfinite(h):
        s += f" ± {h * scale:.{digits}f}"
    return s


def _num(v) -> float:
    """A row's value as a float (None, NaN in the file, is NaN)."""
    return math.nan if v is None else float(v)


def summarize(rows: list[dict]) -> dict[str, dict[str, tuple[float, float, int]]]:
    """``{arm: {metric: (mean, ci half-width, n)}}``; ``n_seeds`` per arm under ``"n"``."""
    arms: dict[str, list[dict]] = {}
    for r in rows:
        arms.setdefault(r["arm"], []).append(r)
    out = {}
    for arm, rs in arms.items():
        # the online total: control steps, frames and planner (derived, not stored)
        online = [sum(_num(r.get(k)) for k in ("compute_s", "mapping_s", "plan_s")) for r in rs]
        cell = {
            k: mean_ci([_num(r.get(k)) for r in rs])
            for k, _, _ in _METRICS
            if k not in ("reached", "online_s")
        }
        cell["online_s"] = mean_ci(online)
        cell["reached"] = mean_ci([1.0 if r["reached"] else 0.0 for r in rs])
        cell["n"] = (float(len(rs)), math.nan, len(rs))
        out[arm] = cell
    return out


def _paper_cell(kind: str, arm: str, metric: str) -> str:
    if kind == "perception":
        v = PAPER_PERCEPTION.get(arm, {}).get(metric)
    elif kind == "ablation":
        if metric != "time_to_goal":
            return ""
        if arm not in PAPER_ABLATION:
            return ""
        v = PAPER_ABLATION[arm]
        if v is None:
            return "fails"
    else:
        v = {
            "path_length": PAPER_ACKERMANN["path_length"],
            "min_h_s": PAPER_ACKERMANN["min_h_s"],
            "mean_h_s": PAPER_ACKERMANN["mean_h_s"],
            "online_s": PAPER_ACKERMANN["compute_s"],
            "coverage": PAPER_ACKERMANN["coverage"],
            "delta_p_zero_share": 1.0 - PAPER_ACKERMANN["conflict_share"],
        }.get(metric)
    if v is None:
        return ""
    pct = metric in ("delta_p_zero_share", "coverage")
    return f"{100 * v:.0f} %" if pct else f"{v:g}"


ARM_ORDER = (
    "splat_cbf",
    "caap",
    "passive",
    "fixed_0.05",
    "fixed_0.25",
    "fixed_0.5",
    "fixed_2",
    "hard",
)


def _arms(rows) -> list[str]:
    """The arms of ``rows`` in the report's order."""
    return sorted({r["arm"] for r in rows}, key=_arm_rank)


def _arm_rank(arm: str) -> int:
    return ARM_ORDER.index(arm) if arm in ARM_ORDER else len(ARM_ORDER)


def write_report(out, kind: str) -> Path:
    """``report.md`` with the table and the figures of the rows in ``out``."""
    out = Path(out)
    rows = load_results(out / "results.jsonl")
    summ = summarize(rows)
    arms = sorted(summ, key=_arm_rank)
    title = {
        "perception": "Active-perception navigation of the unicycle (paper §IV-B)",
        "ablation": "Perception-slack ablation (paper §IV-C)",
        "ackermann": "Ackermann (kinematic bicycle) platform (paper §IV-D)",
    }[kind]
    lines = [f"# {title}", ""]
    scenes = sorted({str(r.get("scene", "indoor")) for r in rows})
    lines.append(
        f"Scene: {', '.join(scenes) or 'indoor'}; {len(rows)} episodes. Each cell: mean over "
        "seeds ± the half-width of its 95 % Student-t interval; time to goal over the "
        "episodes that reached it (their number in the cell). Paper values in parentheses, "
        "measured in the paper's own scenes (InteriorGS; a physical Ackermann robot). "
        "Computation: the control steps (barriers + QP); online total: with the frames "
        "(render, mapping, occupancy) and the planner. CAAP's h_p is its spatial row's "
        "value (not an EIG ratio)."
    )
    lines.append("")
    header = "| metric | " + " | ".join(f"{a} (n={summ[a]['n'][2]})" for a in arms) + " |"
    lines += [header, "|" + "---|" * (len(arms) + 1)]
    for key, label, scale in _METRICS:
        cells = []
        for a in arms:
            m, h, n = summ[a][key]
            s = _fmt(m, h, n, scale)
            if key == "time_to_goal":
                s += f" [{n}/{summ[a]['n'][2]}]"
            p = _paper_cell(kind, a, key)
            cells.append(f"{s} ({p})" if p else s)
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    if kind == "ackermann":
        xi_min = mean_ci([_num(r.get("xi_min")) for r in rows])
        xi_mean = mean_ci([_num(r.get("xi_mean")) for r in rows])
        xi_max = mean_ci([_num(r.get("xi_max")) for r in rows])
        p = PAPER_ACKERMANN["xi"]
        lines += [
            "",
            f"Adaptive weight ξ: min {_fmt(*xi_min, 1.0)}, mean {_fmt(*xi_mean, 1.0)}, "
            f"max {_fmt(*xi_max, 1.0)} "
            f"(paper min/mean/max {p[0]}/{p[1]}/{p[2]}, on its own weight scale). "
            f"Reference (ground-truth A*) route: {np.mean([r['route_gt'] for r in rows]):.1f} m "
            f"(paper {PAPER_ACKERMANN['route_reference']} m nominal).",
        ]
    lines.append("")
    fig = plot_trajectories(out, rows)
    if fig is not None:
        lines.append(f"![trajectories]({fig.name})")
    fig2 = plot_uncertainty(out, rows)
    if fig2 is not None:
        lines.append(f"![uncertainty]({fig2.name})")
    fig3 = plot_barriers(out, rows)
    if fig3 is not None:
        lines.append(f"![barriers]({fig3.name})")
    path = out / "report.md"
    path.write_text("\n".join(lines) + "\n")
    return path


def _gt_background(scene: str, voxel: float):
    """The scene's ground-truth occupied cells as an image and its extent (None for a scene
    without MJCF geometry): computed once per figure."""
    from kinova_splat.errors import SceneFormatError
    from kinova_splat.nav.astar import GroundTruthOccupancy
    from kinova_splat.nav.perception_nav import _scene_path
    from kinova_splat.splat.mapping.occupancy import OCCUPIED

    try:
        gt = GroundTruthOccupancy(_scene_path(scene), resolution=voxel)
    except SceneFormatError:
        return None
    occ, res, org = gt.layout
    nx, ny = occ.shape
    return (occ == OCCUPIED).T, (org[0], org[0] + nx * res, org[1], org[1] + ny * res)


def plot_trajectories(out: Path, rows: list[dict]) -> Path | None:
    """One panel per arm: the seed-0 (or first) path over the ground truth, red where the
    perception row was relaxed (δ_p > 0), green where it was not (grey without one)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    arms = _arms(rows)
    if not arms:
        return None
    fig, axes = plt.subplots(1, len(arms), figsize=(4.2 * len(arms), 3.4), squeeze=False)
    background = _gt_background(str(rows[0].get("scene", "indoor")), 0.05)  # one scene
    for ax, arm in zip(axes[0], arms):
        rs = sorted([r for r in rows if r["arm"] == arm], key=lambda r: r["seed"])
        r = rs[0]
        if background is not None:
            img, ext = background
            ax.imshow(img, origin="lower", extent=ext, cmap="Greys", alpha=0.6)
        st = read_steps(out / "steps" / f"{_tag(r)}.csv")
        x, y, d = st["x"], st["y"], st["delta_p"]
        col = np.where(~np.isfinite(d), "0.4", np.where(d > 1e-9, "tab:red", "tab:green"))
        ax.scatter(x, y, c=list(col), s=3, linewidths=0)
        ax.plot(x[:1], y[:1], "ko", ms=4)
        verdict = f"{r['time_to_goal']:.0f} s" if r["reached"] else "not reached"
        ax.set_title(f"{arm} (seed {r['seed']}): {verdict}", fontsize=9)
        ax.set_aspect("equal")
        ax.tick_params(labelsize=7)
    fig.suptitle("paths: green δ_p = 0, red δ_p > 0 (perception relaxed), grey: no row", fontsize=9)
    fig.tight_layout()
    path = out / "trajectories.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_barriers(out: Path, rows: list[dict]) -> Path | None:
    """``h_s``, ``h_p``, ``δ_p`` and ``ξ`` over time of the first seed of each arm (the
    paper's fig:ackermann_hs): where safety and perception conflict."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    arms = _arms(rows)
    if not arms:
        return None
    fig, axes = plt.subplots(4, 1, figsize=(9, 7.5), sharex=True)
    labels = ("h_s [m]", "h_p", "δ_p", "ξ")
    for arm in arms:
        r = sorted((r for r in rows if r["arm"] == arm), key=lambda r: r["seed"])[0]
        st = read_steps(out / "steps" / f"{_tag(r)}.csv")
        for ax, key in zip(axes, ("h_s", "h_p", "delta_p", "xi")):
            if np.isfinite(st[key]).any():
                ax.plot(st["t"], st[key], lw=0.8, label=arm)
    for ax, lab in zip(axes, labels):
        ax.set_ylabel(lab, fontsize=8)
        ax.grid(alpha=0.3)
        ax.tick_params(labelsize=7)
    axes[0].legend(fontsize=7, ncol=len(arms))
    axes[-1].set_xlabel("t [s]")
    fig.tight_layout()
    path = out / "barriers.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _mean_curve(grid, curves) -> np.ndarray:
    """Mean over episodes of curves ``(t, y)`` on ``grid`` (each held at its last value)."""
    return np.mean([np.interp(grid, t, y, right=y[-1]) for t, y in curves], axis=0)


def plot_uncertainty(out: Path, rows: list[dict]) -> Path | None:
    """Uncertainty reduction (share of the initial occupancy entropy) and coverage over
    time, mean over seeds per arm (the insets of the paper's fig:slack_weight_comparison
    show the uncertainty reduction)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    arms = _arms(rows)
    if not arms:
        return None
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(9, 3.3))
    for arm in arms:
        curves_u, curves_c, t_max = [], [], 0.0
        for r in (r for r in rows if r["arm"] == arm):
            st = read_steps(out / "steps" / f"{_tag(r)}.csv")
            if st["t"].size == 0:
                continue
            H0 = st["entropy"][-1] + r["uncertainty_reduction"]  # before the first frame
            curves_u.append((st["t"], (H0 - st["entropy"]) / H0))
            curves_c.append((st["t"], st["coverage"]))
            t_max = max(t_max, float(st["t"][-1]))
        if not curves_u:
            continue
        grid = np.linspace(0.0, t_max, 200)
        a1.plot(grid, 100 * _mean_curve(grid, curves_u), label=arm)
        a2.plot(grid, 100 * _mean_curve(grid, curves_c), label=arm)
    a1.set_xlabel("t [s]")
    a1.set_ylabel("uncertainty reduction [% of initial entropy]")
    a2.set_xlabel("t [s]")
    a2.set_ylabel("map coverage [%]")
    a1.legend(fontsize=7)
    for a in (a1, a2):
        a.grid(alpha=0.3)
        a.tick_params(labelsize=7)
    fig.tight_layout()
    path = out / "uncertainty.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


__all__ = [
    "ABLATION_WEIGHTS",
    "PAPER_ABLATION",
    "PAPER_ACKERMANN",
    "PAPER_PERCEPTION",
    "ablation_grid",
    "ackermann_grid",
    "mean_ci",
    "perception_grid",
    "read_steps",
    "run_grid",
    "summarize",
    "write_report",
]
