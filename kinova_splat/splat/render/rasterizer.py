"""Differentiable RGB-D rendering of a :class:`GaussianMap` (3D Gaussian splatting).

>>> import numpy as np
>>> from kinova_splat.camera import Camera, intrinsics_from_fovy
>>> cam = Camera(intrinsics_from_fovy(60, 32, 24), 32, 24, np.eye(4))
>>> g = GaussianMap.from_arrays(means=[[0.0, 0.0, 2.0]], scales=[[0.05, 0.05, 0.05]],
...                             colors=[[1.0, 0.0, 0.0]], opacities=[0.9])
>>> out = render(g, cam)
>>> round(float(out.depth[12, 16]), 3), out.rgb.shape
(2.0, (24, 32, 3))

Forward model (the 3DGS rasteriser; constants as in gsplat)
-------------------------------------------------------------
For each Gaussian: camera-frame mean ``p = R_cw μ + t_cw``; pixel ``(u, v) = K p / z``;
2D covariance ``Σ₂ = J R_cw Σ R_cwᵀ Jᵀ + 0.3 I`` with the EWA Jacobian
``J = [[fx/z, 0, -fx x/z²], [0, fy/z, -fy y/z²]]`` (no guard-band clamp of x/z);
radius ``r = ceil(3 √λmax(Σ₂))``; opacity ``o = sigmoid(opacity_logit)``; the quaternion is
normalised in the forward model (so its gradient is orthogonal to it).

Culling / near-plane policy: a Gaussian is dropped iff its mean's camera z is below
``near`` (default 0.01 m), its mean projects outside the guard band (more than 1.3x the
image half-width or half-height from the principal point: there the linearised
projection of a Gaussian beside the camera would blow up over the whole image; a large
Gaussian centred just outside the band is thus dropped although its footprint might
reach the image), or its footprint misses the image.  A Gaussian whose mean is in
front of the near plane is rendered with the linearised projection even when its
ellipsoid straddles the plane or reaches behind the camera (as in 3DGS).

Per pixel (centre ``x = (col + 0.5, row + 0.5)``), Gaussian i contributes iff
``|x - (u, v)|∞ <= r`` (its 3σ square) and
``α = min(0.999, o·exp(-½ dᵀ Σ₂⁻¹ d)) >= 1/255`` (d = x - (u, v)).  Contributions are
composited front to back in order of the mean's camera z (stable):
``w_i = α_i T_i``, ``T_{i+1} = T_i (1 - α_i)``, ``T_0 = 1``, stopping *before* the first
Gaussian that would bring T below 1e-4.  The footprint is tile independent (the CUDA
rasteriser uses the union of 16x16 tiles touched by the square), so the fast and the
reference renderer implement the same function and the tile size is a pure speed knob.

Outputs (:class:`RenderOutput`):

* ``alpha = Σ w_i`` (accumulated opacity, = 1 - T_final);
* ``rgb = Σ w_i c_i`` and, if ``background`` is given, ``+ (1 - alpha)·background``
  (default: no background, i.e. black);
* ``depth_raw = Σ w_i z_i`` (composited camera z of the means, m);
* ``depth = depth_raw / alpha`` where ``alpha > depth_min_alpha`` (default 0.5) and 0
  elsewhere: the expected z-depth of the visible surface, 0 = invalid, as in
  :mod:`kinova_splat.camera`.

:func:`render_backward` takes dL/d of these outputs (``grad_depth`` is w.r.t. the returned,
normalised ``depth``; ``grad_depth_raw`` w.r.t. ``depth_raw``) and returns the exact
gradient of that piecewise-smooth function (sort order, culling, footprints, thresholds
and the depth mask held fixed) w.r.t. every map parameter and the camera twist
``ξ = (v, ω)`` of the right perturbation ``T_world_cam · exp(ξ^)`` (camera frame, linear
part first, like Pinocchio's LOCAL frame Jacobian).

Backends
--------
``"numba"`` (default): tiled CPU kernels (:mod:`._kernels`), raster in ``precision``
(float32 default, float64 for tight checks); projection and chain rule in float64.
``"reference"``: :mod:`.reference`, slow, obviously-correct PyTorch with autograd
(needs torch; float64).  ``"gsplat"``: forward only, through ``gsplat.rasterization``
when gsplat imports and CUDA is available; never tested here (no GPU) and not bit-equal to
this model (gsplat's footprint is tile based and its Jacobian clamps x/z).
"""

