import numpy as np
import pytest

from kinova_splat.camera import Camera, intrinsics_from_fovy
from kinova_splat.errors import ShapeError, UnknownNameError
from kinova_splat.splat.gaussian_map import GaussianMap, logit
from kinova_splat.splat.info.fisher import (
    ALL_PARAMS,
    DEFAULT_PARAMS,
    FisherPrior,
    eig,
    eig_batch,
    greedy_select,
    observed_fisher,
    param_columns,
)

torch = pytest.importorskip("torch")
from kinova_splat.splat.render import reference  # noqa: E402


def look_at(eye, target, up=(0.0, 0.0, 1.0)) -> np.ndarray:
    z = np.asarray(target, float) - np.asarray(eye, float)
    z /= np.linalg.norm(z)
    x = np.cross(z, up)
    x /= np.linalg.norm(x)
    T = np.eye(4)
    T[:3, :3] = np.stack([x, np.cross(z, x), z], axis=1)
    T[:3, 3] = eye
    return T


def scene(n=6, seed=0):
    rng = np.random.default_rng(seed)
    means = rng.uniform(-0.4, 0.4, (n, 3))
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    return GaussianMap(
        means,
        q,
        np.log(rng.uniform(0.1, 0.3, (n, 3))),
        logit(rng.uniform(0.3, 0.9, n)),
        rng.uniform(0, 1, (n, 3)),
    )


def camera(eye, w=12, h=10):
    return Camera(intrinsics_from_fovy(55, w, h), w, h, look_at(eye, [0.0, 0.0, 0.0]))


def test_observed_fisher_matches_per_pixel_autograd():
    g, cam = scene(), camera([0.3, -2.5, 0.4])
    H = observed_fisher(g, cam, params=ALL_PARAMS, precision="float64")
    ref = reference.fisher_diag_bruteforce(g, cam, weight_rgb=1.0, weight_depth=1.0)
    cols = param_columns(ALL_PARAMS)
    for p in ALL_PARAMS:
        b = getattr(ref, p).reshape(len(g), -1)
        assert b.max() > 0, p
        np.testing.assert_allclose(H[:, cols[p]], b, rtol=1e-8, atol=1e-12 * b.max(), err_msg=p)
    # the default drops rotation and keeps the other columns unchanged
    Hd = observed_fisher(g, cam, precision="float64")
    assert Hd.shape == (len(g), 10)
    for p in DEFAULT_PARAMS:
        np.testing.assert_allclose(Hd[:, param_columns()[p]], H[:, cols[p]], rtol=1e-12)


def test_observed_fisher_squares_each_pixel_before_summing():
    # brute force with torch autograd directly: one backward per pixel and channel
    g, cam = scene(3, 1), camera([0.2, -2.0, 0.3], 6, 5)
    params = reference._params(g, True)
    out = reference.render_torch(params, cam.K, cam.T_cam_world, cam.width, cam.height)
    acc = torch.zeros_like(params["colors"])
    for c in range(3):
        for val in out["rgb_raw"][..., c].reshape(-1):
            (gc,) = torch.autograd.grad(val, [params["colors"]], retain_graph=True)
            acc += gc * gc
    H = observed_fisher(g, cam, weight_depth=0.0, precision="float64")
    np.testing.assert_allclose(H[:, param_columns()["colors"]], acc.numpy(), rtol=1e-8)


def test_eig_decreases_once_the_view_is_integrated():
    g = scene(40, 2)
    cams = [camera(e, 40, 30) for e in ([0.3, -2.5, 0.4], [2.0, -1.0, 0.8], [-2.0, -1.5, 0.2])]
    prior = FisherPrior(len(g))
    for c in cams[1:]:
        prior.add(observed_fisher(g, c), c.width * c.height)
    before = eig(g, prior, cams[0])
    prior.add(observed_fisher(g, cams[0]), cams[0].width * cams[0].height)
    after = eig(g, prior, cams[0])
    assert after < 0.5 * before
    # with only the view itself in the prior every observed entry scores H/(H+λ) <= 1
    solo = FisherPrior(len(g))
    solo.add(observed_fisher(g, cams[0]), 1200)
    assert eig(g, solo, cams[0]) <= 10 * len(g) + 1e-9


