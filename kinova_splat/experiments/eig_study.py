"""Does the perception row's EIG rank views as the EIG over every parameter does?

The perception row's EIG covers the appearance parameters (colour, opacity) of the masked
Gaussians, for which an exact camera-pose gradient exists
(:mod:`kinova_splat.splat.info.eig_grad`); FisherRF's EIG also covers the geometry
(means, scales).  This study measures, on the map of a scene's start views, how the two
rank candidate views: for ``n`` views sampled around the scene's candidate region it
computes, per view, the damped EIG (:func:`~kinova_splat.splat.info.fisher.damped_lambda`)
of the appearance columns, of the geometry columns and of all of them, from one diagonal
Fisher render, and returns Spearman's rank correlations.

``python -m kinova_splat.experiments.eig_study [SCENE ...] [--n 40]`` prints them.
"""

from __future__ import annotations

import argparse
import os

import numpy as np


def eig_parts(gmap, prior, camera, resolution=(80, 60)) -> dict[str, float]:
    """The damped EIG of one view split by parameter group: ``appearance`` (colours and
    opacity), ``geometry`` (means and log-scales), ``all``, and ``range``: the perception
    row's geometry term (each Gaussian's position along its viewing ray, observed through
    the depth channel; :mod:`kinova_splat.cbf.barriers.perception`, "Geometry")."""
    from kinova_splat.splat.info.fisher import (
        damped_eig_terms,
        damped_lambda,
        param_columns,
        range_prior,
    )

    G = damped_eig_terms(gmap, prior, camera, resolution)
    cols = param_columns(prior.params)
    part = {k: float(G[:, sl].sum()) for k, sl in cols.items()}
    lam = damped_lambda(prior)
    c0, m = cols["colors"].start, cols["means"]
    # the view's w_rgb·Σ_p w_ip² (rescaled like the prior), recovered from the colour term;
    # with w_rgb = w_depth = 1 it is also the range observation
    obs = G[:, c0] * (prior.H[:, c0] + lam[c0])
    prior_range = range_prior(gmap.means, prior.H[:, m], camera.T_world_cam[:3, 3])
    return {
        "appearance": part.get("colors", 0.0) + part.get("opacity_logits", 0.0),
        "geometry": part.get("means", 0.0) + part.get("log_scales", 0.0),
        "range": float(np.sum(obs / (prior_range + lam[m.start]))),
        "all": float(G.sum()),
    }


def study(scene: str, n: int = 40, seed: int = 0) -> dict:
    """Spearman correlations over ``n`` sampled views of ``scene`` after its start views."""
    from scipy.stats import spearmanr

    from kinova_splat.experiments.region import candidate_region
    from kinova_splat.experiments.shelf import ShelfRun, quick_config
    from kinova_splat.nbv import sample_view_poses

    run = ShelfRun("random", "safety_only", seed, quick_config(scene))
    run.initial_map()
    lo, hi = candidate_region(run.env)
    rng = np.random.default_rng(seed)
    base = run.robot.T_world_base[:3, 3]
    away = 0.5 * (lo + hi) - base
    away[2] = 0.0
    poses = sample_view_poses(rng, n, lo, hi, approach=away / np.linalg.norm(away))
    rows = []
    for T, _ in poses:
        cam = run.env.wrist_camera()
        cam.T_world_cam = T
        rows.append(eig_parts(run.mapper.gmap, run.mapper.fisher_prior, cam))
    a = np.array([r["appearance"] for r in rows])
    g = np.array([r["geometry"] for r in rows])
    t = np.array([r["all"] for r in rows])
    ar = a + np.array([r["range"] for r in rows])  # the perception row's EIG
    return {
        "scene": os.path.basename(scene),
        "views": len(rows),
        "gaussians": len(run.mapper.gmap),
        "spearman_appearance_all": float(spearmanr(a, t).statistic),
        "spearman_appearance_range_all": float(spearmanr(ar, t).statistic),
        "spearman_appearance_geometry": float(spearmanr(a, g).statistic),
        "appearance_share_median": float(np.median(a / np.maximum(t, 1e-12))),
        "appearance_range_share_median": float(np.median(ar / np.maximum(t, 1e-12))),
        "same_best_view": bool(np.argmax(a) == np.argmax(t)),
        "same_best_view_range": bool(np.argmax(ar) == np.argmax(t)),
    }


def main(argv=None) -> None:
    os.environ.setdefault("MUJOCO_GL", "egl")
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("scenes", nargs="*", default=["scenes/shelf.xml"])
    p.add_argument("--n", type=int, default=40)
    args = p.parse_args(argv)
    for s in args.scenes:
        print(study(s, n=args.n), flush=True)


if __name__ == "__main__":
    main()
