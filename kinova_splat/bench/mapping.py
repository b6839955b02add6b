"""Benchmark suite ``mapping``: the online mapper on posed wrist frames of the shelf scene.

Cases
-----
* ``mapping_integrate``: one :meth:`OnlineMapper.integrate` (seeding + optimisation +
  pruning + observation/Fisher bookkeeping) at 160x120, timed on every frame of a 40-frame
  run (10 in quick mode) after 2 warm-up frames; target ≤ 0.5 s (median).
* ``occupancy_integrate``: one :meth:`OccupancyGrid.integrate` (occupied hits and the
  per-ray free test, the compiled ``_clear_by_rays``) of the same frames into the shelf's
  2 cm known-space grid, after the same warm-up; ``extra`` holds its ratio to
  ``mapping_integrate`` of this run (the occupancy grid's share of a frame's mapping).
* ``mapping_quality``: not timed (median_ms = time of the whole run); ``extra`` and the
  printed summary hold the held-out PSNR [dB], SSIM and depth RMSE [m] after 10, 20 and
  40 integrated frames and the map size.  Held-out views are drawn with another seed and
  never integrated.

Frames (:func:`shelf_frames`): camera poses from
:func:`~kinova_splat.nbv.candidates.sample_view_poses` aimed into the shelf
(look-at box x 0.62–0.85, y ±0.3, z 0.2–0.8 m, 0.35–0.6 m away, within 50° of +x),
camera above z = 0.15 m, reached by :func:`~kinova_splat.nbv.candidates.solve_camera_ik`,
rendered from the wrist camera (:meth:`ShelfEnv.render_rgbd`).

>>> from kinova_splat.bench import run_suite
>>> _ = run_suite("mapping", quick=True)  # doctest: +SKIP
"""

from __future__ import annotations

import time

import numpy as np

from kinova_splat.bench import Result, Suite
from kinova_splat.camera import RGBDFrame
from kinova_splat.metrics import depth_rmse, psnr, ssim
from kinova_splat.nbv.candidates import sample_view_poses, solve_camera_ik

REGION = ((0.62, -0.3, 0.2), (0.85, 0.3, 0.8))  # [m] look-at box inside the shelf
MIN_EYE_Z = 0.15  # [m] keep the camera above the floor


def shelf_frames(env, seed: int, n: int) -> list[RGBDFrame]:
    """``n`` posed wrist RGB-D frames of the shelf (deterministic in ``seed``)."""
    rng = np.random.default_rng(seed)
    seeds = [env.robot.configuration("home"), env.robot.configuration("retract")]
    out: list[RGBDFrame] = []
    for _ in range(100):
        for T, _target in sample_view_poses(rng, n, *REGION, d_min=0.35, d_max=0.6):
            if T[2, 3] < MIN_EYE_Z:
                continue
            q = solve_camera_ik(env.robot, T, seeds)
            if q is None:
                continue
            env.reset(q)
            out.append(env.render_rgbd())
            if len(out) == n:
                return out
    raise RuntimeError("could not reach enough views")  # pragma: no cover


def heldout_metrics(mapper, frames: list[RGBDFrame]) -> dict[str, float]:
    """Mean PSNR [dB], SSIM and depth RMSE [m] of the map rendered at ``frames``."""
    p, s, d = [], [], []
    for f in frames:
        out = mapper.render(f.camera)
        img = np.clip(out.rgb, 0.0, 1.0)
        gt = f.rgb.astype(np.float64) / 255.0
        p.append(psnr(img, gt))
        s.append(ssim(img, gt))
        d.append(depth_rmse(out.depth, f.depth))
    return {
        "psnr": float(np.mean(p)),
        "ssim": float(np.mean(s)),
        "depth_rmse": float(np.nanmean(d)),
    }


def run(quick: bool = False) -> Suite:
    from kinova_splat.sim.shelf_env import ShelfEnv
    from kinova_splat.splat.mapping import MapperConfig, OnlineMapper

    suite = Suite("mapping")
    env = ShelfEnv(width=160, height=120)
    n_frames = 10 if quick else 40
    train = shelf_frames(env, 0, n_frames)
    test = shelf_frames(env, 1, 8)
    env.close()
    mapper = OnlineMapper(MapperConfig(), seed=0)
    times, quality = [], {}
    t0 = time.perf_counter()
    for i, f in enumerate(train):
        info = mapper.integrate(f)
        if i >= 2:
            times.append(info["time"] * 1e3)
        if i + 1 in (10, 20, 40):
            q = heldout_metrics(mapper, test)
            quality[i + 1] = dict(q, size=info["size"])
    total = (time.perf_counter() - t0) * 1e3
    ms = np.asarray(times)
    params = {"W": 160, "H": 120, "frames": n_frames, "size": len(mapper.gmap)}
    suite.results.append(
        Result(
            "mapping_integrate",
            params,
            float(np.median(ms)),
            float(np.percentile(ms, 90)),
            len(ms),
            {"target_ms": 500.0},
        )
    )
    from kinova_splat.experiments.shelf import KNOWN_SPACE_VOXEL, workspace_box
    from kinova_splat.sim.shelf_env import ShelfEnv as _Env
    from kinova_splat.splat.mapping.occupancy import OccupancyGrid

    env = _Env(width=160, height=120)
    grid = OccupancyGrid(*workspace_box(env), voxel=KNOWN_SPACE_VOXEL)
    env.close()
    occ_ms = []
    for i, f in enumerate(train):
        t1 = time.perf_counter()
        grid.integrate(f)
        if i >= 2:
            occ_ms.append((time.perf_counter() - t1) * 1e3)
    om = np.asarray(occ_ms)
    suite.results.append(
        Result(
            "occupancy_integrate",
            {"W": 160, "H": 120, "frames": n_frames, "voxel": KNOWN_SPACE_VOXEL},
            float(np.median(om)),
            float(np.percentile(om, 90)),
            len(om),
            {"over_mapping_integrate": round(float(np.median(om) / np.median(ms)), 4)},
        )
    )
    extra = {}
    for k, q in quality.items():
        extra.update({f"{name}_{k}": round(v, 4) for name, v in q.items()})
    suite.results.append(
        Result(
            "mapping_quality", {"W": 160, "H": 120, "heldout": len(test)}, total, total, 1, extra
        )
    )
    for k, q in quality.items():
        print(
            f"mapping heldout after {k} frames: PSNR {q['psnr']:.2f} dB  SSIM {q['ssim']:.3f}  "
            f"depth RMSE {q['depth_rmse']:.4f} m  map size {q['size']}"
        )
    return suite
