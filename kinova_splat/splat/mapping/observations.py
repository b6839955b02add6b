"""Per-Gaussian observation statistics: how often, and from which directions.

The mapper updates an :class:`ObservationStats` after every integrated frame; the
COVER selector reads its direction bins.  Directions are binned on ``n_bins`` (default
128) points of a Fibonacci sphere: a camera that sees Gaussian ``i`` increments the
bin nearest to ``normalize(μ_i − camera_centre)``.

Visibility of a Gaussian in a view (:func:`visible_gaussians`): its mean projects
inside the image, lies in front of the near plane, and is not hidden, i.e. its camera
z is at most ``tol`` behind the rendered depth at its pixel (pixels with no rendered
surface hide nothing).
"""

from __future__ import annotations

import numpy as np

from kinova_splat.camera import Camera


def fibonacci_directions(n: int = 128) -> np.ndarray:
    """``n`` near-uniform unit vectors [n, 3] on the sphere."""
    i = np.arange(n) + 0.5
    phi = np.arccos(1 - 2 * i / n)
    theta = np.pi * (1 + 5**0.5) * i
    return np.stack([np.cos(theta) * np.sin(phi), np.sin(theta) * np.sin(phi), np.cos(phi)], axis=1)


def visible_gaussians(
    means: np.ndarray,
    camera: Camera,
    rendered_depth: np.ndarray | None = None,
    tol: float = 0.02,
    near: float = 0.01,
) -> np.ndarray:
    """Indices of the Gaussians (by their means [N, 3]) seen by ``camera``."""
    if len(means) == 0:
        return np.zeros(0, dtype=np.int64)
    uv, z = camera.project(means)
    with np.errstate(invalid="ignore"):
        ok = (
            (z > near)
            & (uv[:, 0] >= 0)
            & (uv[:, 0] < camera.width)
            & (uv[:, 1] >= 0)
            & (uv[:, 1] < camera.height)
        )
    idx = np.flatnonzero(ok)
    if rendered_depth is not None and len(idx):
        col = uv[idx, 0].astype(np.int64)
        row = uv[idx, 1].astype(np.int64)
        d = np.asarray(rendered_depth)[row, col]
        idx = idx[(d <= 0) | (z[idx] <= d + tol)]
    return idx


class ObservationStats:
    """Observation counts [N] and direction-bin counts [N, n_bins] of a map's Gaussians."""

    def __init__(self, n: int = 0, n_bins: int = 128):
        self.directions = fibonacci_directions(n_bins)
        self.counts = np.zeros(n, dtype=np.int64)
        self.bins = np.zeros((n, n_bins), dtype=np.uint16)

    def __len__(self) -> int:
        return len(self.counts)

    def extend(self, n_new: int) -> None:
        """Append ``n_new`` never-observed Gaussians."""
        self.counts = np.concatenate([self.counts, np.zeros(n_new, dtype=np.int64)])
        self.bins = np.concatenate(
            [self.bins, np.zeros((n_new, self.bins.shape[1]), dtype=np.uint16)]
        )

    def keep(self, mask_or_index) -> None:
        """Keep only the selected Gaussians (after pruning)."""
        self.counts = self.counts[mask_or_index]
        self.bins = self.bins[mask_or_index]

    def bin_of(self, means: np.ndarray, centre: np.ndarray) -> np.ndarray:
        d = means - centre
        d /= np.maximum(np.linalg.norm(d, axis=1, keepdims=True), 1e-12)
        return np.argmax(d @ self.directions.T, axis=1)

    def add(self, idx: np.ndarray, means: np.ndarray, centre: np.ndarray) -> None:
        """Record that Gaussians ``idx`` were seen from ``centre`` (``means``: the whole map)."""
        if len(idx) == 0:
            return
        self.counts[idx] += 1
        b = self.bin_of(means[idx], centre)
        np.add.at(self.bins, (idx, b), 1)

    def copy(self) -> ObservationStats:
        out = ObservationStats(0, self.bins.shape[1])
        out.counts, out.bins = self.counts.copy(), self.bins.copy()
        return out

    def coverage(self, means: np.ndarray, centre: np.ndarray) -> np.ndarray:
        """COVER coverage [N] in [0, 1] of each Gaussian for a camera at ``centre``.

        The maximum over the Gaussian's non-empty bins of ``(cos + 1) / 2`` between the
        bin direction and ``normalize(μ − centre)``; 0 for a never-seen Gaussian.
        """
        d = means - centre
        d /= np.maximum(np.linalg.norm(d, axis=1, keepdims=True), 1e-12)
        cos = d @ self.directions.T  # [N, B]
        cov = np.where(self.bins > 0, 0.5 * (cos + 1.0), 0.0)
        return cov.max(axis=1) if len(cov) else np.zeros(0)
