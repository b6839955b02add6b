"""Ground-truth Gaussian maps sampled from the surfaces of a MuJoCo scene.

``sample_scene_gaussians`` covers every selected geom (box, sphere, ellipsoid, cylinder,
capsule, plane) with flat Gaussians on a near-uniform surface grid of
``density`` Gaussians per m²: each Gaussian's normal axis has standard deviation
``thickness`` and its two tangent axes ``tangent_factor · spacing`` with
``spacing = 1/sqrt(density)``, so neighbours overlap into a closed surface.  Colours are
the geom's (or its material's) RGBA; a textured material contributes its texture's
mean colour.  Planes are infinite in MuJoCo: they are sampled over a square of
half-size given by the scene's ``plane_extent`` numeric (default 1.5 m), centred on
the plane's origin.

Such a map stands in for a perfect reconstruction: it is what the barriers and
benchmarks use before (or instead of) the online mapper.

>>> from kinova_splat.sim.shelf_env import ShelfEnv
>>> env = ShelfEnv()
>>> gmap = sample_scene_gaussians(env.model, env.scene_geoms, density=2000)
>>> len(gmap) > 10000
True
"""

from __future__ import annotations

import mujoco
import numpy as np

from kinova_splat.errors import ParameterError
from kinova_splat.splat.gaussian_map import GaussianMap, logit

_G = mujoco.mjtGeom


