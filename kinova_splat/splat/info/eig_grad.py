"""Appearance expected information gain (EIG) of a view and its analytic camera gradient.

The perception barrier needs ``EIG(camera)`` and ``∂EIG/∂ξ`` (ξ = (v, ω): the right
perturbation ``T_world_cam · exp(ξ^)``, as in :func:`.render.render_backward`), with

    EIG = Σ_i Σ_{θ ∈ params(i)} H_obs[θ] / (H_prior[θ] + λ),

``H_obs`` the diagonal Fisher of the view (:func:`.render.render_fisher_diag`).  This
module covers the **appearance** parameters only: the three colour channels ``c_i`` and
the opacity logit ``ℓ_i`` of each Gaussian.  Their per-pixel derivatives depend on the
compositing weights alone (``w_k = α_k T_k``, see :mod:`.render`):

* ``∂C_ch/∂c_i,ch = w_i``, so ``H[c_i,ch] = w_rgb Σ_p w_ip²`` for every channel
  (depth and alpha do not depend on colour);
* ``∂Y_ch/∂ℓ_i = α_i (1 - o_i) T_i (x_i,ch - R_i,ch)`` for the outputs
  ``Y = (C_r, C_g, C_b, depth_raw, alpha)`` with ``x_i = (c_i, z_i, 1)`` and
  ``R_i = Σ_{k>i} x_k α_k Π_{i<l<k} (1 - α_l)`` (the image behind i, normalised; this
  is ``T_i x_i - S_i/(1 - α_i)`` with ``S_i = Σ_{k>i} w_k x_k``); zero where the
  ``α = 0.999`` clamp is active.

So ``EIG_app = Σ_p F_p(α_1p, α_2p, …, z, c)`` and ``∂EIG_app/∂ξ`` is a *first-order*
reverse pass.  :func:`._kernels.raster_forward_eig` (one front-to-back sweep, the same
compositing as the renderer) gives ``F_p`` and the per-pixel totals of the prefix sums
the reverse pass needs, without knowing ``R`` yet (running sums, see
:func:`._kernels._eig_front_update`); :func:`._kernels.raster_eig` (one back-to-front
replay) computes ``∂F/∂α``, ``∂F/∂z`` (depth channel), ``∂F/∂c`` and ``∂F/∂o`` of every
contribution into the renderer's per-(tile, Gaussian) instance slots; the renderer's
chain (``reduce_instances`` → ``gauss_backward``, or its twist-only part
``gauss_backward_twist``) maps them to the camera twist (and, with ``param_grads``, to
every Gaussian parameter).  Cost of value + gradient ≈ 2 renders; a central finite
difference over the 6 twist directions costs 12.

The **geometry** parameters (means, quaternions, log-scales) are not covered: their
per-pixel derivatives are ``∂α/∂(u, v, conic) · ∂(u, v, conic)/∂θ`` and the second
factor itself depends on the camera, so ``∂H_obs[geometry]/∂ξ`` needs the image-space
*second* derivatives of the renderer (``∂²α/∂(u, v, conic)²`` and the derivative of the
projection Jacobians w.r.t. the pose), which this module does not implement.

Conventions: the depth channel is ``depth_raw`` (as in ``render_fisher_diag``); the
function is piecewise smooth (sort order, culling, footprints and thresholds fixed), like
the renderer.  A Gaussian outside the EIG set simply gets zero weights: it still
occludes, but adds nothing.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from kinova_splat.camera import Camera
from kinova_splat.errors import ShapeError, UnknownNameError
from kinova_splat.splat.gaussian_map import GaussianMap
from kinova_splat.splat.render import _kernels as K
from kinova_splat.splat.render._frame import EigWeights
from kinova_splat.splat.render.rasterizer import (
    _PRECISIONS,
    _check_view_args,
    _prepare_numba,
    _workspace,
)
from kinova_splat.splat.render.types import NEAR, FisherDiag, RenderGrads, RenderOutput


@dataclass
class AppearanceEIG:
    """Result of :func:`appearance_eig_full`."""

    value: float  # EIG_app of the view
    grad_twist: np.ndarray | None  # [6] ∂EIG_app/∂ξ, ξ = (v, ω) of T_world_cam · exp(ξ^)
    grads: RenderGrads | None  # ∂EIG_app/∂(map parameters) (cam_twist = grad_twist)
    per_pixel: np.ndarray  # [H, W] float64, the pixel terms F_p (their sum is value)


def eig_weights(
    prior: FisherDiag, lam: float, mask: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """(w_color [N], w_opacity [N]) of a prior Fisher diagonal: ``w_color[i] =
    Σ_ch 1/(H_prior[c_i,ch] + λ)``, ``w_opacity[i] = 1/(H_prior[ℓ_i] + λ)``, zero outside
    ``mask`` (bool [N] or indices; None = all Gaussians)."""
    if not (np.isfinite(lam) and lam > 0):
        raise ShapeError(f"lam: must be finite and > 0, got {lam}")
    w_color = np.sum(1.0 / (np.asarray(prior.colors, np.float64) + lam), axis=1)
    w_opacity = 1.0 / (np.asarray(prior.opacity_logits, np.float64) + lam)
    if mask is not None:
        keep = np.zeros(w_color.shape[0], dtype=bool)
        keep[mask] = True
        w_color = np.where(keep, w_color, 0.0)
        w_opacity = np.where(keep, w_opacity, 0.0)
    return w_color, w_opacity


def _weights(name: str, w, n: int) -> np.ndarray:
    a = np.asarray(w, dtype=np.float64)
    if a.shape == (n, 3):
        a = a.sum(axis=1)
    if a.shape != (n,):
        raise ShapeError(f"{name}: expected shape ({n},) or ({n}, 3), got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ShapeError(f"{name}: must be finite")
    return a


def appearance_eig_full(
    gmap: GaussianMap,
    camera: Camera,
    w_color,
    w_opacity,
    *,
    weight_rgb: float = 1.0,
    weight_depth: float = 1.0,
    weight_alpha: float = 0.0,
    with_grad: bool = True,
    param_grads: bool = False,
    forward: RenderOutput | None = None,
    near: float = NEAR,
    precision: str = "float32",
) -> AppearanceEIG:
    """Appearance EIG of the view of ``camera``, its twist gradient and optionally the
    gradient w.r.t. the map parameters (``param_grads``).

    ``EIG_app = Σ_i [Σ_ch wc[i,ch] H[c_i,ch] + w_opacity[i] H[ℓ_i]]`` with H the
    :func:`.render.render_fisher_diag` of the same view and channel weights
    (``weight_rgb``, ``weight_depth``, ``weight_alpha``).  ``w_color`` is [N] (the sum over
    the channels, e.g. from :func:`eig_weights`) or per channel [N, 3] (summed: the three
    colour entries of H are equal).  ``forward``: a :func:`.render.render` output of the same
    ``gmap`` / ``camera`` objects and precision (numba), to reuse its preprocessing and
    binning (the EIG forward sweep is always run).
    ``precision`` is the raster dtype; projection, chain rule and the EIG accumulators are
    float64.
    """
    near, _ = _check_view_args(camera, near)
    n = len(gmap)
    wc = _weights("w_color", w_color, n)
    wo = _weights("w_opacity", w_opacity, n)
    for nm, w in (
        ("weight_rgb", weight_rgb),
        ("weight_depth", weight_depth),
        ("weight_alpha", weight_alpha),
    ):
        if not (np.isfinite(w) and w >= 0):
            raise ShapeError(f"{nm}: must be finite and >= 0, got {w}")
    if precision not in _PRECISIONS:
        raise UnknownNameError(f"unknown precision {precision!r}; available: {list(_PRECISIONS)}")
    dt = _PRECISIONS[precision]
    H, W = camera.height, camera.width
    wc = wc * weight_rgb
    active = np.any(wc != 0) or (np.any(wo != 0) and weight_rgb + weight_depth + weight_alpha > 0)
    if not active:  # nothing weighted (or an empty map): EIG = 0 and a zero gradient
        grads = None
        if param_grads and with_grad:
            grads = RenderGrads(
                np.zeros((n, 3)),
                np.zeros((n, 4)),
                np.zeros((n, 3)),
                np.zeros(n),
                np.zeros((n, 3)),
                np.zeros(6),
            )
        return AppearanceEIG(0.0, np.zeros(6) if with_grad else None, grads, np.zeros((H, W)))
    ctx = None if forward is None else forward._ctx
    if ctx is None or ctx.gmap is not gmap or ctx.camera is not camera or ctx.dtype is not dt:
        ctx = _prepare_numba(gmap, camera, near, precision)  # a rendered forward: reuse bins
    ew = EigWeights(
        wa=np.ascontiguousarray(wc[ctx.frame.order]),
        wo=np.ascontiguousarray(wo[ctx.frame.order]),
        chw=np.array([weight_rgb, weight_rgb, weight_rgb, weight_depth, weight_alpha], float),
    )
    ws = _workspace()
    # the EIG sweep writes its own forward state (``forward``'s stays untouched)
    fr = ctx.frame._replace(
        T_final=ws.get("eig_T", (H, W), dt), last=ws.get("eig_last", (H, W), np.int32)
    )
    per_pixel = np.empty((H, W))
    Q = ws.get("eig_Q", (H, W, 5))
    K.raster_forward_eig(fr, ew, per_pixel, Q)
    value = float(per_pixel.sum())
    if not with_grad:
        return AppearanceEIG(value, None, None, per_pixel)
    m = fr.order.shape[0]
    inst_g = ws.get("eig_inst_g", (fr.inst.shape[0], K.NINT))
    K.raster_eig(fr, ew, Q, inst_g)
    g_int = ws.get("eig_g_int", (m, K.NINT))
    g_int.fill(0.0)
    K.reduce_instances(fr.inst, inst_g, g_int)
    d_tw = ws.get("eig_d_tw", (m, 6))
    grads = None
    if param_grads:
        grads = RenderGrads(
            np.zeros((n, 3)), np.zeros((n, 4)), np.zeros((n, 3)), np.zeros(n), np.zeros((n, 3)),
            np.zeros(6),
        )  # fmt: skip
        K.gauss_backward(
            ctx.view, fr.order, g_int, grads.means, grads.quats, grads.log_scales,
            grads.opacity_logits, grads.colors, d_tw,
        )  # fmt: skip
    else:  # the twist part of the chain only
        K.gauss_backward_twist(ctx.view, fr.order, g_int, d_tw)
    g_tw = d_tw.sum(axis=0)
    if grads is not None:
        grads.cam_twist = g_tw.copy()
    return AppearanceEIG(value, g_tw, grads, per_pixel)


def appearance_eig(
    gmap: GaussianMap,
    camera: Camera,
    w_color,
    w_opacity,
    *,
    weight_rgb: float = 1.0,
    weight_depth: float = 1.0,
    weight_alpha: float = 0.0,
    with_grad: bool = True,
    forward: RenderOutput | None = None,
    near: float = NEAR,
    precision: str = "float32",
) -> tuple[float, np.ndarray | None]:
    """``(EIG_app, ∂EIG_app/∂ξ [6])`` of the view (gradient None if not ``with_grad``);
    see :func:`appearance_eig_full` for the arguments and the module docstring for the
    definition.  For the barrier: ``∂h/∂q = grad_twist @ J_cam_local(q)``."""
    r = appearance_eig_full(
        gmap,
        camera,
        w_color,
        w_opacity,
        weight_rgb=weight_rgb,
        weight_depth=weight_depth,
        weight_alpha=weight_alpha,
        with_grad=with_grad,
        forward=forward,
        near=near,
        precision=precision,
    )
    return r.value, r.grad_twist
