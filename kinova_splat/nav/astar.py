"""The ground robot's nominal planner: A* on a 2-D occupancy grid (paper §IV-B).

The unicycle maps the scene online and replans on the occupancy of the current map, so
the planner works on a 2-D grid of three states, the codes of
:class:`~kinova_splat.splat.mapping.occupancy.OccupancyGrid`: ``UNKNOWN`` (0), ``FREE`` (1)
and ``OCCUPIED`` (2).  Grid layout (shared by every function here): ``occupancy_2d[i, j]``
is the cell ``[x0 + i·h, x0 + (i+1)·h) × [y0 + j·h, y0 + (j+1)·h)`` for ``origin = (x0,
y0)`` [m] (the lower corner of cell ``[0, 0]``) and ``resolution = h`` [m]; its centre is
``origin + (i + ½, j + ½)·h``.  That is the layout of the 3-D grid's x–y plane, so
:func:`project_occupancy` passes it on unchanged.

:func:`plan_2d`:

* **blocked** cells: ``OCCUPIED`` ones, and ``UNKNOWN`` ones by default
  (``unknown="obstacle"``): space not yet observed free is not free, as for the arm's
  unknown-space barrier.  With ``unknown="obstacle"`` the space outside the grid counts as
  blocked too (it is unobserved); with ``unknown="free"`` (an optimistic planner, or a goal
  region that the map has not seen yet) unknown cells and the outside are passable;
* **inflation**: a cell is passable when it is not blocked and the Euclidean distance
  transform (``scipy.ndimage.distance_transform_edt``) puts its centre at least
  ``robot_radius + margin`` from every blocked cell centre.  The default ``margin = h/√2``
  (half a cell's diagonal) makes that a guarantee on the continuous geometry: every point
  of a blocked cell lies within ``h/√2`` of its centre, so the robot's disc centred on a
  passable cell's centre overlaps no blocked cell (between two centres, along a move, it
  may come up to ``h/2``, on a diagonal ``h/√2``, closer);
* **A\\***: 8-connected moves between passable cells, of cost ``h`` (straight) or ``h√2``
  (diagonal), with no corner cutting (a diagonal move needs both cells beside it
  passable, so the path never squeezes between two blocked corners); heuristic the octile
  distance ``h·(max(|Δi|, |Δj|) + (√2 − 1)·min(|Δi|, |Δj|))``, which is the exact cost on an
  empty grid, hence admissible and consistent: the first time the goal leaves the heap
  its cost is optimal (``tests/nav/test_astar.py`` checks it against Dijkstra on the same
  graph).  Written with :mod:`heapq`; ties on ``f`` go to the smaller heuristic;
* a start or goal whose cell is not passable (in the inflation, in an obstacle, unknown)
  is **released** to the nearest passable cell (Euclidean, between cell centres);
* the result is ``[k, 2]`` waypoints [m]: ``start_xy``, then the centre of every cell of
  the path, then ``goal_xy`` when the goal's own cell is passable (otherwise the path ends
  at the released cell's centre: the goal itself may be in an obstacle or in unknown
  space).  Consecutive waypoints are at most ``h√2`` apart, except after a released
  start (the first segment then joins the start to its released cell);
* an **unreachable** goal (its released cell is not in the start's connected component)
  raises :class:`NoPathError` (``unreachable="raise"``, default), or, with
  ``unreachable="closest"``, the path goes to the reachable cell nearest the goal (the
  online planner's "go as far as the map allows": with unknown space blocked, the goal is
  usually unreachable until the robot has seen the rooms in between; the nearest cell
  may be a dead end, e.g. against the wall of the goal's room: exploring is not this
  planner's job).  Finding that out expands the whole reachable component: the cost of an
  unreachable query is that of a full Dijkstra.

:func:`project_occupancy` collapses a 3-D :class:`OccupancyGrid` over the robot's height
band; :class:`GroundTruthOccupancy` rasterises an MJCF scene's geometry to the same layout
with MuJoCo (the "perfect map" planner, and the tests' reference).  :func:`nav_start_goal`
reads the scene's ``nav_start`` / ``nav_goal`` numerics; :data:`INDOOR_SCENE` is the
indoor scene of the perception experiments (``scenes/nav/indoor.xml``).

>>> import numpy as np
>>> occ = np.full((20, 10), FREE, dtype=np.int8)
>>> occ[10, :8] = OCCUPIED  # a wall with a gap at the top
>>> path = plan_2d(occ, 0.1, (0.0, 0.0), (0.25, 0.25), (1.75, 0.25), robot_radius=0.0)
>>> bool(path[:, 1].max() > 0.8), round(float(path_length(path)), 2)
(True, 2.0)
"""

