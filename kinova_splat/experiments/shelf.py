"""The shelf comparison protocol (the paper's Kinova evaluation), one run at a time.

One run = (scene, selector, controller, seed):

1. **Initial map**: the arm captures wrist frames from ``n_start_views`` start views
   derived from the robot and the scene (:func:`~kinova_splat.experiments.start_views.start_views`:
   views of the space between the robot's shoulder and the scene's target and of the shell
   of ``start_view_shell`` m around the robot at ``home``, nothing written for one shelf),
   integrated by the :class:`~kinova_splat.splat.mapping.OnlineMapper`
   and the :class:`~kinova_splat.splat.mapping.occupancy.OccupancyGrid`.  With the
   ``unknown_space`` barrier (a default hard row) the grid spans the robot's reach
   (:func:`workspace_box`) and knows the robot's volume at every start view
   (:func:`mark_start_volume`); everything no frame has seen free is an obstacle, so a
   motion whose way is unseen stops short (``blocked`` steps) until frames open it.
2. **Planning iterations** (``iterations``): candidate views are sampled around the
   target region, solved to joint configurations (camera IK), approached in a kinematic
   rollout of the hard filter over the current map (:func:`approach_rollout`; the
   candidate is where the rollout ends, so it has a feasible filtered approach), and kept
   if free of self-collision, with a margin in the current map and in known-free space
   (:func:`generate_candidates`); the selector picks ``views_per_iteration`` of them.
   The arm moves to each under the chosen controller — ``safety_only`` (every hard
   barrier) or ``splat_cbf`` (the same plus the soft perception row) — from a mink
   nominal command toward the view's camera pose, capturing ``transit_frames`` frames on
   the way and one at the end (so up to 9 frames per iteration with the defaults); each
   frame updates the map at once.  A motion ends when the camera is within tolerance of
   its goal, when its budget runs out (:func:`motion_budget`: ``motion_time_base +
   d / motion_speed`` seconds for a goal ``d`` m away, at most ``max_steps_per_view``
   control steps) or after ``stall_steps`` blocked steps in a row.
3. **Task pose**: the run ends with a motion to a view of the target object from
   ``task_standoff`` m (at most ``max_steps_task`` control steps; ``time_to_task_s`` is
   its duration when the camera gets within ``goal_tolerance``).
4. **Evaluation** after every iteration and at the end, on ``heldout_views`` fixed
   external cameras no selector may use (:mod:`kinova_splat.experiments.evaluation`):
   PSNR, SSIM, depth RMSE; plus the minimum environment barrier against the map, the
   minimum true clearance (MuJoCo geom distances), simulator contacts, QP solve times.

Both controllers get the same goals, observation budget, motion limits and mapping
settings; only the perception row differs.  The per-step log and the per-iteration
quality are returned as lists of dicts (the comparison writes them to CSV).
"""

from __future__ import annotations

import itertools
import logging
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from kinova_splat.cbf.filter import FilterConfig
from kinova_splat.cbf.interface import StepContext
from kinova_splat.cbf.nominal import NominalController
from kinova_splat.cbf.registry import DEFAULT_BARRIERS, BarrierSpec, SceneInfo, default_specs
from kinova_splat.cbf.splat_cbf import ControllerConfig, SplatCBFController
from kinova_splat.errors import UnknownNameError
from kinova_splat.experiments.evaluation import (
    evaluate_map,
    ground_truth_views,
    heldout_cameras,
    true_clearance,
)
from kinova_splat.experiments.region import candidate_region
from kinova_splat.experiments.start_views import start_views
from kinova_splat.metrics import path_extent, reversal_share
from kinova_splat.nbv import (
    SelectionContext,
    ViewCandidate,
    look_at_pose,
    make_selector,
    sample_view_poses,
)
from kinova_splat.nbv.candidates import solve_camera_ik
from kinova_splat.sim.shelf_env import DEFAULT_SCENE, ShelfEnv
from kinova_splat.splat.mapping import MapperConfig, OnlineMapper
from kinova_splat.splat.mapping.occupancy import OccupancyGrid

log = logging.getLogger(__name__)

CONTROLLERS = tuple(DEFAULT_BARRIERS)  # ("safety_only", "splat_cbf")
# the robot configurations whose volume is known free where the scene keeps them clear
# (mark_installation_volume; docs/protocol.md, "The installation volume")
INSTALLATION_STATES = ("vertical",)
KNOWN_SPACE_VOXEL = 0.02  # [m] occupancy voxel when the unknown-space row is on

_START_VIEW_CACHE: dict[tuple, list[np.ndarray]] = {}


def derived_start_views(env: ShelfEnv, cfg: ShelfConfig) -> list[np.ndarray]:
    """:func:`~kinova_splat.experiments.start_views.start_views` of ``env`` with the
    protocol's ``n_start_views``, ``start_view_shell`` and ``start_view_candidates`` (rule
    seed 0), cached per scene file so every run of a grid starts alike."""
    n, shell, most = cfg.n_start_views, cfg.start_view_shell, cfg.start_view_candidates
    key = (str(Path(env.scene_path).resolve()), int(n), float(shell), int(most))
    if key not in _START_VIEW_CACHE:
        _START_VIEW_CACHE[key] = start_views(env, n=n, robot_shell=shell, max_candidates=most)
    return [q.copy() for q in _START_VIEW_CACHE[key]]


