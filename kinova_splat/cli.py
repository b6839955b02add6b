"""The ``kinova-splat`` command line.

kinova-splat info                      robot and scene summary
kinova-splat render [--config home]    RGB-D of a configuration to PNG
kinova-splat demo                      the end-to-end job on the default scene
kinova-splat bench SUITE [--quick] [--json PATH]
kinova-splat viz [--config home | --playback RUN] [--html PATH]
kinova-splat compare [--quick] [--config PATH] [--set KEY=VALUE] [--jobs N | --cluster ADDR]
                                       NBV selectors x controllers (runs/compare/)
kinova-splat run --selector S --controller C --seed N [--quick] [--viz]   one run
kinova-splat ablation [--quick] [--config PATH] [--set KEY=VALUE] [--jobs N]

Run configuration: defaults -> --quick -> --config -> shorthand flags -> --set
(docs/configuration.md).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path
from typing import Any

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np  # noqa: E402

from kinova_splat.errors import ConfigError, KinovaSplatError, UnknownNameError  # noqa: E402


def _env(args):
    from kinova_splat.sim.shelf_env import ShelfEnv

    return ShelfEnv(args.scene, width=args.width, height=args.height)


def _config(env, text: str) -> np.ndarray:
    if "," in text:
        return env.robot.check_q([float(v) for v in text.split(",")])
    return env.robot.configuration(text)


def cmd_info(args) -> int:
    env = _env(args)
    print(json.dumps({"robot": env.robot.summary(), "scene": env.summary()}, indent=2))
    return 0


def cmd_render(args) -> int:
    from kinova_splat.viz.images import save_rgbd

    env = _env(args)
    env.reset(_config(env, args.config))
    if args.eye:
        eye = [float(v) for v in args.eye.split(",")]
        at = [float(v) for v in args.at.split(",")] if args.at else env.target.tolist()
        frame = env.render_rgbd(env.look_at_camera(eye, at))
    else:
        frame = env.render_rgbd()
    paths = save_rgbd(frame, Path(args.out), args.name)
    for p in paths:
        print(p)
    return 0


def cmd_demo(args) -> int:
    from kinova_splat.experiments.demo import run_demo

    run_demo(
        Path(args.out), scene=args.scene, width=args.width, height=args.height, density=args.density
    )
    return 0


def cmd_bench(args) -> int:
    from kinova_splat.bench import run_suite

    run_suite(args.suite, quick=args.quick, json_path=args.json)
    return 0


def _seeds(text: str) -> list[int]:
    from kinova_splat.errors import ConfigError

    try:
        if "-" in text and "," not in text:
            a, b = text.split("-")
            return list(range(int(a), int(b) + 1))
        return [int(v) for v in text.split(",")]
    except ValueError:
        raise ConfigError(f"--seeds {text!r}: expected e.g. 0,1,2 or 0-4") from None


class _DefaultStr(str):
    """A flag's default: equal to its value, but known as not given (so that a
    ``--config`` file is not overridden by a flag the user did not type)."""


class _DefaultInt(int):
    """See :class:`_DefaultStr`."""


def _given(value) -> bool:
    return value is not None and not isinstance(value, (_DefaultStr, _DefaultInt))


def _grid_config(args, kind: str):
    """The run configuration of ``compare`` / ``run`` / ``ablation``.

    Precedence: defaults -> ``--quick`` -> ``--config FILE`` -> shorthand flags
    (``--scene``, ``--iterations``, ``--seeds``, ...) -> ``--set KEY=VALUE`` in order.
    Keys of the protocol (``ShelfConfig``) may omit the ``protocol.`` prefix.
    """
    from kinova_splat.config import apply_overrides, merge, read_config_file, set_value
    from kinova_splat.errors import ConfigError
    from kinova_splat.experiments import shelf
    from kinova_splat.experiments.compare import AblationConfig, CompareConfig

    cfg: Any
    if kind == "ablation":
        cfg = AblationConfig()
    elif kind == "run":
        cfg = CompareConfig(selectors=["fisherrf"], controllers=["splat_cbf"], seeds=[0])
    else:
        cfg = CompareConfig()
    if args.quick:
        cfg = set_value(cfg, "protocol", shelf.quick_config())
    if args.config:
        cfg = merge(cfg, read_config_file(args.config), fallback="protocol")
    shorthands = {
        "protocol.scene": args.scene,
        "protocol.iterations": args.iterations,
        "seeds": _seeds(args.seeds) if getattr(args, "seeds", None) else None,
    }
    if kind == "compare":
        shorthands["selectors"] = args.selectors.split(",") if args.selectors else None
        shorthands["controllers"] = args.controllers.split(",") if args.controllers else None
    elif kind == "run":
        shorthands["selectors"] = [str(args.selector)] if _given(args.selector) else None
        shorthands["controllers"] = [str(args.controller)] if _given(args.controller) else None
        shorthands["seeds"] = [int(args.seed)] if _given(args.seed) else None
    else:
        shorthands["selector"] = str(args.selector) if _given(args.selector) else None
    for key, value in shorthands.items():
        if value is not None:
            cfg = set_value(cfg, key, value)
    cfg = apply_overrides(cfg, args.set or [], fallback="protocol")
    _check_barriers(cfg)
    if kind == "run":
        n = (len(cfg.selectors or [None]), len(cfg.controllers), len(cfg.seeds))
        if n != (1, 1, 1):
            raise ConfigError(
                f"run takes one selector, controller and seed, got {cfg.selectors}, "
                f"{cfg.controllers}, {cfg.seeds}; use compare for a grid"
            )
    return cfg


def _check_barriers(cfg) -> None:
    """Every controller of the run has a barrier list, and every spec names a registered
    barrier with parameters it takes (ConfigError, exit 2, before any run starts)."""
    from kinova_splat.cbf.registry import check_specs
    from kinova_splat.errors import ConfigError

    barriers = cfg.protocol.barriers
    controllers = getattr(cfg, "controllers", None) or ["splat_cbf"]
    for c in controllers:
        if c not in barriers:
            raise ConfigError(f"controller {c!r} has no barrier list; defined: {list(barriers)}")
        check_specs(barriers[c])


def _print_config(cfg) -> int:
    from dataclasses import replace

    from kinova_splat.config import to_dict
    from kinova_splat.nbv import available_selectors

    if getattr(cfg, "selectors", "") is None:  # as config.json lists them
        cfg = replace(cfg, selectors=available_selectors())
    print(json.dumps(to_dict(cfg), indent=2))
    return 0


def _scale(args) -> dict:
    from kinova_splat.errors import ConfigError

    jobs = args.jobs
    if jobs is None:  # default: one worker per CPU core (this process for a cluster / --viz)
        jobs = 1 if args.cluster or getattr(args, "viz", False) else default_jobs()
    if jobs < 1:
        raise ConfigError(f"--jobs {jobs}: expected at least 1")
    if args.cluster and jobs > 1:
        raise ConfigError("--jobs and --cluster exclude each other (the cluster has workers)")
    return {"workers": jobs, "cluster": args.cluster or None}


def default_jobs() -> int:
    """Local worker processes when ``--jobs`` is not given: the CPU cores this process may
    use (each run is single-threaded; see docs/protocol.md, "Parallel runs")."""
    import os

    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not on Linux
        return max(1, os.cpu_count() or 1)


def cmd_compare(args) -> int:
    from kinova_splat.experiments.compare import run_compare

    cfg = _grid_config(args, "compare")
    if args.print_config:
        return _print_config(cfg)
    run_compare(Path(args.out) / args.name, cfg, resume=args.resume, viz=args.viz, **_scale(args))
    return 0


def cmd_per_motion(args) -> int:
    """The per-motion paired protocol (kinova_splat/experiments/per_motion.py)."""
    from kinova_splat.experiments.compare import run_per_motion

    cfg = _grid_config(args, "compare")
    if args.print_config:
        return _print_config(cfg)
    run_per_motion(Path(args.out) / args.name, cfg, resume=args.resume, **_scale(args))
    return 0


def cmd_run(args) -> int:
    """One (selector, controller, seed) run: the compare's files for a one-job grid."""
    from kinova_splat.experiments.compare import run_compare
    from kinova_splat.results import load_results

    cfg = _grid_config(args, "run")
    if args.print_config:
        return _print_config(cfg)
    out = Path(args.out) / args.name
    run_compare(out, cfg, viz=args.viz)
    row = load_results(out / "results.jsonl")[-1]
    keys = ("run_id", "psnr", "ssim", "depth_rmse", "min_clearance_true", "contacts", "wall_s")
    print(json.dumps({k: row.get(k) for k in keys}))
    return 0


