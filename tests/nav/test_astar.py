"""The ground robot's nominal planner (kinova_splat.nav.astar): A* optimality against a
brute-force Dijkstra on the same graph, obstacle/unknown/inflation guarantees, releases and
unreachable goals, the 3-D → 2-D projection of an OccupancyGrid, the MuJoCo ground truth,
the indoor scene (loads, free start and goal, a ≥ 15 m route through two doorways,
most of the flat hidden from the start) and the office scene (loads, free start and goal, a
14–22 m route through two doors, the goal out of sight of the start)."""

import math

import mujoco
import numpy as np
import pytest
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from kinova_splat.errors import KinovaSplatError, ParameterError, SceneFormatError
from kinova_splat.nav.astar import (
    INDOOR_SCENE,
    GroundTruthOccupancy,
    NoPathError,
    blocked_cells,
    cell_centers,
    cell_index,
    nav_start_goal,
    passable_cells,
    path_length,
    plan_2d,
    project_occupancy,
)
from kinova_splat.nav.scenes import SCENES_DIR, clearances, load_nav_scene
from kinova_splat.splat.mapping.occupancy import FREE, OCCUPIED, UNKNOWN, OccupancyGrid

H = 0.1  # m, the hand-made grids' resolution
ORIGIN = np.array([-1.0, 2.0])  # deliberately not (0, 0)
SQ2 = math.sqrt(2.0)


def _center(ij) -> np.ndarray:
    return cell_centers(np.array([ij]), H, ORIGIN)[0]


def _random_grid(seed: int, shape=(24, 18), p_occ=0.25, p_unknown=0.08) -> np.ndarray:
    rng = np.random.default_rng(seed)
    u = rng.random(shape)
    occ = np.full(shape, FREE, dtype=np.int8)
    occ[u < p_occ] = OCCUPIED
    occ[(u >= p_occ) & (u < p_occ + p_unknown)] = UNKNOWN
    return occ


def _dijkstra_cost(passable: np.ndarray, s, t) -> float:
    """Brute force: the 8-connected graph of the passable cells (diagonals only where both
    side cells are passable), shortest distance by scipy's Dijkstra, in metres."""
    nx, ny = passable.shape
    idx = np.arange(nx * ny).reshape(nx, ny)
    rows, cols, w = [], [], []
    for di in (-1, 0, 1):
        for dj in (-1, 0, 1):
            if di == dj == 0:
                continue
            for i in range(nx):
                for j in range(ny):
                    a, b = i + di, j + dj
                    if not (0 <= a < nx and 0 <= b < ny and passable[i, j] and passable[a, b]):
                        continue
                    if di and dj and not (passable[a, j] and passable[i, b]):
                        continue
                    rows.append(idx[i, j])
                    cols.append(idx[a, b])
                    w.append(H * (SQ2 if di and dj else 1.0))
    graph = coo_matrix((w, (rows, cols)), shape=(nx * ny, nx * ny)).tocsr()
    return float(dijkstra(graph, indices=idx[s])[idx[t]])


def _path_cells(path: np.ndarray) -> np.ndarray:
    return np.array([cell_index(p, H, ORIGIN) for p in path])


def _check_moves(cells: np.ndarray, passable: np.ndarray) -> None:
    """Every step is one 8-connected move between passable cells, no corner cutting."""
    assert passable[tuple(cells.T)].all()
    steps = np.diff(cells, axis=0)
    assert np.abs(steps).max() == 1 and np.all(np.abs(steps).sum(axis=1) > 0)
    for c, d in zip(cells[:-1], steps):
        if d[0] and d[1]:
            assert passable[c[0] + d[0], c[1]] and passable[c[0], c[1] + d[1]]


