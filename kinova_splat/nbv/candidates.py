"""Candidate views for next-best-view selection: reachable camera poses.

:func:`sample_view_poses` draws camera poses around a target region: a look-at point
uniform in the region's box, a viewing direction within ``max_angle`` of the region's
approach axis, a distance in ``[d_min, d_max]``; the camera's image "up" is kept as
close to the world +z as possible.  :func:`solve_camera_ik` turns a camera pose into a
joint configuration by differential IK with mink (a frame task on the camera site under
the joint position limits, on the robot's MuJoCo model) from several seeds, checked with
Pinocchio's forward kinematics.  :class:`ViewCandidate` holds both; the
NBV module keeps only candidates that also pass the safety checks of the current map
(see :func:`kinova_splat.nbv.generate_candidates`).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field

import mink
import mujoco
import numpy as np
import pinocchio as pin

from kinova_splat._validate import as_array
from kinova_splat.camera import Camera
from kinova_splat.cbf.nominal import _default_solver
from kinova_splat.errors import BackendUnavailableError, KinovaSplatError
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


@functools.cache
def _mink_setup(
    mjcf_path: str, joint_names: tuple[str, ...], site: str
) -> tuple[mink.Configuration, mink.ConfigurationLimit]:
    """mink state for one robot MJCF, built once per file: a :class:`mink.Configuration` of
    the compiled model (base at the model's origin) and its position limits.

    Keyed by the file only: nothing here depends on a robot's base pose (targets are moved
    into the model's frame by the caller), so robots that share the MJCF but are mounted
    differently share it safely.  The configuration's data is overwritten by every solve.
    """
    model = mujoco.MjModel.from_xml_path(mjcf_path)
    names = tuple(model.joint(i).name for i in range(model.njnt))
    if names != joint_names or model.nq != len(joint_names):
        raise KinovaSplatError(
            f"{mjcf_path}: MuJoCo joints {names} differ from the robot's {joint_names}"
        )
    if mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, site) < 0:
        raise KinovaSplatError(f"{mjcf_path}: camera frame {site!r} is not an MJCF site")
    return mink.Configuration(model), mink.ConfigurationLimit(model)


def _view_error(T: np.ndarray, T_target: np.ndarray) -> tuple[float, float]:
    """Position error [m] and angle between the optical (z) axes [rad] of two poses."""
    cos = float(np.clip(T[:3, 2] @ T_target[:3, 2], -1.0, 1.0))
    return float(np.linalg.norm(T[:3, 3] - T_target[:3, 3])), float(np.arccos(cos))


def solve_camera_ik(
    robot: RobotModel,
    T_target: np.ndarray,
    seeds: list[np.ndarray],
    iters: int = 150,
    damping: float = 1e-3,
    tol_pos: float = 2e-3,
    tol_rot: float = 2e-2,
    roll_cost: float = 0.1,
    solver: str | None = None,
    stall_iters: int = 25,
) -> np.ndarray | None:
    """A configuration [nq] whose camera frame reaches ``T_target`` (None if not found).

    Differential IK with mink on the MuJoCo model of the robot's own MJCF (compiled once
    per file and cached; ``T_target``, a world pose, is moved into that model's frame by
    ``robot.T_world_base``).  From each seed in turn (limited joints clipped into their
    limits), up to ``iters`` iterations of: one :func:`mink.solve_ik` QP (``solver``, by
    default :func:`~kinova_splat.cbf.nominal._default_solver`) with a
    :class:`mink.FrameTask` on the camera site (gain 1: a full Gauss-Newton step; the
    Levenberg-Marquardt ``damping`` is added to the QP's Hessian diagonal) under a
    :class:`mink.ConfigurationLimit` (joint position limits), integrated with
    :meth:`mink.Configuration.integrate_inplace` (dt = 1, so the QP's velocity is the step).

    Weighting: the task residual is mink's body twist ``log(T_cam⁻¹ T_target)`` (translation;
    rotation), both parts in the camera's own axes; costs are 1 on the translation and
    (1, 1, ``roll_cost``) on the rotation about the camera x, y and z axes, applied to the
    residual and its Jacobian rows alike.  z is the optical axis (OpenCV camera frame; the
    MuJoCo camera looks down the site's +z), so the last weight is roll about the viewing
    direction.  With more joints than task components (the Gen3 has 7) the full pose is
    usually reachable and the weight mostly shapes the steps; it decides what is given up
    first when the six cannot all be met (active position limits, singular configurations).
    Roll is not part of the acceptance test at all: a seed succeeds when the camera origin
    is within ``tol_pos`` [m] of the target's and the optical axes are within ``tol_rot``
    [rad] of each other.  A seed whose error (position + 0.1 m/rad × axis angle) fell by
    less than 1 % over the last ``stall_iters`` iterations is given up (stuck at a limit
    or singularity: most of the iterations of unreachable targets were spent there).

    The result is accepted on Pinocchio's forward kinematics of ``robot`` (computed in a
    scratch ``pin.Data``: the robot's own kinematic state is left as it was), with limited
    joints inside their limits and continuous joints wrapped to [-π, π].  The cached mink
    configuration is shared by all calls for one MJCF (not thread-safe).  Raises
    :class:`~kinova_splat.errors.BackendUnavailableError` for a robot without an MJCF (a
    URDF description has no MuJoCo model for mink).
    """
    if robot.mjcf_path is None:
        raise BackendUnavailableError(
            f"solve_camera_ik uses mink, which needs a MuJoCo model; robot {robot.name!r} is "
            f"described by a URDF ({robot.urdf_path}) and has no MJCF"
        )
    T_target = as_array("T_target", T_target, (4, 4))
    config, limit = _mink_setup(str(robot.mjcf_path), tuple(robot.joint_names), robot.camera_frame)
    T_model = np.linalg.solve(robot.T_world_base, T_target)  # target in the MJCF's frame
    task = mink.FrameTask(
        robot.camera_frame,
        "site",
        position_cost=1.0,
        orientation_cost=[1.0, 1.0, roll_cost],
        gain=1.0,
    )
    task.set_target(mink.SE3.from_matrix(T_model))
    solver = solver or _default_solver()
    site = config.model.site(robot.camera_frame).id
    lim = robot.limited
    T_cam = np.eye(4)

    def errors() -> tuple[float, float]:
        T_cam[:3, :3] = config.data.site_xmat[site].reshape(3, 3)
        T_cam[:3, 3] = config.data.site_xpos[site]
        return _view_error(T_cam, T_model)

    def reached() -> bool:
        e_pos, e_dir = errors()
        return e_pos < tol_pos and e_dir < tol_rot

    for seed in seeds:
        q = robot.check_q(seed).copy()
        q[lim] = np.clip(q[lim], robot.q_lower[lim], robot.q_upper[lim])
        config.update(q)
        history: list[float] = []
        for k in range(iters):
            e_pos, e_dir = errors()
            if e_pos < tol_pos and e_dir < tol_rot:
                break
            # a seed stuck at a limit or a singularity: give up on it when the error
            # (position + 0.1 m per rad of axis error) fell by < 1 % over 25 iterations
            history.append(e_pos + 0.1 * e_dir)
            if k >= stall_iters and history[-1] > 0.99 * history[-1 - stall_iters]:
                break
            try:
                v = mink.solve_ik(config, [task], 1.0, solver, damping=damping, limits=[limit])
            except mink.NoSolutionFound:
                break
            config.integrate_inplace(v, 1.0)
        if not reached():
            continue  # iteration cap or QP failure: next seed
        q = config.q
        q[~lim] = (q[~lim] + np.pi) % (2 * np.pi) - np.pi
        # ConfigurationLimit (gain < 1) keeps q inside; the clip only absorbs QP round-off.
        q[lim] = np.clip(q[lim], robot.q_lower[lim], robot.q_upper[lim])
        data = robot.model.createData()
        pin.forwardKinematics(robot.model, data, q)
        M = pin.updateFramePlacement(robot.model, data, robot.model.getFrameId(robot.camera_frame))
        e_pos, e_dir = _view_error(M.homogeneous, T_target)
        if e_pos < tol_pos and e_dir < tol_rot:
            return q
    return None