from __future__ import annotations

import heapq
import math
from pathlib import Path

import mujoco
import numpy as np
from scipy import ndimage

from kinova_splat._validate import as_array, check_scalar
from kinova_splat.errors import ConfigError, KinovaSplatError, ParameterError, SceneFormatError
from kinova_splat.nav.scenes import SCENES_DIR, NavScene
from kinova_splat.splat.mapping.occupancy import FREE, OCCUPIED, UNKNOWN, OccupancyGrid

INDOOR_SCENE = SCENES_DIR / "indoor.xml"
"""The indoor multi-room scene of the ground robot's perception experiments."""

DEFAULT_Z_BAND = (0.1, 0.4)
"""Default height band [m] of the ground robot (:class:`~kinova_splat.nav.ground.Unicycle`
with radius 0.2: its spheres span z ∈ [0, 0.4]).  It starts at 10 cm, not at the floor,
and ends at the robot's top, because the map's extreme layers are seldom observed free:
with 5 cm voxels and the robot's camera at 0.3 m (60° vertical field of view, three
160 × 120 frames at the indoor scene's start), among the columns seen free over most of
the band the 5–10 cm layer stayed unknown in 18 % (voxels beside the grazing floor) and
the 40–45 cm layer in 23 % (near the image's top border), the 10–35 cm layers in none.
Since a column is free only when its whole band is, the band (0.05, 0.45) left 156 cells
reachable from the start against 2056 for this one.  The price: obstacles lower than 10 cm
(a lamp's 3 cm base, a rug) do not block the plan."""

_SQRT2 = math.sqrt(2.0)
_UNKNOWN_MODES = ("obstacle", "free")
_UNREACHABLE_MODES = ("raise", "closest")


class NoPathError(KinovaSplatError, RuntimeError):
    """No passable route joins the start to the goal on the occupancy grid.

    ``start_cell`` and ``goal_cell`` are the (released) grid indices of the query and
    ``reachable`` the number of cells reachable from the start (0 when the grid has no
    passable cell at all)."""

    def __init__(self, message: str, start_cell=None, goal_cell=None, reachable: int = 0):
        super().__init__(message)
        self.start_cell = start_cell
        self.goal_cell = goal_cell
        self.reachable = reachable


# ---------------------------------------------------------------------------- helpers
def _check_grid(occupancy_2d) -> np.ndarray:
    occ = np.asarray(occupancy_2d)
    if occ.ndim != 2 or occ.shape[0] < 1 or occ.shape[1] < 1:
        raise ParameterError(f"occupancy_2d: expected a non-empty [nx, ny] grid, got {occ.shape}")
    if occ.dtype.kind not in "iub":
        raise ParameterError(
            f"occupancy_2d: expected integer codes UNKNOWN={UNKNOWN}, FREE={FREE}, "
            f"OCCUPIED={OCCUPIED}, got dtype {occ.dtype}"
        )
    bad = ~np.isin(occ, (UNKNOWN, FREE, OCCUPIED))
    if bad.any():
        raise ParameterError(
            f"occupancy_2d: values must be UNKNOWN={UNKNOWN}, FREE={FREE} or OCCUPIED="
            f"{OCCUPIED}; got {np.unique(occ[bad]).tolist()}"
        )
    return occ


def cell_index(xy, resolution: float, origin) -> tuple[int, int]:
    """Grid index ``(i, j)`` of the cell holding the point ``xy`` [2] (may lie outside the
    grid: the caller checks)."""
    ij = np.floor((np.asarray(xy, float) - np.asarray(origin, float)) / float(resolution))
    return int(ij[0]), int(ij[1])


