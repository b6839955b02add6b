"""`LiveRunViewer`: watch a shelf run (or a whole compare) in meshcat while it runs.

A :class:`LiveRunViewer` is an observer of :class:`~kinova_splat.experiments.shelf.ShelfRun`
(``run.observers.append(viewer)``; ``run_compare(..., viz=True)`` and
``kinova-splat compare/run --viz`` do it).  It owns a :class:`~.meshcat.MeshcatViewer`
(by default a private server on ``127.0.0.1``; open :attr:`LiveRunViewer.url`) and
reacts to the run's events:

=========  ==============================================================================
event      drawn
=========  ==============================================================================
(first)    the scene (MuJoCo geoms of the run's environment) and the arm, once per scene
``step``   every ``step_every``-th step: the arm at ``q``, link tints (links with an active
           hard row at any step since the last draw), the executed camera path
``map``    every ``map_every``-th integrated frame: the map's means as points
           (a random subset of at most ``max_points``)
``views``  the candidate views of this selection (yellow) and every view selected so far
           in this run (green)
``end``    the final configuration, path and map, whatever the throttles skipped
=========  ==============================================================================

A new run (another ``run`` object) clears the path, the views and the map; the scene is
redrawn only when the scene file changes.

**Which links turn red.**  Only *hard* rows count (the filter puts the hard rows first,
then one row per slack variable: ``result.names[:len(names) - len(result.slack)]``).
Row names map to links as follows (:meth:`LiveRunViewer.active_links`):

* ``self[A|B]`` (self-collision pair of geometries ``A``, ``B``) -> the links of both;
* ``joint_upper[J]``, ``joint_lower[J]`` -> the link that joint ``J`` moves;
* ``environment[sphere s]`` (per-sphere mode) -> the link of sphere ``s``;
* ``environment`` (the composite row, one soft-min over every sphere): the link of the
  sphere nearest the map, read from the barrier's diagnostics in the filter result
  (``result.values[...].info``:
  :attr:`~kinova_splat.cbf.barriers.environment.EnvironmentInfo.per_sphere_min`, computed by
  the filter at this very step, so free).  When the run has no environment barrier to read
  (or no finite per-sphere clearance), every link is tinted lightly (:data:`LIGHT_COLOR`)
  instead;
* ``gaussian[i]`` (per-Gaussian barrier) -> every link lightly, as above;
* ``singularity[...]`` -> the link that carries the camera frame;
* anything else (e.g. a soft row made hard by ``slack_mode="hard"``) is not drawn.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import numpy as np

from kinova_splat.viz.meshcat import ACTIVE_COLOR, EXECUTED_COLOR, MeshcatViewer

LIGHT_COLOR = (0.95, 0.55, 0.55)  # an active row that cannot be pinned to one link
DEFAULT_EYE = (-0.6, -1.4, 1.4)  # browser camera [m]

_SELF = re.compile(r"^self\[(.+)\|(.+)\]$")
_JOINT = re.compile(r"^joint_(?:upper|lower)\[(.+)\]$")
_SPHERE = re.compile(r"^environment\[sphere (\d+)\]$")


class LiveRunViewer:
    """An observer (``notify(run, event, **data)``) drawing a run live in meshcat.

    ``viewer``: draw into this :class:`MeshcatViewer` (not closed by :meth:`close`);
    default: start one (``**viewer_kwargs``, e.g. ``zmq_url=``, ``port=``).
    ``step_every``: draw the arm every k-th control step; ``path_every``: redraw the
    executed path every k-th step (default ``4 · step_every``); ``map_every``: redraw the
    map every k-th integrated frame; ``max_points``: map points drawn at most;
    ``eye``: browser camera position [m] (looking at the scene's target).
    """

    def __init__(
        self,
        viewer: MeshcatViewer | None = None,
        *,
        step_every: int = 3,
        path_every: int | None = None,
        map_every: int = 1,
        max_points: int = 20_000,
        point_size: float = 0.006,
        view_depth: float = 0.08,
        eye=DEFAULT_EYE,
        **viewer_kwargs,
    ):
        self._own = viewer is None
        self.viewer = MeshcatViewer(**viewer_kwargs) if viewer is None else viewer
        self.step_every = max(1, int(step_every))
        self.path_every = max(1, int(path_every or 4 * self.step_every))
        self.map_every = max(1, int(map_every))
        self.max_points = int(max_points)
        self.point_size = float(point_size)
        self.view_depth = float(view_depth)
        self.eye = np.asarray(eye, dtype=float)
        self._run: Any = None
        self._scene: str | None = None  # scene path drawn
        self._robot_drawn = False
        self._links_of: dict[str, tuple[tuple[str, ...], bool]] = {}  # row name -> (links, light)
        self._reset_run_state()
        self.counts = {"step": 0, "map": 0, "views": 0, "end": 0}  # events seen
        self.draws = {"arm": 0, "map": 0, "views": 0, "path": 0}  # what was sent

    def _reset_run_state(self) -> None:
        self._path: list[np.ndarray] = []
        self._selected: list = []
        self._steps = 0
        self._maps = 0
        self._pending: dict[str, bool] = {}  # link -> strong (True) or light (False)
        self._last_q: np.ndarray | None = None
        self._last_map = None
        self._map_drawn = True

    # ------------------------------------------------------------------ lifecycle
    @property
    def url(self) -> str:
        """The live page (``http://127.0.0.1:PORT/static/``)."""
        return self.viewer.url

    def close(self) -> None:
        """Stop the viewer's server (only when this object started it)."""
        if self._own:
            self.viewer.close()

    def __enter__(self) -> LiveRunViewer:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # ------------------------------------------------------------------ observer
    def notify(self, run, event: str, **data) -> None:
        """Called by the run for every event (see the module docstring)."""
        if run is not self._run:
            self._start(run)
        if event in self.counts:
            self.counts[event] += 1
        handler = getattr(self, f"_on_{event}", None)
        if handler is not None:
            handler(run, **data)

    def _start(self, run) -> None:
        v, env = self.viewer, run.env
        self._run = run
        self._reset_run_state()
        self._links_of = {}
        scene = str(getattr(env, "scene_path", id(env.model)))
        if scene != self._scene:
            v.add_scene(env.model, env.scene_geoms, env.data)
            v.set_view(self.eye, env.target)
            self._scene = scene
        if not self._robot_drawn or v.robot is not env.robot:
            v.add_robot(env.robot)
            self._robot_drawn = True
        else:
            v.tint_links({link: False for link in env.robot.links})
        for name in ("paths/executed", "views", "map"):
            v.delete(name)
        v.show_configuration(env.q)

    def _on_step(self, run, q, log=None, result=None, **_) -> None:
        self._steps += 1
        self._last_q = np.array(q, dtype=float)
        if log is not None and {"cam_x", "cam_y", "cam_z"} <= set(log):
            self._path.append(np.array([log["cam_x"], log["cam_y"], log["cam_z"]], float))
        else:
            self._path.append(run.robot.camera_pose(self._last_q)[:3, 3].copy())
        if result is not None:
            for link, strong in self.active_links(run, result).items():
                self._pending[link] = self._pending.get(link, False) or strong
        if self._steps % self.step_every == 0:
            self._draw_arm()
        if self._steps % self.path_every == 0:
            self._draw_path()

    def _on_map(self, run, gmap, **_) -> None:
        self._maps += 1
        self._last_map = gmap
        self._map_drawn = False
        if self._maps % self.map_every == 0:
            self._draw_map()

    def _on_views(self, run, candidates=(), picks=(), **_) -> None:
        cands = [c.camera for c in candidates]
        self._selected += [cands[i] for i in picks]
        self.viewer.add_views(cands, self._selected, depth=self.view_depth)
        self.draws["views"] += 1

    def _on_end(self, run, **_) -> None:
        if self._last_q is not None and self._steps % self.step_every:
            self._draw_arm()  # the steps since the last draw
        self._draw_path()
        if not self._map_drawn:
            self._draw_map()

    # ------------------------------------------------------------------ drawing
    def _draw_arm(self) -> None:
        v = self.viewer
        v.show_configuration(self._last_q)
        for link in v.robot.links:
            if link not in self._pending:
                v.tint_links({link: False})
            else:
                v.tint_links({link: True}, ACTIVE_COLOR if self._pending[link] else LIGHT_COLOR)
        self._pending = {}
        self.draws["arm"] += 1

    def _draw_path(self) -> None:
        if len(self._path) >= 2:
            self.viewer.add_path(np.array(self._path), "paths/executed", EXECUTED_COLOR)
            self.draws["path"] += 1

    def _draw_map(self) -> None:
        if self._last_map is not None:
            self.viewer.add_gaussian_map(
                self._last_map, max_points=self.max_points, point_size=self.point_size
            )
            self.draws["map"] += 1
        self._map_drawn = True

    # ------------------------------------------------------------------ rows -> links
    def active_links(self, run, result) -> dict[str, bool]:
        """``{link: strong}`` of the active *hard* rows of a ``FilterResult``.

        ``strong`` is False for rows that only say "the arm" (drawn in
        :data:`LIGHT_COLOR`); see the module docstring for the mapping.
        """
        names = tuple(result.names)
        n_hard = len(names) - len(np.atleast_1d(result.slack))
        hard = set(names[:n_hard])
        out: dict[str, bool] = {}
        for row in result.active:
            if row not in hard:
                continue
            if row == "environment":
                links, strong = self._nearest_sphere_link(run, result)
            else:
                if row not in self._links_of:
                    self._links_of[row] = self._map_row(run.robot, row)
                links, strong = self._links_of[row]
            for link in links:
                out[link] = out.get(link, False) or strong
        return out

    @staticmethod
    def _map_row(robot, row: str) -> tuple[tuple[str, ...], bool]:
        gm = robot.geom_model
        owner = {
            gm.geometryObjects[gi].name: link
            for link, gis in robot.link_geoms.items()
            for gi in gis
        }
        m = _SELF.match(row)
        if m:
            links = tuple(dict.fromkeys(owner[g] for g in m.groups() if g in owner))
            return links, True
        m = _JOINT.match(row)
        if m and m.group(1) in robot.joint_names:
            return _joint_links(robot, robot.model.getJointId(m.group(1))), True
        m = _SPHERE.match(row)
        if m and int(m.group(1)) < len(robot.spheres.link):
            return (robot.spheres.link[int(m.group(1))],), True
        if row.startswith("gaussian["):
            return tuple(robot.links), False
        if row.startswith("singularity"):
            fid = robot.model.getFrameId(robot.camera_frame)
            return _joint_links(robot, robot.model.frames[fid].parentJoint), True
        return (), True

    @staticmethod
    def _nearest_sphere_link(run, result) -> tuple[tuple[str, ...], bool]:
        robot = run.robot
        for value in getattr(result, "values", {}).values():
            smin = getattr(value.info, "per_sphere_min", None)
            if smin is None:
                continue
            smin = np.asarray(smin, dtype=float)
            if smin.size == len(robot.spheres.link) and np.isfinite(smin).any():
                nearest = int(np.argmin(np.where(np.isfinite(smin), smin, np.inf)))
                return (robot.spheres.link[nearest],), True
        return tuple(robot.links), False


def _joint_links(robot, joint_id: int) -> tuple[str, ...]:
    """The first link (in ``robot.links`` order) with a geometry on Pinocchio joint ``joint_id``."""
    gm = robot.geom_model
    for link in robot.links:
        if any(gm.geometryObjects[gi].parentJoint == joint_id for gi in robot.link_geoms[link]):
            return (link,)
    return ()


def save_run_page(
    run_dir: str | Path,
    run_id: str | None = None,
    out: str | Path | None = None,
    max_points: int = 50_000,
    eye=DEFAULT_EYE,
    zmq_url: str | None = None,
) -> Path:
    """Write a static page of one run of a compare directory: ``run_dir/scene.html``.

    The page shows the scene, the arm at the run's last configuration, the run's final
    map (``maps/<run_id>.ply``, at most ``max_points`` points), its executed camera path
    and its candidate and selected views (``runlogs/<run_id>.npz``).  ``run_id``
    defaults to the last row of ``results.jsonl``; the scene comes from ``config.json``
    (``protocol.scene``), else the default scene.  Returns the page's path.
    """
    import json

    from kinova_splat.camera import Camera
    from kinova_splat.errors import KinovaSplatError
    from kinova_splat.results import load_results
    from kinova_splat.runlog import RunLog
    from kinova_splat.sim.shelf_env import DEFAULT_SCENE, ShelfEnv
    from kinova_splat.viz.meshcat import NOMINAL_COLOR

    run_dir = Path(run_dir)
    if run_id is None:
        rows = load_results(run_dir / "results.jsonl")
        if not rows:
            raise KinovaSplatError(f"{run_dir}: no results.jsonl rows")
        run_id = rows[-1]["run_id"]
    log = RunLog.load(run_dir / "runlogs" / f"{run_id}.npz")
    cfg_path = run_dir / "config.json"
    cfg = json.loads(cfg_path.read_text()) if cfg_path.exists() else {}
    scene = cfg.get("protocol", {}).get("scene", str(DEFAULT_SCENE))
    env = ShelfEnv(scene, width=32, height=24)
    try:
        env.reset(log.q[-1])
        with MeshcatViewer(zmq_url=zmq_url) as v:
            v.add_scene(env.model, env.scene_geoms, env.data)
            v.add_robot(env.robot)
            v.show_configuration(log.q[-1])
            ply = run_dir / "maps" / f"{run_id}.ply"
            if ply.exists():
                from kinova_splat.splat.ply import read_ply

                v.add_gaussian_map(read_ply(ply), max_points=max_points)
            if log.nominal_path is not None:
                v.add_path(log.nominal_path, "paths/nominal", NOMINAL_COLOR)
            path = log.executed_path
            if path is None:
                path = np.array([env.robot.camera_pose(q)[:3, 3] for q in log.q])
            v.add_path(path, "paths/executed", EXECUTED_COLOR)
            if log.camera_K is not None and log.camera_size is not None:
                w, h = (int(x) for x in log.camera_size)

                def cams(Ts):
                    return [Camera(log.camera_K, w, h, T) for T in ([] if Ts is None else Ts)]

                v.add_views(cams(log.candidate_views), cams(log.selected_views), depth=0.08)
            if log.active is not None:
                v.tint_links(log.active_at(len(log) - 1))
            v.set_view(eye, env.target)
            return v.save_html(Path(out) if out is not None else run_dir / "scene.html")
    finally:
        env.close()
