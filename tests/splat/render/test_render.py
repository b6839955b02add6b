"""The numba renderer against the PyTorch reference, finite differences and edge cases."""

import subprocess
import sys

import numpy as np
import pytest
from scipy.linalg import expm

from kinova_splat.camera import Camera, intrinsics_from_fovy
from kinova_splat.errors import BackendUnavailableError, ShapeError, UnknownNameError
from kinova_splat.splat.gaussian_map import GaussianMap
from kinova_splat.splat.render import (
    RenderGrads,
    gsplat_available,
    render,
    render_backward,
    render_fisher_diag,
)

torch = pytest.importorskip("torch")
from kinova_splat.splat.render import reference  # noqa: E402

FIELDS = ("means", "quats", "log_scales", "opacity_logits", "colors")
GRAD_FIELDS = FIELDS + ("cam_twist",)
BG = np.array([0.2, 0.5, 0.9])


def look_at(eye, target, up=(0.0, 0.0, 1.0)) -> np.ndarray:
    """T_world_cam of an OpenCV camera at ``eye`` looking at ``target``."""
    z = np.asarray(target, float) - np.asarray(eye, float)
    z /= np.linalg.norm(z)
    x = np.cross(z, up)
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    T = np.eye(4)
    T[:3, :3] = np.stack([x, y, z], axis=1)
    T[:3, 3] = eye
    return T


def random_scene(seed, n, width=40, height=30, scale=(0.03, 0.3)):
    rng = np.random.default_rng(seed)
    eye = rng.uniform(-0.5, 0.5, 3) + np.array([0.0, -3.0, 0.5])
    T = look_at(eye, rng.uniform(-0.2, 0.2, 3))
    cam = Camera(intrinsics_from_fovy(rng.uniform(45, 70), width, height), width, height, T)
    means = rng.uniform(-1.0, 1.0, (n, 3)) * [1.2, 1.0, 0.9]
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    g = GaussianMap(
        means,
        q,
        np.log(rng.uniform(*scale, (n, 3))),
        rng.normal(0.5, 2.0, n),
        rng.uniform(0, 1, (n, 3)),
    )
    return g, cam


def loss_weights(cam, seed=0):
    rng = np.random.default_rng(seed + 100)
    H, W = cam.height, cam.width
    return dict(
        grad_rgb=rng.normal(size=(H, W, 3)),
        grad_depth=rng.normal(size=(H, W)),
        grad_alpha=rng.normal(size=(H, W)),
        grad_depth_raw=rng.normal(size=(H, W)),
    )


def loss_value(out, w):
    return (
        np.sum(w["grad_rgb"] * out.rgb)
        + np.sum(w["grad_depth"] * out.depth)
        + np.sum(w["grad_alpha"] * out.alpha)
        + np.sum(w["grad_depth_raw"] * out.depth_raw)
    )


def assert_outputs_close(a, b, atol):
    for k in ("rgb", "depth", "alpha", "depth_raw"):
        np.testing.assert_allclose(getattr(a, k), getattr(b, k), rtol=0, atol=atol, err_msg=k)


def assert_grads_close(a: RenderGrads, b: RenderGrads, rel):
    """max |a - b| <= rel · max |b| (+ tiny absolute floor) per field."""
    for k in GRAD_FIELDS:
        x, y = getattr(a, k), getattr(b, k)
        assert x.shape == y.shape, k
        scale = np.abs(y).max() if y.size else 0.0
        err = np.abs(x - y).max() if y.size else 0.0
        assert err <= rel * scale + 1e-12, f"{k}: max err {err:.3e} vs scale {scale:.3e}"


# ----------------------------------------------------------------- fast vs reference
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_float64_matches_reference_values_and_grads(seed):
    g, cam = random_scene(seed, 60)
    w = loss_weights(cam, seed)
    fast = render(g, cam, background=BG, precision="float64")
    ref = render(g, cam, background=BG, backend="reference")
    assert ref.alpha.max() > 0.9 and (ref.depth > 0).mean() > 0.2  # a non-trivial image
    assert_outputs_close(fast, ref, atol=1e-11)
    gf = render_backward(g, cam, **w, background=BG, precision="float64", forward=fast)
    gr = render_backward(g, cam, **w, background=BG, backend="reference")
    assert_grads_close(gf, gr, rel=1e-9)


