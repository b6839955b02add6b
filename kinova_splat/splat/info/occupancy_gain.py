"""Expected information about the occupancy the next motion needs (issue 27, item 1).

The Gaussian EIG of the perception row scores Gaussians that already exist; unknown space
holds none, so it scores zero there, while the unknown-space safety row treats exactly
that space as an obstacle.  This module scores a camera pose by what it would tell about
the occupancy of the voxels the robot is about to need:

    I_occ(T) = Σ_{v ∈ M} H(p_v) · V_T(v) · O_T(v)                                  [nats]

* ``M`` (:func:`swept_voxels`): the voxels of the occupancy grid within ``margin`` of the
  robot's spheres along the predicted path (the trajectory mask of the perception row,
  in the grid);
* ``H(p_v)`` the binary entropy of the voxel's occupancy probability ``p_v = σ(l_v)``
  (``ln 2`` for a voxel no ray has touched, ≈ 0.04 nats for one at the clamp ``|l| = 5``):
  what observing it can still tell;
* ``V_T(v)`` a smooth visibility model of the depth camera: the product of six logistic
  factors, two per image axis on the viewing angles ``atan2(x, z)``, ``atan2(y, z)``
  (walls of width ``edge`` [rad] at the image's half-angles) and two on the range
  (``near`` … ``far``, walls of width ``range_edge``).  It is the camera's frustum with
  soft walls, smooth in the pose; with ``edge`` the angle the camera can turn within the
  perception horizon, a voxel just outside the view still pulls the view toward it;
* ``O_T(v)`` occlusion: 0 when the segment from the camera to the voxel centre passes
  through a voxel the grid holds occupied, else 1 (a march at half-voxel steps).  As a
  function of the pose it is piecewise constant (its derivative is zero almost
  everywhere), so it is evaluated at the current pose and held, and the gradient below
  is the exact gradient of ``I_occ`` wherever no voxel changes occlusion.  Unknown voxels
  do not occlude (as in volumetric next-best-view gains such as nbvplanner's).

The gradient is over the camera twist ``ξ = (v, ω)`` (right perturbation, camera frame,
linear then angular: Pinocchio's LOCAL Jacobian convention), from ``p = Rᵀ(x − t)``:
``∂p/∂v = −I``, ``∂p/∂ω = [p]×``.

Units: nats of occupancy.  The perception row adds ``occupancy_weight · I_occ`` to its
Gaussian EIG (``docs/perception.md``): with the default weight 1, resolving one unknown
voxel (ln 2 nats) counts 0.69 of the EIG's unit, "one typical observation's worth" of a
Gaussian (the relative damping of the row).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit
from scipy.special import expit

from kinova_splat._validate import as_array, check_scalar
from kinova_splat.errors import KinovaSplatError, ShapeError

_NONE = np.zeros(0, bool)


@dataclass(frozen=True)
class VoxelMask:
    """Voxels of a grid an information term is computed over."""

    flat: np.ndarray  # [M] int64 linear indices into the grid
    centers: np.ndarray  # [M, 3] world centres
    entropy: np.ndarray  # [M] binary entropy of each voxel's occupancy [nats]

    def __len__(self) -> int:
        return int(self.flat.size)

    @property
    def total(self) -> float:
        """The mask's entropy [nats]: the most any view could tell about it."""
        return float(self.entropy.sum())


def occupancy_entropy(log_odds: np.ndarray, touched: np.ndarray) -> np.ndarray:
    """Binary entropy [nats] of ``p = σ(l)`` per voxel (``ln 2`` where not touched)."""
    lo = np.where(touched, np.asarray(log_odds, float), 0.0)
    p = 1.0 / (1.0 + np.exp(-lo))
    with np.errstate(divide="ignore", invalid="ignore"):
        h = -(p * np.log(p) + (1.0 - p) * np.log1p(-p))
    return np.nan_to_num(h, nan=0.0)


def swept_voxels(grid, centers, radii, margin: float, settled: bool = False) -> VoxelMask:
    """The voxels whose centres lie within ``radii + margin`` of any of the ball
    ``centers`` [B, 3] (e.g. the robot's spheres along its predicted path), inside the
    grid's box.  Empty when nothing lies in the box.  ``settled=False`` leaves out the
    voxels whose log-odds sit at the grid's clamp (marked known free, or saturated by
    evidence: at most the clamp's entropy, 0.04 nats with the defaults, is left to learn
    about each)."""
    P = as_array("centers", centers, (None, 3))
    r = as_array("radii", radii, (P.shape[0],)) + check_scalar("margin", margin, lo=0.0)
    if len(P) == 0:
        return VoxelMask(np.zeros(0, np.int64), np.zeros((0, 3)), np.zeros(0))
    v = grid.voxel
    shape = np.array(grid.shape)
    lo_i = np.maximum(np.floor((P - r[:, None] - grid.lower) / v).astype(np.int64), 0)
    hi_i = np.minimum(np.floor((P + r[:, None] - grid.lower) / v).astype(np.int64), shape - 1)
    flat = _balls_to_voxels(P, r, lo_i, hi_i, np.asarray(grid.lower, float), v, shape)
    flat = np.unique(flat)
    if not settled:
        lo_f = grid.log_odds.reshape(-1)[flat]
        keep = ~(grid.touched.reshape(-1)[flat] & (np.abs(lo_f) >= grid.clamp))
        flat = flat[keep]
    idx = np.stack(np.unravel_index(flat, grid.shape), axis=1)
    centers_v = grid.lower + (idx + 0.5) * v
    ent = occupancy_entropy(grid.log_odds.reshape(-1)[flat], grid.touched.reshape(-1)[flat])
    return VoxelMask(flat.astype(np.int64), centers_v, ent)