def _frame_from_normals(n: np.ndarray) -> np.ndarray:
    """Rotations [N, 3, 3] whose third column is the unit normal ``n`` [N, 3]."""
    n = n / np.linalg.norm(n, axis=1, keepdims=True)
    a = np.where(np.abs(n[:, [0]]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
    t1 = np.cross(n, a)
    t1 /= np.linalg.norm(t1, axis=1, keepdims=True)
    t2 = np.cross(n, t1)
    return np.stack([t1, t2, n], axis=2)


def _rotmat_to_quat(R: np.ndarray) -> np.ndarray:
    out = np.empty((len(R), 4))
    for i, Ri in enumerate(R):
        mujoco.mju_mat2Quat(out[i], np.ascontiguousarray(Ri).ravel())
    return out


def _grid(n_u: int, n_v: int) -> tuple[np.ndarray, np.ndarray]:
    u = (np.arange(n_u) + 0.5) / n_u
    v = (np.arange(n_v) + 0.5) / n_v
    U, V = np.meshgrid(u, v, indexing="ij")
    return U.ravel(), V.ravel()


def _box(size, s):
    pts, nrm = [], []
    for axis in range(3):
        a, b = [i for i in range(3) if i != axis]
        nu, nv = max(1, int(np.ceil(2 * size[a] / s))), max(1, int(np.ceil(2 * size[b] / s)))
        U, V = _grid(nu, nv)
        for sign in (-1.0, 1.0):
            p = np.zeros((len(U), 3))
            p[:, a] = (2 * U - 1) * size[a]
            p[:, b] = (2 * V - 1) * size[b]
            p[:, axis] = sign * size[axis]
            nn = np.zeros_like(p)
            nn[:, axis] = sign
            pts.append(p)
            nrm.append(nn)
    return np.concatenate(pts), np.concatenate(nrm)


def _fibonacci(n: int) -> np.ndarray:
    i = np.arange(n) + 0.5
    phi = np.arccos(1 - 2 * i / n)
    theta = np.pi * (1 + 5**0.5) * i
    return np.stack([np.cos(theta) * np.sin(phi), np.sin(theta) * np.sin(phi), np.cos(phi)], axis=1)


def _ellipsoid(radii, s):
    a, b, c = radii
    p_ = 1.6075  # Knud Thomsen's surface-area approximation
    area = 4 * np.pi * (((a * b) ** p_ + (a * c) ** p_ + (b * c) ** p_) / 3) ** (1 / p_)
    d = _fibonacci(max(8, int(np.ceil(area / s**2))))
    pts = d * np.array(radii)
    nrm = d / np.array(radii)
    return pts, nrm


def _cylinder(r, hl, s, caps: str):
    n_a = max(8, int(np.ceil(2 * np.pi * r / s)))
    n_h = max(1, int(np.ceil(2 * hl / s)))
    U, V = _grid(n_a, n_h)
    ang = 2 * np.pi * U
    pts = [np.stack([r * np.cos(ang), r * np.sin(ang), (2 * V - 1) * hl], axis=1)]
    nrm = [np.stack([np.cos(ang), np.sin(ang), np.zeros_like(ang)], axis=1)]
    if caps == "flat":
        n_r = max(1, int(np.ceil(r / s)))
        for sign in (-1.0, 1.0):
            for k in range(n_r):
                rr = (k + 0.5) / n_r * r
                m = max(1, int(np.ceil(2 * np.pi * rr / s)))
                a = 2 * np.pi * (np.arange(m) + 0.5) / m
                pts.append(
                    np.stack([rr * np.cos(a), rr * np.sin(a), np.full(m, sign * hl)], axis=1)
                )
                nrm.append(np.tile([0.0, 0.0, sign], (m, 1)))
    elif caps == "round":
        d = _fibonacci(max(8, int(np.ceil(4 * np.pi * r * r / s**2))))
        for sign in (-1.0, 1.0):
            half = d[d[:, 2] * sign > 0]
            pts.append(half * r + [0.0, 0.0, sign * hl])
            nrm.append(half)
    return np.concatenate(pts), np.concatenate(nrm)


def _geom_color(model: mujoco.MjModel, g: int) -> np.ndarray:
    rgba = model.geom_rgba[g].copy()
    mat = model.geom_matid[g]
    if mat >= 0:
        rgba = model.mat_rgba[mat].copy()
        tex = model.mat_texid[mat][mujoco.mjtTextureRole.mjTEXROLE_RGB]
        if tex >= 0:
            adr, w, h, nc = (
                model.tex_adr[tex],
                model.tex_width[tex],
                model.tex_height[tex],
                model.tex_nchannel[tex],
            )
            data = model.tex_data[adr : adr + w * h * nc].reshape(-1, nc)[:, :3] / 255.0
            rgba[:3] *= data.mean(axis=0)
    return np.clip(rgba[:3], 0.0, 1.0)


def sample_scene_gaussians(
    model: mujoco.MjModel,
    geom_ids=None,
    density: float = 4000.0,
    thickness: float = 0.002,
    tangent_factor: float = 0.6,
    opacity: float = 0.95,
    plane_extent: float | None = None,
    data: mujoco.MjData | None = None,
) -> GaussianMap:
    """Flat Gaussians on the surfaces of ``geom_ids`` (default: every geom of group 0).

    ``density`` is in Gaussians per m² of surface.  Poses come from ``data`` (default:
    the model's reference configuration).  Deterministic.
    """
    if density <= 0:
        raise ParameterError(f"density must be positive (Gaussians per m²), got {density}")
    if data is None:
        data = mujoco.MjData(model)
        mujoco.mj_kinematics(model, data)
    if geom_ids is None:
        geom_ids = np.flatnonzero(model.geom_group == 0)
    if plane_extent is None:
        nid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_NUMERIC, "plane_extent")
        plane_extent = float(model.numeric_data[model.numeric_adr[nid]]) if nid >= 0 else 1.5
    s = 1.0 / np.sqrt(density)
    means, rots, colors = [], [], []
    for g in np.asarray(geom_ids, dtype=int):
        t, size = model.geom_type[g], model.geom_size[g]
        if t == _G.mjGEOM_BOX:
            p, n = _box(size, s)
        elif t == _G.mjGEOM_SPHERE:
            p, n = _ellipsoid([size[0]] * 3, s)
        elif t == _G.mjGEOM_ELLIPSOID:
            p, n = _ellipsoid(size[:3], s)
        elif t == _G.mjGEOM_CYLINDER:
            p, n = _cylinder(size[0], size[1], s, "flat")
        elif t == _G.mjGEOM_CAPSULE:
            p, n = _cylinder(size[0], size[1], s, "round")
        elif t == _G.mjGEOM_PLANE:
            m = max(1, int(np.ceil(2 * plane_extent / s)))
            U, V = _grid(m, m)
            p = np.stack(
                [(2 * U - 1) * plane_extent, (2 * V - 1) * plane_extent, np.zeros_like(U)], axis=1
            )
            n = np.tile([0.0, 0.0, 1.0], (len(p), 1))
        else:
            continue  # meshes, height fields: not sampled
        R_g = data.geom_xmat[g].reshape(3, 3)
        means.append(p @ R_g.T + data.geom_xpos[g])
        rots.append(R_g @ _frame_from_normals(n))
        colors.append(np.tile(_geom_color(model, g), (len(p), 1)))
    if not means:
        return GaussianMap.empty()
    M = np.concatenate(means)
    R = np.concatenate(rots)
    N = len(M)
    log_scales = np.log(np.tile([tangent_factor * s, tangent_factor * s, thickness], (N, 1)))
    return GaussianMap(
        M,
        _rotmat_to_quat(R),
        log_scales,
        np.full(N, logit(opacity)),
        np.concatenate(colors),
    )
