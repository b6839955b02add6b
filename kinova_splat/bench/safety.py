"""Benchmark suite ``safety``: the safety filter on ground-truth Gaussian maps of the shelf.

Cases (medians over ≥ 200 steps after warm-up, cycling through seeded states recorded
along filtered episodes toward targets inside / behind / through the shelf):

* ``safety_step``: one full :meth:`SafetyFilter.solve` (kinematics, joint-limit,
  self-collision, singularity and composite environment barriers, QP) at 1e4, 1e5, 5e5
  Gaussians;
* ``per_gaussian_step``: the same with the per-Gaussian baseline instead of the composite
  barrier (one row per nearby pair);
* ``qp_solve``: the proxsuite update + solve alone (5e5 map problems);
* ``panda_safety_step``: the same filter on the Franka Panda (21 spheres) at the shelf;
* ``no_env_step``: the same filter without any scene barrier (joint limits,
  self-collision, singularity, QP): the fixed cost both scene-barrier designs share;
* ``safety_step_all``: every hard row of the default lists plus ``unknown_space`` (joint
  limits, self-collision, singularity, environment, half-space, unknown space) at 5e5
  Gaussians, the occupancy grid observed from three derived start views of the shelf with
  the robot's start volume known free, at states of episodes filtered by those rows from
  ``home`` (so the arm stays in the known-free space, as in a run); ``unknown_space_compute``:
  that row's own :meth:`~kinova_splat.cbf.barrier.Barrier.compute` at the same states;
  ``safety_step_all_nearest`` and ``unknown_space_nearest_compute``: the same with the
  unknown-space row in ``mode="nearest"`` (a row per sphere, exact clearance to the cubes);
  ``safety_step_all_nearest3``: the same with ``nearest_k=3`` (three rows a sphere);
  ``safety_step_all_full_check``: the same filter whose next-state check computes every
  checked row in full at ``q + u·dt`` (``FilterConfig.next_state_bounds = False``: no
  next-value bounds, gradients included), the baseline of the ratio
  ``safety_step_all_over_full_check``;
* ``free_space_speed`` (a figure, not a timing): filtered episodes with a nominal asking for
  the full joint speeds (ground-truth map, the default filter: adaptive speed, next-state
  check): the median over free-space steps (true clearance ≥ 0.10 m, nominal at ≥ 99 % of
  some joint's limit) of ``max_i |u_i| / v_max,i``, and the minimum hard ``h`` over the
  episodes.

Ratios: ``unknown_space_share`` (``unknown_space_compute`` over ``safety_step_all``),
``nearest_over_composite_compute`` and ``safety_step_all_nearest_over_composite`` (the
nearest-boundary rows against the composite row, the row alone and whole steps),
``safety_step_all_nearest3_over_composite`` (the three-cube rows, whole steps),
``per_gaussian_over_composite`` (at 1e5, whole steps), ``safety_step_5e5_over_1e4``
(growth) and ``per_gaussian_env_over_composite_env`` (at 1e5: the scene barrier's own
share of a step, ``(step − no_env_step)``, per-Gaussian over composite).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from kinova_splat.bench import Result, Suite, time_call
from kinova_splat.cbf import (
    BarrierSpec,
    FilterConfig,
    MapView,
    QPProblem,
    SafetyFilter,
    build_barriers,
)
from kinova_splat.cbf.nominal import NominalController
from kinova_splat.robot.model import RobotModel
from kinova_splat.sim.ground_truth import sample_scene_gaussians
from kinova_splat.sim.shelf_env import ShelfEnv

SIZES = (10_000, 100_000, 500_000)
ARM_ROWS = ("joint_limits", "self_collision", "singularity")  # the fixed-cost hard rows


def safety_filter(robot, gmap=None, scene_barrier: str | None = "environment") -> SafetyFilter:
    """The hard rows of the arm and (with a map) one scene barrier, over ``gmap``."""
    names = ARM_ROWS + ((scene_barrier,) if gmap is not None and scene_barrier else ())
    bars = build_barriers([BarrierSpec(n) for n in names], robot)
    return SafetyFilter(robot, bars, world=MapView(gmap))


def _problem(filt: SafetyFilter) -> QPProblem:
    assert filt.last_problem is not None
    return filt.last_problem


TARGETS = [  # inside boards, behind the back board, through objects
    (0.75, 0.0, 0.39),
    (0.70, -0.25, 0.69),
    (0.98, 0.1, 0.5),
    (0.72, -0.08, 0.455),
    (0.70, 0.22, 0.50),
    (0.74, 0.05, 0.80),
    (0.72, 0.25, 0.16),
]


def _map_of_size(env, n: int):
    """Ground-truth map with about ``n`` Gaussians (density calibrated on the scene area)."""
    density = 1000.0
    for _ in range(3):  # the surface grid rounds per geom: iterate the calibration
        gmap = sample_scene_gaussians(env.model, env.scene_geoms, density=density)
        if abs(len(gmap) - n) < 0.01 * n:
            break
        density *= n / len(gmap)
    return gmap


def _gen3_states(env, n: int, seed: int = 0, filt=None, noise: float = 0.05):
    """``n`` (q, u_ref) pairs along filtered episodes in the shelf: from ``home`` (plus
    ``noise`` rad of seeded joint noise) toward the targets, through ``filt`` (default:
    the arm rows and the environment barrier over a ground-truth map)."""
    r = env.robot
    if filt is None:
        gmap = sample_scene_gaussians(env.model, env.scene_geoms, density=2000.0)
        filt = safety_filter(r, gmap)
    ctrl = NominalController(env.model, r, velocity_scale=FilterConfig().velocity_scale)
    rng = np.random.default_rng(seed)
    out: list[tuple[np.ndarray, np.ndarray]] = []
    k = 0
    while len(out) < n:
        env.reset(r.configuration("home") + rng.normal(size=r.nq) * noise)
        target = np.asarray(TARGETS[k % len(TARGETS)])
        k += 1
        for _ in range(60):
            q = env.q_ref
            u = ctrl.compute(q, position=target)
            out.append((q, u))
            env.step(filt.solve(q, u).u)
    env.reset("home")
    return out[:n]


def _panda_states(panda, gmap, n: int, seed: int = 1):
    """Kinematic rollouts of the Panda (q ← q + u·dt) through the filter toward the shelf."""
    filt = safety_filter(panda, gmap)
    rng = np.random.default_rng(seed)
    out: list[tuple[np.ndarray, np.ndarray]] = []
    k, dt = 0, 0.02
    while len(out) < n:
        q = panda.configuration("home") + rng.normal(size=panda.nq) * 0.05
        target = np.asarray(TARGETS[k % len(TARGETS)])
        k += 1
        for _ in range(60):
            panda.update(q)
            J = panda.frame_jacobian(panda.camera_frame, reference="world")[:3]
            err = target - panda.camera_pose()[:3, 3]
            v = 2.0 * err * min(1.0, 0.5 / (2.0 * np.linalg.norm(err) + 1e-9))
            u = J.T @ np.linalg.solve(J @ J.T + 1e-4 * np.eye(3), v)
            out.append((q.copy(), u))
            q = q + filt.solve(q, u).u * dt
    return out[:n]


def _time_filter(filt, states, n, name, params):
    res = time_call(
        lambda i: filt.solve(*states[i % len(states)]), n, warmup=20, name=name, params=params
    )
    last = filt.solve(*states[0])
    info = last.values["environment"].info if "environment" in last.values else None
    if info is not None:
        res.extra["pairs_summed_last"] = info.n_terms
    return res


def _replay(filt: SafetyFilter, p: QPProblem):
    """Solve a recorded problem as the filter does (a failed solve: one cold retry)."""
    from kinova_splat.errors import InfeasibleQPError

    try:
        return filt._solve(p)
    except InfeasibleQPError as exc:
        return filt._retry(p, exc)


def run(quick: bool = False) -> Suite:
    suite = Suite("safety")
    n = 200 if quick else 400
    env = ShelfEnv()
    r = env.robot
    states = _gen3_states(env, n)
    maps = {size: _map_of_size(env, size) for size in SIZES}
    step = {}
    problems = []
    for size, gmap in maps.items():
        filt = safety_filter(r, gmap)
        res = _time_filter(
            filt, states, n, "safety_step", {"gaussians": len(gmap), "robot": r.name}
        )
        suite.results.append(res)
        step[size] = res
        if size == SIZES[-1]:
            for q, u in states:
                filt.solve(q, u)
                problems.append(_problem(filt))
            qp_filter = filt
    # the QP alone: proxsuite update + solve of the recorded problems (warm-started in order)
    suite.results.append(
        time_call(
            lambda i: _replay(qp_filter, problems[i % len(problems)]),
            n,
            warmup=20,
            name="qp_solve",
            params={
                "gaussians": len(maps[SIZES[-1]]),
                "variables": r.nv,
                "rows": problems[0].C.shape[0],
            },
        )
    )
    pg_sizes = (SIZES[1],) if quick else SIZES[:2]
    pg = {}
    for size in pg_sizes:
        gmap = maps[size]
        filt = safety_filter(r, gmap, "per_gaussian")
        rows: list[int] = []

        def fn(i, filt=filt, rows=rows):
            rows.append(filt.solve(*states[i % len(states)]).multipliers.size)

        res = time_call(
            fn,
            n,
            warmup=5,
            name="per_gaussian_step",
            params={"gaussians": len(gmap), "robot": r.name},
        )
        res.extra["median_rows"] = float(np.median(rows))
        suite.results.append(res)
        pg[size] = res
    filt = safety_filter(r)
    base = _time_filter(filt, states, n, "no_env_step", {"gaussians": 0, "robot": r.name})
    suite.results.append(base)
    suite.ratios["per_gaussian_over_composite"] = pg[SIZES[1]].median_ms / step[SIZES[1]].median_ms
    suite.ratios["per_gaussian_env_over_composite_env"] = (
        pg[SIZES[1]].median_ms - base.median_ms
    ) / max(step[SIZES[1]].median_ms - base.median_ms, 1e-6)
    suite.ratios["safety_step_5e5_over_1e4"] = step[SIZES[2]].median_ms / step[SIZES[0]].median_ms
    # the same filter on the Franka Panda at the shelf's robot mount
    panda = RobotModel.load("franka_panda", T_world_base=r.T_world_base)
    gmap = maps[SIZES[-1]]
    pstates = _panda_states(panda, maps[SIZES[0]], n)
    filt = safety_filter(panda, gmap)
    suite.results.append(
        _time_filter(
            filt,
            pstates,
            n,
            "panda_safety_step",
            {"gaussians": len(gmap), "robot": panda.name, "spheres": len(panda.spheres.radius)},
        )
    )
    _all_rows(suite, env, maps[SIZES[-1]], states, n)
    _free_space_speed(suite, env, maps[SIZES[0]], quick)
    env.close()
    return suite


ALL_ROWS = ARM_ROWS + ("environment", "halfspace", "unknown_space")


def _all_rows(suite: Suite, env, gmap, states_in, n: int) -> None:
    """``safety_step_all`` and ``unknown_space_compute`` (see the module docstring)."""
    from kinova_splat.cbf import SceneInfo
    from kinova_splat.cbf.interface import StepContext
    from kinova_splat.experiments.shelf import KNOWN_SPACE_VOXEL, mark_start_volume, scene_planes
    from kinova_splat.experiments.start_views import make_grid, start_views

    r = env.robot
    grid = make_grid(env, voxel=KNOWN_SPACE_VOXEL)
    for i, q in enumerate(start_views(env, n=3)):
        env.reset(q)
        mark_start_volume(env, grid, 0.06, boxes=i == 0)
        grid.integrate(env.render_rgbd())
    env.reset("home")
    mark_start_volume(env, grid, 0.06, boxes=False)
    scene = SceneInfo(planes=scene_planes(env))
    bars = build_barriers([BarrierSpec(x) for x in ALL_ROWS], r, scene)
    world = MapView(gmap, occupancy=grid)
    filt = SafetyFilter(r, bars, world=world)
    # states of episodes filtered by these rows from exactly home (the arm stays in the
    # known-free space, as it does in a run)
    states = _gen3_states(env, len(states_in), filt=filt, noise=0.0)
    res = _time_filter(
        filt, states, n, "safety_step_all", {"gaussians": len(gmap), "robot": r.name}
    )
    res.extra["rows"] = list(ALL_ROWS)
    suite.results.append(res)
    # the baseline: the same filter with the next-state check computing every checked row
    # in full at q + u·dt (no next-value bounds, gradients included)
    full = SafetyFilter(r, bars, config=replace(filt.config, next_state_bounds=False), world=world)
    base = _time_filter(
        full, states, n, "safety_step_all_full_check", {"gaussians": len(gmap), "robot": r.name}
    )
    suite.results.append(base)
    suite.ratios["safety_step_all_over_full_check"] = res.median_ms / base.median_ms
    bar = next(b for b in bars if b.label == "unknown_space")

    def compute(i):
        q, u = states[i % len(states)]
        r.update(q)
        bar.compute(StepContext(r, u, world, filt.config.dt))

    unk = time_call(
        compute,
        n,
        warmup=5,
        name="unknown_space_compute",
        params={"cells": len(getattr(bar, "index", None) or ())},
    )
    suite.results.append(unk)
    suite.ratios["unknown_space_share"] = unk.median_ms / res.median_ms
    # the nearest-boundary rows (mode="nearest"): the row alone and the whole step with it
    specs = [BarrierSpec(x) for x in ALL_ROWS[:-1]]
    specs.append(BarrierSpec("unknown_space", {"mode": "nearest"}))
    bars_n = build_barriers(specs, r, scene)
    filt_n = SafetyFilter(r, bars_n, world=world)
    step_n = _time_filter(
        filt_n, states, n, "safety_step_all_nearest", {"gaussians": len(gmap), "robot": r.name}
    )
    suite.results.append(step_n)
    bar_n = next(b for b in bars_n if b.label == "unknown_space")

    def compute_n(i):
        q, u = states[i % len(states)]
        r.update(q)
        bar_n.compute(StepContext(r, u, world, filt.config.dt))

    unk_n = time_call(compute_n, n, warmup=5, name="unknown_space_nearest_compute")
    suite.results.append(unk_n)
    suite.ratios["nearest_over_composite_compute"] = unk_n.median_ms / unk.median_ms
    suite.ratios["safety_step_all_nearest_over_composite"] = step_n.median_ms / res.median_ms
    # the three nearest cubes per sphere (nearest_k=3): three rows a sphere
    specs[-1] = BarrierSpec("unknown_space", {"mode": "nearest", "nearest_k": 3})
    filt_k = SafetyFilter(r, build_barriers(specs, r, scene), world=world)
    step_k = _time_filter(
        filt_k, states, n, "safety_step_all_nearest3", {"gaussians": len(gmap), "robot": r.name}
    )
    suite.results.append(step_k)
    suite.ratios["safety_step_all_nearest3_over_composite"] = step_k.median_ms / res.median_ms


def _free_space_speed(suite: Suite, env, gmap, quick: bool) -> None:
    """``free_space_speed`` (see the module docstring): timed as the filter's median step
    over those episodes; the figure is ``extra["median_fraction"]`` (also the ratio
    ``free_space_velocity_fraction``) next to ``extra["min_h"]``."""
    from kinova_splat.experiments.evaluation import true_clearance

    r = env.robot
    filt = safety_filter(r, gmap)
    ctrl = NominalController(env.model, r, velocity_scale=1.0, max_speed=3.0, dt=env.control_dt)
    rng = np.random.default_rng(5)
    fractions: list[float] = []
    times: list[float] = []
    h_min, steps = np.inf, 0
    every: list[tuple[float, float, bool, float]] = []  # (clearance, share, full ask, h_min)
    for k in range(4 if quick else 12):
        env.reset(r.configuration("home") + rng.normal(size=r.nq) * 0.05)
        target = np.asarray(TARGETS[k % len(TARGETS)])
        for _ in range(80):
            q = env.q_ref
            u_ref = ctrl.compute(q, position=target)
            res = filt.solve(q, u_ref)
            times.append(res.step_ms)
            h_min = min(h_min, res.h_min)
            steps += 1
            asks_full = bool(np.max(np.abs(u_ref) / r.v_max) >= 0.99)
            clearance = true_clearance(env, distmax=0.2)
            share = float(np.max(np.abs(res.u) / r.v_max))
            every.append((clearance, share, asks_full, float(res.h_min)))
            if asks_full and clearance >= 0.10:
                fractions.append(share)
            env.step(res.u)
    med = float(np.median(fractions)) if fractions else float("nan")
    t = np.array(times)
    suite.results.append(
        Result(
            "free_space_speed",
            {"robot": r.name, "gaussians": len(gmap)},
            float(np.median(t)),
            float(np.percentile(t, 90)),
            steps,
            extra={"median_fraction": med, "min_h": float(h_min), "free_steps": len(fractions)},
        )
    )
    suite.ratios["free_space_velocity_fraction"] = med
    suite.figures["free_space_speed"] = lambda path: _plot_free_space_speed(
        path, np.array(every), med, float(h_min)
    )


def _plot_free_space_speed(path, data: np.ndarray, med: float, h_min: float) -> None:
    """The share of the joint-velocity limit the filtered arm used at each step against its
    true clearance (steps whose nominal asked for the full speed in colour), the 0.9 target
    and the 0.10 m free-space line; the title gives the median share and the minimum h."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    if len(data):
        clear = np.minimum(data[:, 0], 0.2)  # true_clearance is capped at its distmax
        full = data[:, 2] > 0.5
        ax.scatter(clear[~full], data[~full, 1], s=6, c="0.6", label="nominal below the limit")
        ax.scatter(clear[full], data[full, 1], s=6, c="C0", label="nominal at the limit")
    ax.axhline(0.9, color="C3", ls="--", lw=1, label="target 0.9")
    ax.axvline(0.10, color="k", ls=":", lw=1, label="free space (≥ 0.10 m)")
    ax.set_xlabel("true clearance [m] (capped at 0.2)")
    ax.set_ylabel("max_i |u_i| / v_max,i")
    ax.set_ylim(0, 1.05)
    ax.set_title(f"filtered arm speed: median {med:.2f} in free space, min hard h = {h_min:.4f} m")
    ax.legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
