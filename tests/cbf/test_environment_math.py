"""AV@R closed form, log-sum-exp bounds, pruning error bound and incremental index."""

import numpy as np
import pytest
from scipy.special import logsumexp

from kinova_splat.cbf.barriers.environment import (
    EnvironmentBarrier,
    avar_factor,
    composite_reference,
    prune_bound,
    prune_delta,
)
from kinova_splat.cbf.barriers.halfspace import HalfSpaceBarrier
from kinova_splat.cbf.interface import MapView
from kinova_splat.cbf.slack import SlackWeight
from kinova_splat.cbf.spatial_index import GaussianGridIndex
from kinova_splat.errors import ParameterError
from tests.cbf.helpers import random_map


@pytest.mark.parametrize("eps", [0.05, 0.1, 0.3, 0.5])
def test_avar_closed_form_vs_monte_carlo(eps):
    rng = np.random.default_rng(0)
    m, s = 0.4, 0.05
    d = rng.normal(m, s, 2_000_000)
    var = np.quantile(d, eps)
    mc = d[d < var].mean()
    assert abs((m - avar_factor(eps) * s) - mc) < 5e-4
    assert abs(avar_factor(0.3) - 1.159) < 1e-3 and abs(avar_factor(0.1) - 1.755) < 1e-3


def test_out_of_range_parameters_are_typed_errors(robot):
    with pytest.raises(ParameterError, match="epsilon"):
        avar_factor(1.0)
    for kw in ({"beta": 0.0}, {"beta": float("nan")}, {"prune_tol": -1.0}, {"cell": 0.0}):
        with pytest.raises(ParameterError, match=next(iter(kw))):
            EnvironmentBarrier(robot, **kw)
    with pytest.raises(ParameterError, match="normal"):
        HalfSpaceBarrier(robot, planes=[((0, 0, 0), 0.0)])
    with pytest.raises(ParameterError, match="xi_min"):
        SlackWeight(xi_min=5.0, xi_max=1.0)


def test_log_sum_exp_bounds():
    rng = np.random.default_rng(1)
    for _ in range(20):
        M = int(rng.integers(1, 500))
        centers = rng.uniform(-1, 1, (3, 3))
        radii = rng.uniform(0.01, 0.1, 3)
        means = rng.uniform(-1, 1, (M, 3))
        sig = rng.uniform(0.0, 0.05, M)
        beta = float(rng.uniform(10, 500))
        h, _, rho = composite_reference(centers, radii, means, sig, 1.159, beta)
        n = rho.size
        assert rho.min() - np.log(n) / beta - 1e-12 <= h <= rho.min() + 1e-12


def test_reference_gradient_fd():
    rng = np.random.default_rng(2)
    centers = rng.uniform(-0.2, 0.2, (2, 3))
    means = rng.uniform(-0.5, 0.5, (50, 3))
    sig = rng.uniform(0, 0.02, 50)
    radii = np.array([0.05, 0.06])
    _, g, _ = composite_reference(centers, radii, means, sig, 1.159, 300.0)
    for s in range(2):
        for k in range(3):
            e = np.zeros((2, 3))
            e[s, k] = 1e-7
            hp = composite_reference(centers + e, radii, means, sig, 1.159, 300.0)[0]
            hm = composite_reference(centers - e, radii, means, sig, 1.159, 300.0)[0]
            assert abs((hp - hm) / 2e-7 - g[s, k]) < 1e-6


