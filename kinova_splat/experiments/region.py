"""The look-at region of candidate and held-out views, from the scene (docs/scenes.md)."""

from __future__ import annotations

import numpy as np

from kinova_splat.sim.shelf_env import ShelfEnv

REGION_SITE = "view_region"
REGION_RADIUS = 0.4  # [m] geometry within this distance of the target forms the region


def candidate_region(env: ShelfEnv) -> tuple[np.ndarray, np.ndarray]:
    """(lower, upper) [3] of the look-at region of the candidate views, from the scene:
    the world bounding box of a box site named ``view_region`` when the scene has one
    (docs/scenes.md), else the bounding box of the scene geometry (non-plane geoms) whose
    bounding box comes within ``REGION_RADIUS`` of the target, clipped to the target's
    ``± REGION_RADIUS`` cube (the target ± 0.15 m when no geometry is near)."""
    import mujoco

    m, d = env.model, env.data
    mujoco.mj_kinematics(m, d)
    sid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, REGION_SITE)
    corners = np.array([[i, j, k] for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)], float)
    if sid >= 0:
        from kinova_splat.errors import SceneFormatError

        if m.site_type[sid] != mujoco.mjtGeom.mjGEOM_BOX:
            raise SceneFormatError(f"site {REGION_SITE!r} must have type='box'")
        pts = d.site_xpos[sid] + (corners * m.site_size[sid]) @ d.site_xmat[sid].reshape(3, 3).T
        return pts.min(axis=0), pts.max(axis=0)
    t = np.asarray(env.target, float)
    lo_all, hi_all = np.full(3, np.inf), np.full(3, -np.inf)
    for g in env.scene_geoms:
        if m.geom_type[g] == mujoco.mjtGeom.mjGEOM_PLANE:
            continue
        c_loc, h_loc = m.geom_aabb[g, :3], m.geom_aabb[g, 3:]
        R = d.geom_xmat[g].reshape(3, 3)
        pts = d.geom_xpos[g] + (c_loc + corners * h_loc) @ R.T
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        if np.linalg.norm(np.clip(t, lo, hi) - t) <= REGION_RADIUS:
            lo_all, hi_all = np.minimum(lo_all, lo), np.maximum(hi_all, hi)
    if not np.all(np.isfinite(lo_all)):
        return t - 0.15, t + 0.15
    return np.maximum(lo_all, t - REGION_RADIUS), np.minimum(hi_all, t + REGION_RADIUS)


__all__ = ["REGION_RADIUS", "REGION_SITE", "candidate_region"]
