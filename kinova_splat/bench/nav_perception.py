"""Benchmark suite ``nav_perception``: one control step of each method of the ground
robot's active-perception navigation (paper §IV-B, §IV-D), at the same states and maps,
in the same run, and the cost of one integrated frame.

States: a passive-mapping episode of the indoor scene (seed 0) is run for ``steps`` steps
(quick 100, full 400); at ``n`` evenly spaced frame steps its state, nominal, online map
(the barriers' view: the map less its floor, with the Fisher prior) and occupancy grid
are copied.  Cases, each a fresh filter per state (one untimed solve first: numba
compilation and the perception row's ``I_ref``), then timed solves at that state:

* ``nav_passive_step``: the hard AV@R environment barrier alone (unicycle);
* ``nav_splat_cbf_step``: the same + the perception row (trajectory mask, EIG and its
  exact pose gradient, adaptive slack);
* ``nav_caap_step``: the same hard row + CAAP's spatial and angular rows;
* ``nav_ackermann_splat_cbf_step``: Splat-CBF on the bicycle (second-order safety row,
  the perception row with its drift), at the same maps (the bicycle at the unicycle's
  pose, at 0.2 m/s);
* ``nav_frame``: one frame of the episode (render, mapping, occupancy, replanning), the
  episode's total divided by its frames (``extra["frames"]``).

Ratios: ``splat_cbf_over_passive`` and ``caap_over_passive`` (medians of the same run).
"""

from __future__ import annotations

import copy

import numpy as np

from kinova_splat.bench import Result, Suite, time_call


def _snapshots(steps: int, n: int):
    from kinova_splat.nav.perception_nav import GroundNavConfig, run_episode

    cfg = GroundNavConfig(method="passive", max_steps=steps)
    frame_steps = set(
        np.linspace(cfg.frame_every, steps - 1, n).astype(int) // cfg.frame_every * cfg.frame_every
    )
    snaps = []

    def hook(k, st):
        if k in frame_steps:
            w = st["world"]
            snaps.append(
                dict(
                    x=np.array(st["x"], float),
                    u_ref=np.array(st["u_ref"], float),
                    gmap=w.gmap,
                    prior=w.fisher_prior.copy(),
                    grid=copy.deepcopy(st["grid"]),
                )
            )

    ep = run_episode(cfg, hook=hook)
    return cfg, snaps, ep.row


def _time_method(cfg, snaps, method: str, robot_kind: str, reps: int) -> tuple[list[float], int]:
    from dataclasses import replace

    from kinova_splat.cbf.interface import MapView
    from kinova_splat.nav.perception_nav import _robot, _scene_path, make_filter
    from kinova_splat.nav.scenes import load_nav_scene

    c = replace(cfg, method=method, robot=robot_kind, arm="")
    scene = load_nav_scene(_scene_path(c.scene))
    times: list[float] = []
    for s in snaps:
        robot = _robot(c, scene)
        x = s["x"] if robot_kind == "unicycle" else np.r_[s["x"], 0.2]
        u_ref = s["u_ref"] if robot_kind == "unicycle" else np.array([0.0, 0.0])
        robot.update(x)
        world = MapView(s["gmap"], fisher_prior=s["prior"], occupancy=s["grid"])
        filt = make_filter(c, robot, world)
        filt.solve(x, u_ref)  # compile, I_ref, caches of this map
        sources = {
            id(b.eig_source): b.eig_source for b in filt.barriers if hasattr(b, "eig_source")
        }

        def step(i, f=filt, x=x, u=u_ref, sources=sources):
            for src in sources.values():  # CAAP caches its EIG per state: a real step computes it
                src._key = None
            f.solve(x, u)

        r = time_call(step, reps, warmup=1)
        times.append(r.median_ms)
    return times, len(snaps)


def run(quick: bool = False) -> Suite:
    suite = Suite("nav_perception")
    steps, n, reps = (100, 4, 5) if quick else (400, 10, 10)
    cfg, snaps, row = _snapshots(steps, n)
    params = {"scene": cfg.scene, "states": len(snaps), "gaussians": int(row["gaussians"])}
    med = {}
    for name, method, kind in (
        ("nav_passive_step", "passive", "unicycle"),
        ("nav_splat_cbf_step", "splat_cbf", "unicycle"),
        ("nav_caap_step", "caap", "unicycle"),
        ("nav_ackermann_splat_cbf_step", "splat_cbf", "bicycle"),
    ):
        t, k = _time_method(cfg, snaps, method, kind, reps)
        r = Result(name, dict(params), float(np.median(t)), float(np.percentile(t, 90)), k * reps)
        r.extra["mean_ms"] = float(np.mean(t))
        suite.results.append(r)
        med[method if kind == "unicycle" else "ackermann"] = r.median_ms
    frame_ms = 1e3 * (row["mapping_s"] + row["plan_s"]) / max(row["frames"], 1)
    fr = Result("nav_frame", dict(params), frame_ms, frame_ms, int(row["frames"]))
    fr.extra["frames"] = int(row["frames"])
    fr.extra["mapping_ms_per_frame"] = 1e3 * row["mapping_s"] / max(row["frames"], 1)
    suite.results.append(fr)
    suite.ratios["splat_cbf_over_passive"] = med["splat_cbf"] / med["passive"]
    suite.ratios["caap_over_passive"] = med["caap"] / med["passive"]
    return suite
