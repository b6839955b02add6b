"""What the composite rows promise besides h and its gradient, each against an independent
computation: the diagnostics the filter's bounds are built from (the soft-min pieces, the
per-sphere minima, the summed pairs), the one-sphere k-d tree path along a motion that
reuses its reference pair, the exact curvature and when it is refused, the inactive
row, and the one-period bounds (step, scale and next-value bounds) the speed scaling and
the next-state check rely on.

These were written against the survivors of the mutation run (docs/mutation.md): each
test names the property a surviving mutant broke without a test noticing.
"""

import numpy as np
import pytest
from scipy.special import logsumexp

from kinova_splat.cbf import MapView, StepContext
from kinova_splat.cbf.barriers.environment import (
    EnvironmentBarrier,
    EnvironmentInfo,
    softmin_scale_bound,
)
from kinova_splat.cbf.barriers.unknown_space import UnknownSpaceBarrier, UnknownSpaceInfo
from kinova_splat.nav.robots import PointKinematics
from kinova_splat.splat.mapping.occupancy import OccupancyGrid
from tests.cbf.helpers import random_map
from tests.cbf.test_branches import FLOOR, _edge_of_known_space, _off_centre, _q, _unknown_pocket


def _rho_point(bar, gmap, p):
    """Brute-force clearances ρ_i of a one-sphere robot at p."""
    d = np.linalg.norm(gmap.means - p, axis=1)
    return d - bar.c_eps * gmap.max_sigma() - bar.radii[0], d


def _around_origin(seed=5, n=1500):
    rng = np.random.default_rng(seed)
    return random_map(rng, n, lo=(-0.6, -0.6, -0.6), hi=(0.6, 0.6, 0.6), smax=0.02)


def test_one_sphere_path_through_the_origin_matches_brute_force():
    """A point robot crossing the world origin in 1.5 cm steps (the reference pair of the
    last call is reused: every step is within 0.3 m of the last): at every step the summed
    pairs are exactly those with ρ ≤ min ρ + Δ, the kept value and the soft-min pieces
    equal brute force, and the gradient is the softmax-weighted sum of the unit vectors."""
    gmap = _around_origin()
    robot = PointKinematics(radius=0.05)
    world = MapView(gmap)
    bar = EnvironmentBarrier(robot)
    path = np.linspace([-0.35, -0.3, -0.32], [0.35, 0.3, 0.32], 60)
    for p in path:
        robot.update(p)
        v = bar.compute(StepContext(robot, np.zeros(3), world))
        info = v.info
        assert isinstance(info, EnvironmentInfo) and info.branches() >= {"one_sphere"}
        rho, d = _rho_point(bar, gmap, p)
        m = rho.min()
        kept = rho <= m + bar.delta
        assert info.n_terms == int(kept.sum()) and info.n_pairs == len(rho)
        assert info.min_rho == pytest.approx(m, abs=1e-12)
        np.testing.assert_allclose(info.per_sphere_min, [m], atol=1e-12)
        h_kept = -logsumexp(-bar.beta * rho[kept]) / bar.beta
        assert v.h[0] == pytest.approx(h_kept - bar.prune_error, abs=1e-12)
        U, S, pruned = info.softmin
        assert U == pytest.approx(m, abs=1e-12)
        np.testing.assert_allclose(S, [np.exp(-bar.beta * (rho[kept] - m)).sum()], rtol=1e-12)
        assert pruned == pytest.approx(np.expm1(bar.beta * bar.prune_error), rel=1e-12)
        assert info.prune_error_bound == bar.prune_error and info.delta == bar.delta
        w = np.exp(-bar.beta * (rho[kept] - h_kept))
        n = (p - gmap.means[kept]) / d[kept, None]
        np.testing.assert_allclose(v.grad[0], w @ n, atol=1e-10)
        assert v.valid.tolist() == [True]


def _hessian_fd(bar, robot, world, p, w, eps=1e-5):
    """wᵀ∇²h w by central differences of the gradient (the summed pairs held fixed: the
    test checks that they did not change)."""

    def grad(x):
        robot.update(x)
        v = bar.compute(StepContext(robot, np.zeros(3), world))
        return v.grad[0], v.info.n_terms

    gp, np_ = grad(p + eps * w)
    gm, nm = grad(p - eps * w)
    robot.update(p)
    assert np_ == nm
    return float((gp - gm) @ w / (2 * eps))