# ---------------------------------------------------------------------------- optimality
@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize(
    ("radius", "p_occ", "p_unknown"),
    [(0.0, 0.25, 0.08), (0.1, 0.03, 0.01)],  # inflated: sparse seeds of obstacles
)
def test_astar_matches_dijkstra(seed, radius, p_occ, p_unknown):
    occ = _random_grid(seed, (30, 24), p_occ, p_unknown)
    passable = passable_cells(occ, H, radius)
    free = np.argwhere(passable)
    rng = np.random.default_rng(100 + seed)
    for _ in range(4):
        s, t = (tuple(int(v) for v in free[k]) for k in rng.choice(len(free), 2, replace=False))
        ref = _dijkstra_cost(passable, s, t)
        if not np.isfinite(ref):
            with pytest.raises(NoPathError) as err:
                plan_2d(occ, H, ORIGIN, _center(s), _center(t), radius)
            assert err.value.start_cell == s and err.value.goal_cell == t
            continue
        path = plan_2d(occ, H, ORIGIN, _center(s), _center(t), radius)
        assert np.allclose(path[0], _center(s)) and np.allclose(path[-1], _center(t))
        cells = _path_cells(path)
        _check_moves(cells, passable)
        assert path_length(path) == pytest.approx(ref, abs=1e-9)


def test_empty_grid_is_the_octile_distance():
    occ = np.full((30, 20), FREE, dtype=np.int8)
    s, t = (3, 4), (25, 12)
    path = plan_2d(occ, H, ORIGIN, _center(s), _center(t), 0.0, unknown="free")
    di, dj = abs(s[0] - t[0]), abs(s[1] - t[1])
    assert path_length(path) == pytest.approx(H * (max(di, dj) + (SQ2 - 1) * min(di, dj)))


# ---------------------------------------------------------------------------- guarantees
def _wall_grid() -> np.ndarray:
    """30 × 20 free cells, a wall at i = 15 with an unknown gap at j 2..5 (a shortcut)
    and a free gap at j 14..18 (the long way)."""
    occ = np.full((30, 20), FREE, dtype=np.int8)
    occ[14:16, :] = OCCUPIED
    occ[14:16, 2:6] = UNKNOWN
    occ[14:16, 14:19] = FREE
    return occ


def test_never_crosses_occupied_or_unknown_and_keeps_the_inflation():
    occ = _wall_grid()
    a, b = _center((4, 3)), _center((26, 3))
    r = 0.12
    path = plan_2d(occ, H, ORIGIN, a, b, r)
    cells = _path_cells(path)
    assert np.all(occ[tuple(cells.T)] == FREE)
    assert cells[:, 1].max() >= 14  # took the free gap, not the unknown shortcut
    # brute force: every path cell centre is r + h/√2 from every blocked cell centre
    blocked = cell_centers(np.argwhere(blocked_cells(occ)), H, ORIGIN)
    d = np.linalg.norm(path[:, None, :] - blocked[None], axis=2).min(axis=1)
    assert d.min() >= r + H / SQ2 - 1e-9
    # the outside of the grid is unobserved: the path keeps the radius from the border too
    lo, hi = ORIGIN, ORIGIN + H * np.array(occ.shape)
    edge = np.minimum(path - lo, hi - path).min(axis=1) + H / 2  # to the outer cell centres
    assert edge.min() >= r + H / SQ2 - 1e-9
    # unknown="free": the shortcut through the unknown gap, shorter
    opt = plan_2d(occ, H, ORIGIN, a, b, r, unknown="free")
    ocells = _path_cells(opt)
    assert np.any(occ[tuple(ocells.T)] == UNKNOWN)
    assert not np.any(occ[tuple(ocells.T)] == OCCUPIED)
    assert path_length(opt) < path_length(path) - 1.0


def test_inflation_closes_a_narrow_corridor():
    occ = np.full((30, 20), OCCUPIED, dtype=np.int8)
    occ[:, 8:13] = FREE  # a corridor 5 cells (0.5 m) wide
    a, b = _center((2, 10)), _center((27, 10))
    # passable centres need r + h/√2 to the walls' centres: the middle row is 0.3 m from them
    assert len(plan_2d(occ, H, ORIGIN, a, b, 0.3 - H / SQ2 - 1e-6)) > 0
    with pytest.raises(NoPathError) as err:
        plan_2d(occ, H, ORIGIN, a, b, 0.3 - H / SQ2 + 1e-3)
    assert isinstance(err.value, KinovaSplatError) and err.value.reachable == 0