def test_eig_subset_resolution_and_batch():
    g = scene(40, 3)
    cams = [camera(e, 80, 60) for e in ([0.3, -2.5, 0.4], [2.0, -1.0, 0.8], [-2.0, -1.5, 0.2])]
    prior = FisherPrior(len(g))
    prior.add(observed_fisher(g, cams[1]), 80 * 60)
    full = eig(g, prior, cams[0])
    mask = np.zeros(len(g), dtype=bool)
    mask[:20] = True
    a, b = eig(g, prior, cams[0], mask), eig(g, prior, cams[0], np.flatnonzero(~mask))
    assert a > 0 and b > 0
    np.testing.assert_allclose(a + b, full, rtol=1e-9)
    np.testing.assert_allclose(eig(g, prior, cams[0], np.flatnonzero(mask)), a, rtol=1e-12)
    # lower resolution: rescaled to the prior's reference pixel count, same order of size
    low = eig(g, prior, cams[0], resolution=(40, 30))
    assert 0.5 * full < low < 2.0 * full
    batch = eig_batch(g, prior, cams, resolution=(40, 30))
    assert batch.shape == (3,)
    np.testing.assert_allclose(batch[0], low, rtol=1e-12)
    with pytest.raises(ShapeError):
        eig(g, prior, cams[0], np.zeros(3, dtype=bool))
    with pytest.raises(ShapeError):
        eig(g.subset(np.arange(10)), prior, cams[0])
    with pytest.raises(UnknownNameError):
        FisherPrior(3, params=("means", "rotation"))


def test_greedy_batch_adds_the_chosen_view_to_a_copy_of_the_prior():
    g = scene(40, 4)
    eyes = ([0.3, -2.5, 0.4], [0.32, -2.5, 0.41], [2.0, -1.0, 0.8], [-2.0, -1.5, 0.2])
    cams = [camera(e, 40, 30) for e in eyes]
    prior = FisherPrior(len(g))
    prior.add(observed_fisher(g, cams[3]), 1200)
    H0 = prior.H.copy()
    scores = eig_batch(g, prior, cams)
    chosen, gains = greedy_select(g, prior, cams, 3)
    np.testing.assert_array_equal(prior.H, H0)  # the caller's prior is untouched
    assert chosen[0] == int(np.argmax(scores))
    np.testing.assert_allclose(gains[0], scores.max(), rtol=1e-9)
    assert len(set(chosen)) == 3
    # views 0 and 1 are near duplicates: after one is chosen the other loses most value
    if chosen[0] in (0, 1):
        other = 1 - chosen[0]
        work = prior.copy()
        work.add(observed_fisher(g, cams[chosen[0]]), 1200)
        assert eig(g, work, cams[other]) < 0.5 * scores[other]
    assert gains[1] <= gains[0]


def test_prior_reindexing():
    p = FisherPrior(3)
    p.add(np.ones((3, 10)), 100)
    p.extend(2)
    assert len(p) == 5 and p.H[3:].sum() == 0
    p.keep(np.array([0, 4]))
    np.testing.assert_array_equal(p.H[:, 0], [1.0, 0.0])
    p.add(np.ones((2, 10)), 400)  # 4x the pixels: counted at a quarter
    np.testing.assert_allclose(p.H[:, 0], [1.25, 0.25])
    with pytest.raises(ShapeError):
        p.add(np.ones((3, 10)), 100)


def test_damped_lambda_and_the_eig_split_by_parameter_group():
    from kinova_splat.experiments.eig_study import eig_parts
    from kinova_splat.splat.info.fisher import damped_lambda, param_columns

    g = scene(40, 3)
    cams = [camera(e, 40, 30) for e in ([0.3, -2.5, 0.4], [2.0, -1.0, 0.8])]
    prior = FisherPrior(len(g))
    prior.add(observed_fisher(g, cams[1]), cams[1].width * cams[1].height)
    lam = damped_lambda(prior, rel=0.1)
    for sl in param_columns(prior.params).values():  # λ = max(λ_FisherRF, 0.1 · median > 0)
        block = prior.H[:, sl]
        assert np.all(lam[sl] == max(prior.lam, 0.1 * np.median(block[block > 0])))
    # eig with a per-column λ equals the sum written out; the groups add up to the whole
    H = observed_fisher(g, cams[0])
    expect = prior.scale_for(cams[0].width * cams[0].height) * np.sum(H / (prior.H + lam))
    assert eig(g, prior, cams[0], lam=lam) == pytest.approx(expect, rel=1e-12)
    parts = eig_parts(g, prior, cams[0], resolution=(40, 30))
    assert parts["appearance"] + parts["geometry"] == pytest.approx(parts["all"], rel=1e-12)
    assert parts["all"] == pytest.approx(expect, rel=1e-9)
    # the range term: the colour observation over the means' prior along each ray
    cols = param_columns(prior.params)
    d = g.means - cams[0].T_world_cam[:3, 3]
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    c0, m0 = cols["colors"].start, cols["means"].start
    prior_range = np.sum(d * d * prior.H[:, cols["means"]], axis=1)
    scale = prior.scale_for(cams[0].width * cams[0].height)
    rng_ref = np.sum(scale * H[:, c0] / (prior_range + lam[m0]))
    assert parts["range"] == pytest.approx(rng_ref, rel=1e-6) and parts["range"] > 0
    # a larger λ can only lower every term: the damped EIG is below FisherRF's
    assert np.all(lam >= prior.lam)
    assert eig(g, prior, cams[0], lam=lam) < eig(g, prior, cams[0])
