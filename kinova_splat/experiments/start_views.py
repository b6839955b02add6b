"""Start views derived from the robot and the scene: the frames an episode maps first.

Start views written as camera poses for one shelf in front of a robot at the origin
facing +x (as the shelf protocol had them) see what that shelf's links sweep through and
nothing of another scene.  :func:`start_views` derives them instead from what any scene
declares (``robot_mount``, ``target``) and from the robot's own kinematics, so a new
scene, or a robot mounted elsewhere or turned, gets views of the space it will move
through.

The rule
--------
1. **Region of interest (ROI).**  The *shoulder* ``s`` is the anchor of the robot's
   second joint at ``home`` (the first point of the arm off the base axis; for the Gen3
   0.28 m above the mount); the target ``t`` is the scene's ``target`` site.  The ROI is
   the capsule of radius ``roi_radius`` (0.25 m) around the segment ``s → t``: the space
   between the robot and the target region that the links sweep on the way there
   (:func:`roi_mask`, on the voxels of an :class:`OccupancyGrid` over
   :func:`workspace_bounds`).
2. **Candidates.**  ``n_candidates`` seeded (eye, look-at) pairs: the look-at point lies
   on the segment (fractions 0.3–1.0 of the way from ``s`` to ``t``) or in a ball of
   ``roi_radius / 2`` around ``t``; the eye lies on a sphere of radius 0.40–0.75 m around
   ``s``, at an azimuth within ±75° and an elevation of −15°…+45° of the target's
   direction from ``s``, at least 0.15 m from the look-at point.  Each pose (the camera's
   image "up" as close to world +z as possible) is solved to a configuration with
   :func:`~kinova_splat.nbv.candidates.solve_camera_ik` from the robot's named
   configurations; ``home`` itself is always a candidate.
3. **Kept** when the simulator, at that configuration (``env.reset(q)``), reports no
   contact (``env.contacts()`` empty: neither the scene nor the arm itself) and the true
   clearance (:func:`~kinova_splat.experiments.evaluation.true_clearance`) is at least
   ``min_clearance`` (6 cm).  The start views are teleported, as in the shelf protocol,
   so only the configurations themselves need to be free.
4. **Greedy selection.**  Each kept candidate's wrist frame (robot hidden, ``width`` ×
   ``height``) is ray-cast into an empty occupancy grid; its *coverage* is the set of
   voxels it touches (free or occupied).  ``n`` views are picked greedily, each the one
   that adds the most not-yet-covered ROI voxels (ties: more covered voxels overall);
   selection stops early when no candidate adds any.

The rule sees only what the scene declares and what the wrist camera would see: geometry
beside the arm's sweep, outside the ROI and outside every candidate's frustum, or occluded
from all of them, stays unknown — which is what the test scenes under ``scenes/test/`` are
built to exercise.

Around the robot
----------------
With the rule above the space right beside the links at ``home`` is seen only where the
capsule reaches it.  Under the unknown-space row the arm then cannot leave its start volume
in a scene whose walls keep the start views from seeing beside it (test/side_wall: two of
the 22 solved poses were kept, and no filtered approach from ``home`` moved the camera
3 cm).  ``robot_shell`` > 0 (the shelf protocol's ``start_view_shell``, 0.15 m) extends
the rule:

* the ROI also holds every voxel within ``robot_shell`` of the surface of the collision
  sphere of the robot at ``home`` whose centre is nearest (:func:`roi_mask`): the space
  its first motions enter;
* a share ``shell_share`` (35 %) of the look-at points lies in that shell (a random
  sphere, a random direction, a random depth), seen from an eye at any azimuth around the
  shoulder and an elevation of −15°…+60° of the target's direction (the space beside and
  behind the links is seen from the other side of the robot);
* ``max_candidates`` (the protocol's ``start_view_candidates``, 200): while fewer than
  ``2 n`` candidates are kept, another ``n_candidates`` poses are drawn, up to
  ``max_candidates`` (on an open scene the first 40 poses keep enough and nothing more is
  drawn).

The defaults (``robot_shell = 0``, ``max_candidates = None``) are the rule above, draw for
draw: the seeded safety episodes (:mod:`~kinova_splat.experiments.episodes`), whose test
scenes keep their hidden obstacles beside the arm unseen on purpose, use them.

>>> from kinova_splat.sim.shelf_env import ShelfEnv
>>> env = ShelfEnv("scenes/test/pillar.xml", width=80, height=60)   # doctest: +SKIP
>>> qs = start_views(env, n=4)                                        # doctest: +SKIP
>>> len(qs), qs[0].shape                                              # doctest: +SKIP
(4, (7,))
"""

