"""What the newer rows keep beside their values (issue 31, third pass over the survivors of
the per-sphere unknown-space rows and the environment row's position uncertainty): which
per-sphere rows are live, the pruning bound each mode subtracts, the diagnostics against
brute force, the shared caches of two rows with different priors on one map, defaults.

Each assertion is against an independent computation (brute force over every boundary
cell, :func:`prune_delta` / :func:`prune_bound` from the row's own term count, a fresh map
view), not the code's own output."""

import numpy as np
import pytest

from kinova_splat.cbf import MapView
from kinova_splat.cbf.barriers.environment import (
    EnvironmentBarrier,
    composite_reference,
    effective_sigma,
    prune_bound,
    prune_delta,
)
from kinova_splat.cbf.barriers.unknown_space import SQRT3_2, UnknownSpaceBarrier
from kinova_splat.splat.info.fisher import FisherPrior, param_columns
from kinova_splat.splat.mapping.occupancy import OccupancyGrid
from tests.cbf.test_branches import FLOOR, _all_free_grid, _edge_of_known_space, _off_centre, _q
from tests.cbf.test_unknown_space import _set
from tests.cbf.test_unknown_space import _voxel_centres as _centres


def _graded_known_space(robot, q, voxel=0.04):
    """Known free space = balls around the sphere centres at ``q`` whose clearance grows
    from 4 cm (first sphere) to 30 cm (last): the spheres' clearances spread over more
    than the composite cut Δ."""
    grid = OccupancyGrid(lower=(-0.9, -1.0, -0.12), upper=(1.1, 1.0, 1.5), voxel=voxel)
    robot.update(q)
    P, r = robot.sphere_centers(), robot.spheres.radius
    X = _centres(grid)
    free = np.zeros(grid.shape, bool)
    for k, (p, rs) in enumerate(zip(P, r)):
        free |= np.linalg.norm(X - p, axis=-1) < rs + 0.04 + 0.26 * k / max(len(P) - 1, 1)
    _set(grid, free=free)
    return grid


def _exact_per_sphere(robot, bar, grid, q):
    """Exact ``min_c ρ_sc`` [S] of every moving sphere over every boundary cell."""
    robot.update(q)
    P = robot.sphere_centers()[np.asarray(robot.spheres.moving, bool)]
    cells = bar.cells_of(grid)
    rho = (
        np.linalg.norm(P[:, None] - cells[None], axis=2) - bar.radii[:, None] - SQRT3_2 * grid.voxel
    )
    return rho.min(axis=1), len(cells)


def test_per_sphere_rows_are_live_exactly_within_the_activation_distance(robot):
    """A row is live iff its sphere's exact clearance is within ``activation``, whatever the
    other spheres' clearances (the composite cut ``U + Δ`` must not decide it): the
    activation is set between spheres, with a live sphere beyond the global minimum + Δ."""
    q0 = _q(robot, 5)
    grid = _graded_known_space(robot, q0)
    world = MapView(occupancy=grid)
    q = _off_centre(robot, q0, 5)
    probe = UnknownSpaceBarrier(robot, planes=FLOOR, mode="per_sphere", activation=10.0)
    probe.evaluate(robot, q, world)
    rho, n_cells = _exact_per_sphere(robot, probe, grid, q)
    # an activation half-way between two sorted clearances, above U + Δ of the composite cut
    srt = np.sort(rho)
    above_cut = srt > srt[0] + probe.delta
    gaps = [i for i in range(len(srt) - 1) if above_cut[i] and srt[i + 1] - srt[i] > 2e-3]
    assert gaps, (srt, probe.delta)
    i = gaps[0]
    act = 0.5 * (srt[i] + srt[i + 1])
    bar = UnknownSpaceBarrier(robot, planes=FLOOR, mode="per_sphere", activation=act)
    v = bar.evaluate(robot, q, world)
    assert "inside" not in v.info.branches()
    np.testing.assert_array_equal(v.valid, rho <= act)
    assert 0 < v.valid.sum() < len(rho)
    # diagnostics: exact minima where live, the global minimum, the cells and the pairs
    np.testing.assert_allclose(v.info.per_sphere_min[v.valid], rho[v.valid], atol=1e-12)
    assert np.all(np.isinf(v.info.per_sphere_min[~v.valid]))
    assert v.info.min_rho == pytest.approx(rho.min(), abs=1e-12)
    assert v.info.n_cells == n_cells
    assert v.info.n_pairs == int(v.valid.sum()) * n_cells
    assert v.info.delta == bar.delta and v.info.prune_error_bound == bar.prune_error


