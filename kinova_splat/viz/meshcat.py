"""`MeshcatViewer`: the arm, the shelf scene, Gaussian maps and runs in a browser.

The viewer talks to a meshcat server (ZeroMQ in, WebSocket out to the browser page).
By default it starts its own, bound to ``127.0.0.1`` only
(:mod:`kinova_splat.viz.meshcat_server`; meshcat's stock server would also listen
on every interface), and stops it on :meth:`MeshcatViewer.close`.  Pass
``zmq_url=`` to attach to a server that is already running.

>>> from kinova_splat.sim.shelf_env import ShelfEnv
>>> env = ShelfEnv()
>>> with MeshcatViewer() as viewer:                   # doctest: +SKIP
...     viewer.add_robot(env.robot)
...     viewer.add_scene(env.model, env.scene_geoms, env.data)
...     viewer.show_configuration(env.q)
...     viewer.tint_links({"bracelet_link": True})    # a hard row of that link is active
...     print(viewer.url)                             # open it in a browser
...     viewer.save_html("out/scene.html")            # or keep a standalone copy

Everything is drawn under one root node (``/kinova_splat``).  :meth:`set_view`
points the browser camera: meshcat's orbit controls always look at the meshcat
origin, so the viewer shifts its root (and meshcat's grid and axes) by ``-target``
and puts the camera at ``eye - target``.  What the page shows is then the pinhole
view from ``eye`` to ``target`` with world ``+z`` up and meshcat's vertical field
of view (:data:`MESHCAT_FOVY_DEG`).

Colours are RGB in [0, 1].  Paths (meshcat scene-tree names) are plain strings.
"""

from __future__ import annotations

import contextlib
import io
import os
import selectors
import subprocess
import sys
import tempfile
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import meshcat
import meshcat.geometry as mg
import meshcat.transformations as mtf
import numpy as np
import zmq
from meshcat.animation import Animation

from kinova_splat._validate import as_array
from kinova_splat.camera import Camera
from kinova_splat.errors import KinovaSplatError, ShapeError, UnknownNameError
from kinova_splat.runlog import RunLog
from kinova_splat.splat.gaussian_map import GaussianMap

MESHCAT_FOVY_DEG = 75.0  # vertical field of view of meshcat's default camera
ACTIVE_COLOR = (0.90, 0.10, 0.10)  # links with an active hard barrier row
CANDIDATE_COLOR = (1.00, 0.85, 0.20)  # candidate views
SELECTED_COLOR = (0.10, 0.90, 0.30)  # selected views
NOMINAL_COLOR = (0.20, 0.45, 1.00)  # nominal (planned) path
EXECUTED_COLOR = (1.00, 0.45, 0.05)  # executed path
_PACKAGE_PARENT = Path(__file__).resolve().parents[2]
_ROT_Y_TO_Z = mtf.rotation_matrix(np.pi / 2, [1.0, 0.0, 0.0])  # three.js cylinders are along y


def _hex(rgb) -> int:
    r, g, b = (int(round(255 * float(np.clip(c, 0.0, 1.0)))) for c in rgb[:3])
    return (r << 16) | (g << 8) | b


def _phong(rgb, opacity: float = 1.0) -> mg.MeshPhongMaterial:
    return mg.MeshPhongMaterial(color=_hex(rgb), opacity=float(opacity))


