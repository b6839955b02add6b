"""Values the earlier tests reached only by sign, by gradient or at a coincidence (issue 31,
third pass): the per-sphere unknown-space row of a centre inside the unknown region is its
depth, ``−d − r − ½√3·v`` to the nearest boundary cell (brute force); a warm QP whose cost
matrix changes between solves (the inertia weighting moves with ``q``) solves the new
problem (an independent solver, DAQP); the effective spread with a position noise other
than ½ (where σ_n² and 2σ_n coincide) against its formula written out."""

import numpy as np
import pytest
import qpsolvers

from kinova_splat.cbf import FilterConfig, MapView, SafetyFilter
from kinova_splat.cbf.barriers.environment import effective_sigma
from kinova_splat.cbf.barriers.unknown_space import SQRT3_2, UnknownSpaceBarrier
from kinova_splat.cbf.filter import QPProblem
from kinova_splat.splat.info.fisher import FisherPrior, param_columns
from tests.cbf.test_branches import FLOOR, _off_centre, _q, _unknown_pocket


def test_an_inside_centre_sets_its_row_to_its_depth(robot):
    q0 = _q(robot, 3)
    grid = _unknown_pocket(robot, q0)
    q = _off_centre(robot, q0, 3, size=0.005)
    bar = UnknownSpaceBarrier(robot, planes=FLOOR, mode="per_sphere", activation=0.05)
    v = bar.evaluate(robot, q, MapView(occupancy=grid))
    assert v.info.n_inside == 1
    robot.update(q)
    P = robot.sphere_centers()[np.asarray(robot.spheres.moving, bool)]
    k = int(np.argmin(v.h))
    cells = bar.cells_of(grid)
    d = np.linalg.norm(cells - P[k], axis=1).min()
    depth = -d - bar.radii[k] - SQRT3_2 * grid.voxel
    assert v.h[k] == pytest.approx(depth, abs=1e-12)
    assert v.info.per_sphere_min[k] == pytest.approx(depth, abs=1e-12)
    assert v.info.min_rho == pytest.approx(depth, abs=1e-12)


@pytest.mark.parametrize("seed", range(3))
def test_a_warm_qp_whose_cost_matrix_changes_solves_the_new_problem(seed):
    rng = np.random.default_rng(seed)
    n, m = 7, 4
    C = rng.normal(size=(m, n))
    g = rng.normal(size=n) * 3
    box = np.full(n, 0.8)
    b = C @ rng.uniform(-0.3, 0.3, n) - 0.1
    f = SafetyFilter.__new__(SafetyFilter)  # only _solve and its config are used
    f.config, f._dims = FilterConfig(), None
    for _ in range(4):
        M = rng.normal(size=(n, n))
        H = M @ M.T + 0.5 * np.eye(n)
        p = QPProblem(H, g, C, b, np.full(m, 1e20), -box, box, tuple(f"r{i}" for i in range(m)), 0)
        x = f._solve(p)[0]
        ref = qpsolvers.solve_qp(H, g, -C, -b, lb=-box, ub=box, solver="daqp")
        np.testing.assert_allclose(x, ref, atol=1e-6)


@pytest.mark.parametrize("noise", [0.3, 1.0, 2.5])
def test_the_effective_spread_with_a_position_noise_other_than_one_half(noise):
    """σ_eff² = σ² + 1 / (1/σ₀² + Ī_μ/σ_n²), Ī_μ the mean of the three means' columns."""
    sigma = np.array([0.01, 0.02, 0.005])
    p = FisherPrior(3)
    cols = param_columns(p.params)["means"]
    p.H[:, cols] = np.array([[1.0, 2.0, 3.0], [10.0, 0.0, 20.0], [0.0, 0.0, 0.0]])
    info = np.array([2.0, 10.0, 0.0])
    want = np.sqrt(sigma**2 + 1.0 / (1.0 / 0.04**2 + info / (noise * noise)))
    np.testing.assert_allclose(effective_sigma(sigma, p, 0.04, noise), want, rtol=1e-12)
