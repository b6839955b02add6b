"""Active-perception navigation of a ground robot that maps online (paper §IV-B, §IV-C,
§IV-D): one episode, its per-step log and its summary row.

The loop (:func:`run_episode`), identical for every method; only the filter's rows differ:

1. every ``frame_every`` control steps the robot's forward RGB-D camera renders one frame
   of the scene (MuJoCo, :class:`~kinova_splat.nav.render.NavRenderer`); the frame is
   integrated into the online 3DGS map (:class:`~kinova_splat.splat.mapping.mapper.
   OnlineMapper`: seeding, optimisation, pruning, its Fisher prior) and into the
   occupancy grid (:class:`~kinova_splat.splat.mapping.occupancy.OccupancyGrid`);
2. after each frame the nominal route is replanned: A* (:func:`~kinova_splat.nav.astar.
   plan_2d`) on the grid collapsed over the robot's height band, inflated by the robot
   radius, with a clearance cost that keeps routes in the middle of doorways where they
   fit.  Unknown cells are passable (``plan_unknown = "free"``, optimistic: the route
   goes through what has not been seen and is replanned as it is); with ``"obstacle"``
   the goal stays unreachable until the rooms in between have been seen, the route then
   ends at the reachable cell nearest the goal and the nominal scans in place there
   (:class:`RouteFollower`);
3. both barriers are recomputed from the updated map (the filter's
   :class:`~kinova_splat.cbf.interface.MapView`), the nominal (pure pursuit of the route,
   with the deadlock escape of :class:`RouteFollower`) is filtered by one QP and the robot
   steps with the filtered input.

An episode ends at the goal (within ``goal_tol``, default the robot radius), after
``budget_factor`` (3) × the ground-truth route's travel time at ``v_max``, or when the
robot has moved less than ``stall_distance`` (10 cm) in ``stall_time`` (60 s): stalled,
e.g. a hard perception row braking step after step.

The paper integrates a frame and replans at every control step.  Here both happen every
``frame_every`` steps (default 5: every 0.5 s at ``dt = 0.1`` s, 15 cm of travel at
0.3 m/s): a frame costs 0.3–0.6 s on one core of this machine (render, mapping,
occupancy; ``bench nav_perception``), 10–40× a filter step.

The map the barriers read
-------------------------
The online map less its floor: Gaussians whose mean lies below ``floor_cut`` (5 cm) over
the floor plane are left out of the barriers' map view (the mapper keeps them: they
explain the floor pixels of later frames).  The floor is known geometry for a robot that
drives on it; the environment barrier models every Gaussian as a ball of its largest
standard deviation, and a flat floor Gaussian would otherwise sit under the robot's
spheres at every step.  The spheres are lifted ``sphere_lift`` (10 cm) above the floor,
so obstacles lower than that (a rug, a lamp's base) are not obstacles, as for the
planner's height band (:data:`~kinova_splat.nav.astar.DEFAULT_Z_BAND`).

Methods (:data:`METHODS`)
-------------------------
* ``splat_cbf``: the hard AV@R environment barrier (the arm's composite soft-min over
  the robot's spheres; for the bicycle its second-order form
  :class:`~kinova_splat.nav.ground.BicycleSecondOrder`) and the soft perception row
  (:class:`~kinova_splat.cbf.barriers.perception.PerceptionBarrier`: trajectory mask
  along the predicted path, EIG with the exact camera-pose gradient, the run's fixed
  threshold ``I_c``), relaxed by the slack whose weight adapts online
  (:class:`~kinova_splat.cbf.slack.SlackWeight`; ``slack`` selects the ablation's fixed
  weights or the hard constraint).
* ``caap``: the same hard barrier and CAAP's fixed-weight spatial and angular rows
  (:mod:`kinova_splat.nav.caap`, unicycle only).
* ``passive``: the same hard barrier alone (passive mapping).

Every method shares the start, goal, control limits, nominal, sensing and mapping.
Seeds set the mapper's random stream and a small perturbation of the start pose
(``start_jitter``: ±5 cm, ±0.05 rad), so that five seeds are five different episodes.

What one episode reports (:func:`run_episode`): the summary row of
:data:`ROW_FIELDS` and one record per control step (:data:`STEP_FIELDS`).  ``coverage``
is the share of the scene's columns (ground truth at the grid's cells, free or occupied)
that the online grid knows (FREE or OCCUPIED in the band); the map's uncertainty is the
Shannon entropy of the occupancy grid's voxels in the band (bits; an unobserved voxel is
one bit) and the uncertainty reduction its drop from the start (also as a share of the
initial entropy); contacts are steps at which a robot sphere's exact clearance to the
scene (MuJoCo, :func:`~kinova_splat.nav.scenes.clearances`, floor plane included) is
negative; ``compute_s`` is the cumulative time of the control steps (barriers and QP),
``mapping_s`` that of the frames (render, mapping, occupancy) and ``plan_s`` the
planner's.
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from kinova_splat.errors import ConfigError, UnknownNameError

log = logging.getLogger(__name__)

METHODS = ("splat_cbf", "caap", "passive")
ROBOTS = ("unicycle", "bicycle")
SLACK_MODES = ("adaptive", "fixed", "hard")

ROW_FIELDS = (
    "scene",
    "robot",
    "method",
    "arm",
    "seed",
    "max_steps",
    "reached",
    "stalled",
    "time_to_goal",
    "path_length",
    "mean_speed",
    "mean_h_s",
    "min_h_s",
    "mean_h_p",
    "delta_p_zero_share",
    "uncertainty_reduction",
    "uncertainty_reduction_share",
    "coverage",
    "contacts",
    "min_clearance",
    "compute_s",
    "mapping_s",
    "plan_s",
    "steps",
    "frames",
    "fallbacks",
    "fallback_reasons",
    "escapes",
    "looks",
    "xi_min",
    "xi_mean",
    "xi_max",
    "final_distance",
    "route_gt",
    "gaussians",
    "wall_s",
)
STEP_FIELDS = (
    "t",
    "x",
    "y",
    "theta",
    "v",
    "u0",
    "u1",
    "u_ref0",
    "u_ref1",
    "h_s",
    "h_p",
    "delta_p",
    "xi",
    "frontier",
    "fallback",
    "step_ms",
    "clearance",
    "coverage",
    "entropy",
)


@dataclass
class GroundNavConfig:
    """One episode's settings (module docstring); every scene-specific value (robot size,
    speed, route budget) comes from the scene's numerics and its ground-truth route."""

    scene: str = "indoor"
    robot: str = "unicycle"  # unicycle | bicycle
    method: str = "splat_cbf"  # splat_cbf | caap | passive
    slack: str = "adaptive"  # adaptive | fixed | hard (the perception row's slack)
    w_p: float = 0.25  # fixed mode: the paper's slack weight w_p (cost w_p δ², ξ = 2 w_p)
    arm: str = ""  # a label of the episode's configuration (default: method or slack arm)
    seed: int = 0
    dt: float = 0.1  # [s] control period
    frame_every: int = 5  # control steps between integrated frames (and replans)
    width: int = 80  # [px] RGB-D frame
    height: int = 60
    fovy: float = 60.0  # [deg]
    voxel: float = 0.1  # [m] occupancy grid (and A*) resolution
    grid_top: float = 0.8  # [m] top of the occupancy grid
    sphere_lift: float = 0.1  # [m] lowest point of the robot's spheres over the floor
    floor_cut: float = 0.05  # [m] Gaussians whose mean is lower are the (known) floor
    camera_height: float = 0.35  # [m]
    omega_max: float = 1.0  # [rad/s] unicycle yaw-rate box
    wheelbase: float = 0.3  # [m] bicycle
    steer_max: float = 0.6  # [rad] bicycle steering limit
    budget_factor: float = 3.0  # the episode ends after this × (ground-truth route / v_max)
    stall_time: float = 60.0  # [s] ... or when the robot moved < stall_distance in this time
    stall_distance: float = 0.1  # [m]
    max_steps: int | None = None  # cap on the steps (quick runs)
    goal_tol: float | None = None  # [m] default: the robot radius
    start_jitter: tuple[float, float] = (0.05, 0.05)  # [m], [rad] seeded start perturbation
    lookahead: float = 0.35  # [m] pure-pursuit look-ahead along the route
    # the planner's unknown cells: "free" (default, optimistic: plan through what has not
    # been seen, replan as it is), "obstacle" (known-free cells only) or "near" (unknown
    # columns within near_unknown_radius of the robot are obstacles, the rest passable;
    # the default with unknown_space: see near_unknown_radius)
    plan_unknown: str | None = None
    # the planner's clearance cost (plan_2d's clearance_cost, over clearance_range [m]):
    # routes keep to the middle of doorways where they can.  The barriers keep the robot
    # radius plus 2 cm plus the AV@R offset c_ε σ of the map's Gaussians (4–11 cm for walls
    # seen from 2–5 m at 80 × 60 px); a route that grazes a door jamb by the inflation alone
    # ended in a CBF deadlock at the jamb, and an inflation that large closed the indoor
    # scene's second doorway (a laundry basket beside it)
    plan_clearance_cost: float = 3.0
    plan_clearance_range: float = 0.4
    epsilon: float = 0.3  # AV@R level of the environment barrier
    mapper_iters: int = 3
    seed_stride: int = 1
    max_gaussians: int = 150_000
    # the perception row's slack weight ξ (cost ½ ξ δ²) and class-K rate: the adaptive range
    # spans the ablation's fixed weights (ξ = 2 w_p, w_p ∈ [0.05, 2]); the arm's [1, 100]
    # belongs to its wrist camera's row
    xi_range: tuple[float, float] = (0.1, 4.0)
    slack_d0: float = 0.5  # [m] frontier length scale of the adaptive weight
    perception_gamma: float = 2.0  # [1/s] α_p(h) = γ tanh(h)
    # Splat-CBF's slack in the row's units ("raw", the paper's and these runs') or in
    # command units ("command", the arm protocol's default: FilterConfig.soft_scale);
    # CAAP keeps its published costs
    soft_scale: str = "raw"
    # unknown space is an obstacle (issue 28): the arm's unknown-space row (mode "nearest":
    # each sphere's exact clearance to its unknown_nearest_k nearest non-free cubes) over
    # the grid's cells in the spheres' height band (cells wholly below or above it are
    # left out), for every method alike; with self_filter the cells the body covers are
    # marked known free at every step (mark_body_free, the arm's swept-volume rule), and
    # the start disk is known free (start_disk_radius)
    unknown_space: bool = False
    unknown_nearest_k: int = 3
    self_filter: bool = True
    # [m] with unknown_space, the start disk (turning disk, blind radius, blind band ahead)
    # grows by this much in the band's layers (the arm's start_clearance): the row needs
    # the cells next to the body known, and a grid cell is 0.1 m; never beyond the start's
    # true clearance less half a column diagonal and a cell's ball (start_disk_radius,
    # logged)
    start_clearance: float = 0.2
    drive_angle: float | None = None  # [rad] see drive_half_angle
    perception: dict = field(default_factory=dict)  # PerceptionConfig overrides
    caap: dict = field(default_factory=dict)  # caap_barriers overrides

    def __post_init__(self) -> None:
        if self.robot not in ROBOTS:
            raise UnknownNameError(f"unknown robot {self.robot!r}; available: {list(ROBOTS)}")
        if self.method not in METHODS:
            raise UnknownNameError(f"unknown method {self.method!r}; available: {list(METHODS)}")
        if self.slack not in SLACK_MODES:
            raise UnknownNameError(f"unknown slack {self.slack!r}; available: {list(SLACK_MODES)}")
        if self.method == "caap" and self.robot != "unicycle":
            raise ConfigError("caap: its rows are written for the unicycle (paper §IV-B)")
        if self.frame_every < 1 or self.dt <= 0:
            raise ConfigError("frame_every must be ≥ 1 and dt > 0")
        if self.plan_unknown is None:
            self.plan_unknown = "near" if self.unknown_space else "free"
        if self.plan_unknown not in ("free", "obstacle", "near"):
            raise UnknownNameError(
                f"unknown plan_unknown {self.plan_unknown!r}; use 'free', 'obstacle' or 'near'"
            )
        if self.unknown_space and self.robot != "unicycle":
            raise ConfigError(
                "unknown_space: the row is first order (a velocity-controlled body); the "
                "bicycle's second-order form of it is not written yet"
            )
        if not self.w_p > 0:
            raise ConfigError(f"w_p must be > 0, got {self.w_p}")
        if not self.arm:
            self.arm = self.method if self.method != "splat_cbf" else _slack_arm(self)

    @property
    def xi_fixed(self) -> float:
        """The filter's slack weight of the fixed mode: cost ``½ ξ δ² = w_p δ²``."""
        return 2.0 * self.w_p