def capsule_mesh(
    radius: float, half_length: float, segments: int = 24, cap_rings: int = 6
) -> tuple[np.ndarray, np.ndarray]:
    """Vertices [V, 3] and outward-wound triangles [F, 3] of a capsule along z.

    The capsule is the set of points within ``radius`` of the segment
    ``z ∈ [-half_length, half_length]`` on the z axis (coal's and MuJoCo's convention).
    """
    if radius <= 0 or half_length < 0:
        raise ShapeError("capsule_mesh: radius must be > 0 and half_length >= 0")
    # rings from the bottom pole to the top pole (poles excluded), (z, ring radius)
    phis_lo = -np.pi / 2 + (np.pi / 2) * np.arange(1, cap_rings + 1) / cap_rings
    phis_hi = (np.pi / 2) * np.arange(0 if half_length > 0 else 1, cap_rings) / cap_rings
    rings = [(-half_length + radius * np.sin(p), radius * np.cos(p)) for p in phis_lo]
    rings += [(half_length + radius * np.sin(p), radius * np.cos(p)) for p in phis_hi]
    ang = 2 * np.pi * np.arange(segments) / segments
    ring_v = [np.stack([rho * np.cos(ang), rho * np.sin(ang), np.full(segments, z)], 1)
              for z, rho in rings]  # fmt: skip
    n_r = len(rings)
    verts = np.concatenate(
        [[[0.0, 0.0, -half_length - radius]], *ring_v, [[0.0, 0.0, half_length + radius]]]
    )
    top = 1 + n_r * segments
    j = np.arange(segments)
    jn = (j + 1) % segments
    faces = [np.stack([np.zeros(segments, int), 1 + jn, 1 + j], 1)]  # bottom fan
    for i in range(n_r - 1):
        a, b = 1 + i * segments + j, 1 + i * segments + jn
        c, d = b + segments, a + segments
        faces += [np.stack([a, b, c], 1), np.stack([a, c, d], 1)]
    last = 1 + (n_r - 1) * segments
    faces.append(np.stack([last + j, last + jn, np.full(segments, top)], 1))  # top fan
    return verts, np.concatenate(faces)


def frustum_segments(camera: Camera, depth: float) -> np.ndarray:
    """Line segments [2·8, 3] of a camera's viewing frustum to ``depth`` m, in its frame."""
    w, h = camera.width, camera.height
    pix = np.array([[0, 0, 1], [w, 0, 1], [w, h, 1], [0, h, 1]], dtype=float)
    corners = depth * pix @ np.linalg.inv(camera.K).T
    o = np.zeros(3)
    seg = []
    for k in range(4):
        seg += [o, corners[k], corners[k], corners[(k + 1) % 4]]
    return np.array(seg)


class _LocalServer:
    """A :mod:`kinova_splat.viz.meshcat_server` process; ``zmq_url`` and ``web_url``."""

    def __init__(self, host: str = "127.0.0.1", port: int | None = None, timeout: float = 20.0):
        args = [sys.executable, "-u", "-m", "kinova_splat.viz.meshcat_server", "--host", host]
        if port is not None:
            args += ["--port", str(int(port))]
        env = dict(os.environ)
        env["PYTHONPATH"] = os.pathsep.join(
            [str(_PACKAGE_PARENT)] + [p for p in env.get("PYTHONPATH", "").split(os.pathsep) if p]
        )
        self._stderr = tempfile.TemporaryFile()
        self.proc = subprocess.Popen(
            args,
            bufsize=0,  # unbuffered: select() then sees every line
            stdout=subprocess.PIPE,
            stderr=self._stderr,
            stdin=subprocess.DEVNULL,
            env=env,
            start_new_session=True,
        )
        lines: list[str] = []
        sel = selectors.DefaultSelector()
        out = self.proc.stdout
        assert out is not None  # started with stdout=PIPE
        sel.register(out, selectors.EVENT_READ)
        deadline = time.monotonic() + timeout
        while len(lines) < 2 and time.monotonic() < deadline:
            if sel.select(timeout=0.2):
                line = out.readline().decode("utf-8", "replace").strip()
                if line:
                    lines.append(line)
                elif self.proc.poll() is not None:
                    break
        sel.close()
        urls = dict(line.split("=", 1) for line in lines if "=" in line)
        if "zmq_url" not in urls or "web_url" not in urls:
            self._stderr.seek(0)
            err = self._stderr.read().decode("utf-8", "replace")[-2000:]
            self.stop()
            raise KinovaSplatError(f"the meshcat server did not start: {lines} {err}")
        self.zmq_url, self.web_url = urls["zmq_url"], urls["web_url"]

    @property
    def pid(self) -> int:
        return self.proc.pid

    def stop(self) -> None:
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(timeout=5)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        if self.proc.stdout:
            self.proc.stdout.close()
        self._stderr.close()


