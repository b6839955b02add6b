"""One shelf-protocol run with the exploration options of issue 27, and what held the arm.

    python tools/arm_exploration.py --seed 0                      # today's defaults
    python tools/arm_exploration.py --seed 0 --unknown-mode per_sphere
    python tools/arm_exploration.py --occupancy-weight 0.5 --looks 2 \
        --scene scenes/test/side_wall.xml
    python tools/arm_exploration.py --seed 0 --out run.json       # the row, the steps, a trace
    python tools/arm_exploration.py --seed 0 --probe-task 150     # can the task pose be held?

Prints the run's row (views, task, reversal share, camera extent, known-free volume, ...),
the medians of the occupancy term, the four moving spheres nearest to unknown space at the
end (with the angle of their nearest boundary cell from the optical axis), and every
look-at view the protocol planned.  ``--out`` also writes, per control step, the
unknown-space row's nearest sphere, the gap to the next one and the row's gradient (the
trace behind docs/barriers.md, "Per-sphere rows").
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from kinova_splat.cbf.barriers.unknown_space import MODES
from kinova_splat.cbf.interface import StepContext
from kinova_splat.config import apply_overrides
from kinova_splat.experiments.shelf import ShelfConfig, ShelfRun, plan_goals, quick_config

KEYS = (
    "psnr",
    "views_reached",
    "views_selected",
    "task_reached",
    "task_end_error",
    "task_limited_by",
    "reversal_share",
    "camera_extent_x",
    "camera_extent_y",
    "camera_extent_z",
    "known_free_m3",
    "blocked_steps",
    "blocked_unknown_steps",
    "stalled_motions",
    "fallback_steps",
    "contacts",
    "steps",
    "frames",
    "look_views",
    "look_reached",
    "look_frames",
    "self_filter_skipped",
)


def configure(a) -> ShelfConfig:
    if a.quick:  # the smoke size of tests/experiments/test_paired.py
        cfg = quick_config() if a.scene is None else quick_config(a.scene)
        cfg.heldout_views = 2
    else:
        cfg = ShelfConfig() if a.scene is None else ShelfConfig(scene=a.scene)
    cfg.look_attempts = a.looks
    if a.start_clearance is not None:
        cfg.start_clearance = a.start_clearance
    cfg.self_filter = not a.no_self_filter
    if a.start_views is not None:
        cfg.n_start_views = a.start_views
    for specs in cfg.barriers.values():
        for sp in specs:
            if sp.name == "unknown_space":
                if a.unknown_mode is not None:  # a mode replaces the default row's parameters
                    sp.params = {"mode": a.unknown_mode}
                if a.unknown_k is not None:
                    sp.params = dict(sp.params or {}, nearest_k=a.unknown_k)
            if sp.name == "perception":
                sp.params = dict(sp.params or {}, occupancy_weight=a.occupancy_weight)
                if a.threshold_mode is not None:
                    sp.params["info_threshold_mode"] = a.threshold_mode
    # the run configuration's own overrides (typed, checked: docs/configuration.md)
    overrides = [f"filter.{kv}" for kv in a.filter]
    overrides += [f"barriers.splat_cbf.perception.{kv}" for kv in a.perception]
    return apply_overrides(cfg, [*overrides, *a.set])


def churn(steps: list[dict]) -> None:
    """How much the perception row's reference moves from one step to the next (the goal
    mode's I_ref is the goal view's EIG over the mask that follows the command) and how
    often h_p changes sign: the perception row's share of a chatter."""
    ref = np.array([s.get("eig_ref", np.nan) for s in steps], float)
    hp = np.array([s.get("h_p", np.nan) for s in steps], float)
    ok = np.isfinite(ref[1:]) & np.isfinite(ref[:-1]) & (ref[:-1] > 0)
    jump = np.abs(np.diff(ref))[ok] / ref[:-1][ok]
    both = np.isfinite(hp[1:]) & np.isfinite(hp[:-1])
    flips = int(np.sum(np.sign(hp[1:][both]) != np.sign(hp[:-1][both])))
    if jump.size:
        print(
            f"perception row: I_ref step change median {100 * np.median(jump):.1f} %, "
            f"p90 {100 * np.quantile(jump, 0.9):.1f} %; h_p sign flips {flips} of "
            f"{int(both.sum())} steps"
        )


def what_held(run: ShelfRun) -> None:
    robot, env = run.robot, run.env
    bar = run.ctrl.barrier("unknown_space")
    v = bar.compute(StepContext.at(robot, env.q_ref, None, run.ctrl.world))
    sm = v.info.per_sphere_min
    order = np.argsort(sm)[:4]
    P = robot.sphere_centers()[bar._moving]
    bodies = np.asarray(robot.spheres.body)[bar._moving]
    T = robot.camera_pose()
    _, c = bar.cells.nearest(P[order])
    for k, o in enumerate(order):
        d = c[k] - T[:3, 3]
        ang = np.degrees(np.arccos(np.clip(d @ T[:3, 2] / np.linalg.norm(d), -1.0, 1.0)))
        print(
            f"sphere {o} (body {bodies[o]}): clearance {sm[o]:.4f} m, nearest unknown cell "
            f"{np.round(c[k], 3)}, {ang:.0f} deg from the optical axis, {np.linalg.norm(d):.2f} m"
        )


