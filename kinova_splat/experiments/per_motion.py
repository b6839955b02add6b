"""The per-motion paired protocol (issue 27): Splat-CBF − Safety-Only, one motion at a time.

A whole-run comparison pairs two runs per seed whose maps drift apart after the first
motion, so the difference of their end PSNR mixes every motion's effect with the noise
of all that follow.  This protocol measures each motion on its own:

1. both controllers start the motion from **the same state and map** (the arm's
   configuration, the Gaussian map with its mapper state, the occupancy grid);
2. each drives toward the same goal of the shared goal plan (:func:`~.shelf.plan_goals`)
   and integrates its frames, exactly as in :meth:`~.shelf.ShelfRun.move_with_looks`;
3. both are scored on the same fixed things: the held-out views of the run (PSNR, SSIM,
   depth), the EIG of its frames over the Gaussians along the motion's straight segment
   (``path_gain``, the region is the same for both since both start from one map), the
   known-free volume it added, whether it reached the goal, and how it moved;
4. one branch's end state carries on to the next motion, alternating (Safety-Only after
   even motions, Splat-CBF after odd ones), so neither controller's map is the only one
   the other is tested on.

:func:`summarise` pools the per-motion differences over every seed and reports, per
metric, the mean ± 95 % CI, the Wilcoxon p and the **minimum detectable effect** at 5 %
two-sided and 80 % power, ``(z₀.₉₇₅ + z₀.₈) · sd / √n``.  The paper's whole-run effects
(Table "armkinova", 0.2–1.1 dB of PSNR) are effects of a whole run; a motion's is a part
of that, which the report states beside it.  Command: ``kinova-splat per-motion``.
"""

from __future__ import annotations

import copy
import json
import logging
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from kinova_splat.experiments.shelf import ShelfConfig, ShelfRun, plan_goals, task_pose
from kinova_splat.metrics import path_extent, reversal_share

log = logging.getLogger(__name__)

BRANCHES = ("safety_only", "splat_cbf")
# (key, label, digits, sign a better Splat-CBF gives)
MOTION_METRICS = [
    ("psnr", "held-out PSNR after the motion [dB]", 3, +1),
    ("ssim", "held-out SSIM after the motion", 4, +1),
    ("depth_rmse", "held-out depth RMSE [m]", 4, -1),
    ("path_gain", "EIG along the motion's segment [nats]", 0, +1),
    ("frame_gain", "EIG of the motion's frames [nats]", 0, +1),
    ("known_free_gain_m3", "known-free volume added [m³]", 5, +1),
    ("occupancy_info_nats", "occupancy information [nats]", 0, +1),
    ("reached", "goal reached", 2, +1),
    ("steps", "control steps", 1, -1),
    ("reversal_share", "reversing steps (share)", 3, -1),
]
Z_MDE = 2.8016  # z_0.975 + z_0.80 (scipy.stats.norm.ppf(0.975) + norm.ppf(0.8))


@dataclass
class Snapshot:
    """What both branches start a motion from."""

    q: np.ndarray
    mapper: Any  # an OnlineMapper (deep-copied)
    grid: dict  # OccupancyGrid.copy_state()
    look_rng: Any  # the look-at views' generator (deep-copied): both branches draw alike


def snapshot(run: ShelfRun) -> Snapshot:
    return Snapshot(
        run.env.q_ref.copy(),
        copy.deepcopy(run.mapper),
        run.grid.copy_state(),
        copy.deepcopy(run.look_rng),
    )


def restore(run: ShelfRun, snap: Snapshot, revision: int) -> None:
    """Put ``run`` in the state ``snap`` (arm at rest at its configuration, a copy of the
    map and mapper, the grid's arrays in place so the controller's reference stays, the
    look-at views' generator).  The
    grid's ``revision`` becomes ``revision`` (new to every branch: no stale cache)."""
    run.env.reset(snap.q)
    run.mapper = copy.deepcopy(snap.mapper)
    run.grid.load_state(snap.grid, revision)
    run.look_rng = copy.deepcopy(snap.look_rng)
    run.ctrl.update_map(run.mapper.gmap, run.mapper.fisher_prior)
    run.robot.update(run.env.q_ref)