@dataclass
class ShelfConfig:
    scene: str = str(DEFAULT_SCENE)
    width: int = 160  # wrist camera [px]
    height: int = 120
    iterations: int = 3
    views_per_iteration: int = 3
    transit_frames: int = 2
    n_candidates: int = 16  # (24 before: the default compare must fit 15 min on 2 cores)
    # motion budget by path length and time: a motion toward a goal d metres away may take
    # motion_time_base + d / motion_speed seconds (never more than the step caps below)
    motion_time_base: float = 1.0  # [s]
    motion_speed: float = 0.1  # [m/s] the slowest mean camera speed a motion is granted
    max_steps_per_view: int = 400  # cap [control steps] of a view motion (control_dt 0.02 s)
    max_steps_task: int = 500  # cap [control steps] of the final motion to the task pose
    goal_tolerance: float = 0.03  # [m] camera position error that ends a motion
    task_standoff: float = 0.3  # [m] camera–target distance of the final task pose
    heldout_views: int = 6
    # look-at region of the candidates [m]; None: from the scene (candidate_region)
    region_lower: tuple | None = None
    region_upper: tuple | None = None
    view_distance: tuple = (0.28, 0.45)  # [m] candidate camera–look-at distance
    candidate_margin: float = 0.03  # [m] min environment / self-collision h of a candidate
    n_start_views: int = 6  # start frames of the initial map (derived: start_views.py)
    # the start views' region of interest also holds the shell of this width [m] around the
    # robot at home (the space its first motions move into; 0: the shoulder–target capsule
    # only), and a cramped scene draws up to start_view_candidates poses (start_views.py)
    start_view_shell: float = 0.15
    start_view_candidates: int = 200
    # the robot's own volume at each start configuration, inflated by this clearance [m], is
    # known free (the scene contract of docs/scenes.md, "Known space": checked at start)
    start_clearance: float = 0.06
    # with the unknown-space row: named robot configurations (robots/*/robot.toml,
    # [configurations]) whose volume, inflated by start_clearance, is known free too, as a
    # start configuration's is: the posture the robot's installation keeps clear (Kinova's
    # zero, the arm upright).  A scene where it has less than start_clearance of clearance
    # does not get it (logged, ``installation_marked`` in results.jsonl): docs/protocol.md,
    # "The installation volume"
    installation_states: tuple = INSTALLATION_STATES
    # with the unknown-space row: the joint-linear path from each marked installation state
    # to home is marked too (the robot came to home from its installation posture, its body
    # sweeping that volume), each sampled state under the same clearance rule; a path with
    # a state below start_clearance is not marked (logged)
    installation_path: bool = False
    # with the unknown-space row: a wrist frame is integrated into the occupancy grid (not
    # the Gaussian map) every grid_every control steps of a motion, so the known-free space
    # grows as the camera moves (0: only at the captures)
    grid_every: int = 5
    # with the unknown-space row: the voxels the robot's spheres occupy become known free
    # at every control step without a contact (the self-filter, mark_body_free)
    self_filter: bool = True
    # a motion ends early after this many consecutive blocked steps (0: never)
    stall_steps: int = 40
    # with the unknown-space row: a motion that ends short, held by unknown space, is
    # retried after a look-at view of the space that held it (look_at_views), at most
    # look_attempts times per motion, for both controllers alike; look_radius [m]: the
    # unknown voxels scored around each blocking point.  Off by default: on the default
    # shelf no look-at view was reachable (docs/protocol.md, "Look-at views")
    look_attempts: int = 0
    look_radius: float = 0.15
    look_joints: int = 3  # the joints a look-at view moves (the last ones: the wrist)
    # candidates from a filtered approach: each sampled view is approached in a kinematic
    # rollout of the hard filter over the current map (q += u*dt, no frames); the candidate
    # is where the rollout ends (so every candidate has a feasible filtered approach)
    approach_rollout: bool = True
    rollout_steps: int = 100  # at most (and at most the motion's budget)
    # the controller the goal plan's candidate checks and rollouts use (its hard rows)
    planner: str = "safety_only"
    slack_mode: str = "adaptive"
    xi_fixed: float = 10.0
    mapper: MapperConfig = field(default_factory=MapperConfig)
    # the soft rows' trust region is on (docs/protocol.md, "The soft row's two-cycle") and
    # their slack is priced in command units ("The stiff soft row"), which replaced the
    # command-rate weight of 3 ("Where Splat-CBF reverses"); the paper preset turns both off
    filter: FilterConfig = field(
        default_factory=lambda: FilterConfig(soft_trust=True, soft_scale="command")
    )
    # the barriers of each controller (name -> list of barrier specs; the QP's row order)
    barriers: dict[str, list[BarrierSpec]] = field(
        default_factory=lambda: {name: default_specs(name) for name in DEFAULT_BARRIERS}
    )

    def to_dict(self) -> dict:
        """Plain dict for ``config.json`` and the report; the scene path is written
        relative to the working directory when it lies below it (portable reports)."""
        d = asdict(self)
        d["scene"] = _portable_path(self.scene)
        return d


def _portable_path(path: str | Path) -> str:
    p = Path(path).resolve()
    try:
        return str(p.relative_to(Path.cwd().resolve()))
    except ValueError:
        return str(path)


def scene_planes(env: ShelfEnv) -> list[tuple[np.ndarray, float]]:
    """(normal, offset) of every plane geom of the scene: known geometry (e.g. the floor)."""
    import mujoco

    m, d = env.model, env.data
    mujoco.mj_kinematics(m, d)
    out = []
    for g in env.scene_geoms:
        if m.geom_type[g] == mujoco.mjtGeom.mjGEOM_PLANE:
            n = d.geom_xmat[g].reshape(3, 3)[:, 2].copy()
            out.append((n, float(n @ d.geom_xpos[g])))
    return out


def mark_start_volume(
    env: ShelfEnv, grid, start_clearance: float, boxes: bool = True, required: bool = True
) -> float:
    """Mark known free in ``grid``: the robot's volume at its current (start) configuration,
    its spheres inflated by ``start_clearance``, and (``boxes``) the scene's declared
    ``known_free`` boxes (docs/scenes.md, "Known space").  Returns the configuration's true
    clearance [m] (at most ``start_clearance + 0.05``).

    The inflation is a precondition of the scene (the start pose has that much clearance);
    a configuration that violates it raises :class:`SceneFormatError`, or with ``required``
    False marks nothing (the boxes neither) and returns its clearance.
    """
    from kinova_splat.errors import SceneFormatError
    from kinova_splat.sim.known_space import known_free_boxes

    robot = env.robot
    clearance = true_clearance(env, distmax=start_clearance + 0.05)
    if clearance < start_clearance:
        if not required:
            return clearance
        raise SceneFormatError(
            f"{Path(env.scene_path).name}: the robot's start configuration has "
            f"{clearance:.3f} m of clearance, less than start_clearance = {start_clearance} m "
            "(docs/scenes.md, 'Known space')"
        )
    robot.update(env.q_ref)
    grid.mark_free_spheres(robot.sphere_centers(), robot.spheres.radius + start_clearance)
    if boxes:
        for c, half, R in known_free_boxes(env.model):
            grid.mark_free_box(c, half, R)
    return clearance


def mark_installation_volume(
    env: ShelfEnv, grid, names, start_clearance: float, path_to: np.ndarray | None = None
) -> list[str]:
    """Mark known free the robot's volume at each named configuration in ``names``
    (``robot.toml``'s ``[configurations]``), its spheres inflated by ``start_clearance``:
    the postures the robot's installation keeps clear, under the start volume's rule
    (:func:`mark_start_volume`, without the scene's boxes).  A posture with less than
    ``start_clearance`` of true clearance in this scene is skipped with a logged warning
    (the installation does not keep it clear: an overhang above the mount).  Returns the
    names marked; leaves the robot at the last configuration tried."""
    marked = []
    for name in names:
        env.reset(env.robot.configuration(name))
        clearance = mark_start_volume(env, grid, start_clearance, boxes=False, required=False)
        if clearance < start_clearance:
            log.warning(
                "%s: installation state %r has %.3f m of clearance (< start_clearance "
                "%.3f m): its volume is not marked known free",
                Path(env.scene_path).name,
                name,
                clearance,
                start_clearance,
            )
            continue
        marked.append(str(name))
        if path_to is not None and _mark_joint_path(
            env, grid, env.robot.configuration(name), np.asarray(path_to, float), start_clearance
        ):
            marked.append(f"{name}->path")
    return marked


