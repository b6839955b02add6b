"""A minimal reader for binary and ASCII STL files (vertices only).

Used by the tests and ``tools/fit_collision.py`` to compare the project's collision
primitives with a vendor's link meshes; the project itself ships no meshes.
"""

from __future__ import annotations

import struct
from pathlib import Path

import numpy as np

from kinova_splat.errors import KinovaSplatError


def read_stl_vertices(path: str | Path) -> np.ndarray:
    """Unique vertices [V, 3] of an STL file (binary or ASCII), in the file's units."""
    data = Path(path).read_bytes()
    if len(data) >= 84:
        (n,) = struct.unpack_from("<I", data, 80)
        if 84 + 50 * n == len(data):
            rec = np.frombuffer(data, dtype=np.uint8, offset=84, count=50 * n).reshape(n, 50)
            tri = rec[:, 12:48].copy().view("<f4").reshape(n, 3, 3)
            return np.unique(tri.reshape(-1, 3).astype(np.float64), axis=0)
    text = data.decode("ascii", errors="replace")
    if text.lstrip().startswith("solid"):
        verts = [
            [float(t) for t in line.split()[1:4]]
            for line in text.splitlines()
            if line.strip().startswith("vertex")
        ]
        if verts:
            return np.unique(np.asarray(verts), axis=0)
    raise KinovaSplatError(f"{path}: not a readable STL file")