def cell_centers(idx, resolution: float, origin) -> np.ndarray:
    """World centres [k, 2] m of the cells ``idx`` [k, 2]."""
    return np.asarray(origin, float) + (np.asarray(idx, float) + 0.5) * float(resolution)


def path_length(waypoints) -> float:
    """Length [m] of the polyline ``waypoints`` [k, 2] (0 for a single point)."""
    w = as_array("waypoints", waypoints, (None, 2))
    return float(np.linalg.norm(np.diff(w, axis=0), axis=1).sum()) if len(w) > 1 else 0.0


def blocked_cells(occupancy_2d, unknown: str = "obstacle") -> np.ndarray:
    """Bool [nx, ny]: the cells :func:`plan_2d` treats as obstacles (``OCCUPIED``, and
    ``UNKNOWN`` when ``unknown="obstacle"``)."""
    occ = _check_grid(occupancy_2d)
    if unknown not in _UNKNOWN_MODES:
        raise ParameterError(f"unknown: expected one of {list(_UNKNOWN_MODES)}, got {unknown!r}")
    blocked = occ == OCCUPIED
    if unknown == "obstacle":
        blocked |= occ == UNKNOWN
    return blocked


def passable_cells(
    occupancy_2d,
    resolution: float,
    robot_radius: float,
    unknown: str = "obstacle",
    margin: float | None = None,
) -> np.ndarray:
    """Bool [nx, ny]: the cells a robot of ``robot_radius`` [m] may occupy (module
    docstring: not blocked, centre at least ``robot_radius + margin`` from every blocked
    cell centre; ``margin`` defaults to ``resolution/√2``)."""
    h = float(check_scalar("resolution", resolution, lo=0.0, lo_open=True))
    r = float(check_scalar("robot_radius", robot_radius, lo=0.0))
    m = h / _SQRT2 if margin is None else float(check_scalar("margin", margin, lo=0.0))
    blocked = blocked_cells(occupancy_2d, unknown)
    if unknown == "obstacle":  # the outside of the grid is unobserved: blocked as well
        blocked = np.pad(blocked, 1, constant_values=True)
    if not blocked.any():
        passable = np.ones(blocked.shape, dtype=bool)
    else:
        dist = ndimage.distance_transform_edt(~blocked) * h  # [m] to a blocked centre
        passable = ~blocked & (dist >= r + m - 1e-9)
    return passable[1:-1, 1:-1] if unknown == "obstacle" else passable


def _release(passable: np.ndarray, ij: tuple[int, int]) -> tuple[int, int] | None:
    """``ij`` when passable, else the nearest passable cell (None when there is none)."""
    if passable[ij]:
        return ij
    if not passable.any():
        return None
    _, ind = ndimage.distance_transform_edt(~passable, return_indices=True)
    return int(ind[0][ij]), int(ind[1][ij])


