"""FisherRF's prior recomputed on the current map from every integrated view."""

import numpy as np

from kinova_splat.nbv import SelectionContext, ViewCandidate, make_selector
from kinova_splat.sim.shelf_env import ShelfEnv
from kinova_splat.splat.info.fisher import FisherPrior, observed_fisher
from kinova_splat.splat.mapping import MapperConfig, OnlineMapper
from kinova_splat.splat.mapping.mapper import in_view


def _mapper_with_frames():
    env = ShelfEnv(width=80, height=60)
    cfg = MapperConfig(n_iters=3)
    mapper = OnlineMapper(cfg, seed=0)
    home = env.robot.configuration("home")
    for off in ([0.0] * 7, [0.3] + [0.0] * 6, [-0.3] + [0.0] * 6):
        env.reset(home + np.asarray(off))
        mapper.integrate(env.render_rgbd())
    return env, mapper


def test_recomputed_prior_is_every_views_information_about_the_current_map():
    env, mapper = _mapper_with_frames()
    stale = mapper.fisher_prior.copy()
    held = mapper.fisher_prior  # a holder of the object (e.g. the perception row)
    t = mapper.recompute_fisher_prior()
    assert t > 0 and held is mapper.fisher_prior
    # reference: a fresh prior, each view's H_obs of the current map (same culling and
    # resolution as the mapper), added in order
    cfg, g = mapper.config, mapper.gmap
    ref = FisherPrior(len(g), held.params, held.lam)
    for cam in mapper.cameras:
        idx = in_view(g, cam)
        fcam = cam.scaled(*cfg.fisher_resolution)
        H = np.zeros_like(ref.H)
        H[idx] = observed_fisher(
            g.subset(idx),
            fcam,
            weight_rgb=cfg.fisher_weight_rgb,
            weight_depth=cfg.fisher_weight_depth,
            params=held.params,
        )
        ref.add(H, fcam.width * fcam.height)
    assert held.n_views == len(mapper.cameras) == 3
    np.testing.assert_allclose(held.H, ref.H, rtol=1e-10, atol=1e-12)
    # the accumulated prior is stale: it differs from the information on the current map
    assert stale.H.shape == held.H.shape
    assert not np.allclose(stale.H, held.H)


def test_fisherrf_recomputes_the_prior_before_selecting():
    env, mapper = _mapper_with_frames()
    before = mapper.fisher_prior.H.copy()
    cams = []
    for off in ([0.2] + [0.0] * 6, [0.0, 0.2] + [0.0] * 5):
        env.reset(env.robot.configuration("home") + np.asarray(off))
        cams.append(ViewCandidate(env.q_ref, env.wrist_camera(), env.target))
    sel = make_selector("fisherrf", seed=0)
    picks = sel.select(cams, 1, SelectionContext(gmap=mapper.gmap, mapper=mapper))
    assert len(picks) == 1 and sel.prior_time_s > 0
    assert not np.allclose(before, mapper.fisher_prior.H)
    off = make_selector("fisherrf", seed=0, recompute_prior=False)
    t0 = off.prior_time_s
    off.select(cams, 1, SelectionContext(gmap=mapper.gmap, mapper=mapper))
    assert off.prior_time_s == t0 == 0.0
