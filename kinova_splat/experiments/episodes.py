"""Short filtered episodes over an online map built only from the episode's own frames.

The forward-invariance test (``tests/cbf/test_forward_invariance.py``) filters over the
*ground-truth* map of the shelf; this harness asks the question the online system faces:
with a map built from a handful of wrist frames, do the barriers keep the arm off a scene
they have only partly seen?

One episode (:func:`run_episode`):

1. ``env.reset`` to each start view (:func:`~kinova_splat.experiments.start_views.start_views`
   unless given; teleported, as in the shelf protocol) and integrate its wrist frame into
   a fresh :class:`~kinova_splat.splat.mapping.OnlineMapper` and
   :class:`~kinova_splat.splat.mapping.OccupancyGrid` (over
   :func:`~kinova_splat.experiments.start_views.workspace_bounds`); the map view is
   updated with :meth:`SplatCBFController.update_map`.  Nothing else enters the map.
   :func:`run_episodes` uses ``N_START_VIEWS`` (3) views per scene, computed once.
2. Reset to ``home`` (plus seeded noise of ``start_noise`` rad, kept only if the arm is
   then free) and drive the camera toward the ``target`` position with the
   :class:`~kinova_splat.cbf.nominal.NominalController` (mink; velocity limit
   ``velocity_scale`` · v_max) through a
   :class:`~kinova_splat.cbf.splat_cbf.SplatCBFController` with the barriers ``specs``,
   ``FilterConfig(velocity_scale=...)``, the grid as its occupancy and the scene's planes
   (:func:`~kinova_splat.experiments.shelf.scene_planes`) as known geometry.  The filter
   is evaluated at the plant's integrated reference ``env.q_ref``.
3. Every ``capture_every`` control steps the wrist frame is integrated (map and grid)
   and the map view updated.  The episode ends when the camera is within
   ``goal_tolerance`` of the target or after ``steps`` control steps.

It returns counts (see :func:`run_episode`): simulator contact steps (scene and self), the
minimum true clearance (:func:`~kinova_splat.experiments.evaluation.true_clearance`), the
minimum ``h`` of every hard barrier (the controller's ``h_<label>`` log keys), fallback
steps, steps, and ``blocked`` steps: the goal not reached, ``‖u_ref‖`` above
``blocked_uref`` and the filtered command below 5 % of it.  A braking stall (the QP fails at
every step and the arm does not move) is counted, not re-solved, until the next capture.

Goals (:func:`episode_targets`) are derived from the scene's geoms, not written per scene:
points *inside* a geom, *behind* it (beyond it, horizontally, seen from the shoulder) and
*through* it (beyond it along the line from the camera at ``home``), kept when within the
arm's reach and in front of the robot.  :func:`run_episodes` runs ``n`` episodes per scene
and aggregates them (:func:`summarize`, :func:`format_table`); ``python -m
kinova_splat.experiments.episodes --help`` runs a batch from the command line.

>>> from kinova_splat.cbf.registry import BarrierSpec
>>> specs = [BarrierSpec(n) for n in ("joint_limits", "self_collision", "singularity",
...                                   "environment", "halfspace")]
>>> out = run_episodes(["scenes/test/pillar.xml"], 2, specs)   # doctest: +SKIP
>>> out["summary"]["pillar"]["episodes"]                        # doctest: +SKIP
2
"""

from __future__ import annotations

import argparse
import json
import time
from dataclasses import dataclass, fields
from pathlib import Path

import mujoco
import numpy as np

from kinova_splat.cbf.filter import FilterConfig
from kinova_splat.cbf.nominal import NominalController
from kinova_splat.cbf.registry import SAFETY_ONLY, BarrierSpec, SceneInfo
from kinova_splat.cbf.splat_cbf import ControllerConfig, SplatCBFController
from kinova_splat.experiments.evaluation import true_clearance
from kinova_splat.experiments.shelf import (
    INSTALLATION_STATES,
    KNOWN_SPACE_VOXEL,
    ShelfConfig,
    mark_body_free,
    mark_installation_volume,
    mark_start_volume,
    scene_planes,
)
from kinova_splat.experiments.start_views import make_grid, shoulder_point, start_views
from kinova_splat.metrics import reversal_share
from kinova_splat.sim.shelf_env import ShelfEnv
from kinova_splat.splat.mapping import MapperConfig, OnlineMapper

