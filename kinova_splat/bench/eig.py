"""Benchmark suite ``eig``: the appearance EIG of a view and its camera-twist gradient.

Cases, at 80x60 and 160x120 on the 2e4-Gaussian scene of the ``render`` suite (all in
view), numba backend in float32, EIG weights uniform in [0.1, 2] on every Gaussian, RGB and
depth channels:

* ``eig_value``: :func:`appearance_eig` without gradient (one forward sweep);
* ``eig_value_grad``: value and ∂EIG/∂ξ (forward + one reverse sweep + chain rule);
* ``eig_fd12``: the 12 value evaluations of a central finite difference over the six
  twist directions (what the analytic gradient replaces).

``ratios["fd12_over_analytic_WxH"]`` = eig_fd12 / eig_value_grad (project target >= 5).

>>> from kinova_splat.bench import run_suite
>>> _ = run_suite("eig", quick=True)  # doctest: +SKIP
"""

from __future__ import annotations

import numpy as np

from kinova_splat.bench import Suite, time_call
from kinova_splat.bench.render import bench_camera, synthetic_scene
from kinova_splat.camera import Camera
from kinova_splat.splat.info.eig_grad import appearance_eig


def _twisted(cam: Camera, xi: np.ndarray) -> Camera:
    from scipy.linalg import expm

    hat = np.zeros((4, 4))
    v, om = xi[:3], xi[3:]
    hat[:3, :3] = [[0, -om[2], om[1]], [om[2], 0, -om[0]], [-om[1], om[0], 0]]
    hat[:3, 3] = v
    return Camera(cam.K, cam.width, cam.height, cam.T_world_cam @ expm(hat))


def run(quick: bool = False) -> Suite:
    suite = Suite("eig")
    n = 20_000
    reps = 5 if quick else 21
    g = synthetic_scene(n)
    rng = np.random.default_rng(2)
    wc, wo = rng.uniform(0.1, 2.0, n), rng.uniform(0.1, 2.0, n)
    kw = dict(weight_rgb=1.0, weight_depth=1.0)
    h = 1e-4
    for W, H in [(80, 60), (160, 120)]:
        cam = bench_camera(W, H)
        cams = [_twisted(cam, s * h * e) for e in np.eye(6) for s in (1.0, -1.0)]
        params = {"W": W, "H": H, "N": n}

        def value(_i, cam=cam):
            appearance_eig(g, cam, wc, wo, with_grad=False, **kw)

        def value_grad(_i, cam=cam):
            appearance_eig(g, cam, wc, wo, **kw)

        def fd12(_i, cams=cams):
            vals = [appearance_eig(g, c, wc, wo, with_grad=False, **kw)[0] for c in cams]
            return (np.array(vals[0::2]) - np.array(vals[1::2])) / (2 * h)

        suite.results.append(time_call(value, reps, 3, "eig_value", params))
        suite.results.append(time_call(value_grad, reps, 3, "eig_value_grad", params))
        suite.results.append(time_call(fd12, max(3, reps // 4), 1, "eig_fd12", params))
        ana = suite.get("eig_value_grad", W=W, H=H).median_ms
        fd = suite.get("eig_fd12", W=W, H=H).median_ms
        suite.ratios[f"fd12_over_analytic_{W}x{H}"] = fd / ana
    return suite
