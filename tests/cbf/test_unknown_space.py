"""The known-free-space barrier: gradient, value and pruning bound against brute force over
the boundary obstacle cells, each sphere's clearance against brute force over EVERY
obstacle cell, known-free sources (start volume, known_free boxes, known planes)."""

import mujoco
import numpy as np
import pytest
from scipy.spatial import cKDTree
from scipy.special import logsumexp

from kinova_splat.cbf import BarrierSpec, MapView, SceneInfo
from kinova_splat.cbf.barriers.environment import prune_bound
from kinova_splat.cbf.barriers.unknown_space import UnknownSpaceBarrier
from kinova_splat.cbf.registry import build_barrier
from kinova_splat.errors import ConfigError
from kinova_splat.sim.known_space import known_free_boxes
from kinova_splat.splat.mapping.occupancy import FREE, OccupancyGrid
from tests.cbf.helpers import ctx_at, fd_grad

FLOOR = [((0.0, 0.0, 1.0), 0.0)]
CORNERS = np.array([[i, j, k] for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)], float)


def _grid(voxel=0.04, lower=(-0.7, -0.8, -0.12), upper=(0.9, 0.8, 1.3)):
    return OccupancyGrid(lower=lower, upper=upper, voxel=voxel)


def _set(grid, free=None, occupied=None):
    """Write observed states directly (as integrated frames would)."""
    for mask, lo in ((free, -grid.clamp), (occupied, grid.clamp)):
        if mask is not None:
            grid.log_odds[mask] = lo
            grid.touched[mask] = True


def _voxel_centres(grid):
    ijk = np.stack(np.meshgrid(*[np.arange(n) for n in grid.shape], indexing="ij"), -1)
    return grid.lower + (ijk + 0.5) * grid.voxel  # [nx, ny, nz, 3]


def _brute_cells(grid, planes=(), outside=True, boundary=True):
    """Obstacle-cell centres by the definition: non-FREE voxels (+ a shell outside the box),
    less cells whose eight corners all lie on the non-safe side of a plane; ``boundary``:
    only those with a face neighbour (inside the padded array) that is not one of them."""
    obst = grid.state() != FREE
    lower = grid.lower
    if outside:
        obst = np.pad(obst, 1, constant_values=True)
        lower = lower - grid.voxel
    ijk = np.argwhere(obst)
    C = lower + (ijk + 0.5) * grid.voxel
    keep = np.ones(len(C), bool)
    for n, d in planes:
        n = np.asarray(n, float)
        corners = C[:, None, :] + 0.5 * grid.voxel * CORNERS[None]  # [N, 8, 3]
        keep &= ~np.all(corners @ n <= d, axis=1)
    ijk, C = ijk[keep], C[keep]
    if not boundary:
        return C
    cells = set(map(tuple, ijk))
    shape = obst.shape
    faces = [(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)]
    bnd = []
    for i, c in enumerate(map(tuple, ijk)):
        for f in faces:
            nb = (c[0] + f[0], c[1] + f[1], c[2] + f[2])
            inside = all(0 <= nb[a] < shape[a] for a in range(3))
            if inside and nb not in cells:
                bnd.append(i)
                break
    return C[bnd]


def _brute(bar, robot, grid, planes=(), outside=True):
    """Exact soft-min over ALL obstacle cells, per-pair clearances, the cells (numpy)."""
    C = _brute_cells(grid, planes, outside)
    P = robot.sphere_centers()[robot.spheres.moving]
    d = np.linalg.norm(P[:, None, :] - C[None, :, :], axis=2)
    rho = d - bar.radii[:, None] - 0.5 * np.sqrt(3.0) * grid.voxel
    return float(-logsumexp(-bar.beta * rho) / bar.beta), rho, C


def _free_ball_grid(robot, rng, voxel=0.04, radius=0.5, p_occ=0.02, p_unknown=0.03):
    """A free ball around the arm at home with random occupied/unknown voxels inside,
    unknown outside."""
    g = _grid(voxel)
    robot.update(robot.configuration("home"))
    c0 = robot.sphere_centers().mean(axis=0)
    X = _voxel_centres(g)
    ball = np.linalg.norm(X - c0, axis=-1) < radius
    u = rng.uniform(size=g.shape)
    _set(g, free=ball & (u > p_occ + p_unknown), occupied=ball & (u < p_occ))
    return g


def _free_own(grid, robot, q):
    """Make the voxels holding the sphere centres at ``q`` free."""
    robot.update(q)
    own = np.zeros(grid.shape, bool)
    own[tuple(grid.index_of(robot.sphere_centers())[0].T)] = True
    _set(grid, free=own)