# ---------------------------------------------------------------------------- A*
def _astar(
    passable: np.ndarray,
    start: tuple[int, int],
    goal: tuple[int, int],
    extra: np.ndarray | None = None,
) -> tuple[list[int], list[int], bytearray, int]:
    """A* from ``start`` to ``goal`` on the passable cells (8-connected, no corner cutting).

    Works on the grid padded with one ring of impassable cells (no bounds checks), with
    flat indices ``p = (i + 1)·W + (j + 1)``, ``W = ny + 2``, and costs in units of the
    cell size; ``extra`` [nx, ny] ≥ 0 multiplies the length of a move by ``1 + extra`` of
    the cell it enters (the heuristic, the plain octile distance, stays admissible).
    Returns ``(parent, path, closed, goal_p)``: ``path`` the padded flat
    indices from start to goal (empty when unreachable), ``closed`` the expanded cells
    (the whole reachable component when the goal is unreachable)."""
    nx, ny = passable.shape
    W = ny + 2
    grid = np.zeros((nx + 2, W), dtype=bool)
    grid[1:-1, 1:-1] = passable
    ok = grid.ravel().tolist()
    n = len(ok)
    if extra is None:
        cost = [1.0] * n
    else:
        ex = np.zeros((nx + 2, W))
        ex[1:-1, 1:-1] = extra
        cost = (1.0 + ex).ravel().tolist()
    s = (start[0] + 1) * W + start[1] + 1
    t = (goal[0] + 1) * W + goal[1] + 1
    ti, tj = divmod(t, W)
    # the octile heuristic of every cell, in one vectorised pass
    di = np.abs(np.arange(nx + 2) - ti)[:, None]
    dj = np.abs(np.arange(W) - tj)[None, :]
    hh = (np.maximum(di, dj) + (_SQRT2 - 1.0) * np.minimum(di, dj)).ravel().tolist()
    inf = math.inf
    g = [inf] * n
    parent = [-1] * n
    closed = bytearray(n)
    straight = (W, -W, 1, -1)
    diagonal = ((W + 1, W, 1), (W - 1, W, -1), (-W + 1, -W, 1), (-W - 1, -W, -1))
    g[s] = 0.0
    heap: list[tuple[float, float, int]] = [(hh[s], hh[s], s)]
    push, pop = heapq.heappush, heapq.heappop
    while heap:
        _, _, p = pop(heap)
        if closed[p]:
            continue
        closed[p] = 1
        if p == t:
            break
        gp = g[p]
        for off in straight:
            q = p + off
            gq = gp + cost[q]
            if ok[q] and not closed[q] and gq < g[q]:
                g[q] = gq
                parent[q] = p
                push(heap, (gq + hh[q], hh[q], q))
        for off, side_i, side_j in diagonal:  # no corner cutting: both side cells passable
            q = p + off
            gq = gp + _SQRT2 * cost[q]
            if ok[q] and not closed[q] and gq < g[q] and ok[p + side_i] and ok[p + side_j]:
                g[q] = gq
                parent[q] = p
                push(heap, (gq + hh[q], hh[q], q))
    path: list[int] = []
    if closed[t]:
        p = t
        while p != -1:
            path.append(p)
            p = parent[p]
        path.reverse()
    return parent, path, closed, t


def _unpad(flat: list[int] | np.ndarray, ny: int) -> np.ndarray:
    """Grid indices [k, 2] of padded flat indices."""
    i, j = np.divmod(np.asarray(flat, dtype=np.int64), ny + 2)
    return np.stack([i - 1, j - 1], axis=1)