from __future__ import annotations

import threading
from dataclasses import dataclass

import numba
import numpy as np

from kinova_splat._validate import as_array, check_scalar
from kinova_splat.camera import Camera
from kinova_splat.errors import BackendUnavailableError, ShapeError, UnknownNameError
from kinova_splat.splat.gaussian_map import GaussianMap
from kinova_splat.splat.render import _kernels as K
from kinova_splat.splat.render._frame import Frame, Projected, View
from kinova_splat.splat.render.types import (
    DEPTH_MIN_ALPHA,
    NEAR,
    FisherDiag,
    RenderGrads,
    RenderOutput,
)

BACKENDS = ("numba", "reference", "gsplat")
_PRECISIONS = {"float32": np.float32, "float64": np.float64}


class _Workspace(threading.local):
    """Per-thread reusable buffers for the temporaries that do not outlive a call.

    Re-allocating a few MB of temporaries on every call costs page faults (glibc hands
    large blocks back to the OS); reusing them keeps a 160x120 frame in the ms range."""

    def __init__(self) -> None:
        self.bufs: dict[str, np.ndarray] = {}

    def get(self, name: str, shape: tuple, dtype=np.float64) -> np.ndarray:
        size = int(np.prod(shape))
        buf = self.bufs.get(name)
        if buf is None or buf.dtype != dtype or buf.size < size:
            buf = np.empty(max(size, 1024), dtype=dtype)
            self.bufs[name] = buf
        return buf[:size].reshape(shape)


_WS = _Workspace()


def _workspace() -> _Workspace:
    return _WS


@dataclass
class _Ctx:
    """Forward state of a numba render, kept in its :class:`RenderOutput` for the backward."""

    gmap: GaussianMap
    camera: Camera
    dtype: type  # raster dtype
    view: View  # the kernels' inputs and raster context (see ._frame)
    frame: Frame


def _check_backend(backend: str) -> None:
    if backend not in BACKENDS:
        raise UnknownNameError(f"unknown render backend {backend!r}; available: {list(BACKENDS)}")


def _check_view_args(camera: Camera, near, depth_min_alpha=None) -> tuple[float, float | None]:
    """Validate the arguments every render entry point shares: the camera (integer size,
    positive focal lengths: :meth:`Camera.validate`), ``near`` (finite, > 0 m) and
    ``depth_min_alpha`` (in [0, 1), unless None).  Returns (near, depth_min_alpha) as
    floats; :class:`~kinova_splat.errors.ParameterError` names the bad one."""
    camera.validate()
    near = check_scalar("near", near, lo=0.0, hi=np.inf, lo_open=True, hi_open=True)
    if depth_min_alpha is not None:
        depth_min_alpha = check_scalar(
            "depth_min_alpha", depth_min_alpha, lo=0.0, hi=1.0, hi_open=True
        )
    return near, depth_min_alpha


def _background(background, rgb_shape_last=3):
    if background is None:
        return None
    return as_array("background", background, (rgb_shape_last,))


