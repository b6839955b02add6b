"""Online RGB-D mapping: grow and refine a :class:`GaussianMap` one posed frame at a time.

:meth:`OnlineMapper.integrate` does, for one :class:`~kinova_splat.camera.RGBDFrame`
(poses are given, no tracking):

1. **Seeding** (SplaTAM-style densification).  Render the map at the frame's camera.  A
   pixel is *unexplained* when its observed depth is valid and either the rendered
   accumulated alpha is below ``seed_alpha`` (0.5) or the rendered depth lies behind the
   observed depth by more than ``seed_depth_factor`` (50) × the median absolute depth
   error of the frame (clipped to [``seed_depth_min``, ``seed_depth_max``]: an occluder can
   dominate the median).  Unexplained pixels on a grid of stride ``seed_stride`` (random
   offset per frame) are back-projected from the *observed* depth.  The capacity is
   ``max_new_per_frame`` and what ``max_gaussians`` leaves; a grid with more pixels than
   that is coarsened (the smallest stride, up to 64, whose grid fits, so no random holes),
   and only at stride 64 is a seeded random subset taken.  Each becomes an
   isotropic Gaussian with ``σ = seed_scale · stride · z / f`` (the pixel spacing of the
   grid at that depth; SplaTAM's ``z / f`` at stride 1), the pixel's colour and opacity
   ``init_opacity`` (0.5).
2. **Optimisation**: ``n_iters`` Adam steps on the paper's loss (eq. 3dgs_loss)
   ``L = mean_pixels [ Σ_c |Ĉ_c − C_c| + ψ |D̂ − D| ]`` with ``ψ = depth_weight`` (0.5),
   ``Ĉ`` rendered over the ``background`` colour and ``D̂ = depth_raw`` (composited, not
   alpha-normalised, depth: it also pulls opacity up where a surface is observed), the
   depth term on observed-valid pixels only.  Even iterations use the current frame, odd
   ones a keyframe drawn (seeded) from the window of the ``keyframe_window`` most recent
   integrated frames.  Adam is sparse: only Gaussians with a non-zero gradient in a view
   are updated, with per-Gaussian step counts (new Gaussians start fresh).  Learning
   rates per parameter group: see :class:`MapperConfig` (colours and positions in their
   units: [0, 1] and m).  Quaternions are renormalised, colours clipped to [0, 1].
3. **Pruning**: opacity below ``prune_opacity`` (0.005, SplaTAM), or largest scale above
   ``max_scale`` (0.1 m).  The map never exceeds ``max_gaussians``: seeding only fills
   the remaining capacity.
4. **Bookkeeping** for later stages, re-indexed with the map on every seeding/pruning:
   :attr:`stats` (:class:`~kinova_splat.splat.mapping.observations.ObservationStats`, updated
   with :func:`visible_gaussians` against the map's own rendered depth at the frame) and
   :attr:`fisher_prior` (:class:`~kinova_splat.splat.info.fisher.FisherPrior`: the frame's
   ``H_obs`` at ``fisher_resolution``, weights ``fisher_weight_rgb``/``_depth``, added
   after optimisation).

Background / no-depth pixels: MuJoCo renders "nothing seen" (sky, beyond z_far) as depth
0 and colour black.  The map is rendered over ``background`` = black, so such pixels ask
for transparency through the colour term; they never seed Gaussians and carry no depth
loss.  The floor is real geometry (valid depth) and is mapped like any surface.

Deterministic under ``seed`` for a given numba thread count (the kernels are).

>>> mapper = OnlineMapper(MapperConfig(), seed=0)       # doctest: +SKIP
>>> info = mapper.integrate(env.render_rgbd())          # doctest: +SKIP
>>> info["added"], info["size"], len(mapper.stats)      # doctest: +SKIP
"""

from __future__ import annotations

import time
from collections import deque
from dataclasses import dataclass

import numpy as np

from kinova_splat.camera import Camera, RGBDFrame
from kinova_splat.errors import ShapeError
from kinova_splat.splat.gaussian_map import GaussianMap, logit
from kinova_splat.splat.info.fisher import DEFAULT_PARAMS, LAMBDA, FisherPrior, observed_fisher
from kinova_splat.splat.mapping.observations import ObservationStats, visible_gaussians
from kinova_splat.splat.render import NEAR, render, render_backward