def plan_2d(
    occupancy_2d,
    resolution: float,
    origin,
    start_xy,
    goal_xy,
    robot_radius: float,
    unknown: str = "obstacle",
    margin: float | None = None,
    unreachable: str = "raise",
    clearance_cost: float = 0.0,
    clearance_range: float = 0.5,
) -> np.ndarray:
    """Shortest 8-connected path [k, 2] m from ``start_xy`` to ``goal_xy`` on an occupancy
    grid (A*, module docstring).

    ``clearance_cost`` ``w`` ≥ 0 (default 0: the shortest path) makes cells near obstacles
    dearer: a move into a cell whose centre lies ``d`` beyond the inflation radius costs
    ``1 + w·max(0, 1 − d/clearance_range)`` times its length, so routes keep to the middle
    of doorways and corridors where they can, without closing any passage the inflation
    leaves open.

    ``occupancy_2d`` [nx, ny] of ``UNKNOWN`` / ``FREE`` / ``OCCUPIED``; ``resolution`` [m]
    and ``origin`` [2] m (lower corner of cell ``[0, 0]``); ``robot_radius`` [m] inflates
    the blocked cells by ``robot_radius + margin`` (``margin`` default ``resolution/√2``).
    ``unknown``: ``"obstacle"`` (default: unknown cells and the outside of the grid are
    impassable) or ``"free"``.  ``unreachable``: ``"raise"`` (default,
    :class:`NoPathError`) or ``"closest"`` (path to the reachable cell nearest the goal).

    A start or goal outside the grid raises :class:`~kinova_splat.errors.ParameterError`;
    a grid without a single passable cell raises :class:`NoPathError`.  Cost (one core of
    the 2-core development machine, under load): 0.12 s for the indoor scene's 21 m route
    on its 5 cm ground truth (246 × 166 cells, 16 000 expanded: the route doubles back, so
    the heuristic prunes little), 27 ms on the 10 cm grid, 13 ms for a 2 m query at 5 cm;
    the inflation's distance transform is 6 ms of it.  An unreachable goal costs a search
    of the start's whole component (0.1 s at 5 cm when the indoor scene's second doorway
    is closed).
    """
    occ = _check_grid(occupancy_2d)
    h = float(check_scalar("resolution", resolution, lo=0.0, lo_open=True))
    org = as_array("origin", origin, (2,))
    a = as_array("start_xy", start_xy, (2,))
    b = as_array("goal_xy", goal_xy, (2,))
    if unreachable not in _UNREACHABLE_MODES:
        raise ParameterError(
            f"unreachable: expected one of {list(_UNREACHABLE_MODES)}, got {unreachable!r}"
        )
    passable = passable_cells(occ, h, robot_radius, unknown, margin)
    nx, ny = occ.shape
    extra = None
    w = float(check_scalar("clearance_cost", clearance_cost, lo=0.0))
    if w > 0:
        rng = float(check_scalar("clearance_range", clearance_range, lo=0.0, lo_open=True))
        m = h / _SQRT2 if margin is None else float(margin)
        blocked = blocked_cells(occ, unknown)
        if blocked.any():
            d = ndimage.distance_transform_edt(~blocked) * h - (float(robot_radius) + m)
            extra = w * np.clip(1.0 - d / rng, 0.0, 1.0)
    cells: dict[str, tuple[int, int]] = {}
    for name, xy in (("start_xy", a), ("goal_xy", b)):
        ij = cell_index(xy, h, org)
        if not (0 <= ij[0] < nx and 0 <= ij[1] < ny):
            hi = org + h * np.array([nx, ny])
            raise ParameterError(
                f"{name} = {xy.tolist()} lies outside the grid [{org[0]:g}, {hi[0]:g}] × "
                f"[{org[1]:g}, {hi[1]:g}] m"
            )
        cells[name] = ij
    s = _release(passable, cells["start_xy"])
    t = _release(passable, cells["goal_xy"])
    if s is None or t is None:
        raise NoPathError(
            f"plan_2d: no passable cell on the {nx} × {ny} grid for a robot of radius "
            f"{float(robot_radius):g} m (unknown={unknown!r})",
            cells["start_xy"],
            cells["goal_xy"],
        )
    goal_released = t != cells["goal_xy"]
    parent, path, closed, _ = _astar(passable, s, t, extra)
    if not path:
        reach = np.flatnonzero(np.frombuffer(bytes(closed), dtype=np.uint8))
        if unreachable == "raise":
            raise NoPathError(
                f"plan_2d: the goal {b.tolist()} (cell {t}) is not reachable from the start "
                f"{a.tolist()} (cell {s}): {len(reach)} cells reachable, unknown={unknown!r}, "
                f"robot_radius={float(robot_radius):g} m",
                s,
                t,
                len(reach),
            )
        # the search closed the whole component, every cell with its optimal cost (the
        # heuristic is consistent): the parents already hold the path to the nearest one
        d = np.sum((cell_centers(_unpad(reach, ny), h, org) - b) ** 2, axis=1)
        p = int(reach[int(np.argmin(d))])
        goal_released = True
        while p != -1:
            path.append(p)
            p = parent[p]
        path.reverse()
    pts = [a[None], cell_centers(_unpad(path, ny), h, org)]
    if not goal_released:
        pts.append(b[None])
    way = np.vstack(pts)
    keep = np.r_[True, np.any(np.abs(np.diff(way, axis=0)) > 1e-12, axis=1)]
    return way[keep]


# ---------------------------------------------------------------------------- 3-D map
def band_layers(grid: OccupancyGrid, z_band) -> tuple[int, int]:
    """Voxel layers ``k0:k1`` of ``grid`` that overlap the height band ``z_band``."""
    zb = as_array("z_band", z_band, (2,))
    if not zb[1] > zb[0]:
        raise ParameterError(f"z_band: expected (z_lo, z_hi) with z_hi > z_lo, got {zb.tolist()}")
    lz, v, nz = float(grid.lower[2]), grid.voxel, grid.shape[2]
    k0 = max(int(math.floor((zb[0] - lz) / v + 1e-9)), 0)
    k1 = min(int(math.ceil((zb[1] - lz) / v - 1e-9)), nz)
    if k1 <= k0:
        raise ParameterError(
            f"z_band = {zb.tolist()} m does not overlap the grid's heights "
            f"[{lz:g}, {lz + nz * v:g}] m"
        )
    return k0, k1