def cmd_ablation(args) -> int:
    from kinova_splat.experiments.compare import run_ablation

    cfg = _grid_config(args, "ablation")
    if args.print_config:
        return _print_config(cfg)
    run_ablation(Path(args.out) / args.name, cfg, resume=args.resume, **_scale(args))
    return 0


def cmd_nav_safety(args) -> int:
    """The safety-navigation benchmark (Table I): see kinova_splat.nav.safety_nav."""
    from kinova_splat.nav.safety_nav import NavConfig, parse_method, run_benchmark

    if args.scene and args.map:
        raise ConfigError("--scene and --map exclude each other")
    cfg = NavConfig()
    if args.quick:  # a few trials on the smallest scene
        cfg.scenes, cfg.trials, cfg.method_trials = ["stonehenge"], 2, {"safer_splat": 1}
    if args.scene:
        cfg.scenes = [x.strip() for x in args.scene.split(",") if x.strip()]
    if args.map:
        cfg.map_path, cfg.map_spec = args.map, args.spec
    if args.methods:
        cfg.methods = [parse_method(m.strip()) for m in args.methods.split(",") if m.strip()]
    if args.trials is not None:
        if args.trials < 1:
            raise ConfigError(f"--trials must be ≥ 1, got {args.trials}")
        cfg.trials = args.trials
    if args.steps is not None:
        cfg.steps = args.steps
    for item in (args.method_trials or "").split(","):
        if item.strip():
            name, _, n = item.partition("=")
            try:
                cfg.method_trials[parse_method(name.strip())[0]] = int(n)
            except ValueError as exc:
                raise ConfigError(f"--method-trials: expected NAME=N, got {item!r}") from exc
    if args.polytopes is not None:
        cfg.n_polytopes = args.polytopes
    cfg.jobs = default_jobs() if args.jobs is None else args.jobs
    out = run_benchmark(cfg, Path(args.out), resume=args.resume)
    print((out / "table.md").read_text())
    return 0