@pytest.mark.parametrize("mode", ["composite", "per_sphere"])
def test_each_mode_subtracts_the_pruning_bound_of_its_own_term_count(robot, mode):
    """A per-sphere row sums one sphere against every cell (N = cells); the composite row
    sums every moving sphere against every cell (N = spheres × cells).  Δ and ε follow
    from N as :func:`prune_delta` and :func:`prune_bound` define them."""
    q0 = _q(robot, 1)
    grid = _edge_of_known_space(robot, q0, clearance=0.1)
    bar = UnknownSpaceBarrier(robot, planes=FLOOR, mode=mode)
    v = bar.evaluate(robot, q0, MapView(occupancy=grid))
    n_cells = len(bar.cells_of(grid))
    n = n_cells * (1 if mode == "per_sphere" else bar.n_spheres)
    delta = prune_delta(bar.beta, n, bar.prune_tol)
    assert bar.delta == pytest.approx(delta, rel=1e-12)
    assert bar.prune_error == pytest.approx(prune_bound(bar.beta, n, delta), rel=1e-12)
    assert v.info.prune_error_bound == bar.prune_error
    assert bar.prune_error <= bar.prune_tol * (1 + 1e-12)


@pytest.mark.parametrize("mode", ["composite", "per_sphere"])
def test_inactive_rows_name_their_mode(robot, mode):
    bar = UnknownSpaceBarrier(robot, outside=False, mode=mode)
    v = bar.evaluate(robot, robot.configuration("home"), MapView(occupancy=_all_free_grid()))
    assert v.info.branches() == {"inactive"} and v.info.path == mode
    assert v.h.shape == (bar.n_rows(),) and not v.valid.any()


def test_documented_defaults(robot):
    """docs/barriers.md: per-sphere rows live within 0.3 m; the position noise σ_n = 1."""
    assert UnknownSpaceBarrier(robot, mode="per_sphere").activation == 0.3
    assert EnvironmentBarrier(robot).position_noise == 1.0
    sigma = np.array([0.01, 0.02])
    p = FisherPrior(2)
    p.H[:, param_columns(p.params)["means"]] = 4.0
    np.testing.assert_array_equal(
        effective_sigma(sigma, p, 0.05), effective_sigma(sigma, p, 0.05, 1.0)
    )


def test_a_prior_without_the_means_columns_leaves_the_position_prior(robot):
    sigma = np.array([0.01, 0.02, 0.03])
    p = FisherPrior(3, params=("log_scales",))
    p.H[:] = 1e6
    np.testing.assert_allclose(effective_sigma(sigma, p, 0.05), np.sqrt(sigma**2 + 0.05**2))


def _prior(n, level):
    rng = np.random.default_rng(3)
    p = FisherPrior(n)
    p.H[:, param_columns(p.params)["means"]] = level * rng.lognormal(0.0, 1.0, (n, 3))
    return p


def test_two_priors_on_one_map_view_do_not_share_their_margins(robot, shelf_map):
    """Rows with different position priors (and one without) evaluated on one map view
    give what each gives on a view of its own: the shared caches (grid index, offsets,
    effective σ) are keyed by the prior; a noise σ_n ≠ 1 is used as given."""
    q = _q(robot, 4)
    prior = _prior(len(shelf_map), 1e3)
    bars = [
        EnvironmentBarrier(robot),
        EnvironmentBarrier(robot, position_prior=0.02),
        EnvironmentBarrier(robot, position_prior=0.5),
        EnvironmentBarrier(robot, position_prior=0.02, position_noise=0.3),
    ]
    shared = MapView(shelf_map, prior)
    got = [b.evaluate(robot, q, shared).h[0] for b in bars]
    alone = [b.evaluate(robot, q, MapView(shelf_map, prior)).h[0] for b in bars]
    np.testing.assert_array_equal(got, alone)
    assert len(set(got)) == len(got)  # four different rows
    # the noise is the one given: brute force with σ_eff(σ, prior, 0.02, 0.3)
    b = bars[3]
    robot.update(q)
    sig = effective_sigma(shelf_map.max_sigma(), prior, 0.02, 0.3)
    h_ref, _, _ = composite_reference(
        robot.sphere_centers(), b.radii, shelf_map.means, sig, b.c_eps, b.beta
    )
    assert h_ref - b.prune_error - 1e-12 <= got[3] <= h_ref + 1e-12
    assert b.reference(robot, shelf_map, prior) == pytest.approx(h_ref, abs=1e-12)
