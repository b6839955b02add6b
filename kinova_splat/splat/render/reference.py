"""Slow, obviously-correct PyTorch reference of the renderer in :mod:`.render`.

Same forward model (see the :mod:`kinova_splat.splat.render` docstring), written as dense
tensor algebra per 16x16 pixel block in float64, with gradients from autograd.  The
camera twist enters as ``T_cam_world ← (I - ξ^) T_cam_world``, the first-order expansion
of ``(T_world_cam · exp(ξ^))⁻¹ = exp(-ξ^) T_cam_world``, evaluated at ξ = 0, so its
autograd gradient is the exact derivative w.r.t. the right (camera-frame) twist.
torch is imported lazily: only this module needs it.
"""

from __future__ import annotations

import numpy as np

from kinova_splat._validate import as_array
from kinova_splat.camera import Camera
from kinova_splat.errors import BackendUnavailableError
from kinova_splat.splat.gaussian_map import GaussianMap
from kinova_splat.splat.render.types import FisherDiag, RenderGrads, RenderOutput

_BLOCK = 16  # pixel block per dense evaluation (speed only; the footprint is exact)
ALPHA_MAX, ALPHA_MIN, T_MIN, LOWPASS, SIGMA_CUT = 0.999, 1.0 / 255.0, 1e-4, 0.3, 3.0
GUARD = 1.3  # guard band: means beyond 1.3x the image half-extent are culled


def _torch():
    try:
        import torch
    except ImportError as exc:  # pragma: no cover - torch is a test dependency
        raise BackendUnavailableError("the reference renderer needs torch") from exc
    return torch


def _skew(torch, w):
    z = torch.zeros((), dtype=w.dtype)
    return torch.stack(
        [
            torch.stack([z, -w[2], w[1]]),
            torch.stack([w[2], z, -w[0]]),
            torch.stack([-w[1], w[0], z]),
        ]
    )


def _rotmat(torch, q):
    q = q / q.norm(dim=1, keepdim=True)
    w, x, y, z = q.unbind(1)
    return torch.stack(
        [
            torch.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], 1),
            torch.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], 1),
            torch.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], 1),
        ],
        1,
    )


