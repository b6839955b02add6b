"""Evaluation of a run: held-out reconstruction quality and true clearance.

Held-out views (:func:`heldout_cameras`) are a fixed, seeded set of external cameras
in front of the shelf (never a candidate, never integrated): look-at cameras on a
vertical arc in front of the scene's target region.  Ground truth is MuJoCo's RGB-D
of the scene with the robot hidden; the map is rendered with the project's renderer
(:func:`kinova_splat.splat.render.render`, background black = the map's "nothing").

``true_clearance`` is the smallest signed distance between any robot geom and any
scene geom (planes included; the fixed base's distance to static scene geometry, such as
the floor or a pedestal it stands on, is left out), from MuJoCo's exact geom–geom
distance (``mj_geomDistance``), capped at ``distmax``.
"""

from __future__ import annotations

import mujoco
import numpy as np

from kinova_splat.camera import Camera, intrinsics_from_fovy
from kinova_splat.metrics import (
    depth_completeness,
    depth_inlier_rmse,
    depth_median_error,
    depth_rmse,
    psnr,
    ssim,
)
from kinova_splat.nbv.candidates import look_at_pose
from kinova_splat.sim.shelf_env import ShelfEnv
from kinova_splat.splat.gaussian_map import GaussianMap
from kinova_splat.splat.render import render


def heldout_cameras(
    env: ShelfEnv,
    n: int = 6,
    seed: int = 12345,
    width: int | None = None,
    height: int | None = None,
    fovy: float = 50.0,
    region_lower=None,
    region_upper=None,
) -> list[Camera]:
    """``n`` fixed external cameras 0.40–0.55 m from points of the scene's candidate region
    (:func:`~kinova_splat.experiments.region.candidate_region`, or ``region_lower/upper``),
    looking into it from the robot's side (the horizontal direction from the robot's base to
    the region's centre, turned by up to ±0.35 rad of azimuth and ±0.25 rad of elevation)."""
    if region_lower is None or region_upper is None:
        from kinova_splat.experiments.region import candidate_region

        lo_s, hi_s = candidate_region(env)
        region_lower = lo_s if region_lower is None else region_lower
        region_upper = hi_s if region_upper is None else region_upper
    rng = np.random.default_rng(seed)
    lo, hi = np.asarray(region_lower, float), np.asarray(region_upper, float)
    fwd = 0.5 * (lo + hi) - env.robot.T_world_base[:3, 3]
    fwd[2] = 0.0
    fwd = fwd / np.linalg.norm(fwd) if np.linalg.norm(fwd) > 1e-6 else np.array([1.0, 0, 0])
    side = np.cross([0.0, 0.0, 1.0], fwd)
    w, h = width or env.width, height or env.height
    cams = []
    for k in range(n):
        # spread along the region's side axis, random in depth and height
        u = rng.uniform(0.2, 0.8, 3)
        target = lo + (hi - lo) * u
        centre = 0.5 * (lo + hi)
        half_side = 0.5 * float(np.abs(hi - lo) @ np.abs(side))
        target = target + side * (((k + 0.5) / n - 0.5) * 2 * half_side - (target - centre) @ side)
        az = rng.uniform(-0.35, 0.35)
        el = rng.uniform(-0.25, 0.25)
        d = rng.uniform(0.4, 0.55)
        direction = np.cos(el) * (np.cos(az) * fwd + np.sin(az) * side) + np.sin(el) * np.array(
            [0.0, 0.0, 1.0]
        )
        cams.append(
            Camera(
                intrinsics_from_fovy(fovy, w, h), w, h, look_at_pose(target - d * direction, target)
            )
        )
    return cams


def ground_truth_views(env: ShelfEnv, cameras: list[Camera]):
    """MuJoCo RGB-D of each camera with the robot hidden."""
    return [env.render_rgbd(c, show_robot=False) for c in cameras]


def evaluate_map(gmap: GaussianMap, gt_frames) -> dict[str, float]:
    """Mean PSNR, SSIM, depth RMSE, median absolute depth error, inlier depth RMSE
    (|error| < 5 cm) and depth completeness (share of ground-truth pixels within 5 cm) of
    the map's renders against ground-truth frames."""
    p, s, d, dm, di, dc = [], [], [], [], [], []
    for f in gt_frames:
        out = render(gmap, f.camera)
        rgb = np.clip(out.rgb, 0.0, 1.0)
        gt = f.rgb.astype(np.float64) / 255.0
        p.append(psnr(rgb, gt))
        s.append(ssim(rgb, gt))
        d.append(depth_rmse(out.depth, f.depth))
        dm.append(depth_median_error(out.depth, f.depth))
        di.append(depth_inlier_rmse(out.depth, f.depth))
        dc.append(depth_completeness(out.depth, f.depth))
    depth = np.asarray(d, float)
    med = np.asarray(dm, float)

    def nanmean(v):
        a = np.asarray(v, float)
        return float(np.nanmean(a)) if np.isfinite(a).any() else float("nan")

    return {
        "psnr": float(np.mean(p)),
        "ssim": float(np.mean(s)),
        "depth_rmse": float(np.nanmean(depth)) if np.isfinite(depth).any() else float("nan"),
        "depth_median": float(np.nanmean(med)) if np.isfinite(med).any() else float("nan"),
        "depth_inlier_rmse": nanmean(di),
        "completeness": nanmean(dc),
    }


def true_clearance(env: ShelfEnv, distmax: float = 0.5) -> float:
    """Smallest signed distance [m] between the robot's and the scene's geoms (≤ distmax)."""
    m, d = env.model, env.data
    mujoco.mj_kinematics(m, d)
    best = distmax
    moving = [g for g in env.robot_geoms if m.body_weldid[m.geom_bodyid[g]] != 0]
    for g1 in env.robot_geoms:
        for g2 in env.scene_geoms:
            if g1 not in moving and m.body_weldid[m.geom_bodyid[g2]] == 0:
                # the fixed base and static scene geometry (the floor it stands on, a
                # pedestal or bracket it is mounted on): MuJoCo never collides two geoms
                # welded to the world, and their distance never changes
                continue
            best = min(best, mujoco.mj_geomDistance(m, d, int(g1), int(g2), distmax, None))
    return float(best)