def _configs(robot, n, seed, scale=0.2):
    rng = np.random.default_rng(seed)
    home = robot.configuration("home")
    return [home] + [home + rng.normal(size=robot.nq) * scale for _ in range(n - 1)]


def test_gradient_matches_finite_differences(robot):
    rng = np.random.default_rng(0)
    grid = _free_ball_grid(robot, rng)
    world = MapView(occupancy=grid)
    bar = UnknownSpaceBarrier(robot, planes=FLOOR)
    for q in _configs(robot, 4, seed=1):
        v = bar.evaluate(robot, q, world)
        assert v.valid[0] and np.isfinite(v.h[0])
        G = fd_grad(lambda x: bar.evaluate(robot, x, world).h, q, 1e-6)
        assert np.abs(G).max() > 1e-2  # a live, non-trivial gradient
        np.testing.assert_allclose(v.grad, G, atol=1e-6, rtol=1e-4)


@pytest.mark.parametrize("seed", range(3))
def test_value_and_min_rho_vs_brute_force(robot, seed):
    rng = np.random.default_rng(10 + seed)
    grid = _free_ball_grid(robot, rng)
    world = MapView(occupancy=grid)
    bar = UnknownSpaceBarrier(robot, planes=FLOOR)
    for q in _configs(robot, 3, seed=20 + seed):
        v = bar.evaluate(robot, q, world)
        ref, rho, C = _brute(bar, robot, grid, FLOOR)
        eps = v.info.prune_error_bound
        assert v.info.n_cells == len(C)
        P = robot.sphere_centers()[robot.spheres.moving]
        dist, _ = cKDTree(C).query(P)
        per = dist - bar.radii - 0.5 * np.sqrt(3.0) * grid.voxel
        # min ρ over the boundary: brute-force nearest boundary cell (a k-d tree over them)
        np.testing.assert_allclose(per, rho.min(axis=1), atol=1e-12)
        # centres inside an obstacle cell (their voxel is one): clearance −d_b − r − ½√3v
        ALL = _brute_cells(grid, FLOOR, boundary=False)
        d_all, i_all = cKDTree(ALL).query(P)
        inside = np.max(np.abs(P - ALL[i_all]), axis=1) <= 0.5 * grid.voxel
        rho_in = -dist - bar.radii - 0.5 * np.sqrt(3.0) * grid.voxel
        ref_all = min(ref, float(rho_in[inside].min(initial=np.inf)))
        # reported h ≤ exact h ≤ reported h + 2·bound
        assert v.h[0] - 1e-12 <= ref_all <= v.h[0] + 2 * eps + 1e-12
        # the boundary loses nothing: for every centre outside the obstacle cells the
        # nearest boundary cell is as near as the nearest obstacle cell of ANY kind
        assert (~inside).sum() >= len(P) // 2
        np.testing.assert_allclose(dist[~inside], d_all[~inside], atol=1e-12)
        assert len(ALL) > 3 * len(C)
        per_ref = np.where(inside, np.minimum(per, rho_in), per)
        assert abs(v.info.min_rho - per_ref.min()) < 1e-12
        fin = np.isfinite(v.info.per_sphere_min)
        np.testing.assert_allclose(v.info.per_sphere_min[fin], per_ref[fin], atol=1e-12)
        assert np.all(per[~fin] > per.min() + v.info.delta - 1e-12)


@pytest.mark.parametrize("seed", range(4))
def test_pruning_error_bound_on_random_grids(robot, seed):
    rng = np.random.default_rng(100 + seed)
    grid = _grid(0.05)
    X = _voxel_centres(grid)
    u = rng.uniform(size=grid.shape)
    c = rng.uniform((-0.1, -0.2, 0.3), (0.4, 0.2, 0.7))
    ball = np.linalg.norm(X - c, axis=-1) < rng.uniform(0.3, 0.6)
    _set(grid, free=ball & (u > 0.05) | (u > 0.8), occupied=ball & (u < 0.02))
    q = robot.configuration("home") + rng.normal(size=7) * 0.3
    _free_own(grid, robot, q)  # the soft-min part of the row: no centre inside
    world = MapView(occupancy=grid)
    for tol in (1e-2, 1e-4):
        bar = UnknownSpaceBarrier(robot, planes=FLOOR, prune_tol=tol)
        v = bar.evaluate(robot, q, world)
        assert bar.prune_error <= tol * (1 + 1e-9)
        ref, rho, _ = _brute(bar, robot, grid, FLOOR)
        h_kept = v.h[0] + bar.prune_error
        n_far = rho.size - v.info.n_terms
        assert 0 <= n_far < rho.size
        # h ≤ h_kept ≤ h + (1/β) log(1 + M_far e^{−βΔ})
        assert ref - 1e-12 <= h_kept <= ref + prune_bound(bar.beta, n_far, bar.delta) + 1e-12
        assert v.h[0] <= ref + 1e-12


