"""The unknown-space rows with each sphere's ``k`` nearest obstacle cubes
(``mode="nearest", nearest_k=k``, issue 27 "no chatter"): brute force over every obstacle
cube, the first row of each sphere against the ``nearest`` row, finite differences on the
outside and inside branches, typed errors, forward invariance, and the paired difference
that is the point of the rows: at the edge of known space a nominal pushing into unknown
space makes the one-cube rows reverse the camera on most steps, the three-cube rows on
almost none."""

import numpy as np
import pytest

from kinova_splat.cbf import MapView, SafetyFilter
from kinova_splat.cbf.barriers.unknown_space import SQRT3_2, UnknownSpaceBarrier
from kinova_splat.errors import ShapeError
from kinova_splat.metrics import reversal_share
from tests.cbf.helpers import fd_check_branch, filtered_approach
from tests.cbf.test_branches import FLOOR, _edge_of_known_space, _off_centre, _q, _unknown_pocket
from tests.cbf.test_unknown_space_nearest import _box_distance, _moving_centres


@pytest.mark.parametrize("seed", [0, 3])
def test_rows_are_the_k_smallest_distances_to_every_obstacle_cube(robot, seed):
    """Rows (s, 0..k−1) are sphere s's k smallest distances to *all* obstacle cubes
    (interior ones too), in order, less radius and margin; row (s, 0) is the ``nearest``
    row of sphere s."""
    q0 = _q(robot, seed)
    grid = _edge_of_known_space(robot, q0, clearance=0.1)
    world = MapView(occupancy=grid)
    q = _off_centre(robot, q0, seed)
    k = 3
    bar = UnknownSpaceBarrier(robot, planes=FLOOR, mode="nearest", nearest_k=k, activation=2.0)
    v = bar.evaluate(robot, q, world)
    assert v.h.shape == (bar.n_rows(),) == (k * bar.n_spheres,)
    assert len(bar.row_names()) == bar.n_rows() and len(set(bar.row_names())) == bar.n_rows()
    assert v.valid.all() and "nearest" in v.info.branches()
    H = v.h.reshape(bar.n_spheres, k)
    P = _moving_centres(robot, q)
    every = bar.cells_of(grid, boundary=False)
    D = np.sort(_box_distance(P, every, grid.voxel), axis=1)[:, :k]
    np.testing.assert_allclose(H, D - bar.radii[:, None], rtol=0, atol=1e-12)
    assert np.all(np.diff(H, axis=1) >= 0)
    one = UnknownSpaceBarrier(robot, planes=FLOOR, mode="nearest", activation=2.0)
    w = one.evaluate(robot, q, world)
    np.testing.assert_array_equal(H[:, 0], w.h)
    np.testing.assert_array_equal(v.grad.reshape(bar.n_spheres, k, -1)[:, 0], w.grad)
    np.testing.assert_array_equal(v.info.per_sphere_min, w.info.per_sphere_min)


def test_rows_beyond_the_activation_are_padding(robot):
    """A row is live exactly where its cube is within ``activation``: +inf and no gradient
    elsewhere (split here at the median of the rows' values)."""
    q0 = _q(robot, 1)
    world = MapView(occupancy=_edge_of_known_space(robot, q0, clearance=0.1))
    q = _off_centre(robot, q0, 1)
    full = UnknownSpaceBarrier(robot, planes=FLOOR, mode="nearest", nearest_k=3, activation=2.0)
    h = full.evaluate(robot, q, world).h
    a = float(np.median(h))
    bar = UnknownSpaceBarrier(robot, planes=FLOOR, mode="nearest", nearest_k=3, activation=a)
    v = bar.evaluate(robot, q, world)
    np.testing.assert_array_equal(v.valid, h < a)
    assert v.valid.any() and not v.valid.all()
    np.testing.assert_array_equal(v.h[v.valid], h[h < a])
    assert np.all(np.isinf(v.h[~v.valid])) and not np.any(v.grad[~v.valid])