from __future__ import annotations

from dataclasses import dataclass, field

import mujoco
import numpy as np

from kinova_splat.experiments.evaluation import true_clearance
from kinova_splat.nbv.candidates import look_at_pose, solve_camera_ik
from kinova_splat.sim.shelf_env import ShelfEnv
from kinova_splat.splat.mapping.occupancy import OccupancyGrid


def shoulder_point(env: ShelfEnv) -> np.ndarray:
    """World position [3] of the anchor of the robot's second joint at ``home``."""
    q_prev = env.q_ref
    env.reset("home")
    jid = env.model.joint(env.robot.joint_names[1]).id
    mujoco.mj_kinematics(env.model, env.data)
    p = env.data.xanchor[jid].copy()
    env.reset(q_prev)
    return p


def workspace_bounds(env: ShelfEnv, reach: float = 1.0, height: float = 1.3):
    """(lower [3], upper [3]) of a box around the robot mount: ``reach`` m either side
    horizontally, from the mount's height to ``height`` m above it."""
    base = env.robot.T_world_base[:3, 3]
    lower = base + np.array([-reach, -reach, 0.0])
    upper = base + np.array([reach, reach, height])
    return lower, upper


def make_grid(env: ShelfEnv, voxel: float = 0.03, **kw) -> OccupancyGrid:
    """An empty :class:`OccupancyGrid` over :func:`workspace_bounds` of ``env``."""
    lower, upper = workspace_bounds(env)
    return OccupancyGrid(lower=lower, upper=upper, voxel=voxel, **kw)


def segment_distance(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance [N] from points [N, 3] to the segment ``a → b``."""
    ab = b - a
    t = np.clip((points - a) @ ab / max(float(ab @ ab), 1e-12), 0.0, 1.0)
    return np.linalg.norm(points - (a + t[:, None] * ab), axis=1)


def home_spheres(env: ShelfEnv) -> tuple[np.ndarray, np.ndarray]:
    """Centres [K, 3] and radii [K] of the robot's collision spheres at ``home``."""
    robot = env.robot
    robot.update(robot.configuration("home"))
    c, r = robot.sphere_centers().copy(), np.array(robot.spheres.radius, float)
    robot.update(env.q_ref)
    return c, r


def roi_mask(
    grid: OccupancyGrid, env: ShelfEnv, radius: float = 0.25, robot_shell: float = 0.0
) -> np.ndarray:
    """Boolean grid mask of the voxels within ``radius`` of the segment shoulder → target
    and, with ``robot_shell`` > 0, of those within ``robot_shell`` of the surface of the
    robot's collision sphere (at ``home``) whose centre is nearest (the space every first
    motion moves into)."""
    from scipy.spatial import cKDTree

    idx = np.indices(grid.shape).reshape(3, -1).T
    p = grid.centers(idx)
    mask = segment_distance(p, shoulder_point(env), env.target) <= radius
    if robot_shell > 0:
        c, r = home_spheres(env)
        d, j = cKDTree(c).query(p)
        mask |= d - r[j] <= robot_shell
    return mask.reshape(grid.shape)


def frame_coverage(env: ShelfEnv, q: np.ndarray, grid_like: OccupancyGrid, width, height):
    """Voxels (bool grid) a wrist frame at ``q`` touches, ray-cast into a fresh grid."""
    env.reset(q)
    cam = env.wrist_camera(width, height)
    frame = env.render_rgbd(cam, show_robot=False)
    g = OccupancyGrid(
        grid_like.lower, grid_like.upper, grid_like.voxel, stride=grid_like.stride
    )  # same voxels, empty
    g.integrate(frame)
    return g.touched.copy()


@dataclass
class StartViewInfo:
    """What :func:`start_views` found: every kept candidate and the greedy gains."""

    candidates: list[np.ndarray] = field(default_factory=list)  # kept configurations
    look_at: list[np.ndarray] = field(default_factory=list)  # [3] per kept candidate
    picked: list[int] = field(default_factory=list)  # indices into candidates
    gains: list[int] = field(default_factory=list)  # new ROI voxels of each pick
    roi_voxels: int = 0
    covered_roi: int = 0  # ROI voxels the picked views touch together
    tried: int = 0  # candidate poses sent to IK
    solved: int = 0  # of which IK found a configuration


def _candidate_poses(
    env: ShelfEnv,
    rng: np.random.Generator,
    n: int,
    roi_radius: float,
    robot_shell: float = 0.0,
    shell_share: float = 0.35,
):
    s, t = shoulder_point(env), env.target
    d = t - s
    az0 = np.arctan2(d[1], d[0])
    el0 = np.arctan2(d[2], np.hypot(d[0], d[1]))
    spheres = home_spheres(env) if robot_shell > 0 else None
    out: list[tuple[np.ndarray, np.ndarray]] = []
    tries = 0
    while len(out) < n and tries < 20 * n:
        tries += 1
        if spheres is not None and rng.random() < shell_share:
            # a point of the shell around the robot, seen from any side
            c, r = spheres
            k = rng.integers(len(r))
            v = rng.normal(size=3)
            look = c[k] + (r[k] + rng.uniform(0.0, robot_shell)) * v / np.linalg.norm(v)
            az = az0 + np.deg2rad(rng.uniform(-180.0, 180.0))
            el = el0 + np.deg2rad(rng.uniform(-15.0, 60.0))
        else:
            if rng.random() < 0.7:
                look = s + rng.uniform(0.3, 1.0) * d
            else:
                v = rng.normal(size=3)
                look = t + 0.5 * roi_radius * rng.uniform() ** (1 / 3) * v / np.linalg.norm(v)
            az = az0 + np.deg2rad(rng.uniform(-75.0, 75.0))
            el = el0 + np.deg2rad(rng.uniform(-15.0, 45.0))
        rho = rng.uniform(0.40, 0.75)
        eye = s + rho * np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])
        if np.linalg.norm(look - eye) < 0.15:
            continue
        out.append((look_at_pose(eye, look), look))
    return out