def test_curvature_is_exact_refused_where_it_does_not_apply_and_follows_the_robot(robot):
    gmap = _around_origin(seed=8, n=400)
    point = PointKinematics(radius=0.05)
    world = MapView(gmap)
    bar = EnvironmentBarrier(point)
    p = np.array([0.12, -0.08, 0.05])
    w = np.array([0.3, -0.5, 0.2])
    point.update(p)
    ctx = StepContext(point, np.zeros(3), world)
    v = bar.compute(ctx)
    c = bar.curvature(ctx, v, w)
    assert c == pytest.approx(_hessian_fd(bar, point, world, p, w), rel=1e-4, abs=1e-6)
    # the robot moved and no compute was called there: the pairs of the new position
    q = p + np.array([0.05, 0.04, -0.03])
    point.update(q)
    c2 = bar.curvature(StepContext(point, np.zeros(3), world), v, w)
    assert c2 == pytest.approx(_hessian_fd(bar, point, world, q, w), rel=1e-4, abs=1e-6)
    assert abs(c2 - c) > 1e-3
    # a new map version at the same position: recomputed on the new map
    point.update(q)
    world2 = MapView(_around_origin(seed=9, n=400))
    c3 = bar.curvature(StepContext(point, np.zeros(3), world2), v, w)
    assert c3 == pytest.approx(_hessian_fd(bar, point, world2, q, w), rel=1e-4, abs=1e-6)
    # refused: per-sphere mode, a robot of many spheres, a planar robot, no soft-min pieces
    point.update(p)
    ps = EnvironmentBarrier(point, mode="per_sphere")
    assert ps.curvature(ctx, ps.compute(ctx), w) is None
    arm = EnvironmentBarrier(robot)
    actx = StepContext.at(robot, robot.configuration("home"), None, MapView(gmap))
    assert arm.curvature(actx, arm.compute(actx), w) is None
    planar = PointKinematics(radius=0.05, dim=2, z=0.05)
    planar.update(p[:2])
    pbar = EnvironmentBarrier(planar)
    pctx = StepContext(planar, np.zeros(2), world)
    assert pbar.curvature(pctx, pbar.compute(pctx), w[:2]) is None
    bare = EnvironmentInfo(0.1, np.array([0.1]), 1, 0.0, 0.0, None, "one_sphere", 1)
    from kinova_splat.cbf.barrier import BarrierValue

    assert bar.curvature(ctx, BarrierValue(v.h, v.grad, v.valid, info=bare), w) is None
    assert bar.curvature(ctx, BarrierValue(v.h, v.grad, v.valid, info=None), w) is None


def test_inactive_unknown_space_row_is_a_well_formed_padding_row(robot):
    bar = UnknownSpaceBarrier(robot)
    q = robot.configuration("home")
    grid = OccupancyGrid(lower=(-0.3, -0.3, 0.0), upper=(0.3, 0.3, 0.3), voxel=0.1)
    grid.log_odds[:] = -grid.clamp
    grid.touched[:] = True
    for b, world in (
        (bar, MapView()),
        (UnknownSpaceBarrier(robot, outside=False), MapView(occupancy=grid)),
    ):
        v = b.compute(StepContext.at(robot, q, None, world))
        assert v.h.shape == (1,) and np.isinf(v.h[0]) and v.h[0] > 0
        assert v.grad.shape == (1, robot.nu) and not np.any(v.grad)
        assert v.valid.shape == (1,) and v.valid.dtype == bool and not v.valid[0]
        info = v.info
        assert isinstance(info, UnknownSpaceInfo)
        assert info.min_rho == np.inf and info.n_terms == 0 and info.n_cells == 0
        assert info.per_sphere_min.shape == (b.n_spheres,) and np.all(info.per_sphere_min == np.inf)
        assert info.prune_error_bound == 0.0 and info.delta == b.delta
        assert info.log() == {
            "unknown_min_rho": np.inf,
            "unknown_terms": 0.0,
            "unknown_cells": 0.0,
            "unknown_prune_bound": 0.0,
        }
        assert b.row_names() == ("unknown_space",) and b.n_rows() == 1
        h, valid = b.values(StepContext.at(robot, q, None, world))
        assert np.isinf(h[0]) and not (valid is not None and valid[0])


def test_unknown_space_bounds_against_their_definitions(robot):
    """step bound = the largest moving sphere's displacement bound of one period; scale
    bound = softmin_scale_bound of the row's own soft-min pieces (the base rule
    ``(h − tol)/Λ`` where a centre inside set h, or without per-sphere bounds)."""
    q0 = _q(robot, 0)
    world = MapView(occupancy=_edge_of_known_space(robot, q0, clearance=0.1))
    q = _off_centre(robot, q0, 0)
    bar = UnknownSpaceBarrier(robot, planes=FLOOR)
    ctx = StepContext.at(robot, q, None, world)
    v = bar.compute(ctx)
    moving = np.asarray(robot.spheres.moving, bool)
    lam_s = robot.sphere_step_bound(ctx.dt)
    assert bar.step_bound(ctx, v) == pytest.approx(float(lam_s.max()), rel=1e-12)
    assert bar.step_bound(ctx, v) < 1.0
    U, sums, pruned = v.info.softmin
    tol, lam = 2e-4, bar.step_bound(ctx, v)
    ref = softmin_scale_bound(U, sums, pruned, bar.prune_error, lam_s[moving], bar.beta, tol)
    assert bar.scale_bound(ctx, v, tol, lam) == pytest.approx(ref, abs=1e-12)
    assert 0.0 < ref
    # inside: the base rule
    qi0 = _q(robot, 3)
    wi = MapView(occupancy=_unknown_pocket(robot, qi0))
    ci = StepContext.at(robot, qi0, None, wi)
    vi = bar.compute(ci)
    assert vi.info.softmin is None
    li = bar.step_bound(ci, vi)
    assert bar.scale_bound(ci, vi, tol, li) == pytest.approx((vi.h[0] - tol) / li, rel=1e-12)