def _known_free(run: ShelfRun) -> float:
    return run.grid.free_volume() if run.known_space else math.nan


def _motion(run: ShelfRun, T_goal: np.ndarray, phase: str) -> dict:
    """Run one motion on ``run`` and return its scores."""
    n_steps, n_gains, n_paths = len(run.steps), len(run.frame_gains), len(run.path_gains)
    free0 = _known_free(run)
    entropy0 = run.grid.entropy() if run.known_space else math.nan
    start = run.robot.camera_pose(run.env.q_ref)[:3, 3].tolist()
    reached = run.move_with_looks(T_goal, phase)
    steps = run.steps[n_steps:]
    q = run.evaluate(len(run.evals))
    cam = np.array([[s["cam_x"], s["cam_y"], s["cam_z"]] for s in steps]).reshape(-1, 3)
    ext = path_extent(cam) if len(cam) else np.zeros(3)
    perceiving = [s for s in steps if "h_p" in s and s.get("perceive", 1)]
    return {
        "start_cam": start,
        "end_cam": run.robot.camera_pose(run.env.q_ref)[:3, 3].tolist(),
        "reached": float(reached),
        "steps": len(steps),
        "end_error": float(steps[-1]["goal_error"]) if steps else math.nan,
        "psnr": q["psnr"],
        "ssim": q["ssim"],
        "depth_rmse": q["depth_rmse"],
        "frame_gain": float(sum(g for _, g in run.frame_gains[n_gains:])),
        "path_gain": float(sum(g for _, g in run.path_gains[n_paths:])),
        "known_free_gain_m3": _known_free(run) - free0,
        "occupancy_info_nats": entropy0 - run.grid.entropy() if run.known_space else math.nan,
        "reversal_share": reversal_share(cam, [s["phase"] for s in steps])
        if len(cam) > 2
        else math.nan,
        "extent_m3": float(np.prod(ext)),  # the camera path's bounding-box volume
        "blocked_steps": int(sum(s["blocked"] for s in steps)),
        "fallback_steps": int(sum(s["fallback"] for s in steps)),
        "contacts": int(sum(bool(s["contacts"]) for s in steps)),
        "h_p_negative_share": float(np.mean([s["h_p"] < 0 for s in perceiving]))
        if perceiving
        else math.nan,
    }


def per_motion_pairs(
    selector: str, seed: int, cfg: ShelfConfig, plan=None, branches=BRANCHES, progress=None
) -> list[dict]:
    """The per-motion rows of one seed: one row per (motion, branch) with the branch's
    scores (:func:`_motion`), ``lead`` (the branch whose end state the next motion starts
    from) and ``motion`` (its index)."""
    if plan is None:
        plan = plan_goals(selector, seed, cfg)
    runs = {b: ShelfRun(selector, b, seed, cfg) for b in branches}
    lead = runs[branches[0]]
    lead.initial_map()
    goals = [(f"view{it}.{j}", T) for it, gs in enumerate(plan.goals, 1) for j, T in enumerate(gs)]
    goals.append(("task", task_pose(lead.env, cfg.task_standoff)))
    rows = []
    for k, (phase, T) in enumerate(goals):
        snap = snapshot(lead)
        revision = max(r.grid.revision for r in runs.values()) + 1
        for b, r in runs.items():
            restore(r, snap, revision)
            score = _motion(r, np.asarray(T, float), phase)
            rows.append(
                {
                    "selector": selector,
                    "seed": int(seed),
                    "motion": k,
                    "phase": phase,
                    "controller": b,
                    "lead": branches[k % len(branches)],
                    **score,
                }
            )
            if progress is not None:
                progress(f"motion {k} {b}")
        lead = runs[branches[k % len(branches)]]
    return rows