_FIELDS = ("means", "quats", "log_scales", "opacity_logits", "colors")


@dataclass
class MapperConfig:
    """Online-mapper settings (defaults run the shelf scene at 160x120 in < 0.5 s/frame)."""

    # seeding
    seed_stride: int = 2  # [px] grid step over unexplained pixels
    seed_alpha: float = 0.5  # silhouette threshold: alpha below it = unexplained
    seed_depth_factor: float = 50.0  # × median |depth error| (SplaTAM)
    seed_depth_min: float = 0.01  # [m] floor of that threshold
    seed_depth_max: float = 0.04  # [m] cap (an occluder can dominate the median)
    seed_scale: float = 1.0  # σ = seed_scale · stride · z / f
    init_opacity: float = 0.5
    max_new_per_frame: int = 5000
    # optimisation (paper eq. 3dgs_loss: Σ L1(C) + ψ L1(D))
    n_iters: int = 6
    depth_weight: float = 0.5  # ψ in [0, 1)
    keyframe_window: int = 12  # most recent integrated frames kept for replay
    lr_means: float = 5e-4  # [m]
    lr_quats: float = 2e-3
    lr_log_scales: float = 5e-3
    lr_opacity_logits: float = 5e-2
    lr_colors: float = 1e-2
    adam_betas: tuple[float, float] = (0.9, 0.999)
    adam_eps: float = 1e-15
    min_scale: float = 2e-4  # [m] log_scales clamped from below
    # pruning / capacity
    prune_opacity: float = 0.005
    max_scale: float = 0.1  # [m]
    max_gaussians: int = 100_000
    # rendering / bookkeeping
    background: tuple[float, float, float] = (0.0, 0.0, 0.0)  # MuJoCo's clear colour
    fisher_resolution: tuple[int, int] | None = (80, 60)  # None = frame resolution
    fisher_weight_rgb: float = 1.0
    fisher_weight_depth: float = 1.0
    fisher_lambda: float = LAMBDA
    visibility_tol: float = 0.02  # [m] see visible_gaussians

    def __post_init__(self) -> None:
        if not 0.0 <= self.depth_weight < 1.0:
            raise ShapeError(f"depth_weight (ψ) must lie in [0, 1), got {self.depth_weight}")
        if self.seed_stride < 1 or self.n_iters < 0 or self.keyframe_window < 0:
            raise ShapeError("seed_stride >= 1, n_iters >= 0 and keyframe_window >= 0 required")
        if not 0.0 < self.init_opacity < 1.0:
            raise ShapeError(f"init_opacity must lie in (0, 1), got {self.init_opacity}")
        if self.max_gaussians < 1:
            raise ShapeError("max_gaussians must be >= 1")


@dataclass
class _View:
    rgb: np.ndarray  # [H, W, 3] float in [0, 1]
    depth: np.ndarray  # [H, W] m, 0 = invalid
    camera: Camera


class _Adam:
    """Sparse Adam over the map fields with per-row step counts."""

    def __init__(self, n: int):
        self.m = {f: np.zeros(_shape(f, n)) for f in _FIELDS}
        self.v = {f: np.zeros(_shape(f, n)) for f in _FIELDS}
        self.t = np.zeros(n, dtype=np.int64)

    def extend(self, n_new: int) -> None:
        for d in (self.m, self.v):
            for f in _FIELDS:
                d[f] = np.concatenate([d[f], np.zeros(_shape(f, n_new))])
        self.t = np.concatenate([self.t, np.zeros(n_new, dtype=np.int64)])

    def keep(self, idx) -> None:
        for d in (self.m, self.v):
            for f in _FIELDS:
                d[f] = d[f][idx]
        self.t = self.t[idx]


def _shape(f: str, n: int) -> tuple[int, ...]:
    return (n,) if f == "opacity_logits" else (n, 4 if f == "quats" else 3)