def _slack_arm(cfg: GroundNavConfig) -> str:
    if cfg.slack == "fixed":
        return f"fixed_{cfg.w_p:g}"
    return "splat_cbf" if cfg.slack == "adaptive" else "hard"


# ---------------------------------------------------------------------------- set-up
def _scene_path(name: str):
    """A scene name of ``scenes/nav`` (``"indoor"``) or an MJCF path."""
    from pathlib import Path

    from kinova_splat.nav.scenes import SCENES_DIR

    p = SCENES_DIR / f"{name}.xml"
    return p if p.is_file() else Path(name)


def perception_config(cfg: GroundNavConfig, robot_radius: float):
    """The perception row's settings for a ground robot's forward camera: the mask and the
    view look-ahead scaled to a room (metres, not the wrist camera's centimetres), the
    run's fixed threshold ``I_c = κ I_ref`` (``info_threshold_mode = "run"``), and
    ``h_p = EIG / I_ref − κ`` (``h_scale = "reference"``, the scale these runs were measured
    with; the arm's default divides by ``max(I_ref, EIG, ref_floor)``)."""
    from kinova_splat.cbf.barriers.perception import PerceptionConfig

    base: dict[str, Any] = dict(
        horizon=10,
        dt=cfg.dt,
        r_min=0.5,
        beta1=0.5,
        beta2=2.0,
        r_rob=robot_radius,
        epsilon=cfg.epsilon,
        min_lookahead=0.6,
        view_lookahead=(1.0, 2.0),
        info_threshold_mode="run",
        info_ratio=0.8,
        h_scale="reference",  # h_p = EIG / I_ref − κ, as these runs were measured
        fovy=cfg.fovy,
        frontier_range=2.0,
    )
    base.update(cfg.perception)
    return PerceptionConfig(**base)


