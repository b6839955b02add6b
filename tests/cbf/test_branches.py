"""Finite differences on every branch of the composite rows.

A composite barrier computes ``h`` in several ways: the unknown-space row by the soft-min
over the boundary cells (centres outside the unknown region), by the depth of a centre
inside it, with or without pairs cut by the pruning bound, or not at all (no grid); the
environment row by the grid pass (one row or one per sphere, some rows padding), by the
k-d tree for a one-sphere robot, or not at all (an empty map).  Each barrier declares its
branches (``Barrier.branches``) and names the ones an evaluation took
(``info.branches()``); every declared branch has a case here, and the case's
finite-difference check asserts, point by point of its stencil, that it stayed on that
branch (``fd_check_branch``).  The test of the list itself fails when a barrier declares a
branch no case covers.

Branches where ``h`` is not differentiable by construction (``inactive``, ``empty``: no
row) are checked for what they promise instead: an infinite value, a zero gradient and a
padding row that the QP drops.
"""

import numpy as np
import pytest

from kinova_splat.cbf import MapView
from kinova_splat.cbf.barriers.environment import EnvironmentBarrier
from kinova_splat.cbf.barriers.second_order import SecondOrderBarrier
from kinova_splat.cbf.barriers.unknown_space import UnknownSpaceBarrier
from kinova_splat.nav.robots import PointKinematics
from kinova_splat.splat.gaussian_map import GaussianMap
from kinova_splat.splat.mapping.occupancy import OccupancyGrid
from tests.cbf.helpers import ctx_at, fd_check_branch, random_map
from tests.cbf.test_unknown_space import _set
from tests.cbf.test_unknown_space import _voxel_centres as _centres

FLOOR = [((0.0, 0.0, 1.0), 0.0)]


def _q(robot, seed):
    rng = np.random.default_rng(seed)
    return robot.configuration("home") + rng.normal(size=robot.nq) * 0.15


def _off_centre(robot, q, seed, size=0.04):
    """``q`` moved so that the spheres sit off the centres of the balls a grid was built
    around (at the centres the pulls of a ball's boundary cancel and the gradient
    vanishes)."""
    rng = np.random.default_rng(seed)
    d = rng.normal(size=robot.nq)
    return q + size * d / np.linalg.norm(d)


def _edge_of_known_space(robot, q, clearance=0.06, voxel=0.04):
    """Known free space = the union of balls of radius r_s + ``clearance`` around the
    sphere centres at ``q``, unknown elsewhere: every centre is outside the unknown
    region, the soft-min over the boundary sets h (about ``clearance`` − ½√3·v − margin),
    and several spheres' cells weigh in."""
    grid = OccupancyGrid(lower=(-0.7, -0.8, -0.12), upper=(0.9, 0.8, 1.3), voxel=voxel)
    robot.update(q)
    P, r = robot.sphere_centers(), robot.spheres.radius
    X = _centres(grid)
    free = np.zeros(grid.shape, bool)
    for p, rs in zip(P, r):
        free |= np.linalg.norm(X - p, axis=-1) < rs + clearance
    _set(grid, free=free)
    return grid


def _unknown_pocket(robot, q, voxel=0.04):
    """As above with the voxel of one sphere centre made unknown: that centre is inside
    the unknown region, and its depth sets h."""
    grid = _edge_of_known_space(robot, q, clearance=0.15, voxel=voxel)
    robot.update(q)
    p = robot.sphere_centers()[robot.spheres.moving][-3]
    i = tuple(grid.index_of(p[None])[0][0])
    grid.log_odds[i], grid.touched[i] = 0.0, False
    return grid


# ---------------------------------------------------------------- unknown space


