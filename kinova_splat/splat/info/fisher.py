"""Diagonal Fisher information of a view and the expected information gain (EIG).

Observed information (FisherRF, Gauss-Newton, diagonal)
-------------------------------------------------------
For a view (camera) the observed Fisher information of parameter ``θ_j`` is

    H_obs[j] = Σ_pixels [ w_rgb Σ_c (∂C_c/∂θ_j)² + w_depth (∂D/∂θ_j)² ]

with ``C`` the composited colour (no background) and ``D`` the composited depth
``depth_raw = Σ w_i z_i`` [m] of :mod:`kinova_splat.splat.render`.  Every pixel's
derivative is squared *before* the sum over pixels (the per-pixel squaring happens inside
:func:`kinova_splat.splat.render.render_fisher_diag`).  Default weights: ``w_rgb = 1``,
``w_depth = 1`` (the RGB-D variant of FisherRF; FisherRF itself is RGB only).

Parameters: ``means`` (3), ``log_scales`` (3), ``opacity_logits`` (1) and ``colors`` (3)
per Gaussian, i.e. :data:`DEFAULT_PARAMS`, 10 columns.  Rotation is dropped by default,
as in FisherRF; pass ``params=ALL_PARAMS`` to include the 4 raw quaternion entries.
An information matrix is an array ``H [N, P]`` whose columns are the parameters in the
order of ``params`` (:func:`param_columns` names the slices).

Resolution and scale
--------------------
``H_obs`` is a sum over pixels, so it grows with the pixel count.  A :class:`FisherPrior`
is kept per *reference image* of ``prior.pixels`` pixels (the pixel count of the first
view added); an observation rendered at ``p`` pixels is multiplied by ``prior.pixels / p``
before it is added to, or compared with, the prior.  Scoring at 80x60 and at 160x120 thus
estimates the same quantity (each pixel counts by its share of the image).  The
regulariser ``λ`` (default ``1e-6``, FisherRF's value) is in these units: squared
derivatives of [0, 1] colours and of metres of depth, summed over a reference image.

EIG
---
``eig = Σ_{j ∈ subset} H_obs[j] / (H_prior[j] + λ)`` (the trace of ``H_obs H_prior⁻¹``
with diagonal matrices), over every parameter column of the Gaussians in ``subset``
(index array or boolean mask; ``None`` = all).  Never-observed Gaussians have
``H_prior = 0`` and so weigh ``1/λ``: FisherRF's behaviour, which makes views of unmapped
Gaussians win.

>>> import numpy as np
>>> from kinova_splat.camera import Camera, intrinsics_from_fovy
>>> cam = Camera(intrinsics_from_fovy(60, 32, 24), 32, 24, np.eye(4))
>>> g = GaussianMap.from_arrays(means=[[0.0, 0.0, 2.0]], scales=[[0.05, 0.05, 0.05]],
...                             colors=[[1.0, 0.0, 0.0]], opacities=[0.9])
>>> prior = FisherPrior(len(g))
>>> before = eig(g, prior, cam)
>>> prior.add(observed_fisher(g, cam), cam.width * cam.height)
>>> bool(eig(g, prior, cam) < before)
True
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from kinova_splat.camera import Camera
from kinova_splat.errors import ShapeError, UnknownNameError
from kinova_splat.splat.gaussian_map import GaussianMap
from kinova_splat.splat.render import RenderOutput, render_fisher_diag

PARAM_SIZES = {"means": 3, "quats": 4, "log_scales": 3, "opacity_logits": 1, "colors": 3}
DEFAULT_PARAMS = ("means", "log_scales", "opacity_logits", "colors")  # rotation dropped
ALL_PARAMS = ("means", "quats", "log_scales", "opacity_logits", "colors")
LAMBDA = 1e-6  # FisherRF's regulariser of the prior


def _check_params(params: Sequence[str]) -> tuple[str, ...]:
    params = tuple(params)
    bad = [p for p in params if p not in PARAM_SIZES]
    if bad or not params or len(set(params)) != len(params):
        raise UnknownNameError(
            f"fisher params {list(params)} invalid; choose distinct names from {list(PARAM_SIZES)}"
        )
    return params


def param_columns(params: Sequence[str] = DEFAULT_PARAMS) -> dict[str, slice]:
    """Column slice of each parameter in an information matrix ``H [N, P]``."""
    out, c = {}, 0
    for p in _check_params(params):
        out[p] = slice(c, c + PARAM_SIZES[p])
        c += PARAM_SIZES[p]
    return out


def n_columns(params: Sequence[str] = DEFAULT_PARAMS) -> int:
    return sum(PARAM_SIZES[p] for p in _check_params(params))


def _camera_at(camera: Camera, resolution) -> Camera:
    if resolution is None:
        return camera
    w, h = (int(r) for r in resolution)
    if (w, h) == (camera.width, camera.height):
        return camera
    return camera.scaled(w, h)


def observed_fisher(
    gmap: GaussianMap,
    camera: Camera,
    *,
    weight_rgb: float = 1.0,
    weight_depth: float = 1.0,
    resolution: tuple[int, int] | None = None,
    params: Sequence[str] = DEFAULT_PARAMS,
    forward: RenderOutput | None = None,
    precision: str = "float32",
) -> np.ndarray:
    """``H_obs [N, P]`` of the view ``camera`` (at ``resolution`` (w, h) if given).

    A plain sum over the pixels of the camera used (no rescaling; see
    :meth:`FisherPrior.add`).  ``forward``: a :func:`render` output of the same map and
    camera object, to skip the forward pass.
    """
    params = _check_params(params)
    cam = _camera_at(camera, resolution)
    if len(gmap) == 0:
        return np.zeros((0, n_columns(params)))
    if forward is not None and cam is not camera:
        forward = None
    fd = render_fisher_diag(
        gmap,
        cam,
        weight_rgb=weight_rgb,
        weight_depth=weight_depth,
        weight_alpha=0.0,
        forward=forward,
        precision=precision,
    )
    cols = [np.asarray(getattr(fd, p)).reshape(len(gmap), -1) for p in params]
    return np.concatenate(cols, axis=1)


class FisherPrior:
    """Accumulated diagonal information ``H [N, P]`` of a map's Gaussians.

    ``H`` is the sum of the ``H_obs`` of every integrated view, each rescaled to the
    reference pixel count ``pixels`` (see the module docstring); ``lam`` regularises its
    inverse.  Rows follow the map: :meth:`extend` after adding Gaussians, :meth:`keep`
    after pruning.
    """

    def __init__(
        self,
        n: int = 0,
        params: Sequence[str] = DEFAULT_PARAMS,
        lam: float = LAMBDA,
        pixels: int | None = None,
    ):
        if not (np.isfinite(lam) and lam > 0):
            raise ShapeError(f"lam: must be finite and > 0, got {lam}")
        self.params = _check_params(params)
        self.lam = float(lam)
        self.H = np.zeros((int(n), n_columns(self.params)))
        self.pixels = None if pixels is None else int(pixels)
        self.n_views = 0

    def __len__(self) -> int:
        return self.H.shape[0]

    def scale_for(self, pixels: int) -> float:
        """Factor that brings an observation over ``pixels`` pixels to the reference."""
        return 1.0 if self.pixels is None else self.pixels / float(pixels)

    def add(self, H_obs: np.ndarray, pixels: int) -> None:
        """Add one view's ``H_obs [N, P]`` computed over ``pixels`` pixels."""
        H_obs = np.asarray(H_obs, dtype=np.float64)
        if H_obs.shape != self.H.shape:
            raise ShapeError(f"H_obs: expected shape {self.H.shape}, got {H_obs.shape}")
        if self.pixels is None:
            self.pixels = int(pixels)
        self.H += self.scale_for(pixels) * H_obs
        self.n_views += 1

    def extend(self, n_new: int) -> None:
        """Append ``n_new`` never-observed Gaussians (zero information)."""
        self.H = np.concatenate([self.H, np.zeros((int(n_new), self.H.shape[1]))])

    def keep(self, mask_or_index) -> None:
        """Keep only the selected rows (after pruning)."""
        self.H = self.H[mask_or_index]

    def reset(self, n: int) -> None:
        """Zero information for ``n`` Gaussians (before recomputing it from the views)."""
        self.H = np.zeros((int(n), n_columns(self.params)))
        self.pixels = None
        self.n_views = 0

    def copy(self) -> FisherPrior:
        out = FisherPrior(0, self.params, self.lam, self.pixels)
        out.H, out.n_views = self.H.copy(), self.n_views
        return out

    def inverse(self) -> np.ndarray:
        """``1 / (H + λ)`` [N, P]."""
        return 1.0 / (self.H + self.lam)