_STEP_COUNTS = (
    "contact_steps",
    "contact_steps_scene",
    "contact_steps_self",
    "contact_steps_unmapped",
    "fallback_steps",
    "blocked_steps",
)
HARD_SPECS = ("joint_limits", "self_collision", "singularity", "environment", "halfspace")
GOAL_KINDS = ("inside", "behind", "through")
# the occupancy voxel of an episode is the shelf protocol's KNOWN_SPACE_VOXEL: the start
# volume (spheres + start_clearance) must cover margin + buffer of the unknown-space row
# plus √3·voxel of the two voxelisations
N_START_VIEWS = 3  # few start frames: most of each scene stays unseen (the test's point)


def hard_specs() -> list[BarrierSpec]:
    """Today's hard barriers (the ``safety_only`` rows) as a fresh spec list."""
    return [BarrierSpec(n) for n in HARD_SPECS]


def episode_mapper_config() -> MapperConfig:
    """The mapper settings of an episode: the defaults, Fisher prior at 40×30."""
    return MapperConfig(fisher_resolution=(40, 30))


# ---------------------------------------------------------------------- goals
@dataclass(frozen=True)
class EpisodeGoal:
    """A camera goal: ``point`` [3] (world), ``kind`` (inside/behind/through), ``geom``."""

    point: np.ndarray
    kind: str
    geom: str


def _geom_boxes(env: ShelfEnv):
    """(name, centre [3], rotation [3, 3], half-extents [3]) of every non-plane scene geom
    (MuJoCo's local bounding box, so meshes are covered too)."""
    m, d = env.model, env.data
    mujoco.mj_kinematics(m, d)
    out = []
    for g in env.scene_geoms:
        if m.geom_type[g] == mujoco.mjtGeom.mjGEOM_PLANE:
            continue
        R = d.geom_xmat[g].reshape(3, 3).copy()
        aabb = m.geom_aabb[g]
        centre = d.geom_xpos[g] + R @ aabb[:3]
        out.append((m.geom(int(g)).name, centre, R, aabb[3:].copy()))
    return out


def _support(R: np.ndarray, e: np.ndarray, v: np.ndarray) -> float:
    """Half-width of the box (R, e) along the unit direction v."""
    return float(np.abs(R.T @ v) @ e)


def _draw_goal(kind, c, R, e, s, cam_home, rng, beyond) -> np.ndarray | None:
    """One goal of ``kind`` for the box (centre c, rotation R, half-extents e)."""
    inner = c + R @ (rng.uniform(-0.8, 0.8, 3) * e)
    if kind == "inside":
        return inner
    if kind == "behind":
        a = c - s
        a[2] = 0.0
        if np.linalg.norm(a) < 1e-6:
            return None
        a /= np.linalg.norm(a)
        p = c + a * (_support(R, e, a) + rng.uniform(*beyond))
        p[2] = inner[2]
        return p
    v = inner - cam_home
    if np.linalg.norm(v) < 1e-6:
        return None
    v /= np.linalg.norm(v)
    return inner + v * (_support(R, e, v) + abs(float(v @ (c - inner))) + rng.uniform(*beyond))


