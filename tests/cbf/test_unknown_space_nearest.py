"""The unknown-space rows with each sphere's exact clearance to the obstacle cubes
(``mode="nearest"``, issue 27 "no chatter"): brute force over every obstacle cube, the
flat-wall property the ball clearance lacks, finite differences on the outside and inside
branches, padding rows, and forward invariance of a filtered approach into unknown
space."""

import numpy as np
import pytest

from kinova_splat.cbf import MapView
from kinova_splat.cbf.barriers.unknown_space import SQRT3_2, UnknownSpaceBarrier
from kinova_splat.cbf.interface import StepContext
from kinova_splat.errors import UnknownNameError
from kinova_splat.splat.mapping.occupancy import OccupancyGrid
from tests.cbf.helpers import fd_check_branch, filtered_approach
from tests.cbf.test_branches import (
    FLOOR,
    _edge_of_known_space,
    _off_centre,
    _q,
    _set,
    _unknown_pocket,
)


def _box_distance(P, C, v):
    """[N, M] distance of points P [N, 3] to the axis-aligned cubes of side v centred at
    C [M, 3] (the Euclidean norm of the per-axis excess beyond the half side)."""
    e = np.maximum(np.abs(P[:, None, :] - C[None, :, :]) - 0.5 * v, 0.0)
    return np.linalg.norm(e, axis=2)


def _moving_centres(robot, q):
    robot.update(q)
    return robot.sphere_centers()[np.asarray(robot.spheres.moving, bool)]


@pytest.mark.parametrize("seed", [0, 1, 3, 5])
def test_rows_are_the_exact_distance_to_every_obstacle_cube(robot, seed):
    """Every row equals its sphere's distance to the nearest of *all* obstacle cubes (the
    interior ones too: the boundary suffices), less radius and margin; it is never below
    the circumscribed-ball clearance and at most (½√3 − ½)·v above it."""
    q0 = _q(robot, seed)
    grid = _edge_of_known_space(robot, q0, clearance=0.1)
    world = MapView(occupancy=grid)
    q = _off_centre(robot, q0, seed)
    bar = UnknownSpaceBarrier(robot, planes=FLOOR, mode="nearest", activation=2.0)
    v = bar.evaluate(robot, q, world)
    assert v.valid.all() and "nearest" in v.info.branches()
    P = _moving_centres(robot, q)
    every = bar.cells_of(grid, boundary=False)
    assert len(every) > len(bar.cells_of(grid))  # the region has an interior
    ref = _box_distance(P, every, grid.voxel).min(axis=1) - bar.radii
    np.testing.assert_allclose(v.h, ref, rtol=0, atol=1e-12)
    ball = (
        np.linalg.norm(P[:, None] - every[None], axis=2).min(axis=1)
        - bar.radii
        - SQRT3_2 * grid.voxel
    )
    assert np.all(v.h >= ball - 1e-12)
    assert np.all(v.h <= ball + (SQRT3_2 - 0.5) * grid.voxel + 1e-12)
    # the next-state check has no shortcut for these rows: it evaluates h(q + u·dt)
    ctx = StepContext.at(robot, q, np.zeros(robot.nu), world)
    assert bar.next_value_bound(ctx, v, np.zeros(robot.nu)) is None
    h, valid = bar.values(ctx)
    np.testing.assert_array_equal(h, v.h)
    np.testing.assert_array_equal(valid, v.valid)


