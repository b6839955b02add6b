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


def fd_check_branch(bar, robot, q, world, branch, eps=1e-6, atol=1e-6, rtol=1e-4, live=1e-2):
    """Central finite differences of ``bar``'s rows at ``q`` against its analytic gradient,
    on the code branch ``branch`` (a name of ``bar.branches``): the branch must have
    produced the value at ``q`` *and* at every point of the difference stencil (otherwise
    the check would compare two branches' numbers and prove nothing about either).
    ``live``: the smallest largest |gradient entry| accepted (a vanishing gradient checks
    nothing).  Returns the value at ``q``."""
    assert branch in bar.branches, f"{type(bar).__name__} declares no branch {branch!r}"
    v = bar.evaluate(robot, q, world)
    assert branch in v.info.branches(), f"at q the value came from {set(v.info.branches())}"
    taken, terms = [], []

    def h(x):
        w = bar.evaluate(robot, x, world)
        taken.append(w.info.branches())
        terms.append(getattr(w.info, "n_terms", None))
        return w.h

    G = fd_grad(h, q, eps)
    robot.update(q)
    off = [sorted(b) for b in taken if branch not in b]
    assert not off, f"the stencil left branch {branch!r}: {off[:3]}"
    # a pruned soft-min is smooth only while the summed pairs stay the same: a pair that
    # crosses the cut inside the stencil moves h by up to e^{-βΔ}/β, which a difference
    # over 2·eps would read as a gradient error
    n0 = getattr(v.info, "n_terms", None)
    assert all(t == n0 for t in terms), f"the summed pairs changed in the stencil: {set(terms)}"
    rows = np.isfinite(v.h)
    assert rows.any()
    if live is not None:
        assert np.abs(v.grad[rows]).max() > live, "a vanishing gradient checks nothing"
    np.testing.assert_allclose(v.grad[rows], G[rows], atol=atol, rtol=rtol)
    return v


def filtered_approach(robot, bar, world, q0, steps=80, seed=0):
    """Drive the arm from ``q0`` with a nominal at 80 % of the joint limits (random signs)
    through a filter of ``bar`` alone for ``steps`` model steps ``q + u·dt``; every live row
    of ``bar`` must stay ≥ 0 at every next state (forward invariance).  Returns the joint
    path length [rad] (a caller checks the arm did not stand still)."""
    from kinova_splat.cbf import SafetyFilter

    filt = SafetyFilter(robot, [bar], world=world)
    q = np.array(q0, float)
    hi = robot.control_bounds()[1]
    u_ref = 0.8 * hi * np.sign(np.random.default_rng(seed).normal(size=robot.nu))
    moved = 0.0
    for _ in range(steps):
        res = filt.solve(q, u_ref)
        q_next = q + res.u * filt.config.dt
        moved += float(np.linalg.norm(q_next - q))
        q = q_next
        v = bar.evaluate(robot, q, world)
        assert v.h[v.valid].min() >= -1e-6
    return moved


def assert_joint_limit_invariant(robot, config, push: float, others: float = 0.0, steps=150):
    """Drive the first limited joint from 0.05 rad below its upper limit with a reference
    ``push`` [rad/s] on it (``others`` on every other joint) through a filter of
    ``config`` with the joint-limit row: the plant (``q += u·dt``) never crosses the limit,
    no step falls back, and the joint ends nearer the limit than it began."""
    from kinova_splat.cbf.barriers.joint_limits import JointLimitBarrier
    from kinova_splat.cbf.filter import SafetyFilter

    f = SafetyFilter(robot, [JointLimitBarrier(robot)], config=config)
    q = robot.configuration("home").copy()
    j = int(np.flatnonzero(robot.limited)[0])
    q[j] = robot.q_upper[j] - 0.05
    u_ref = np.full(robot.nu, float(others))
    u_ref[j] = float(push)
    for _ in range(steps):
        res = f.solve(q, u_ref)
        assert not res.fallback
        q = q + res.u * f.config.dt
        assert q[j] <= robot.q_upper[j] + 1e-9
    assert q[j] > robot.q_upper[j] - 0.05  # it moved toward the limit, not held off
