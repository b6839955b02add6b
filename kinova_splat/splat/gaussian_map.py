"""The 3D Gaussian map container.

A :class:`GaussianMap` is a plain dataclass of NumPy arrays, one row per Gaussian:

===================  ========  =====================================================
field                shape     meaning
===================  ========  =====================================================
``means``            [N, 3]    centres in the world frame [m]
``quats``            [N, 4]    unit rotations, (w, x, y, z)
``log_scales``       [N, 3]    natural log of the per-axis standard deviations [log m]
``opacity_logits``   [N]       logit of the opacity in (0, 1)
``colors``           [N, 3]    RGB in [0, 1] (spherical-harmonics degree 0, as a colour)
===================  ========  =====================================================

Covariance: ``Σ = R diag(s²) Rᵀ`` with ``R`` from ``quats`` and ``s = exp(log_scales)``.
The arrays are validated on construction (shapes, finiteness and unit quaternions:
:class:`~kinova_splat.errors.ShapeError`; colours in [0, 1], up to a round-off of
``1e-6``, and not NaN: :class:`~kinova_splat.errors.ParameterError`);
``float64`` is used throughout so that barrier gradients can be checked by finite
differences.

>>> import numpy as np
>>> g = GaussianMap.from_arrays(means=np.zeros((2, 3)), scales=np.full((2, 3), 0.01),
...                             colors=np.full((2, 3), 0.5), opacities=np.full(2, 0.9))
>>> len(g), g.covariances().shape
(2, (2, 3, 3))
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from kinova_splat._validate import as_array
from kinova_splat.errors import ParameterError, ShapeError

_QUAT_TOL = 1e-3
_COLOR_TOL = 1e-6  # round-off accepted outside [0, 1] (e.g. float32 files, cos-based shades)


def quat_to_rotmat(quats: np.ndarray) -> np.ndarray:
    """Rotation matrices [N, 3, 3] of unit quaternions [N, 4] in (w, x, y, z) order."""
    q = np.asarray(quats, dtype=np.float64)
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    R = np.empty(q.shape[:-1] + (3, 3))
    R[..., 0, 0] = 1 - 2 * (y * y + z * z)
    R[..., 0, 1] = 2 * (x * y - w * z)
    R[..., 0, 2] = 2 * (x * z + w * y)
    R[..., 1, 0] = 2 * (x * y + w * z)
    R[..., 1, 1] = 1 - 2 * (x * x + z * z)
    R[..., 1, 2] = 2 * (y * z - w * x)
    R[..., 2, 0] = 2 * (x * z - w * y)
    R[..., 2, 1] = 2 * (y * z + w * x)
    R[..., 2, 2] = 1 - 2 * (x * x + y * y)
    return R


def logit(p) -> np.ndarray:
    p = np.asarray(p, dtype=np.float64)
    return np.log(p) - np.log1p(-p)


def sigmoid(x: np.ndarray) -> np.ndarray:
    x = np.asarray(x, dtype=np.float64)
    return 0.5 * (1.0 + np.tanh(0.5 * x))


@dataclass(eq=False)
class GaussianMap:
    """A set of 3D Gaussians (see the module docstring for the fields)."""

    means: np.ndarray  # [N, 3] m
    quats: np.ndarray  # [N, 4] (w, x, y, z), unit
    log_scales: np.ndarray  # [N, 3] log m
    opacity_logits: np.ndarray  # [N]
    colors: np.ndarray  # [N, 3] RGB in [0, 1]

    def __post_init__(self) -> None:
        self.means = as_array("means", self.means, (None, 3))
        n = self.means.shape[0]
        self.quats = as_array("quats", self.quats, (n, 4)).copy()
        self.log_scales = as_array("log_scales", self.log_scales, (n, 3))
        self.opacity_logits = as_array("opacity_logits", self.opacity_logits, (n,))
        self.colors = as_array("colors", self.colors, (n, 3), finite=False)
        ok = (self.colors >= -_COLOR_TOL) & (self.colors <= 1.0 + _COLOR_TOL)  # False for NaN
        if not ok.all():
            bad = int(np.argmin(ok.all(axis=1)))
            raise ParameterError(
                f"colors: must be RGB in [0, 1] (and not NaN); row {bad} is {self.colors[bad]}"
            )
        if n:
            norms = np.linalg.norm(self.quats, axis=1)
            if np.any(np.abs(norms - 1.0) > _QUAT_TOL):
                bad = int(np.argmax(np.abs(norms - 1.0)))
                raise ShapeError(
                    f"quats: must be unit quaternions (w, x, y, z); "
                    f"row {bad} has norm {norms[bad]:.6f}"
                )
            # renormalise only what is visibly off, so float32 files round-trip bit-exactly
            off = np.abs(norms - 1.0) > 1e-6
            if np.any(off):
                self.quats[off] /= norms[off, None]

    # ------------------------------------------------------------------ constructors
    @classmethod
    def empty(cls) -> GaussianMap:
        """A map with no Gaussians."""
        return cls(
            np.zeros((0, 3)), np.zeros((0, 4)), np.zeros((0, 3)), np.zeros(0), np.zeros((0, 3))
        )

    @classmethod
    def from_arrays(
        cls,
        means,
        scales,
        colors,
        opacities,
        quats=None,
    ) -> GaussianMap:
        """Build a map from natural parameters: ``scales`` [N,3] in m, ``opacities`` [N] in (0,1),
        ``colors`` [N, 3] RGB in [0, 1].

        ``quats`` defaults to the identity rotation.
        """
        means = as_array("means", means, (None, 3))
        n = means.shape[0]
        scales = as_array("scales", scales, (n, 3))
        if np.any(scales <= 0):
            raise ShapeError("scales: must be strictly positive")
        opacities = as_array("opacities", opacities, (n,))
        if np.any((opacities <= 0) | (opacities >= 1)):
            raise ShapeError("opacities: must lie in the open interval (0, 1)")
        if quats is None:
            quats = np.tile([1.0, 0.0, 0.0, 0.0], (n, 1))
        return cls(means, quats, np.log(scales), logit(opacities), colors)

    # ------------------------------------------------------------------ derived values
    def __len__(self) -> int:
        return self.means.shape[0]

    @property
    def scales(self) -> np.ndarray:
        """Per-axis standard deviations [N, 3] in m."""
        return np.exp(self.log_scales)

    @property
    def opacities(self) -> np.ndarray:
        """Opacities [N] in (0, 1)."""
        return sigmoid(self.opacity_logits)

    def rotations(self) -> np.ndarray:
        """Rotation matrices [N, 3, 3]."""
        return quat_to_rotmat(self.quats)

    def covariances(self) -> np.ndarray:
        """Covariances ``Σ = R diag(s²) Rᵀ`` [N, 3, 3] in m²."""
        R = self.rotations()
        s2 = self.scales**2
        return np.einsum("nij,nj,nkj->nik", R, s2, R)

    def max_sigma(self) -> np.ndarray:
        """``sqrt(λ_max(Σ))`` = the largest scale [N] in m (used by the AV@R barrier)."""
        return np.exp(self.log_scales.max(axis=1)) if len(self) else np.zeros(0)

    # ------------------------------------------------------------------ set operations
    def subset(self, index) -> GaussianMap:
        """The Gaussians selected by an integer index array or a boolean mask [N] (copies)."""
        idx = np.asarray(index)
        if idx.size == 0 and idx.dtype != bool:
            idx = idx.astype(np.int64)  # [] reads as float
        if idx.ndim != 1 or not (idx.dtype == bool or np.issubdtype(idx.dtype, np.integer)):
            raise ShapeError(
                f"subset: index must be a 1-D integer array or boolean mask, got "
                f"{idx.dtype} of shape {idx.shape}"
            )
        if idx.dtype == bool and idx.shape != (len(self),):
            raise ShapeError(
                f"subset: boolean mask must have shape ({len(self)},), got {idx.shape}"
            )
        # rows of a map that passed __post_init__ pass it again, so the copy is not
        # re-validated (a hot path: the perception row takes a sub-map every step)
        out = object.__new__(type(self))
        for f in fields(self):
            setattr(out, f.name, getattr(self, f.name)[idx])
        return out

    @staticmethod
    def concatenate(maps) -> GaussianMap:
        """One map holding the Gaussians of every map in ``maps``, in order."""
        maps = list(maps)
        if not maps:
            return GaussianMap.empty()
        return GaussianMap(
            *(np.concatenate([getattr(m, f.name) for m in maps]) for f in fields(GaussianMap))
        )

    def copy(self) -> GaussianMap:
        return GaussianMap(*(getattr(self, f.name).copy() for f in fields(self)))

    def allclose(self, other: GaussianMap, atol: float = 0.0) -> bool:
        """Whether two maps hold the same Gaussians (same order) up to ``atol``."""
        return len(self) == len(other) and all(
            np.allclose(getattr(self, f.name), getattr(other, f.name), rtol=0, atol=atol)
            for f in fields(self)
        )

    def __repr__(self) -> str:
        return f"GaussianMap(N={len(self)})"
