"""Appearance EIG of a view: value against the diagonal Fisher, analytic gradients against
central finite differences, edge cases."""

import numpy as np
import pytest
from scipy.linalg import expm

from kinova_splat.camera import Camera, intrinsics_from_fovy
from kinova_splat.errors import ShapeError, UnknownNameError
from kinova_splat.splat.gaussian_map import GaussianMap
from kinova_splat.splat.info.eig_grad import appearance_eig, appearance_eig_full, eig_weights
from kinova_splat.splat.render import render, render_fisher_diag

FIELDS = ("means", "quats", "log_scales", "opacity_logits", "colors")


def look_at(eye, target, up=(0.0, 0.0, 1.0)) -> np.ndarray:
    """T_world_cam of an OpenCV camera at ``eye`` looking at ``target``."""
    z = np.asarray(target, float) - np.asarray(eye, float)
    z /= np.linalg.norm(z)
    x = np.cross(z, up)
    x /= np.linalg.norm(x)
    T = np.eye(4)
    T[:3, :3] = np.stack([x, np.cross(z, x), z], axis=1)
    T[:3, 3] = eye
    return T


def random_scene(seed, n, width=40, height=30, scale=(0.03, 0.3)):
    rng = np.random.default_rng(seed)
    eye = rng.uniform(-0.5, 0.5, 3) + np.array([0.0, -3.0, 0.5])
    T = look_at(eye, rng.uniform(-0.2, 0.2, 3))
    cam = Camera(intrinsics_from_fovy(rng.uniform(45, 70), width, height), width, height, T)
    q = rng.normal(size=(n, 4))
    g = GaussianMap(
        rng.uniform(-1.0, 1.0, (n, 3)) * [1.2, 1.0, 0.9],
        q / np.linalg.norm(q, axis=1, keepdims=True),
        np.log(rng.uniform(*scale, (n, 3))),
        rng.normal(0.5, 2.0, n),
        rng.uniform(0, 1, (n, 3)),
    )
    return g, cam


def frustum_scene(seed, n, width, height, depth=(1.0, 3.0), scale=(0.005, 0.03)):
    """n Gaussians with means uniformly inside the view (projected pixel uniform)."""
    rng = np.random.default_rng(seed)
    T = look_at([0.1, -2.5, 0.3], [0.0, 0.0, 0.0])
    cam = Camera(intrinsics_from_fovy(60.0, width, height), width, height, T)
    pix = np.stack([rng.uniform(0, width, n), rng.uniform(0, height, n), np.ones(n)], axis=1)
    pc = (pix @ np.linalg.inv(cam.K).T) * rng.uniform(*depth, n)[:, None]
    q = rng.normal(size=(n, 4))
    g = GaussianMap(
        pc @ T[:3, :3].T + T[:3, 3],
        q / np.linalg.norm(q, axis=1, keepdims=True),
        np.log(rng.uniform(*scale, (n, 3))),
        rng.normal(0.0, 2.0, n),
        rng.uniform(0, 1, (n, 3)),
    )
    return g, cam


def random_weights(n, seed, zero_every=(5, 7)):
    rng = np.random.default_rng(seed + 50)
    wc, wo = rng.uniform(0.1, 2.0, (n, 3)), rng.uniform(0.1, 2.0, n)
    wc[:: zero_every[0]] = 0.0  # outside the EIG set: occlude, add nothing
    wo[:: zero_every[1]] = 0.0
    return wc, wo


def fisher_eig(g, cam, wc, wo, **kw):
    F = render_fisher_diag(g, cam, precision="float64", **kw)
    return float(np.sum(np.broadcast_to(wc.T, (3, len(g))).T * F.colors) + wo @ F.opacity_logits)


def twisted(cam, xi):
    """The camera at T_world_cam · exp(ξ^), ξ = (v, ω)."""
    hat = np.zeros((4, 4))
    v, om = xi[:3], xi[3:]
    hat[:3, :3] = [[0, -om[2], om[1]], [om[2], 0, -om[0]], [-om[1], om[0], 0]]
    hat[:3, 3] = v
    return Camera(cam.K, cam.width, cam.height, cam.T_world_cam @ expm(hat))