@pytest.mark.parametrize("seed", [3, 4])
def test_float32_matches_reference(seed):
    # non-multiple-of-16 image: several full and partial tiles
    g, cam = random_scene(seed, 300, width=70, height=50, scale=(0.01, 0.15))
    w = loss_weights(cam, seed)
    fast = render(g, cam, background=BG)
    ref = render(g, cam, background=BG, backend="reference")
    assert fast.rgb.dtype == np.float32
    assert_outputs_close(fast, ref, atol=2e-5)
    gf = render_backward(g, cam, **w, background=BG)  # recomputes the forward
    gr = render_backward(g, cam, **w, background=BG, backend="reference")
    assert_grads_close(gf, gr, rel=1e-4)


def test_forward_reuse_gives_same_grads():
    g, cam = random_scene(5, 40)
    w = loss_weights(cam)
    out = render(g, cam, precision="float64")
    a = render_backward(g, cam, **w, forward=out, precision="float64")
    b = render_backward(g, cam, **w, precision="float64")
    for k in GRAD_FIELDS:
        np.testing.assert_array_equal(getattr(a, k), getattr(b, k))


# ----------------------------------------------------------------- finite differences
def _perturbed(g, field, idx, h):
    arrs = {f: getattr(g, f).copy() for f in FIELDS}
    arrs[field][idx] += h
    gp = GaussianMap.__new__(GaussianMap)  # skip re-normalisation of quats on purpose
    for f in FIELDS:
        setattr(gp, f, arrs[f])
    return gp


def test_gradients_match_central_differences():
    # few big Gaussians: the 3σ squares cover the image, so no footprint edge is crossed
    g, cam = random_scene(7, 4, width=20, height=16, scale=(0.25, 0.6))
    g.opacity_logits[:] = np.array([2.0, 0.5, -0.5, 1.0])
    w = loss_weights(cam, 7)
    kw = dict(background=BG, precision="float64")
    grads = render_backward(g, cam, **w, **kw)
    h = 1e-6
    for field in FIELDS:
        arr = getattr(g, field)
        num = np.zeros_like(arr)
        for idx in np.ndindex(arr.shape):
            lp = loss_value(render(_perturbed(g, field, idx, h), cam, **kw), w)
            lm = loss_value(render(_perturbed(g, field, idx, -h), cam, **kw), w)
            num[idx] = (lp - lm) / (2 * h)
        ana = getattr(grads, field)
        assert np.abs(ana).max() > 1e-3, field
        np.testing.assert_allclose(ana, num, rtol=0, atol=1e-5 * np.abs(num).max(), err_msg=field)
    # camera twist of T_world_cam · exp(ξ^), ξ = (v, ω)
    num = np.zeros(6)
    for k in range(6):
        xi = np.zeros(6)
        xi[k] = h
        vals = []
        for sgn in (1, -1):
            hat = np.zeros((4, 4))
            v, om = sgn * xi[:3], sgn * xi[3:]
            hat[:3, :3] = [[0, -om[2], om[1]], [om[2], 0, -om[0]], [-om[1], om[0], 0]]
            hat[:3, 3] = v
            c2 = Camera(cam.K, cam.width, cam.height, cam.T_world_cam @ expm(hat))
            vals.append(loss_value(render(g, c2, **kw), w))
        num[k] = (vals[0] - vals[1]) / (2 * h)
    np.testing.assert_allclose(grads.cam_twist, num, rtol=0, atol=1e-5 * np.abs(num).max())


def test_quat_gradient_orthogonal_to_quat():
    g, cam = random_scene(8, 30)
    gr = render_backward(g, cam, **loss_weights(cam), precision="float64")
    dots = np.einsum("ij,ij->i", gr.quats, g.quats)
    assert np.abs(dots).max() < 1e-9 * max(1.0, np.abs(gr.quats).max())


