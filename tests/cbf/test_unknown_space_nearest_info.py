"""Diagnostics of the nearest-boundary rows (issue 31, the survivors of ``_nearest``): the
per-sphere minima are the rows' clearances, the summary fields say what the rows are (an
exact minimum: no cut, no pruning bound), and the log carries them."""

import numpy as np

from kinova_splat.cbf import MapView
from kinova_splat.cbf.barriers.unknown_space import UnknownSpaceBarrier
from tests.cbf.test_branches import FLOOR, _edge_of_known_space, _off_centre, _q


def test_nearest_rows_diagnostics(robot):
    q0 = _q(robot, 1)
    grid = _edge_of_known_space(robot, q0, clearance=0.1)
    world = MapView(occupancy=grid)
    q = _off_centre(robot, q0, 1)
    bar = UnknownSpaceBarrier(robot, planes=FLOOR, mode="nearest", activation=0.05)
    v = bar.evaluate(robot, q, world)
    info = v.info
    assert not v.valid.all() and v.valid.any()  # some rows beyond the activation distance
    # every sphere's clearance, live or not; the live rows' values are theirs
    assert np.all(np.isfinite(info.per_sphere_min))
    np.testing.assert_array_equal(v.h[v.valid], info.per_sphere_min[v.valid])
    assert np.all(info.per_sphere_min[~v.valid] >= 0.05)
    assert info.min_rho == float(info.per_sphere_min.min()) == float(v.h[v.valid].min())
    assert info.n_cells == len(bar.cells_of(grid)) > 0
    assert info.prune_error_bound == 0.0 and info.delta == 0.0 and info.n_inside == 0
    assert info.n_terms == info.n_pairs == bar.n_spheres  # one exact minimum per sphere
    log = info.log()
    assert log["unknown_min_rho"] == info.min_rho
    assert log["unknown_cells"] == float(info.n_cells)
    assert log["unknown_prune_bound"] == 0.0