def _rows(subset, n: int) -> np.ndarray | slice:
    if subset is None:
        return slice(None)
    idx = np.asarray(subset)
    if idx.dtype == bool:
        if idx.shape != (n,):
            raise ShapeError(f"subset: boolean mask must have shape ({n},), got {idx.shape}")
        return np.flatnonzero(idx)
    idx = idx.astype(np.int64).ravel()
    if idx.size and (idx.min() < -n or idx.max() >= n):
        raise ShapeError(f"subset: index out of range for a map of {n} Gaussians")
    return idx


def _check_prior(gmap: GaussianMap, prior: FisherPrior) -> None:
    if len(prior) != len(gmap):
        raise ShapeError(f"prior has {len(prior)} rows but the map has {len(gmap)} Gaussians")


def relative_damping(H: np.ndarray, rel: float, floor: float) -> float:
    """``λ = max(floor, rel · median of the positive entries of H)`` (``floor`` when
    ``rel ≤ 0`` or nothing is positive): a never-observed parameter then weighs ``1/rel``
    typical observations instead of ``1/λ_FisherRF``."""
    if rel <= 0 or H.size == 0:
        return floor
    flat = H.ravel()
    if flat.size > 200_000:  # a deterministic stride sample is plenty for a median
        flat = flat[:: flat.size // 100_000]
    pos = flat[flat > 0]
    return max(floor, rel * float(np.median(pos))) if pos.size else floor


def range_prior(means: np.ndarray, H_means: np.ndarray, position) -> np.ndarray:
    """The means' diagonal prior Fisher along each Gaussian's viewing ray from a camera at
    ``position``: ``dᵢᵀ diag(H_means[i]) dᵢ`` [N] with ``dᵢ`` the unit ray to ``μᵢ`` (the
    prior of the perception row's range term)."""
    d = np.asarray(means, float) - np.asarray(position, float)[:3]
    d /= np.maximum(np.linalg.norm(d, axis=1, keepdims=True), 1e-12)
    return np.sum(d * d * H_means, axis=1)


def damped_lambda(prior: FisherPrior, rel: float = 0.1) -> np.ndarray:
    """Per-column λ [P] of ``prior``: :func:`relative_damping` of each parameter group's
    columns (means, scales, opacity, colours), floored at ``prior.lam``."""
    lam = np.full(prior.H.shape[1], prior.lam)
    for sl in param_columns(prior.params).values():
        lam[sl] = relative_damping(prior.H[:, sl], rel, prior.lam)
    return lam


def damped_eig_terms(
    gmap: GaussianMap, prior: FisherPrior, camera: Camera, resolution=(80, 60), rel: float = 0.1
) -> np.ndarray:
    """The terms ``[N, P]`` of the view's EIG with the damped λ of :func:`damped_lambda`
    (rescaled to the prior's reference pixel count): their sum over any rows and columns
    is the EIG of those Gaussians and parameters."""
    _check_prior(gmap, prior)
    cam = _camera_at(camera, resolution)
    H = observed_fisher(gmap, cam, params=prior.params)
    return prior.scale_for(cam.width * cam.height) * H / (prior.H + damped_lambda(prior, rel))


def eig(
    gmap: GaussianMap,
    prior: FisherPrior,
    camera: Camera,
    subset=None,
    *,
    lam: float | np.ndarray | None = None,
    resolution: tuple[int, int] | None = None,
    weight_rgb: float = 1.0,
    weight_depth: float = 1.0,
    precision: str = "float32",
) -> float:
    """Expected information gain ``Σ_{j∈subset} H_obs[j] / (H_prior[j] + λ)`` of a view.

    ``resolution`` (w, h): render the view at that size (e.g. (80, 60) in the perception
    barrier); the observation is rescaled to the prior's reference pixel count.  ``lam``:
    the regulariser (a scalar or one per column, e.g. :func:`damped_lambda`; default
    ``prior.lam``).
    """
    _check_prior(gmap, prior)
    cam = _camera_at(camera, resolution)
    H = observed_fisher(
        gmap,
        cam,
        weight_rgb=weight_rgb,
        weight_depth=weight_depth,
        params=prior.params,
        precision=precision,
    )
    rows = _rows(subset, len(gmap))
    scale = prior.scale_for(cam.width * cam.height)
    lam_ = prior.lam if lam is None else np.asarray(lam, float)
    return float(scale * np.sum(H[rows] / (prior.H[rows] + lam_)))


def eig_batch(
    gmap: GaussianMap,
    prior: FisherPrior,
    cameras: Sequence[Camera],
    subset=None,
    **kwargs,
) -> np.ndarray:
    """EIG [n_cameras] of each candidate view against the same prior (see :func:`eig`)."""
    return np.array([eig(gmap, prior, c, subset, **kwargs) for c in cameras], dtype=np.float64)


def greedy_select(
    gmap: GaussianMap,
    prior: FisherPrior,
    cameras: Sequence[Camera],
    k: int,
    subset=None,
    *,
    resolution: tuple[int, int] | None = None,
    weight_rgb: float = 1.0,
    weight_depth: float = 1.0,
    precision: str = "float32",
) -> tuple[list[int], list[float]]:
    """FisherRF's greedy batch: pick the best view, add its ``H_obs`` to a *copy* of the
    prior, re-score the rest, ``k`` times.  Returns (chosen indices, their gains).

    Each candidate's ``H_obs`` is computed once (it does not depend on the prior) and kept
    only on its rows with information inside ``subset``; ``prior`` is not modified.
    """
    _check_prior(gmap, prior)
    rows = _rows(subset, len(gmap))
    all_rows = np.arange(len(gmap))[rows]
    work = prior.copy()
    obs = []  # (rows [m], H [m, P] rescaled to the reference pixel count)
    for c in cameras:
        cam = _camera_at(c, resolution)
        H = observed_fisher(
            gmap,
            cam,
            weight_rgb=weight_rgb,
            weight_depth=weight_depth,
            params=prior.params,
            precision=precision,
        )[all_rows]
        nz = np.flatnonzero(H.any(axis=1))
        if work.pixels is None:  # an empty prior takes the first candidate's pixel count
            work.pixels = cam.width * cam.height
        obs.append((all_rows[nz], work.scale_for(cam.width * cam.height) * H[nz]))
    chosen, gains = [], []
    for _ in range(min(int(k), len(cameras))):
        best, best_gain = -1, -np.inf
        for i, (r, H) in enumerate(obs):
            if i in chosen:
                continue
            g = float(np.sum(H / (work.H[r] + work.lam)))
            if g > best_gain:
                best, best_gain = i, g
        chosen.append(best)
        gains.append(best_gain)
        r, H = obs[best]
        work.H[r] += H
        work.n_views += 1
    return chosen, gains