class OnlineMapper:
    """Incremental Gaussian-splat mapping from posed RGB-D frames (see module docstring).

    Attributes: ``gmap`` (:class:`GaussianMap`), ``stats`` (:class:`ObservationStats`),
    ``fisher_prior`` (:class:`FisherPrior`), all with one row per Gaussian;
    ``n_frames``: frames integrated.
    """

    def __init__(self, config: MapperConfig | None = None, seed: int = 0):
        self.config = config or MapperConfig()
        self.rng = np.random.default_rng(seed)
        self.gmap = GaussianMap.empty()
        self.stats = ObservationStats(0)
        self.fisher_prior = FisherPrior(0, DEFAULT_PARAMS, self.config.fisher_lambda)
        self._adam = _Adam(0)
        self._keyframes: deque[_View] = deque(maxlen=max(self.config.keyframe_window, 1))
        self.n_frames = 0
        self.cameras: list = []  # the camera of every integrated frame, in order

    # ------------------------------------------------------------------ public
    def integrate(self, frame: RGBDFrame) -> dict:
        """Seed, optimise and prune with one frame; returns
        ``{"added", "pruned", "size", "loss", "time"}`` (loss: mean per-pixel loss of the
        last iteration on the current frame, time in s)."""
        t0 = time.perf_counter()
        view = self._view(frame)
        cfg = self.config
        added = self._seed(view)
        loss = float("nan")
        for it in range(cfg.n_iters):
            use_kf = it % 2 == 1 and len(self._keyframes) > 0 and cfg.keyframe_window > 0
            v = self._keyframes[self.rng.integers(len(self._keyframes))] if use_kf else view
            step_loss = self._step(v)
            if v is view:
                loss = step_loss
        pruned = self._prune()
        self._observe(view)
        self.cameras.append(view.camera)
        if cfg.keyframe_window > 0:
            self._keyframes.append(view)
        self.n_frames += 1
        return {
            "added": added,
            "pruned": pruned,
            "size": len(self.gmap),
            "loss": loss,
            "time": time.perf_counter() - t0,
        }

    def render(self, camera, **kwargs):
        """Render the current map as the mapper sees it: the Gaussians kept by
        :func:`in_view` (guard band), over the mapper's background.  Use this, not the raw
        :func:`render` of the whole map, to evaluate the map (see :func:`in_view`)."""
        kwargs.setdefault("background", self.config.background)
        return render(self.gmap.subset(in_view(self.gmap, camera)), camera, **kwargs)

    # ------------------------------------------------------------------ steps
    @staticmethod
    def _view(frame: RGBDFrame) -> _View:
        rgb = np.asarray(frame.rgb)
        cam = frame.camera
        H, W = cam.height, cam.width
        if rgb.shape != (H, W, 3):
            raise ShapeError(f"frame.rgb: expected shape ({H}, {W}, 3), got {rgb.shape}")
        depth = np.asarray(frame.depth, dtype=np.float64)
        if depth.shape != (H, W):
            raise ShapeError(f"frame.depth: expected shape ({H}, {W}), got {depth.shape}")
        rgb = rgb.astype(np.float64) / 255.0 if rgb.dtype == np.uint8 else rgb.astype(np.float64)
        depth = np.where(np.isfinite(depth) & (depth > 0), depth, 0.0)
        return _View(rgb, depth, cam)

    def _seed(self, view: _View) -> int:
        cfg = self.config
        cam = view.camera
        valid = view.depth > 0
        if len(self.gmap):
            out = self.render(cam, background=None)
            both = valid & (out.depth > 0)
            err = np.abs(out.depth - view.depth)
            med = float(np.median(err[both])) if both.any() else 0.0
            thr = min(max(cfg.seed_depth_factor * med, cfg.seed_depth_min), cfg.seed_depth_max)
            behind = both & (out.depth > view.depth + thr)
            need = valid & ((out.alpha < cfg.seed_alpha) | behind)
        else:
            need = valid
        cap = min(cfg.max_new_per_frame, cfg.max_gaussians - len(self.gmap))
        if cap <= 0 or not need.any():
            return 0
        # the smallest stride >= seed_stride whose grid fits the capacity (no random holes)
        s = cfg.seed_stride
        while True:
            oy, ox = (int(o) for o in self.rng.integers(0, s, 2))
            rows, cols = np.nonzero(need[oy::s, ox::s])
            if len(rows) <= cap or s >= 64:
                break
            s += 1
        rows, cols = rows * s + oy, cols * s + ox
        if len(rows) > cap:
            pick = np.sort(self.rng.choice(len(rows), cap, replace=False))
            rows, cols = rows[pick], cols[pick]
        if len(rows) == 0:
            return 0
        z = view.depth[rows, cols]
        K = cam.K
        x = (cols + 0.5 - K[0, 2]) / K[0, 0] * z
        y = (rows + 0.5 - K[1, 2]) / K[1, 1] * z
        pc = np.stack([x, y, z], axis=1)
        Twc = cam.T_world_cam
        means = pc @ Twc[:3, :3].T + Twc[:3, 3]
        f = 0.5 * (K[0, 0] + K[1, 1])
        sigma = np.maximum(cfg.seed_scale * s * z / f, cfg.min_scale)
        n = len(z)
        new = GaussianMap(
            means,
            np.tile([1.0, 0.0, 0.0, 0.0], (n, 1)),
            np.repeat(np.log(sigma)[:, None], 3, axis=1),
            np.full(n, float(logit(cfg.init_opacity))),
            view.rgb[rows, cols],
        )
        self.gmap = GaussianMap.concatenate([self.gmap, new])
        self.stats.extend(n)
        self.fisher_prior.extend(n)
        self._adam.extend(n)
        return n

    def _step(self, view: _View) -> float:
        """One Adam step on one view; returns its mean per-pixel loss."""
        cfg = self.config
        if len(self.gmap) == 0:
            return float("nan")
        cam = view.camera
        idx = in_view(self.gmap, cam)
        g = self.gmap.subset(idx)
        bg = np.asarray(cfg.background, dtype=np.float64)
        out = render(g, cam, background=bg)
        npx = cam.width * cam.height
        rc = out.rgb - view.rgb
        valid = view.depth > 0
        rd = np.where(valid, out.depth_raw - view.depth, 0.0)
        loss = (np.abs(rc).sum() + cfg.depth_weight * np.abs(rd).sum()) / npx
        if len(idx) == 0:
            return float(loss)
        grads = render_backward(
            g,
            cam,
            grad_rgb=np.sign(rc) / npx,
            grad_depth_raw=cfg.depth_weight * np.sign(rd) / npx,
            forward=out,
            background=bg,
        )
        self._adam_update(idx, grads)
        return float(loss)

    def _adam_update(self, idx: np.ndarray, grads) -> None:
        """Sparse Adam on the rows ``idx`` (those rendered) with a non-zero gradient."""
        cfg = self.config
        g = self.gmap
        gr = {f: getattr(grads, f) for f in _FIELDS}
        nz = (
            np.any(gr["means"] != 0, axis=1)
            | (gr["opacity_logits"] != 0)
            | np.any(gr["colors"] != 0, axis=1)
        )
        if not nz.any():
            return
        active = idx[nz]
        b1, b2 = cfg.adam_betas
        ad = self._adam
        ad.t[active] += 1
        t = ad.t[active].astype(np.float64)
        c1, c2 = 1.0 - b1**t, 1.0 - b2**t
        for f in _FIELDS:
            lr = getattr(cfg, f"lr_{f}")
            gf = gr[f][nz]
            m = b1 * ad.m[f][active] + (1 - b1) * gf
            v = b2 * ad.v[f][active] + (1 - b2) * gf * gf
            ad.m[f][active], ad.v[f][active] = m, v
            cc1, cc2 = (c1, c2) if gf.ndim == 1 else (c1[:, None], c2[:, None])
            getattr(g, f)[active] -= lr * (m / cc1) / (np.sqrt(v / cc2) + cfg.adam_eps)
        q = g.quats[active]
        g.quats[active] = q / np.linalg.norm(q, axis=1, keepdims=True)
        g.colors[active] = np.clip(g.colors[active], 0.0, 1.0)
        g.log_scales[active] = np.maximum(g.log_scales[active], np.log(cfg.min_scale))

    def _prune(self) -> int:
        cfg = self.config
        g = self.gmap
        if len(g) == 0:
            return 0
        keep = (g.opacities >= cfg.prune_opacity) & (
            g.log_scales.max(axis=1) <= np.log(cfg.max_scale)
        )
        if len(g) > cfg.max_gaussians:  # cannot happen through seeding; kept for safety
            order = np.argsort(-g.opacities, kind="stable")
            cut = np.zeros(len(g), dtype=bool)
            cut[order[: cfg.max_gaussians]] = True
            keep &= cut
        n_pruned = int((~keep).sum())
        if n_pruned:
            idx = np.flatnonzero(keep)
            self.gmap = g.subset(idx)
            self.stats.keep(idx)
            self.fisher_prior.keep(idx)
            self._adam.keep(idx)
        return n_pruned

    def _observe(self, view: _View) -> None:
        cfg = self.config
        g = self.gmap
        if len(g) == 0:
            return
        cam = view.camera
        idx = in_view(g, cam)
        sub = g.subset(idx)
        out = render(sub, cam)
        vis = visible_gaussians(sub.means, cam, out.depth, tol=cfg.visibility_tol)
        self.stats.add(idx[vis], g.means, cam.position)
        self._add_fisher(cam, idx, sub, out)

    def _add_fisher(self, cam, idx=None, sub=None, out=None) -> None:
        """Add the view's ``H_obs`` of the current map to :attr:`fisher_prior`."""
        cfg, g = self.config, self.gmap
        if idx is None:
            idx = in_view(g, cam)
            sub = g.subset(idx)
        assert sub is not None
        res = cfg.fisher_resolution
        fcam = cam if res is None else cam.scaled(*res)
        H = np.zeros((len(g), self.fisher_prior.H.shape[1]))
        H[idx] = observed_fisher(
            sub,
            fcam,
            weight_rgb=cfg.fisher_weight_rgb,
            weight_depth=cfg.fisher_weight_depth,
            params=self.fisher_prior.params,
            forward=out if (out is not None and fcam is cam) else None,
        )
        self.fisher_prior.add(H, fcam.width * fcam.height)

    def recompute_fisher_prior(self) -> float:
        """Recompute :attr:`fisher_prior` on the current map from every integrated view
        (FisherRF's prior: the information the views hold about the map as it is now, not
        as it was when each view was integrated).  The object is updated in place (its
        holders see the new values); returns the wall time [s]."""
        t0 = time.perf_counter()
        self.fisher_prior.reset(len(self.gmap))
        if len(self.gmap):
            for cam in self.cameras:
                self._add_fisher(cam)
        return time.perf_counter() - t0


