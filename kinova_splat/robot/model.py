"""`RobotModel`: Pinocchio kinematics of a fixed-base arm, its camera and collision model.

A robot is described by a ``robot.toml`` (velocity limits, frames, self-collision pairs,
named configurations, sphere derivation) next to one MJCF file, which is the single
source of truth for both MuJoCo and Pinocchio (``pin.buildModelFromMJCF``).

A description may instead name a URDF (``urdf = "example-robot-data:robots/..."`` resolves
inside example-robot-data's data folder), lock joints (``lock_joints``, e.g. gripper fingers),
add frames (``[[frames]]``: ``name``, ``parent`` frame, ``xyz``, ``rpy``) and list its collision
spheres explicitly (``[[spheres]]``: ``link``, ``center`` in the link frame, ``radius``); the
spheres are then both the environment-barrier spheres and the coal collision model (one
``coal.Sphere`` each) used by the self-collision barrier.  Such a robot has no MuJoCo model.

All poses and Jacobians are expressed in the **world** frame: the base pose
``T_world_base`` (from the scene's ``robot_mount`` site) is folded into the Pinocchio
model once, so Pinocchio's universe is MuJoCo's world.

>>> robot = RobotModel.gen3()
>>> q = robot.configuration("home")
>>> robot.update(q)
>>> robot.frame_pose("end_effector").shape, robot.frame_jacobian("end_effector").shape
((4, 4), (6, 7))

Jacobian rows are (linear; angular).  ``reference="world"`` is Pinocchio's
LOCAL_WORLD_ALIGNED (velocity of the frame origin, axes of the world);
``reference="local"`` is LOCAL (twist in the frame's own axes, which is what a
right perturbation ``T · exp(ξ)`` of the pose uses).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path
from typing import cast

import numba as nb
import numpy as np
import pinocchio as pin

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib

from kinova_splat._validate import as_array
from kinova_splat.errors import KinovaSplatError, UnknownNameError

ROBOTS_DIR = Path(__file__).resolve().parents[2] / "robots"


@dataclass(frozen=True)
class CollisionSpheres:
    """Spheres covering the moving links (for the environment barrier).

    ``link[k]`` carries sphere ``k``; ``offset[k]`` [3] is its centre in the frame of
    the link's parent joint; ``radius[k]`` in m.
    """

    link: tuple[str, ...]
    joint_id: np.ndarray  # [S] Pinocchio joint index
    offset: np.ndarray  # [S, 3] m, in the joint frame
    radius: np.ndarray  # [S] m
    moving: np.ndarray | None = None  # [S] bool: some joint moves the sphere

    @property
    def body(self) -> np.ndarray:
        """[S] the body (Pinocchio joint) each sphere is fixed to, as ``point_rows`` takes it."""
        return self.joint_id


def _resolve_data_path(ref: str, base: Path) -> Path:
    """``example-robot-data:rel/path`` -> that file in example-robot-data's data folder.

    example-robot-data 6 ships data only (no Python loader); its files live under
    ``<site-packages>/cmeel.prefix/share/example-robot-data``.
    """
    if ref.startswith("example-robot-data:"):
        import site
        import sysconfig

        rel = ref.split(":", 1)[1]
        dirs = [*site.getsitepackages(), sysconfig.get_paths()["purelib"]]
        roots = [Path(p) / "cmeel.prefix" / "share" / "example-robot-data" for p in dirs]
        for root in roots:
            if (root / rel).exists():
                return root / rel
        raise KinovaSplatError(f"{ref}: not found under {sorted({str(r) for r in roots})}")
    return (base / ref).resolve()


def _urdf_model(path: Path, spec: dict) -> pin.Model:
    model = pin.buildModelFromUrdf(str(path))
    lock = spec.get("lock_joints", [])
    if lock:
        ids = [model.getJointId(n) for n in lock]
        if any(i >= model.njoints for i in ids):
            raise KinovaSplatError(f"lock_joints {lock}: unknown joint in {path.name}")
        model = pin.buildReducedModel(model, ids, pin.neutral(model))
    for fr in spec.get("frames", []):
        pid = model.getFrameId(fr["parent"])
        if pid >= len(model.frames):
            raise KinovaSplatError(f"frame {fr['name']}: unknown parent frame {fr['parent']!r}")
        parent = model.frames[pid]
        R = pin.rpy.rpyToMatrix(*[float(a) for a in fr.get("rpy", [0.0, 0.0, 0.0])])
        local = pin.SE3(R, np.asarray(fr.get("xyz", [0.0, 0.0, 0.0]), dtype=float))
        model.addFrame(
            pin.Frame(
                fr["name"],
                parent.parentJoint,
                pid,
                parent.placement * local,
                pin.FrameType.OP_FRAME,
            )
        )
    return model


def _sphere_geometry(model: pin.Model, entries) -> pin.GeometryModel:
    """A coal collision model of one sphere per listed entry (attached to its link frame)."""
    import coal

    geom = pin.GeometryModel()
    for k, e in enumerate(entries):
        fid = model.getFrameId(e["link"])
        if fid >= len(model.frames):
            raise KinovaSplatError(f"sphere {k}: unknown link {e['link']!r}")
        f = model.frames[fid]
        M = f.placement * pin.SE3(np.eye(3), np.asarray(e["center"], dtype=float))
        go = pin.GeometryObject(
            f"{e['link']}_s{k}", f.parentJoint, fid, M, coal.Sphere(float(e["radius"]))
        )
        geom.addGeometryObject(go)
    return geom


class RobotModel:
    """Kinematics of one arm on Pinocchio, with its camera and collision primitives."""

    def __init__(self, description: str | Path, T_world_base: np.ndarray | None = None):
        self.description_path = Path(description).resolve()
        try:
            spec = tomllib.loads(self.description_path.read_text())
        except (OSError, tomllib.TOMLDecodeError) as exc:
            raise KinovaSplatError(f"cannot read robot description {description}: {exc}") from exc
        self.spec = spec
        self.name: str = spec["name"]
        T_wb = np.eye(4) if T_world_base is None else as_array("T_world_base", T_world_base, (4, 4))
        self.T_world_base = T_wb

        if "mjcf" in spec:
            self.mjcf_path = self.description_path.parent / spec["mjcf"]
            self.urdf_path = None
            model = pin.buildModelFromMJCF(str(self.mjcf_path))
            geom = pin.buildGeomFromMJCF(model, str(self.mjcf_path), pin.COLLISION)
        elif "urdf" in spec:
            self.mjcf_path = None
            self.urdf_path = _resolve_data_path(spec["urdf"], self.description_path.parent)
            model = _urdf_model(self.urdf_path, spec)
            geom = _sphere_geometry(model, spec.get("spheres", []))
        else:
            raise KinovaSplatError(f"{self.description_path}: needs an 'mjcf' or a 'urdf' entry")
        M_wb = pin.SE3(T_wb[:3, :3], T_wb[:3, 3])
        # Fold the base pose into everything attached to the universe.
        for jid in range(1, model.njoints):
            if model.parents[jid] == 0:
                model.jointPlacements[jid] = M_wb * model.jointPlacements[jid]
        for frame in model.frames:
            if frame.parentJoint == 0 and frame.name != "universe":
                frame.placement = M_wb * frame.placement
        for go in geom.geometryObjects:
            if go.parentJoint == 0:
                go.placement = M_wb * go.placement
        self.model = model
        self.data = model.createData()
        self.geom_model = geom
        self.geom_data = pin.GeometryData(geom)

        self.joint_names: list[str] = [model.names[j] for j in range(1, model.njoints)]
        self.nq, self.nv = model.nq, model.nv
        if self.nq != self.nv:
            raise KinovaSplatError(
                f"{self.name}: only revolute/prismatic arms are supported (nq != nv)"
            )
        self.q_lower = np.array(model.lowerPositionLimit, dtype=float)
        self.q_upper = np.array(model.upperPositionLimit, dtype=float)
        self.limited = np.isfinite(self.q_lower) & np.isfinite(self.q_upper)
        vl = spec.get("velocity_limits", {})
        missing = [j for j in self.joint_names if j not in vl]
        if missing:
            raise KinovaSplatError(f"{self.description_path}: velocity_limits lacks {missing}")
        self.v_max = np.array([vl[j] for j in self.joint_names], dtype=float)

        self.links: list[str] = list(spec["links"])
        for link in self.links:
            self.frame_id(link)
        self.end_effector_frame: str = spec["end_effector_frame"]
        self.camera_frame: str = spec["camera_frame"]
        self.mujoco_camera: str = spec.get("mujoco_camera", "")
        self._camera_fid = self.frame_id(self.camera_frame)
        self.configurations = {
            k: np.asarray(v, dtype=float) for k, v in spec["configurations"].items()
        }
        for k, v in self.configurations.items():
            if v.shape != (self.nq,):
                raise KinovaSplatError(
                    f"configuration {k!r} has {v.size} values, robot has {self.nq}"
                )
        self.self_collision_pairs: list[tuple[str, str]] = [
            tuple(p) for p in spec["self_collision_pairs"]
        ]
        for a, b in self.self_collision_pairs:
            self.frame_id(a), self.frame_id(b)
        self.link_geoms = {link: self._geoms_of_link(link) for link in self.links}
        if "spheres" in spec:
            self.spheres = self._listed_spheres(spec["spheres"])
        else:
            self.spheres = self._derive_spheres(
                spec.get("sphere_spacing", 0.06),
                spec.get("sphere_margin", 0.0),
                set(spec.get("fixed_links", [])),
            )
        # support[j, c]: dof c moves joint j (rows of the chain rule of every point barrier)
        self._support = np.zeros((self.model.njoints, self.nv), dtype=bool)
        for j in range(1, self.model.njoints):
            for k in list(self.model.supports[j])[1:]:
                jm = self.model.joints[k]
                self._support[j, jm.idx_v : jm.idx_v + jm.nv] = True
        self.spheres = replace(
            self.spheres, moving=self._support[self.spheres.joint_id].any(axis=1)
        )
        # the local axis (column of oMi) of each revolute joint aligned with a frame axis
        # (-1: another joint type; point_step_bound then uses the distance to its origin)
        names = [self.model.joints[j].shortname() for j in range(1, self.model.njoints)]
        self._axis_col = np.array(
            [{"JointModelRX": 0, "JointModelRY": 1, "JointModelRZ": 2}.get(n, -1) for n in names]
        )
        self.nu = self.nv  # velocity control: the inputs are the joint velocities
        self._scratch = self.model.createData()  # for rollouts that leave the state untouched
        self._masks: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        self._q: np.ndarray | None = None
        self._centers: np.ndarray | None = None

    # ------------------------------------------------------------------ loaders
    @classmethod
    def gen3(cls, T_world_base: np.ndarray | None = None) -> RobotModel:
        """The project's Kinova Gen3 (``robots/kinova_gen3``)."""
        return cls(ROBOTS_DIR / "kinova_gen3" / "robot.toml", T_world_base)

    @classmethod
    def load(cls, name_or_path: str | Path, T_world_base: np.ndarray | None = None) -> RobotModel:
        """A robot by folder name under ``robots/`` or by path to its ``robot.toml``."""
        p = Path(name_or_path)
        if p.suffix == ".toml":
            return cls(p, T_world_base)
        cand = ROBOTS_DIR / str(name_or_path) / "robot.toml"
        if not cand.exists():
            avail = sorted(d.name for d in ROBOTS_DIR.iterdir() if (d / "robot.toml").exists())
            raise UnknownNameError(f"unknown robot {name_or_path!r}; available: {avail}")
        return cls(cand, T_world_base)

    # ------------------------------------------------------------------ names
    @property
    def frame_names(self) -> list[str]:
        return [f.name for f in self.model.frames]

    def frame_id(self, name: str) -> int:
        if not isinstance(name, str) or not self.model.existFrame(name):
            raise UnknownNameError(f"unknown frame {name!r}; available frames: {self.frame_names}")
        return self.model.getFrameId(name)

    def joint_index(self, name: str) -> int:
        """Index of joint ``name`` in ``q``."""
        if name not in self.joint_names:
            raise UnknownNameError(f"unknown joint {name!r}; available joints: {self.joint_names}")
        return self.model.joints[self.model.getJointId(name)].idx_q

    def configuration(self, name: str) -> np.ndarray:
        """A named configuration (e.g. ``home``, ``retract``, ``vertical``)."""
        if name not in self.configurations:
            raise UnknownNameError(
                f"unknown configuration {name!r}; available: {sorted(self.configurations)}"
            )
        return self.configurations[name].copy()

    def random_configuration(self, rng: np.random.Generator, margin: float = 0.0) -> np.ndarray:
        """Uniform over the position limits (continuous joints: over [-π, π])."""
        lo = np.where(self.limited, self.q_lower + margin, -np.pi)
        hi = np.where(self.limited, self.q_upper - margin, np.pi)
        return rng.uniform(lo, hi)

    # ------------------------------------------------------------------ kinematics
    def check_q(self, q) -> np.ndarray:
        return as_array("q", q, (self.nq,))

    def update(self, q) -> None:
        """Compute forward kinematics, frame placements and joint Jacobians at ``q``."""
        q = self.check_q(q)
        pin.computeJointJacobians(self.model, self.data, q)  # also runs forward kinematics
        pin.updateFramePlacements(self.model, self.data)
        self._q = q.copy()
        self._centers = None
        self._sphere_bound: tuple | None = None
        self._joint_T: np.ndarray | None = None

    @property
    def q(self) -> np.ndarray:
        """The configuration of the last :meth:`update` (a copy)."""
        if self._q is None:
            raise KinovaSplatError("call update(q) first")
        return self._q.copy()

    def control_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """The joint-velocity box ``(−v_max, v_max)`` [rad/s]."""
        return -self.v_max, self.v_max.copy()

    def support_mask(self, joint_ids) -> np.ndarray:
        """Bool [k, nv]: dof ``c`` moves joint ``joint_ids[i]``."""
        return self._support[np.asarray(joint_ids, dtype=int)]

    def joint_transforms(self) -> np.ndarray:
        """World poses [njoints, 4, 4] of every joint (``data.oMi``) at the current state
        (cached until the next :meth:`update`; do not modify)."""
        self._ensure(None)
        T = getattr(self, "_joint_T", None)
        if T is None:
            T = self._joint_T = np.array([M.homogeneous for M in self.data.oMi.tolist()])
        return T

    def point_rows(self, bodies, points: np.ndarray, directions: np.ndarray) -> np.ndarray:
        """Rows [k, nv]: ``n_iᵀ J_{p_i}`` for world points ``points`` [k, 3] fixed on the joints
        ``bodies`` [k] and world directions ``directions`` [k, 3].

        After :meth:`update`, ``data.J`` [6, nv] holds every dof's spatial twist in the world
        frame (linear part: the velocity of the point at the world origin), so a point ``p``
        moves with ``J_v + J_ω × p`` over the dofs that support its joint and
        ``nᵀ J_p = nᵀ J_v + (p × n)ᵀ J_ω`` (masked): no per-point Pinocchio call.
        """
        J = self.data.J
        P, N = points, directions
        pxn = np.empty(N.shape if P.shape == N.shape else np.broadcast_shapes(P.shape, N.shape))
        pxn[..., 0] = P[..., 1] * N[..., 2] - P[..., 2] * N[..., 1]
        pxn[..., 1] = P[..., 2] * N[..., 0] - P[..., 0] * N[..., 2]
        pxn[..., 2] = P[..., 0] * N[..., 1] - P[..., 1] * N[..., 0]
        return (N @ J[:3] + pxn @ J[3:]) * self._mask_of(bodies)

    def _mask_of(self, bodies) -> np.ndarray:
        """``support_mask(bodies)``, cached for the arrays barriers pass every step."""
        hit = self._masks.get(id(bodies))
        if hit is not None and hit[0] is bodies:
            return hit[1]
        mask = self._support[np.asarray(bodies, dtype=int)]
        if isinstance(bodies, np.ndarray):
            if len(self._masks) > 64:
                self._masks.clear()
            self._masks[id(bodies)] = (bodies, mask)
        return mask

    def point_step_bound(
        self, bodies, points: np.ndarray, dt: float, scale: float = 1.0, speeds=None
    ):
        """Upper bound [k] on how far world points fixed on ``bodies`` can move in one
        control period ``dt`` under ANY command in the box ``scale · v_max`` (``speeds``
        [nv] given: in the box ``|q̇_i| ≤ speeds_i``, e.g. ``|u|`` for the bound of one
        command ``u`` held for ``dt``).

        A point moves at ``|ṗ| ≤ Σ_i |q̇_i| d_i`` with ``d_i`` its distance to the axis of
        joint ``i`` (over the joints that move it).  The largest distance ``M`` of the point
        to any joint origin grows at most at ``ω M`` (``ω = Σ|q̇_j|``), so ``M(t) ≤ M₀e^{ωt}``
        (Grönwall); a distance to an axis changes only through the joints between that
        joint and the point, at most at ``ω M(t)``, so ``d_i(t) ≤ d_i(0) + M₀(e^{ωt} − 1)``.
        Integrating over one period::

            ‖p(dt) − p(0)‖ ≤ dt Σ_i |q̇_i| d_i(0) + Σ_i |q̇_i| · M₀ ((e^{ω dt} − 1)/ω − dt)

        (the second term is second order, ≈ ½ ω dt² Σ|q̇_i| M₀).  Joints that are not
        revolute about a frame axis use the distance to their origin (≥ the axis distance).
        Revolute chains of one-dof joints; ``tests/robot/test_model.py`` compares the bound
        with sampled motions.
        """
        self._ensure(None)
        v = scale * self.v_max if speeds is None else np.abs(np.asarray(speeds, dtype=float))
        T = self.joint_transforms()  # [njoints, 4, 4]; joint j (1..) -> dof j-1 (1-dof chain)
        mask = self._support[np.asarray(bodies, dtype=int)]
        P = np.ascontiguousarray(points, dtype=np.float64).reshape(-1, 3)
        return _step_bound_kernel(T[1:], P, mask, v, self._axis_col, float(dt))

    def sphere_step_bound(self, dt: float, scale: float = 1.0, speeds=None) -> np.ndarray:
        """:meth:`point_step_bound` of the sphere centres [S] at the current state (cached
        until the next :meth:`update`: several barriers ask each step)."""
        key = (dt, scale, None if speeds is None else tuple(np.abs(speeds)))
        hit = getattr(self, "_sphere_bound", None)
        if hit is not None and hit[0] == key:
            return hit[1]
        b = self.point_step_bound(self.spheres.joint_id, self.sphere_centers(), dt, scale, speeds)
        self._sphere_bound = (key, b)
        return b

    def camera_path(self, u: np.ndarray, horizon: int, dt: float) -> np.ndarray:
        """Camera positions [H+1, 3] of ``q_τ = q + τ·dt·u`` (τ = 0..H, limited joints clipped
        to their limits), on a scratch copy of the kinematics: the state is left as it is."""
        self._ensure(None)
        q0 = cast(np.ndarray, self._q)
        lim, d, fid = self.limited, self._scratch, self._camera_fid
        out = np.empty((horizon + 1, 3))
        for t in range(horizon + 1):
            qt = q0 + t * dt * u
            qt[lim] = np.clip(qt[lim], self.q_lower[lim], self.q_upper[lim])
            pin.forwardKinematics(self.model, d, qt)
            out[t] = pin.updateFramePlacement(self.model, d, fid).translation
        return out

    def sphere_path(self, u: np.ndarray, horizon: int, dt: float) -> np.ndarray:
        """Centres [H+1, S, 3] of the barrier spheres along ``q_τ = q + τ·dt·u`` (the rollout
        of :meth:`camera_path`, on the same scratch kinematics: the state is left as it is)."""
        self._ensure(None)
        q0 = cast(np.ndarray, self._q)
        lim, d = self.limited, self._scratch
        jid, off = self.spheres.joint_id, self.spheres.offset
        out = np.empty((horizon + 1, len(jid), 3))
        for t in range(horizon + 1):
            qt = q0 + t * dt * u
            qt[lim] = np.clip(qt[lim], self.q_lower[lim], self.q_upper[lim])
            pin.forwardKinematics(self.model, d, qt)
            T = np.array([M.homogeneous for M in d.oMi.tolist()])[jid]
            out[t] = (T[:, :3, :3] @ off[:, :, None])[:, :, 0] + T[:, :3, 3]
        return out

    def _ensure(self, q) -> None:
        if q is not None:
            self.update(q)
        elif self._q is None:
            raise KinovaSplatError("call update(q) first, or pass q")

    def frame_pose(self, name: str, q=None) -> np.ndarray:
        """World-from-frame transform [4, 4]."""
        fid = self.frame_id(name)
        self._ensure(q)
        return self.data.oMf[fid].homogeneous.copy()

    def frame_jacobian(self, name: str | int, q=None, reference: str = "world") -> np.ndarray:
        """Frame Jacobian [6, nv], rows (linear; angular); see the module docstring.
        ``name`` may be a frame id (:meth:`frame_id`) on hot paths."""
        fid = name if isinstance(name, int) else self.frame_id(name)
        ref = {"world": pin.LOCAL_WORLD_ALIGNED, "local": pin.LOCAL}.get(reference)
        if ref is None:
            raise UnknownNameError(f"unknown reference {reference!r}; use 'world' or 'local'")
        self._ensure(q)
        return pin.getFrameJacobian(self.model, self.data, fid, ref).copy()

    def mass_matrix(self, q=None) -> np.ndarray:
        """Joint-space inertia matrix ``M(q)`` [nv, nv] (Pinocchio's CRBA, symmetrised)."""
        self._ensure(q)
        M = pin.crba(self.model, self.data, self._q)
        return np.triu(M) + np.triu(M, 1).T

    def camera_pose(self, q=None) -> np.ndarray:
        """World-from-camera [4, 4] of the wrist camera, OpenCV axes."""
        return self.frame_pose(self.camera_frame, q)

    def camera_jacobian(self, q=None, reference: str = "local") -> np.ndarray:
        """Jacobian [6, nv] of the camera frame (default LOCAL: d/dq of T·exp(ξ))."""
        return self.frame_jacobian(self.camera_frame, q, reference)

    # ------------------------------------------------------------------ collision model
    def _geoms_of_link(self, link: str) -> list[int]:
        fid = self.frame_id(link)
        return [i for i, go in enumerate(self.geom_model.geometryObjects) if go.parentFrame == fid]

    def _derive_spheres(self, spacing: float, margin: float, fixed: set[str]) -> CollisionSpheres:
        links, jids, offsets, radii = [], [], [], []
        for link in self.links:
            if link in fixed:
                continue
            for gi in self.link_geoms[link]:
                go = self.geom_model.geometryObjects[gi]
                shape = go.geometry
                if type(shape).__name__ != "Capsule":
                    raise KinovaSplatError(f"{go.name}: spheres can be derived from capsules only")
                r, hl = float(shape.radius), float(shape.halfLength)
                n = max(2, int(np.ceil(2 * hl / spacing)) + 1)
                ts = np.linspace(-hl, hl, n)
                step = 2 * hl / (n - 1)
                rs = np.sqrt(r * r + (0.5 * step) ** 2) + margin
                P = go.placement  # geometry in its parent joint frame
                for t in ts:
                    links.append(link)
                    jids.append(go.parentJoint)
                    offsets.append(P.translation + P.rotation[:, 2] * t)
                    radii.append(rs)
        return CollisionSpheres(
            tuple(links),
            np.array(jids, dtype=int),
            np.array(offsets).reshape(-1, 3),
            np.array(radii),
        )

    def _listed_spheres(self, entries) -> CollisionSpheres:
        links, jids, offsets, radii = [], [], [], []
        for e in entries:
            fid = self.frame_id(e["link"])
            f = self.model.frames[fid]
            c = f.placement.act(np.asarray(e["center"], dtype=float))  # link -> joint frame
            links.append(e["link"])
            jids.append(f.parentJoint)
            offsets.append(c)
            radii.append(float(e["radius"]))
        return CollisionSpheres(
            tuple(links),
            np.array(jids, dtype=int),
            np.array(offsets).reshape(-1, 3),
            np.array(radii),
        )

    def sphere_centers(self, q=None) -> np.ndarray:
        """World centres [S, 3] of the barrier spheres (computed once per :meth:`update`)."""
        if q is not None:
            self.update(q)
        self._ensure(None)
        if self._centers is None:
            T = self.joint_transforms()[self.spheres.joint_id]  # [S, 4, 4]
            self._centers = (T[:, :3, :3] @ self.spheres.offset[:, :, None])[:, :, 0] + T[:, :3, 3]
        return self._centers

    def sphere_jacobians(self, q=None) -> tuple[np.ndarray, np.ndarray]:
        """Centres [S, 3] and translational Jacobians [S, 3, nv] of the barrier spheres
        (row ``a`` of sphere ``s``'s Jacobian is :meth:`point_rows` along axis ``e_a``)."""
        P = self.sphere_centers(q)
        S = P.shape[0]
        bodies = np.repeat(self.spheres.joint_id, 3)
        E = np.tile(np.eye(3), (S, 1))
        rows = self.point_rows(bodies, np.repeat(P, 3, axis=0), E)
        return P, rows.reshape(S, 3, self.nv)

    def update_geometry(self, q=None) -> None:
        """Place the collision geometries (coal shapes) at ``q``."""
        self._ensure(q)
        pin.updateGeometryPlacements(self.model, self.data, self.geom_model, self.geom_data)

    def geometry_pose(self, index: int) -> np.ndarray:
        """World pose [4, 4] of collision geometry ``index`` (after :meth:`update_geometry`)."""
        return self.geom_data.oMg[index].homogeneous.copy()

    def summary(self) -> dict:
        """A plain-dict overview (used by ``kinova-splat info``)."""
        return {
            "name": self.name,
            "joints": self.joint_names,
            "q_lower": self.q_lower.tolist(),
            "q_upper": self.q_upper.tolist(),
            "v_max": self.v_max.tolist(),
            "mass_kg": float(sum(i.mass for i in self.model.inertias)),
            "camera_frame": self.camera_frame,
            "collision_geoms": [g.name for g in self.geom_model.geometryObjects],
            "barrier_spheres": int(len(self.spheres.radius)),
            "self_collision_pairs": [list(p) for p in self.self_collision_pairs],
            "configurations": sorted(self.configurations),
        }