def render_torch(
    params: dict,
    K,
    T_cam_world,
    width: int,
    height: int,
    *,
    twist=None,
    near: float = 0.01,
    background=None,
    depth_min_alpha: float = 0.5,
) -> dict:
    """Render from float64 tensors ``params`` = {means, quats, log_scales, opacity_logits,
    colors}; returns tensors {rgb [H,W,3], depth, alpha, depth_raw [H,W]}."""
    torch = _torch()
    f64 = torch.float64
    Tcw = torch.as_tensor(np.asarray(T_cam_world), dtype=f64)
    Wcw, tcw = Tcw[:3, :3], Tcw[:3, 3]
    if twist is not None:  # T_cw(ξ) = (I - ξ^) T_cw to first order
        Wx = _skew(torch, twist[3:])
        Wcw = Wcw - Wx @ Wcw
        tcw = tcw - Wx @ tcw - twist[:3]
    fx, fy, cx, cy = (float(K[0, 0]), float(K[1, 1]), float(K[0, 2]), float(K[1, 2]))
    p_all = params["means"] @ Wcw.T + tcw
    pd = p_all.detach()
    zd = torch.clamp(pd[:, 2], min=1e-12)
    du = torch.abs(fx * pd[:, 0] / zd)
    dv = torch.abs(fy * pd[:, 1] / zd)
    in_band = (du <= GUARD * max(cx, width - cx)) & (dv <= GUARD * max(cy, height - cy))
    keep = torch.nonzero((pd[:, 2] >= near) & in_band).flatten()
    rgb_raw = torch.zeros((height, width, 3), dtype=f64)
    D_img = torch.zeros((height, width), dtype=f64)
    A_img = torch.zeros((height, width), dtype=f64)
    if keep.numel():
        p = p_all[keep]
        x, y, z = p.unbind(1)
        R = _rotmat(torch, params["quats"][keep])
        s = torch.exp(params["log_scales"][keep])
        M = (Wcw @ R) * s[:, None, :]  # camera-frame R diag(s)
        Sc = M @ M.transpose(1, 2)
        zero = torch.zeros_like(z)
        J = torch.stack(
            [
                torch.stack([fx / z, zero, -fx * x / z**2], 1),
                torch.stack([zero, fy / z, -fy * y / z**2], 1),
            ],
            1,
        )
        S2 = J @ Sc @ J.transpose(1, 2)
        A = S2[:, 0, 0] + LOWPASS
        B = S2[:, 0, 1]
        C = S2[:, 1, 1] + LOWPASS
        det = A * C - B * B
        ca, cb, cc = C / det, -B / det, A / det
        u = fx * x / z + cx
        v = fy * y / z + cy
        with torch.no_grad():
            lam = 0.5 * (A + C) + torch.sqrt(0.25 * (A - C) ** 2 + B * B)
            r = torch.ceil(SIGMA_CUT * torch.sqrt(lam))
        o = torch.sigmoid(params["opacity_logits"][keep])
        col = params["colors"][keep]
        order = torch.argsort(z.detach(), stable=True)
        for y0 in range(0, height, _BLOCK):
            for x0 in range(0, width, _BLOCK):
                y1, x1 = min(y0 + _BLOCK, height), min(x0 + _BLOCK, width)
                ys, xs = torch.meshgrid(
                    torch.arange(y0, y1, dtype=f64) + 0.5,
                    torch.arange(x0, x1, dtype=f64) + 0.5,
                    indexing="ij",
                )
                px, py = xs.reshape(-1, 1), ys.reshape(-1, 1)
                with torch.no_grad():  # Gaussians whose 3σ square meets the block, depth order
                    uo, vo, ro = u[order], v[order], r[order]
                    hit = (
                        (uo + ro >= x0 + 0.5)
                        & (uo - ro <= x1 - 0.5)
                        & (vo + ro >= y0 + 0.5)
                        & (vo - ro <= y1 - 0.5)
                    )
                idx = order[hit]
                if idx.numel() == 0:
                    continue
                dx, dy = px - u[idx], py - v[idx]  # [P, n]
                power = -0.5 * (ca[idx] * dx * dx + cc[idx] * dy * dy) - cb[idx] * dx * dy
                alpha = torch.clamp(o[idx] * torch.exp(power), max=ALPHA_MAX)
                with torch.no_grad():
                    inside = (dx.abs() <= r[idx]) & (dy.abs() <= r[idx])
                    valid = inside & (alpha >= ALPHA_MIN)
                    t_incl = torch.cumprod(1 - torch.where(valid, alpha, 0.0), dim=1)
                    include = valid & (t_incl >= T_MIN)
                am = torch.where(include, alpha, torch.zeros_like(alpha))
                tc = torch.cumprod(1 - am, dim=1)
                t_excl = torch.cat([torch.ones_like(tc[:, :1]), tc[:, :-1]], dim=1)
                w = am * t_excl
                shp = (y1 - y0, x1 - x0)
                rgb_raw[y0:y1, x0:x1] = (w @ col[idx]).reshape(*shp, 3)
                D_img[y0:y1, x0:x1] = (w @ z[idx]).reshape(shp)
                A_img[y0:y1, x0:x1] = w.sum(1).reshape(shp)
    rgb = rgb_raw
    if background is not None:
        rgb = rgb_raw + (1 - A_img)[..., None] * torch.as_tensor(np.asarray(background), dtype=f64)
    valid = A_img.detach() > depth_min_alpha
    depth = torch.where(valid, D_img / torch.where(valid, A_img, torch.ones_like(A_img)), 0.0)
    return {"rgb": rgb, "rgb_raw": rgb_raw, "depth": depth, "alpha": A_img, "depth_raw": D_img}