@pytest.mark.parametrize("seed", [0, 1])
def test_k_nearest_rows_match_finite_differences(robot, seed):
    """Each row is one cube's distance, smooth outside that cube (ties apart)."""
    q0 = _q(robot, seed)
    world = MapView(occupancy=_edge_of_known_space(robot, q0, clearance=0.1))
    q = _off_centre(robot, q0, seed)
    bar = UnknownSpaceBarrier(robot, planes=FLOOR, mode="nearest", nearest_k=3)
    v = fd_check_branch(bar, robot, q, world, "nearest")
    assert v.valid.sum() > 6 and "inside" not in v.info.branches()


def test_inside_branch_sets_the_spheres_first_row(robot):
    q0 = _q(robot, 3)
    world = MapView(occupancy=_unknown_pocket(robot, q0))
    q = _off_centre(robot, q0, 3, size=0.005)
    bar = UnknownSpaceBarrier(robot, planes=FLOOR, mode="nearest", nearest_k=2, activation=0.05)
    v = fd_check_branch(bar, robot, q, world, "inside")
    assert v.info.n_inside == 1
    H = v.h.reshape(bar.n_spheres, 2)
    s = int(np.argmin(H[:, 0]))
    P = _moving_centres(robot, q)
    depth = np.linalg.norm(bar.cells_of(world.occupancy) - P[s], axis=1).min()
    assert H[s, 0] == pytest.approx(-depth - bar.radii[s] - SQRT3_2 * world.occupancy.voxel)
    assert np.isinf(H[s, 1]) and not v.valid.reshape(-1, 2)[s, 1]


@pytest.mark.parametrize(
    "k, mode",
    [(0, "nearest"), (2.5, "nearest"), (True, "nearest"), (2, "composite"), (3, "per_sphere")],
)
def test_bad_nearest_k_is_a_typed_error(robot, k, mode):
    with pytest.raises(ShapeError, match="nearest_k"):
        UnknownSpaceBarrier(robot, mode=mode, nearest_k=k)


def test_filtered_approach_keeps_every_row_nonnegative(robot):
    q0 = _q(robot, 0)
    world = MapView(occupancy=_edge_of_known_space(robot, q0, clearance=0.12))
    bar = UnknownSpaceBarrier(robot, planes=FLOOR, mode="nearest", nearest_k=3)
    assert filtered_approach(robot, bar, world, q0) > 0.05


def _held_camera(robot, bar, world, q0, seed, steps=100):
    """The camera path [steps + 1, 3] of a filter of ``bar`` alone under a nominal at 80 %
    of the joint limits (random signs: into unknown space), and the smallest live row."""
    filt = SafetyFilter(robot, [bar], world=world)
    q = np.array(q0, float)
    u_ref = 0.8 * robot.control_bounds()[1]
    u_ref = u_ref * np.sign(np.random.default_rng(seed).normal(size=robot.nu))
    cams, hmin = [robot.camera_pose(q)[:3, 3].copy()], np.inf
    for _ in range(steps):
        q = q + filt.solve(q, u_ref).u * filt.config.dt
        cams.append(robot.camera_pose(q)[:3, 3].copy())
        v = bar.evaluate(robot, q, world)
        hmin = min(hmin, float(v.h[v.valid].min()))
    return np.array(cams), hmin


@pytest.mark.parametrize("seed", [0, 3])
def test_three_cubes_per_sphere_end_the_back_and_forth(robot, seed):
    """The paired difference behind the rows (same start, grid and nominal): with one cube
    per sphere the row's gradient jumps between cubes as a sphere crosses the medial axis
    of a concave corner of known space, and the camera reverses on about half of its steps
    (measured: 47–73 % over seeds 0–5); with the three nearest cubes the QP holds every
    face near the sphere at once (0–5 %).  Both keep every row ≥ 0."""
    q0 = _q(robot, seed)
    world = MapView(occupancy=_edge_of_known_space(robot, q0, clearance=0.06, voxel=0.02))
    share = {}
    for k in (1, 3):
        bar = UnknownSpaceBarrier(robot, planes=FLOOR, mode="nearest", nearest_k=k)
        cams, hmin = _held_camera(robot, bar, world, q0, seed)
        assert hmin >= -1e-6
        share[k] = reversal_share(cams)
    assert share[1] > 0.3
    assert share[3] <= 0.1
