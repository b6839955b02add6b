"""Small validation helpers used at public boundaries."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from kinova_splat.errors import ParameterError, ShapeError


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


def check_scalar(
    name: str,
    value,
    lo: float = -math.inf,
    hi: float = math.inf,
    lo_open: bool = False,
    hi_open: bool = False,
    integer: bool = False,
) -> float | int:
    """``value`` as a float (or int with ``integer``) inside ``[lo, hi]`` (``(`` / ``)`` where
    open); :class:`ParameterError` naming the parameter otherwise (NaN is always rejected).

    >>> check_scalar("near", 0.01, lo=0.0, lo_open=True)
    0.01
    """
    if integer:
        if isinstance(value, bool) or not float(value).is_integer():
            raise ParameterError(f"{name}: expected an integer, got {value!r}")
        v: float | int = int(value)
    else:
        try:
            v = float(value)
        except (TypeError, ValueError) as exc:
            raise ParameterError(f"{name}: expected a number, got {value!r}") from exc
    below = v <= lo if lo_open else v < lo
    above = v >= hi if hi_open else v > hi
    if math.isnan(v) or below or above:
        rng = f"{'(' if lo_open else '['}{lo}, {hi}{')' if hi_open else ']'}"
        raise ParameterError(f"{name}: {value!r} is outside {rng}")
    return v