def _mark_joint_path(env: ShelfEnv, grid, qa, qb, start_clearance: float) -> bool:
    """Mark the inflated volume of the joint-linear path ``qa`` → ``qb``, sampled so that
    no sphere moves more than ``start_clearance / 2`` between samples (the inflated
    spheres of neighbours overlap: a continuous swept volume).  Every sample must have
    ``start_clearance`` of true clearance, else nothing is marked (logged) and False."""
    robot = env.robot
    # the longest sphere path, from a dense probe of the straight joint path
    probe = [robot.sphere_centers(qa + t * (qb - qa)).copy() for t in np.linspace(0, 1, 65)]
    length = float(np.linalg.norm(np.diff(np.array(probe), axis=0), axis=2).sum(axis=0).max())
    n = max(2, int(np.ceil(length / (0.5 * start_clearance))) + 1)
    states = [qa + t * (qb - qa) for t in np.linspace(0.0, 1.0, n)]
    for q in states:
        env.reset(q)
        c = true_clearance(env, distmax=start_clearance + 0.05)
        if c < start_clearance:
            log.warning(
                "%s: the installation path has a state with %.3f m of clearance (< %.3f m): "
                "not marked known free",
                Path(env.scene_path).name,
                c,
                start_clearance,
            )
            return False
    for q in states:
        robot.update(q)
        grid.mark_free_spheres(robot.sphere_centers(), robot.spheres.radius + start_clearance)
    return True


def mark_body_free(robot, grid, q, in_contact: bool) -> int:
    """The self-filter: mark known free in ``grid`` the voxels the robot's collision
    spheres occupy at ``q`` (whole voxel cubes inside a sphere, ``cover="inside"``; no
    inflation), as a robot's depth self-filter removes its own body from the map.

    Why it cannot free an obstacle: the spheres cover the body, and the body overlaps no
    geometry unless it touches it; a step with a contact (``in_contact``) marks nothing
    and returns −1.  Called at every control step, it keeps the swept volume free whatever
    later frames say about it (a frame that sees the arm's own links, ray ends on the
    body); at the start configuration :func:`mark_start_volume` does the same with an
    inflation the scene guarantees.  Returns the number of voxels the spheres cover."""
    if in_contact:
        return -1
    robot.update(q)
    return grid.mark_free_spheres(robot.sphere_centers(), robot.spheres.radius)


