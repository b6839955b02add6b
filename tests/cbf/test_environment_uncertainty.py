"""The environment row with each Gaussian's position uncertainty (issue 27, item 4):
σ₀ = 0 is the paper's row, the margin falls monotonically with the information, the
pruned value keeps its bound against brute force, the gradient matches differences."""

import numpy as np
import pytest

from kinova_splat.cbf import MapView
from kinova_splat.cbf.barriers.environment import EnvironmentBarrier, effective_sigma
from kinova_splat.errors import ParameterError, ShapeError
from kinova_splat.splat.info.fisher import FisherPrior, param_columns
from tests.cbf.helpers import fd_check_branch
from tests.cbf.test_branches import _q


def _prior(n, level, seed=0):
    """A prior whose means' information is ``level`` times log-normal values."""
    rng = np.random.default_rng(seed)
    p = FisherPrior(n)
    p.H[:, param_columns(p.params)["means"]] = level * rng.lognormal(0.0, 1.0, (n, 3))
    return p


def test_effective_sigma_against_its_definition():
    sigma = np.array([0.01, 0.02, 0.03])
    p = _prior(3, 1.0)
    info = p.H[:, param_columns(p.params)["means"]].mean(axis=1)
    want = np.sqrt(sigma**2 + 1.0 / (1.0 / 0.05**2 + info / 0.5**2))
    np.testing.assert_allclose(effective_sigma(sigma, p, 0.05, 0.5), want, rtol=1e-12)
    np.testing.assert_array_equal(effective_sigma(sigma, p, 0.0), sigma)
    np.testing.assert_allclose(effective_sigma(sigma, None, 0.05), np.sqrt(sigma**2 + 0.05**2))
    with pytest.raises(ShapeError, match="fisher_prior"):
        effective_sigma(sigma, _prior(4, 1.0), 0.05)


def test_zero_prior_is_the_paper_row_and_information_shrinks_the_margin(robot, shelf_map):
    """σ₀ = 0 gives the default row's numbers exactly; with σ₀ = 3 cm the row is lower (a
    larger margin), and rises monotonically toward the paper's row as the information on
    the means grows."""
    q = _q(robot, 2)
    n = len(shelf_map)
    paper = EnvironmentBarrier(robot).evaluate(robot, q, MapView(shelf_map))
    zero = EnvironmentBarrier(robot, position_prior=0.0).evaluate(
        robot, q, MapView(shelf_map, _prior(n, 1.0))
    )
    np.testing.assert_array_equal(zero.h, paper.h)
    np.testing.assert_array_equal(zero.grad, paper.grad)
    hs = []
    for level in (0.0, 1e2, 1e4, 1e6, 1e9):
        bar = EnvironmentBarrier(robot, position_prior=0.03)
        hs.append(bar.evaluate(robot, q, MapView(shelf_map, _prior(n, level))).h[0])
    assert all(a < b for a, b in zip(hs, hs[1:])), hs
    assert hs[0] < paper.h[0] - 0.01  # 3 cm of position prior: c_ε·σ_μ larger margins
    assert hs[-1] == pytest.approx(paper.h[0], abs=1e-5)


def test_pruned_value_keeps_its_bound_and_the_gradient_its_differences(robot, shelf_map):
    prior = _prior(len(shelf_map), 1e3)
    world = MapView(shelf_map, prior)
    bar = EnvironmentBarrier(robot, position_prior=0.03)
    for seed in (0, 1):
        q = _q(robot, seed)
        h = bar.evaluate(robot, q, world).h[0]
        ref = bar.reference(robot, shelf_map, prior)
        assert ref - bar.prune_error - 1e-12 <= h <= ref + 1e-12
    from tests.cbf.test_branches import make_near_map

    near = make_near_map()
    near_world = MapView(near, _prior(len(near), 1e3))
    v = fd_check_branch(bar, robot, _q(robot, 11), near_world, "composite")
    assert np.isfinite(v.h[0])


def test_position_parameters_are_checked(robot):
    with pytest.raises(ParameterError, match="^position_prior:"):
        EnvironmentBarrier(robot, position_prior=-0.01)
    with pytest.raises(ParameterError, match="^position_noise:"):
        EnvironmentBarrier(robot, position_prior=0.01, position_noise=0.0)