def summarise(rows: list[dict], metrics=MOTION_METRICS, phase_prefix: str = "view") -> list[dict]:
    """Per metric: the pooled per-motion differences Splat-CBF − Safety-Only over the
    motions whose phase starts with ``phase_prefix``: n, mean, 95 % CI half-width
    (paired t), Wilcoxon p, sd and the minimum detectable effect (:data:`Z_MDE` · sd/√n)."""
    from kinova_splat.experiments.report import paired_stats

    by = {
        (r["selector"], r["seed"], r["motion"], r["controller"]): r
        for r in rows
        if str(r.get("phase", "")).startswith(phase_prefix)
    }
    out = []
    for key, label, digits, sign in metrics:
        d = []
        for sel, seed, k, c in by:
            if c != "splat_cbf" or (sel, seed, k, "safety_only") not in by:
                continue
            a, b = by[(sel, seed, k, c)].get(key), by[(sel, seed, k, "safety_only")].get(key)
            if a is None or b is None or not (np.isfinite(a) and np.isfinite(b)):
                continue
            d.append(float(a) - float(b))
        st = paired_stats(d)
        n, sd = st["n"], st["sd"]
        mde = Z_MDE * sd / math.sqrt(n) if n >= 2 else math.nan
        out.append(
            {"metric": key, "label": label, "digits": digits, "sign": sign, **st, "mde": mde}
        )
    return out


def summary_table(summary: list[dict]) -> str:
    lines = [
        "| metric | motions | Splat-CBF − Safety-Only (95 % CI) | Wilcoxon p | sd "
        "| MDE (5 %, 80 %) |",
        "|---|---|---|---|---|---|",
    ]
    for s in summary:
        dg = s["digits"]
        lines.append(
            f"| {s['label']} | {s['n']} | {s['mean']:+.{dg}f} ± {s['half']:.{dg}f} | "
            f"{s['p']:.3g} | {s['sd']:.{dg}f} | {s['mde']:.{dg}f} |"
        )
    return "\n".join(lines)


def write_summary(out: Path, rows: list[dict]) -> Path:
    """``per_motion.md`` in ``out``: the pooled table, the number of motions and seeds,
    and the minimum detectable PSNR effect beside the paper's whole-run effects."""
    summary = summarise(rows)
    seeds = sorted({r["seed"] for r in rows})
    views = {(r["seed"], r["motion"]) for r in rows if str(r["phase"]).startswith("view")}
    per_run = len(views) / max(1, len(seeds))
    psnr = next(s for s in summary if s["metric"] == "psnr")
    task = [r for r in rows if r["phase"] == "task"]
    lines = [
        "# Per-motion paired protocol: Splat-CBF − Safety-Only",
        "",
        f"{len(views)} view motions over {len(seeds)} seeds ({per_run:.1f} per run); at each "
        "motion both controllers start from the same state and map; their frames are "
        "scored on the same held-out views and the same path region; the branches "
        "carry on alternately (kinova_splat/experiments/per_motion.py).",
        "",
        summary_table(summary),
        "",
        f"Minimum detectable PSNR effect of one motion: {psnr['mde']:.3f} dB "
        f"(a whole run of {per_run:.1f} view motions, if the effects add: "
        f"{psnr['mde'] * per_run:.2f} dB); the paper's whole-run Splat-CBF − Safety-Only "
        "PSNR: +0.18 to +1.07 dB (Table armkinova).",
        "",
        "Task motions (from the same state): reached "
        + ", ".join(
            f"{c} {sum(r['reached'] for r in task if r['controller'] == c):.0f}/"
            f"{sum(r['controller'] == c for r in task)}"
            for c in BRANCHES
        )
        + "; steps "
        + ", ".join(
            f"{c} {np.mean([r['steps'] for r in task if r['controller'] == c]):.1f}"
            for c in BRANCHES
            if any(r["controller"] == c for r in task)
        )
        + ".",
    ]
    path = Path(out) / "per_motion.md"
    path.write_text("\n".join(lines) + "\n")
    (Path(out) / "per_motion_summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    return path
