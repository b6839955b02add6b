"""Each distance row's clearance against one written out by hand: a one-sphere robot at a
known distance from one obstacle (a Gaussian, an unknown cell, a plane), so that the
sphere radius, the row's margin and the cell ball enter with the signs the docstrings give.
(Written against the survivors of the mutation run, docs/mutation.md.)"""

import numpy as np
import pytest

from kinova_splat.cbf import MapView, StepContext
from kinova_splat.cbf.barriers.environment import EnvironmentBarrier, avar_factor
from kinova_splat.cbf.barriers.halfspace import HalfSpaceBarrier
from kinova_splat.cbf.barriers.per_gaussian import PerGaussianBarrier
from kinova_splat.cbf.barriers.unknown_space import UnknownSpaceBarrier
from kinova_splat.nav.robots import PointKinematics
from kinova_splat.splat.gaussian_map import GaussianMap
from kinova_splat.splat.mapping.occupancy import OccupancyGrid

R, MARGIN = 0.05, 0.007


def _one_gaussian(x=0.4, sigma=0.01):
    return GaussianMap.from_arrays(
        np.array([[x, 0.0, 0.0]]), np.full((1, 3), sigma), np.full((1, 3), 0.5), np.full(1, 0.9)
    )


def test_environment_clearance_is_distance_minus_avar_radius_and_margin():
    robot = PointKinematics(radius=R)
    robot.update(np.zeros(3))
    world = MapView(_one_gaussian())
    c = avar_factor(0.3) * 0.01
    for mode in ("composite", "per_sphere"):
        bar = EnvironmentBarrier(robot, margin=MARGIN, mode=mode, activation=1.0)
        v = bar.compute(StepContext(robot, np.zeros(3), world))
        assert v.info.min_rho == pytest.approx(0.4 - c - R - MARGIN, abs=1e-12)
        assert v.h[0] == pytest.approx(0.4 - c - R - MARGIN - bar.prune_error, abs=1e-12)
        np.testing.assert_allclose(bar.radii, [R + MARGIN])


def test_per_gaussian_clearance():
    robot = PointKinematics(radius=R)
    robot.update(np.zeros(3))
    bar = PerGaussianBarrier(robot, margin=MARGIN, activation=1.0)
    v = bar.compute(StepContext(robot, np.zeros(3), MapView(_one_gaussian())))
    assert v.h[0] == pytest.approx(0.4 - avar_factor(0.3) * 0.01 - R - MARGIN, abs=1e-12)


def test_halfspace_clearance():
    robot = PointKinematics(radius=R)
    robot.update(np.array([0.0, 0.0, 0.3]))
    bar = HalfSpaceBarrier(robot, planes=[((0.0, 0.0, 1.0), 0.1)], margin=MARGIN)
    v = bar.compute(StepContext(robot, np.zeros(3), MapView()))
    assert v.h[0] == pytest.approx(0.3 - 0.1 - R - MARGIN, abs=1e-12)


@pytest.mark.parametrize("outside", [True, False])
def test_unknown_space_clearance_to_one_unknown_cell(outside):
    """Every cell free but one: the row is the distance to that cell's centre less the
    sphere radius, the margin and the cell's circumscribed ball (and the pruning bound);
    the cell size of the index, the index's cache and the shell outside the box do not
    change it."""
    grid = OccupancyGrid(lower=(-0.5, -0.5, -0.5), upper=(0.5, 0.5, 0.5), voxel=0.1)
    grid.log_odds[:] = -grid.clamp
    grid.touched[:] = True
    i = tuple(grid.index_of(np.array([[0.25, 0.05, 0.05]]))[0][0])
    grid.log_odds[i], grid.touched[i] = 0.0, False
    centre = grid.lower + (np.array(i) + 0.5) * grid.voxel
    robot = PointKinematics(radius=R)
    p = np.array([-0.12, 0.03, -0.02])
    robot.update(p)
    world = MapView(occupancy=grid)
    d = np.linalg.norm(p - centre) - R - MARGIN - 0.5 * np.sqrt(3.0) * grid.voxel
    values = []
    for cell in (None, 0.07, 0.3):
        bar = UnknownSpaceBarrier(robot, margin=MARGIN, outside=outside, cell=cell)
        v = bar.compute(StepContext(robot, np.zeros(3), world))
        np.testing.assert_allclose(bar.radii, [R + MARGIN])
        if not outside:
            assert v.info.n_cells == 1 and v.info.min_rho == pytest.approx(d, abs=1e-12)
            assert v.h[0] == pytest.approx(d - bar.prune_error, abs=1e-12)
            assert 0.0 < bar.prune_error <= bar.prune_tol * (1 + 1e-9)
        else:  # the shell outside the box is farther: the cell still binds
            assert v.info.min_rho == pytest.approx(d, abs=1e-12)
        values.append(v.h[0])
        again = bar.compute(StepContext(robot, np.zeros(3), world))
        assert again.h[0] == v.h[0]
    np.testing.assert_allclose(values, values[0], atol=1e-12)
    # the grid changes (the cell becomes free): the next evaluation sees it
    grid.mark_free_box(centre, np.full(3, 0.06))
    bar2 = UnknownSpaceBarrier(robot, margin=MARGIN, outside=outside)
    bar2.compute(StepContext(robot, np.zeros(3), world))
    v2 = bar2.compute(StepContext(robot, np.zeros(3), world))
    assert not outside or v2.h[0] > values[0] + 0.03  # the shell binds now
    if not outside:
        assert np.isinf(v2.h[0])


def test_unknown_space_centre_in_the_first_voxel_of_the_grid():
    """A centre in the grid's first voxel along an axis (index 0) is inside the grid."""
    grid = OccupancyGrid(lower=(0.0, 0.0, 0.0), upper=(0.4, 0.4, 0.4), voxel=0.1)
    grid.log_odds[:] = -grid.clamp
    grid.touched[:] = True
    grid.log_odds[3, 3, 3], grid.touched[3, 3, 3] = 0.0, False
    robot = PointKinematics(radius=0.02)
    robot.update(np.array([0.05, 0.05, 0.05]))
    bar = UnknownSpaceBarrier(robot, outside=False)
    v = bar.compute(StepContext(robot, np.zeros(3), MapView(occupancy=grid)))
    assert v.info.softmin is not None and v.h[0] > 0
