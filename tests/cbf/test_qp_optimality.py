"""The safety QP returns its minimiser, not only a feasible point (a defect the mutation
run's tests found: proxsuite's default stopping rule checks the primal and dual residuals
only, so a warm start from the previous step's point and multipliers passed it at once
when only a bound had moved, and the previous command came back).  Checked against the
closed form of a box-only problem and against an independent solver (DAQP, an exact
active-set method; Clarabel's interior point was 1e-5 off on one of these) on random
problems of the filter's shape."""

import numpy as np
import pytest
import qpsolvers

from kinova_splat.cbf import FilterConfig, SafetyFilter
from tests.cbf.test_fallback_contracts import _e, _Share


def test_a_box_that_grows_between_warm_solves_gives_the_new_optimum(robot):
    """Same rows, same cost, the speed share 1/4 → 1/2 → 1 → 0.3: each command is the
    nominal clipped to that step's box (it stayed at 1/4 of the box before the fix)."""
    q = robot.configuration("home")
    bar = _Share(_e(robot, 0, -1.0), 100.0, q)
    f = SafetyFilter(
        robot, [bar], config=FilterConfig(weighting="identity", near_velocity_scale=0.1)
    )
    lo, hi = robot.control_bounds()
    u_ref = np.r_[-5.0, np.zeros(robot.nu - 1)]
    for share in (0.25, 0.5, 1.0, 0.3):
        bar.share = share
        res = f.solve(q, u_ref)
        assert not res.fallback and res.speed_scale == share
        assert res.u[0] == pytest.approx(share * lo[0], abs=1e-7)
        np.testing.assert_allclose(res.u[1:], 0.0, atol=1e-7)


@pytest.mark.parametrize("seed", range(4))
def test_the_filter_qp_matches_an_independent_solver(seed):
    """Random strictly convex problems of the filter's shape (cost, rows A u ≥ b with b
    feasible at a known point, a box), solved one after another on one warm QP with the
    bounds moving between solves: every solution equals DAQP's within 1e-6."""
    from kinova_splat.cbf.filter import QPProblem

    rng = np.random.default_rng(seed)
    n, m = 7, 5
    M = rng.normal(size=(n, n))
    H = M @ M.T + 0.5 * np.eye(n)
    C = rng.normal(size=(m, n))
    f = SafetyFilter.__new__(SafetyFilter)  # only _solve and its config are used
    f.config, f._dims = FilterConfig(), None
    g = rng.normal(size=n) * 3
    for k in range(6):
        if k % 2 == 0:  # odd solves keep the cost and move only the bounds
            g = rng.normal(size=n) * 3
        box = rng.uniform(0.2, 1.5, n)
        x0 = rng.uniform(-0.5, 0.5, n) * box  # a feasible point
        b = C @ x0 - rng.uniform(0.0, 0.3, m)
        p = QPProblem(H, g, C, b, np.full(m, 1e20), -box, box, tuple(f"r{i}" for i in range(m)), 0)
        x = f._solve(p)[0]
        ref = qpsolvers.solve_qp(H, g, -C, -b, lb=-box, ub=box, solver="daqp")
        np.testing.assert_allclose(x, ref, atol=1e-6)