# ----------------------------------------------------------------- known images
@pytest.mark.parametrize("backend", ["numba", "reference"])
def test_single_gaussian_head_on(backend):
    W, H = 32, 24
    T = look_at([0.3, -2.0, 0.4], [0.3, 0.0, 0.4])
    cam = Camera(intrinsics_from_fovy(60, W, H), W, H, T)
    f = cam.K[0, 0]
    z, s, o = 2.0, 0.02, 0.8
    p_cam = np.array([0.1, -0.05, z])
    mean = T[:3, :3] @ p_cam + T[:3, 3]
    g = GaussianMap.from_arrays([mean], [[s, s, s]], [[0.2, 0.6, 1.0]], [o])
    out = render(g, cam, backend=backend)
    (u, v), _ = cam.project(mean[None])[0][0], None
    row, col = int(v), int(u)
    assert np.unravel_index(np.argmax(out.alpha), out.alpha.shape) == (row, col)
    assert out.depth[row, col] == pytest.approx(z, abs=1e-5)
    # hand-computed alpha: Σ2 = J Σc Jᵀ + 0.3 I for an isotropic Gaussian
    x, y = p_cam[:2]
    J = np.array([[f / z, 0, -f * x / z**2], [0, f / z, -f * y / z**2]])
    S2 = s**2 * J @ J.T + 0.3 * np.eye(2)
    d = np.array([col + 0.5 - u, row + 0.5 - v])
    alpha = o * np.exp(-0.5 * d @ np.linalg.solve(S2, d))
    assert out.alpha[row, col] == pytest.approx(alpha, rel=1e-5)
    np.testing.assert_allclose(out.rgb[row, col], alpha * np.array([0.2, 0.6, 1.0]), rtol=1e-5)
    # outside the 3σ square nothing is drawn
    r = int(np.ceil(3 * np.sqrt(np.linalg.eigvalsh(S2).max())))
    far = np.abs(np.arange(W) + 0.5 - u) > r
    assert np.all(out.alpha[:, far] == 0)


def test_background_blend():
    g, cam = random_scene(9, 30)
    a = render(g, cam)
    b = render(g, cam, background=BG)
    np.testing.assert_allclose(b.rgb, a.rgb + (1 - a.alpha)[..., None] * BG, atol=1e-6)
    np.testing.assert_array_equal(a.depth, b.depth)


def test_depth_definition():
    g, cam = random_scene(10, 80)
    out = render(g, cam, precision="float64", depth_min_alpha=0.3)
    valid = out.alpha > 0.3
    assert valid.any() and (~valid).any()
    np.testing.assert_allclose(out.depth[valid], out.depth_raw[valid] / out.alpha[valid])
    assert np.all(out.depth[~valid] == 0)


def test_opaque_stack_terminates_early():
    # 40 nearly opaque Gaussians in a row along the optical axis
    cam = Camera(intrinsics_from_fovy(60, 16, 16), 16, 16, np.eye(4))
    n = 40
    means = np.stack([np.zeros(n), np.zeros(n), np.linspace(1, 3, n)], axis=1)
    g = GaussianMap.from_arrays(means, np.full((n, 3), 0.5), np.full((n, 3), 0.5), np.full(n, 0.99))
    out = render(g, cam, precision="float64")
    ref = render(g, cam, backend="reference")
    assert_outputs_close(out, ref, atol=1e-12)
    c = out.n_contrib[8, 8]
    assert 1 <= c < n  # stopped before the end of the list
    assert 1 - out.alpha[8, 8] >= 1e-4  # transmittance never drops below 1e-4
    w = loss_weights(cam)
    assert_grads_close(
        render_backward(g, cam, **w, precision="float64"),
        render_backward(g, cam, **w, backend="reference"),
        rel=1e-9,
    )


# ----------------------------------------------------------------- edge cases
@pytest.mark.parametrize("backend", ["numba", "reference"])
def test_empty_map(backend):
    cam = Camera(intrinsics_from_fovy(60, 20, 10), 20, 10, np.eye(4))
    g = GaussianMap.empty()
    out = render(g, cam, backend=backend)
    for k in ("rgb", "depth", "alpha", "depth_raw"):
        assert np.all(getattr(out, k) == 0)
    assert out.rgb.shape == (10, 20, 3)
    gr = render_backward(g, cam, backend=backend, **loss_weights(cam))
    assert gr.means.shape == (0, 3) and gr.quats.shape == (0, 4)
    np.testing.assert_array_equal(gr.cam_twist, np.zeros(6))


def test_single_gaussian_grads_match_reference():
    g, cam = random_scene(11, 1, scale=(0.2, 0.3))
    g.means[0] = cam.T_world_cam[:3, 3] + 2.0 * cam.forward
    w = loss_weights(cam)
    assert render(g, cam).alpha.max() > 0.1
    assert_grads_close(
        render_backward(g, cam, **w, precision="float64"),
        render_backward(g, cam, **w, backend="reference"),
        rel=1e-9,
    )