def fd_twist(g, cam, wc, wo, h, **kw):
    num = np.zeros(6)
    for k in range(6):
        xi = np.zeros(6)
        xi[k] = h
        vp, _ = appearance_eig(g, twisted(cam, xi), wc, wo, with_grad=False, **kw)
        vm, _ = appearance_eig(g, twisted(cam, -xi), wc, wo, with_grad=False, **kw)
        num[k] = (vp - vm) / (2 * h)
    return num


def rel_err(a, b):
    return np.abs(a - b).max() / np.abs(b).max()


CHANNELS = [
    dict(weight_rgb=1.0, weight_depth=1.0),
    dict(weight_rgb=1.0, weight_depth=0.5, weight_alpha=0.25),
    dict(weight_rgb=0.0, weight_depth=2.0),
    dict(weight_rgb=0.7, weight_depth=0.0),
]


# ----------------------------------------------------------------- value = Fisher-based EIG
@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("chan", range(len(CHANNELS)))
def test_value_matches_fisher_diag(seed, chan):
    kw = CHANNELS[chan]
    g, cam = random_scene(seed, 60)
    wc, wo = random_weights(len(g), seed)
    ref = fisher_eig(g, cam, wc, wo, **kw)
    assert ref > 1.0
    r = appearance_eig_full(g, cam, wc, wo, precision="float64", with_grad=False, **kw)
    assert r.value == pytest.approx(ref, rel=1e-11)
    assert r.grad_twist is None and r.per_pixel.shape == (cam.height, cam.width)
    assert r.per_pixel.sum() == pytest.approx(r.value, rel=1e-14)
    assert np.all(r.per_pixel >= 0)
    # the three colour entries of H are equal: [N] weights = the sum of the [N, 3] ones
    v_sum, _ = appearance_eig(g, cam, wc.sum(1), wo, precision="float64", with_grad=False, **kw)
    assert v_sum == pytest.approx(ref, rel=1e-11)
    v32, _ = appearance_eig(g, cam, wc, wo, with_grad=False, **kw)
    assert v32 == pytest.approx(ref, rel=2e-5)


def test_value_with_clamped_and_opaque_gaussians():
    # opaque Gaussians: the 0.999 clamp is active on some pixels and T hits T_min
    g, cam = random_scene(3, 80, scale=(0.1, 0.4))
    g.opacity_logits[::2] = 9.0
    wc, wo = random_weights(len(g), 3)
    kw = dict(weight_rgb=1.0, weight_depth=1.0, weight_alpha=1.0)
    out = render(g, cam, precision="float64")
    assert out.alpha.max() > 1 - 1e-3
    v, _ = appearance_eig(g, cam, wc, wo, precision="float64", with_grad=False, **kw)
    assert v == pytest.approx(fisher_eig(g, cam, wc, wo, **kw), rel=1e-11)


def test_eig_weights_of_a_prior():
    g, cam = random_scene(4, 40)
    prior = render_fisher_diag(g, cam, precision="float64", weight_depth=1.0)
    lam = 0.3
    wc, wo = eig_weights(prior, lam)
    np.testing.assert_allclose(wc, (1.0 / (prior.colors + lam)).sum(1))
    np.testing.assert_allclose(wo, 1.0 / (prior.opacity_logits + lam))
    wc2, wo2 = eig_weights(prior, lam, mask=np.arange(len(g)) < 10)
    assert np.all(wc2[10:] == 0) and np.all(wo2[10:] == 0)
    np.testing.assert_array_equal(wc2[:10], wc[:10])
    with pytest.raises(ShapeError, match="lam"):
        eig_weights(prior, 0.0)


# ----------------------------------------------------------------- gradients vs FD
@pytest.mark.parametrize(
    "seed, n, scale", [(0, 60, (0.03, 0.3)), (1, 30, (0.03, 0.3)), (7, 4, (0.25, 0.6))]
)
def test_twist_gradient_matches_central_differences_float64(seed, n, scale):
    g, cam = random_scene(seed, n, scale=scale)
    wc, wo = random_weights(n, seed)
    kw = dict(weight_rgb=1.0, weight_depth=0.5, weight_alpha=0.25, precision="float64")
    _, grad = appearance_eig(g, cam, wc, wo, **kw)
    num = fd_twist(g, cam, wc, wo, 1e-6, **kw)
    assert np.abs(num).max() > 1.0
    assert rel_err(grad, num) <= 1e-5