def test_release_of_start_and_goal():
    occ = _wall_grid()
    occ[20:24, 2:6] = OCCUPIED
    inside = _center((21, 3))  # the goal is inside an obstacle
    start = _center((16, 10)) + 0.03  # the start is in the wall's inflation
    path = plan_2d(occ, H, ORIGIN, start, inside, 0.1)
    assert np.allclose(path[0], start)
    passable = passable_cells(occ, H, 0.1)
    cells = _path_cells(path)
    assert passable[tuple(cells[1:].T)].all()
    end = tuple(cells[-1])
    assert end != (21, 3) and not np.allclose(path[-1], inside)
    # the released goal is the passable cell nearest the goal cell
    free = np.argwhere(passable)
    best = np.min(np.sum((free - np.array([21, 3])) ** 2, axis=1))
    assert np.sum((np.array(end) - [21, 3]) ** 2) == best


def test_unreachable_goal_raises_or_goes_to_the_closest_cell():
    occ = np.full((30, 20), FREE, dtype=np.int8)
    occ[15, :] = OCCUPIED  # a closed wall
    a, b = _center((3, 10)), _center((25, 10))
    with pytest.raises(NoPathError, match="not reachable") as err:
        plan_2d(occ, H, ORIGIN, a, b, 0.0)
    assert err.value.reachable == int(passable_cells(occ, H, 0.0)[:15].sum())
    path = plan_2d(occ, H, ORIGIN, a, b, 0.0, unreachable="closest")
    assert cell_index(path[-1], H, ORIGIN) == (14, 10)  # beside the wall: radius 0
    with pytest.raises(NoPathError):  # no passable cell at all
        plan_2d(
            np.full((5, 5), UNKNOWN, dtype=np.int8),
            H,
            ORIGIN,
            _center((1, 1)),
            _center((3, 3)),
            0.0,
        )


def test_input_errors():
    occ = np.full((10, 10), FREE, dtype=np.int8)
    a, b = _center((1, 1)), _center((8, 8))
    with pytest.raises(ParameterError, match="values must be"):
        plan_2d(np.full((10, 10), 7), H, ORIGIN, a, b, 0.0)
    with pytest.raises(ParameterError, match="integer codes"):
        plan_2d(occ.astype(float), H, ORIGIN, a, b, 0.0)
    with pytest.raises(ParameterError, match="outside the grid"):
        plan_2d(occ, H, ORIGIN, ORIGIN - 1.0, b, 0.0)
    with pytest.raises(ParameterError, match="unknown"):
        plan_2d(occ, H, ORIGIN, a, b, 0.0, unknown="maybe")
    with pytest.raises(ParameterError, match="unreachable"):
        plan_2d(occ, H, ORIGIN, a, b, 0.0, unreachable="never")
    with pytest.raises(ParameterError, match="robot_radius"):
        plan_2d(occ, H, ORIGIN, a, b, -0.1)


# ---------------------------------------------------------------------------- projection
def test_project_occupancy_of_a_synthetic_grid():
    grid = OccupancyGrid(lower=(-1.0, 2.0, 0.0), upper=(0.0, 3.0, 0.5), voxel=0.1)
    assert grid.shape == (10, 10, 5)
    band = (0.1, 0.35)  # layers 1..3 ([0.1, 0.4] m)
    grid.mark_free_box((-0.5, 2.5, 0.25), (0.52, 0.52, 0.17))  # layers 1..3 free everywhere
    occ2d, res, origin = project_occupancy(grid, band)
    assert occ2d.shape == (10, 10) and res == 0.1 and np.allclose(origin, (-1.0, 2.0))
    assert np.all(occ2d == FREE)

    def set_voxel(i, j, k, value):
        grid.log_odds[i, j, k] = value
        grid.touched[i, j, k] = value != 0

    set_voxel(2, 3, 2, 1.0)  # an occupied voxel in the band
    set_voxel(5, 5, 0, 1.0)  # occupied floor layer, below the band: still free
    set_voxel(6, 6, 4, 1.0)  # occupied above the band: still free
    set_voxel(7, 1, 3, 0.0)  # one unknown voxel in the band
    set_voxel(8, 8, 1, 1.0)  # occupied wins over unknown in the same column
    set_voxel(8, 8, 2, 0.0)
    occ2d, _, _ = project_occupancy(grid, band)
    assert occ2d[2, 3] == OCCUPIED and occ2d[8, 8] == OCCUPIED
    assert occ2d[5, 5] == FREE and occ2d[6, 6] == FREE
    assert occ2d[7, 1] == UNKNOWN
    assert (occ2d == FREE).sum() == 100 - 3
    assert project_occupancy(grid, (0.0, 0.5))[0][5, 5] == OCCUPIED  # the whole column
    with pytest.raises(ParameterError, match="z_band"):
        project_occupancy(grid, (0.3, 0.2))
    with pytest.raises(ParameterError, match="does not overlap"):
        project_occupancy(grid, (0.6, 0.9))
    # the plan runs on the projection directly
    path = plan_2d(occ2d, res, origin, (-0.85, 2.15), (-0.15, 2.65), 0.0)
    assert np.allclose(path[-1], (-0.15, 2.65))
    cells = np.array([cell_index(p, res, origin) for p in path])
    assert np.all(occ2d[tuple(cells.T)] == FREE)