def _cam_scene(pcs, scales, opac=0.9, W=24, H=18):
    """Gaussians at camera-frame positions pcs [n,3] with per-axis scales [n,3]."""
    T = look_at([0.0, -2.0, 0.0], [0.0, 0.0, 0.0])
    cam = Camera(intrinsics_from_fovy(60, W, H), W, H, T)
    pcs = np.asarray(pcs, float)
    means = pcs @ T[:3, :3].T + T[:3, 3]
    n = len(pcs)
    rng = np.random.default_rng(n)
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    g = GaussianMap.from_arrays(means, scales, rng.uniform(0, 1, (n, 3)), np.full(n, opac), q)
    return g, cam


def _check_edge(g, cam):
    out = render(g, cam, precision="float64")
    ref = render(g, cam, backend="reference")
    assert_outputs_close(out, ref, atol=1e-10)
    for k in ("rgb", "depth", "alpha", "depth_raw"):
        assert np.all(np.isfinite(getattr(out, k)))
    w = loss_weights(cam)
    gf = render_backward(g, cam, **w, precision="float64")
    for k in GRAD_FIELDS:
        assert np.all(np.isfinite(getattr(gf, k))), k
    assert_grads_close(gf, render_backward(g, cam, **w, backend="reference"), rel=1e-8)
    return out, gf


def test_behind_camera_and_near_plane():
    near = 0.01
    pcs = [
        [0.0, 0.0, -1.0],  # behind: culled
        [0.1, 0.0, near - 1e-3],  # just behind the near plane: culled (even though big)
        [0.0, 0.0, near + 5e-3],  # just in front, ellipsoid straddles the plane: rendered
    ]
    scales = [[0.5, 0.5, 0.5], [0.2, 0.2, 0.2], [0.01, 0.01, 0.05]]
    g, cam = _cam_scene(pcs, scales)
    out, gf = _check_edge(g, cam)
    assert out.alpha.max() > 0.5
    # only the third contributes: removing the first two changes nothing
    out3 = render(g.subset([2]), cam, precision="float64")
    np.testing.assert_array_equal(out.rgb, out3.rgb)
    for k in FIELDS:
        assert np.all(getattr(gf, k)[:2] == 0), k
    # behind-only map renders nothing
    assert np.all(render(g.subset([0, 1]), cam).alpha == 0)


def test_partly_and_fully_off_screen():
    pcs = [[1.7, 0.0, 2.0], [0.0, 50.0, 2.0], [-0.2, -0.1, 2.5]]  # right edge, far off, inside
    scales = [[0.15, 0.1, 0.1], [0.1, 0.1, 0.1], [0.05, 0.05, 0.05]]
    g, cam = _cam_scene(pcs, scales)
    u = cam.project(g.means)[0][:, 0]
    assert u[0] > cam.width  # centre off-screen ...
    out, gf = _check_edge(g, cam)
    assert out.alpha[:, -1].max() > 0.05  # ... but its footprint reaches in
    for k in FIELDS:
        assert np.all(getattr(gf, k)[1] == 0), k
        assert np.abs(getattr(gf, k)[0]).max() > 0, k


def test_degenerate_scales():
    pcs = [[0.0, 0.0, 2.0], [0.1, 0.1, 1.5], [-0.2, 0.0, 2.2]]
    scales = [[1e-7, 1e-7, 1e-7], [0.3, 0.2, 1e-9], [1e-8, 0.4, 1e-8]]  # tiny, flat, needle
    g, cam = _cam_scene(pcs, scales)
    out, _ = _check_edge(g, cam)
    assert out.alpha.max() > 0.1


