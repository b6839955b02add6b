"""The slack weight and the Gaussian grid index against their definitions (issue 31, third
pass over the survivors of ``slack.py`` and ``spatial_index.py``): the weight's parameter
boundaries, its hard mode, the urgency term's length scale, a reset to the fresh state; the
index's empty and one-Gaussian appends, the buffer's policy (rebuilt only when it outgrows
``max(min_merge, merge_fraction · n_main)``), the global ids of every grid's Gaussians (the
perception row reads the prior through them) and a composite query after an append against
brute force."""

import numpy as np
import pytest
from scipy.special import logsumexp

from kinova_splat.cbf import SlackWeight
from kinova_splat.cbf.spatial_index import GaussianGridIndex
from kinova_splat.errors import ParameterError, ShapeError


@pytest.mark.parametrize(
    "kw",
    [
        {"leak": 0.0},
        {"leak": 1.0},
        {"leak": 1.5},
        {"d0": 0.0},
        {"xi_min": 0.0},
        {"xi_min": 5.0, "xi_max": 5.0},
    ],
)
def test_slack_weight_parameters_keep_their_open_boundaries(kw):
    with pytest.raises(ParameterError):
        SlackWeight(**kw)


def test_slack_weight_follows_its_formula_and_resets_to_the_fresh_state():
    """ξ = ξ_min + (ξ_max − ξ_min)(1 − e^{−z}), z = μ δ̄ + a e^{−d/d₀}, δ̄ = λ δ̄ + δ*."""
    w = SlackWeight(xi_min=2.0, xi_max=50.0, leak=0.5, mu=3.0, a=1.5, d0=0.4)
    w.observe([0.2, -1.0, 0.1])  # negative entries count as 0: δ* = 0.3
    for d, dbar in ((0.3, 0.3), (1.1, 0.15)):
        z = 3.0 * dbar + 1.5 * np.exp(-d / 0.4)
        assert w.weight(d) == pytest.approx(2.0 + 48.0 * (1.0 - np.exp(-z)), rel=1e-12)
        w.observe(0.0)
    w.observe(0.7)
    w.weight(0.5)
    w.reset()
    assert w.integrated == 0.0
    assert w.weight(float("inf")) == 2.0  # z = 0: the fresh weight
    assert SlackWeight(mode="hard").weight(0.1) == float("inf")
    assert SlackWeight(mode="fixed", xi_fixed=7.0).weight(0.1) == 7.0
    with pytest.raises(ShapeError):
        w.observe([np.nan])


def _index(n=50, seed=0, **kw):
    rng = np.random.default_rng(seed)
    return GaussianGridIndex(rng.uniform(0, 1, (n, 3)), rng.uniform(0.0, 0.02, n), **kw), rng


def _ids_map_to_the_means(idx):
    for g in idx.grids():
        np.testing.assert_array_equal(g.means, idx._all_means[g.ids])
        np.testing.assert_array_equal(g.cs, idx._all_cs[g.ids])


def test_appends_keep_the_buffer_policy_and_every_gaussians_global_id():
    idx, rng = _index(min_merge=5, merge_fraction=0.0)
    idx.append(np.zeros((0, 3)), np.zeros(0))  # nothing to add: nothing rebuilt
    assert (len(idx), idx.n_buffer, idx.full_rebuilds, idx.buffer_rebuilds) == (50, 0, 1, 0)
    one = np.array([[0.3, 0.3, 1.4]])
    idx.append(one, [0.01])  # one Gaussian goes to the buffer
    assert (len(idx), idx.n_buffer, idx.buffer_rebuilds) == (51, 1, 1)
    d = idx.nearest(one, np.zeros(1), delta=1.0)  # and is found there
    assert d[0] == pytest.approx(-0.01, abs=1e-12)
    idx.append(rng.uniform(0, 1, (4, 3)), np.full(4, 0.01))  # 5 in the buffer: not > 5
    assert (idx.n_buffer, idx.full_rebuilds, idx.buffer_rebuilds) == (5, 1, 2)
    _ids_map_to_the_means(idx)
    idx.append(rng.uniform(0, 1, (1, 3)), [0.01])  # 6 > 5: the main grid is rebuilt
    assert (idx.n_main, idx.n_buffer, idx.full_rebuilds, idx.buffer_rebuilds) == (56, 0, 2, 2)
    _ids_map_to_the_means(idx)
    # the buffer's bound also grows with the main grid: 0.1 · 56 = 5.6 → 6 stay buffered
    idx.merge_fraction = 0.1
    idx.min_merge = 0
    idx.append(rng.uniform(0, 1, (5, 3)), np.full(5, 0.01))
    assert (idx.n_buffer, idx.full_rebuilds) == (5, 2)
    with pytest.raises(ShapeError, match="^means"):
        idx.append(np.zeros((2, 2)), np.zeros(2))
    with pytest.raises(ShapeError, match="^cs"):
        idx.append(np.zeros((2, 3)), np.zeros(3))


def test_a_composite_query_after_an_append_matches_brute_force():
    idx, rng = _index(n=200, seed=1)
    centers = rng.uniform(0.2, 0.8, (4, 3))
    radii = np.full(4, 0.05)
    beta, delta = 40.0, 10.0  # a cut past every pair: the sums are exact
    idx.composite(centers, radii, delta, beta)  # leaves a hint of its closest pair
    new = rng.uniform(0, 1, (30, 3))
    idx.append(new, np.full(30, 0.01))
    U, S, G, cnt, smin = idx.composite(centers, radii, delta, beta)
    means, cs = idx._all_means, idx._all_cs
    rho = np.linalg.norm(centers[:, None] - means[None], axis=2) - cs[None] - radii[:, None]
    assert U >= rho.min() - 1e-12 and np.all(cnt == len(idx))
    h = U - np.log(S.sum()) / beta
    assert h == pytest.approx(-logsumexp(-beta * rho) / beta, abs=1e-10)
    np.testing.assert_allclose(smin, rho.min(axis=1), atol=1e-12)


def test_a_map_wider_than_the_voxel_budget_coarsens_its_cells_and_stays_exact():
    """Two clusters 600 m apart: at 4 cm the dense grid would hold ~3e12 voxels; the index
    coarsens its cell until it holds at most 8e6 and its queries still match brute force
    (the Gaussians at the box's corners included)."""
    rng = np.random.default_rng(2)
    means = np.vstack([rng.uniform(0, 1, (40, 3)), rng.uniform(0, 1, (40, 3)) + 600.0])
    cs = rng.uniform(0.0, 0.02, 80)
    idx = GaussianGridIndex(means, cs, cell=0.04)
    g = idx.grids()[0]
    assert np.prod(g.dims) <= 8e6 and g.cell > 0.04
    assert np.all(g.lo <= means.min(axis=0)) and np.all(g.lo + g.dims * g.cell >= means.max(axis=0))
    centers = np.vstack([means[[0, 79]] + 0.3, [[300.0, 300.0, 300.0]]])
    radii = np.full(3, 0.05)
    rho = np.linalg.norm(centers[:, None] - means[None], axis=2) - cs[None] - radii[:, None]
    best = idx.nearest(centers, radii, delta=1e3, dact=1e4, per_sphere=True)
    np.testing.assert_allclose(best, rho.min(axis=1), atol=1e-12)