def test_along_a_flat_wall_the_gradient_is_the_walls_normal(robot):
    """A centre moving parallel to a flat wall of unknown voxels keeps the same clearance
    and the same gradient direction (the wall's normal) at every position, on and off the
    voxel centres; the circumscribed-ball clearance of the same cells has a bump per voxel
    (what turned the composite row's normal from step to step)."""
    v = 0.04
    grid = OccupancyGrid(lower=(-0.6, -0.6, 0.0), upper=(0.6, 0.6, 1.2), voxel=v)
    free = np.ones(grid.shape, bool)
    free[:, :, : int(round(0.4 / v))] = False  # unknown below z = 0.4: a flat wall
    _set(grid, free=free)
    bar = UnknownSpaceBarrier(robot, mode="nearest", outside=False)
    world = MapView(occupancy=grid)
    bar._refresh(world, grid)
    cells = bar.cells
    xs = np.linspace(-0.1, 0.1, 41)  # five voxels, at quarter-voxel steps
    P = np.stack([xs, np.full_like(xs, 0.013), np.full_like(xs, 0.47)], axis=1)
    d, X, _ = cells.box_nearest(P)
    np.testing.assert_allclose(d, 0.07, rtol=0, atol=1e-12)
    n = (P - X) / d[:, None]
    np.testing.assert_allclose(n, np.tile([0.0, 0.0, 1.0], (len(P), 1)), atol=1e-12)
    ball = np.linalg.norm(P[:, None] - cells.centres[None], axis=2).min(axis=1) - SQRT3_2 * v
    assert np.ptp(ball) > 1e-3  # the ball clearance's bump along the same wall


@pytest.mark.parametrize("seed", [0, 1, 3])
def test_nearest_branch_matches_finite_differences(robot, seed):
    q0 = _q(robot, seed)
    world = MapView(occupancy=_edge_of_known_space(robot, q0, clearance=0.1))
    q = _off_centre(robot, q0, seed)
    bar = UnknownSpaceBarrier(robot, planes=FLOOR, mode="nearest")
    v = fd_check_branch(bar, robot, q, world, "nearest")
    assert v.h.shape == (bar.n_rows(),) == (int(np.sum(robot.spheres.moving)),)
    assert v.valid.sum() > 3 and "inside" not in v.info.branches()
    assert len(bar.row_names()) == bar.n_rows()


def test_inside_branch_and_padding(robot):
    q0 = _q(robot, 3)
    world = MapView(occupancy=_unknown_pocket(robot, q0))
    q = _off_centre(robot, q0, 3, size=0.005)
    bar = UnknownSpaceBarrier(robot, planes=FLOOR, mode="nearest", activation=0.05)
    v = fd_check_branch(bar, robot, q, world, "inside")
    assert v.info.n_inside == 1 and v.h.min() < 0
    k = int(np.argmin(v.h))
    assert v.valid[k]
    # the inside row: minus the depth to the nearest boundary centre, radius and cell ball
    P = _moving_centres(robot, q)
    cells = bar.cells_of(world.occupancy)
    depth = np.linalg.norm(cells - P[k], axis=1).min()
    assert v.h[k] == pytest.approx(-depth - bar.radii[k] - SQRT3_2 * world.occupancy.voxel)
    # rows beyond the activation distance are padding: +inf, no gradient
    assert not v.valid.all()
    assert np.all(np.isinf(v.h[~v.valid])) and not np.any(v.grad[~v.valid])
    assert np.all(v.h[v.valid] < 0.05)


def test_unknown_mode_is_a_typed_error(robot):
    with pytest.raises(UnknownNameError, match="nearest"):
        UnknownSpaceBarrier(robot, mode="bogus")


def test_filtered_approach_into_unknown_space_keeps_every_row_nonnegative(robot):
    """Forward invariance on the model: a nominal that drives the arm into unknown space
    for 80 steps, filtered with the nearest-boundary rows, keeps every live row ≥ 0 (the
    model step q + u·dt, at the filter's checked next state), and the arm moves."""
    q0 = _q(robot, 0)
    world = MapView(occupancy=_edge_of_known_space(robot, q0, clearance=0.12))
    bar = UnknownSpaceBarrier(robot, planes=FLOOR, mode="nearest")
    moved = filtered_approach(robot, bar, world, q0)
    assert moved > 0.05  # it did not stand still