def test_twist_gradient_float32_large_scene():
    # ~2e4 Gaussians in view at 80x60.  The value jumps where a contribution crosses a
    # threshold (1/255 cut, footprint edge, T_min): with ~1e6 contributions such jumps lie
    # ~1e-8 apart in ξ here (one at ω_x ≈ -5e-9), so the float64 FD step must be tiny
    # (round-off: ~1e-13 of a value ~1e3, i.e. ~1e-7 relative on the gradient at h = 2e-9)
    g, cam = frustum_scene(0, 20000, 80, 60)
    out = render(g, cam)
    assert out._ctx.frame.order.shape[0] > 19000 and out.n_contrib.mean() > 20
    wc, wo = random_weights(len(g), 0)
    kw = dict(weight_rgb=1.0, weight_depth=1.0)
    v32, g32 = appearance_eig(g, cam, wc, wo, forward=out, **kw)
    v64, g64 = appearance_eig(g, cam, wc, wo, precision="float64", **kw)
    assert v32 == pytest.approx(v64, rel=1e-5)
    num = fd_twist(g, cam, wc, wo, 2e-9, precision="float64", **kw)
    assert rel_err(g32, num) <= 1e-3
    assert rel_err(g64, num) <= 1e-5


def _perturbed(g, field, idx, h):
    gp = GaussianMap.__new__(GaussianMap)  # skip re-normalisation of quats on purpose
    for f in FIELDS:
        setattr(gp, f, getattr(g, f).copy())
    getattr(gp, field)[idx] += h
    return gp


def test_parameter_gradients_match_central_differences():
    # few big Gaussians: no footprint edge is crossed
    g, cam = random_scene(7, 4, width=20, height=16, scale=(0.25, 0.6))
    g.opacity_logits[:] = np.array([2.0, 0.5, -0.5, 1.0])
    wc, wo = random_weights(4, 7, zero_every=(3, 4))
    kw = dict(weight_rgb=1.0, weight_depth=0.5, weight_alpha=0.25, precision="float64")
    r = appearance_eig_full(g, cam, wc, wo, param_grads=True, **kw)
    np.testing.assert_array_equal(r.grads.cam_twist, r.grad_twist)
    h = 1e-6
    for field in FIELDS:
        arr = getattr(g, field)
        num = np.zeros_like(arr)
        for idx in np.ndindex(arr.shape):
            vp, vm = (
                appearance_eig(_perturbed(g, field, idx, s), cam, wc, wo, with_grad=False, **kw)[0]
                for s in (h, -h)
            )
            num[idx] = (vp - vm) / (2 * h)
        ana = getattr(r.grads, field)
        assert np.abs(num).max() > 1e-2, field
        np.testing.assert_allclose(ana, num, rtol=0, atol=1e-5 * np.abs(num).max(), err_msg=field)


def test_forward_reuse_and_determinism():
    g, cam = random_scene(5, 50)
    wc, wo = random_weights(len(g), 5)
    out = render(g, cam)
    a = appearance_eig(g, cam, wc, wo, forward=out)
    b = appearance_eig(g, cam, wc, wo)
    assert a[0] == b[0]
    np.testing.assert_array_equal(a[1], b[1])
    # a forward of another precision is not reused (it would be wrong): recomputed
    c = appearance_eig(g, cam, wc, wo, forward=out, precision="float64")
    assert c[0] == pytest.approx(a[0], rel=1e-5)


@pytest.mark.parametrize("precision", ["float64", "float32"])
def test_twist_only_chain_equals_full_chain(precision):
    # without param_grads the twist goes through gauss_backward_twist (no map parameters)
    g, cam = random_scene(11, 200, width=50, height=40, scale=(0.02, 0.2))
    wc, wo = random_weights(len(g), 11)
    full = appearance_eig_full(g, cam, wc, wo, param_grads=True, precision=precision)
    fast = appearance_eig_full(g, cam, wc, wo, precision=precision)
    assert fast.grads is None and full.value == fast.value
    np.testing.assert_allclose(fast.grad_twist, full.grad_twist, rtol=1e-12, atol=1e-12)


