"""`ShelfEnv`: the MuJoCo scene with the arm attached, RGB-D rendering and contacts.

How commands reach the joints
-----------------------------
:meth:`ShelfEnv.step` takes joint velocities ``qdot`` [rad/s].  They are clipped to the
robot's velocity limits and integrated into a joint-position reference
``q_ref ← q_ref + qdot·dt`` (clipped to the position limits and to at most
``max_tracking_error`` rad from the measured ``q``, so a blocked arm does not wind
up).  MuJoCo position actuators (PD with torque limits, gravity compensated) track
``q_ref`` over ``control_dt / timestep`` physics steps.  Contacts stay on: the arm
cannot pass through the shelf, it is stopped by contact forces, and every contact
is reported by :meth:`ShelfEnv.contacts`.

Rendering
---------
:meth:`render_rgbd` renders any :class:`~kinova_splat.camera.Camera` (OpenCV
pose); :meth:`wrist_camera` is the simulated wrist camera at the robot's camera frame.
Wrist renders hide the robot's own geometry (geom group 1) so the map never contains
the arm.  Depth is z-depth in metres; pixels that see nothing (beyond 0.99·zfar) are 0.
MuJoCo renders square pixels with the principal point at the image centre, so a
camera with other intrinsics is rejected.
"""

from __future__ import annotations

import os
import warnings
from dataclasses import dataclass
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

import mujoco  # noqa: E402
import numpy as np  # noqa: E402

from kinova_splat._validate import as_array  # noqa: E402
from kinova_splat.camera import Camera, RGBDFrame, intrinsics_from_fovy  # noqa: E402
from kinova_splat.errors import SceneFormatError, ShapeError, UnknownNameError  # noqa: E402
from kinova_splat.robot.model import RobotModel  # noqa: E402

SCENES_DIR = Path(__file__).resolve().parents[2] / "scenes"
DEFAULT_SCENE = SCENES_DIR / "shelf.xml"
ROBOT_GROUP = 1
_VIEW_CAMERA = "kinova_splat_view"
_CV_FROM_MJ = np.diag([1.0, -1.0, -1.0])  # OpenCV camera axes from MuJoCo camera axes


@dataclass(frozen=True)
class Contact:
    """One simulator contact involving the robot."""

    kind: str  # "self" (robot–robot) or "scene" (robot–scene)
    geom1: str
    geom2: str
    body1: str
    body2: str
    distance: float  # m, negative = penetration
    position: tuple[float, float, float]


def _mat_to_quat(R: np.ndarray) -> np.ndarray:
    q = np.empty(4)
    mujoco.mju_mat2Quat(q, np.ascontiguousarray(R, dtype=np.float64).ravel())
    return q


def load_scene_model(
    scene: str | Path, robot: RobotModel | str = "kinova_gen3"
) -> tuple[mujoco.MjModel, np.ndarray]:
    """Compile ``scene`` with the robot attached at its ``robot_mount`` site.

    Returns the MuJoCo model and ``T_world_base`` [4, 4].  Raises
    :class:`SceneFormatError` when the scene fails to load or lacks a required site.
    """
    scene = Path(scene)
    try:
        spec = mujoco.MjSpec.from_file(str(scene))
    except Exception as exc:  # MuJoCo raises ValueError with the parser message
        raise SceneFormatError(f"cannot load scene {scene}: {exc}") from exc
    site_names = [s.name for s in spec.sites]
    for required in ("robot_mount", "target"):
        if required not in site_names:
            raise SceneFormatError(f"scene {scene} has no site {required!r} (sites: {site_names})")
    mount = spec.site("robot_mount")
    robot_path = (
        robot.mjcf_path if isinstance(robot, RobotModel) else RobotModel.load(robot).mjcf_path
    )
    rob = mujoco.MjSpec.from_file(str(robot_path))
    # An empty prefix keeps the robot's names (joint_1, camera_color_frame, ...) identical
    # in MuJoCo and Pinocchio; MuJoCo warns that such a model cannot be saved back to XML,
    # which the toolkit never does, so that one warning is silenced.
    previous = mujoco.get_mju_user_warning()
    mujoco.set_mju_user_warning(lambda msg: None)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)
            spec.attach(rob, prefix="", site=mount)
            spec.worldbody.add_camera(name=_VIEW_CAMERA)
            model = spec.compile()
    except Exception as exc:
        raise SceneFormatError(
            f"scene {scene} does not compile with the robot attached: {exc}"
        ) from exc
    finally:
        mujoco.set_mju_user_warning(previous)
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    sid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, "robot_mount")
    T = np.eye(4)
    T[:3, :3] = data.site_xmat[sid].reshape(3, 3)
    T[:3, 3] = data.site_xpos[sid]
    return model, T