def project_occupancy(grid: OccupancyGrid, z_band) -> tuple[np.ndarray, float, np.ndarray]:
    """The 2-D occupancy [nx, ny] of a 3-D :class:`OccupancyGrid` over the robot's height
    band ``z_band = (z_lo, z_hi)`` [m], with its ``resolution`` (the voxel) [m] and
    ``origin`` (``grid.lower[:2]``) [2] m.

    The band takes every voxel layer that overlaps it (``[z_lo, z_hi]`` rounded out to the
    voxel layers).  A column is ``OCCUPIED`` if any of its band's voxels is occupied,
    ``FREE`` if all of them are observed free, else ``UNKNOWN``: the robot may stand only
    where the whole band was seen empty.  Keep ``z_lo`` above the floor's voxel layer
    (otherwise every column holding floor points is occupied): :data:`DEFAULT_Z_BAND`
    starts at 10 cm.  Space the robot occupies at its start is never observed (the camera
    does not see its own body): mark it free first (``grid.mark_free_box`` /
    ``mark_free_spheres``), as the arm does.
    """
    if not isinstance(grid, OccupancyGrid):
        raise ParameterError(f"grid: expected an OccupancyGrid, got {type(grid).__name__}")
    k0, k1 = band_layers(grid, z_band)
    band = grid.state()[:, :, k0:k1]
    occ2d = np.full(band.shape[:2], UNKNOWN, dtype=np.int8)
    occ2d[np.all(band == FREE, axis=2)] = FREE
    occ2d[np.any(band == OCCUPIED, axis=2)] = OCCUPIED
    return occ2d, float(grid.voxel), grid.lower[:2].astype(float).copy()


# ---------------------------------------------------------------------------- ground truth
def _scene_path(scene: NavScene | str | Path) -> Path:
    if isinstance(scene, NavScene):
        if scene.path is None:
            raise SceneFormatError(
                f"navigation scene {scene.name!r} has no MJCF geometry (a PLY map): "
                "no ground-truth occupancy"
            )
        return Path(scene.path)
    if isinstance(scene, str) and (SCENES_DIR / f"{scene}.xml").is_file():
        return SCENES_DIR / f"{scene}.xml"
    p = Path(scene)
    if not p.is_file():
        raise SceneFormatError(f"navigation scene {str(p)!r}: no such file")
    return p


def nav_start_goal(scene: NavScene | str | Path) -> tuple[np.ndarray, np.ndarray]:
    """The scene's start pose ``nav_start`` [3] (x, y [m], heading θ [rad]) and goal
    ``nav_goal`` [2] (x, y [m]), from its custom numerics; a scene without them (or with
    the wrong sizes) raises :class:`~kinova_splat.errors.ConfigError`."""
    path = _scene_path(scene)
    model = (
        scene.model
        if isinstance(scene, NavScene) and scene.model is not None
        else mujoco.MjModel.from_xml_path(str(path))
    )
    out = []
    for name, size in (("nav_start", 3), ("nav_goal", 2)):
        nid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_NUMERIC, name)
        if nid < 0:
            raise ConfigError(f"navigation scene {path} lacks the custom numeric {name}")
        adr, n = model.numeric_adr[nid], model.numeric_size[nid]
        val = np.array(model.numeric_data[adr : adr + n], dtype=float)
        if val.shape != (size,) or not np.all(np.isfinite(val)):
            raise ConfigError(f"{path}: {name} must hold {size} finite values, got {val.tolist()}")
        out.append(val)
    return out[0], out[1]