def _nav_grid_args(args) -> dict:
    """Common options of the ground-robot perception commands."""
    seeds = _seeds(args.seeds) if args.seeds else ([0] if args.quick else [0, 1, 2, 3, 4])
    over: dict = {}
    if args.scene:
        over["scene"] = args.scene
    if args.max_steps is not None:
        if args.max_steps < 1:
            raise ConfigError(f"--max-steps must be ≥ 1, got {args.max_steps}")
        over["max_steps"] = args.max_steps
    return dict(seeds=seeds, quick=args.quick, **over)


def _run_nav_grid(args, configs, kind: str) -> int:
    from kinova_splat.nav.perception_runs import run_grid

    jobs = (1 if args.quick else default_jobs()) if args.jobs is None else args.jobs
    out = run_grid(configs, Path(args.out), kind, resume=args.resume, jobs=jobs)
    print((out / "report.md").read_text())
    return 0


def cmd_nav_perception(args) -> int:
    """Active-perception navigation of the unicycle (paper §IV-B): perception_runs."""
    from kinova_splat.nav.perception_nav import METHODS
    from kinova_splat.nav.perception_runs import perception_grid

    methods = [m.strip() for m in (args.method or ",".join(METHODS)).split(",") if m.strip()]
    bad = sorted(set(methods) - set(METHODS))
    if bad:
        raise UnknownNameError(f"unknown method(s) {bad}; available: {list(METHODS)}")
    return _run_nav_grid(args, perception_grid(methods, **_nav_grid_args(args)), "perception")


def cmd_nav_ablation(args) -> int:
    """The perception-slack ablation (paper §IV-C)."""
    from kinova_splat.nav.perception_runs import ablation_grid

    return _run_nav_grid(args, ablation_grid(**_nav_grid_args(args)), "ablation")


def cmd_nav_ackermann(args) -> int:
    """Splat-CBF on the kinematic bicycle (paper §IV-D)."""
    from kinova_splat.nav.perception_runs import ackermann_grid

    return _run_nav_grid(args, ackermann_grid(**_nav_grid_args(args)), "ackermann")


def cmd_viz(args) -> int:
    """The scene, the arm and the ground-truth map in meshcat; a static page or a live server."""
    import time

    from kinova_splat.runlog import RunLog
    from kinova_splat.sim.ground_truth import sample_scene_gaussians
    from kinova_splat.viz.meshcat import MeshcatViewer

    env = _env(args)
    env.reset(_config(env, args.config))
    log = RunLog.load(args.playback) if args.playback else None
    with MeshcatViewer(zmq_url=args.zmq_url) as viewer:
        viewer.add_scene(env.model, env.scene_geoms, env.data)
        viewer.add_robot(env.robot)
        viewer.show_configuration(env.q)
        if args.density > 0:
            gmap = sample_scene_gaussians(env.model, env.scene_geoms, density=args.density)
            viewer.add_gaussian_map(gmap, max_points=args.max_points)
        if log is not None:
            viewer.show_run(log)
        viewer.set_view(args.eye, env.target)
        if args.html:
            print(viewer.save_html(args.html))
            return 0
        print(f"meshcat: {viewer.url}  (Ctrl-C to stop)", flush=True)
        try:
            if log is not None:
                viewer.play(log)
            while True:
                time.sleep(1.0)
        except KeyboardInterrupt:
            pass
    return 0


