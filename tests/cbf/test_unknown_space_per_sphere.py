"""The unknown-space row per sphere (issue 27, "no chatter"): finite differences on its
branches, brute force over every boundary cell, its relation to the composite row, and
forward invariance of a filtered approach into unknown space."""

import numpy as np
import pytest
from scipy.special import logsumexp

from kinova_splat.cbf import MapView
from kinova_splat.cbf.barriers.unknown_space import SQRT3_2, UnknownSpaceBarrier
from kinova_splat.cbf.interface import StepContext
from kinova_splat.errors import ParameterError, UnknownNameError
from tests.cbf.helpers import fd_check_branch, filtered_approach
from tests.cbf.test_branches import (
    FLOOR,
    _edge_of_known_space,
    _off_centre,
    _q,
    _unknown_pocket,
)


@pytest.mark.parametrize("seed", [0, 1, 3])
def test_per_sphere_branch_matches_finite_differences(robot, seed):
    q0 = _q(robot, seed)
    world = MapView(occupancy=_edge_of_known_space(robot, q0, clearance=0.1))
    q = _off_centre(robot, q0, seed)
    bar = UnknownSpaceBarrier(robot, planes=FLOOR, mode="per_sphere")
    v = fd_check_branch(bar, robot, q, world, "per_sphere")
    assert v.h.shape == (bar.n_rows(),) == (int(np.sum(robot.spheres.moving)),)
    assert v.valid.sum() > 3 and "inside" not in v.info.branches()
    assert len(bar.row_names()) == bar.n_rows()


def test_per_sphere_rows_against_brute_force_and_the_composite_row(robot):
    """Every live row lies within its pruning bound below the exact soft-min of its sphere
    over every boundary cell; the composite row (a soft-min over all pairs) is below every
    per-sphere row."""
    q0 = _q(robot, 5)
    grid = _edge_of_known_space(robot, q0, clearance=0.1)
    world = MapView(occupancy=grid)
    q = _off_centre(robot, q0, 5)
    per = UnknownSpaceBarrier(robot, planes=FLOOR, mode="per_sphere", activation=1.0)
    comp = UnknownSpaceBarrier(robot, planes=FLOOR)
    v = per.evaluate(robot, q, world)
    c = comp.evaluate(robot, q, world)
    cells = per.cells_of(grid)
    P = robot.sphere_centers()[np.asarray(robot.spheres.moving, bool)]
    rho = (
        np.linalg.norm(P[:, None] - cells[None], axis=2) - per.radii[:, None] - SQRT3_2 * grid.voxel
    )
    ref = -logsumexp(-per.beta * rho, axis=1) / per.beta
    live = v.valid
    assert live.all()  # activation 1 m: every sphere's row is live
    assert np.all(v.h[live] <= ref[live] + 1e-12)
    assert np.all(v.h[live] >= ref[live] - 2 * per.prune_error - 1e-12)
    assert c.h[0] <= v.h[live].min() + 1e-12
    h, valid = per.values(StepContext.at(robot, q, None, world))
    np.testing.assert_array_equal(h, v.h)
    np.testing.assert_array_equal(valid, v.valid)


def test_per_sphere_inside_branch_and_padding(robot):
    q0 = _q(robot, 3)
    world = MapView(occupancy=_unknown_pocket(robot, q0))
    q = _off_centre(robot, q0, 3, size=0.005)
    bar = UnknownSpaceBarrier(robot, planes=FLOOR, mode="per_sphere", activation=0.05)
    v = fd_check_branch(bar, robot, q, world, "inside")
    assert v.info.n_inside == 1 and v.h.min() < 0
    k = int(np.argmin(v.h))
    assert v.valid[k]
    # rows beyond the activation distance are padding: +inf, no gradient
    assert not v.valid.all()
    assert np.all(np.isinf(v.h[~v.valid])) and not np.any(v.grad[~v.valid])


def test_per_sphere_parameters_are_checked(robot):
    with pytest.raises(UnknownNameError, match="mode"):
        UnknownSpaceBarrier(robot, mode="bogus")
    with pytest.raises(ParameterError, match="^activation:"):
        UnknownSpaceBarrier(robot, mode="per_sphere", activation=0.0)


def test_filtered_approach_into_unknown_space_keeps_every_row_nonnegative(robot):
    """Forward invariance on the model: a nominal that drives the arm into unknown space
    for 80 steps, filtered with the per-sphere rows, keeps every live row ≥ 0 (the model
    step q + u·dt, at the filter's checked next state)."""
    q0 = _q(robot, 0)
    world = MapView(occupancy=_edge_of_known_space(robot, q0, clearance=0.12))
    bar = UnknownSpaceBarrier(robot, planes=FLOOR, mode="per_sphere")
    moved = filtered_approach(robot, bar, world, q0)
    assert moved > 0.05  # it did not stand still
