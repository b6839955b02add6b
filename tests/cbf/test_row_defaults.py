"""Defaults that tie the comparison rows to the rows they are compared with."""

import numpy as np

from kinova_splat.cbf.barriers.environment import EnvironmentBarrier
from kinova_splat.cbf.barriers.per_gaussian import PerGaussianBarrier


def test_per_gaussian_baseline_keeps_the_composite_rows_sphere_margin(robot):
    """The per-Gaussian rows (the baseline of the composite row) inflate the spheres by the
    same margin as the environment row, so a comparison of the two differs only in how
    the rows are formed."""
    np.testing.assert_array_equal(PerGaussianBarrier(robot).radii, EnvironmentBarrier(robot).radii)