# ----------------------------------------------------------------- Fisher
def test_fisher_diag_matches_bruteforce():
    g, cam = random_scene(12, 5, width=12, height=10, scale=(0.1, 0.4))
    kw = dict(weight_rgb=1.0, weight_depth=0.5, weight_alpha=0.25)
    fast = render_fisher_diag(g, cam, precision="float64", **kw)
    ref = reference.fisher_diag_bruteforce(g, cam, **kw)
    for k in FIELDS:
        a, b = getattr(fast, k), getattr(ref, k)
        assert np.all(a >= 0) and b.max() > 0, k
        np.testing.assert_allclose(a, b, rtol=1e-8, atol=1e-12 * b.max(), err_msg=k)
    f32 = render_fisher_diag(g, cam, **kw)
    np.testing.assert_allclose(f32.means, ref.means, rtol=1e-3, atol=1e-5 * ref.means.max())
    # squaring happens per pixel: H >= (sum of per-pixel gradients)² / n_pixels is not an
    # identity, but H must exceed the square of the summed gradient divided by #pixels
    gr = render_backward(g, cam, grad_rgb=np.ones((10, 12, 3)), precision="float64")
    h_rgb = render_fisher_diag(g, cam, precision="float64").colors
    assert np.all(h_rgb * 10 * 12 * 3 >= gr.colors**2 * (1 - 1e-9))


def test_closed_form_jacobians_match_reverse_chain():
    """gauss_jacobians (closed form, used by the Fisher pass) against the reverse chain of
    gauss_backward fed one unit intermediate gradient at a time, on random Gaussians
    (unnormalised quaternions included)."""
    from kinova_splat.splat.render import _kernels as K
    from kinova_splat.splat.render.rasterizer import _prepare_numba

    g, cam = random_scene(3, 40, scale=(0.02, 0.4))
    quats = g.quats * np.random.default_rng(0).uniform(0.5, 2.0, (len(g), 1))
    view = _prepare_numba(g, cam, 0.01, "float64").view._replace(quats=quats)
    z = g.means @ view.Wcw[2] + view.tcw[2]
    order = np.flatnonzero(z > 0.2).astype(np.int64)
    m, n = order.size, len(g)
    jac = np.empty((m, K.NGEO, 10))
    K.gauss_jacobians(view, order, jac)
    slots = (K.GU, K.GV, K.GA, K.GB, K.GC, K.GZ)
    for r, slot in enumerate(slots):
        g_int = np.zeros((m, K.NINT))
        g_int[:, slot] = 1.0
        dm, dq, dl = np.zeros((n, 3)), np.zeros((n, 4)), np.zeros((n, 3))
        K.gauss_backward(
            view, order, g_int, dm, dq, dl, np.zeros(n), np.zeros((n, 3)), np.zeros((m, 6))
        )
        ref = np.concatenate([dm[order], dq[order], dl[order]], axis=1)
        np.testing.assert_allclose(jac[:, r], ref, rtol=1e-9, atol=1e-9 * np.abs(ref).max())


# ----------------------------------------------------------------- API
def test_api_errors():
    g, cam = random_scene(13, 5)
    with pytest.raises(UnknownNameError, match="numba"):
        render(g, cam, backend="cuda")
    with pytest.raises(UnknownNameError):
        render(g, cam, precision="float16")
    with pytest.raises(ShapeError, match="grad_rgb"):
        render_backward(g, cam, grad_rgb=np.zeros((3, 3, 3)))
    with pytest.raises(ShapeError, match="background"):
        render(g, cam, background=[1.0, 0.0])
    with pytest.raises(BackendUnavailableError):
        render_backward(g, cam, backend="gsplat", grad_alpha=np.zeros((30, 40)))


@pytest.mark.skipif(gsplat_available(), reason="gsplat + CUDA present")
def test_gsplat_unavailable_raises():
    g, cam = random_scene(14, 5)
    with pytest.raises(BackendUnavailableError):
        render(g, cam, backend="gsplat")


@pytest.mark.gpu
@pytest.mark.skipif(not gsplat_available(), reason="needs gsplat and CUDA")
def test_gsplat_close_to_numba():  # pragma: no cover - no GPU on the dev machines
    g, cam = random_scene(15, 200, width=64, height=48, scale=(0.01, 0.05))
    a = render(g, cam)
    b = render(g, cam, backend="gsplat")
    assert np.abs(a.alpha - b.alpha).mean() < 1e-2


def test_runtime_does_not_import_torch():
    code = (
        "import sys; import numpy as np; from kinova_splat.splat.render import render;"
        "from kinova_splat.camera import Camera, intrinsics_from_fovy;"
        "from kinova_splat.splat.gaussian_map import GaussianMap;"
        "render(GaussianMap.empty(), Camera(intrinsics_from_fovy(60, 8, 8), 8, 8, np.eye(4)));"
        "assert 'torch' not in sys.modules"
    )
    subprocess.run([sys.executable, "-c", code], check=True, cwd=".")