@njit(cache=True)
def _balls_to_voxels(P, r, lo_i, hi_i, lower, v, shape):  # pragma: no cover - numba
    n = 0
    for b in range(P.shape[0]):
        cnt = 1
        for a in range(3):
            cnt *= max(hi_i[b, a] - lo_i[b, a] + 1, 0)
        n += cnt
    out = np.empty(n, np.int64)
    k = 0
    for b in range(P.shape[0]):
        r2 = r[b] * r[b]
        for i in range(lo_i[b, 0], hi_i[b, 0] + 1):
            dx = lower[0] + (i + 0.5) * v - P[b, 0]
            for j in range(lo_i[b, 1], hi_i[b, 1] + 1):
                dy = lower[1] + (j + 0.5) * v - P[b, 1]
                for m in range(lo_i[b, 2], hi_i[b, 2] + 1):
                    dz = lower[2] + (m + 0.5) * v - P[b, 2]
                    if dx * dx + dy * dy + dz * dz <= r2:
                        out[k] = (i * shape[1] + j) * shape[2] + m
                        k += 1
    return out[:k]


@dataclass(frozen=True)
class Visibility:
    """The smooth visibility model (module docstring) of a pinhole depth camera.

    On the viewing angles ``θx = atan2(x, z)``, ``θy = atan2(y, z)`` of a camera-frame point
    (defined all around the camera, behind it too) and its range ``r = ‖p‖``: logistic walls
    of width ``edge`` [rad] at the image's half-angles, and of width ``range_edge`` [m] at
    ``near`` and ``far``.  ``edge`` is a model of what the camera can turn to see soon: the
    perception row sets it to the turn its robot can make within the row's horizon."""

    K: np.ndarray  # [3, 3]
    width: int
    height: int
    near: float = 0.1  # [m] nearest useful range
    far: float = 2.0  # [m] farthest range that still counts
    edge: float = 0.1  # [rad] soft frustum walls
    range_edge: float = 0.005  # [m] soft range limits

    def __post_init__(self) -> None:
        K = as_array("K", self.K, (3, 3))
        object.__setattr__(self, "K", K)
        check_scalar("near", self.near, lo=0.0, lo_open=True)
        check_scalar("far", self.far, lo=self.near, lo_open=True)
        check_scalar("edge", self.edge, lo=0.0, lo_open=True)
        check_scalar("range_edge", self.range_edge, lo=0.0, lo_open=True)
        # the near factor is ≤ σ(−15) at r = 0, where the viewing angles are undefined
        if self.near < 15.0 * self.range_edge:
            raise KinovaSplatError("Visibility: need near >= 15 * range_edge")

    def bounds(self) -> tuple[float, float, float, float]:
        """Viewing-angle limits [rad] (x low, x high, y low, y high) of the image."""
        fx, fy, cx, cy = self.K[0, 0], self.K[1, 1], self.K[0, 2], self.K[1, 2]
        return (
            float(np.arctan(-cx / fx)),
            float(np.arctan((self.width - cx) / fx)),
            float(np.arctan(-cy / fy)),
            float(np.arctan((self.height - cy) / fy)),
        )

    def of(self, p: np.ndarray, with_grad: bool = False):
        """Visibility [M] of camera-frame points ``p`` [M, 3] (and ∇_p [M, 3])."""
        lx, hx, ly, hy = self.bounds()
        x, y, z = p[:, 0], p[:, 1], p[:, 2]
        r = np.linalg.norm(p, axis=1)
        ok = r > 1e-9
        tx, ty = np.arctan2(x, z), np.arctan2(y, z)
        e, re = self.edge, self.range_edge
        u = np.stack(
            [
                (tx - lx) / e,
                (hx - tx) / e,
                (ty - ly) / e,
                (hy - ty) / e,
                (r - self.near) / re,
                (self.far - r) / re,
            ]
        )
        logs = -np.logaddexp(0.0, -u)  # log σ(u)
        vis = np.where(ok, np.exp(logs.sum(axis=0)), 0.0)
        if not with_grad:
            return vis, None
        s = expit(-u)  # σ(−u) = ∂ log σ(u) / ∂u
        g_tx = (s[0] - s[1]) / e
        g_ty = (s[2] - s[3]) / e
        g_r = (s[4] - s[5]) / re
        with np.errstate(divide="ignore", invalid="ignore"):
            qx = 1.0 / (x * x + z * z)  # ∂θx/∂p = (z, 0, −x) / (x² + z²)
            qy = 1.0 / (y * y + z * z)
            inv_r = 1.0 / r
        grad = (
            np.stack(
                [
                    g_tx * z * qx + g_r * x * inv_r,
                    g_ty * z * qy + g_r * y * inv_r,
                    -g_tx * x * qx - g_ty * y * qy + g_r * z * inv_r,
                ],
                axis=1,
            )
            * vis[:, None]
        )
        grad[~np.isfinite(grad).all(axis=1) | ~ok] = 0.0
        return vis, grad