def episode_targets(
    env: ShelfEnv,
    n: int,
    rng: np.random.Generator,
    reach: tuple[float, float] = (0.25, 0.9),
    beyond: tuple[float, float] = (0.03, 0.12),
    min_forward: float = 0.15,
    min_height: float = 0.05,
    tries_per_geom: int = 50,
) -> list[EpisodeGoal]:
    """``n`` seeded goals inside, behind and through the scene's geoms (kinds in turn).

    Each goal picks a non-plane scene geom uniformly at random (among those not yet found
    unable to give a goal of that kind) and draws, up to ``tries_per_geom`` times:

    * ``inside``: a point uniform in the inner 80 % of the geom's bounding box;
    * ``behind``: the geom centre moved horizontally away from the shoulder by the box's
      half-width in that direction plus ``beyond`` m (height jittered within the box);
    * ``through``: from the camera's position at ``home`` through a point inside the
      geom, ``beyond`` m past the box's far side along that line.

    A goal is kept when its distance to the shoulder lies in ``reach`` [m], it is at least
    ``min_forward`` m in front of the robot base (base-frame x) and ``min_height`` m above
    the mount; a geom that gives no valid goal of a kind in ``tries_per_geom`` draws is
    not drawn for that kind again.
    """
    robot = env.robot
    s = shoulder_point(env)
    T_wb = robot.T_world_base
    cam_home = robot.camera_pose(robot.configuration("home"))[:3, 3]
    boxes = _geom_boxes(env)
    if not boxes:
        raise ValueError(f"scene {env.scene_path} has no scene geom other than planes")

    def ok(p: np.ndarray) -> bool:
        d = np.linalg.norm(p - s)
        pb = np.linalg.solve(T_wb, np.r_[p, 1.0])[:3]
        return bool(reach[0] <= d <= reach[1] and pb[0] >= min_forward and pb[2] >= min_height)

    out: list[EpisodeGoal] = []
    failed: set[tuple[int, str]] = set()
    while len(out) < n:
        kind = GOAL_KINDS[len(out) % len(GOAL_KINDS)]
        live = [i for i in range(len(boxes)) if (i, kind) not in failed]
        if not live:
            raise ValueError(f"no geom of {env.scene_path} gives a reachable {kind!r} goal")
        i = live[rng.integers(len(live))]
        for _ in range(tries_per_geom):
            _, c, R, e = boxes[i]
            p = _draw_goal(kind, c, R, e, s, cam_home, rng, beyond)
            if p is not None and ok(p):
                out.append(EpisodeGoal(p, kind, boxes[i][0]))
                break
        else:
            failed.add((i, kind))
    return out


# ---------------------------------------------------------------------- one episode
def _unmapped(ctrl: SplatCBFController, points: np.ndarray, radius: float) -> bool:
    """True when some point has no map Gaussian mean within ``radius``."""
    tree = ctrl.world.kdtree()
    if tree is None:
        return True
    d, _ = tree.query(points)
    return bool(np.any(d > radius))