class ShelfEnv:
    """A MuJoCo scene with an arm: reset, velocity steps, RGB-D renders, contacts.

    >>> env = ShelfEnv()
    >>> env.reset("home")
    >>> frame = env.render_rgbd()          # wrist camera, 160x120
    >>> frame.rgb.shape, frame.depth.dtype
    ((120, 160, 3), dtype('float32'))
    """

    def __init__(
        self,
        scene: str | Path = DEFAULT_SCENE,
        robot: str = "kinova_gen3",
        width: int = 160,
        height: int = 120,
        control_dt: float = 0.02,
        max_tracking_error: float = 0.05,
    ):
        self.scene_path = Path(scene)
        model, T_wb = load_scene_model(self.scene_path, robot)
        self.model = model
        self.data = mujoco.MjData(model)
        self.robot = RobotModel.load(robot, T_world_base=T_wb)
        self.width, self.height = int(width), int(height)
        self.control_dt = float(control_dt)
        self.n_substeps = max(1, int(round(self.control_dt / model.opt.timestep)))
        self.max_tracking_error = float(max_tracking_error)

        names = self.robot.joint_names
        try:
            self._qadr = np.array([model.joint(n).qposadr[0] for n in names])
            self._dofadr = np.array([model.joint(n).dofadr[0] for n in names])
            self._act = np.array([model.actuator(n).id for n in names])
        except KeyError as exc:
            raise SceneFormatError(
                f"robot joints/actuators {names} not all found in the model: {exc}"
            ) from exc
        robot_bodies = {model.body(b).id for b in self.robot.links}
        self._robot_body = np.zeros(model.nbody, dtype=bool)
        self._robot_body[list(robot_bodies)] = True
        self.robot_geoms = np.flatnonzero(self._robot_body[model.geom_bodyid])
        self.scene_geoms = np.flatnonzero(
            ~self._robot_body[model.geom_bodyid] & (model.geom_group == 0)
        )
        self._view_cam = model.camera(_VIEW_CAMERA).id
        self._cam_site = model.site(self.robot.camera_frame).id
        self.target = self.site_position("target")
        self._renderers: dict[tuple[int, int], mujoco.Renderer] = {}
        self._q_ref = np.zeros(self.robot.nq)
        self.time = 0.0
        self.reset("home")

    # ------------------------------------------------------------------ state
    @property
    def q(self) -> np.ndarray:
        """Measured joint positions [nq] (rad)."""
        return self.data.qpos[self._qadr].copy()

    @property
    def qdot(self) -> np.ndarray:
        """Measured joint velocities [nv] (rad/s)."""
        return self.data.qvel[self._dofadr].copy()

    @property
    def q_ref(self) -> np.ndarray:
        """The integrated joint-position reference [nq] (rad) the actuators track.

        This is the state of the velocity-controlled plant ``q_ref ← q_ref + qdot·dt``; a
        safety filter that integrates exactly should be evaluated here (the measured ``q``
        lags it by the PD tracking error).
        """
        return self._q_ref.copy()

    def site_position(self, name: str) -> np.ndarray:
        try:
            sid = self.model.site(name).id
        except KeyError:
            names = [self.model.site(i).name for i in range(self.model.nsite)]
            raise UnknownNameError(f"unknown site {name!r}; available: {names}") from None
        mujoco.mj_kinematics(self.model, self.data)
        return self.data.site_xpos[sid].copy()

    def reset(self, q: str | np.ndarray = "home") -> None:
        """Place the arm at a named or given configuration, at rest."""
        q = self.robot.configuration(q) if isinstance(q, str) else self.robot.check_q(q)
        mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[self._qadr] = q
        self._q_ref = q.copy()
        self.data.ctrl[self._act] = q
        self.time = 0.0
        mujoco.mj_forward(self.model, self.data)

    def step(self, qdot: np.ndarray) -> None:
        """Apply joint velocities ``qdot`` [nv] (rad/s) for one control period."""
        u = as_array("qdot", qdot, (self.robot.nv,))
        u = np.clip(u, -self.robot.v_max, self.robot.v_max)
        q = self.q
        q_ref = self._q_ref + u * self.control_dt
        q_ref = np.clip(q_ref, q - self.max_tracking_error, q + self.max_tracking_error)
        lim = self.robot.limited
        q_ref[lim] = np.clip(q_ref[lim], self.robot.q_lower[lim], self.robot.q_upper[lim])
        self._q_ref = q_ref
        # interpolate the reference across the substeps for smooth tracking
        start = self.data.ctrl[self._act].copy()
        for k in range(1, self.n_substeps + 1):
            self.data.ctrl[self._act] = start + (q_ref - start) * (k / self.n_substeps)
            mujoco.mj_step(self.model, self.data)
        self.time += self.control_dt

    # ------------------------------------------------------------------ contacts
    def contacts(self) -> list[Contact]:
        """Contacts of the robot with itself or the scene in the current state."""
        m, d = self.model, self.data
        out = []
        for i in range(d.ncon):
            c = d.contact[i]
            b1, b2 = m.geom_bodyid[c.geom1], m.geom_bodyid[c.geom2]
            r1, r2 = self._robot_body[b1], self._robot_body[b2]
            if not (r1 or r2):
                continue
            out.append(
                Contact(
                    "self" if (r1 and r2) else "scene",
                    m.geom(c.geom1).name,
                    m.geom(c.geom2).name,
                    m.body(b1).name,
                    m.body(b2).name,
                    float(c.dist),
                    (float(c.pos[0]), float(c.pos[1]), float(c.pos[2])),
                )
            )
        return out

    # ------------------------------------------------------------------ cameras
    def wrist_camera(self, width: int | None = None, height: int | None = None) -> Camera:
        """The wrist camera at the robot's camera frame in the simulator (OpenCV pose)."""
        w, h = width or self.width, height or self.height
        mujoco.mj_kinematics(self.model, self.data)
        T = np.eye(4)
        T[:3, :3] = self.data.site_xmat[self._cam_site].reshape(3, 3)
        T[:3, 3] = self.data.site_xpos[self._cam_site]
        cam_id = self.model.camera(self.robot.mujoco_camera).id if self.robot.mujoco_camera else -1
        fovy = float(self.model.cam_fovy[cam_id]) if cam_id >= 0 else 42.0
        return Camera(intrinsics_from_fovy(fovy, w, h), w, h, T)

    def look_at_camera(
        self,
        eye,
        target,
        width: int | None = None,
        height: int | None = None,
        fovy: float = 55.0,
        up=(0.0, 0.0, 1.0),
    ) -> Camera:
        """A camera at ``eye`` looking at ``target`` (world points), OpenCV pose."""
        eye, target = as_array("eye", eye, (3,)), as_array("target", target, (3,))
        z = target - eye
        if np.linalg.norm(z) < 1e-9:
            raise ShapeError("look_at_camera: eye and target coincide")
        z /= np.linalg.norm(z)
        x = np.cross(z, np.asarray(up, float))
        if np.linalg.norm(x) < 1e-6:
            x = np.cross(z, [1.0, 0.0, 0.0])
        x /= np.linalg.norm(x)
        y = np.cross(z, x)
        T = np.eye(4)
        T[:3, :3] = np.stack([x, y, z], axis=1)
        T[:3, 3] = eye
        w, h = width or self.width, height or self.height
        return Camera(intrinsics_from_fovy(fovy, w, h), w, h, T)

    def _renderer(self, w: int, h: int) -> mujoco.Renderer:
        key = (w, h)
        if key not in self._renderers:
            if w > self.model.vis.global_.offwidth or h > self.model.vis.global_.offheight:
                raise ShapeError(
                    f"render size {w}x{h} exceeds the scene's offscreen buffer "
                    f"{self.model.vis.global_.offwidth}x{self.model.vis.global_.offheight}"
                )
            self._renderers[key] = mujoco.Renderer(self.model, h, w)
        return self._renderers[key]

    def render_rgbd(
        self, camera: Camera | None = None, show_robot: bool | None = None
    ) -> RGBDFrame:
        """Render RGB (uint8 [H,W,3]) and z-depth (float32 [H,W], m, 0 = nothing seen).

        ``camera`` defaults to the wrist camera.  ``show_robot`` defaults to False for
        the wrist camera and True otherwise.
        """
        wrist = camera is None
        cam: Camera = self.wrist_camera() if camera is None else camera
        if show_robot is None:
            show_robot = not wrist
        w, h, K = cam.width, cam.height, cam.K
        f = K[1, 1]
        if (
            abs(K[0, 0] - f) > 1e-6 * f
            or abs(K[0, 2] - 0.5 * w) > 1e-6 * w
            or abs(K[1, 2] - 0.5 * h) > 1e-6 * h
        ):
            raise ShapeError(
                "render_rgbd: MuJoCo needs fx == fy and the principal point at the image centre"
            )
        m, d = self.model, self.data
        m.cam_pos[self._view_cam] = cam.T_world_cam[:3, 3]
        m.cam_quat[self._view_cam] = _mat_to_quat(cam.T_world_cam[:3, :3] @ _CV_FROM_MJ)
        m.cam_fovy[self._view_cam] = np.rad2deg(2.0 * np.arctan(0.5 * h / f))
        mujoco.mj_kinematics(m, d)
        mujoco.mj_camlight(m, d)
        opt = mujoco.MjvOption()
        opt.geomgroup[ROBOT_GROUP] = 1 if show_robot else 0
        opt.sitegroup[:] = 0
        r = self._renderer(w, h)
        r.update_scene(d, camera=self._view_cam, scene_option=opt)
        rgb = r.render().copy()
        r.enable_depth_rendering()
        r.update_scene(d, camera=self._view_cam, scene_option=opt)
        depth = r.render().astype(np.float32)
        r.disable_depth_rendering()
        zfar = m.vis.map.zfar * m.stat.extent
        depth[depth >= 0.99 * zfar] = 0.0
        return RGBDFrame(rgb, depth, cam)

    def close(self) -> None:
        for r in self._renderers.values():
            r.close()
        self._renderers.clear()

    def summary(self) -> dict:
        m = self.model
        return {
            "scene": str(self.scene_path),
            "bodies": m.nbody,
            "geoms": m.ngeom,
            "scene_geoms": [m.geom(int(i)).name for i in self.scene_geoms],
            "target": self.target.tolist(),
            "timestep": m.opt.timestep,
            "control_dt": self.control_dt,
            "image": [self.width, self.height],
        }