def _robot(cfg: GroundNavConfig, scene):
    from kinova_splat.nav.ground import Bicycle, Unicycle

    r = float(scene.robot_radius)
    lift = r + cfg.sphere_lift
    if cfg.robot == "unicycle":
        return Unicycle(
            radius=r,
            v_max=float(scene.v_max),
            omega_max=cfg.omega_max,
            height=lift,
            camera_height=cfg.camera_height,
        )
    return Bicycle(
        radius=r,
        wheelbase=cfg.wheelbase,
        v_max=float(scene.v_max),
        a_max=float(scene.a_max),
        steer_max=cfg.steer_max,
        height=lift,
        camera_height=cfg.camera_height,
    )


def make_filter(cfg: GroundNavConfig, robot, world):
    """The episode's :class:`~kinova_splat.cbf.filter.SafetyFilter` (module docstring)."""
    from kinova_splat.cbf.barrier import Barrier, TanhClassK
    from kinova_splat.cbf.barriers.environment import EnvironmentBarrier
    from kinova_splat.cbf.barriers.perception import PerceptionBarrier
    from kinova_splat.cbf.filter import FilterConfig, SafetyFilter
    from kinova_splat.cbf.slack import SlackWeight
    from kinova_splat.nav.caap import CAAP_XI, caap_barriers, caap_slack
    from kinova_splat.nav.ground import BicycleSecondOrder

    # the candidate grid's cell at the robot's scale (the default 4 cm suits the arm's
    # spheres; over a 12 × 8 m flat its distance transform cost 0.11 s per map update)
    env_params: dict[str, Any] = dict(epsilon=cfg.epsilon, cell=float(robot.spheres.radius.max()))
    safety: Barrier
    if cfg.robot == "bicycle":
        safety = BicycleSecondOrder(EnvironmentBarrier(robot, **env_params), label="environment")
    else:
        safety = EnvironmentBarrier(robot, **env_params)
    fcfg = FilterConfig(
        weighting="identity",
        dt=cfg.dt,
        soft_scale=cfg.soft_scale if cfg.method == "splat_cbf" else "raw",
    )
    if cfg.method == "caap":
        params = dict(cfg.caap)
        # the EIG of the robot's own camera (its field of view), as Splat-CBF's row
        params["eig"] = {"fovy": cfg.fovy, **params.get("eig", {})}
        bars = caap_barriers(robot, safety_params=env_params, **params)
        bars += unknown_space_rows(cfg, robot)
        return SafetyFilter(robot, bars, caap_slack(params.get("xi", CAAP_XI)), fcfg, world)
    bars = [safety, *unknown_space_rows(cfg, robot)]
    slack = SlackWeight(xi_min=cfg.xi_range[0], xi_max=cfg.xi_range[1], d0=cfg.slack_d0)
    if cfg.method == "splat_cbf":
        r = float(robot.spheres.radius.max())
        alpha = TanhClassK(cfg.perception_gamma, 1.0)
        bars.append(PerceptionBarrier(robot, perception_config(cfg, r), alpha=alpha))
        if cfg.slack == "fixed":
            slack = SlackWeight(mode="fixed", xi_fixed=cfg.xi_fixed)
        elif cfg.slack == "hard":
            slack = SlackWeight(mode="hard")
    return SafetyFilter(robot, bars, slack, fcfg, world)


def height_band(cfg: GroundNavConfig, robot) -> tuple[float, float]:
    """The heights [m] the robot's spheres sweep: from ``sphere_lift`` over the floor to
    the top of the largest sphere."""
    return cfg.sphere_lift, cfg.sphere_lift + 2.0 * float(np.max(robot.spheres.radius))


def drive_half_angle(cfg: GroundNavConfig, robot=None) -> float:
    """The heading error [rad] below which the robot may drive with unknown space an
    obstacle: ``drive_angle`` if set, else the horizontal half field of view ``φ`` (from
    ``fovy`` and the frame's aspect) less the angle ``atan(w / R)`` under which the swept
    corridor's half-width ``w`` (the largest sphere radius) appears at the blind radius
    ``R`` (:func:`blind_radius`): driving at a heading error below it keeps the corridor
    ahead in view from where its lowest cells can first be cleared, so the robot reaches
    only space it saw (0 if the corridor does not fit in the view; without ``robot``, φ).
    """
    if cfg.drive_angle is not None:
        return float(cfg.drive_angle)
    phi = math.atan(math.tan(math.radians(cfg.fovy) / 2.0) * cfg.width / cfg.height)
    if robot is None:
        return phi
    R = blind_radius(robot, height_band(cfg, robot), cfg.voxel, cfg.fovy, cfg.height)
    w = float(np.max(robot.spheres.radius))
    return max(phi - math.atan2(w, R), 0.0)


def near_unknown_radius(cfg: GroundNavConfig, robot) -> float:
    """The radius [m] about the robot within which the ``"near"`` planner treats unknown
    columns as obstacles: the blind radius (:func:`blind_radius`: the camera cannot clear
    them from here, so the unknown-space row will hold the robot off them) plus the
    largest sphere radius (a route passing beside such a column keeps its clearance).
    Beyond it unknown columns stay passable: the camera sees them before the robot gets
    there, or they come within the radius and the route is replanned around them (a wide
    turn round a blind corner, where an optimistic route cut the corner and the row held
    the robot at it)."""
    R = blind_radius(robot, height_band(cfg, robot), cfg.voxel, cfg.fovy, cfg.height)
    return float(R + np.max(robot.spheres.radius))