# seed 2 is left out: a pair crosses the pruning cut inside its stencil (fd_check_branch
# refuses a stencil over two sets of summed pairs)
@pytest.mark.parametrize("seed", [0, 1, 3])
def test_unknown_space_softmin_branch(robot, seed):
    """The branch that binds at the edge of known space in every run (the gradient of
    ``g = G / tot``)."""
    q0 = _q(robot, seed)
    world = MapView(occupancy=_edge_of_known_space(robot, q0, clearance=0.1))
    q = _off_centre(robot, q0, seed)
    bar = UnknownSpaceBarrier(robot, planes=FLOOR)
    v = fd_check_branch(bar, robot, q, world, "softmin")
    assert 0.0 < v.h[0] < 0.1
    assert "inside" not in v.info.branches()
    # more than one sphere carries weight: the sum over spheres is exercised
    assert np.sum(np.isfinite(v.info.per_sphere_min)) > 1


def test_unknown_space_pruned_and_unpruned(robot):
    """The same state with a cut that drops pairs and with one that keeps every pair: both
    gradients match finite differences, and the pruned value is the lower one."""
    q0 = _q(robot, 7)
    world = MapView(occupancy=_edge_of_known_space(robot, q0, clearance=0.1))
    q = _off_centre(robot, q0, 7)
    coarse = UnknownSpaceBarrier(robot, planes=FLOOR, prune_tol=1e-2)
    v1 = fd_check_branch(coarse, robot, q, world, "pruned", atol=2e-6)
    assert "softmin" in v1.info.branches()
    full = UnknownSpaceBarrier(robot, planes=FLOOR, prune_tol=1e-12)
    v2 = full.evaluate(robot, q, world)
    if "pruned" in v2.info.branches():  # a tight cut at 1e-12 may still drop far pairs
        assert v2.info.n_terms > v1.info.n_terms
    fd_check_branch(full, robot, q, world, "softmin")
    # the pruned row is a lower bound on the fuller one, within both bounds
    assert v1.h[0] <= v2.h[0] + 1e-12
    assert v2.h[0] - v1.h[0] <= 2 * coarse.prune_error + 2 * full.prune_error


def test_unknown_space_inside_branch(robot):
    q0 = _q(robot, 3)
    world = MapView(occupancy=_unknown_pocket(robot, q0))
    q = _off_centre(robot, q0, 3, size=0.005)
    bar = UnknownSpaceBarrier(robot, planes=FLOOR)
    v = fd_check_branch(bar, robot, q, world, "inside")
    assert v.h[0] < 0 and v.info.softmin is None
    # the gradient points the inside centre out toward the nearest boundary cell: moving
    # along +grad raises h (first order)
    g = v.grad[0]
    step = 1e-4 * g / np.linalg.norm(g)
    assert bar.evaluate(robot, q + step, world).h[0] > v.h[0]


def test_unknown_space_inactive_branch(robot):
    bar = UnknownSpaceBarrier(robot)
    q = robot.configuration("home")
    for world in (None, MapView(occupancy=_all_free_grid())):
        w = world if world is not None else MapView()
        if world is not None:
            bar = UnknownSpaceBarrier(robot, outside=False)
        rows, v = bar.rows(ctx_at(robot, q) if world is None else _ctx(robot, q, w))
        assert v.info.branches() == {"inactive"}
        assert np.isinf(v.h[0]) and not np.any(v.grad) and not rows.valid[0]
        assert rows.b[0] < -1e19  # a padding row the QP drops


def _all_free_grid():
    grid = OccupancyGrid(lower=(-0.3, -0.3, 0.0), upper=(0.3, 0.3, 0.3), voxel=0.1)
    _set(grid, free=np.ones(grid.shape, bool))
    return grid


def _ctx(robot, q, world):
    from kinova_splat.cbf import StepContext

    return StepContext.at(robot, q, None, world)


# ---------------------------------------------------------------- environment


def make_near_map():
    """A map around the arm at home whose nearest Gaussians lie a few cm from its spheres."""
    rng = np.random.default_rng(4)
    return random_map(rng, 3000, lo=(0.25, -0.45, 0.05), hi=(0.9, 0.45, 1.0))


@pytest.fixture(scope="module")
def near_map():
    return make_near_map()