def build_parser() -> argparse.ArgumentParser:
    from kinova_splat.sim.shelf_env import DEFAULT_SCENE

    p = argparse.ArgumentParser(prog="kinova-splat", description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="command", required=True)

    def scene_args(sp):
        sp.add_argument(
            "--scene", default=str(DEFAULT_SCENE), help="scene MJCF (see docs/scenes.md)"
        )
        sp.add_argument("--width", type=int, default=160)
        sp.add_argument("--height", type=int, default=120)

    sp = sub.add_parser("info", help="robot and scene summary")
    scene_args(sp)
    sp.set_defaults(func=cmd_info)

    sp = sub.add_parser("render", help="RGB-D of a configuration to PNG")
    scene_args(sp)
    sp.add_argument(
        "--config", default="home", help="named configuration or 7 comma-separated angles"
    )
    sp.add_argument("--out", default="out")
    sp.add_argument("--name", default="wrist")
    sp.add_argument("--eye", default=None, help="x,y,z: render from here instead of the wrist")
    sp.add_argument("--at", default=None, help="x,y,z looked at with --eye (default: the target)")
    sp.set_defaults(func=cmd_render)

    sp = sub.add_parser("demo", help="end-to-end job on the default scene")
    scene_args(sp)
    sp.add_argument("--out", default="runs/demo")
    sp.add_argument("--density", type=float, default=4000.0, help="ground-truth Gaussians per m²")
    sp.set_defaults(func=cmd_demo)

    sp = sub.add_parser("viz", help="meshcat view of the scene, the arm and the map")
    scene_args(sp)
    sp.add_argument("--config", default="home", help="named configuration or 7 angles")
    sp.add_argument("--playback", default=None, help="run log (.npz/.json) to replay")
    sp.add_argument("--html", default=None, help="write a static page here and exit")
    sp.add_argument("--density", type=float, default=1000.0, help="map Gaussians per m² (0: none)")
    sp.add_argument("--max-points", type=int, default=100_000, help="map points drawn at most")
    sp.add_argument(
        "--eye", type=float, nargs=3, default=[-0.6, -1.4, 1.4], help="browser camera [m]"
    )
    sp.add_argument("--zmq-url", default=None, help="attach to a running meshcat server")
    sp.set_defaults(func=cmd_viz)

    def protocol_args(sp, name, grid=True):
        sp.add_argument("--scene", default=None, help="scene MJCF (see docs/scenes.md)")
        if grid:
            sp.add_argument("--seeds", default=None, help="e.g. 0,1,2 or 0-4")
        sp.add_argument("--out", default="runs")
        sp.add_argument("--name", default=name, help="results go to OUT/NAME/")
        sp.add_argument(
            "--quick", action="store_true", help="smoke size: 1 iteration, 80x60 images"
        )
        sp.add_argument("--iterations", type=int, default=None, help="planning iterations")
        sp.add_argument(
            "--config",
            default=None,
            metavar="PATH",
            help="run configuration (.json/.toml, e.g. a run's config.json; docs/configuration.md)",
        )
        sp.add_argument(
            "--set",
            action="append",
            default=[],
            metavar="KEY=VALUE",
            help="set one field, e.g. filter.velocity_scale=0.5 (repeatable; applied last)",
        )
        sp.add_argument(
            "--print-config",
            action="store_true",
            help="print the resolved run configuration (config.json's content) and exit",
        )
        if grid:
            sp.add_argument(
                "--resume", action="store_true", help="skip runs already in results.jsonl"
            )
            sp.add_argument(
                "--jobs",
                type=int,
                default=None,
                help="local worker processes (default: one per CPU core)",
            )
            sp.add_argument(
                "--cluster",
                default=None,
                metavar="ADDRESS",
                help="submit the runs to a Dask scheduler, e.g. tcp://host:8786",
            )

    sp = sub.add_parser("compare", help="NBV selectors x controllers on a scene (the main job)")
    protocol_args(sp, "compare")
    sp.add_argument(
        "--selectors", default=None, help="comma list (default: every registered selector)"
    )
    sp.add_argument(
        "--controllers", default=None, help="comma list (default: safety_only,splat_cbf)"
    )
    sp.add_argument("--viz", action="store_true", help="watch live in meshcat (localhost)")
    sp.set_defaults(func=cmd_compare)

    sp = sub.add_parser(
        "per-motion",
        help="Splat-CBF − Safety-Only per motion from shared states (docs/protocol.md)",
    )
    protocol_args(sp, "per_motion")
    sp.add_argument("--selectors", default=None, help="comma list (default: every selector)")
    sp.set_defaults(func=cmd_per_motion, controllers=None)

    sp = sub.add_parser("run", help="one selector/controller/seed run (compare's files)")
    protocol_args(sp, "single", grid=False)
    sp.add_argument("--selector", default=_DefaultStr("fisherrf"))
    sp.add_argument(
        "--controller", default=_DefaultStr("splat_cbf"), choices=["safety_only", "splat_cbf"]
    )
    sp.add_argument("--seed", type=int, default=_DefaultInt(0))
    sp.add_argument("--viz", action="store_true", help="watch live in meshcat (localhost)")
    sp.set_defaults(func=cmd_run)

    sp = sub.add_parser("ablation", help="perception-slack ablation of Splat-CBF")
    protocol_args(sp, "ablation")
    sp.add_argument("--selector", default=_DefaultStr("fisherrf"))
    sp.set_defaults(func=cmd_ablation)

    sp = sub.add_parser(
        "nav-safety", help="safety navigation of a double-integrator sphere (paper Table I)"
    )
    sp.add_argument("--quick", action="store_true", help="2 trials on the smallest scene")
    sp.add_argument("--scene", default=None, help="comma list of scenes/nav names or MJCF paths")
    sp.add_argument("--map", default=None, metavar="PLY", help="a 3DGS PLY as the map")
    sp.add_argument("--spec", default=None, help="start-goal spec (TOML/JSON) for --map")
    sp.add_argument(
        "--methods", default=None, help="e.g. splat_cbf:0.3,splat_cbf:0.1,safer_splat,polymerge"
    )
    sp.add_argument("--trials", type=int, default=None, help="start-goal trials per scene (100)")
    sp.add_argument("--steps", type=int, default=None, help="steps per trial (500)")
    sp.add_argument(
        "--method-trials",
        default=None,
        metavar="NAME=N,...",
        help="fewer trials for a method, e.g. safer_splat=10 (evenly spread over the pairs)",
    )
    sp.add_argument("--polytopes", type=int, default=None, help="PolyMerge cover size (200)")
    sp.add_argument("--jobs", type=int, default=None, help="worker processes (CPU cores)")
    sp.add_argument("--out", default="runs/nav_safety")
    sp.add_argument("--resume", action="store_true")
    sp.set_defaults(func=cmd_nav_safety)

    def nav_grid_args(sp, name):
        sp.add_argument("--quick", action="store_true", help="seed 0, 60 steps per episode")
        sp.add_argument("--seeds", default=None, help="e.g. 0-4 (default 0-4; --quick: 0)")
        sp.add_argument("--scene", default=None, help="a scenes/nav name or MJCF (indoor)")
        sp.add_argument("--max-steps", type=int, default=None, help="cap on steps per episode")
        sp.add_argument("--jobs", type=int, default=None, help="worker processes (CPU cores)")
        sp.add_argument("--out", default=f"runs/{name}")
        sp.add_argument("--resume", action="store_true")

    sp = sub.add_parser(
        "nav-perception", help="active-perception navigation of a unicycle (paper §IV-B)"
    )
    sp.add_argument("--method", default=None, help="comma list of splat_cbf, caap, passive")
    nav_grid_args(sp, "nav_perception")
    sp.set_defaults(func=cmd_nav_perception)
    sp = sub.add_parser("nav-ablation", help="perception-slack ablation (paper §IV-C)")
    nav_grid_args(sp, "nav_ablation")
    sp.set_defaults(func=cmd_nav_ablation)
    sp = sub.add_parser("nav-ackermann", help="Splat-CBF on a kinematic bicycle (paper §IV-D)")
    nav_grid_args(sp, "nav_ackermann")
    sp.set_defaults(func=cmd_nav_ackermann)

    sp = sub.add_parser("bench", help="run a benchmark suite")
    sp.add_argument("suite")
    sp.add_argument("--quick", action="store_true")
    sp.add_argument("--json", default=None)
    sp.set_defaults(func=cmd_bench)
    return p


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except KinovaSplatError as exc:
        print(f"kinova-splat: error: {exc}", file=sys.stderr)
        return 1 if getattr(exc, "failures", None) else 2


if __name__ == "__main__":
    sys.exit(main())
