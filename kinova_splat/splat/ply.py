"""Read and write Gaussian maps as PLY files in the layout of the original 3DGS code.

Vertex properties, all ``float32``: ``x y z`` (mean), ``nx ny nz`` (zeros),
``f_dc_0..2`` (degree-0 spherical-harmonic colour, ``rgb = 0.5 + C0·f_dc`` with
``C0 = 0.28209479177387814``), ``f_rest_0..44`` (higher SH bands; written as zeros so
tools that expect degree 3 load the file, ignored on reading), ``opacity`` (logit),
``scale_0..2`` (log of the standard deviations), ``rot_0..3`` (quaternion w, x, y, z).
Maps written by other 3DGS tools load (their view-dependent bands are dropped).

Round trip: ``read_ply(write_ply(g))`` equals ``g`` at float32 precision (the colours to
~1e-7: they pass through the SH conversion), and a file written by :func:`write_ply`,
read and written again, gives the same bytes.  That does not hold for PLY files in
general: only the properties above are read, so writing back a file from another tool
drops its higher SH bands (its non-zero ``f_rest_*`` come back as zeros, or are left
out with ``sh_rest=False``), its normals and any other property; quaternions more than
1e-6 off unit length come back normalised, colours outside [0, 1] (common in trained
3DGS files, whose DC term is unconstrained) come back clipped to [0, 1], and the output
is binary little-endian float32 whatever the input's format.  Any malformed, truncated
or incomplete file raises :class:`~kinova_splat.errors.PlyFormatError`.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from plyfile import PlyData, PlyElement

from kinova_splat.errors import KinovaSplatError, PlyFormatError
from kinova_splat.splat.gaussian_map import GaussianMap

SH_C0 = 0.28209479177387814
N_SH_REST = 45  # bands 1..3 of RGB spherical harmonics in the original layout

_REQUIRED = (
    ["x", "y", "z"]
    + [f"f_dc_{i}" for i in range(3)]
    + ["opacity"]
    + [f"scale_{i}" for i in range(3)]
    + [f"rot_{i}" for i in range(4)]
)


def rgb_to_sh0(rgb: np.ndarray) -> np.ndarray:
    return (np.asarray(rgb, dtype=np.float64) - 0.5) / SH_C0


def sh0_to_rgb(f_dc: np.ndarray) -> np.ndarray:
    return 0.5 + SH_C0 * np.asarray(f_dc, dtype=np.float64)


def write_ply(gmap: GaussianMap, path: str | Path, sh_rest: bool = True) -> Path:
    """Write ``gmap`` to ``path`` (binary little-endian PLY). Returns the path."""
    path = Path(path)
    names = ["x", "y", "z", "nx", "ny", "nz"] + [f"f_dc_{i}" for i in range(3)]
    if sh_rest:
        names += [f"f_rest_{i}" for i in range(N_SH_REST)]
    names += ["opacity"] + [f"scale_{i}" for i in range(3)] + [f"rot_{i}" for i in range(4)]
    n = len(gmap)
    arr = np.zeros(n, dtype=[(k, "<f4") for k in names])
    for i, k in enumerate("xyz"):
        arr[k] = gmap.means[:, i]
    f_dc = rgb_to_sh0(gmap.colors)
    for i in range(3):
        arr[f"f_dc_{i}"] = f_dc[:, i]
        arr[f"scale_{i}"] = gmap.log_scales[:, i]
    arr["opacity"] = gmap.opacity_logits
    for i in range(4):
        arr[f"rot_{i}"] = gmap.quats[:, i]
    path.parent.mkdir(parents=True, exist_ok=True)
    PlyData([PlyElement.describe(arr, "vertex")], text=False).write(str(path))
    return path


def read_ply(path: str | Path) -> GaussianMap:
    """Read a 3DGS PLY file into a :class:`GaussianMap` (see the module docstring)."""
    path = Path(path)
    if not path.is_file():
        raise PlyFormatError(f"{path}: no such file")
    try:
        ply = PlyData.read(str(path))
        if "vertex" not in [e.name for e in ply.elements]:
            raise PlyFormatError(f"{path}: no 'vertex' element")
        v = ply["vertex"].data
        n = len(v)
        props = set(v.dtype.names or ())
        missing = [k for k in _REQUIRED if k not in props]
        if missing:
            raise PlyFormatError(f"{path}: not a 3DGS PLY, vertex properties missing: {missing}")
        col = {k: np.asarray(v[k], dtype=np.float64) for k in _REQUIRED}
    except PlyFormatError:
        raise
    except Exception as exc:  # plyfile raises several types for bad headers / short data
        raise PlyFormatError(f"{path}: malformed or truncated PLY: {exc}") from exc
    means = np.stack([col["x"], col["y"], col["z"]], axis=1)
    colors = sh0_to_rgb(np.stack([col[f"f_dc_{i}"] for i in range(3)], axis=1))
    log_scales = np.stack([col[f"scale_{i}"] for i in range(3)], axis=1)
    quats = np.stack([col[f"rot_{i}"] for i in range(4)], axis=1)
    for name, a in (
        ("means", means),
        ("colors", colors),
        ("scales", log_scales),
        ("rot", quats),
        ("opacity", col["opacity"]),
    ):
        if not np.all(np.isfinite(a)):
            raise PlyFormatError(f"{path}: non-finite values in {name}")
    norms = np.linalg.norm(quats, axis=1) if n else np.zeros(0)
    if np.any(norms < 1e-12):
        raise PlyFormatError(f"{path}: zero-length rotation quaternion")
    quats = np.where(
        (np.abs(norms - 1.0) > 1e-6)[:, None], quats / np.maximum(norms, 1e-12)[:, None], quats
    )
    colors = np.clip(colors, 0.0, 1.0)  # a GaussianMap holds RGB in [0, 1]
    try:
        return GaussianMap(means, quats, log_scales, col["opacity"], colors)
    except KinovaSplatError as exc:
        raise PlyFormatError(f"{path}: {exc}") from exc