def block_unknown_near(occ2d, resolution: float, origin, xy, radius: float) -> np.ndarray:
    """A copy of the 2-D occupancy ``occ2d`` with its ``UNKNOWN`` columns whose centre lies
    within ``radius`` [m] of ``xy`` marked ``OCCUPIED``."""
    from kinova_splat.splat.mapping.occupancy import OCCUPIED, UNKNOWN

    out = np.array(occ2d, copy=True)
    nx, ny = out.shape
    c = (np.asarray(xy, float) - np.asarray(origin, float)) / float(resolution) - 0.5
    n = int(np.ceil(radius / resolution)) + 1
    i0, i1 = max(int(c[0]) - n, 0), min(int(c[0]) + n + 1, nx)
    j0, j1 = max(int(c[1]) - n, 0), min(int(c[1]) + n + 1, ny)
    if i0 >= i1 or j0 >= j1:
        return out
    I, J = np.meshgrid(np.arange(i0, i1), np.arange(j0, j1), indexing="ij")
    near = (I - c[0]) ** 2 + (J - c[1]) ** 2 <= (radius / resolution) ** 2
    win = out[i0:i1, j0:j1]
    win[near & (win == UNKNOWN)] = OCCUPIED
    return out


def look_point(cfg: GroundNavConfig, robot, occ2d, occ_plan, resolution, origin, xy, end):
    """Where to look from when a ``"near"`` route stops short of the goal at ``end`` [2]:
    the cell passable in ``occ_plan`` (the planner's grid; reachable from ``xy``) nearest
    ``end`` whose centre lies at least ``near_unknown_radius + ½ cell`` from every unknown
    column of ``occ2d`` (the map's) within that radius of ``end`` (the space that cut the
    route), or None (no such column, or no such cell).
    From there the camera can clear those columns and the planner no longer counts them
    as near; the robot scans in place at a route's end that is not the goal."""
    from scipy import ndimage
    from scipy.spatial import cKDTree

    from kinova_splat.nav.astar import passable_cells
    from kinova_splat.splat.mapping.occupancy import UNKNOWN

    h = float(resolution)
    org = np.asarray(origin, float)
    R = near_unknown_radius(cfg, robot)
    ij = np.argwhere(np.asarray(occ2d) == UNKNOWN)
    if not len(ij):
        return None
    cells = org + (ij + 0.5) * h
    B = cells[np.linalg.norm(cells - np.asarray(end, float), axis=1) <= R]
    if not len(B):
        return None
    ok = passable_cells(occ_plan, h, float(np.max(robot.spheres.radius)), "free")
    lab, _ = ndimage.label(ok, structure=np.ones((3, 3)))
    s = np.floor((np.asarray(xy, float) - org) / h).astype(int)
    if np.any(s < 0) or np.any(s >= np.array(ok.shape)) or lab[s[0], s[1]] == 0:
        return None
    cand = np.argwhere(lab == lab[s[0], s[1]])
    pts = org + (cand + 0.5) * h
    dB, _ = cKDTree(B).query(pts)
    far = dB >= R + 0.5 * h
    if not far.any():
        return None
    pts = pts[far]
    return pts[int(np.argmin(np.linalg.norm(pts - np.asarray(end, float), axis=1)))]


def plan_route(cfg: GroundNavConfig, robot, occ2d, resolution, origin, x, goal, look=None):
    """The route after a map update: ``(route [k, 2] or None, to_goal, look)``.

    A* (:func:`~kinova_splat.nav.astar.plan_2d`, unreachable goal: the reachable cell
    nearest it) over ``occ2d`` with ``cfg.plan_unknown``'s unknown cells.  With ``"near"``
    the unknown columns within :func:`near_unknown_radius` of the robot are obstacles, and
    a route that then stops short of the goal within that radius of the robot (cut by the
    near unknown columns: the robot would be held off unseen space it cannot see from
    there) is replaced by a route to a look point (:func:`look_point`), held until the
    robot is within a cell of it; the route to the goal is tried first at every update.
    (Within two cells, the first rule, office seeds 2 and 3 ended 0.27 m from the robot
    and stalled there.)"""
    from kinova_splat.nav.astar import NoPathError, plan_2d

    r = float(np.max(robot.spheres.radius))
    xy = np.asarray(x, float)[:2]
    near = cfg.plan_unknown == "near"
    occ_plan = (
        block_unknown_near(occ2d, resolution, origin, xy, near_unknown_radius(cfg, robot))
        if near
        else occ2d
    )

    def plan(target):
        return plan_2d(
            occ_plan,
            resolution,
            origin,
            xy,
            target,
            r,
            unknown="free" if near else cfg.plan_unknown,
            unreachable="closest",
            clearance_cost=cfg.plan_clearance_cost,
            clearance_range=cfg.plan_clearance_range,
        )

    try:
        route = plan(goal)
    except NoPathError:
        return None, False, None
    to_goal = bool(np.linalg.norm(route[-1] - goal) < 1e-9)
    if not near or to_goal:
        return route, to_goal, None
    if look is not None and np.linalg.norm(look - xy) <= float(resolution):
        return route, False, None  # reached: the robot scans here
    if look is None and np.linalg.norm(route[-1] - xy) <= near_unknown_radius(cfg, robot):
        look = look_point(cfg, robot, occ2d, occ_plan, resolution, origin, xy, route[-1])
    if look is None:
        return route, False, None
    try:
        return plan(look), False, np.asarray(look, float)
    except NoPathError:
        return route, False, None


def turning_radius(robot) -> float:
    """The radius [m] of the disk the body's spheres sweep turning in place about its
    origin: the largest ``|offset| + radius``."""
    sp = robot.spheres
    return float(np.max(np.abs(sp.offset) + sp.radius))


