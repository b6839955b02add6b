"""The k-nearest-cube rows' bookkeeping (mutation testing, issue 31): row names for every
k, diagnostics equal to the one-cube rows' on the same state, and the exact search radius
of ``_CellIndex.box_nearest_k`` on a grid whose few obstacle cubes lie far apart (where a
radius from a nearer centre than the k-th would miss a cube)."""

import numpy as np
import pytest

from kinova_splat.cbf import MapView
from kinova_splat.cbf.barriers.unknown_space import UnknownSpaceBarrier
from kinova_splat.splat.mapping.occupancy import OccupancyGrid
from tests.cbf.test_branches import FLOOR, _edge_of_known_space, _off_centre, _q, _set
from tests.cbf.test_unknown_space_nearest import _box_distance


@pytest.mark.parametrize("k", [1, 2, 3])
def test_row_names_are_one_per_row_and_keep_the_one_cube_names(robot, k):
    bar = UnknownSpaceBarrier(robot, mode="nearest", nearest_k=k)
    names = bar.row_names()
    assert len(names) == bar.n_rows() == k * bar.n_spheres == len(set(names))
    if k == 1:
        assert names == UnknownSpaceBarrier(robot, mode="nearest").row_names()
        assert names[0] == "unknown_space[sphere 0]"
    else:
        assert names[:k] == tuple(f"unknown_space[sphere 0, cube {j}]" for j in range(k))


def test_diagnostics_equal_the_one_cube_rows(robot):
    q0 = _q(robot, 0)
    world = MapView(occupancy=_edge_of_known_space(robot, q0, clearance=0.1))
    q = _off_centre(robot, q0, 0)
    a = UnknownSpaceBarrier(robot, planes=FLOOR, mode="nearest").evaluate(robot, q, world).info
    bar = UnknownSpaceBarrier(robot, planes=FLOOR, mode="nearest", nearest_k=3)
    b = bar.evaluate(robot, q, world).info
    assert b.min_rho == a.min_rho == pytest.approx(float(np.min(a.per_sphere_min)))
    assert b.per_sphere_min.dtype == np.float64
    np.testing.assert_array_equal(b.per_sphere_min, a.per_sphere_min)
    assert b.n_cells == a.n_cells == len(bar.cells_of(world.occupancy)) > 0
    assert b.prune_error_bound == a.prune_error_bound == 0.0
    assert b.delta == a.delta == 0.0
    assert b.n_terms == b.n_pairs == a.n_terms == bar.n_spheres  # every sphere outside
    assert b.n_inside == a.n_inside == 0
    assert b.path == "nearest" and b.branches() == frozenset({"nearest"})
    v = bar.evaluate(robot, q, world)
    assert v.h.dtype == np.float64 and v.grad.dtype == np.float64


def test_far_apart_cubes_are_all_found_in_order(robot):
    """Three obstacle voxels 0.2, 0.5 and 0.9 m from a sphere (everything else free, no
    outer shell): the k-th row is the distance to the k-th cube, and a fourth row is
    padding; a search radius taken from a nearer centre would miss the farther cubes."""
    v = 0.05
    grid = OccupancyGrid(lower=(-1.5, -1.5, -0.5), upper=(1.5, 1.5, 2.0), voxel=v)
    free = np.ones(grid.shape, bool)
    q = robot.configuration("home")
    robot.update(q)
    P = robot.sphere_centers()[np.asarray(robot.spheres.moving, bool)]
    p = P[-1]  # the last moving sphere (the wrist's)
    cubes = []
    for dist, axis in ((0.2, 0), (0.5, 1), (0.9, 2)):
        x = p.copy()
        x[axis] += dist
        i = tuple(grid.index_of(x[None])[0][0])
        free[i] = False
        cubes.append(grid.centers(np.array([i]))[0])
    _set(grid, free=free)
    world = MapView(occupancy=grid)
    bar = UnknownSpaceBarrier(robot, mode="nearest", nearest_k=4, outside=False, activation=5.0)
    val = bar.evaluate(robot, q, world)
    H = val.h.reshape(bar.n_spheres, 4)
    C = np.array(cubes)
    D = np.sort(_box_distance(P, C, v), axis=1)  # [S, 3]
    np.testing.assert_allclose(H[:, :3], D - bar.radii[:, None], rtol=0, atol=1e-12)
    assert np.all(np.isinf(H[:, 3])) and not val.valid.reshape(-1, 4)[:, 3].any()