# ---------------------------------------------------------------------------- ground truth
@pytest.fixture(scope="module")
def indoor():
    return load_nav_scene(INDOOR_SCENE)


@pytest.fixture(scope="module")
def gt(indoor):
    return GroundTruthOccupancy(indoor, resolution=0.05)


def test_ground_truth_agrees_with_mujoco_clearance(indoor, gt):
    occ, h, origin = gt.layout
    z0, z1 = gt.z_band
    rng = np.random.default_rng(0)
    cells = np.stack([rng.integers(0, n, 400) for n in occ.shape], axis=1)
    xy = cell_centers(cells, h, origin)
    # a sphere enclosing the cell's column with positive clearance: the column is free
    zc, R = 0.5 * (z0 + z1), math.sqrt(2 * (h / 2) ** 2 + ((z1 - z0) / 2) ** 2)
    clear = clearances(indoor, np.c_[xy, np.full(len(xy), zc)], R) > 0
    assert np.all(occ[tuple(cells[clear].T)] == FREE)
    # a point of the column's axis inside a geom: the column is occupied
    inside = np.zeros(len(xy), dtype=bool)
    for z in np.linspace(z0 + 1e-3, z1 - 1e-3, 5):
        inside |= clearances(indoor, np.c_[xy, np.full(len(xy), z)], 0.0) < 0
    assert inside.sum() > 20 and np.all(occ[tuple(cells[inside].T)] == OCCUPIED)
    # the height band: under the dining table's top and on the rug is free, its legs not
    data = mujoco.MjData(indoor.model)
    mujoco.mj_kinematics(indoor.model, data)

    def geom_cell(name):
        g = mujoco.mj_name2id(indoor.model, mujoco.mjtObj.mjOBJ_GEOM, name)
        return cell_index(data.geom_xpos[g][:2], h, origin)

    assert occ[cell_index((0.1, -0.3), h, origin)] == FREE  # under table_top
    assert occ[cell_index((-3.5, -1.4), h, origin)] == FREE  # on the rug
    for name in ("table_leg_0", "chair_1_leg_2", "coffee_leg_3", "wall_a0", "basket"):
        assert occ[geom_cell(name)] == OCCUPIED, name


def test_ground_truth_layout_of_an_occupancy_grid(indoor):
    grid = OccupancyGrid(lower=(-6.2, -4.2, 0.0), upper=(6.2, 4.2, 1.0), voxel=0.1)
    like = GroundTruthOccupancy.like(indoor, grid, (0.1, 0.45))
    occ2d, res, origin = project_occupancy(grid, (0.1, 0.45))
    assert like.shape == occ2d.shape and like.resolution == res
    assert np.allclose(like.origin, origin) and like.z_band == pytest.approx((0.1, 0.5))
    with pytest.raises(SceneFormatError):
        GroundTruthOccupancy("no_such_scene.xml")
    with pytest.raises(ParameterError, match="robot_radius"):
        GroundTruthOccupancy(INDOOR_SCENE, resolution=0.2).plan((-5, -3), (3.2, 1.8))


# ---------------------------------------------------------------------------- indoor scene
def _wall_span(model, name: str) -> tuple[float, float, float]:
    """x of a wall along y, and its y extent."""
    g = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, name)
    x, y, _ = model.geom_pos[g]
    return float(x), float(y - model.geom_size[g][1]), float(y + model.geom_size[g][1])


def _crossings(path: np.ndarray, x_wall: float) -> list[float]:
    """y of the points where the polyline crosses the line x = x_wall."""
    out = []
    for p, q in zip(path[:-1], path[1:]):
        if (p[0] - x_wall) * (q[0] - x_wall) < 0:
            s = (x_wall - p[0]) / (q[0] - p[0])
            out.append(float(p[1] + s * (q[1] - p[1])))
    return out