def _prepare_numba(gmap: GaussianMap, camera: Camera, near: float, precision: str) -> _Ctx:
    """Preprocess, depth sort, pack and bin (steps 1-3): the frame context, whose forward
    state (``T_final``, ``last``) the forward raster has yet to write."""
    if precision not in _PRECISIONS:
        raise UnknownNameError(f"unknown precision {precision!r}; available: {list(_PRECISIONS)}")
    dt = _PRECISIONS[precision]
    H, W = camera.height, camera.width
    n = len(gmap)
    Tcw = camera.T_cam_world
    view = View(
        gmap.means,
        gmap.quats,
        gmap.log_scales,
        gmap.opacity_logits,
        np.ascontiguousarray(Tcw[:3, :3]),
        np.ascontiguousarray(Tcw[:3, 3]),
        float(camera.K[0, 0]),
        float(camera.K[1, 1]),
        float(camera.K[0, 2]),
        float(camera.K[1, 2]),
        W,
        H,
        float(near),
    )
    ws = _workspace()
    pr = Projected(
        ws.get("uv", (n, 2)),
        ws.get("z", (n,)),
        ws.get("conic", (n, 3)),
        ws.get("opac", (n,)),
        ws.get("radius", (n,), np.int64),
        ws.get("kk", (n,)),
        ws.get("rect", (n, 4), np.int64),
    )
    K.preprocess(view, pr)
    vis = np.flatnonzero(pr.rect[:, 1] > pr.rect[:, 0])
    order = vis[np.argsort(pr.z[vis], kind="stable")]
    m = order.shape[0]
    P = np.empty((m, K.NPACK), dtype=dt)
    H64 = ws.get("H64", (m, 6))
    rect_s = np.empty((m, 4), dtype=np.int64)
    K.pack(pr, order, gmap.colors, P, H64, rect_s)
    n_tx, n_ty = -(-W // K.TILE), -(-H // K.TILE)
    counts = np.zeros(n_tx * n_ty, dtype=np.int64)
    K.bin_count(H64, rect_s, n_tx, n_ty, counts)
    tile_start = np.zeros(n_tx * n_ty + 1, dtype=np.int64)
    np.cumsum(counts, out=tile_start[1:])
    inst = np.empty(int(tile_start[-1]), dtype=np.int64)
    K.bin_fill(H64, rect_s, n_tx, n_ty, tile_start, inst)
    frame = Frame(
        order=order,
        P=P,
        omo=1.0 / (1.0 + np.exp(gmap.opacity_logits[order])),  # 1 - sigmoid(ℓ), exact
        rect=rect_s,
        inst=inst,
        tile_start=tile_start,
        tile_order=K.balanced_tile_order(counts, numba.get_num_threads()),
        n_tx=n_tx,
        xc=np.arange(W, dtype=dt) + dt(0.5),
        yc=np.arange(H, dtype=dt) + dt(0.5),
        consts=np.array([K.ALPHA_MAX, K.ALPHA_MIN, K.T_MIN], dtype=dt),
        T_final=np.empty((H, W), dtype=dt),
        last=np.empty((H, W), dtype=np.int32),
    )
    return _Ctx(gmap, camera, dt, view, frame)


def _forward_numba(gmap: GaussianMap, camera: Camera, near: float, precision: str) -> tuple:
    ctx = _prepare_numba(gmap, camera, near, precision)
    H, W, dt = camera.height, camera.width, ctx.dtype
    C: np.ndarray = np.empty((H, W, 3), dtype=dt)
    D: np.ndarray = np.empty((H, W), dtype=dt)
    A: np.ndarray = np.empty((H, W), dtype=dt)
    cnt = np.empty((H, W), dtype=np.int32)
    K.raster_forward(ctx.frame, C, D, A, cnt)
    return C, D, A, cnt, ctx


def _finish(C, D, A, background, depth_min_alpha, n_contrib=None, ctx=None) -> RenderOutput:
    rgb = C if background is None else C + (1 - A)[..., None] * background.astype(C.dtype)
    valid = A > depth_min_alpha
    depth = np.zeros_like(D)
    np.divide(D, A, out=depth, where=valid)
    return RenderOutput(rgb, depth, A, D, n_contrib, ctx)


def render(
    gmap: GaussianMap,
    camera: Camera,
    *,
    backend: str = "numba",
    background=None,
    near: float = NEAR,
    depth_min_alpha: float = DEPTH_MIN_ALPHA,
    precision: str = "float32",
) -> RenderOutput:
    """Render ``gmap`` seen by ``camera``: rgb [H,W,3], depth [H,W], alpha [H,W].

    ``background`` [3] (RGB) is blended as ``(1 - alpha)·background`` when given.
    ``precision`` ("float32" | "float64") is the raster dtype of the numba backend.
    ``near`` (m) must be finite and > 0, ``depth_min_alpha`` in [0, 1).
    """
    _check_backend(backend)
    near, depth_min_alpha = _check_view_args(camera, near, depth_min_alpha)  # type: ignore[assignment]
    bg = _background(background)
    if backend == "reference":
        from kinova_splat.splat.render import reference

        return reference.render(
            gmap, camera, background=bg, near=near, depth_min_alpha=depth_min_alpha
        )
    if backend == "gsplat":
        return _render_gsplat(gmap, camera, bg, near, depth_min_alpha)
    C, D, A, cnt, ctx = _forward_numba(gmap, camera, near, precision)
    return _finish(C, D, A, bg, depth_min_alpha, cnt, ctx)


def _pixel_grads(
    out: RenderOutput,
    shape,
    grad_rgb,
    grad_depth,
    grad_alpha,
    grad_depth_raw,
    bg,
    depth_min_alpha,
    dt,
):
    """dL/d(raw colour C, raw depth D, alpha A) from the gradients of the returned images."""
    H, W = shape
    gC = np.zeros((H, W, 3)) if grad_rgb is None else as_array("grad_rgb", grad_rgb, (H, W, 3))
    gD = np.zeros((H, W))
    gA = np.zeros((H, W))
    if grad_rgb is not None and bg is not None:
        gA -= gC @ bg
    if grad_depth is not None:
        gd = as_array("grad_depth", grad_depth, (H, W))
        valid = out.alpha > depth_min_alpha
        A = np.where(valid, out.alpha, 1.0).astype(np.float64)
        gD += np.where(valid, gd / A, 0.0)
        gA -= np.where(valid, gd * out.depth_raw / (A * A), 0.0)
    if grad_depth_raw is not None:
        gD += as_array("grad_depth_raw", grad_depth_raw, (H, W))
    if grad_alpha is not None:
        gA += as_array("grad_alpha", grad_alpha, (H, W))
    return (
        np.ascontiguousarray(gC, dtype=dt),
        np.ascontiguousarray(gD, dtype=dt),
        np.ascontiguousarray(gA, dtype=dt),
    )


def _ctx_for(forward, gmap, camera, near, precision):
    ctx = None if forward is None else forward._ctx
    if ctx is None or ctx.gmap is not gmap or ctx.camera is not camera:
        C, D, A, cnt, ctx = _forward_numba(gmap, camera, near, precision)
        forward = _finish(C, D, A, None, DEPTH_MIN_ALPHA, cnt, ctx)
    return forward, ctx


def render_backward(
    gmap: GaussianMap,
    camera: Camera,
    *,
    grad_rgb=None,
    grad_depth=None,
    grad_alpha=None,
    grad_depth_raw=None,
    forward: RenderOutput | None = None,
    backend: str = "numba",
    background=None,
    near: float = NEAR,
    depth_min_alpha: float = DEPTH_MIN_ALPHA,
    precision: str = "float32",
) -> RenderGrads:
    """Gradients of ``L = Σ grad_rgb·rgb + Σ grad_depth·depth + Σ grad_alpha·alpha
    + Σ grad_depth_raw·depth_raw`` (each [H,W,(3)], None = 0).

    ``forward``: the :class:`RenderOutput` of :func:`render` on the same ``gmap`` and
    ``camera`` objects (numba backend), to skip recomputing the forward pass; the other
    keyword arguments must match that call.
    """
    _check_backend(backend)
    near, depth_min_alpha = _check_view_args(camera, near, depth_min_alpha)  # type: ignore[assignment]
    bg = _background(background)
    if backend == "reference":
        from kinova_splat.splat.render import reference

        return reference.render_backward(
            gmap,
            camera,
            grad_rgb=grad_rgb,
            grad_depth=grad_depth,
            grad_alpha=grad_alpha,
            grad_depth_raw=grad_depth_raw,
            background=bg,
            near=near,
            depth_min_alpha=depth_min_alpha,
        )
    if backend == "gsplat":
        raise BackendUnavailableError("the gsplat backend is forward only; use 'numba'")
    forward, ctx = _ctx_for(forward, gmap, camera, near, precision)
    out = forward
    if forward.depth_raw.dtype != ctx.dtype:  # pragma: no cover - defensive
        raise ShapeError("forward was rendered with another precision")
    # depth validity uses the forward alpha, exactly as in _finish
    gC, gD, gA = _pixel_grads(
        out,
        (camera.height, camera.width),
        grad_rgb,
        grad_depth,
        grad_alpha,
        grad_depth_raw,
        bg,
        depth_min_alpha,
        ctx.dtype,
    )
    fr = ctx.frame
    ws = _workspace()
    inst_g = ws.get("inst_g", (fr.inst.shape[0], K.NINT))
    dummy_jac = np.zeros((1, K.NGEO, 10))
    K.raster_backward(fr, gC, gD, gA, False, dummy_jac, inst_g)
    m = fr.order.shape[0]
    g_int = ws.get("g_int", (m, K.NINT))
    g_int.fill(0.0)
    K.reduce_instances(fr.inst, inst_g, g_int)
    n = len(gmap)
    d_means, d_quats, d_ls = np.zeros((n, 3)), np.zeros((n, 4)), np.zeros((n, 3))
    d_ol, d_col, d_tw = np.zeros(n), np.zeros((n, 3)), ws.get("d_tw", (m, 6))
    K.gauss_backward(ctx.view, fr.order, g_int, d_means, d_quats, d_ls, d_ol, d_col, d_tw)
    return RenderGrads(d_means, d_quats, d_ls, d_ol, d_col, d_tw.sum(axis=0))


def render_fisher_diag(
    gmap: GaussianMap,
    camera: Camera,
    *,
    weight_rgb: float = 1.0,
    weight_depth: float = 0.0,
    weight_alpha: float = 0.0,
    forward: RenderOutput | None = None,
    near: float = NEAR,
    precision: str = "float32",
) -> FisherDiag:
    """``H[θ] = Σ_pixels [w_rgb Σ_c (∂C_c/∂θ)² + w_depth (∂depth_raw/∂θ)² + w_alpha (∂alpha/∂θ)²]``.

    Every pixel's derivative is squared before the sum over pixels (FisherRF).  Colour is
    the composited colour without background; depth is ``depth_raw``.  Quaternion entries
    are derivatives w.r.t. the raw quaternion through its normalisation.
    """
    for nm, w in (
        ("weight_rgb", weight_rgb),
        ("weight_depth", weight_depth),
        ("weight_alpha", weight_alpha),
    ):
        if not (np.isfinite(w) and w >= 0):
            raise ShapeError(f"{nm}: must be finite and >= 0, got {w}")
    near, _ = _check_view_args(camera, near)
    forward, ctx = _ctx_for(forward, gmap, camera, near, precision)
    H, W = camera.height, camera.width
    dt = ctx.dtype
    gC = np.full((H, W, 3), np.sqrt(weight_rgb), dtype=dt)
    gD = np.full((H, W), np.sqrt(weight_depth), dtype=dt)
    gA = np.full((H, W), np.sqrt(weight_alpha), dtype=dt)
    fr = ctx.frame
    m = fr.order.shape[0]
    jac = np.empty((m, K.NGEO, 10))
    K.gauss_jacobians(ctx.view, fr.order, jac)
    inst_h = np.empty((fr.inst.shape[0], K.NTHETA))
    K.raster_backward(fr, gC, gD, gA, True, jac, inst_h)
    h = np.zeros((m, K.NTHETA))
    K.reduce_instances(fr.inst, inst_h, h)
    full = np.zeros((len(gmap), K.NTHETA))
    full[fr.order] = h
    return FisherDiag(full[:, 0:3], full[:, 3:7], full[:, 7:10], full[:, 10], full[:, 11:14])


# ------------------------------------------------------------------------- gsplat
def gsplat_available() -> bool:
    """Whether the gsplat backend can run (gsplat imports and CUDA is available)."""
    try:
        import gsplat  # noqa: F401
        import torch
    except Exception:  # noqa: BLE001 - any import failure means unavailable
        return False
    return bool(torch.cuda.is_available())


def _render_gsplat(gmap, camera, bg, near, depth_min_alpha) -> RenderOutput:  # pragma: no cover
    """Forward through ``gsplat.rasterization`` (untested here: no GPU on the dev machines)."""
    if not gsplat_available():
        raise BackendUnavailableError("gsplat backend needs `import gsplat` and CUDA")
    import gsplat
    import torch

    dev = torch.device("cuda")

    def t(x):
        return torch.as_tensor(np.asarray(x), dtype=torch.float32, device=dev)

    colors, alphas, _ = gsplat.rasterization(
        t(gmap.means),
        t(gmap.quats),
        t(gmap.scales),
        t(gmap.opacities),
        t(gmap.colors),
        t(camera.T_cam_world)[None],
        t(camera.K)[None],
        camera.width,
        camera.height,
        near_plane=near,
        eps2d=0.3,
        render_mode="RGB+D",
        packed=False,
    )
    img = colors[0].double().cpu().numpy()
    A = alphas[0, ..., 0].double().cpu().numpy()
    return _finish(img[..., :3], img[..., 3], A, bg, depth_min_alpha)


def set_threads(n: int) -> None:
    """Number of numba threads used by the kernels (<= the numba pool size)."""
    numba.set_num_threads(int(n))