def probe_task(run: ShelfRun, cfg: ShelfConfig, n: int) -> None:
    """Is the task pose reachable inside the known-free space at the end of the run?  IK of
    the task camera pose from the run's last configuration, ``home`` and ``n`` seeded
    random configurations; for each solution the unknown-space row's smallest value there
    (> 0: every sphere in known-free space) and the true clearance."""
    from kinova_splat.experiments.evaluation import true_clearance
    from kinova_splat.experiments.shelf import task_pose
    from kinova_splat.nbv.candidates import solve_camera_ik

    robot, env = run.robot, run.env
    bar = run.ctrl.barrier("unknown_space")
    q_end = env.q_ref.copy()
    T = task_pose(env, cfg.task_standoff)
    rng = np.random.default_rng(0)
    seeds = [q_end, robot.configuration("home")]
    seeds += [robot.random_configuration(rng) for _ in range(n)]
    found = []
    for s in seeds:
        q = solve_camera_ik(robot, T, [s])
        if q is None:
            continue
        v = bar.compute(StepContext.at(robot, q, None, run.ctrl.world))
        h = float(np.min(v.h[v.valid])) if v.valid.any() else float("inf")
        env.reset(q)
        found.append((h, true_clearance(env), bool(env.contacts())))
    env.reset(q_end)
    inside = sum(h > 0 and not c for h, _, c in found)
    best = max((h for h, _, c in found if not c), default=float("nan"))
    print(
        f"task-pose IK: {len(found)} solutions of {len(seeds)} seeds, {inside} with every "
        f"sphere in known-free space and no contact; best unknown-space h {best:+.4f} m"
    )


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--selector", default="random")
    p.add_argument("--controller", default="splat_cbf")
    p.add_argument("--scene", default=None)
    p.add_argument("--quick", action="store_true", help="quick_config (1 iteration, 80x60)")
    p.add_argument(
        "--unknown-mode", default=None, choices=MODES, help="default: the controllers' default row"
    )
    p.add_argument("--unknown-k", type=int, default=None, help="nearest_k (mode nearest)")
    p.add_argument(
        "--threshold-mode", default=None, help="the perception row's info_threshold_mode"
    )
    p.add_argument("--occupancy-weight", type=float, default=0.0)
    p.add_argument(
        "--perception",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="a PerceptionConfig field of the Splat-CBF row (repeatable), e.g. mask_band=0.05",
    )
    p.add_argument("--looks", type=int, default=0)
    p.add_argument("--no-self-filter", action="store_true")
    p.add_argument("--start-views", type=int, default=None, help="n_start_views (default 6)")
    p.add_argument("--start-clearance", type=float, default=None, help="[m] (default 0.06)")
    p.add_argument(
        "--filter",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="a FilterConfig field (repeatable), e.g. soft_trust=true",
    )
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="any run-configuration field, as kinova-splat compare --set (applied last)",
    )
    p.add_argument(
        "--probe-task", type=int, default=0, help="IK probe of the task pose from N random seeds"
    )
    p.add_argument("--out", default=None)
    a = p.parse_args(argv)
    cfg = configure(a)
    from kinova_splat.cbf.barriers import unknown_space as us

    trace: list = []
    compute = us.UnknownSpaceBarrier.compute

    def traced(self, ctx):
        v = compute(self, ctx)
        sm = np.asarray(v.info.per_sphere_min)
        o = np.argsort(sm)
        gap = float(sm[o[1]] - sm[o[0]]) if len(o) > 1 else float("inf")
        trace.append((int(o[0]), gap, np.asarray(v.grad).sum(axis=0).tolist()))
        return v

    t0 = time.time()
    plan = plan_goals(a.selector, a.seed, cfg)
    us.UnknownSpaceBarrier.compute = traced
    try:
        run = ShelfRun(a.selector, a.controller, a.seed, cfg)
        row = run.run(plan=plan)
    finally:
        us.UnknownSpaceBarrier.compute = compute
    print(json.dumps({k: row[k] for k in KEYS}))
    occ = [s["occ_info"] for s in run.steps if np.isfinite(s.get("occ_info", np.nan))]
    print(
        f"occupancy term: median I_occ {np.median(occ) if occ else float('nan'):.2f} nats; "
        f"wall {time.time() - t0:.1f} s"
    )
    churn(run.steps)
    what_held(run)
    if a.probe_task:
        probe_task(run, cfg, a.probe_task)
    for lk in run.looks:
        print("look-at", {k: v for k, v in lk.items() if k != "blocking"})
    if a.out:
        with open(a.out, "w") as f:
            json.dump({"row": row, "steps": run.steps, "trace": trace}, f, default=float)


if __name__ == "__main__":
    main()