def _cells_set(cells, voxel):
    return set(map(tuple, np.round(cells / (0.5 * voxel)).astype(np.int64)))


def test_start_volume_is_not_an_obstacle(robot):
    grid = _grid(0.03)
    robot.update(robot.configuration("home"))
    P, r = robot.sphere_centers(), robot.spheres.radius
    bar = UnknownSpaceBarrier(robot)
    before = _cells_set(bar.cells_of(grid, boundary=False), grid.voxel)
    assert grid.mark_free_spheres(P, r) > 0
    after = _cells_set(bar.cells_of(grid, boundary=False), grid.voxel)
    X = _voxel_centres(grid).reshape(-1, 3)
    corners = X[:, None, :] + 0.5 * grid.voxel * CORNERS[None]  # [V, 8, 3]
    inside = np.zeros(len(X), bool)
    centre_in = np.zeros(len(X), bool)
    for p, rs in zip(P, r):
        inside |= np.all(np.linalg.norm(corners - p, axis=2) <= rs, axis=1)
        centre_in |= np.linalg.norm(X - p, axis=1) <= rs
    key = _cells_set(X[inside], grid.voxel)
    assert key and not (key & after) and key <= before
    # voxels only partly inside a sphere stay obstacles (only the body's volume is known)
    partial = _cells_set(X[centre_in & ~inside], grid.voxel)
    assert partial and partial <= after
    assert before - after == key


def test_known_free_box_site_is_not_an_obstacle(robot):
    xml = """<mujoco><worldbody>
      <site name="known_free_aisle" type="box" pos="0.3 0.1 0.5" size="0.2 0.15 0.1"
            quat="0.6542 0.2690 0.6538 0.2687"/>
      <site name="other" type="sphere" pos="0 0 0" size="0.2"/>
    </worldbody></mujoco>"""
    boxes = known_free_boxes(mujoco.MjModel.from_xml_string(xml))
    assert len(boxes) == 1
    center, half, R = boxes[0]
    np.testing.assert_allclose(center, [0.3, 0.1, 0.5])
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
    grid = _grid(0.03)
    bar = UnknownSpaceBarrier(robot)
    before = _cells_set(bar.cells_of(grid, boundary=False), grid.voxel)
    assert grid.mark_free_box(center, half, R) > 0
    cells = _cells_set(bar.cells_of(grid, boundary=False), grid.voxel)
    X = _voxel_centres(grid).reshape(-1, 3)
    corners = X[:, None, :] + 0.5 * grid.voxel * CORNERS[None]
    loc = np.abs((corners - center) @ R)  # box coordinates of every corner
    inside = np.all(loc <= half + 1e-12, axis=(1, 2))
    centre_loc = np.abs((X - center) @ R)
    assert inside.sum() > 20
    assert not (_cells_set(X[inside], grid.voxel) & cells)
    outside = np.any(centre_loc > half, axis=1)
    assert _cells_set(X[outside], grid.voxel) <= cells
    # exactly the voxels entirely inside the box stop being obstacles
    assert before - cells == _cells_set(X[inside], grid.voxel)


def test_known_free_site_must_be_a_static_box():
    from kinova_splat.errors import SceneFormatError

    bad_type = (
        '<mujoco><worldbody><site name="known_free" type="sphere" size="0.1"/></worldbody></mujoco>'
    )
    moving = """<mujoco><worldbody><body name="b"><joint type="slide"/><geom size="0.1"/>
      <site name="known_free_m" type="box" size="0.1 0.1 0.1"/></body></worldbody></mujoco>"""
    for xml in (bad_type, moving):
        with pytest.raises(SceneFormatError):
            known_free_boxes(mujoco.MjModel.from_xml_string(xml))


