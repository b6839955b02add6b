"""Edge cases of the composite rows, each against an independent computation: a reference
pair behind the world origin, a cut that prunes nothing, the environment row's scale and
one-step bounds against their definitions, the curvature's cached pairs on a new map, and
the inactive row's values.  (Written against the survivors of the mutation run,
docs/mutation.md.)"""

import numpy as np
import pytest
from scipy.special import logsumexp

from kinova_splat.cbf import MapView, StepContext
from kinova_splat.cbf.barriers.environment import EnvironmentBarrier, softmin_scale_bound
from kinova_splat.cbf.barriers.unknown_space import UnknownSpaceBarrier
from kinova_splat.nav.robots import PointKinematics
from kinova_splat.splat.mapping.occupancy import OccupancyGrid
from tests.cbf.helpers import random_map
from tests.cbf.test_branches import _q
from tests.cbf.test_composite_contracts import _around_origin, _hessian_fd, _rho_point


def test_one_sphere_reference_pair_behind_the_origin():
    """The reference pair of the last call lies on the far side of the world origin from
    the sphere (a surface at x < 0 approached from x > 0): its distance must be measured
    from the sphere, or the query ball misses the closest pairs."""
    rng = np.random.default_rng(11)
    d = rng.normal(size=(2000, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    from kinova_splat.splat.gaussian_map import GaussianMap

    c, R = np.array([-0.25, 0.0, 0.0]), 0.2
    gmap = GaussianMap.from_arrays(
        c + R * d, np.full((2000, 3), 0.004), np.full((2000, 3), 0.5), np.full(2000, 0.9)
    )
    robot = PointKinematics(radius=0.02)
    world = MapView(gmap)
    bar = EnvironmentBarrier(robot)
    for x in np.linspace(0.2, 0.01, 20):
        p = np.array([x, 0.003, -0.002])
        robot.update(p)
        v = bar.compute(StepContext(robot, np.zeros(3), world))
        rho, _ = _rho_point(bar, gmap, p)
        kept = rho <= rho.min() + bar.delta
        assert v.info.n_terms == int(kept.sum())
        h_kept = -logsumexp(-bar.beta * rho[kept]) / bar.beta
        assert v.h[0] == pytest.approx(h_kept - bar.prune_error, abs=1e-12)


def test_no_pruned_branch_when_every_pair_is_summed(robot):
    """A map of three Gaussians: every pair is within the cut, nothing is pruned, and no
    per-sphere row is padding when every sphere is near the map."""
    from kinova_splat.splat.gaussian_map import GaussianMap

    point = PointKinematics(radius=0.05)
    g3 = GaussianMap.from_arrays(
        np.array([[0.3, 0.0, 0.0], [0.31, 0.01, 0.0], [0.3, -0.01, 0.01]]),
        np.full((3, 3), 0.01),
        np.full((3, 3), 0.5),
        np.full(3, 0.9),
    )
    v = EnvironmentBarrier(point).compute(StepContext(point, np.zeros(3), MapView(g3)))
    assert v.info.n_terms == v.info.n_pairs == 3 and "pruned" not in v.info.branches()
    dense = random_map(np.random.default_rng(1), 4000, lo=(-0.6, -0.6, 0.0), hi=(0.9, 0.6, 1.2))
    ps = EnvironmentBarrier(robot, mode="per_sphere", activation=2.0)
    vs = ps.compute(StepContext.at(robot, robot.configuration("home"), None, MapView(dense)))
    assert vs.valid.all() and "inactive_rows" not in vs.info.branches()
    # unknown space with every pair summed (a grid of few cells and a tight tolerance)
    grid = OccupancyGrid(lower=(0.0, -0.1, 0.0), upper=(0.4, 0.1, 0.2), voxel=0.1)
    grid.log_odds[:2], grid.touched[:2] = -grid.clamp, True  # x < 0.2 free, the rest unknown
    point.update(np.array([0.1, 0.0, 0.1]))
    ub = UnknownSpaceBarrier(point, outside=False, prune_tol=1e-12)
    vu = ub.compute(StepContext(point, np.zeros(3), MapView(occupancy=grid)))
    assert vu.info.n_terms == vu.info.n_pairs and vu.info.branches() == {"softmin"}
    h, valid = ub.values(StepContext(point, np.zeros(3), MapView(occupancy=grid)))
    assert h.shape == (1,) and h[0] == pytest.approx(vu.h[0], abs=1e-12) and valid is None


def test_environment_scale_bound_is_its_soft_min_bound(robot):
    gmap = random_map(np.random.default_rng(3), 2000, lo=(0.25, -0.45, 0.05), hi=(0.9, 0.45, 1.0))
    bar = EnvironmentBarrier(robot)
    ctx = StepContext.at(robot, _q(robot, 5), None, MapView(gmap))
    v = bar.compute(ctx)
    U, sums, pruned = v.info.softmin
    lam_s = robot.sphere_step_bound(ctx.dt)
    tol = 2e-4
    ref = softmin_scale_bound(U, sums, pruned, bar.prune_error, lam_s, bar.beta, tol)
    lam = bar.step_bound(ctx, v)
    assert bar.scale_bound(ctx, v, tol, lam) == pytest.approx(ref, abs=1e-12)
    assert ref > (v.h[0] - tol) / lam  # per-sphere bounds: faster than the single-Λ rule
    ps = EnvironmentBarrier(robot, mode="per_sphere")
    vp = ps.compute(ctx)
    live = vp.h[np.isfinite(vp.h)]
    assert ps.scale_bound(ctx, vp, tol, lam) == pytest.approx((live.min() - tol) / lam)


def test_softmin_step_bound_is_the_soft_min_after_every_sphere_moved_its_bound():
    from kinova_splat.cbf.barriers.environment import softmin_step_bound

    sums = np.array([1.0, 0.3, 0.05])
    lam = np.array([0.01, 0.02, 0.005])
    U, beta, pe, pruned = 0.08, 300.0, 1e-4, 2e-3
    ref = U - np.log(np.sum(sums * np.exp(beta * lam)) + pruned * np.exp(beta * lam.max())) / beta
    assert softmin_step_bound(U, sums, pruned, pe, lam, beta) == pytest.approx(ref - pe, abs=1e-12)


def test_curvature_on_a_new_map_does_not_use_the_cached_pairs():
    """The pairs of the last compute are cached by position and map version: at the same
    position on another map the curvature is the new map's."""
    point = PointKinematics(radius=0.05)
    world = MapView(_around_origin(seed=8, n=400))
    bar = EnvironmentBarrier(point)
    q = np.array([0.17, -0.04, 0.02])
    w = np.array([0.3, -0.5, 0.2])
    point.update(q)
    ctx = StepContext(point, np.zeros(3), world)
    v = bar.compute(ctx)
    c1 = bar.curvature(ctx, v, w)
    world2 = MapView(_around_origin(seed=9, n=400))
    c2 = bar.curvature(StepContext(point, np.zeros(3), world2), v, w)
    assert c2 == pytest.approx(_hessian_fd(bar, point, world2, q, w), rel=1e-4, abs=1e-6)
    assert abs(c2 - c1) > 1e-3


def test_inactive_unknown_space_values_are_one_padding_row(robot):
    grid = OccupancyGrid(lower=(-0.3, -0.3, 0.0), upper=(0.3, 0.3, 0.3), voxel=0.1)
    grid.log_odds[:] = -grid.clamp
    grid.touched[:] = True
    q = robot.configuration("home")
    for b, world in (
        (UnknownSpaceBarrier(robot), MapView()),
        (UnknownSpaceBarrier(robot, outside=False), MapView(occupancy=grid)),
    ):
        h, valid = b.values(StepContext.at(robot, q, None, world))
        assert h.shape == (1,) and np.isinf(h[0])
        assert valid.shape == (1,) and valid.dtype == bool and not valid[0]
