"""Observed space and the map frontier, from posed depth images.

The adaptive perception slack (paper §III-C) needs ``d_k``, the distance from the
predicted path to the *frontier*: the boundary between space the camera has seen to
be free and space it has never observed.  :class:`OccupancyGrid` keeps that knowledge
as a voxel grid over a workspace box, updated from every integrated RGB-D frame:

* each valid depth pixel (optionally every ``stride``-th) casts a ray from the camera
  centre; voxels the ray crosses before the measured surface get ``log_odds += l_free``
  (``l_free < 0``), the voxel holding the surface point gets ``log_odds += l_occ``;
* a voxel is **unknown** while no ray touched it, **occupied** when its log-odds is
  positive and **free** when negative; log-odds are clamped to ``±clamp``;
* **frontier** voxels are free voxels with at least one unknown face neighbour (voxels
  outside the box count as unknown);
* :meth:`distance_to_frontier` is the Euclidean distance from query points to the
  nearest frontier voxel centre (a k-d tree over the frontier, rebuilt lazily after
  each update); with no frontier it is ``inf``.

Pixels without a depth return (0) mark nothing.

>>> import numpy as np
>>> grid = OccupancyGrid(lower=(-0.5, -0.5, 0.0), upper=(0.5, 0.5, 1.0), voxel=0.05)
>>> grid.state_counts()["unknown"] == grid.shape[0] * grid.shape[1] * grid.shape[2]
True
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from kinova_splat._validate import as_array
from kinova_splat.camera import RGBDFrame
from kinova_splat.errors import KinovaSplatError

UNKNOWN, FREE, OCCUPIED = 0, 1, 2


class OccupancyGrid:
    """Log-odds voxel grid of observed free and occupied space (see the module docstring)."""

    def __init__(
        self,
        lower=(-0.3, -0.8, 0.0),
        upper=(1.2, 0.8, 1.3),
        voxel: float = 0.03,
        l_free: float = -0.4,
        l_occ: float = 0.85,
        clamp: float = 5.0,
        stride: int = 2,
    ):
        self.lower = as_array("lower", lower, (3,))
        self.upper = as_array("upper", upper, (3,))
        if np.any(self.upper <= self.lower) or voxel <= 0:
            raise KinovaSplatError("OccupancyGrid: need upper > lower and voxel > 0")
        self.voxel = float(voxel)
        self.shape = tuple(int(np.ceil(v)) for v in (self.upper - self.lower) / self.voxel)
        self.log_odds = np.zeros(self.shape, dtype=np.float32)
        self.touched = np.zeros(self.shape, dtype=bool)
        self.l_free, self.l_occ, self.clamp, self.stride = (
            float(l_free),
            float(l_occ),
            float(clamp),
            int(stride),
        )
        self._tree: cKDTree | None = None
        self._frontier: np.ndarray | None = None

    # ------------------------------------------------------------------ indexing
    def index_of(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Voxel indices [N, 3] of points [N, 3] and a mask of those inside the box."""
        idx = np.floor((np.asarray(points) - self.lower) / self.voxel).astype(np.int64)
        inside = np.all((idx >= 0) & (idx < np.array(self.shape)), axis=1)
        return idx, inside

    def centers(self, idx: np.ndarray) -> np.ndarray:
        return self.lower + (np.asarray(idx) + 0.5) * self.voxel

    def state(self) -> np.ndarray:
        """int8 grid of UNKNOWN (0), FREE (1), OCCUPIED (2)."""
        s = np.zeros(self.shape, dtype=np.int8)
        s[self.touched & (self.log_odds < 0)] = FREE
        s[self.touched & (self.log_odds > 0)] = OCCUPIED
        return s

    def state_counts(self) -> dict[str, int]:
        s = self.state()
        return {
            "unknown": int((s == UNKNOWN).sum()),
            "free": int((s == FREE).sum()),
            "occupied": int((s == OCCUPIED).sum()),
        }

    def state_at(self, points: np.ndarray) -> np.ndarray:
        """State of the voxels holding ``points`` [N, 3] (UNKNOWN outside the box)."""
        idx, inside = self.index_of(as_array("points", points, (None, 3)))
        out = np.zeros(len(idx), dtype=np.int8)
        s = self.state()
        out[inside] = s[tuple(idx[inside].T)]
        return out

    # ------------------------------------------------------------------ updates
    def integrate(self, frame: RGBDFrame) -> None:
        """Ray-cast one posed depth image into the grid."""
        cam = frame.camera
        depth = np.asarray(frame.depth, dtype=np.float64)
        sub = np.zeros_like(depth)
        sub[:: self.stride, :: self.stride] = depth[:: self.stride, :: self.stride]
        ends = cam.backproject(sub)
        if len(ends) == 0:
            return
        origin = cam.position
        vec = ends - origin
        length = np.linalg.norm(vec, axis=1)
        step = 0.5 * self.voxel
        n_steps = np.maximum((length - self.voxel) / step, 0).astype(np.int64)
        # free samples along each ray, up to one voxel short of the surface
        ray_id = np.repeat(np.arange(len(ends)), n_steps)
        start = np.cumsum(n_steps) - n_steps
        k = np.arange(len(ray_id)) - np.repeat(start, n_steps)
        t = ((k + 0.5) * step) / length[ray_id]
        fidx, f_in = self.index_of(origin + vec[ray_id] * t[:, None])
        oidx, o_in = self.index_of(ends)
        flat = self.log_odds.reshape(-1)
        touched = self.touched.reshape(-1)
        occ = np.unique(np.ravel_multi_index(tuple(oidx[o_in].T), self.shape))
        # a voxel holding a surface point of this frame is not also cleared by it
        free = np.setdiff1d(np.ravel_multi_index(tuple(fidx[f_in].T), self.shape), occ)
        for lin, delta in ((free, self.l_free), (occ, self.l_occ)):
            flat[lin] = np.clip(flat[lin] + delta, -self.clamp, self.clamp)
            touched[lin] = True
        self._tree = None

    # ------------------------------------------------------------------ frontier
    def frontier(self) -> np.ndarray:
        """Centres [F, 3] of the frontier voxels (free with an unknown face neighbour)."""
        if self._tree is None:
            s = self.state()
            unknown = np.pad(s == UNKNOWN, 1, constant_values=True)
            near_unknown = np.zeros(self.shape, dtype=bool)
            core = (slice(1, -1),) * 3
            for axis in range(3):
                for shift in (-1, 1):
                    near_unknown |= np.roll(unknown, shift, axis=axis)[core]
            idx = np.argwhere((s == FREE) & near_unknown)
            self._frontier = self.centers(idx)
            self._tree = cKDTree(self._frontier) if len(idx) else None
            if self._tree is None:
                self._tree = False  # computed, empty
        return self._frontier

    def distance_to_frontier(self, points: np.ndarray) -> np.ndarray:
        """Distance [N] in m from each point [N, 3] to the nearest frontier voxel centre."""
        p = as_array("points", points, (None, 3))
        self.frontier()
        if self._tree is False:
            return np.full(len(p), np.inf)
        d, _ = self._tree.query(p)
        return d