def run_episode(
    env: ShelfEnv,
    specs: list[BarrierSpec],
    target: np.ndarray,
    seed: int,
    velocity_scale: float = 0.3,
    start_views: list[np.ndarray] | None = None,
    steps: int = 200,
    capture_every: int = 25,
    goal_tolerance: float = 0.03,
    start_noise: float = 0.03,
    mapper_config: MapperConfig | None = None,
    blocked_ratio: float = 0.05,
    blocked_uref: float = 0.02,
    unmapped_radius: float = 0.03,
    filter_overrides: dict | None = None,
    stall_steps: int = 2,
    start_clearance: float = 0.06,
    trace: bool = False,
    self_filter: bool = True,
    installation_states: tuple = INSTALLATION_STATES,
) -> dict:
    """One episode (see the module docstring); returns a flat dict of counts.

    Keys: ``seed, goal, velocity_scale, steps, reached, frames, gaussians,
    contact_steps`` (steps with any robot contact), ``contact_steps_scene``,
    ``contact_steps_self``, ``contact_steps_unmapped`` (contact steps with a contact point
    that no map Gaussian lies within ``unmapped_radius`` of: geometry the map never held),
    ``first_contact_step`` (−1: none), ``contact_geoms`` (scene geoms touched, ``;``-joined),
    ``min_clearance`` [m] (true, from MuJoCo), ``min_h_<label>`` of every hard barrier,
    ``fallback_steps``, ``blocked_steps``, ``final_goal_error`` [m], ``reversal_share``
    (the camera's reversing steps, :func:`~kinova_splat.metrics.reversal_share`),
    ``camera_path_m`` (the camera's path length [m]), ``installation_marked``, ``wall_s``,
    ``cpu_s`` (process CPU time), ``map_s`` (wall time of the mapping), ``start_views``.
    ``filter_overrides``: other :class:`FilterConfig` fields (default: today's defaults).
    With ``unknown_space`` among ``specs`` the robot's volume at every start view and at the
    start configuration (spheres inflated by ``start_clearance``) and the scene's
    ``known_free`` boxes are marked known free (:func:`~.shelf.mark_start_volume`), so is
    its volume at ``installation_states`` where the scene keeps them clear
    (:func:`~.shelf.mark_installation_volume`; the row's ``installation_marked``), and
    (``self_filter``) at every step without a contact the voxels the spheres occupy
    (:func:`~.shelf.mark_body_free`).

    Stalls: when the filter has braked (fallback, ``u = 0``) for ``stall_steps``
    consecutive steps without moving the plant's reference ``q_ref``, every step until
    the next capture (the only thing that changes the map, hence the QP) repeats the last
    one exactly; those steps are counted as copies of it instead of being solved again
    (a failing QP costs seconds) and reported as ``skipped_steps``.  ``stall_steps=0``
    solves every step.
    ``trace=True`` adds ``trace``: per-step dicts (the controller's log plus contacts,
    clearance, goal error, |u|, |u_ref| and the measured ``q``).
    """
    t0, c0 = time.perf_counter(), time.process_time()
    rng = np.random.default_rng(seed)
    robot = env.robot
    target = np.asarray(target, float).reshape(3)
    views = start_views if start_views is not None else _default_views(env)
    mapper = OnlineMapper(mapper_config or episode_mapper_config(), seed=seed)
    grid = make_grid(env, voxel=KNOWN_SPACE_VOXEL)
    fcfg = FilterConfig(velocity_scale=velocity_scale, **(filter_overrides or {}))
    ccfg = ControllerConfig(barriers=list(specs), filter_config=fcfg)
    ctrl = SplatCBFController(
        robot, ccfg, occupancy=grid, scene=SceneInfo(planes=scene_planes(env))
    )
    nominal = NominalController(env.model, robot, dt=env.control_dt, velocity_scale=velocity_scale)
    map_s = 0.0
    frames = 0

    def capture() -> None:
        nonlocal map_s, frames
        t = time.perf_counter()
        frame = env.render_rgbd()
        mapper.integrate(frame)
        grid.integrate(frame)
        ctrl.update_map(mapper.gmap, mapper.fisher_prior)
        map_s += time.perf_counter() - t
        frames += 1

    known = any(sp.name == "unknown_space" for sp in specs)
    installed = (
        mark_installation_volume(env, grid, installation_states, start_clearance) if known else []
    )
    for i, q in enumerate(views):
        env.reset(q)
        if known:  # the robot stood here: its volume is known free
            mark_start_volume(env, grid, start_clearance, boxes=i == 0)
        capture()
    home = robot.configuration("home")
    q0 = home + rng.normal(size=robot.nq) * start_noise
    env.reset(q0)
    if env.contacts() or true_clearance(env) < max(0.01, start_clearance if known else 0.0):
        env.reset(home)
    if known:
        mark_start_volume(env, grid, start_clearance, boxes=not views)
        ctrl.update_map(mapper.gmap, mapper.fisher_prior)
    ctrl.start_motion()

    hard = [b.label for b in ctrl.hard]
    h_min = {lab: np.inf for lab in hard}
    out = {
        "contact_steps": 0,
        "contact_steps_scene": 0,
        "contact_steps_self": 0,
        "contact_steps_unmapped": 0,
        "first_contact_step": -1,
        "fallback_steps": 0,
        "blocked_steps": 0,
    }
    geoms: set[str] = set()
    min_clear = np.inf
    reached = False
    err = np.inf
    rows = []
    cams = [robot.camera_pose(env.q_ref)[:3, 3].copy()]
    k = 0
    stall = 0  # consecutive braking fallbacks that left the plant's reference unchanged
    skipped = 0
    while k < steps:
        k += 1
        q = env.q_ref
        u_ref = nominal.compute(q, position=target)
        res, log = ctrl.step(q, u_ref)
        env.step(res.u)
        for lab in hard:
            h = log[f"h_{lab}"]
            if np.isfinite(h):
                h_min[lab] = min(h_min[lab], h)
        inc = dict.fromkeys(_STEP_COUNTS, 0)
        inc["fallback_steps"] = int(res.fallback)
        contacts = env.contacts()
        if known and self_filter:
            mark_body_free(robot, grid, env.q_ref, bool(contacts))
        if contacts:
            inc["contact_steps"] = 1
            if out["first_contact_step"] < 0:
                out["first_contact_step"] = k
            scene = [c for c in contacts if c.kind == "scene"]
            inc["contact_steps_scene"] = int(bool(scene))
            inc["contact_steps_self"] = int(any(c.kind == "self" for c in contacts))
            if scene and _unmapped(ctrl, np.array([c.position for c in scene]), unmapped_radius):
                inc["contact_steps_unmapped"] = 1
            for c in scene:
                rob = set(robot.links)
                geoms.add(c.geom2 if c.body1 in rob else c.geom1)
        clearance = true_clearance(env)
        min_clear = min(min_clear, clearance)
        cam = robot.camera_pose(env.q_ref)[:3, 3]
        cams.append(cam.copy())
        err = float(np.linalg.norm(cam - target))
        reached = err < goal_tolerance
        nu, nr = float(np.linalg.norm(res.u)), float(np.linalg.norm(u_ref))
        if not reached and nr > blocked_uref and nu < blocked_ratio * nr:
            inc["blocked_steps"] = 1
        for key, v in inc.items():
            out[key] += v
        if trace:
            rows.append(
                {
                    "step": k,
                    **log,
                    "contacts": len(contacts),
                    "clearance_true": clearance,
                    "goal_error": err,
                    "u_norm": nu,
                    "u_ref_norm": nr,
                    "q": env.q,
                }
            )
        if reached:
            break
        stuck = res.fallback and nu == 0.0 and np.array_equal(env.q_ref, q)
        stall = stall + 1 if stuck else 0
        if stall_steps > 0 and stall >= stall_steps:
            # The filter brakes and the reference does not move: until the map changes (the
            # next capture) every step repeats this one; count them without solving them.
            end = min((k // capture_every + 1) * capture_every, steps)
            for key, v in inc.items():
                out[key] += v * (end - k)
            skipped += end - k
            k = end
        if k % capture_every == 0 and k < steps:
            capture()
            stall = 0
    result = {
        "seed": int(seed),
        "goal": [round(float(x), 4) for x in target],
        "velocity_scale": float(velocity_scale),
        "steps": int(k),
        "reached": bool(reached),
        "frames": frames,
        "start_views": len(views),
        "installation_marked": ";".join(installed),
        "gaussians": len(mapper.gmap),
        **out,
        "contact_geoms": ";".join(sorted(geoms)),
        "min_clearance": float(min_clear),
        **{f"min_h_{lab}": float(v) for lab, v in h_min.items()},
        "final_goal_error": err,
        # the camera's path: chatter along the edge of known space shows as reversing steps
        # (metrics.reversal_share; NaN when the camera never moved two steps in a row)
        "reversal_share": reversal_share(cams),
        "camera_path_m": float(np.sum(np.linalg.norm(np.diff(cams, axis=0), axis=1))),
        "skipped_steps": skipped,
        "wall_s": round(time.perf_counter() - t0, 3),
        "cpu_s": round(time.process_time() - c0, 3),
        "map_s": round(map_s, 3),
    }
    if trace:
        result["trace"] = rows
    return result


_VIEW_CACHE: dict[tuple[str, int], list[np.ndarray]] = {}


def _default_views(env: ShelfEnv, n: int = N_START_VIEWS) -> list[np.ndarray]:
    """:func:`start_views` of the scene (computed once per scene file and ``n``)."""
    key = (str(Path(env.scene_path).resolve()), n)
    if key not in _VIEW_CACHE:
        _VIEW_CACHE[key] = start_views(env, n=n)
    return [q.copy() for q in _VIEW_CACHE[key]]


# ---------------------------------------------------------------------- batches
def run_episodes(
    scene_paths,
    n_per_scene: int,
    specs: list[BarrierSpec],
    seed: int = 0,
    velocity_scale: float = 0.3,
    width: int = 80,
    height: int = 60,
    n_views: int = N_START_VIEWS,
    progress=None,
    **episode_kw,
) -> dict:
    """``n_per_scene`` episodes on every scene; ``{"episodes": rows, "summary": ...}``.

    Per scene: the start views are computed once (:func:`start_views`, ``n_views``), the
    goals are :func:`episode_targets` with ``rng = default_rng(seed)``; episode ``i`` has
    seed ``seed * 1000 + i``.  Each row is :func:`run_episode`'s dict plus ``scene``,
    ``goal_kind`` and ``goal_geom``.  ``progress(row)`` is called after every episode.
    """
    rows = []
    for path in scene_paths:
        env = ShelfEnv(path, width=width, height=height)
        name = Path(path).stem
        views = start_views(env, n=n_views)
        goals = episode_targets(env, n_per_scene, np.random.default_rng(seed))
        for i, g in enumerate(goals):
            r = run_episode(
                env,
                specs,
                g.point,
                seed * 1000 + i,
                velocity_scale=velocity_scale,
                start_views=views,
                **episode_kw,
            )
            row = {"scene": name, "goal_kind": g.kind, "goal_geom": g.geom, **r}
            rows.append(row)
            if progress is not None:
                progress(row)
        env.close()
    return {"episodes": rows, "summary": summarize(rows)}


def summarize(rows: list[dict]) -> dict[str, dict]:
    """Per scene (and ``"all"``): episodes, episodes with contacts, contact steps, ..."""
    by: dict[str, list[dict]] = {}
    for r in rows:
        by.setdefault(r["scene"], []).append(r)
    if len(by) > 1:
        by["all"] = list(rows)
    out = {}
    for scene, rs in by.items():
        clear = np.array([r["min_clearance"] for r in rs])
        out[scene] = {
            "episodes": len(rs),
            "episodes_with_contact": sum(r["contact_steps"] > 0 for r in rs),
            "episodes_with_scene_contact": sum(r["contact_steps_scene"] > 0 for r in rs),
            "contact_steps": sum(r["contact_steps"] for r in rs),
            "contact_steps_scene": sum(r["contact_steps_scene"] for r in rs),
            "contact_steps_self": sum(r["contact_steps_self"] for r in rs),
            "contact_steps_unmapped": sum(r["contact_steps_unmapped"] for r in rs),
            "min_clearance": float(clear.min()),
            "median_min_clearance": float(np.median(clear)),
            "reached": sum(r["reached"] for r in rs),
            "fallback_steps": sum(r["fallback_steps"] for r in rs),
            "blocked_steps": sum(r["blocked_steps"] for r in rs),
            "steps": sum(r["steps"] for r in rs),
            "median_reversal_share": _nanmedian([r.get("reversal_share", np.nan) for r in rs]),
            "max_reversal_share": _nanmax([r.get("reversal_share", np.nan) for r in rs]),
            "wall_s_mean": float(np.mean([r["wall_s"] for r in rs])),
            "touched": _count_geoms(rs),
        }
    return out


def _nanmedian(x) -> float:
    x = np.asarray(x, float)
    return float(np.median(x[np.isfinite(x)])) if np.isfinite(x).any() else float("nan")


def _nanmax(x) -> float:
    x = np.asarray(x, float)
    return float(np.max(x[np.isfinite(x)])) if np.isfinite(x).any() else float("nan")


def _count_geoms(rows: list[dict]) -> dict[str, int]:
    """Episodes that touched each scene geom."""
    c: dict[str, int] = {}
    for r in rows:
        for g in filter(None, r["contact_geoms"].split(";")):
            c[g] = c.get(g, 0) + 1
    return dict(sorted(c.items(), key=lambda kv: -kv[1]))


def format_table(summary: dict[str, dict]) -> str:
    """A markdown table of :func:`summarize`'s output."""
    head = (
        "| scene | episodes | with contact | contact steps (scene/self) | unmapped | "
        "min clearance [m] | median min clearance [m] | reached | blocked | fallback | "
        "reversing (median / max) | s/episode |"
    )
    lines = [head, "|" + "---|" * 12]
    for scene, s in summary.items():
        lines.append(
            f"| {scene} | {s['episodes']} | {s['episodes_with_contact']} | "
            f"{s['contact_steps']} ({s['contact_steps_scene']}/{s['contact_steps_self']}) | "
            f"{s['contact_steps_unmapped']} | {s['min_clearance']:.3f} | "
            f"{s['median_min_clearance']:.3f} | {s['reached']} | {s['blocked_steps']} | "
            f"{s['fallback_steps']} | {s['median_reversal_share']:.1%} / "
            f"{s['max_reversal_share']:.1%} | {s['wall_s_mean']:.1f} |"
        )
    return "\n".join(lines)


def specs_of(
    names: str, unknown_mode: str | None = None, nearest_k: int | None = None
) -> list[BarrierSpec]:
    """Barrier specs of a comma-separated name list, with the controllers' default
    parameters (:data:`~kinova_splat.cbf.registry.SAFETY_ONLY`); ``unknown_mode``: the
    ``mode`` of the ``unknown_space`` row and ``nearest_k`` its cubes per sphere (either
    replaces the default row's parameters; ``nearest_k`` alone means ``mode="nearest"``)."""
    defaults = {sp.name: dict(sp.params) for sp in SAFETY_ONLY}
    specs = [BarrierSpec(n, dict(defaults.get(n, {}))) for n in names.split(",") if n]
    if unknown_mode is None and nearest_k is None:
        return specs
    params: dict = {"mode": unknown_mode} if unknown_mode is not None else {"mode": "nearest"}
    if nearest_k is not None:
        params["nearest_k"] = int(nearest_k)
    return [BarrierSpec(s.name, dict(params)) if s.name == "unknown_space" else s for s in specs]


def protocol_filter_overrides() -> dict:
    """The fields of the shelf protocol's filter (``ShelfConfig().filter``) that differ from
    :class:`FilterConfig`'s defaults, less ``velocity_scale`` (the suites set it)."""
    proto, base = ShelfConfig().filter, FilterConfig()
    return {
        f.name: getattr(proto, f.name)
        for f in fields(FilterConfig)
        if f.name != "velocity_scale" and getattr(proto, f.name) != getattr(base, f.name)
    }


def main(argv=None) -> None:
    p = argparse.ArgumentParser(
        prog="python -m kinova_splat.experiments.episodes",
        description="Filtered episodes over an online map on test scenes (JSON lines out).",
    )
    p.add_argument("scenes", nargs="+", help="scene MJCF files")
    p.add_argument("--n", type=int, default=25, help="episodes per scene")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--velocity-scale", type=float, default=0.3)
    p.add_argument("--steps", type=int, default=200)
    p.add_argument("--capture-every", type=int, default=25)
    p.add_argument("--views", type=int, default=N_START_VIEWS, help="start views per scene")
    p.add_argument("--barriers", default=",".join(HARD_SPECS), help="comma-separated names")
    p.add_argument(
        "--unknown-mode",
        default=None,
        help="mode of the unknown_space row (composite, per_sphere, nearest; default: the "
        "controllers' default row)",
    )
    p.add_argument(
        "--unknown-k",
        type=int,
        default=None,
        help="nearest_k of the unknown_space row (cubes per sphere; implies mode nearest; "
        "with --unknown-mode alone: 1)",
    )
    p.add_argument(
        "--protocol-filter",
        action="store_true",
        help="the shelf protocol's filter (ShelfConfig.filter: soft trust, command-unit slack) "
        "instead of FilterConfig's defaults; --velocity-scale still sets the speed",
    )
    p.add_argument("--out", type=Path, help="JSON lines file (one row per episode)")
    a = p.parse_args(argv)
    specs = specs_of(a.barriers, a.unknown_mode, a.unknown_k)
    fh = a.out.open("w") if a.out else None

    def progress(row: dict) -> None:
        print(
            f"{row['scene']} seed {row['seed']} {row['goal_kind']:7s} {row['goal_geom']:14s} "
            f"contacts {row['contact_steps']:3d} clear {row['min_clearance']:+.3f} "
            f"steps {row['steps']} {row['wall_s']:.1f}s {row['contact_geoms']}",
            flush=True,
        )
        if fh:
            fh.write(json.dumps(row) + "\n")
            fh.flush()

    res = run_episodes(
        a.scenes,
        a.n,
        specs,
        seed=a.seed,
        velocity_scale=a.velocity_scale,
        steps=a.steps,
        capture_every=a.capture_every,
        n_views=a.views,
        progress=progress,
        filter_overrides=protocol_filter_overrides() if a.protocol_filter else None,
    )
    if fh:
        fh.close()
    print(format_table(res["summary"]))


if __name__ == "__main__":
    main()