@nb.njit(cache=True)
def _step_bound_kernel(T, P, mask, v, axis_col, dt):  # pragma: no cover - numba
    """:meth:`RobotModel.point_step_bound` for joint poses ``T`` [nv, 4, 4] (dof order)."""
    k, nv = P.shape[0], T.shape[0]
    omega = 0.0
    for j in range(nv):
        omega += v[j]
    second = (np.expm1(omega * dt) / omega - dt) if omega > 0.0 else 0.0
    out = np.zeros(k)
    for i in range(k):
        first, vsum, m0 = 0.0, 0.0, 0.0
        for j in range(nv):
            if not mask[i, j]:
                continue
            dx = P[i, 0] - T[j, 0, 3]
            dy = P[i, 1] - T[j, 1, 3]
            dz = P[i, 2] - T[j, 2, 3]
            r = np.sqrt(dx * dx + dy * dy + dz * dz)
            c = axis_col[j]
            if c >= 0:
                ax, ay, az = T[j, 0, c], T[j, 1, c], T[j, 2, c]
                cx = dy * az - dz * ay
                cy = dz * ax - dx * az
                cz = dx * ay - dy * ax
                d = np.sqrt(cx * cx + cy * cy + cz * cz)
            else:
                d = r
            first += v[j] * d
            vsum += v[j]
            if r > m0:
                m0 = r
        out[i] = dt * first + vsum * m0 * second
    return out