def blind_radius(robot, z_band, voxel: float, fovy: float, height_px: int | None = None) -> float:
    """The distance [m] from the body origin within which the camera cannot clear the
    band's lowest cells: a cell is cleared only with its bounding ball (radius ½√3·v)
    wholly in view (``OccupancyGrid.integrate``), so the ball's bottom must be above the
    lower edge of the view: ``(h_cam − z₀ + ½√3·v) / tan(fovy/2)`` from the camera, with
    ``z₀`` the lowest band cell's centre, plus the camera's offset ahead of the origin.
    With ``height_px`` (the frame's rows) it is the free test's own condition instead: the
    nearest distance straight ahead at which the ball inflated by a pixel footprint, plus
    a pixel, projects inside the image (:func:`~kinova_splat.splat.mapping.occupancy.
    _clear_by_rays`; 0.595 m against the ball-only 0.496 m for the default robot at
    80 × 60 and 0.1 m cells: a start disk of the ball-only radius left a ring around it
    that the camera cannot clear from the start).  At the start nothing there has
    been seen from farther away."""
    z0 = z_band[0] + 0.5 * voxel
    drop = robot.camera_height - z0 + 0.5 * math.sqrt(3.0) * voxel
    tilt = math.radians(fovy) / 2.0 + robot.camera_pitch
    R = max(drop, 0.0) / math.tan(tilt)
    if height_px is not None:
        H = int(height_px)
        f = 0.5 * H / math.tan(math.radians(fovy) / 2.0)
        hd = 0.5 * math.sqrt(2.0) / f  # square pixels
        r = 0.5 * math.sqrt(3.0) * voxel
        dz, p = robot.camera_height - z0, robot.camera_pitch

        def fits(D):  # the kernel's bounds test for the cell straight ahead, D away
            z = D * math.cos(p) + dz * math.sin(p)
            y = dz * math.cos(p) - D * math.sin(p)
            ri = r + (z + r) * hd
            if z <= ri:
                return False
            ty = y / z
            rho = f * ri * math.sqrt(1.0 + ty * ty) / (z - ri) + 1.0
            return f * ty + rho < 0.5 * H - 1.0

        lo, hi = R, R + 2.0 + 10.0 * voxel
        if fits(lo):
            hi = lo
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            lo, hi = (lo, mid) if fits(mid) else (mid, hi)
        R = hi
    return float(R + abs(robot.camera_offset))


def start_disk_radius(cfg: GroundNavConfig, robot, gt, voxel: float, need: float) -> float:
    """The radius [m] of the start disk known free with unknown space an obstacle:
    ``need + cfg.start_clearance`` (``need``: the turning radius, the blind radius and the
    reach of the body's blind band ahead), at most the clearance of the start to the
    ground truth's occupied columns less half a column diagonal and a cell's ball (a cell
    marked by its centre reaches that far), so no marked cell holds an obstacle; logged
    when the scene allows less than ``need + start_clearance``."""
    from kinova_splat.splat.mapping.occupancy import OCCUPIED

    want = float(need + cfg.start_clearance)
    occ, res, org = gt.layout
    ij = np.argwhere(occ == OCCUPIED)
    if not len(ij):
        return want
    cols = np.asarray(org, float)[:2] + (ij + 0.5) * float(res)
    d = float(np.sqrt(((cols - robot.q[:2]) ** 2).sum(axis=1)).min())
    cap = d - 0.5 * float(res) * math.sqrt(2.0) - 0.5 * math.sqrt(3.0) * voxel
    if cap < want:
        log.warning(
            "start disk: the start's clearance allows %.3f m instead of %.3f m (need %.3f m)",
            max(cap, 0.0),
            want,
            need,
        )
    return float(max(min(want, cap), 0.0))


def unknown_space_rows(cfg: GroundNavConfig, robot) -> list:
    """``[UnknownSpaceBarrier]`` with ``cfg.unknown_space`` (else ``[]``): the arm's row over
    the grid's cells in :func:`height_band` (two known planes leave out every cell wholly
    below or above the band, which no sphere of a planar robot can reach)."""
    if not cfg.unknown_space:
        return []
    from kinova_splat.cbf.barriers.unknown_space import UnknownSpaceBarrier

    lo, hi = height_band(cfg, robot)
    # a cell whose top is the band's bottom (the floor's layer: sphere_lift is a whole
    # cell) is below it; 1 µm keeps the rounding of the cell centres from putting it in
    tol = 1e-6
    planes = [((0.0, 0.0, 1.0), lo + tol), ((0.0, 0.0, -1.0), -hi + tol)]
    return [
        UnknownSpaceBarrier(robot, mode="nearest", nearest_k=cfg.unknown_nearest_k, planes=planes)
    ]


def occupancy_entropy(grid, k0: int, k1: int) -> float:
    """Shannon entropy [bits] of the grid's voxels in layers ``k0:k1`` (occupancy
    probability from the log-odds; an unobserved voxel is one bit)."""
    lo = grid.log_odds[:, :, k0:k1].astype(np.float64)
    p = 1.0 / (1.0 + np.exp(-lo))
    p = np.clip(p, 1e-12, 1 - 1e-12)
    return float(np.sum(-(p * np.log2(p) + (1 - p) * np.log2(1 - p))))


def _wrap(a: float) -> float:
    return float((a + np.pi) % (2 * np.pi) - np.pi)


