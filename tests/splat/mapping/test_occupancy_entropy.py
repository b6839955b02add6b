"""OccupancyGrid.entropy against scipy's entropy per voxel, and what a frame lowers it by."""

import numpy as np
import pytest
import scipy.stats as sstats

from kinova_splat.splat.mapping.occupancy import OccupancyGrid


def test_entropy_is_the_sum_of_voxel_binary_entropies():
    g = OccupancyGrid(lower=(0, 0, 0), upper=(0.3, 0.2, 0.1), voxel=0.05)
    rng = np.random.default_rng(0)
    assert g.entropy() == pytest.approx(g.log_odds.size * np.log(2.0))
    g.touched[:] = rng.random(g.shape) < 0.6
    g.log_odds[g.touched] = rng.normal(0.0, 3.0, int(g.touched.sum())).astype(np.float32)
    p = 1.0 / (1.0 + np.exp(-g.log_odds.astype(np.float64)))
    ref = sum(sstats.entropy([pi, 1.0 - pi]) for pi in p[g.touched])
    ref += (g.log_odds.size - g.touched.sum()) * np.log(2.0)
    assert g.entropy() == pytest.approx(ref, rel=1e-9)


def test_marking_space_free_lowers_it_and_marking_again_at_the_clamp_does_not():
    g = OccupancyGrid(lower=(0, 0, 0), upper=(0.4, 0.4, 0.4), voxel=0.02)
    h0 = g.entropy()
    g.mark_free_spheres(np.array([[0.2, 0.2, 0.2]]), np.array([0.08]))
    h1 = g.entropy()
    assert h1 < h0
    assert g.state_counts()["free"] > 0
    g.mark_free_spheres(np.array([[0.2, 0.2, 0.2]]), np.array([0.08]))
    assert g.entropy() <= h1 + 1e-9