# ----------------------------------------------------------------- edge cases
def test_empty_map_and_zero_weights():
    cam = Camera(intrinsics_from_fovy(60, 20, 10), 20, 10, np.eye(4))
    v, gr = appearance_eig(GaussianMap.empty(), cam, np.zeros(0), np.zeros(0))
    assert v == 0.0
    np.testing.assert_array_equal(gr, np.zeros(6))
    g, cam = random_scene(6, 30)
    n = len(g)
    for wc, wo, kw in [
        (np.zeros(n), np.zeros(n), {}),
        (np.zeros((n, 3)), np.ones(n), dict(weight_rgb=0.0, weight_depth=0.0)),
    ]:
        r = appearance_eig_full(g, cam, wc, wo, param_grads=True, **kw)
        assert r.value == 0.0
        np.testing.assert_array_equal(r.grad_twist, np.zeros(6))
        for f in FIELDS:
            assert np.all(getattr(r.grads, f) == 0), f


def test_weighted_gaussians_out_of_view_give_zero():
    g, cam = random_scene(8, 40)
    wc, wo = np.zeros(len(g)), np.zeros(len(g))
    behind = cam.T_world_cam[:3, 3] - 1.0 * cam.forward  # behind the camera: culled
    g.means[0] = behind
    wc[0], wo[0] = 1.0, 1.0
    v, gr = appearance_eig(g, cam, wc, wo, precision="float64")
    assert v == 0.0
    np.testing.assert_array_equal(gr, np.zeros(6))


def test_unweighted_gaussians_only_occlude():
    # weights on a subset: the others occlude (value differs from the subset rendered alone)
    g, cam = random_scene(9, 60)
    wc, wo = random_weights(len(g), 9)
    keep = np.arange(len(g)) % 2 == 0
    wc[~keep], wo[~keep] = 0.0, 0.0
    v_all, _ = appearance_eig(g, cam, wc, wo, precision="float64", with_grad=False)
    idx = np.flatnonzero(keep)
    v_sub, _ = appearance_eig(
        g.subset(idx), cam, wc[idx], wo[idx], precision="float64", with_grad=False
    )
    assert v_all > 0 and v_sub > v_all  # removing occluders exposes the weighted ones


def test_api_errors():
    g, cam = random_scene(10, 5)
    with pytest.raises(ShapeError, match="w_color"):
        appearance_eig(g, cam, np.ones(4), np.ones(5))
    with pytest.raises(ShapeError, match="w_opacity"):
        appearance_eig(g, cam, np.ones(5), np.full(5, np.nan))
    with pytest.raises(ShapeError, match="weight_depth"):
        appearance_eig(g, cam, np.ones(5), np.ones(5), weight_depth=-1.0)
    with pytest.raises(UnknownNameError):
        appearance_eig(g, cam, np.ones(5), np.ones(5), precision="float16")


def test_the_eig_and_its_gradient_do_not_depend_on_the_thread_count():
    """The perception row runs the EIG kernels on numba's threads (``threads=None``); the
    experiment pool gives its workers fewer.  Every tile and every Gaussian is its own
    work item, so one thread and every thread give bitwise the same numbers."""
    import numba

    n_max = numba.config.NUMBA_NUM_THREADS
    if n_max < 2:
        pytest.skip("numba has one thread here")
    g, cam = random_scene(11, 400, width=80, height=60)
    wc, wo = random_weights(len(g), 11)
    old = numba.get_num_threads()
    out = []
    try:
        for n in (1, n_max):
            numba.set_num_threads(n)
            r = appearance_eig_full(g, cam, wc, wo, precision="float32")
            out.append((r.value, r.grad_twist.copy(), r.per_pixel.copy()))
    finally:
        numba.set_num_threads(old)
    assert out[0][0] == out[1][0] and out[0][0] > 0
    np.testing.assert_array_equal(out[0][1], out[1][1])
    np.testing.assert_array_equal(out[0][2], out[1][2])