class RouteFollower:
    """Pure pursuit of the current route (the shared nominal).

    The look-ahead point lies ``lookahead`` metres along the route from the route point
    nearest the robot; the heading error ``α`` to it sets the yaw rate ``ω = 2α/T``
    (``T = 1`` s, clipped) and the speed ``v = v_max cos²α`` (0 beyond 90°: turn in
    place first), slowed within 1 s of travel from the goal.  A bicycle gets the
    curvature ``κ = 2 sin α / L_d`` and the acceleration toward that speed.  With no
    route, or at the end of a route that stops short of the goal, it turns in place
    (unicycle) or stops (bicycle).

    Deadlock escape: a CBF filter can hold the robot still where the nominal asks for a
    motion the barrier forbids and the closest allowed input is zero (measured: at a door
    jamb, the nominal turning toward the jamb while the row forbids both that turn and
    forward motion).  After ``stall_steps`` steps with the filtered input below 2 % of the
    box while the nominal asks for more than 20 %, :meth:`escape` turns the nominal, for
    ``escape_steps`` steps, toward the side the safety row allows (the sign of its yaw
    coefficient ``∂h/∂ω``; for the bicycle the curvature at a crawl).  The same rule runs for
    every method.
    """

    stall_steps = 10
    escape_steps = 15

    def __init__(self, robot, goal, lookahead: float, goal_tol: float, drive_half_angle=None):
        self.robot = robot
        # with unknown space an obstacle: no forward speed while the look-ahead point lies
        # outside this half-angle [rad] of the heading (drive_half_angle), so the robot
        # drives only into space its camera is facing
        self.drive_half_angle = None if drive_half_angle is None else float(drive_half_angle)
        self.goal = np.asarray(goal, float)
        self.lookahead = float(lookahead)
        self.goal_tol = float(goal_tol)
        self.route: np.ndarray | None = None
        self.to_goal = False  # the route ends at the goal
        self._stall = 0
        self._escape = 0
        self._escape_dir = 1.0
        self._scan = 0  # steps of a scan in place still to run (start_scan)
        self._alpha = 0.0  # the last heading error to the look-ahead point [rad]
        self.escapes = 0  # escape manoeuvres started

    def observe(self, u, u_ref, safety_grad, x=None) -> None:
        """Record one filtered step: ``u`` the filtered input, ``u_ref`` the nominal,
        ``safety_grad`` [nu] the safety row's gradient over the inputs (or None), ``x`` the
        state (the bicycle's speed is its state: it is stalled when it stands still, not
        when its acceleration is zero)."""
        if self._escape > 0:
            self._escape -= 1
            return
        lo, hi = self.robot.control_bounds()
        span = np.maximum(np.abs(lo), np.abs(hi))
        asking = float(np.max(np.abs(np.asarray(u_ref, float)) / span))
        if x is not None and np.asarray(x).size == 4:  # bicycle: standing still
            still = abs(float(x[3])) < 0.02 * self.robot.v_max
        else:
            still = float(np.max(np.abs(np.asarray(u, float)) / span)) < 0.02
        if still and asking > 0.2:
            self._stall += 1
        else:
            self._stall = 0
        if self._stall >= self.stall_steps:
            g = 0.0 if safety_grad is None else float(np.asarray(safety_grad)[1])
            if abs(g) < 1e-9:  # the row does not say (a bicycle at rest): toward the route
                g = self._alpha
            self._escape_dir = 1.0 if g >= 0 else -1.0
            self._escape = self.escape_steps
            self._stall = 0
            self.escapes += 1

    def start_scan(self, steps: int) -> None:
        """Turn in place (a unicycle's scan, ``0.5 ω_max``) for the next ``steps`` calls,
        before following the route."""
        self._scan = max(int(steps), 0)

    def set_route(self, route, to_goal: bool) -> None:
        self.route = None if route is None else np.asarray(route, float)
        self.to_goal = bool(to_goal)

    def _target(self, xy) -> tuple[np.ndarray | None, float]:
        """The look-ahead point and the remaining route length from it (None: no route
        left)."""
        R = self.route
        if R is None or len(R) == 0:
            return None, 0.0
        if len(R) == 1:
            R = np.vstack([xy, R])
        seg = np.diff(R, axis=0)
        L = np.linalg.norm(seg, axis=1)
        # the route point nearest the robot (projection on each segment)
        t = np.clip(np.einsum("ij,ij->i", xy - R[:-1], seg) / np.maximum(L * L, 1e-12), 0, 1)
        proj = R[:-1] + t[:, None] * seg
        k = int(np.argmin(np.linalg.norm(proj - xy, axis=1)))
        s0 = float(np.sum(L[:k]) + t[k] * L[k])
        total = float(L.sum())
        remaining = total - s0
        if remaining < 0.5 * self.goal_tol and not self.to_goal:
            return None, 0.0
        s = min(s0 + self.lookahead, total)
        cum = np.concatenate([[0.0], np.cumsum(L)])
        j = int(np.clip(np.searchsorted(cum, s, side="right") - 1, 0, len(L) - 1))
        f = (s - cum[j]) / max(L[j], 1e-12)
        return R[j] + f * seg[j], remaining

    def __call__(self, x) -> np.ndarray:
        robot = self.robot
        x = np.asarray(x, float)
        xy, th = x[:2], float(x[2])
        bicycle = x.size == 4
        if self._scan > 0 and not bicycle:
            self._scan -= 1
            return np.array([0.0, 0.5 * robot.omega_max])
        if self._escape > 0:
            if bicycle:
                a = float(np.clip((0.2 * robot.v_max - x[3]) / 0.5, -robot.a_max, robot.a_max))
                return np.array([a, self._escape_dir * robot.kappa_max])
            return np.array([0.0, self._escape_dir * 0.5 * robot.omega_max])
        target, remaining = self._target(xy)
        if target is None:  # no route here: scan (unicycle) or stop (bicycle)
            if bicycle:
                return np.array([float(np.clip(-x[3] / 0.5, -robot.a_max, robot.a_max)), 0.0])
            return np.array([0.0, 0.5 * robot.omega_max])
        d = target - xy
        alpha = _wrap(math.atan2(d[1], d[0]) - th)
        self._alpha = alpha
        v_max = robot.v_max
        v = v_max * max(math.cos(alpha), 0.0) ** 2
        if self.drive_half_angle is not None and abs(alpha) > self.drive_half_angle:
            v = 0.0
        if self.to_goal:
            v = min(v, max(remaining, 0.0) / 1.0)
        if not bicycle:
            return np.array([v, float(np.clip(2.0 * alpha, -robot.omega_max, robot.omega_max))])
        ld = max(float(np.linalg.norm(d)), 1e-6)
        kappa = float(np.clip(2.0 * math.sin(alpha) / ld, -robot.kappa_max, robot.kappa_max))
        v_des = v_max * max(math.cos(alpha), 0.2)
        if self.to_goal:
            v_des = min(v_des, max(remaining, 0.0) / 1.0)
        a = float(np.clip((v_des - x[3]) / 0.5, -robot.a_max, robot.a_max))
        return np.array([a, kappa])


# ---------------------------------------------------------------------------- episode
@dataclass
class Episode:
    """One episode's outcome: the summary ``row`` (:data:`ROW_FIELDS`), the per-step
    ``steps`` (:data:`STEP_FIELDS`) and the ``routes`` replanned (time, waypoints, whether
    the route ends at the goal)."""

    row: dict
    steps: list[dict]
    routes: list = field(default_factory=list)


def _safety_h(value) -> float:
    """The safety barrier's clearance ``h_s`` [m] of a step: the composite barrier's value,
    or, for a second-order row (the bicycle), its position barrier ``h`` (not ``ψ₁``)."""
    if value is None:
        return math.nan
    inner = getattr(value.info, "h", None)
    h = np.asarray(inner if isinstance(inner, np.ndarray) else value.live_h(), float)
    h = h[np.isfinite(h)]
    return float(h.min()) if h.size else math.nan


def _soft_slack(res) -> float:
    return float(np.sum(res.slack)) if res.slack.size else 0.0