class _NoBounds:
    """A robot view without per-sphere displacement bounds (delegates the rest)."""

    def __init__(self, robot):
        self._r = robot

    def __getattr__(self, name):
        if name == "sphere_step_bound":
            raise AttributeError(name)
        return getattr(self._r, name)


def test_bounds_without_per_sphere_displacements_fall_back(robot):
    q0 = _q(robot, 1)
    world = MapView(occupancy=_edge_of_known_space(robot, q0, clearance=0.1))
    q = _off_centre(robot, q0, 1)
    robot.update(q)
    bar = UnknownSpaceBarrier(robot, planes=FLOOR)
    view = _NoBounds(robot)
    ctx = StepContext(view, np.zeros(robot.nu), world)
    v = bar.compute(ctx)
    assert bar.step_bound(ctx, v) is None
    assert bar.scale_bound(ctx, v, 2e-4, 0.01) == pytest.approx((v.h[0] - 2e-4) / 0.01)
    env = EnvironmentBarrier(robot)
    assert env.step_bound(ctx, v) is None


def test_cells_of_includes_the_shell_outside_the_grid_box(robot):
    """By default the space outside the grid box is an obstacle (a one-voxel shell of
    cells around it); ``outside=False`` leaves it out."""
    from kinova_splat.cbf.barriers.unknown_space import obstacle_cells

    grid = OccupancyGrid(lower=(-0.2, -0.2, 0.0), upper=(0.2, 0.2, 0.2), voxel=0.1)
    grid.log_odds[:] = -grid.clamp
    grid.touched[:] = True  # all free: only the shell is left
    with_shell = UnknownSpaceBarrier(robot).cells_of(grid)
    np.testing.assert_allclose(with_shell, obstacle_cells(grid, np.zeros((0, 3)), np.zeros(0)))
    # the box is 4 × 4 × 2 voxels: the shell cells face-adjacent to it are its boundary
    assert len(with_shell) == 2 * (4 * 4 + 4 * 2 + 4 * 2)
    lo, hi = np.asarray(grid.lower), np.asarray(grid.upper)
    outside = np.any((with_shell < lo) | (with_shell > hi), axis=1)
    assert outside.all()
    assert len(UnknownSpaceBarrier(robot, outside=False).cells_of(grid)) == 0


def test_unknown_space_next_value_bound_refuses_where_its_proof_does_not_hold(robot):
    """The one-period bound is a proof only while no sphere can move its own radius (a
    centre could then reach the unindexed interior) and no centre can leave the grid box;
    elsewhere it is a lower bound on h at q + u·dt."""
    q0 = _q(robot, 0)
    grid = _edge_of_known_space(robot, q0, clearance=0.1)
    world = MapView(occupancy=grid)
    q = _off_centre(robot, q0, 0)
    bar = UnknownSpaceBarrier(robot, planes=FLOOR)
    ctx = StepContext.at(robot, q, None, world)
    v = bar.compute(ctx)
    lo, hi = robot.control_bounds()
    rng = np.random.default_rng(0)
    for _ in range(5):
        u = rng.uniform(lo, hi) * 0.3
        lb = bar.next_value_bound(ctx, v, u)
        assert lb is not None and lb.shape == (1,)
        h1 = bar.evaluate(robot, q + ctx.dt * u, world).h[0]
        robot.update(q)
        assert lb[0] <= h1 + 1e-12
    # a command that could move a sphere by more than its radius in one period
    assert bar.next_value_bound(ctx, v, 200.0 * hi) is None
    # a grid box that ends just beyond a sphere centre: a centre could leave it
    P = robot.sphere_centers()[np.asarray(robot.spheres.moving, bool)]
    tight = OccupancyGrid(lower=P.min(axis=0) - 0.01, upper=P.max(axis=0) + 0.3, voxel=grid.voxel)
    tight.log_odds[:] = -tight.clamp
    tight.touched[:] = True
    wt = MapView(occupancy=tight)
    ct = StepContext.at(robot, q, None, wt)
    vt = bar.compute(ct)
    assert vt.info.softmin is not None  # every centre inside the (free) box
    assert bar.next_value_bound(ct, vt, 0.5 * hi) is None