@pytest.mark.parametrize("seed", range(5))
def test_pruning_error_bound_on_random_maps(robot, seed):
    rng = np.random.default_rng(seed)
    gmap = random_map(rng, 3000)
    for tol in (1e-2, 1e-4):
        bar = EnvironmentBarrier(robot, prune_tol=tol)
        q = robot.configuration("home") + rng.normal(size=7) * 0.3
        v = bar.evaluate(robot, q, MapView(gmap))
        assert bar.prune_error <= tol * (1 + 1e-9)
        P = robot.sphere_centers()
        ref, gref, rho = composite_reference(
            P, bar.radii, gmap.means, gmap.max_sigma(), bar.c_eps, bar.beta
        )
        h_kept = v.h[0] + bar.prune_error
        # h ≤ h_kept ≤ h + (1/β) log(1 + M_far e^{−βΔ})
        n_far = rho.size - v.info.n_terms
        assert ref - 1e-12 <= h_kept <= ref + prune_bound(bar.beta, n_far, bar.delta) + 1e-12
        assert v.h[0] <= ref + 1e-12


@pytest.mark.parametrize("seed", range(3))
def test_the_cut_sums_exactly_the_pairs_within_delta(robot, seed):
    """On a fresh barrier (the reference ``U`` is the exact minimum) the composite pass sums
    exactly the pairs with ``ρ ≤ min ρ + Δ`` (brute force): their count, the kept value
    ``−(1/β) log Σ_kept e^{−βρ}`` and each sphere's exact minimum.  A cut that keeps fewer
    pairs passes the looser error-bound test above; it fails here."""
    rng = np.random.default_rng(40 + seed)
    gmap = random_map(rng, 3000)
    q = robot.configuration("home") + rng.normal(size=7) * 0.3
    for tol in (1e-2, 1e-4):
        bar = EnvironmentBarrier(robot, prune_tol=tol)
        v = bar.evaluate(robot, q, MapView(gmap))
        P = robot.sphere_centers()
        _, _, rho = composite_reference(
            P, bar.radii, gmap.means, gmap.max_sigma(), bar.c_eps, bar.beta
        )
        kept = rho <= rho.min() + bar.delta
        assert 0 < kept.sum() < rho.size
        assert v.info.n_terms == int(kept.sum())
        h_kept = -logsumexp(-bar.beta * rho[kept]) / bar.beta
        assert abs(v.h[0] + bar.prune_error - h_kept) < 1e-12
        per = rho.min(axis=1)
        fin = np.isfinite(v.info.per_sphere_min)
        np.testing.assert_allclose(v.info.per_sphere_min[fin], per[fin], atol=1e-12)
        assert np.all(per[~fin] > rho.min() + bar.delta - 1e-12)


def test_prune_delta_inverts_bound():
    d = prune_delta(300.0, 10**7, 1e-5)
    assert abs(prune_bound(300.0, 10**7, d) - 1e-5) < 1e-9


def test_index_append_does_not_rebuild_every_time():
    rng = np.random.default_rng(3)
    pts = rng.uniform(0, 1, (20000, 3))
    idx = GaussianGridIndex(pts, np.full(20000, 0.01))
    assert idx.full_rebuilds == 1
    for _ in range(10):
        idx.append(rng.uniform(0, 1, (100, 3)), np.full(100, 0.01))
    assert idx.full_rebuilds == 1 and idx.n_buffer == 1000 and len(idx) == 21000
    idx.append(rng.uniform(0, 1, (5000, 3)), np.full(5000, 0.01))  # buffer > 10 %: merge
    assert idx.full_rebuilds == 2 and idx.n_buffer == 0 and idx.n_main == 26000


def test_map_updates_are_seen_and_the_index_is_shared(robot):
    """A new map version rebuilds the index once; every barrier of the view shares it."""
    rng = np.random.default_rng(4)
    gmap = random_map(rng, 5000, lo=(1.5, 1.5, 1.5), hi=(2.0, 2.0, 2.0))  # far from the arm
    world = MapView(gmap)
    bar, other = EnvironmentBarrier(robot), EnvironmentBarrier(robot, mode="per_sphere")
    q = robot.configuration("home")
    h0 = bar.evaluate(robot, q, world).h[0]
    other.evaluate(robot, q, world)
    assert bar.index is other.index  # one spatial index per map update
    P = robot.sphere_centers()
    near = random_map(rng, 50, lo=tuple(P[-1] + 0.1), hi=tuple(P[-1] + 0.15))
    both = type(gmap).concatenate([gmap, near])
    first = bar.index
    world.update(both)
    h1 = bar.evaluate(robot, q, world).h[0]
    assert bar.index is not first and len(bar.index) == len(both)
    ref = composite_reference(P, bar.radii, both.means, both.max_sigma(), bar.c_eps, bar.beta)[0]
    assert h1 < h0 and ref - bar.prune_error - 1e-12 <= h1 <= ref + 1e-12