def _probe(zmq_url: str, timeout: float) -> str:
    """The web URL of the meshcat server at ``zmq_url``, or a clear error."""
    sock: zmq.Socket = zmq.Context.instance().socket(zmq.REQ)
    sock.setsockopt(zmq.LINGER, 0)
    sock.setsockopt(zmq.RCVTIMEO, int(timeout * 1000))
    try:
        sock.connect(zmq_url)
        sock.send(b"url")
        return sock.recv().decode("utf-8")
    except zmq.ZMQError as exc:
        raise KinovaSplatError(f"no meshcat server answers at {zmq_url}: {exc}") from exc
    finally:
        sock.close()


class MeshcatViewer:
    """A meshcat scene of one arm, its scene, Gaussian maps, camera views and paths.

    ``zmq_url=None`` starts a private server on ``host`` (default ``127.0.0.1``;
    ``port`` = web port, default the first free one from 7000); otherwise the viewer
    attaches to the server at ``zmq_url``.  ``timeout`` [s] bounds every exchange
    with the server.
    """

    def __init__(
        self,
        zmq_url: str | None = None,
        *,
        host: str = "127.0.0.1",
        port: int | None = None,
        root: str = "kinova_splat",
        timeout: float = 30.0,
    ):
        self._server = None
        if zmq_url is None:
            self._server = _LocalServer(host, port)
            zmq_url = self._server.zmq_url
        else:
            _probe(zmq_url, min(timeout, 5.0))
        with contextlib.redirect_stdout(io.StringIO()):  # meshcat prints its URL
            self.vis = meshcat.Visualizer(zmq_url=zmq_url)
        sock = self.vis.window.zmq_socket
        sock.setsockopt(zmq.RCVTIMEO, int(timeout * 1000))
        sock.setsockopt(zmq.SNDTIMEO, int(timeout * 1000))
        sock.setsockopt(zmq.LINGER, 0)
        self.zmq_url = zmq_url
        self.root = self.vis[root]
        self.robot: Any = None
        self._robot_paths: dict[int, str] = {}  # geometry index -> path
        self._link_color: dict[str, tuple] = {}  # link -> own colour
        self._link_paths: dict[str, list[str]] = {}  # link -> geometry paths
        self._tint: dict[str, tuple] = {}  # link -> colour shown now
        self._view_target = np.zeros(3)

    # ------------------------------------------------------------------ lifecycle
    @property
    def url(self) -> str:
        """The page to open in a browser (``http://127.0.0.1:PORT/static/``)."""
        return self.vis.url()

    @property
    def server_pid(self) -> int | None:
        """Process id of the server this viewer started (None when attached)."""
        return self._server.pid if self._server else None

    def close(self) -> None:
        """Disconnect; stop the server if this viewer started it."""
        with contextlib.suppress(Exception):
            self.vis.window.zmq_socket.close()
        if self._server is not None:
            self._server.stop()
            self._server = None

    def __enter__(self) -> MeshcatViewer:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    @classmethod
    def from_env(cls, env, gmap: GaussianMap | None = None, **kwargs) -> MeshcatViewer:
        """A viewer showing ``env``'s robot at its current ``q``, its scene and ``gmap``."""
        viewer = cls(**kwargs)
        viewer.add_scene(env.model, env.scene_geoms, env.data)
        viewer.add_robot(env.robot)
        viewer.show_configuration(env.q)
        if gmap is not None:
            viewer.add_gaussian_map(gmap)
        return viewer

    # ------------------------------------------------------------------ camera
    def set_view(self, eye, target) -> None:
        """Look from ``eye`` [3] at ``target`` [3] (world, m), world +z up."""
        eye, target = as_array("eye", eye, (3,)), as_array("target", target, (3,))
        if np.linalg.norm(eye - target) < 1e-6:
            raise ShapeError("set_view: eye and target coincide")
        shift = mtf.translation_matrix(-target)
        self.root.set_transform(shift)
        for name in ("/Grid", "/Axes"):
            self.vis[name].set_transform(shift)
        rel = eye - target
        # meshcat's camera sits in /Cameras/default/rotated, which is rotated +90° about x
        self.vis["/Cameras/default/rotated/<object>"].set_property(
            "position", [float(rel[0]), float(rel[2]), float(-rel[1])]
        )
        self._view_target = target

    def show_helpers(self, grid: bool = True, axes: bool = True, background: bool = True) -> None:
        """Show or hide meshcat's grid, axes triad and gradient background."""
        self.vis["/Grid"].set_property("visible", bool(grid))
        self.vis["/Axes"].set_property("visible", bool(axes))
        self.vis["/Background"].set_property("visible", bool(background))

    # ------------------------------------------------------------------ robot
    def add_robot(self, robot, color=None, opacity: float = 1.0) -> None:
        """Draw ``robot``'s own collision geometry (``robot.geom_model``), one node per link.

        ``color`` (RGB) defaults to each geometry's colour in the model.  Nodes are
        ``robot/<link>/<geometry>``; call :meth:`show_configuration` to place them.
        """
        self.robot = robot
        self.root["robot"].delete()
        owner = {gi: link for link, gis in robot.link_geoms.items() for gi in gis}
        self._robot_paths.clear()
        self._link_color.clear()
        self._link_paths = {}
        self._tint = {}
        for gi, go in enumerate(robot.geom_model.geometryObjects):
            link = owner.get(gi, "other")
            rgb = tuple(go.meshColor[:3]) if color is None else tuple(color)
            self._link_color.setdefault(link, rgb)
            node = self.root["robot"][link][go.name]
            geom, local = self._coal_shape(go)
            node["shape"].set_object(geom, _phong(rgb, opacity))
            node["shape"].set_transform(local)
            self._robot_paths[gi] = f"robot/{link}/{go.name}"
            self._link_paths.setdefault(link, []).append(self._robot_paths[gi])
        self._tint = dict(self._link_color)
        home = robot.configurations.get("home", np.zeros(robot.nq))
        self.show_configuration(home)

    @staticmethod
    def _coal_shape(go):
        shape = go.geometry
        kind = type(shape).__name__
        if kind == "Capsule":
            v, f = capsule_mesh(float(shape.radius), float(shape.halfLength))
            return mg.TriangularMeshGeometry(v, f), np.eye(4)
        if kind == "Cylinder":
            return mg.Cylinder(2 * float(shape.halfLength), float(shape.radius)), _ROT_Y_TO_Z
        if kind == "Sphere":
            return mg.Sphere(float(shape.radius)), np.eye(4)
        if kind == "Box":
            return mg.Box((2 * np.asarray(shape.halfSide)).tolist()), np.eye(4)
        raise KinovaSplatError(f"{go.name}: cannot draw a {kind} (capsule/cylinder/sphere/box)")

    def _require_robot(self):
        if self.robot is None:
            raise KinovaSplatError("call add_robot(robot) first")
        return self.robot

    def show_configuration(self, q) -> None:
        """Place the arm at joint positions ``q`` [nq] (rad)."""
        robot = self._require_robot()
        robot.update_geometry(robot.check_q(q))
        for gi, path in self._robot_paths.items():
            self.root[path].set_transform(robot.geometry_pose(gi))

    def tint_links(self, active: Mapping[str, bool], color=ACTIVE_COLOR) -> None:
        """Colour links red (``color``) where ``active[link]``; restore the others named.

        Typical use: ``active`` = which links have an active hard barrier row.  Only
        links whose colour changes are sent.
        """
        self._require_robot()
        for link, on in active.items():
            if link not in self._link_color:
                raise UnknownNameError(
                    f"unknown link {link!r}; available: {sorted(self._link_color)}"
                )
            rgb = tuple(float(c) for c in (color if on else self._link_color[link])[:3])
            if self._tint.get(link) == rgb:
                continue
            # set on the shape nodes (not the link node): meshcat replays a node's
            # properties before its children exist, which would lose the colour in
            # static_html() and for pages that connect later
            for path in self._link_paths[link]:
                self.root[path]["shape"].set_property("color", [*rgb, 1.0])
            self._tint[link] = rgb

    # ------------------------------------------------------------------ scene
    def add_scene(self, model, geom_ids=None, data=None, plane_extent: float | None = None) -> int:
        """Draw MuJoCo geoms (default: every geom of group 0) with their colours.

        Boxes, spheres, ellipsoids, cylinders, capsules and meshes are drawn as they
        are; planes as a square patch of half-size ``plane_extent`` (default: the
        plane's own size, else the scene's ``plane_extent`` numeric, else 1.5 m).
        Poses come from ``data`` (default: the model's reference pose).  Returns the
        number of geoms drawn.
        """
        import mujoco

        from kinova_splat.sim.ground_truth import _geom_color

        G = mujoco.mjtGeom
        if data is None:
            data = mujoco.MjData(model)
            mujoco.mj_kinematics(model, data)
        if geom_ids is None:
            geom_ids = np.flatnonzero(model.geom_group == 0)
        if plane_extent is None:
            nid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_NUMERIC, "plane_extent")
            plane_extent = float(model.numeric_data[model.numeric_adr[nid]]) if nid >= 0 else 1.5
        self.root["scene"].delete()
        drawn = 0
        for g in np.asarray(geom_ids, dtype=int):
            t, size = model.geom_type[g], model.geom_size[g]
            local = np.eye(4)
            if t == G.mjGEOM_BOX:
                geom = mg.Box((2 * size).tolist())
            elif t == G.mjGEOM_SPHERE:
                geom = mg.Sphere(float(size[0]))
            elif t == G.mjGEOM_ELLIPSOID:
                geom = mg.Ellipsoid(size[:3].tolist())
            elif t == G.mjGEOM_CYLINDER:
                geom, local = mg.Cylinder(2 * float(size[1]), float(size[0])), _ROT_Y_TO_Z
            elif t == G.mjGEOM_CAPSULE:
                geom = mg.TriangularMeshGeometry(*capsule_mesh(float(size[0]), float(size[1])))
            elif t == G.mjGEOM_PLANE:
                hx = float(size[0]) if size[0] > 0 else plane_extent
                hy = float(size[1]) if size[1] > 0 else plane_extent
                geom = mg.Box([2 * hx, 2 * hy, 0.002])
                local = mtf.translation_matrix([0.0, 0.0, -0.001])  # top face at z = 0
            elif t == G.mjGEOM_MESH:
                m = model.geom_dataid[g]
                va, vn = model.mesh_vertadr[m], model.mesh_vertnum[m]
                fa, fn = model.mesh_faceadr[m], model.mesh_facenum[m]
                geom = mg.TriangularMeshGeometry(
                    model.mesh_vert[va : va + vn], model.mesh_face[fa : fa + fn]
                )
            else:
                continue  # height fields, SDFs: not drawn
            mat = model.geom_matid[g]
            alpha = float(model.geom_rgba[g][3] if mat < 0 else model.mat_rgba[mat][3])
            name = model.geom(int(g)).name or f"geom_{int(g)}"
            node = self.root["scene"][name]
            node["shape"].set_object(geom, _phong(_geom_color(model, int(g)), alpha))
            node["shape"].set_transform(local)
            T = np.eye(4)
            T[:3, :3] = data.geom_xmat[g].reshape(3, 3)
            T[:3, 3] = data.geom_xpos[g]
            node.set_transform(T)
            drawn += 1
        return drawn

    # ------------------------------------------------------------------ Gaussian maps
    def add_gaussian_map(
        self,
        gmap: GaussianMap,
        name: str = "map",
        max_points: int = 100_000,
        point_size: float = 0.006,
        color=None,
        seed: int = 0,
    ) -> int:
        """Draw the map's means as coloured points (``color`` overrides the Gaussians').

        Above ``max_points`` a uniform random subset (fixed ``seed``) is drawn.
        ``point_size`` is in m.  Returns the number of points drawn.
        """
        n = len(gmap)
        idx = np.arange(n)
        if n > max_points:
            idx = np.sort(np.random.default_rng(seed).choice(n, int(max_points), replace=False))
        pts = gmap.means[idx].astype(np.float32)
        if color is None:
            col = np.clip(gmap.colors[idx], 0, 1).astype(np.float32)
        else:
            col = np.tile(np.asarray(color, np.float32)[:3], (len(idx), 1))
        node = self.root[name]
        if len(idx) == 0:
            node.delete()
            return 0
        node.set_object(mg.PointCloud(pts.T, col.T, size=float(point_size)))
        return len(idx)

    def add_gaussian_ellipsoids(
        self,
        gmap: GaussianMap,
        near,
        n: int = 100,
        n_sigma: float = 2.0,
        name: str = "map_ellipsoids",
        color=None,
    ) -> np.ndarray:
        """Draw the ``n`` Gaussians nearest to ``near`` [3] as ``n_sigma`` ellipsoids.

        Opacity follows each Gaussian's opacity.  Returns their indices into ``gmap``.
        """
        near = as_array("near", near, (3,))
        self.root[name].delete()
        if len(gmap) == 0 or n <= 0:
            return np.zeros(0, dtype=int)
        d = np.linalg.norm(gmap.means - near, axis=1)
        k = min(int(n), len(gmap))
        idx = np.argpartition(d, k - 1)[:k]
        idx = idx[np.argsort(d[idx])]
        R = gmap.rotations()[idx]
        S = gmap.scales[idx] * float(n_sigma)
        alpha = gmap.opacities[idx]
        for j, i in enumerate(idx):
            rgb = gmap.colors[i] if color is None else color
            node = self.root[name][str(j)]
            node.set_object(mg.Ellipsoid(S[j].tolist()), _phong(rgb, min(float(alpha[j]), 1.0)))
            T = np.eye(4)
            T[:3, :3], T[:3, 3] = R[j], gmap.means[i]
            node.set_transform(T)
        return idx

    # ------------------------------------------------------------------ views and paths
    def add_camera_frustum(self, camera: Camera, name: str, color=CANDIDATE_COLOR, depth=0.1):
        """Draw ``camera``'s frustum to ``depth`` m at its pose (node ``name``)."""
        seg = frustum_segments(camera, float(depth)).astype(np.float32)
        node = self.root[name]
        node.set_object(
            mg.LineSegments(mg.PointsGeometry(seg.T), mg.LineBasicMaterial(color=_hex(color)))
        )
        node.set_transform(camera.T_world_cam)

    def add_views(
        self,
        candidates: Sequence[Camera] = (),
        selected: Sequence[Camera] = (),
        depth: float = 0.1,
    ) -> None:
        """Candidate views (yellow) and selected views (green), under ``views/``."""
        self.root["views"].delete()
        for k, cam in enumerate(candidates):
            self.add_camera_frustum(cam, f"views/candidate/{k}", CANDIDATE_COLOR, depth)
        for k, cam in enumerate(selected):
            self.add_camera_frustum(cam, f"views/selected/{k}", SELECTED_COLOR, depth)

    def add_path(self, points, name: str, color=NOMINAL_COLOR) -> None:
        """A polyline through ``points`` [N, 3] (m)."""
        p = as_array("points", points, (None, 3)).astype(np.float32)
        node = self.root[name]
        if len(p) < 2:
            node.delete()
            return
        node.set_object(mg.Line(mg.PointsGeometry(p.T), mg.LineBasicMaterial(color=_hex(color))))

    def delete(self, name: str) -> None:
        """Remove a node (and its children) below the root."""
        self.root[name].delete()

    # ------------------------------------------------------------------ runs
    def show_run(self, log: RunLog, fps: float = 30.0, views_camera: Camera | None = None):
        """Draw a run: paths, views, the final state, and a playable animation.

        The executed path defaults to the camera positions along ``log.q``.  The
        animation (meshcat's *Animations* controls, also in :meth:`static_html`)
        replays ``q`` at ``fps``; link tints show the last step.
        """
        robot = self._require_robot()
        self._check_joints(log)
        if log.nominal_path is not None:
            self.add_path(log.nominal_path, "paths/nominal", NOMINAL_COLOR)
        executed = log.executed_path
        if executed is None:
            executed = np.array([robot.camera_pose(q)[:3, 3] for q in log.q])
        self.add_path(executed, "paths/executed", EXECUTED_COLOR)
        cam = views_camera
        if cam is None and log.camera_K is not None and log.camera_size is not None:
            w, h = (int(v) for v in log.camera_size)
            cam = Camera(log.camera_K, w, h, np.eye(4))
        if cam is not None:
            cands: Any = [] if log.candidate_views is None else log.candidate_views
            sel: Any = [] if log.selected_views is None else log.selected_views
            self.add_views(
                [Camera(cam.K, cam.width, cam.height, T) for T in cands],
                [Camera(cam.K, cam.width, cam.height, T) for T in sel],
            )
        self.add_animation(log, fps=fps)
        self.show_configuration(log.q[-1])
        if log.active is not None:
            self.tint_links(log.active_at(len(log) - 1))

    def _check_joints(self, log: RunLog) -> None:
        robot = self._require_robot()
        if log.q.shape[1] != robot.nq:
            raise ShapeError(f"run log has {log.q.shape[1]} joints, robot has {robot.nq}")
        if log.joint_names is not None and list(log.joint_names) != list(robot.joint_names):
            raise ShapeError(
                f"run log joints {log.joint_names} differ from the robot's {robot.joint_names}"
            )

    def add_animation(self, log: RunLog, fps: float = 30.0, max_frames: int = 3000) -> int:
        """A meshcat animation of the arm along ``log`` (linear in q, ``fps`` frames/s).

        It is loaded paused; play it from the page's *Animations* controls.
        Returns the number of frames.
        """
        robot = self._require_robot()
        self._check_joints(log)
        n = int(np.clip(round(log.duration * fps) + 1, 1, max_frames))
        ts = np.linspace(log.t[0], log.t[-1], n) if n > 1 else log.t[:1]
        q = np.stack([np.interp(ts, log.t, log.q[:, j]) for j in range(robot.nq)], axis=1)
        rate = (n - 1) / log.duration if log.duration > 0 and n > 1 else fps
        anim = Animation(default_framerate=rate)
        for k, qk in enumerate(q):
            robot.update_geometry(qk)
            with anim.at_frame(self.root, k) as frame:
                for gi, path in self._robot_paths.items():
                    frame[path].set_transform(robot.geometry_pose(gi))
        self.vis.set_animation(anim, play=False)
        return n

    def play(self, log: RunLog, speed: float = 1.0, realtime: bool = True) -> None:
        """Replay ``log`` live: configurations and link tints step by step."""
        self._check_joints(log)
        start = time.monotonic()
        for k in range(len(log)):
            if realtime and speed > 0:
                wait = (log.t[k] - log.t[0]) / speed - (time.monotonic() - start)
                if wait > 0:
                    time.sleep(wait)
            self.show_configuration(log.q[k])
            if log.active is not None:
                self.tint_links(log.active_at(k))

    # ------------------------------------------------------------------ export
    def static_html(self) -> str:
        """A standalone HTML page of the current scene (meshcat's viewer inlined)."""
        return self.vis.static_html()

    def save_html(self, path: str | Path) -> Path:
        """Write :meth:`static_html` to ``path`` (folders created); returns the path."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(self.static_html(), encoding="utf-8")
        return path
