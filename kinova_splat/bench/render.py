"""Benchmark suite ``render``: RGB-D rendering of dense synthetic splat scenes.

Cases: ``render_rgbd`` (forward) and ``render_rgbd_fwd_bwd`` (forward + backward for an
RGB + depth loss) at 160x120 and 320x240 for 2e4 and 1e5 Gaussians, all in view, numba
backend in float32; the PyTorch reference at 160x120 / 2e4 only, with few repetitions.
``params.per_pixel`` is the mean number of Gaussians composited per pixel.

Scene: a back wall, a floor and two boxes in front of the camera, covered by flat
Gaussians (thin along the surface normal) whose size shrinks as 1/√N, so the overlap per
pixel stays similar across N.

>>> from kinova_splat.bench import run_suite
>>> _ = run_suite("render", quick=True)  # doctest: +SKIP
"""

from __future__ import annotations

import numpy as np

from kinova_splat.bench import Suite, time_call
from kinova_splat.camera import Camera, intrinsics_from_fovy
from kinova_splat.splat.gaussian_map import GaussianMap, logit
from kinova_splat.splat.render import render, render_backward

# camera-frame boxes (centre [3], half-extent [3]) whose faces carry the Gaussians
_BOXES = [
    (np.array([0.0, 0.0, 3.2]), np.array([2.6, 2.0, 0.01])),  # back wall
    (np.array([0.0, 1.0, 2.0]), np.array([2.4, 0.01, 1.2])),  # floor (y down)
    (np.array([-0.6, 0.5, 2.1]), np.array([0.35, 0.5, 0.35])),  # box
    (np.array([0.7, 0.65, 1.6]), np.array([0.25, 0.35, 0.25])),  # box
]
_CAM_POSE = np.array(  # T_world_cam: camera at (0.3, -2, 1.2) looking along +y, OpenCV axes
    [[1.0, 0.0, 0.0, 0.3], [0.0, 0.0, 1.0, -2.0], [0.0, -1.0, 0.0, 1.2], [0.0, 0.0, 0.0, 1.0]]
)


def bench_camera(width: int, height: int) -> Camera:
    return Camera(intrinsics_from_fovy(60.0, width, height), width, height, _CAM_POSE)


def synthetic_scene(n: int, seed: int = 0) -> GaussianMap:
    """``n`` Gaussians on the faces of :data:`_BOXES`, all projecting into the bench camera."""
    rng = np.random.default_rng(seed)
    cam = bench_camera(160, 120)
    faces = []  # (centre, normal axis, half extents)
    for c, h in _BOXES:
        for ax in range(3):
            for sgn in (-1.0, 1.0):
                fc = c.copy()
                fc[ax] += sgn * h[ax]
                ext = h.copy()
                ext[ax] = 0.0
                area = 4 * np.prod(np.delete(h, ax))
                faces.append((fc, ax, ext, area))
    areas = np.array([f[3] for f in faces])
    pts: list[np.ndarray] = []
    axes: list[np.ndarray] = []
    while sum(len(p) for p in pts) < n:
        m = 4 * n
        k = rng.choice(len(faces), size=m, p=areas / areas.sum())
        fc = np.stack([faces[i][0] for i in k])
        ext = np.stack([faces[i][2] for i in k])
        p_cam = fc + rng.uniform(-1, 1, (m, 3)) * ext
        uv = p_cam[:, :2] / p_cam[:, 2:] @ cam.K[:2, :2].T + cam.K[:2, 2]
        ok = (uv[:, 0] > 0) & (uv[:, 0] < 160) & (uv[:, 1] > 0) & (uv[:, 1] < 120)
        pts.append(p_cam[ok])
        axes.append(np.array([faces[i][1] for i in k])[ok])
    p_cam = np.concatenate(pts)[:n]
    normal_axis = np.concatenate(axes)[:n]
    # visible surface area ~ 9 m² at these depths; tangent std ≈ spacing
    t = 1.0 * np.sqrt(9.0 / n)
    scales = t * rng.uniform(0.6, 1.4, (n, 3))
    scales[np.arange(n), normal_axis] = 0.1 * t
    # small random tilt of each surfel
    half = 0.15 * rng.normal(size=(n, 3))
    quats = np.concatenate([np.ones((n, 1)), half], axis=1)
    quats /= np.linalg.norm(quats, axis=1, keepdims=True)
    base = rng.uniform(0.1, 0.9, (len(_BOXES), 3))
    owner = np.argmin([np.abs(p_cam - c) @ (1 / (h + 1e-3)) for c, h in _BOXES], axis=0)
    colors = np.clip(base[owner] + 0.08 * rng.normal(size=(n, 3)), 0, 1)
    R, tr = _CAM_POSE[:3, :3], _CAM_POSE[:3, 3]
    means = p_cam @ R.T + tr
    return GaussianMap(means, quats, np.log(scales), logit(rng.uniform(0.3, 0.95, n)), colors)


def run(quick: bool = False) -> Suite:
    suite = Suite("render")
    sizes = [(160, 120)] if quick else [(160, 120), (320, 240)]
    counts = [20_000] if quick else [20_000, 100_000]
    reps = 5 if quick else 21
    rng = np.random.default_rng(1)
    for n in counts:
        g = synthetic_scene(n)
        for W, H in sizes:
            cam = bench_camera(W, H)
            out = render(g, cam)
            assert out.n_contrib is not None  # the numba backend counts them
            per_px = float(out.n_contrib.mean())
            params = {"W": W, "H": H, "N": n, "per_pixel": round(per_px, 1)}
            grad_rgb = rng.normal(size=(H, W, 3))
            grad_depth = rng.normal(size=(H, W))

            def fwd(_i, g=g, cam=cam):
                render(g, cam)

            def fwd_bwd(_i, g=g, cam=cam, grad_rgb=grad_rgb, grad_depth=grad_depth):
                o = render(g, cam)
                render_backward(g, cam, grad_rgb=grad_rgb, grad_depth=grad_depth, forward=o)

            suite.results.append(time_call(fwd, reps, 3, "render_rgbd", params))
            suite.results.append(time_call(fwd_bwd, reps, 3, "render_rgbd_fwd_bwd", params))
            if (W, H, n) == (160, 120, 20_000):

                def ref_fwd(_i, g=g, cam=cam):
                    render(g, cam, backend="reference")

                def ref_fwd_bwd(_i, g=g, cam=cam, grad_rgb=grad_rgb, grad_depth=grad_depth):
                    render_backward(
                        g, cam, grad_rgb=grad_rgb, grad_depth=grad_depth, backend="reference"
                    )

                nr = 2 if quick else 3
                p = dict(params, backend="reference")
                r1 = time_call(ref_fwd, nr, 1, "render_rgbd", p)
                r2 = time_call(ref_fwd_bwd, nr, 1, "render_rgbd_fwd_bwd", p)
                suite.results += [r1, r2]
                fast1 = suite.get("render_rgbd", W=W, H=H, N=n)
                fast2 = suite.get("render_rgbd_fwd_bwd", W=W, H=H, N=n)
                suite.ratios["reference_over_fast"] = r1.median_ms / fast1.median_ms
                suite.ratios["reference_over_fast_fwd_bwd"] = r2.median_ms / fast2.median_ms
    return suite
