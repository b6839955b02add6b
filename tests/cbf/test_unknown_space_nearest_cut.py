"""The exact unknown-space rows cut nothing (issue 31, survivors of
``UnknownSpaceBarrier._refresh``): with ``mode="nearest"`` the barrier's cut and its error
bound stay zero, where the soft-min rows over the same map cut."""

import numpy as np
import pytest

from kinova_splat.cbf import MapView
from kinova_splat.cbf.barriers.unknown_space import UnknownSpaceBarrier
from kinova_splat.splat.mapping.occupancy import OccupancyGrid
from tests.cbf.test_branches import FLOOR, _edge_of_known_space, _q, _set


@pytest.mark.parametrize("k", [1, 3])
def test_exact_rows_prune_nothing_even_where_no_cube_is_left(robot, k):
    """The exact rows take no soft-min, so they cut no pair: the barrier's cut and its
    error bound are zero after a map update, on a map with obstacle cubes and on one whose
    every cell is known free (the inactive value reports the same cut)."""
    q = robot.configuration("home")
    bar = UnknownSpaceBarrier(robot, planes=FLOOR, mode="nearest", nearest_k=k)
    world = MapView(occupancy=_edge_of_known_space(robot, _q(robot, 0), clearance=0.1))
    bar.evaluate(robot, q, world)
    assert bar.delta == 0.0 and bar.prune_error == 0.0
    grid = OccupancyGrid(lower=(-1.0, -1.0, -0.2), upper=(1.0, 1.0, 1.5), voxel=0.1)
    _set(grid, free=np.ones(grid.shape, bool))
    free_bar = UnknownSpaceBarrier(robot, mode="nearest", nearest_k=k, outside=False)
    val = free_bar.evaluate(robot, q, MapView(occupancy=grid))
    assert not val.valid.any() and val.info.delta == 0.0
    assert free_bar.delta == 0.0 and free_bar.prune_error == 0.0
    # the soft-min rows over the same obstacle map do cut (the contrast the test needs)
    soft = UnknownSpaceBarrier(robot, planes=FLOOR)
    soft.evaluate(robot, q, world)
    assert soft.delta > 0.0 and soft.prune_error > 0.0
