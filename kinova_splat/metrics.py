"""Reconstruction metrics: PSNR, SSIM, depth RMSE.

>>> import numpy as np
>>> a = np.zeros((4, 4, 3)); b = np.full((4, 4, 3), 0.1)
>>> round(psnr(a, b), 6)
20.0
>>> psnr(a, a)
inf
"""

from __future__ import annotations

import numpy as np

from kinova_splat.errors import ParameterError, ShapeError


def _pair(name: str, a, b) -> tuple[np.ndarray, np.ndarray]:
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    if a.shape != b.shape:
        raise ShapeError(f"{name}: shapes differ, {a.shape} vs {b.shape}")
    if a.size == 0:
        raise ShapeError(f"{name}: empty images")
    return a, b


def psnr(a, b, data_range: float = 1.0) -> float:
    """Peak signal-to-noise ratio ``10 log10(data_range² / MSE)`` in dB over all entries.

    Identical images (MSE = 0) give ``inf``.
    """
    a, b = _pair("psnr", a, b)
    if not (np.isfinite(data_range) and data_range > 0):
        raise ParameterError(f"psnr: data_range must be positive, got {data_range}")
    mse = float(np.mean((a - b) ** 2))
    if mse == 0.0:
        return float("inf")
    return float(10.0 * np.log10(data_range**2 / mse))


def ssim(a, b, data_range: float = 1.0) -> float:
    """Mean SSIM of two RGB images [H, W, 3] (or grey [H, W]) in [0, data_range].

    scikit-image's ``structural_similarity`` with the 3DGS-paper settings: Gaussian window
    σ = 1.5, population covariance, per channel (``channel_axis=-1`` for colour).
    """
    from skimage.metrics import structural_similarity

    a, b = _pair("ssim", a, b)
    if a.ndim not in (2, 3) or (a.ndim == 3 and a.shape[-1] != 3):
        raise ShapeError(f"ssim: expected [H, W] or [H, W, 3] images, got {a.shape}")
    return float(
        structural_similarity(
            a,
            b,
            gaussian_weights=True,
            sigma=1.5,
            use_sample_covariance=False,
            channel_axis=-1 if a.ndim == 3 else None,
            data_range=data_range,
        )
    )


def depth_rmse(pred, gt) -> float:
    """RMSE [m] over the pixels whose depth is finite and > 0 in both images.

    Returns ``nan`` when no pixel is valid in both.
    """
    p, g = _pair("depth_rmse", pred, gt)
    valid = np.isfinite(p) & np.isfinite(g) & (p > 0) & (g > 0)
    if not valid.any():
        return float("nan")
    return float(np.sqrt(np.mean((p[valid] - g[valid]) ** 2)))


def depth_median_error(pred, gt) -> float:
    """Median absolute depth error [m] over the pixels valid in both images (``nan`` if
    none).  Unlike :func:`depth_rmse` it is not dominated by the few silhouette pixels
    where a splat's rendered depth blends a near and a far surface."""
    p, g = _pair("depth_median_error", pred, gt)
    valid = np.isfinite(p) & np.isfinite(g) & (p > 0) & (g > 0)
    if not valid.any():
        return float("nan")
    return float(np.median(np.abs(p[valid] - g[valid])))


def _depth_errors(name: str, pred, gt) -> tuple[np.ndarray, np.ndarray]:
    """|pred − gt| over the pixels valid in both, and the mask of valid ground truth."""
    p, g = _pair(name, pred, gt)
    gt_valid = np.isfinite(g) & (g > 0)
    both = gt_valid & np.isfinite(p) & (p > 0)
    return np.abs(p[both] - g[both]), gt_valid


def depth_inlier_rmse(pred, gt, threshold: float = 0.05) -> float:
    """Depth RMSE [m] over the pixels valid in both images whose error is below
    ``threshold`` [m] (``nan`` if none): the accuracy of what the map got right, apart from
    the silhouette pixels that dominate :func:`depth_rmse`."""
    err, _ = _depth_errors("depth_inlier_rmse", pred, gt)
    err = err[err < threshold]
    return float(np.sqrt(np.mean(err**2))) if err.size else float("nan")


def depth_completeness(pred, gt, threshold: float = 0.05) -> float:
    """Share of the ground truth's valid depth pixels that the map renders within
    ``threshold`` [m] (``nan`` when the ground truth has none)."""
    err, gt_valid = _depth_errors("depth_completeness", pred, gt)
    n = int(gt_valid.sum())
    return float(np.sum(err < threshold) / n) if n else float("nan")


# ---------------------------------------------------------------- motion of a path
REVERSAL_COS = -0.5  # consecutive steps whose directions' cosine is below this reverse
STILL_STEP = 1e-4  # [m] a step shorter than this is standing still (0.5 cm/s at 0.02 s)


def reversal_share(path, segments=None, cos_below: float = REVERSAL_COS, still=STILL_STEP):
    """Share of consecutive moving steps of ``path`` [T, 3] whose directions reverse
    (cosine < ``cos_below``): the chatter of a filter that pushes the camera back and forth
    along a boundary.  Steps shorter than ``still`` [m] are standing and take part in no
    pair; ``segments`` [T] (e.g. the motion each point belongs to) keeps pairs within one
    segment (a new goal may turn the camera around).  NaN where no pair moves.

    >>> reversal_share([[0, 0, 0], [1, 0, 0], [0, 0, 0], [1, 0, 0]])
    1.0
    >>> reversal_share([[0, 0, 0], [1, 0, 0], [2, 0, 0], [2, 1, 0]])
    0.0
    """
    P = np.asarray(path, float).reshape(-1, 3)
    if len(P) < 3:
        return float("nan")
    d = np.diff(P, axis=0)
    n = np.linalg.norm(d, axis=1)
    ok = (n[:-1] > still) & (n[1:] > still)
    if segments is not None:
        seg = np.asarray(segments)
        if seg.shape != (len(P),):
            raise ShapeError(f"segments: expected shape ({len(P)},), got {seg.shape}")
        ok &= (seg[:-2] == seg[1:-1]) & (seg[1:-1] == seg[2:])
    if not ok.any():
        return float("nan")
    cos = np.einsum("ij,ij->i", d[:-1][ok], d[1:][ok]) / (n[:-1][ok] * n[1:][ok])
    return float(np.mean(cos < cos_below))


def path_extent(path) -> np.ndarray:
    """(x, y, z) extent [m] of ``path`` [T, 3]: the sides of its axis-aligned bounding box
    (zeros for an empty path)."""
    P = np.asarray(path, float).reshape(-1, 3)
    return np.ptp(P, axis=0) if len(P) else np.zeros(3)
