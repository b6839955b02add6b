"""Benchmark suite ``perception``: the information terms the perception barrier evaluates.

Cases (one function per case, listed in :data:`CASES`; add a case by appending one):

* ``eig_view``: :func:`~kinova_splat.splat.fisher.eig` of one view (render + diagonal
  Fisher over RGB and depth + the trace against a prior), target ≤ 40 ms at 160x120
  with 2e4 Gaussians; also at 80x60 (the perception barrier's resolution);
* ``eig_batch_64``: :func:`~kinova_splat.splat.fisher.eig_batch` over 64 candidate views.

Maps: the synthetic splat scene of the ``render`` suite (2e4 and 1e5 Gaussians, all in
view of the bench camera); candidates are the bench camera moved by up to ±0.3 m and
turned by up to ±0.1 rad; the prior holds the information of 4 other such views.
``params`` state the resolution (W, H) and the map size N.

>>> from kinova_splat.bench import run_suite
>>> _ = run_suite("perception", quick=True)  # doctest: +SKIP
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from kinova_splat.bench import Suite, time_call
from kinova_splat.bench.render import bench_camera, synthetic_scene
from kinova_splat.sim.camera import Camera
from kinova_splat.splat.fisher import FisherPrior, eig, eig_batch, observed_fisher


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


CASES = [_case_eig_view, _case_eig_batch_64]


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
    return suite
