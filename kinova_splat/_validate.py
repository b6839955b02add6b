"""Small validation helpers used at public boundaries."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from kinova_splat.errors import ShapeError


def as_array(name: str, x, shape: Sequence[int | None], dtype=np.float64, finite: bool = True):
    """Return ``x`` as an ndarray of ``dtype`` with the given ``shape``.

    ``None`` in ``shape`` accepts any size on that axis.  Raises :class:`ShapeError`
    naming the argument on a wrong shape or (when ``finite``) on NaN/inf entries.

    >>> as_array("q", [0.0, 1.0], (2,)).shape
    (2,)
    """
    try:
        arr = np.asarray(x, dtype=dtype)
    except (TypeError, ValueError) as exc:
        raise ShapeError(f"{name}: cannot convert to an array of {np.dtype(dtype)}: {exc}") from exc
    if arr.ndim != len(shape) or any(s is not None and a != s for a, s in zip(arr.shape, shape)):
        want = "(" + ", ".join("N" if s is None else str(s) for s in shape) + ")"
        raise ShapeError(f"{name}: expected shape {want}, got {arr.shape}")
    if finite and arr.dtype.kind == "f" and not np.all(np.isfinite(arr)):
        raise ShapeError(f"{name}: contains NaN or inf")
    return arr