@pytest.mark.parametrize("mode,branch", [("composite", "composite"), ("per_sphere", "per_sphere")])
def test_environment_grid_branches(robot, near_map, mode, branch):
    q = _q(robot, 11)
    world = MapView(near_map)
    bar = EnvironmentBarrier(robot, mode=mode, activation=0.12)
    v = fd_check_branch(bar, robot, q, world, branch)
    assert "pruned" in v.info.branches()  # 3000 Gaussians: the cut drops pairs
    fd_check_branch(bar, robot, q, world, "pruned")
    n = 1 if mode == "composite" else robot.spheres.radius.size
    assert bar.n_rows() == n == v.h.size == len(bar.row_names())
    assert v.info.log() == {"env_min_rho": v.info.min_rho, "env_terms": float(v.info.n_terms)}
    if mode == "per_sphere":
        assert "inactive_rows" in v.info.branches()
        fd_check_branch(bar, robot, q, world, "inactive_rows")
        assert not v.valid.all() and v.valid.any()
        assert not np.any(v.grad[~v.valid])


def test_environment_one_sphere_branch():
    """A one-sphere robot's row from the k-d tree (first call, then the closest Gaussian of
    the last call as the reference: both inside the stencil)."""
    rng = np.random.default_rng(2)
    gmap = random_map(rng, 2000, lo=(-1.0, -1.0, 0.0), hi=(1.0, 1.0, 1.0), smax=0.02)
    robot = PointKinematics(radius=0.1)
    world = MapView(gmap)
    bar = EnvironmentBarrier(robot)
    for p in ([0.05, -0.1, 0.5], [0.4, 0.3, 0.45]):
        p = np.array(p)
        v = fd_check_branch(bar, robot, p, world, "one_sphere", eps=1e-7)
        assert "pruned" in v.info.branches()
        ref = bar.reference(robot, gmap)
        assert v.h[0] <= ref + 1e-12 and ref - v.h[0] <= 2 * v.info.prune_error_bound


def test_environment_empty_branch(robot):
    empty = GaussianMap.from_arrays(
        np.zeros((0, 3)), np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0)
    )
    for mode in ("composite", "per_sphere"):
        bar = EnvironmentBarrier(robot, mode=mode)
        rows, v = bar.rows(ctx_at(robot, robot.configuration("home"), empty))
        assert v.info.branches() == {"empty"}
        assert np.all(np.isinf(v.h)) and not np.any(v.grad) and not rows.valid.any()


# ---------------------------------------------------------------- the list itself

COVERED = {
    # per_sphere: tests/cbf/test_unknown_space_per_sphere.py; nearest:
    # tests/cbf/test_unknown_space_nearest.py
    UnknownSpaceBarrier: {"softmin", "pruned", "inside", "inactive", "per_sphere", "nearest"},
    EnvironmentBarrier: {
        "composite",
        "per_sphere",
        "one_sphere",
        "empty",
        "pruned",
        "inactive_rows",
    },
    # tests/nav/test_second_order.py::test_each_curvature_branch_against_the_analytic_hessian
    SecondOrderBarrier: {"exact_curvature", "difference_curvature", "at_rest_curvature"},
}


def test_every_declared_branch_has_a_case():
    """Every registered barrier's declared branches have a case; a subclass that inherits
    its parent's branches (and computes through it, as the bicycle's second-order rows do)
    is covered by the parent's cases."""
    import importlib

    from kinova_splat.cbf.registry import available_barriers, barrier_class

    for mod in ("ground", "polymerge", "caap"):  # barriers registered outside cbf/
        importlib.import_module(f"kinova_splat.nav.{mod}")
    classes = [barrier_class(n) for n in available_barriers()]
    declared = {cls for cls in classes if cls.branches}
    assert {UnknownSpaceBarrier, EnvironmentBarrier, SecondOrderBarrier} <= declared
    for cls in declared:
        owner = next(k for k in cls.__mro__ if "branches" in vars(k))
        missing = set(owner.branches) - COVERED.get(owner, set())
        assert not missing, f"{cls.__name__}: no finite-difference case for {missing}"