def test_indoor_scene_loads_with_a_long_route_through_two_doorways(indoor, gt):
    model = indoor.model
    assert np.all(model.geom_group == 0)
    assert indoor.target_gaussians == 200_000 and indoor.robot_radius == pytest.approx(0.2)
    assert indoor.v_max == pytest.approx(0.3) and indoor.plane_extent is not None
    start, goal = nav_start_goal(indoor)
    assert start.shape == (3,) and goal.shape == (2,)
    r = indoor.robot_radius
    passable = passable_cells(gt.occupancy, gt.resolution, r)
    for xy in (start[:2], goal):
        assert passable[cell_index(xy, gt.resolution, gt.origin)]
    # MuJoCo's exact clearance: the robot's sphere, lifted 1 cm off the floor, touches nothing
    c = clearances(indoor, np.array([[*start[:2], r + 0.01], [*goal, r + 0.01]]), r)
    assert np.all(c > 0.005)
    path = gt.plan(start[:2], goal)
    assert path_length(path) >= 15.0
    doorways = 0
    for lower, upper in (("wall_a0", "wall_a1"), ("wall_b0", "wall_b1")):
        (xa, a0, a1), (xb, b0, b1) = _wall_span(model, lower), _wall_span(model, upper)
        assert xa == xb
        gap = (min(a1, b1), max(a0, b0))  # the doorway: between the wall's two boxes
        assert gap[1] - gap[0] >= 0.9
        ys = _crossings(path, xa)
        assert len(ys) % 2 == 1  # start and goal are on opposite sides of the wall
        assert all(gap[0] < y < gap[1] for y in ys), (lower, ys, gap)
        doorways += int(len(ys) > 0)
    assert doorways == 2


def _visible(model, eye: np.ndarray, targets: np.ndarray) -> np.ndarray:
    """Line of sight from ``eye`` [3] to each target [k, 3] through the group-0 geoms."""
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    group = np.array([1, 0, 0, 0, 0, 0], dtype=np.uint8)
    gid = np.zeros(1, dtype=np.int32)
    out = np.zeros(len(targets), dtype=bool)
    for k, p in enumerate(targets):
        v = p - eye
        L = float(np.linalg.norm(v))
        d = mujoco.mj_ray(model, data, eye, v / L, group, 1, -1, gid)
        out[k] = d < 0 or d >= L - 1e-6
    return out


def test_indoor_scene_is_mostly_hidden_from_the_start(indoor):
    gt = GroundTruthOccupancy(indoor, resolution=0.1)
    start, _ = nav_start_goal(indoor)
    free = np.argwhere(gt.occupancy == FREE)
    xy = cell_centers(free, gt.resolution, gt.origin)
    eye = np.array([start[0], start[1], 0.3])  # the Unicycle's default camera height
    seen = _visible(indoor.model, eye, np.c_[xy, np.full(len(xy), 0.02)])
    hidden = 1.0 - seen.mean()
    assert hidden > 0.6  # whatever the heading: the other rooms are behind walls
    west = xy[:, 0] < -2.0
    assert 0.1 < 1.0 - seen[west].mean() < 0.5  # the alcove and furniture shadows
    # through a 60° (vertical), 4:3 camera looking along the start heading
    half = math.atan(math.tan(math.radians(30)) * 4 / 3)
    ang = np.arctan2(xy[:, 1] - eye[1], xy[:, 0] - eye[0]) - start[2]
    in_view = np.abs((ang + np.pi) % (2 * np.pi) - np.pi) <= half
    assert 1.0 - (seen & in_view).mean() > 0.75


# ---------------------------------------------------------------------------- office scene
OFFICE_SCENE = SCENES_DIR / "office.xml"


def _wall_span_x(model, name: str) -> tuple[float, float, float]:
    """y of a wall along x, and its x extent."""
    g = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, name)
    x, y, _ = model.geom_pos[g]
    return float(y), float(x - model.geom_size[g][0]), float(x + model.geom_size[g][0])