def test_cells_below_a_known_plane_are_not_obstacles(robot):
    grid = _grid(0.04, lower=(-0.3, -0.3, -0.19), upper=(0.3, 0.3, 0.3))  # a z layer straddles 0
    for planes in (FLOOR, [((0.3, -0.2, 1.0), 0.0537)]):
        bar = UnknownSpaceBarrier(robot, planes=planes, outside=False)
        cells = bar.cells_of(grid, boundary=False)
        n, d = np.asarray(planes[0][0], float), planes[0][1]
        X = _voxel_centres(grid).reshape(-1, 3)
        corners = X[:, None, :] + 0.5 * grid.voxel * CORNERS[None]
        below = np.all(corners @ n <= d, axis=1)
        assert below.any() and (~below).any()
        assert _cells_set(cells, grid.voxel) == _cells_set(X[~below], grid.voxel)
        bnd = bar.cells_of(grid)  # the boundary: the layer above the plane, nothing below
        assert _cells_set(bnd, grid.voxel) == _cells_set(
            _brute_cells(grid, planes, outside=False), grid.voxel
        )
    # by configuration the planes are the scene's
    b = build_barrier(BarrierSpec("unknown_space"), robot, SceneInfo(planes=FLOOR))
    assert isinstance(b, UnknownSpaceBarrier) and b.candidate_check
    np.testing.assert_allclose(b.normals, [[0.0, 0.0, 1.0]])
    assert len(b.cells_of(grid, boundary=False)) < len(
        UnknownSpaceBarrier(robot).cells_of(grid, boundary=False)
    )
    with pytest.raises(ConfigError, match="prune_tol"):
        build_barrier(BarrierSpec("unknown_space", {"prune_tl": 1e-3}), robot)


def test_sign_unknown_vs_large_free_region(robot):
    home = robot.configuration("home")
    grid = _grid(0.04, lower=(-1.0, -1.0, -0.1), upper=(1.2, 1.0, 1.5))
    world = MapView(occupancy=grid)
    bar = UnknownSpaceBarrier(robot, planes=FLOOR)
    assert bar.evaluate(robot, home, world).h[0] < -0.05  # everything unknown
    _set(grid, free=np.ones(grid.shape, bool))
    world.update(world.gmap)
    v = bar.evaluate(robot, home, world)
    assert v.h[0] > 0.1 and v.valid[0]  # only the shell outside the box remains
    # an unknown pocket around one sphere (the rest free): negative again
    robot.update(home)
    p = robot.sphere_centers()[-1]
    X = _voxel_centres(grid)
    pocket = np.linalg.norm(X - p, axis=-1) < 0.12
    grid.log_odds[pocket], grid.touched[pocket] = 0.0, False
    world.update(world.gmap)
    assert bar.evaluate(robot, home, world).h[0] < -0.05


def test_no_grid_or_no_obstacle_cell_is_inactive(robot):
    bar = UnknownSpaceBarrier(robot)
    ctx = ctx_at(robot, robot.configuration("home"))
    assert ctx.world.occupancy is None
    rows, v = bar.rows(ctx)
    assert np.isinf(v.h[0]) and not v.valid[0] and not rows.valid[0] and rows.b[0] < -1e19
    grid = _grid(0.1)
    _set(grid, free=np.ones(grid.shape, bool))
    v = UnknownSpaceBarrier(robot, outside=False).evaluate(
        robot, robot.configuration("home"), MapView(occupancy=grid)
    )
    assert np.isinf(v.h[0]) and not v.valid[0]


def test_index_once_per_map_version_and_grid_state(robot):
    rng = np.random.default_rng(5)
    grid = _free_ball_grid(robot, rng)
    q = robot.configuration("home")
    _free_own(grid, robot, q)
    world = MapView(occupancy=grid)
    a, b = UnknownSpaceBarrier(robot, planes=FLOOR), UnknownSpaceBarrier(robot, planes=FLOOR)
    ha = a.evaluate(robot, q, world).h[0]
    b.evaluate(robot, q, world)
    assert a.index is b.index  # shared by the map view
    first = a.index
    a.evaluate(robot, q, world)
    assert a.index is first  # same version: no rebuild
    # a frame integrated into the grid, then the map view updated: the new state is seen
    robot.update(q)
    p = robot.sphere_centers()[-1]
    blob = np.linalg.norm(_voxel_centres(grid) - p - [0.09, 0.0, 0.0], axis=-1) < 0.05
    _set(grid, occupied=blob)
    world.update(world.gmap)
    v = a.evaluate(robot, q, world)
    assert a.index is not first and v.h[0] < ha
    ref, _, _ = _brute(a, robot, grid, FLOOR)
    assert v.h[0] <= ref <= v.h[0] + 2 * v.info.prune_error_bound
    # marking known-free space is seen without a map update (the grid's known revision)
    second = a.index
    grid.mark_free_spheres(robot.sphere_centers(), robot.spheres.radius)
    a.evaluate(robot, q, world)
    assert a.index is not second
    assert set(v.info.log()) == {
        "unknown_min_rho",
        "unknown_terms",
        "unknown_cells",
        "unknown_prune_bound",
    }