_FIELDS = ("means", "quats", "log_scales", "opacity_logits", "colors")


def _params(gmap: GaussianMap, requires_grad: bool) -> dict:
    torch = _torch()
    return {
        f: torch.tensor(getattr(gmap, f), dtype=torch.float64, requires_grad=requires_grad)
        for f in _FIELDS
    }


def render(
    gmap: GaussianMap,
    camera: Camera,
    *,
    background=None,
    near: float = 0.01,
    depth_min_alpha: float = 0.5,
):
    """The reference forward as a :class:`~kinova_splat.splat.render.RenderOutput`."""

    torch = _torch()
    with torch.no_grad():
        out = render_torch(
            _params(gmap, False),
            camera.K,
            camera.T_cam_world,
            camera.width,
            camera.height,
            near=near,
            background=background,
            depth_min_alpha=depth_min_alpha,
        )
    return RenderOutput(*(out[k].numpy() for k in ("rgb", "depth", "alpha", "depth_raw")))


def render_backward(
    gmap: GaussianMap,
    camera: Camera,
    *,
    grad_rgb=None,
    grad_depth=None,
    grad_alpha=None,
    grad_depth_raw=None,
    background=None,
    near: float = 0.01,
    depth_min_alpha: float = 0.5,
):
    """Autograd gradients of ``L = Σ grad_X · X`` (X = rgb, depth, alpha, depth_raw)."""

    torch = _torch()
    H, W = camera.height, camera.width
    params = _params(gmap, True)
    twist = torch.zeros(6, dtype=torch.float64, requires_grad=True)
    out = render_torch(
        params,
        camera.K,
        camera.T_cam_world,
        W,
        H,
        twist=twist,
        near=near,
        background=background,
        depth_min_alpha=depth_min_alpha,
    )
    loss = torch.zeros((), dtype=torch.float64)
    for key, g, shape in (
        ("rgb", grad_rgb, (H, W, 3)),
        ("depth", grad_depth, (H, W)),
        ("alpha", grad_alpha, (H, W)),
        ("depth_raw", grad_depth_raw, (H, W)),
    ):
        if g is not None:
            loss = loss + (out[key] * torch.as_tensor(as_array(key, g, shape))).sum()
    leaves = [params[f] for f in _FIELDS] + [twist]
    grads = torch.autograd.grad(loss, leaves, allow_unused=True) if loss.requires_grad else None
    res = [
        np.zeros(leaf.shape) if grads is None or gr is None else gr.numpy()
        for leaf, gr in zip(leaves, grads if grads is not None else [None] * len(leaves))
    ]
    return RenderGrads(*res)


def fisher_diag_bruteforce(
    gmap: GaussianMap,
    camera: Camera,
    *,
    weight_rgb: float = 1.0,
    weight_depth: float = 0.0,
    weight_alpha: float = 0.0,
    near: float = 0.01,
):
    """Diagonal Fisher by one autograd pass per pixel and channel (tiny images only)."""

    torch = _torch()
    params = _params(gmap, True)
    out = render_torch(params, camera.K, camera.T_cam_world, camera.width, camera.height, near=near)
    leaves = [params[f] for f in _FIELDS]
    acc = [torch.zeros_like(leaf) for leaf in leaves]
    chans = [(out["rgb_raw"][..., c], weight_rgb) for c in range(3)]
    chans += [(out["depth_raw"], weight_depth), (out["alpha"], weight_alpha)]
    for img, wgt in chans:
        if wgt == 0 or not img.requires_grad:
            continue
        for val in img.reshape(-1):
            gs = torch.autograd.grad(val, leaves, retain_graph=True, allow_unused=True)
            for a, g in zip(acc, gs):
                if g is not None:
                    a += wgt * g * g
    return FisherDiag(*(a.detach().numpy() for a in acc))
