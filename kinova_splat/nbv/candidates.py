"""Candidate views for next-best-view selection: reachable camera poses.

:func:`sample_view_poses` draws camera poses around a target region: a look-at point
uniform in the region's box, a viewing direction within ``max_angle`` of the region's
approach axis, a distance in ``[d_min, d_max]``; the camera's image "up" is kept as
close to the world +z as possible.  :func:`solve_camera_ik` turns a camera pose into a
joint configuration by damped least squares on the camera frame (Pinocchio), clipped
to the position limits, from several seeds.  :class:`ViewCandidate` holds both; the
NBV module keeps only candidates that also pass the safety checks of the current map
(see :func:`kinova_splat.nbv.generate_candidates`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from kinova_splat._validate import as_array
from kinova_splat.camera import Camera
from kinova_splat.robot.model import RobotModel


@dataclass
class ViewCandidate:
    """A reachable view: the joint configuration and the camera it gives."""

    q: np.ndarray  # [nq]
    camera: Camera
    look_at: np.ndarray  # [3] the point the view was aimed at
    info: dict = field(default_factory=dict)  # checks and scores attached on the way


def look_at_pose(eye: np.ndarray, target: np.ndarray, up=(0.0, 0.0, 1.0)) -> np.ndarray:
    """World-from-camera [4, 4] (OpenCV axes) at ``eye`` looking at ``target``."""
    z = np.asarray(target, float) - np.asarray(eye, float)
    z /= np.linalg.norm(z)
    x = np.cross(z, np.asarray(up, float))
    if np.linalg.norm(x) < 1e-6:
        x = np.cross(z, [1.0, 0.0, 0.0])
    x /= np.linalg.norm(x)
    T = np.eye(4)
    T[:3, :3] = np.stack([x, np.cross(z, x), z], axis=1)
    T[:3, 3] = eye
    return T


def sample_view_poses(
    rng: np.random.Generator,
    n: int,
    region_lower,
    region_upper,
    approach=(1.0, 0.0, 0.0),
    max_angle: float = np.deg2rad(50.0),
    d_min: float = 0.25,
    d_max: float = 0.45,
) -> list[tuple[np.ndarray, np.ndarray]]:
    """``n`` (T_world_cam [4,4], look_at [3]) pairs aimed into the region box."""
    lo, hi = (
        as_array("region_lower", region_lower, (3,)),
        as_array("region_upper", region_upper, (3,)),
    )
    a = np.asarray(approach, float)
    a /= np.linalg.norm(a)
    out = []
    for _ in range(n):
        target = rng.uniform(lo, hi)
        # direction uniform in the cone around `a` (by solid angle)
        cos_t = rng.uniform(np.cos(max_angle), 1.0)
        phi = rng.uniform(0, 2 * np.pi)
        b1 = np.cross(a, [0.0, 0.0, 1.0])
        b1 = b1 / np.linalg.norm(b1) if np.linalg.norm(b1) > 1e-6 else np.array([0.0, 1.0, 0.0])
        b2 = np.cross(a, b1)
        sin_t = np.sqrt(1 - cos_t**2)
        d = cos_t * a + sin_t * (np.cos(phi) * b1 + np.sin(phi) * b2)
        eye = target - rng.uniform(d_min, d_max) * d
        out.append((look_at_pose(eye, target), target))
    return out


def solve_camera_ik(
    robot: RobotModel,
    T_target: np.ndarray,
    seeds: list[np.ndarray],
    iters: int = 150,
    damping: float = 1e-3,
    tol_pos: float = 2e-3,
    tol_rot: float = 2e-2,
) -> np.ndarray | None:
    """A configuration [nq] whose camera frame reaches ``T_target`` (None if not found).

    Orientation error about the optical axis is weighted down (x0.1): a view is mostly
    its position and direction.
    """
    M_target = pin.SE3(T_target[:3, :3], T_target[:3, 3])
    W = np.array([1.0, 1.0, 1.0, 1.0, 1.0, 0.1])  # local twist; last = roll about optical axis
    lim = robot.limited
    for seed in seeds:
        q = robot.check_q(seed).copy()
        for _ in range(iters):
            robot.update(q)
            M = robot.data.oMf[robot.model.getFrameId(robot.camera_frame)]
            err = pin.log6(M.actInv(M_target)).vector  # local twist taking current to target
            if np.linalg.norm(err[:3]) < tol_pos and np.linalg.norm(err[3:5]) < tol_rot:
                return q
            J = pin.Jlog6(M.actInv(M_target)) @ robot.camera_jacobian(reference="local")
            Jw, ew = W[:, None] * J, W * err
            dq = Jw.T @ np.linalg.solve(Jw @ Jw.T + damping * np.eye(6), ew)
            q = q + np.clip(dq, -0.3, 0.3)
            q[lim] = np.clip(q[lim], robot.q_lower[lim], robot.q_upper[lim])
            q[~lim] = (q[~lim] + np.pi) % (2 * np.pi) - np.pi
    return None
