"""Benchmark suite ``perception``: the information terms the perception barrier evaluates.

Cases (one function per case, listed in :data:`CASES`; add a case by appending one):

* ``eig_view``: :func:`~kinova_splat.splat.info.fisher.eig` of one view (render + diagonal
  Fisher over RGB and depth + the trace against a prior), target ≤ 40 ms at 160x120
  with 2e4 Gaussians; also at 80x60 (the perception barrier's resolution);
* ``eig_batch_64``: :func:`~kinova_splat.splat.info.fisher.eig_batch` over 64 candidate views;
* ``appearance_eig_view``: the perception barrier's EIG (appearance parameters, value
  only, :func:`~kinova_splat.splat.info.eig_grad.appearance_eig`) of the bench view at the
  barrier resolution 40x30 with every Gaussian weighted (single-threaded, as the barrier).

Maps: the synthetic splat scene of the ``render`` suite (2e4 and 1e5 Gaussians, all in
view of the bench camera); candidates are the bench camera moved by up to ±0.3 m and
turned by up to ±0.1 rad; the prior holds the information of 4 other such views.
``params`` state the resolution (W, H) and the map size N.

Shelf cases (the Gen3 in the shelf; ground-truth map of
:func:`~kinova_splat.sim.ground_truth.sample_scene_gaussians` at the density giving ~2e4 and
~1e5 Gaussians; a :class:`~kinova_splat.splat.info.fisher.FisherPrior` with log-normal
information, 10 % never observed; 16 seeded states ``home + U(±0.15 rad)`` with nominal
commands toward the shelf; barrier resolution 40x30, float32):

* ``trajectory_mask``: :meth:`TrajectoryMask.compute` alone (the protocol's soft band:
  the balls' k-d tree queries and the smoothstep weights of the pairs within reach);
* ``perception_grad``: :meth:`PerceptionBarrier.compute` with the analytic gradient
  (mask + support + one EIG forward/reverse + chain through the camera Jacobian);
* ``perception_grad_fd``: the same with the paper's central FD over the 7 joints
  (``ratios["fd_over_analytic_N"]``, target ≥ 5); ``extra`` holds the measured agreement
  ``‖∇_ana − ∇_fd‖ / ‖∇_fd‖`` at the timed settings (float32, 1e-4 rad) and in float64
  with a 1e-8 rad step (the rasteriser is piecewise smooth, a large step straddles its
  cut-offs), median over the states;
* ``splat_cbf_step``: one :meth:`SplatCBFController.step` (mask, EIG + gradient, every
  hard barrier, frontier distance over an occupancy grid of the three start views with
  the robot's volume at every bench state known free, QP), target ≤ 20 ms at 1e5 (issue 27);
* ``splat_cbf_step_1thread``: the same step with the EIG kernels on one numba thread
  (``ratios["step_1thread_over_step_N"]``: the default's speed-up, same run);
* ``splat_cbf_step_occupancy``: the same step with the occupancy information term as half
  of ``h_p`` (``occupancy_weight = 0.5``: the swept volume of the rollout, the current,
  four turned and the goal views' ``I_occ``); ``extra`` holds the term's median time and
  its share of the step, ``ratios["occupancy_step_over_step_N"]`` the step's cost against
  ``splat_cbf_step`` in the same run.

>>> from kinova_splat.bench import run_suite
>>> _ = run_suite("perception", quick=True)  # doctest: +SKIP
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from kinova_splat.bench import Suite, time_call
from kinova_splat.bench.render import bench_camera, synthetic_scene
from kinova_splat.camera import Camera
from kinova_splat.splat.info.fisher import (
    FisherPrior,
    eig,
    eig_batch,
    observed_fisher,
    param_columns,
)


def jittered_cameras(rng: np.random.Generator, n: int, width: int, height: int) -> list[Camera]:
    base = bench_camera(width, height)
    out = []
    for _ in range(n):
        T = base.T_world_cam.copy()
        T[:3, 3] += rng.uniform(-0.3, 0.3, 3)
        T[:3, :3] = T[:3, :3] @ Rotation.from_rotvec(rng.uniform(-0.1, 0.1, 3)).as_matrix()
        out.append(Camera(base.K, width, height, T))
    return out


def _case_eig_view(suite, g, prior, cams, params, reps):
    cam = cams[0]
    for res in (None, (80, 60)):  # full 160x120 and the perception barrier's 80x60
        p = dict(params, target_ms=40)
        if res is not None:
            p.update(W=res[0], H=res[1])

        def fn(_i, res=res):
            eig(g, prior, cam, resolution=res)

        suite.results.append(time_call(fn, reps, 2, "eig_view", p))


def _case_eig_batch_64(suite, g, prior, cams, params, reps):
    batch = cams[:64]
    suite.results.append(
        time_call(
            lambda _i: eig_batch(g, prior, batch),
            max(2, reps // 5),
            1,
            "eig_batch_64",
            dict(params, views=len(batch)),
        )
    )


def _case_appearance_eig_view(suite, g, prior, cams, params, reps):
    from kinova_splat.cbf.barriers.perception import _numba_threads
    from kinova_splat.splat.info.eig_grad import appearance_eig

    cam = cams[0].scaled(40, 30)
    cols = param_columns(prior.params)
    H = prior.H
    color, opac = H[:, cols["colors"]], H[:, cols["opacity_logits"]][:, 0]
    lam = 0.1 * float(np.median(color[color > 0])) if np.any(color > 0) else 1e-6
    wc = np.sum(1.0 / (color + lam), axis=1)
    wo = 1.0 / (opac + lam)

    def fn(_i):
        with _numba_threads(1):
            appearance_eig(g, cam, wc, wo, with_grad=False)

    suite.results.append(
        time_call(fn, reps, 2, "appearance_eig_view", dict(params, W=40, H=30, threads=1))
    )


CASES = [_case_eig_view, _case_eig_batch_64, _case_appearance_eig_view]

SHELF_DENSITY = {20_000: 1190.0, 100_000: 5935.0}  # Gaussians / m² giving ~N in the shelf
U_TOWARD = np.array([0.0, 0.4, 0.0, 0.3, 0.0, 0.2, 0.0])


def shelf_setup(n: int, seed: int = 0):
    """(env, map, prior, states) of the shelf cases (see the module docstring)."""
    from kinova_splat.sim.ground_truth import sample_scene_gaussians
    from kinova_splat.sim.shelf_env import ShelfEnv

    env = ShelfEnv()
    g = sample_scene_gaussians(env.model, env.scene_geoms, density=SHELF_DENSITY[n])
    rng = np.random.default_rng(seed)
    prior = FisherPrior(len(g))
    prior.pixels = 80 * 60
    seen = rng.uniform(size=len(g)) > 0.1
    prior.H[:] = rng.lognormal(-4.0, 1.5, prior.H.shape) * seen[:, None]
    home = env.robot.configuration("home")
    states = [
        (home + rng.uniform(-0.15, 0.15, 7), U_TOWARD + rng.normal(0.0, 0.1, 7)) for _ in range(16)
    ]
    return env, g, prior, states


def _shelf_cases(suite, n, reps):
    from kinova_splat.cbf.interface import StepContext
    from kinova_splat.cbf.splat_cbf import ControllerConfig, SplatCBFController
    from kinova_splat.splat.mapping.occupancy import OccupancyGrid

    env, g, prior, states = shelf_setup(n)
    robot = env.robot
    home = robot.configuration("home")
    grid = OccupancyGrid()
    for dq0 in (0.0, 0.3, -0.3):
        env.reset(home + np.array([dq0, 0, 0, 0, 0, -0.1 * abs(np.sign(dq0)), 0]))
        grid.integrate(env.render_rgbd())
    env.reset(home)
    # the robot's volume at every bench state is known free (the protocol's start-volume
    # rule with spheres + 12 cm, four voxels): without it the unknown-space row holds every
    # state inside unknown space and each step times the filter's recovery, not a solve
    for q, _ in states:
        robot.update(q)
        grid.mark_free_spheres(robot.sphere_centers(), robot.spheres.radius + 0.12)
    params = {"W": 40, "H": 30, "N": len(g), "states": len(states)}
    ctrls = {}
    for mode in ("analytic", "fd"):
        cc = ControllerConfig(barriers=_specs(gradient=mode))
        ctrls[mode] = SplatCBFController(robot, cc, occupancy=grid)
        ctrls[mode].update_map(g, prior)

    def grad_fn(mode):
        ctrl = ctrls[mode]
        b = ctrl.barrier("perception")

        def fn(i):
            q, u = states[i % len(states)]
            return b.compute(StepContext.at(robot, q, u, ctrl.world))

        return fn

    def mask_fn(i):
        q, u = states[i % len(states)]
        robot.update(q)
        return (
            ctrls["analytic"].barrier("perception").mask.compute(robot, u, ctrls["analytic"].world)
        )

    suite.results.append(time_call(mask_fn, reps, 3, "trajectory_mask", params))
    r_a = time_call(grad_fn("analytic"), reps, 3, "perception_grad", params)
    r_f = time_call(grad_fn("fd"), max(3, reps // 2), 1, "perception_grad_fd", params)
    # agreement, at the timed settings and in float64 with a small step
    agree = {}
    for tag, kw in (("float32_1e-4", {}), ("float64_1e-8", dict(precision="float64"))):
        errs = []
        bars = {}
        for mode in ("analytic", "fd"):
            eps = 1e-8 if kw else 1e-4
            pc = dict(gradient=mode, fd_eps=eps, info_threshold_mode="absolute", **kw)
            c = SplatCBFController(robot, ControllerConfig(barriers=_specs(**pc)))
            c.update_map(g, prior)
            bars[mode] = c
        for q, u in states:
            vals = []
            for mode in ("analytic", "fd"):
                c = bars[mode]
                ctx = StepContext.at(robot, q, u, c.world)
                vals.append(c.barrier("perception").compute(ctx).grad[0])
            if np.linalg.norm(vals[1]) > 0:
                errs.append(np.linalg.norm(vals[0] - vals[1]) / np.linalg.norm(vals[1]))
        agree[f"rel_err_{tag}"] = float(np.median(errs)) if errs else float("nan")
        agree[f"rel_err_{tag}_max"] = float(np.max(errs)) if errs else float("nan")
    agree["states_compared"] = len(errs)
    r_f.extra = agree
    print(f"perception gradient agreement (N={len(g)}): " + ", ".join(
        f"{k}={v:.3g}" for k, v in agree.items()
    ))  # fmt: skip
    suite.results += [r_a, r_f]
    suite.ratios[f"fd_over_analytic_{n}"] = r_f.median_ms / r_a.median_ms

    def timed_step(ctrl, name):
        """One controller step per call over the states; (result, the steps' logs)."""
        logs: list[dict] = []

        def step(i):
            q, u = states[i % len(states)]
            ctrl.start_motion()
            logs.append(ctrl.step(q, u)[1])

        return time_call(step, reps, 3, name, dict(params, target_ms=20)), logs

    r, logs = timed_step(ctrls["analytic"], "splat_cbf_step")
    r.extra = {
        k: float(np.median([lg[k] for lg in logs]))
        for k in ("masked", "in_view", "perception_ms", "solve_ms")
    }
    suite.results.append(r)
    # the same step with the EIG kernels on one numba thread (the default before
    # 2026-12-24; the experiment pool still gives each of N workers cpu_count // N)
    one = SplatCBFController(robot, ControllerConfig(barriers=_specs(threads=1)), occupancy=grid)
    one.update_map(g, prior)
    r_1, _ = timed_step(one, "splat_cbf_step_1thread")
    suite.results.append(r_1)
    suite.ratios[f"step_1thread_over_step_{n}"] = r_1.median_ms / r.median_ms

    # the occupancy information term (issue 27): the same step with it as half of h_p,
    # and the term's own time and share of the step
    occ = SplatCBFController(
        robot, ControllerConfig(barriers=_specs(occupancy_weight=0.5)), occupancy=grid
    )
    occ.update_map(g, prior)
    r_o, occ_logs = timed_step(occ, "splat_cbf_step_occupancy")
    occ_ms = [lg["occ_ms"] for lg in occ_logs]
    r_o.extra = {
        "occ_ms_median": float(np.median(occ_ms)),
        "occ_share_of_step": float(np.median(occ_ms) / r_o.median_ms),
        "occ_voxels_median": float(np.median([lg["occ_voxels"] for lg in occ_logs])),
        "occ_visible_median": float(np.median([lg["occ_visible"] for lg in occ_logs])),
    }
    suite.results.append(r_o)
    suite.ratios[f"occupancy_step_over_step_{n}"] = r_o.median_ms / r.median_ms
    env.close()


def _specs(**perception):
    """Splat-CBF's default barriers with these perception parameters."""
    from kinova_splat.cbf.registry import default_specs

    specs = default_specs("splat_cbf")
    next(s for s in specs if s.name == "perception").params.update(perception)
    return specs


def run(quick: bool = False) -> Suite:
    suite = Suite("perception")
    W, H = 160, 120
    counts = [20_000] if quick else [20_000, 100_000]
    reps = 5 if quick else 11
    for n in counts:
        g = synthetic_scene(n)
        rng = np.random.default_rng(0)
        prior = FisherPrior(len(g))
        for c in jittered_cameras(rng, 4, W, H):
            prior.add(observed_fisher(g, c), W * H)
        cams = jittered_cameras(rng, 64, W, H)
        params = {"W": W, "H": H, "N": n}
        for case in CASES:
            case(suite, g, prior, cams, params, reps)
    for n in counts:
        _shelf_cases(suite, n, 3 * reps)
    return suite