def run_episode(cfg: GroundNavConfig, progress=None, hook=None) -> Episode:
    """Run one episode (module docstring); ``progress(k, n)`` is called every frame and
    ``hook(k, state)`` after every filter step (``state``: a dict of the loop's objects, for
    inspection: ``x``, ``u_ref``, ``robot``, ``filter``, ``result``, ``world``, ``grid``,
    ``mapper``, ``route``)."""
    from kinova_splat.cbf.interface import MapView
    from kinova_splat.nav.astar import (
        GroundTruthOccupancy,
        band_layers,
        nav_start_goal,
        path_length,
        project_occupancy,
    )
    from kinova_splat.nav.render import NavRenderer
    from kinova_splat.nav.scenes import clearances, load_nav_scene
    from kinova_splat.splat.info.fisher import FisherPrior
    from kinova_splat.splat.mapping.mapper import MapperConfig, OnlineMapper
    from kinova_splat.splat.mapping.occupancy import FREE, OCCUPIED, UNKNOWN, OccupancyGrid

    t_wall = time.perf_counter()
    scene = load_nav_scene(_scene_path(cfg.scene))
    start, goal = nav_start_goal(scene)
    rng = np.random.default_rng(cfg.seed)
    jit_p, jit_a = cfg.start_jitter
    start = start + np.r_[rng.uniform(-jit_p, jit_p, 2), rng.uniform(-jit_a, jit_a)]
    robot = _robot(cfg, scene)
    r = float(scene.robot_radius)
    goal_tol = r if cfg.goal_tol is None else float(cfg.goal_tol)
    z_band = height_band(cfg, robot)

    # ground truth: the reference route (the step budget) and the columns for coverage
    gt = GroundTruthOccupancy(scene, resolution=cfg.voxel, z_band=z_band)
    gt_route = gt.plan(start[:2], goal, robot_radius=r)
    route_gt = float(path_length(gt_route))
    n_max = int(math.ceil(cfg.budget_factor * route_gt / float(scene.v_max) / cfg.dt))
    if cfg.max_steps is not None:
        n_max = min(n_max, int(cfg.max_steps))
    _, res_gt, org = gt.layout
    nx, ny = gt.shape
    lower = (float(org[0]), float(org[1]), 0.0)
    upper = (float(org[0] + nx * res_gt), float(org[1] + ny * res_gt), cfg.grid_top)
    grid = OccupancyGrid(lower=lower, upper=upper, voxel=cfg.voxel)
    k0, k1 = band_layers(grid, z_band)  # the planner's layers (project_occupancy)
    known_cols = gt.occupancy != UNKNOWN  # every ground-truth column (free or occupied)

    x0 = np.r_[start, 0.0] if cfg.robot == "bicycle" else start.copy()
    robot.update(x0)
    # the camera sees neither the robot's own body nor the floor's band just ahead of it
    # (the band's bottom enters the view ``blind`` metres ahead): the box from behind the
    # body to that distance ahead, as wide as the body, is known free at the start
    blind = (cfg.camera_height - z_band[0]) / math.tan(math.radians(cfg.fovy) / 2)
    back, ahead = r, r + max(blind, 0.0)
    zc, zh = 0.5 * (z_band[0] + z_band[1]), 0.5 * (z_band[1] - z_band[0])
    if cfg.unknown_space:
        # with unknown space an obstacle: one disk, the body's turning disk, the blind radius
        # (the free test's own) and the blind band's reach ahead, grown by start_clearance
        # and capped by the start's true clearance (its installation volume: the wrist of a
        # ground robot is its chassis, and beside it the camera sees nothing closer)
        need = max(
            turning_radius(robot),
            blind_radius(robot, z_band, grid.voxel, cfg.fovy, cfg.height),
            math.hypot(ahead, r),
        )
        R_start = start_disk_radius(cfg, robot, gt, grid.voxel, need)
        grid.mark_free_cylinder(start[:2], R_start, z_band[0], z_band[1])
    else:
        c, s_ = math.cos(start[2]), math.sin(start[2])
        mid = start[:2] + 0.5 * (ahead - back) * np.array([c, s_])
        rot = np.array([[c, -s_, 0.0], [s_, c, 0.0], [0.0, 0.0, 1.0]])
        grid.mark_free_box(
            [mid[0], mid[1], zc],
            [0.5 * (ahead + back), r, zh + 1e-6],
            R=rot,
            cover="center",
        )

    mapper = OnlineMapper(
        MapperConfig(
            n_iters=cfg.mapper_iters,
            seed_stride=cfg.seed_stride,
            max_gaussians=cfg.max_gaussians,
            fisher_resolution=(cfg.width // 2, cfg.height // 2),
        ),
        seed=cfg.seed,
    )
    world = MapView(occupancy=grid)
    filt = make_filter(cfg, robot, world)
    follow = RouteFollower(
        robot,
        goal,
        cfg.lookahead,
        goal_tol,
        drive_half_angle(cfg, robot) if cfg.unknown_space else None,
    )
    if cfg.unknown_space:
        # a full turn in place first, inside the known start disk: the camera clears the
        # ring beyond the blind radius all round, so the turning disk of every pose near the
        # start is known (a forward camera never sees its own side; measured on office: a
        # route flipping back after 0.3 m left the robot unable to turn there)
        follow.start_scan(math.ceil(2.0 * math.pi / (0.5 * robot.omega_max * cfg.dt)))
    H0 = occupancy_entropy(grid, k0, k1)

    steps: list[dict] = []
    routes: list = []
    x = x0.copy()
    reached = stalled = False
    window = max(int(round(cfg.stall_time / cfg.dt)), 1)
    anchor, anchor_k = x[:2].copy(), 0
    compute_s = mapping_s = plan_s = 0.0
    coverage, entropy = 0.0, H0
    fallbacks = 0
    looks = 0  # look points planned ("near" planner)
    look = None
    reasons: dict[str, int] = {}
    length = 0.0
    frames = 0
    k = 0
    assert scene.path is not None  # an MJCF scene (load_nav_scene of a file)
    with NavRenderer(scene.path, width=cfg.width, height=cfg.height, fovy_deg=cfg.fovy) as ren:
        for k in range(n_max):
            robot.update(x)
            if k % cfg.frame_every == 0:
                t0 = time.perf_counter()
                frame = ren.render(robot.camera_pose())
                mapper.integrate(frame)
                grid.integrate(frame)
                keep = mapper.gmap.means[:, 2] >= cfg.floor_cut
                prior = FisherPrior(0, mapper.fisher_prior.params, mapper.fisher_prior.lam)
                prior.H = mapper.fisher_prior.H[keep]
                prior.pixels, prior.n_views = (
                    mapper.fisher_prior.pixels,
                    mapper.fisher_prior.n_views,
                )
                world.update(mapper.gmap.subset(keep), prior)
                frames += 1
                occ2d, res2d, org2d = project_occupancy(grid, z_band)
                known = (occ2d == FREE) | (occ2d == OCCUPIED)
                coverage = float(np.sum(known & known_cols) / max(known_cols.sum(), 1))
                entropy = occupancy_entropy(grid, k0, k1)
                mapping_s += time.perf_counter() - t0
                t0 = time.perf_counter()
                route, to_goal, look = plan_route(cfg, robot, occ2d, res2d, org2d, x, goal, look)
                if look is not None and (not routes or routes[-1][3] != look.tolist()):
                    looks += 1  # a new look point
                follow.set_route(route, to_goal)
                plan_s += time.perf_counter() - t0
                routes.append(
                    (
                        k * cfg.dt,
                        None if route is None else route.tolist(),
                        to_goal,
                        None if look is None else look.tolist(),
                    )
                )
                if progress is not None:
                    progress(k, n_max)
            u_ref = follow(x)
            res = filt.solve(x, u_ref)
            compute_s += res.step_ms / 1e3
            if res.fallback:
                fallbacks += 1
                reasons[res.status] = reasons.get(res.status, 0) + 1
            sg = res.values.get("environment")
            follow.observe(res.u, u_ref, None if sg is None else sg.grad.sum(axis=0), x)
            # at the state the step starts from (the filter's next-state check may have
            # left the model at q + u·dt)
            centers = robot.sphere_centers(x)
            clear = float(np.min(clearances(scene, centers, r)))
            if cfg.unknown_space and cfg.self_filter and clear >= 0.0:
                # the swept-volume rule (the arm's experiments.shelf.mark_body_free): the
                # whole voxels inside the body's spheres are free; none at a contact (the
                # spheres cover the body, which then overlaps geometry)
                grid.mark_free_spheres(centers, robot.spheres.radius)
            h_s = _safety_h(res.values.get("environment"))
            soft = [b for b in filt.barriers if b.soft]
            # δ_p and ξ exist only for a soft row that was solved (not the hard mode, whose
            # row is in the hard stack, and not a fallback, whose slack is not a solution)
            relaxable = bool(soft) and not filt.slack.hard
            h_p = math.nan
            if soft and soft[0].label in res.values:
                h_p = float(np.min(res.values[soft[0].label].h))
            steps.append(
                dict(
                    t=k * cfg.dt,
                    x=float(x[0]),
                    y=float(x[1]),
                    theta=float(x[2]),
                    v=float(x[3]) if x.size == 4 else float(res.u[0]),
                    u0=float(res.u[0]),
                    u1=float(res.u[1]),
                    u_ref0=float(u_ref[0]),
                    u_ref1=float(u_ref[1]),
                    h_s=h_s,
                    h_p=h_p,
                    delta_p=_soft_slack(res) if relaxable and not res.fallback else math.nan,
                    xi=float(res.xi) if relaxable and not res.fallback else math.nan,
                    frontier=float(res.frontier_distance),
                    fallback=bool(res.fallback),
                    step_ms=float(res.step_ms),
                    clearance=clear,
                    coverage=coverage,
                    entropy=entropy,
                )
            )
            if hook is not None:
                hook(
                    k,
                    dict(
                        x=x,
                        u_ref=u_ref,
                        robot=robot,
                        filter=filt,
                        result=res,
                        world=world,
                        grid=grid,
                        mapper=mapper,
                        route=follow.route,
                    ),
                )
            x_new = robot.step(x, res.u, cfg.dt)
            length += float(np.linalg.norm(x_new[:2] - x[:2]))
            x = x_new
            if float(np.linalg.norm(x[:2] - goal)) <= goal_tol:
                reached = True
                k += 1
                break
            # stalled: within stall_distance of one point for a whole window (O(1) a step)
            if float(np.linalg.norm(x[:2] - anchor)) >= cfg.stall_distance:
                anchor, anchor_k = x[:2].copy(), k
            elif k - anchor_k >= window:
                stalled = True  # e.g. the hard perception row braking step after step
                k += 1
                break
        else:
            k = n_max
    robot.update(x)
    t_end = k * cfg.dt
    hs = np.array([s["h_s"] for s in steps], float)
    hp = np.array([s["h_p"] for s in steps], float)
    dp = np.array([s["delta_p"] for s in steps], float)
    xis = np.array([s["xi"] for s in steps], float)
    clearance = np.array([s["clearance"] for s in steps], float)
    has_p = bool(np.isfinite(dp).any())
    row = dict(
        scene=cfg.scene,
        robot=cfg.robot,
        method=cfg.method,
        arm=cfg.arm,
        seed=int(cfg.seed),
        max_steps=cfg.max_steps,
        reached=reached,
        stalled=stalled,
        time_to_goal=t_end if reached else math.nan,
        path_length=length,
        mean_speed=length / t_end if t_end > 0 else math.nan,
        mean_h_s=float(np.nanmean(hs)) if np.isfinite(hs).any() else math.nan,
        min_h_s=float(np.nanmin(hs)) if np.isfinite(hs).any() else math.nan,
        mean_h_p=float(np.nanmean(hp)) if np.isfinite(hp).any() else math.nan,
        delta_p_zero_share=float(np.mean(dp[np.isfinite(dp)] <= 1e-9)) if has_p else math.nan,
        uncertainty_reduction=H0 - entropy,
        uncertainty_reduction_share=(H0 - entropy) / H0 if H0 > 0 else math.nan,
        coverage=coverage,
        contacts=int(np.sum(clearance < 0)),
        min_clearance=float(clearance.min()) if clearance.size else math.nan,
        compute_s=compute_s,
        mapping_s=mapping_s,
        plan_s=plan_s,
        steps=len(steps),
        frames=frames,
        fallbacks=fallbacks,
        fallback_reasons=reasons,
        escapes=follow.escapes,
        looks=looks,
        xi_min=float(np.nanmin(xis)) if np.isfinite(xis).any() else math.nan,
        xi_mean=float(np.nanmean(xis)) if np.isfinite(xis).any() else math.nan,
        xi_max=float(np.nanmax(xis)) if np.isfinite(xis).any() else math.nan,
        final_distance=float(np.linalg.norm(x[:2] - goal)),
        route_gt=route_gt,
        gaussians=len(mapper.gmap),
        wall_s=time.perf_counter() - t_wall,
    )
    return Episode(row, steps, routes)


__all__ = [
    "METHODS",
    "ROBOTS",
    "ROW_FIELDS",
    "SLACK_MODES",
    "STEP_FIELDS",
    "Episode",
    "GroundNavConfig",
    "RouteFollower",
    "make_filter",
    "occupancy_entropy",
    "perception_config",
    "run_episode",
]