def start_views(
    env: ShelfEnv,
    n: int = 6,
    seed: int = 0,
    n_candidates: int = 40,
    width: int = 80,
    height: int = 60,
    roi_radius: float = 0.25,
    min_clearance: float = 0.06,
    info: StartViewInfo | None = None,
    robot_shell: float = 0.0,
    max_candidates: int | None = None,
) -> list[np.ndarray]:
    """``n`` collision-free joint configurations whose wrist frames cover the space
    between the robot and the target (the rule: see the module docstring).

    A view keeps ``min_clearance`` [m] to the scene (the default, 6 cm, is the known-space
    precondition of :func:`~kinova_splat.experiments.shelf.mark_start_volume`: the robot's
    volume at a start view, inflated by that much, is known free).
    ``robot_shell`` [m] > 0 adds the shell around the robot at ``home`` to the region of
    interest and draws a share of the look-at points there (module docstring, "Around the
    robot").  ``max_candidates`` > ``n_candidates``: while fewer than ``2 n`` candidates
    are kept, another ``n_candidates`` poses are drawn, up to ``max_candidates`` in all
    (a cramped scene, where most poses touch it, still gets a choice of views).
    Deterministic for a given ``seed``.  ``info``, when given, is filled with the kept
    candidates, the picks and their gains.  The environment is left at ``home``.
    """
    rng = np.random.default_rng(seed)
    robot = env.robot
    info = info if info is not None else StartViewInfo()
    home = robot.configuration("home")
    seeds = [robot.configuration(k) for k in ("home", "retract", "vertical")]
    grid = make_grid(env)
    roi = roi_mask(grid, env, roi_radius, robot_shell)
    info.roi_voxels = int(roi.sum())
    limit = max(n_candidates, max_candidates or 0)
    batch: list[tuple[np.ndarray, np.ndarray]] = [(home, env.target.copy())]  # (q, look)
    covers = []
    while True:
        for q, look in batch:
            env.reset(q)
            if env.contacts() or true_clearance(env) < min_clearance:
                continue
            info.candidates.append(q)
            info.look_at.append(np.asarray(look))
            covers.append(frame_coverage(env, q, grid, width, height))
        if len(info.candidates) >= 2 * n or info.tried >= limit:
            break
        poses = _candidate_poses(
            env, rng, min(n_candidates, limit - info.tried), roi_radius, robot_shell
        )
        info.tried += len(poses)
        batch = []
        for T, look in poses:
            q_ik = solve_camera_ik(robot, T, seeds)
            if q_ik is None:
                continue
            info.solved += 1
            batch.append((q_ik, look))
        if not poses:
            break
    covered = np.zeros(grid.shape, dtype=bool)
    for _ in range(min(n, len(covers))):
        best, best_key = -1, (0, 0)
        for i, c in enumerate(covers):
            if i in info.picked:
                continue
            key = (int((c & roi & ~covered).sum()), int((c & ~covered).sum()))
            if key > best_key:
                best, best_key = i, key
        if best < 0 or best_key[0] == 0:
            break
        info.picked.append(best)
        info.gains.append(best_key[0])
        covered |= covers[best]
    info.covered_roi = int((covered & roi).sum())
    env.reset("home")
    return [info.candidates[i].copy() for i in info.picked]