def workspace_box(env: ShelfEnv, n: int = 256, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """(lower, upper) [3] of the box the robot can reach: its base ± the largest distance of
    a collision sphere's surface from the base over ``n`` seeded random configurations (+5 %),
    cut below at the lowest horizontal scene plane (the floor).  Derived from the robot and
    the scene, it bounds the occupancy grid (nothing outside it can be touched)."""
    robot = env.robot
    rng = np.random.default_rng(seed)
    base = robot.T_world_base[:3, 3]
    reach = 0.0
    for _ in range(n):
        robot.update(robot.random_configuration(rng))
        d = np.linalg.norm(robot.sphere_centers() - base, axis=1) + robot.spheres.radius
        reach = max(reach, float(d.max()))
    robot.update(env.q_ref)
    reach *= 1.05
    lower, upper = base - reach, base + reach
    floors = [off for n_, off in scene_planes(env) if n_[2] > 0.99]
    if floors:
        lower[2] = max(lower[2], min(floors) - 0.05)
    return lower, upper


def quick_config(scene: str | Path = DEFAULT_SCENE) -> ShelfConfig:
    """Smoke size: one iteration, 80×60 images, fewer candidates and held-out views."""
    cfg = ShelfConfig(
        scene=str(scene),
        width=80,
        height=60,
        iterations=1,
        n_candidates=8,
        max_steps_per_view=150,
        max_steps_task=200,
        heldout_views=3,
    )
    cfg.mapper.fisher_resolution = (40, 30)
    return cfg


_ROLLOUTS = itertools.count(1 << 40)  # motion ids of approach rollouts (never a run's)


def approach_rollout(filt, nominal, robot, q0, T_goal, max_steps: int, tol: float, stall=10):
    """Kinematic rollout of the filtered approach toward the camera pose ``T_goal``:
    ``q ← q + u·dt`` with ``u`` the filter's command for the nominal's, until the camera is
    within ``tol`` [m], ``max_steps`` steps, or ``stall`` steps without 1 mm of progress.
    Returns (final q, final camera position error [m], reached)."""
    q = np.array(q0, float)
    errs: list[float] = []
    motion = next(_ROLLOUTS)  # each rollout is a motion of its own (the rate weight's reset)
    for k in range(max_steps):
        u_ref = nominal.compute(q, position=T_goal[:3, 3], rotation=T_goal[:3, :3])
        res = filt.solve(q, u_ref, motion=motion)
        q = robot.check_q(q + res.u * filt.config.dt)
        robot.update(q)
        err = float(np.linalg.norm(robot.camera_pose(q)[:3, 3] - T_goal[:3, 3]))
        errs.append(err)
        if err < tol:
            return q, err, True
        if k >= stall and errs[k - stall] - err < 1e-3:
            break
    return q, (errs[-1] if errs else float("inf")), False


def _distinct(T_a: np.ndarray, T_b: np.ndarray, dist: float, angle: float = 0.17) -> bool:
    """Two camera poses differ by more than ``dist`` [m] or ``angle`` [rad] of optical axis."""
    cos = float(np.clip(T_a[:3, 2] @ T_b[:3, 2], -1.0, 1.0))
    return bool(np.linalg.norm(T_a[:3, 3] - T_b[:3, 3]) > dist or np.arccos(cos) > angle)


def generate_candidates(
    env: ShelfEnv,
    controller: SplatCBFController,
    rng,
    cfg: ShelfConfig,
    q_now,
    rollout: tuple | None = None,
):
    """Reachable, collision-free candidate views (see the module docstring).

    ``rollout`` = (hard filter, nominal) enables :func:`approach_rollout` candidates
    (``cfg.approach_rollout``): the candidate is the end of the filtered approach toward
    the sampled view, kept when its camera pose differs from the current one."""
    robot = env.robot
    lo, hi = candidate_region(env)
    lo = lo if cfg.region_lower is None else np.asarray(cfg.region_lower, float)
    hi = hi if cfg.region_upper is None else np.asarray(cfg.region_upper, float)
    # views look into the region from the robot's side: the approach direction is the
    # horizontal direction from the robot's base to the region's centre
    away = 0.5 * (lo + hi) - robot.T_world_base[:3, 3]
    away[2] = 0.0
    approach = away / np.linalg.norm(away) if np.linalg.norm(away) > 1e-6 else (1.0, 0.0, 0.0)
    poses = sample_view_poses(
        rng,
        cfg.n_candidates * (6 if rollout is not None else 3),  # rollouts drop repeats
        lo,
        hi,
        approach=approach,
        d_min=cfg.view_distance[0],
        d_max=cfg.view_distance[1],
    )
    seeds = [q_now, robot.configuration("home")]
    barriers = [b for b in controller.filter.barriers if b.candidate_check]
    out: list[ViewCandidate] = []
    unseen: list[tuple[float, ViewCandidate]] = []  # fail only the unknown-space check
    T_now = robot.camera_pose(q_now)
    for T, target in poses:
        if len(out) >= cfg.n_candidates:
            break
        q = solve_camera_ik(robot, T, seeds)
        if q is None:
            continue
        info: dict = {}
        if rollout is not None:
            filt, nominal = rollout
            d = float(np.linalg.norm(T[:3, 3] - T_now[:3, 3]))
            steps = min(cfg.rollout_steps, motion_budget(cfg, d, "view"))
            q, err, reached = approach_rollout(
                filt, nominal, robot, q_now, T, steps, cfg.goal_tolerance
            )
            T_end = robot.camera_pose(q)
            if not _distinct(T_end, T_now, cfg.goal_tolerance) or any(
                not _distinct(T_end, c.camera.T_world_cam, cfg.goal_tolerance) for c in out
            ):
                continue  # the approach goes nowhere new
            info = {"rollout_error": err, "rollout_reached": reached}
        ctx = StepContext.at(robot, q, world=controller.world)
        hmin = {}
        for b in barriers:
            h = b.compute(ctx).live_h()
            hmin[b.label] = float(h.min()) if h.size else float("inf")
        margin = {"unknown_space": 0.0} if rollout is not None else {}
        failed = {k for k, v in hmin.items() if not v > margin.get(k, cfg.candidate_margin)}
        if failed and failed != {"unknown_space"}:
            continue
        cam = env.wrist_camera()
        cam.T_world_cam = robot.camera_pose(q)
        cand = ViewCandidate(q, cam, np.asarray(target), {"h": hmin, "known": not failed, **info})
        if failed:
            unseen.append((hmin["unknown_space"], cand))
        else:
            out.append(cand)
    # too few views in known-free space: complete the set with the views the unknown space
    # blocks least (the motion toward them stops where the known space ends, and the frames
    # on the way open it); flagged info["known"] = False
    unseen.sort(key=lambda t: -t[0])
    need = max(cfg.views_per_iteration - len(out), 0)
    out += [c for _, c in unseen[:need]]
    robot.update(env.q_ref)
    return out


def blocking_space(controller: SplatCBFController, robot, q, n_spheres: int = 3):
    """Where the known space holds the arm at ``q``: the nearest boundary cell of the
    unknown region to each of the ``n_spheres`` moving spheres with the smallest
    unknown-space clearance ([k, 3] points; empty without the row or its grid)."""
    from kinova_splat.cbf.barriers.unknown_space import UnknownSpaceBarrier, UnknownSpaceInfo

    bar = next((b for b in controller.hard if isinstance(b, UnknownSpaceBarrier)), None)
    grid = controller.world.occupancy
    if bar is None or grid is None:
        return np.zeros((0, 3))
    info = bar.compute(StepContext.at(robot, q, world=controller.world)).info
    if (
        bar.cells is None
        or not isinstance(info, UnknownSpaceInfo)
        or not np.isfinite(info.per_sphere_min).any()
    ):
        return np.zeros((0, 3))
    sm = info.per_sphere_min
    order = np.argsort(sm)[: max(1, n_spheres)]
    order = order[np.isfinite(sm[order])]
    P = robot.sphere_centers()[bar._moving][order]
    _, c = bar.cells.nearest(P)
    return np.asarray(c, float).reshape(-1, 3)


def look_at_views(
    env: ShelfEnv,
    controller: SplatCBFController,
    rng,
    cfg: ShelfConfig,
    q_now,
    points,
    rollout: tuple | None,
    n: int = 48,
):
    """Views of the unknown space around ``points`` [k, 3] that the arm can reach now
    through known space, best first (issue 27, "goals that grow known space").

    The space that holds an arm is usually beside or behind its camera (around the upper
    arm and the elbow), and every view that needs the arm to move is held by the same
    space.  So the candidates keep the arm where it is and move only its last
    ``cfg.look_joints`` joints (the wrist: it sweeps the least volume): ``n`` seeded
    configurations uniform within those joints' limits (±π for continuous ones), each
    approached in the hard filter's kinematic rollout (so each view is where a filtered
    approach ends), scored by the occupancy information the view holds about the voxels
    within ``look_radius`` of the points (:func:`~kinova_splat.splat.info.occupancy_gain.
    occupancy_gain`, occlusion marched in the grid).  Views that hold less than one
    voxel's worth (ln 2 nats) are dropped.  Returns ``[(score, q, T_world_cam)]``."""
    from kinova_splat.camera import intrinsics_from_fovy
    from kinova_splat.splat.info.occupancy_gain import Visibility, occupancy_gain, swept_voxels

    robot, grid = env.robot, controller.world.occupancy
    pts = np.asarray(points, float).reshape(-1, 3)
    if grid is None or len(pts) == 0:
        return []
    mask = swept_voxels(grid, pts, np.full(len(pts), cfg.look_radius), 0.0)
    if len(mask) == 0:
        return []
    cam = env.wrist_camera()
    W, H = 40, 30
    fovy = 2.0 * np.degrees(np.arctan(cam.height / (2.0 * cam.K[1, 1])))
    vis = Visibility(intrinsics_from_fovy(fovy, W, H), W, H, edge=0.02)
    q0 = np.asarray(q_now, float)
    joints = np.arange(robot.nq - cfg.look_joints, robot.nq)
    lo = np.where(robot.limited[joints], robot.q_lower[joints], q0[joints] - np.pi)
    hi = np.where(robot.limited[joints], robot.q_upper[joints], q0[joints] + np.pi)
    T_now = robot.camera_pose(q0)
    out = []
    for _ in range(n):
        q = q0.copy()
        q[joints] = rng.uniform(lo, hi)
        T = robot.camera_pose(q)
        if rollout is not None:
            filt, nominal = rollout
            d = float(np.linalg.norm(T[:3, 3] - T_now[:3, 3]))
            steps = min(cfg.rollout_steps, motion_budget(cfg, d, "view"))
            q, _, _ = approach_rollout(filt, nominal, robot, q0, T, steps, cfg.goal_tolerance)
        T_end = robot.camera_pose(q)
        score = occupancy_gain(mask, T_end, vis, grid).value
        if score > np.log(2.0):
            out.append((score, q, T_end))
    robot.update(env.q_ref)
    out.sort(key=lambda t: -t[0])
    return out


def task_pose(env: ShelfEnv, standoff: float) -> np.ndarray:
    """The camera pose of the final task motion: looking at the scene's target from
    ``standoff`` m on the robot's side (along the horizontal direction from the robot's
    base to the target) and 5 cm above it."""
    target = np.asarray(env.target, float)
    toward = target - env.robot.T_world_base[:3, 3]
    toward[2] = 0.0
    n = float(np.linalg.norm(toward))
    toward = toward / n if n > 1e-6 else np.array([1.0, 0.0, 0.0])
    return look_at_pose(target - standoff * toward + np.array([0.0, 0.0, 0.05]), target)


def motion_budget(cfg: ShelfConfig, distance: float, phase: str) -> int:
    """Control steps granted to a motion whose goal is ``distance`` m away: the time
    ``motion_time_base + distance / motion_speed`` at the control period (0.02 s), capped at
    ``max_steps_task`` (task pose) or ``max_steps_per_view`` (views)."""
    cap = cfg.max_steps_task if phase == "task" else cfg.max_steps_per_view
    seconds = cfg.motion_time_base + max(float(distance), 0.0) / cfg.motion_speed
    return int(min(cap, max(1, np.ceil(seconds / CONTROL_DT))))


CONTROL_DT = 0.02  # [s] the control period of ShelfEnv (checked in ShelfRun)


@dataclass
class GoalPlan:
    """The goal sequence of one (scene, selector, seed), the same for every controller.

    Pairing.  Candidate views depend on the arm's state and on the map, so two controllers
    that selected their own views would, after the first iteration, be sent to different
    goals and the comparison would mix the selector's luck with the controller.  The plan
    fixes the goals from a *common map*: the start-view map, then, after each iteration,
    the frames an ideal execution takes at the selected views (teleported, no motion),
    with the candidates' filtered approach rollouts over that map (:func:`plan_goals`).
    Every controller of the (selector, seed) then visits the same goals in the same order
    with the same frame budget; only how it moves (and what it sees on the way) differs.
    Fixing goals from a common map was chosen over replaying one controller's goals so
    that neither controller's map decides the other's goals (symmetric pairs).
    """

    goals: list[list[np.ndarray]]  # per iteration: the camera poses [4, 4] to visit
    candidates: list[list[np.ndarray]]  # per iteration: every candidate's camera pose
    unseen: int = 0  # goals selected outside known-free space (no feasible approach found)
    prior_time_s: float = 0.0  # FisherRF's prior recomputations while planning
    wall_s: float = 0.0

    def to_dict(self) -> dict:
        return {
            "goals": [[np.asarray(T).tolist() for T in it] for it in self.goals],
            "candidates": [[np.asarray(T).tolist() for T in it] for it in self.candidates],
            "unseen": int(self.unseen),
            "prior_time_s": float(self.prior_time_s),
            "wall_s": float(self.wall_s),
        }

    @classmethod
    def from_dict(cls, d: dict) -> GoalPlan:
        return cls(
            [[np.asarray(T, float) for T in it] for it in d["goals"]],
            [[np.asarray(T, float) for T in it] for it in d.get("candidates", [])],
            int(d.get("unseen", 0)),
            float(d.get("prior_time_s", 0.0)),
            float(d.get("wall_s", 0.0)),
        )

    @property
    def n_goals(self) -> int:
        return sum(len(it) for it in self.goals)


_PLAN_CACHE: dict[str, GoalPlan] = {}


def _plan_key(selector: str, seed: int, cfg: ShelfConfig) -> str:
    import json

    from kinova_splat.config import fields_dict

    # the plan does not depend on the slack weight or on the other controllers' rows
    d = fields_dict(cfg)
    for k in ("slack_mode", "xi_fixed"):
        d.pop(k, None)
    d["barriers"] = {cfg.planner: d.get("barriers", {}).get(cfg.planner)}
    return json.dumps([selector, int(seed), d], sort_keys=True, default=str)


def plan_goals(selector: str, seed: int, cfg: ShelfConfig | None = None) -> GoalPlan:
    """The :class:`GoalPlan` of (scene, ``selector``, ``seed``) under ``cfg`` (cached per
    process: the controllers of a pair that run here plan once)."""
    cfg = cfg or ShelfConfig()
    key = _plan_key(selector, seed, cfg)
    if key not in _PLAN_CACHE:
        _PLAN_CACHE[key] = ShelfRun(selector, cfg.planner, seed, cfg).plan()
    return _PLAN_CACHE[key]


PATH_RADIUS = 0.25  # [m] Gaussians this near a motion's start–goal segment are "along its path"


def _near_segment(points: np.ndarray, a: np.ndarray, b: np.ndarray, r: float) -> np.ndarray:
    """Bool [N]: the points lie within ``r`` of the segment ``[a, b]``."""
    ab = b - a
    t = np.clip((points - a) @ ab / max(float(ab @ ab), 1e-12), 0.0, 1.0)
    return np.linalg.norm(points - (a + t[:, None] * ab), axis=1) <= r


class ShelfRun:
    """One (selector, controller, seed) run of the protocol; :meth:`run` returns its row."""

    def __init__(
        self, selector: str, controller: str, seed: int, config: ShelfConfig | None = None
    ):
        self.cfg = config or ShelfConfig()
        if controller not in self.cfg.barriers:
            raise UnknownNameError(
                f"unknown controller {controller!r}; available: {list(self.cfg.barriers)}"
            )
        self.selector_name, self.controller_name, self.seed = selector, controller, int(seed)
        self.rng = np.random.default_rng(seed)
        cfg = self.cfg
        self.env = ShelfEnv(cfg.scene, width=cfg.width, height=cfg.height)
        if abs(self.env.control_dt - CONTROL_DT) > 1e-12:  # motion_budget assumes it
            from kinova_splat.errors import ConfigError

            raise ConfigError(f"the shelf protocol needs control_dt = {CONTROL_DT} s")
        self.robot = self.env.robot
        self.mapper = OnlineMapper(cfg.mapper, seed=seed)
        # with the unknown-space row the grid spans the robot's reach (derived from the robot
        # and the scene) and knows the robot's start volume; without it, the former grid
        self._known_space = any(s.name == "unknown_space" for s in cfg.barriers[controller])
        self.grid = (
            OccupancyGrid(*workspace_box(self.env), voxel=KNOWN_SPACE_VOXEL)
            if self._known_space
            else OccupancyGrid()
        )
        self._boxes_marked = False
        self.installation_marked: list[str] | None = None  # mark_installation_volume
        self.selector = make_selector(selector, seed=seed)
        ccfg = ControllerConfig(
            barriers=cfg.barriers[controller],
            slack_mode=cfg.slack_mode,
            xi_fixed=cfg.xi_fixed,
            filter_config=cfg.filter,
        )
        scene = SceneInfo(planes=scene_planes(self.env))
        self.ctrl = SplatCBFController(self.robot, ccfg, occupancy=self.grid, scene=scene)
        self.nominal = NominalController(self.env.model, self.robot, dt=self.env.control_dt)
        self.steps: list[dict] = []
        self.evals: list[dict] = []
        self.frames = 0
        self.grid_frames = 0  # wrist frames integrated into the occupancy grid only
        self.stalled_motions = 0  # motions ended by stall_steps blocked steps in a row
        self.info_gain = 0.0  # Σ EIG of the integrated frames against the prior before each
        self.frame_gains: list[tuple[str, float]] = []  # (tag, damped EIG) per captured frame
        self.path_gains: list[tuple[str, float]] = []  # (tag, its part along the motion's path)
        self._segment: tuple[np.ndarray, np.ndarray] | None = None  # of the current motion
        self.contact_steps = 0
        self.self_filter_skipped = 0  # steps with a contact: the self-filter marked nothing
        self.looks: list[dict] = []  # the look-at views of move_with_looks
        self.look_frames = 0
        self.look_rng = np.random.default_rng([int(seed), 27])
        self.contact_kinds = {"scene": 0, "self": 0}
        self.min_clearance = np.inf
        self.t_sim = 0.0
        self.heldout = ground_truth_views(self.env, heldout_cameras(self.env, cfg.heldout_views))
        self.q_log: list[np.ndarray] = []  # executed q per step (for the run log)
        self.candidate_poses: list[np.ndarray] = []
        self.selected_poses: list[np.ndarray] = []
        self.observers: list = []  # objects with notify(run, event, **data), e.g. a live viewer

    @property
    def known_space(self) -> bool:
        """Whether this run's controller has the unknown-space row (and so a workspace
        occupancy grid with the known-space rules)."""
        return self._known_space

    def _notify(self, event: str, **data) -> None:
        for o in self.observers:
            o.notify(self, event, **data)

    def runlog(self):
        """The run as a :class:`~kinova_splat.runlog.RunLog` (joint path, views, camera)."""
        from kinova_splat.runlog import RunLog

        t = np.array([s["t"] for s in self.steps])
        cam = self.env.wrist_camera()
        return RunLog(
            t=t,
            q=np.array(self.q_log).reshape(len(t), self.robot.nq),
            joint_names=list(self.robot.joint_names),
            executed_path=np.array(
                [[s["cam_x"], s["cam_y"], s["cam_z"]] for s in self.steps]
            ).reshape(-1, 3),
            candidate_views=np.array(self.candidate_poses).reshape(-1, 4, 4),
            selected_views=np.array(self.selected_poses).reshape(-1, 4, 4),
            camera_K=cam.K,
            camera_size=np.array([cam.width, cam.height]),
            meta={
                "selector": self.selector_name,
                "controller": self.controller_name,
                "seed": self.seed,
            },
        )

    # ------------------------------------------------------------------ pieces
    def mark_start_volume(self) -> None:
        """:func:`mark_start_volume` of the current configuration (known-free boxes once)."""
        mark_start_volume(
            self.env, self.grid, self.cfg.start_clearance, boxes=not self._boxes_marked
        )
        self._boxes_marked = True

    def _rollout(self):
        """(hard filter, nominal) of the approach rollouts, or None (``approach_rollout``)."""
        if not self.cfg.approach_rollout:
            return None
        if getattr(self, "_rollout_parts", None) is None:
            from kinova_splat.cbf.filter import SafetyFilter

            filt = SafetyFilter(self.robot, self.ctrl.hard, None, self.cfg.filter, self.ctrl.world)
            nominal = NominalController(self.env.model, self.robot, dt=self.env.control_dt)
            self._rollout_parts = (filt, nominal)
        return self._rollout_parts

    def capture(self, tag: str) -> None:
        """Render the wrist frame, record its information gain, integrate it everywhere.

        The gain is the frame's EIG over every parameter against the prior before it, with
        the damped λ of :func:`~kinova_splat.splat.info.fisher.damped_lambda` (a
        never-observed parameter weighs 10 typical observations, not FisherRF's 1/λ = 1e6,
        which made the sum a count of barely-seen Gaussians).  During a view motion the
        part of it over the Gaussians within ``PATH_RADIUS`` of the straight segment from
        the motion's start camera to its goal (the same region for every controller of a
        pair) is recorded too: the information *along the path*."""
        from kinova_splat.splat.info.fisher import damped_eig_terms

        frame = self.env.render_rgbd()
        gmap = self.mapper.gmap
        if len(gmap):
            G = damped_eig_terms(gmap, self.mapper.fisher_prior, frame.camera)
            per_gaussian = G.sum(axis=1)
            gain = float(per_gaussian.sum())
            self.info_gain += gain
            self.frame_gains.append((tag, gain))
            if self._segment is not None:
                near = _near_segment(gmap.means, *self._segment, PATH_RADIUS)
                self.path_gains.append((tag, float(per_gaussian[near].sum())))
        self.mapper.integrate(frame)
        self.grid.integrate(frame)
        self.ctrl.update_map(self.mapper.gmap, self.mapper.fisher_prior)
        self.frames += 1
        self._notify("map", gmap=self.mapper.gmap, frame=frame, tag=tag)

    def evaluate(self, iteration: int) -> dict:
        q = evaluate_map(self.mapper.gmap, self.heldout)
        row = {
            "iteration": iteration,
            "frames": self.frames,
            "gaussians": len(self.mapper.gmap),
            **q,
        }
        self.evals.append(row)
        return row

    def move_to(self, T_goal: np.ndarray, phase: str) -> bool:
        """Drive the camera toward ``T_goal`` under the controller (see the module docstring).

        Budget: :func:`motion_budget` of the start distance.  A view motion captures
        ``transit_frames`` frames when the camera has covered the fractions ``k/(n+1)`` of
        its start distance to the goal (progress ``1 − error/start error``), the ones not yet
        taken when the motion ends (reached, stalled or out of time) at its end, then the end
        frame: every view motion integrates ``transit_frames + 1`` frames whatever the
        controller.  The task motion integrates none, so it runs without the perception row
        (``perceive=False``).
        """
        cfg, env = self.cfg, self.env
        view = phase.startswith(("view", "look"))
        n_transit = cfg.transit_frames if phase.startswith("view") else 0
        cam0 = self.robot.camera_pose(env.q_ref)
        d0 = float(np.linalg.norm(cam0[:3, 3] - T_goal[:3, 3]))
        max_steps = motion_budget(cfg, d0, phase)
        fractions = [(k + 1) / (n_transit + 1) for k in range(n_transit)]
        taken = 0
        self._segment = (cam0[:3, 3].copy(), T_goal[:3, 3].copy()) if view else None
        self.ctrl.start_motion(T_goal if view else None)
        reached = False
        stalled = 0
        for k_step in range(max_steps):
            q = env.q_ref
            u_ref = self.nominal.compute(q, position=T_goal[:3, 3], rotation=T_goal[:3, :3])
            res, log = self.ctrl.step(q, u_ref, perceive=view)
            env.step(res.u)
            self.t_sim += env.control_dt
            self.q_log.append(env.q)
            contacts = env.contacts()
            self.contact_steps += bool(contacts)
            if self._known_space and cfg.self_filter:
                if mark_body_free(self.robot, self.grid, env.q_ref, bool(contacts)) < 0:
                    self.self_filter_skipped += 1
            for kind in {c.kind for c in contacts}:
                self.contact_kinds[kind] += 1
            clearance = true_clearance(env)
            self.min_clearance = min(self.min_clearance, clearance)
            cam = self.robot.camera_pose(env.q_ref)
            err = float(np.linalg.norm(cam[:3, 3] - T_goal[:3, 3]))
            self.steps.append(
                {
                    "t": round(self.t_sim, 4),
                    "phase": phase,
                    **log,
                    "contacts": len(contacts),
                    "contact_geoms": ";".join(sorted({f"{c.geom1}|{c.geom2}" for c in contacts})),
                    "clearance_true": clearance,
                    "goal_error": err,
                    "cam_x": cam[0, 3],
                    "cam_y": cam[1, 3],
                    "cam_z": cam[2, 3],
                }
            )
            self._notify("step", q=env.q, log=self.steps[-1], result=res)
            progress = 1.0 - err / d0 if d0 > 1e-9 else 1.0
            captured = False
            while taken < n_transit and progress >= fractions[taken]:
                self.capture(phase + "_transit")
                taken += 1
                captured = True
            if not captured and self._known_space and cfg.grid_every:
                # counted within the motion, so a motion's frames do not depend on the
                # steps before it (per-motion branches replay alike)
                if (k_step + 1) % cfg.grid_every == 0:
                    self.grid.integrate(env.render_rgbd())  # known space grows as the arm moves
                    self.grid_frames += 1
            if err < cfg.goal_tolerance:
                reached = True
                break
            stalled = stalled + 1 if self.steps[-1]["blocked"] else 0
            if cfg.stall_steps and stalled >= cfg.stall_steps:
                self.stalled_motions += 1
                break
        if view:
            while taken < n_transit:  # the budget's frames not yet taken, where it ended
                self.capture(phase + "_transit")
                taken += 1
            self.capture(phase + "_end")
        self._segment = None
        return reached

    def move_with_looks(self, T_goal: np.ndarray, phase: str) -> bool:
        """:meth:`move_to`, and when the motion ends short held by unknown space (the last
        step's limiting rows name ``unknown_space``), up to ``look_attempts`` times: a
        look-at view of the space that held it (:func:`look_at_views`, reachable now) and
        the motion again.  The same rule for every controller; each look is logged in
        :attr:`looks` and its frame counts among the run's frames."""
        reached = self.move_to(T_goal, phase)
        if reached or not self._known_space:
            return reached
        for k in range(self.cfg.look_attempts):
            last = self.steps[-1] if self.steps else {}
            if "unknown_space" not in self._limiting(last).split(";"):
                break
            q = self.env.q_ref.copy()
            pts = blocking_space(self.ctrl, self.robot, q)
            views = look_at_views(
                self.env, self.ctrl, self.look_rng, self.cfg, q, pts, self._rollout()
            )
            entry = {"phase": phase, "attempt": k, "blocking": pts.tolist(), "found": len(views)}
            self.looks.append(entry)
            if not views:
                break
            score, _, T_look = views[0]
            frames0 = self.frames
            entry["score"] = float(score)
            entry["reached"] = bool(self.move_to(T_look, f"look.{phase}.{k}"))
            self.look_frames += self.frames - frames0
            reached = self.move_to(T_goal, phase)
            entry["then_reached"] = bool(reached)
            if reached:
                break
        return reached

    @staticmethod
    def _limiting(step: dict) -> str:
        """What limited the camera at ``step``: the labels of the barriers whose active rows
        held it (``blocked_by``), else the barrier that set the speed scale of the input box
        (``speed_limiter``); "" when neither (or without a step)."""
        if step.get("blocked") and step.get("blocked_by"):
            return str(step["blocked_by"])
        return str(step.get("speed_limiter") or "")

    def _views_event(self, candidate_poses, goals) -> dict:
        """The ``views`` event of an observer: candidates (objects with ``.camera``) and
        the indices of the goals among them."""
        from types import SimpleNamespace

        def cam(T):
            c = self.env.wrist_camera()
            c.T_world_cam = np.asarray(T, float)
            return SimpleNamespace(camera=c)

        poses = [np.asarray(T) for T in candidate_poses]
        picks = []
        for T in goals:
            hit = [i for i, P in enumerate(poses) if np.allclose(P, T)]
            if not hit:
                poses.append(np.asarray(T))
                hit = [len(poses) - 1]
            picks.append(hit[0])
        return {"candidates": [cam(T) for T in poses], "picks": picks}

    # ------------------------------------------------------------------ goal plan
    def initial_map(self) -> None:
        """Capture the start views (teleported) and return the arm to home."""
        env = self.env
        if self._known_space and self.installation_marked is None:
            self.installation_marked = mark_installation_volume(
                env,
                self.grid,
                self.cfg.installation_states,
                self.cfg.start_clearance,
                path_to=self.robot.configuration("home") if self.cfg.installation_path else None,
            )
        for q0 in derived_start_views(env, self.cfg):
            env.reset(q0)
            if self._known_space:
                self.mark_start_volume()
            self.capture("start")
        env.reset(self.robot.configuration("home"))
        if self._known_space:
            self.mark_start_volume()  # the motions start at home
        self.robot.update(env.q_ref)

    def plan(self) -> GoalPlan:
        """The :class:`GoalPlan` from this (fresh) run's map: start views, then per
        iteration candidates (from the planned state, with approach rollouts over the plan's
        map), the selector's picks, and a frame at each pick (teleported).  Uses up the run:
        call it on a run made for planning (:func:`plan_goals`)."""
        t0 = time.perf_counter()
        cfg, env = self.cfg, self.env
        self.initial_map()
        q_now = env.q_ref
        goals: list[list[np.ndarray]] = []
        candidates: list[list[np.ndarray]] = []
        unseen = 0
        for _ in range(cfg.iterations):
            cands = generate_candidates(env, self.ctrl, self.rng, cfg, q_now, self._rollout())
            ctx = SelectionContext(gmap=self.mapper.gmap, mapper=self.mapper)
            picks = self.selector.select(cands, cfg.views_per_iteration, ctx) if cands else []
            if getattr(self.selector, "recompute_prior", False):
                self.ctrl.update_map(self.mapper.gmap, self.mapper.fisher_prior)
            candidates.append([c.camera.T_world_cam.copy() for c in cands])
            goals.append([cands[i].camera.T_world_cam.copy() for i in picks])
            unseen += sum(not cands[i].info.get("known", True) for i in picks)
            for i in picks:  # the frames an ideal execution takes at the goals
                env.reset(cands[i].q)
                self.capture("plan")
            if picks:
                q_now = cands[picks[-1]].q
        env.reset(self.robot.configuration("home"))
        return GoalPlan(
            goals,
            candidates,
            unseen,
            float(getattr(self.selector, "prior_time_s", 0.0)),
            round(time.perf_counter() - t0, 2),
        )

    # ------------------------------------------------------------------ protocol
    def run(self, progress=None, plan: GoalPlan | None = None) -> dict:
        """The protocol; goals from ``plan`` (default: :func:`plan_goals` of this run's
        selector, seed and configuration, the same for every controller)."""
        t0 = time.perf_counter()
        cfg, env = self.cfg, self.env
        if plan is None:
            plan = plan_goals(self.selector_name, self.seed, cfg)
        self.plan_used = plan
        self.initial_map()
        self.evaluate(0)
        entropy0 = self.grid.entropy() if self._known_space else float("nan")
        reached_views = 0
        self.views_selected = plan.n_goals
        self.views_unseen = plan.unseen
        for it, goals in enumerate(plan.goals, start=1):
            self.candidate_poses += list(plan.candidates[it - 1]) if plan.candidates else []
            self.selected_poses += list(goals)
            if self.observers:
                self._notify("views", **self._views_event(plan.candidates[it - 1], goals))
            for j, T in enumerate(goals):
                reached_views += self.move_with_looks(T, f"view{it}.{j}")
                if progress is not None:
                    progress(f"iter {it} view {j}")
            self.evaluate(it)
        t_task = self.t_sim
        reached_task = self.move_with_looks(task_pose(env, cfg.task_standoff), "task")
        time_to_task = self.t_sim - t_task if reached_task else float("nan")
        task_steps = [s for s in self.steps if s["phase"] == "task"]
        task_end = task_steps[-1] if task_steps else {}
        final = self.evaluate(len(plan.goals) + 1)
        self._notify("end")
        h_env = [
            s["h_environment"] for s in self.steps if np.isfinite(s.get("h_environment", np.nan))
        ]
        solve = [s["solve_ms"] for s in self.steps]
        eigs = [s["eig"] for s in self.steps if "eig" in s and np.isfinite(s["eig"])]
        perceiving = [s for s in self.steps if "h_p" in s and s.get("perceive", 1)]
        delta = [s["delta_p"] for s in perceiving]
        xi = [s["xi"] for s in perceiving]
        # the damped EIG of the frames of the motions (not the start views)
        transit = [g for tag, g in self.frame_gains if tag.startswith("view")]
        cam_path = np.array([[s["cam_x"], s["cam_y"], s["cam_z"]] for s in self.steps])
        extent = path_extent(cam_path)
        phases = [s["phase"] for s in self.steps]
        return {
            "scene": Path(cfg.scene).name,
            "selector": self.selector_name,
            "controller": self.controller_name,
            "seed": self.seed,
            "psnr": final["psnr"],
            "ssim": final["ssim"],
            "depth_rmse": final["depth_rmse"],
            "depth_median": final["depth_median"],
            "depth_inlier_rmse": final["depth_inlier_rmse"],
            "completeness": final["completeness"],
            "min_h_env_map": float(min(h_env)) if h_env else float("nan"),
            "min_clearance_true": float(self.min_clearance),
            "contacts": int(self.contact_steps),
            "qp_solve_ms_median": float(np.median(solve)) if solve else float("nan"),
            "frames": self.frames,
            "steps": len(self.steps),
            "contacts_scene": int(self.contact_kinds["scene"]),
            "contacts_self": int(self.contact_kinds["self"]),
            "wall_s": round(time.perf_counter() - t0, 2),
            "gaussians": len(self.mapper.gmap),
            "views_reached": int(reached_views),
            "views_selected": int(self.views_selected),
            "views_unseen": int(self.views_unseen),  # selected while in unknown space
            # candidates the goal plan kept over all its iterations (those that passed its
            # checks: IK, the approach rollout when enabled, the hard rows)
            "candidates_kept": int(sum(len(c) for c in plan.candidates)),
            "grid_frames": int(self.grid_frames),
            "stalled_motions": int(self.stalled_motions),
            "task_reached": bool(reached_task),
            "time_to_task_s": time_to_task,
            # where the task motion ended: the camera's distance to the task pose, whether
            # an active hard row held the camera at its last step, and (when the pose was
            # not reached) what limited it there: the barriers holding it, else the one
            # that set the speed scale
            "task_end_error": float(task_end.get("goal_error", float("nan"))),
            "task_held": bool(task_end.get("blocked", 0)),
            "task_limited_by": "" if reached_task else self._limiting(task_end),
            "sim_time_s": round(self.t_sim, 3),
            # how the camera moved: the sides of its path's bounding box [m], and the share
            # of consecutive moving steps within a motion that reverse direction (chatter)
            "camera_extent_x": float(extent[0]),
            "camera_extent_y": float(extent[1]),
            "camera_extent_z": float(extent[2]),
            "reversal_share": reversal_share(cam_path, phases) if len(phases) else float("nan"),
            # the occupancy grid's known-free volume at the end [m³] (NaN: no grid in use)
            "known_free_m3": self.grid.free_volume() if self._known_space else float("nan"),
            # what the motions (their frames, grid frames and the self-filter) lowered the
            # grid's occupancy entropy by [nats] (NaN: no grid in use)
            "occupancy_info_nats": entropy0 - self.grid.entropy()
            if self._known_space
            else float("nan"),
            "self_filter_skipped": int(self.self_filter_skipped),
            "installation_marked": ";".join(self.installation_marked or []),
            # look-at views of unknown space (move_with_looks): planned, reached, frames
            "look_views": len([lk for lk in self.looks if "score" in lk]),
            "look_reached": int(sum(bool(lk.get("reached")) for lk in self.looks)),
            "look_frames": int(self.look_frames),
            "fallback_steps": int(sum(s["fallback"] for s in self.steps)),
            "blocked_steps": int(sum(s["blocked"] for s in self.steps)),
            "blocked_unknown_steps": int(
                sum("unknown_space" in s["blocked_by"].split(";") for s in self.steps)
            ),
            "speed_scale_median": float(np.median([s["speed_scale"] for s in self.steps]))
            if self.steps
            else float("nan"),
            "delta_p_share": float(np.mean(np.asarray(delta) > 1e-9)) if delta else float("nan"),
            "xi_min": float(min(xi)) if xi else float("nan"),
            "xi_max": float(max(xi)) if xi else float("nan"),
            "eig_mean": float(np.mean(eigs)) if eigs else float("nan"),
            "info_gain_total": float(self.info_gain),
            "info_gain_per_frame": float(np.mean(transit)) if transit else float("nan"),
            "path_gain_per_frame": float(np.mean([g for _, g in self.path_gains]))
            if self.path_gains
            else float("nan"),
            "fisher_prior_s": float(plan.prior_time_s),
            "plan_s": float(plan.wall_s),
        }