class GroundTruthOccupancy:
    """The exact 2-D occupancy of an MJCF scene over a height band (the "perfect map").

    A cell is ``OCCUPIED`` when its column, the box ``cell × [z_lo, z_hi]``, meets a
    group-0 geom (MuJoCo's ``mj_geomDistance`` between the geom and a probe box of the
    column's size, ≤ 0: touching counts), ``FREE`` otherwise; there is no unknown.  Planes
    are half-spaces (as in MuJoCo) and are tested in closed form: the floor plane ``z = 0``
    lies below any band with ``z_lo > 0``.  Each geom is tested only on the cells of its
    world bounding box; height fields are skipped.

    ``scene``: a :class:`~kinova_splat.nav.scenes.NavScene`, the name of a file of
    ``scenes/nav`` (e.g. ``"indoor"``) or an MJCF path (no numerics needed).
    ``resolution`` [m]; ``z_band`` [m] (default :data:`DEFAULT_Z_BAND`); ``bounds`` ``((x0,
    y0), (x1, y1))`` [m] of the grid (default: the box of the non-plane geoms, rounded
    out to multiples of the resolution).  :meth:`like` builds one on the layout of an
    :class:`OccupancyGrid` (same cells as :func:`project_occupancy`, band rounded to its
    voxel layers).  Attributes: ``occupancy`` (int8 [nx, ny]), ``resolution``, ``origin``
    [2], ``z_band`` (the band used), ``path`` (the MJCF file).  Cost: 0.1 s for the
    indoor scene at 5 cm, 40 ms at 10 cm (one core).
    """

    def __init__(
        self,
        scene: NavScene | str | Path,
        resolution: float = 0.05,
        z_band=DEFAULT_Z_BAND,
        bounds=None,
    ):
        self.path = _scene_path(scene)
        self.robot_radius = scene.robot_radius if isinstance(scene, NavScene) else None
        self.resolution = float(check_scalar("resolution", resolution, lo=0.0, lo_open=True))
        zb = as_array("z_band", z_band, (2,))
        if not zb[1] > zb[0]:
            raise ParameterError(
                f"z_band: expected (z_lo, z_hi) with z_hi > z_lo, got {zb.tolist()}"
            )
        self.z_band = (float(zb[0]), float(zb[1]))
        model, data, probe = self._compile()
        h = self.resolution
        if bounds is None:
            lo, hi = self._geom_box(model, data)
            lo, hi = np.floor(lo / h - 1e-9) * h, np.ceil(hi / h + 1e-9) * h
        else:
            b = as_array("bounds", bounds, (2, 2))
            lo, hi = b[0], b[1]
            if np.any(hi <= lo):
                raise ParameterError(f"bounds: expected (lower, upper) with upper > lower, got {b}")
        self.origin = lo.astype(float)
        nx, ny = (max(int(math.ceil((hi[k] - lo[k]) / h - 1e-9)), 1) for k in range(2))
        shape = (nx, ny)
        self.occupancy = self._rasterise(model, data, probe, shape)

    @classmethod
    def like(
        cls, scene: NavScene | str | Path, grid: OccupancyGrid, z_band=DEFAULT_Z_BAND
    ) -> GroundTruthOccupancy:
        """The ground truth on ``grid``'s x–y cells, over the voxel layers that
        :func:`project_occupancy` takes for ``z_band``."""
        k0, k1 = band_layers(grid, z_band)
        lz, v = float(grid.lower[2]), grid.voxel
        hi = grid.lower[:2] + v * np.array(grid.shape[:2])
        return cls(scene, v, (lz + k0 * v, lz + k1 * v), (grid.lower[:2], hi))

    # ------------------------------------------------------------------ building
    def _compile(self):
        spec = mujoco.MjSpec.from_file(str(self.path))
        h = self.resolution
        body = spec.worldbody.add_body(name="kinova_splat_occupancy_probe", mocap=True)
        body.add_geom(
            name="kinova_splat_occupancy_probe",
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=[h / 2, h / 2, (self.z_band[1] - self.z_band[0]) / 2],
            group=5,
            contype=0,
            conaffinity=0,
        )
        try:
            model = spec.compile()
        except Exception as exc:  # MuJoCo raises ValueError with the compiler message
            raise SceneFormatError(f"cannot compile {self.path} with a probe: {exc}") from exc
        data = mujoco.MjData(model)
        mujoco.mj_kinematics(model, data)
        probe = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "kinova_splat_occupancy_probe")
        return model, data, probe

    @staticmethod
    def _world_aabb(model, data, g: int) -> tuple[np.ndarray, np.ndarray]:
        c, half = model.geom_aabb[g, :3], model.geom_aabb[g, 3:]
        R = data.geom_xmat[g].reshape(3, 3)
        center = data.geom_xpos[g] + R @ c
        ext = np.abs(R) @ half
        return center - ext, center + ext

    def _geoms(self, model) -> np.ndarray:
        G = mujoco.mjtGeom
        ids = np.flatnonzero(model.geom_group == 0)
        return ids[model.geom_type[ids] != G.mjGEOM_HFIELD]

    def _geom_box(self, model, data) -> tuple[np.ndarray, np.ndarray]:
        lo, hi = np.full(2, np.inf), np.full(2, -np.inf)
        for g in self._geoms(model):
            if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_PLANE:
                continue
            a, b = self._world_aabb(model, data, int(g))
            lo, hi = np.minimum(lo, a[:2]), np.maximum(hi, b[:2])
        if not np.all(np.isfinite(lo)):
            raise SceneFormatError(
                f"{self.path}: no group-0 geom but planes: give bounds= to rasterise it"
            )
        return lo, hi

    def _rasterise(self, model, data, probe: int, shape: tuple[int, int]) -> np.ndarray:
        h, (z0, z1) = self.resolution, self.z_band
        nx, ny = shape
        occ = np.zeros(shape, dtype=bool)
        zc, zh = 0.5 * (z0 + z1), 0.5 * (z1 - z0)
        half = np.array([h / 2, h / 2, zh])
        xs = self.origin[0] + (np.arange(nx) + 0.5) * h
        ys = self.origin[1] + (np.arange(ny) + 0.5) * h
        gdist, ft, xpos = mujoco.mj_geomDistance, np.zeros(6), data.geom_xpos
        for g in self._geoms(model):
            g = int(g)
            if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_PLANE:
                n = data.geom_xmat[g].reshape(3, 3)[:, 2]  # the plane's normal: frame z
                o = data.geom_xpos[g]
                X, Y = np.meshgrid(xs, ys, indexing="ij")
                s = n[0] * (X - o[0]) + n[1] * (Y - o[1]) + n[2] * (zc - o[2])
                occ |= s - np.abs(n) @ half <= 0.0  # the column reaches below the plane
                continue
            a, b = self._world_aabb(model, data, g)
            if a[2] > z1 or b[2] < z0:
                continue
            i0 = max(int(math.floor((a[0] - self.origin[0]) / h)), 0)
            i1 = min(int(math.floor((b[0] - self.origin[0]) / h)), nx - 1)
            j0 = max(int(math.floor((a[1] - self.origin[1]) / h)), 0)
            j1 = min(int(math.floor((b[1] - self.origin[1]) / h)), ny - 1)
            for i in range(i0, i1 + 1):
                for j in range(j0, j1 + 1):
                    if occ[i, j]:
                        continue
                    xpos[probe] = (xs[i], ys[j], zc)
                    if gdist(model, data, g, probe, h, ft) <= 0.0:
                        occ[i, j] = True
        out = np.full(shape, FREE, dtype=np.int8)
        out[occ] = OCCUPIED
        return out

    # ------------------------------------------------------------------ use
    @property
    def shape(self) -> tuple[int, int]:
        return (int(self.occupancy.shape[0]), int(self.occupancy.shape[1]))

    @property
    def layout(self) -> tuple[np.ndarray, float, np.ndarray]:
        """``(occupancy, resolution, origin)``, as :func:`project_occupancy` returns."""
        return self.occupancy, self.resolution, self.origin.copy()

    def plan(self, start_xy, goal_xy, robot_radius: float | None = None, **kwargs) -> np.ndarray:
        """:func:`plan_2d` on the ground truth (``robot_radius`` default: the scene's,
        when it was given as a :class:`NavScene`)."""
        r = self.robot_radius if robot_radius is None else robot_radius
        if r is None:
            raise ParameterError("robot_radius: required for a scene given by name or path")
        return plan_2d(self.occupancy, self.resolution, self.origin, start_xy, goal_xy, r, **kwargs)


__all__ = [
    "band_layers",
    "DEFAULT_Z_BAND",
    "INDOOR_SCENE",
    "GroundTruthOccupancy",
    "NoPathError",
    "blocked_cells",
    "cell_centers",
    "cell_index",
    "nav_start_goal",
    "passable_cells",
    "path_length",
    "plan_2d",
    "project_occupancy",
]
