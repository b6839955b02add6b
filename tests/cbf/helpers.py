"""Helpers shared by the cbf tests."""

import numpy as np


def random_map(rng, n, lo=(0.3, -0.5, 0.0), hi=(1.0, 0.5, 1.0), smax=0.03):
    from kinova_splat.splat.gaussian_map import GaussianMap

    means = rng.uniform(lo, hi, (n, 3))
    scales = rng.uniform(0.002, smax, (n, 3))
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    return GaussianMap.from_arrays(means, scales, np.full((n, 3), 0.5), np.full(n, 0.9), q)


def fd_grad(fun, q, eps=1e-6):
    """Central finite differences of a vector function of q: [m, nq].

    Rows that are +inf (inactive padding rows) come out NaN; callers mask them."""
    cols = []
    for i in range(q.size):
        e = np.zeros_like(q)
        e[i] = eps
        with np.errstate(invalid="ignore"):
            cols.append((fun(q + e) - fun(q - e)) / (2 * eps))
    return np.stack(cols, axis=1)


HARD = ("joint_limits", "self_collision", "singularity", "environment")


def hard_filter(robot, gmap=None, names=HARD, **kw):
    """A SafetyFilter over the hard rows ``names`` (by registry name) and the map ``gmap``."""
    from kinova_splat.cbf import BarrierSpec, MapView, SafetyFilter, build_barriers

    names = names if gmap is not None else tuple(n for n in names if n != "environment")
    bars = build_barriers([BarrierSpec(n) for n in names], robot)
    return SafetyFilter(robot, bars, world=MapView(gmap), **kw)


def ctx_at(robot, q, gmap=None, u_ref=None):
    """A step context at ``q`` over the map ``gmap`` (an empty map by default)."""
    from kinova_splat.cbf import MapView, StepContext

    return StepContext.at(robot, q, u_ref, MapView(gmap))