@njit(cache=True)
def _occluded(o, centers, active, occ, lower, v, shape):  # pragma: no cover - numba
    """1 where the segment from ``o`` to a centre crosses an occupied voxel other than its
    own (half-voxel steps); only where ``active``."""
    out = np.zeros(centers.shape[0], np.bool_)
    step = 0.5 * v
    for k in range(centers.shape[0]):
        if not active[k]:
            continue
        d0 = centers[k, 0] - o[0]
        d1 = centers[k, 1] - o[1]
        d2 = centers[k, 2] - o[2]
        L = np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
        if L < 1e-12:
            continue
        t0 = int(np.floor((centers[k, 0] - lower[0]) / v))
        t1 = int(np.floor((centers[k, 1] - lower[1]) / v))
        t2 = int(np.floor((centers[k, 2] - lower[2]) / v))
        s = step
        while s < L:
            x = o[0] + d0 * (s / L)
            y = o[1] + d1 * (s / L)
            z = o[2] + d2 * (s / L)
            i = int(np.floor((x - lower[0]) / v))
            j = int(np.floor((y - lower[1]) / v))
            m = int(np.floor((z - lower[2]) / v))
            if 0 <= i < shape[0] and 0 <= j < shape[1] and 0 <= m < shape[2]:
                if not (i == t0 and j == t1 and m == t2) and occ[i, j, m]:
                    out[k] = True
                    break
            s += step
    return out


def occluded(grid, origin, centers, active=None) -> np.ndarray:
    """Bool [M]: the segment from ``origin`` [3] to each centre [M, 3] crosses a voxel the
    grid holds occupied (the target voxel itself excluded)."""
    C = as_array("centers", centers, (None, 3))
    a = np.ones(len(C), bool) if active is None else np.asarray(active, bool)
    if a.shape != (len(C),):
        raise ShapeError(f"active: expected shape ({len(C)},), got {a.shape}")
    occ = grid.touched & (grid.log_odds > 0)
    return _occluded(
        as_array("origin", origin, (3,)),
        np.ascontiguousarray(C),
        a,
        occ,
        np.asarray(grid.lower, float),
        float(grid.voxel),
        np.array(grid.shape, np.int64),
    )


@dataclass(frozen=True)
class OccupancyGain:
    """One evaluation: the value [nats], its twist gradient [6] and per-voxel parts."""

    value: float
    grad: np.ndarray | None  # [6] ∂I_occ/∂ξ (linear, angular; camera frame)
    visibility: np.ndarray  # [M] V_T · O_T
    n_visible: int  # voxels with V_T · O_T > 0.5
    occluded: np.ndarray  # [M] bool: 1 − O_T (what a caller holds to re-evaluate the pose)


def occupancy_gain(
    mask: VoxelMask,
    T_world_cam,
    vis: Visibility,
    grid=None,
    with_grad: bool = False,
    occlusion: np.ndarray | None = None,
) -> OccupancyGain:
    """``I_occ`` of the camera pose ``T_world_cam`` [4, 4] over ``mask`` (module docstring).

    ``occlusion`` [M] (bool) holds a previous evaluation's occlusion (the row holds it
    during a step); without it, it is marched in ``grid`` (None: no occlusion)."""
    T = as_array("T_world_cam", T_world_cam, (4, 4))
    M = len(mask)
    if M == 0:
        return OccupancyGain(0.0, np.zeros(6) if with_grad else None, np.zeros(0), 0, _NONE)
    R, t = T[:3, :3], T[:3, 3]
    p = (mask.centers - t) @ R
    V, gp = vis.of(p, with_grad)
    if occlusion is None:
        occlusion = np.zeros(M, bool) if grid is None else occluded(grid, t, mask.centers, V > 1e-9)
    elif np.shape(occlusion) != (M,):
        raise ShapeError(f"occlusion: expected shape ({M},), got {np.shape(occlusion)}")
    occlusion = np.asarray(occlusion, bool)
    w = mask.entropy * ~occlusion
    seen = V * (w > 0)
    value = float(w @ V)
    grad = None
    if with_grad:
        a = w[:, None] * gp  # ∂/∂p of each voxel's part
        grad = np.concatenate([-a.sum(axis=0), np.cross(a, p).sum(axis=0)])
    return OccupancyGain(value, grad, V * ~occlusion, int((seen > 0.5).sum()), occlusion)


__all__ = [
    "OccupancyGain",
    "Visibility",
    "VoxelMask",
    "occluded",
    "occupancy_entropy",
    "occupancy_gain",
    "swept_voxels",
]
