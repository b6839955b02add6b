"""The environment row's speed bound near the map, where it is below the full box: the
per-sphere displacement bounds reach the soft-min bound (a mutation survivor of the sixth
pass, issue 31, passed a bound that proved the full box), and a bound that is not one
finite number per sphere is refused."""

import numpy as np
import pytest

from kinova_splat.cbf import MapView, StepContext
from kinova_splat.cbf.barriers.environment import EnvironmentBarrier, softmin_scale_bound
from kinova_splat.errors import ShapeError
from tests.cbf.helpers import random_map


def test_the_scale_bound_near_the_map_uses_each_spheres_own_bound(robot):
    """A block of Gaussians 2–8 cm beyond the arm's foremost sphere at ``home``: the bound
    is the soft-min bound of the row's own pieces with each sphere's displacement bound,
    strictly inside (0, 1), and it falls as the block comes nearer."""
    q = robot.configuration("home")
    c = robot.sphere_centers(q)
    front = c[np.argmax(c[:, 0])]
    bar = EnvironmentBarrier(robot)
    tol, shares = 2e-4, []
    for gap in (0.08, 0.05, 0.02):
        lo = front + np.array([gap + 0.05, -0.1, -0.1])
        gmap = random_map(
            np.random.default_rng(3), 300, lo=tuple(lo), hi=tuple(lo + 0.2), smax=0.01
        )
        ctx = StepContext.at(robot, q, None, MapView(gmap))
        v = bar.compute(ctx)
        U, sums, pruned = v.info.softmin
        lam_s = robot.sphere_step_bound(ctx.dt)
        ref = softmin_scale_bound(U, sums, pruned, bar.prune_error, lam_s, bar.beta, tol)
        assert 0.0 < ref < 1.0
        assert bar.scale_bound(ctx, v, tol, bar.step_bound(ctx, v)) == pytest.approx(ref, abs=1e-12)
        shares.append(ref)
    assert shares[0] > shares[1] > shares[2]


def test_a_bound_that_is_not_one_finite_number_per_sphere_is_refused():
    sums = np.array([1.0, 0.5])
    with pytest.raises(ShapeError, match="finite, one per sphere"):
        softmin_scale_bound(0.1, sums, 0.0, 0.0, np.array([0.01, np.nan]), 300.0, 1e-4)
    with pytest.raises(ShapeError, match="one per sphere"):
        softmin_scale_bound(0.1, sums, 0.0, 0.0, np.array([0.01]), 300.0, 1e-4)
    with pytest.raises(ShapeError):
        softmin_scale_bound(0.1, sums, 0.0, 0.0, None, 300.0, 1e-4)