def test_softmin_scale_bound_reduces_to_the_single_lipschitz_bound():
    from kinova_splat.cbf.barriers.environment import softmin_scale_bound

    # one displacement bound for every sphere, no pruned mass: g(s) = h − s λ exactly
    sums = np.array([1.0, 0.3, 0.05])
    U, beta, lam, tol = 0.08, 300.0, 0.12, 2e-4
    h = U - np.log(sums.sum()) / beta
    s = softmin_scale_bound(U, sums, 0.0, 0.0, np.full(3, lam), beta, tol, iters=40)
    assert s == pytest.approx((h - tol) / lam, abs=1e-9)
    # a far sphere (ρ − U = 0.23 m: mass 1e-30) may move faster (0.2 m per period at the
    # full box) with hardly any effect; moving 0.5 m it would bind
    far = np.r_[sums, 1e-30]
    s2 = softmin_scale_bound(U, far, 0.0, 0.0, np.r_[np.full(3, lam), 0.2], beta, tol, iters=40)
    assert s2 == pytest.approx(s, rel=1e-3) and s2 <= s
    s3 = softmin_scale_bound(U, far, 0.0, 0.0, np.r_[np.full(3, lam), 5.0], beta, tol, iters=40)
    assert s3 < 0.5 * s
    assert softmin_scale_bound(U, sums, 0.0, 0.0, np.full(3, 1e-4), beta, tol) == 1.0
    assert softmin_scale_bound(1e-4, sums, 0.0, 0.0, np.full(3, lam), beta, tol) == 0.0


@pytest.mark.parametrize("name", ["environment", "unknown_space"])
def test_speed_scale_proves_one_period_under_every_box_command(robot, shelf_map, name):
    """At the filter's speed scale s, no command of the s-scaled box takes the barrier's
    reported h below the scaling's tolerance after one period (box vertices sampled), at
    states near the shelf; the per-sphere bound is not below the single-Λ one."""
    from kinova_splat.cbf import BarrierSpec, FilterConfig, SafetyFilter, build_barriers
    from kinova_splat.cbf.filter import _STEP_TOL
    from kinova_splat.cbf.interface import StepContext
    from kinova_splat.splat.mapping.occupancy import OccupancyGrid

    world = MapView(shelf_map)
    if name == "unknown_space":  # known free: a box in front of the shelf, all else unknown
        grid = OccupancyGrid((-0.3, -0.6, -0.1), (1.2, 0.6, 1.2), voxel=0.04)
        grid.mark_free_box((0.16, 0.0, 0.6), (0.46, 0.6, 0.6))  # x up to 0.62 m
        world = MapView(shelf_map, occupancy=grid)
    bar = build_barriers([BarrierSpec(name)], robot)[0]
    filt = SafetyFilter(robot, [bar], config=FilterConfig(), world=world)
    rng = np.random.default_rng(4)
    home = robot.configuration("home")
    checked = 0
    for _ in range(25):
        q = home + rng.normal(size=robot.nq) * 0.25
        robot.update(q)
        ctx = StepContext(robot, np.zeros(robot.nu), world, filt.config.dt)
        v = bar.compute(ctx)
        if not (np.isfinite(v.h[0]) and 0.005 < v.h[0] < 0.3):
            continue
        lam = bar.step_bound(ctx, v)
        s = min(1.0, bar.scale_bound(ctx, v, _STEP_TOL, lam))
        # not below the single-Λ bound up to the pruned mass, which only it ignores: at
        # equal λ the per-sphere bound is lower by log(1 + pruned/ΣS)/β in h (large when the
        # sums are taken relative to the exact minimum, ΣS ≈ 1)
        _, sums, pruned = v.info.softmin
        slack = np.log1p(pruned / np.sum(sums)) / bar.beta / lam
        assert s >= min(1.0, (v.h[0] - _STEP_TOL) / lam) - slack - 1e-6
        if s <= 0:
            continue
        for _ in range(30):
            u = s * robot.v_max * rng.choice([-1.0, 1.0], robot.nv)
            h1 = bar.evaluate(robot, q + u * filt.config.dt, world).h[0]
            assert h1 >= _STEP_TOL - 1e-9, (s, v.h[0], h1)
        checked += 1
    assert checked >= 5