def in_view(gmap: GaussianMap, camera, guard: float = 3.0) -> np.ndarray:
    """Indices of the Gaussians whose ``guard``-σ sphere, projected at its mean's depth,
    may touch the image (a cheap frustum cull with a guard band).

    Besides speed, this guards the renderer's linearised (EWA) projection, which has no
    x/z clamp: a small Gaussian just in front of the near plane but far outside the
    field of view gets a huge 2D footprint and paints the whole image at ~1 cm depth.
    Dropping every Gaussian whose projected mean lies farther than its projected
    ``guard·σ_max`` (+1 px) outside the image removes those artefacts.
    """
    if len(gmap) == 0:
        return np.zeros(0, dtype=np.int64)
    Tcw = camera.T_cam_world
    pc = gmap.means @ Tcw[:3, :3].T + Tcw[:3, 3]
    z = pc[:, 2]
    ok = z > NEAR
    zs = np.where(ok, z, 1.0)
    r = guard * np.exp(gmap.log_scales.max(axis=1)) / zs
    K = camera.K
    u = K[0, 0] * pc[:, 0] / zs + K[0, 2]
    v = K[1, 1] * pc[:, 1] / zs + K[1, 2]
    ru, rv = K[0, 0] * r + 1.0, K[1, 1] * r + 1.0
    ok &= (u > -ru) & (u < camera.width + ru) & (v > -rv) & (v < camera.height + rv)
    return np.flatnonzero(ok)