def _crossings_y(path: np.ndarray, y_wall: float, x_lo: float, x_hi: float) -> list[float]:
    """x of the points in [x_lo, x_hi] where the polyline crosses the line y = y_wall."""
    out = []
    for p, q in zip(path[:-1], path[1:]):
        if (p[1] - y_wall) * (q[1] - y_wall) < 0:
            s = (y_wall - p[1]) / (q[1] - p[1])
            x = float(p[0] + s * (q[0] - p[0]))
            if x_lo <= x <= x_hi:
                out.append(x)
    return out


def test_office_scene_loads_with_a_long_route_through_two_doors():
    office = load_nav_scene(OFFICE_SCENE)
    model = office.model
    assert np.all(model.geom_group == 0)
    assert office.target_gaussians == 250_000 and office.robot_radius == pytest.approx(0.2)
    assert office.v_max == pytest.approx(0.3) and office.a_max == pytest.approx(0.6)
    assert office.plane_extent is not None
    start, goal = nav_start_goal(office)
    assert start.shape == (3,) and goal.shape == (2,)
    r = office.robot_radius
    gt = GroundTruthOccupancy(office, resolution=0.1, z_band=(0.1, 0.5))
    passable = passable_cells(gt.occupancy, gt.resolution, r)
    for xy in (start[:2], goal):
        assert passable[cell_index(xy, gt.resolution, gt.origin)]
    # MuJoCo's exact clearance: the robot's sphere, lifted 1 cm off the floor, touches nothing
    c = clearances(office, np.array([[*start[:2], r + 0.01], [*goal, r + 0.01]]), r)
    assert np.all(c > 0.005)
    path = gt.plan(start[:2], goal)
    assert 14.0 <= path_length(path) <= 22.0
    # out of the start office through its door in the corridor's south wall (y = -0.96),
    # into the meeting room through the door in its south wall (y = 0.6)
    for lower, upper in (("wall_cs_0", "wall_cs_1"), ("wall_m_s_0", "wall_m_s_1")):
        (ya, a0, a1), (yb, b0, b1) = _wall_span_x(model, lower), _wall_span_x(model, upper)
        assert ya == yb
        gap = (a1, b0)  # the door: between the wall's two boxes
        assert 0.9 <= gap[1] - gap[0] <= 1.0 + 1e-9
        xs = _crossings_y(path, ya, a0, b1)
        assert len(xs) == 1 and gap[0] < xs[0] < gap[1], (lower, xs, gap)
    # the goal is out of sight of the start's camera (0.35 m), on the floor and at 0.3 m
    eye = np.array([start[0], start[1], 0.35])
    assert not _visible(model, eye, np.array([[*goal, 0.02], [*goal, 0.3]])).any()


def test_clearance_cost_keeps_routes_off_walls_without_closing_passages():
    """A 3 m wide corridor with a wall along y = 0: the shortest route from one end to the
    other hugs the wall at the inflation radius; with the clearance cost it keeps
    ``clearance_range`` more where the corridor allows, and a doorway just wider than the
    inflation stays open (the same route length bound as without the cost)."""
    h = 0.1
    occ = np.full((60, 30), FREE, dtype=np.int8)
    occ[:, 0] = OCCUPIED  # the wall at y ∈ [0, 0.1]
    a, b = (0.35, 0.35), (5.65, 0.35)
    plain = plan_2d(occ, h, (0.0, 0.0), a, b, robot_radius=0.2)
    kept = plan_2d(occ, h, (0.0, 0.0), a, b, robot_radius=0.2, clearance_cost=3.0)
    mid = slice(len(kept) // 3, 2 * len(kept) // 3)
    assert np.max(plain[:, 1]) < 0.4  # grazes the wall
    assert np.min(kept[mid, 1]) >= 0.05 + 0.2 + 0.1 / np.sqrt(2) + 0.5 - 1e-9
    assert path_length(kept) < 1.2 * path_length(plain)
    # a wall across the corridor with a doorway just wide enough for the inflation
    occ2 = occ.copy()
    occ2[30, :] = OCCUPIED
    occ2[30, 12:18] = FREE  # 0.6 m: passable for radius 0.2 + margin 0.07
    p2 = plan_2d(occ2, h, (0.0, 0.0), a, b, robot_radius=0.2, clearance_cost=3.0)
    assert np.linalg.norm(p2[-1] - np.array(b)) < 1e-9  # still reaches the goal
    with pytest.raises(ParameterError):
        plan_2d(occ, h, (0.0, 0.0), a, b, robot_radius=0.2, clearance_cost=-1.0)