def test_composite_after_a_jump_matches_the_reference():
    """The composite pass is warm-started by the previous call's closest pair; after a jump
    of metres (a new trial of a mobile robot) that pair is far from the closest one, and its
    terms exp(β(U − ρ)) overflowed to h = −inf before the reference was re-found."""
    from kinova_splat.cbf.barriers.environment import EnvironmentBarrier
    from kinova_splat.cbf.interface import StepContext
    from kinova_splat.nav.robots import PointKinematics

    rng = np.random.default_rng(3)
    gmap = random_map(rng, 4000, lo=(-6.0, -6.0, 0.0), hi=(6.0, 6.0, 0.2), smax=0.02)
    kin = PointKinematics(0.15)
    bar = EnvironmentBarrier(kin, margin=0.0, buffer=0.0)
    world = MapView(gmap)
    for p in ([0.0, 0.0, 0.5], [5.0, 0.0, 3.0], [-5.0, 1.0, 0.4], [0.0, 0.0, 0.5]):
        kin.update(np.array(p))
        v = bar.compute(StepContext(kin, np.zeros(3), world, 0.05))
        ref = bar.reference(kin, gmap)
        assert np.isfinite(v.h[0]) and np.all(np.isfinite(v.grad))
        assert ref - bar.prune_error - 1e-9 <= v.h[0] <= ref + 1e-9


def test_one_sphere_path_matches_the_reference_and_the_grid_pass_along_a_motion():
    """A one-sphere robot's composite row comes from the map's k-d tree (the last closest
    Gaussian bounds the minimum while the sphere moves less than 0.3 m): along a motion of
    small steps, the value stays within the pruning bound of the brute-force reference and
    agrees with the grid pass that serves robots of several spheres."""
    from kinova_splat.cbf.barriers.environment import EnvironmentBarrier
    from kinova_splat.cbf.interface import StepContext
    from kinova_splat.nav.robots import PointKinematics

    rng = np.random.default_rng(8)
    gmap = random_map(rng, 3000, lo=(-1.0, -1.0, 0.0), hi=(1.0, 1.0, 0.3), smax=0.02)
    kin = PointKinematics(0.1)
    bar = EnvironmentBarrier(kin, margin=0.0, buffer=0.0)
    world = MapView(gmap)
    for k in range(40):
        p = np.array([-1.2 + 0.06 * k, 0.1 * np.sin(0.3 * k), 0.45])
        kin.update(p)
        v = bar.compute(StepContext(kin, np.zeros(3), world, 0.05))
        ref = bar.reference(kin, gmap)
        assert ref - bar.prune_error - 1e-9 <= v.h[0] <= ref + 1e-9
        grid = bar.index_of(world)  # the grid pass (not built for a one-sphere robot)
        U, S, G, _, _ = grid.composite(p[None, :], bar.radii, bar.delta, bar.beta)
        h_grid = U - np.log(S.sum()) / bar.beta - bar.prune_error
        assert v.h[0] == pytest.approx(h_grid, abs=bar.prune_error)
        assert np.allclose(v.grad[0], G[0] / S.sum(), atol=0.05)
