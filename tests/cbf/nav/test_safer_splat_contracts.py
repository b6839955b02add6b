"""Contracts of the SAFER-Splat baseline (kinova_splat/nav/safer_splat.py), each checked
against a computation that does not use the code under test:

* the CBF rows against the published double-integrator second-order CBF, written out here
  in closed form for spherical Gaussians (closest point, gradient and Hessian of the squared
  distance to a sphere), with gains other than the published ones (β ≠ 1, so αβ ≠ α/β) and
  with the published defaults;
* the QP against another solver (daqp through qpsolvers) and closed forms (one row, a box,
  no row), the reported bookkeeping against counts made here;
* ``minimal_rows`` against linear programs (scipy's HiGHS): every dropped row is implied by
  the kept ones, every kept row is needed;
* the constructor's parameters: rejected where the docstring says, used where accepted;
* forward invariance of a short closed-loop episode, the clearance computed in closed form.
"""

import time

import numpy as np
import pytest
import qpsolvers
from scipy.optimize import linprog

from kinova_splat.errors import ParameterError, ShapeError
from kinova_splat.nav.safer_splat import GRAD_FLOOR, SaferSplatFilter, minimal_rows
from kinova_splat.splat.gaussian_map import GaussianMap

ALPHA, BETA = 2.0, 3.0  # not the published 5 and 1: β ≠ 1 tells αβ from α/β


def _spheres(means, radii):
    """A map of spherical Gaussians (all three scales equal, identity rotation)."""
    means = np.asarray(means, float).reshape(-1, 3)
    n = len(means)
    scales = np.repeat(np.asarray(radii, float).reshape(n, 1), 3, axis=1)
    return GaussianMap.from_arrays(means, scales, np.full((n, 3), 0.5), np.full(n, 0.9))


def _sphere_barrier(x, v, mu, s, r):
    """Closed form of SAFER-Splat's barrier of a robot sphere (centre ``x``, radius ``r``)
    against a sphere of radius ``s`` at ``mu``: with ``ρ = ‖x − μ‖``, ``n = (x − μ)/ρ`` and
    the signed distance ``δ = ρ − s`` (``φ = sign δ``): ``h = φ δ² − r²``,
    ``∇h = 2 φ δ n``, ``∇²h = φ (2 n nᵀ + 2 (δ/ρ)(I − n nᵀ))``.  Returns ``h, ∇h, vᵀ∇²h v``."""
    d = x - mu
    rho = np.linalg.norm(d)
    n = d / rho
    delta = rho - s
    phi = 1.0 if delta >= 0.0 else -1.0
    nn = np.outer(n, n)
    hess = phi * (2.0 * nn + 2.0 * (delta / rho) * (np.eye(3) - nn))
    return phi * delta**2 - r**2, 2.0 * phi * delta * n, v @ hess @ v


def _published_rows(x, gm, r, alpha, beta):
    """The published second-order CBF ``ḧ + α ḣ + β (ḣ + α h) ≥ 0`` with ``ḧ = ∇h·u +
    vᵀ∇²h v`` as ``A u ≤ b``, each row divided by ``‖∇h‖``, for a map of spheres."""
    p, v = x[:3], x[3:]
    A, b, hs = [], [], []
    for mu, s in zip(gm.means, gm.scales[:, 0]):
        h, g, curv = _sphere_barrier(p, v, mu, s, r)
        nrm = np.linalg.norm(g)
        A.append(-g / nrm)
        b.append((curv + (alpha + beta) * g @ v + alpha * beta * h) / nrm)
        hs.append(h)
    return np.array(A).reshape(-1, 3), np.array(b), np.array(hs)


def _box(a_max):
    a = np.broadcast_to(np.asarray(a_max, float), (3,))
    return np.vstack([np.eye(3), -np.eye(3)]), np.concatenate([a, a])


def _daqp(A, b, u_des):
    """The reference QP ``min ½‖u − u_des‖² s.t. A u ≤ b`` by daqp (an active-set solver,
    not the filter's interior-point Clarabel)."""
    u = qpsolvers.solve_qp(np.eye(3), -np.asarray(u_des, float), A, b, solver="daqp")
    assert u is not None
    return u


def _scene(seed, n=40):
    """Spheres spread in front of the robot (x > 0.4), none touching it at the origin."""
    rng = np.random.default_rng(seed)
    means = np.c_[rng.uniform(0.5, 1.5, n), rng.uniform(-0.6, 0.6, (n, 2))]
    return _spheres(means, rng.uniform(0.03, 0.12, n))


def _state(rng):
    return np.r_[rng.uniform(-0.1, 0.1, 3), rng.uniform(0.2, 0.6), rng.normal(size=2) * 0.2]


# ------------------------------------------------------------------------------------ rows
def test_rows_are_the_published_second_order_cbf():
    """rows(x) = the closed-form published rows, for gains (2, 3) and for the defaults,
    which are the published α = 5, β = 1; robot inside one sphere (φ = −1) included."""
    rng = np.random.default_rng(0)
    gm = _scene(1)
    gm = _spheres(np.r_[gm.means, [[0.05, 0.02, -0.03]]], np.r_[gm.scales[:, 0], 0.2])
    for kw, (alpha, beta) in [(dict(alpha=ALPHA, beta=BETA), (ALPHA, BETA)), ({}, (5.0, 1.0))]:
        filt = SaferSplatFilter(gm, radius=0.07, **kw)
        for _ in range(4):
            x = _state(rng)
            A, b, h = filt.rows(x)
            A_ref, b_ref, h_ref = _published_rows(x, gm, 0.07, alpha, beta)
            assert h_ref[-1] < 0  # the robot's centre is inside the last sphere
            np.testing.assert_allclose(h, h_ref, rtol=1e-10, atol=1e-14)
            np.testing.assert_allclose(A, A_ref, rtol=1e-9, atol=1e-12)
            np.testing.assert_allclose(b, b_ref, rtol=1e-9, atol=1e-9)


def test_row_with_vanishing_gradient_is_divided_by_the_floor():
    """Centre exactly on a sphere's surface (``∇h = 0``, ``h = −r²``): the row is
    ``0·u ≤ αβ(−r²)/GRAD_FLOOR`` (module docstring), finite and infeasible for every ``u``;
    the filter reports the failure and returns ``u_des``."""
    gm = _spheres([[0.0, 0.0, 0.0]], [0.5])
    filt = SaferSplatFilter(gm, radius=0.25, alpha=ALPHA, beta=BETA)
    x = np.r_[0.5, 0.0, 0.0, 0.0, 0.0, 0.0]
    A, b, h = filt.rows(x)
    assert np.all(np.isfinite(A)) and np.all(np.isfinite(b))
    np.testing.assert_array_equal(A, np.zeros((1, 3)))
    assert h[0] == -(0.25**2)
    assert b[0] == pytest.approx(ALPHA * BETA * -(0.25**2) / GRAD_FLOOR, rel=1e-12)
    u_des = np.array([0.3, -0.2, 0.1])
    res = filt.solve(x, u_des)
    assert res.success is False and res.status != "Solved"
    np.testing.assert_array_equal(res.u, u_des)


def test_gains_below_one_are_accepted_and_used():
    """α, β ∈ (0, 1) are valid gains (the docstring asks only for positive gains)."""
    gm = _scene(2)
    x = np.r_[0.0, 0.0, 0.0, 0.4, 0.1, -0.1]
    A, b, _ = SaferSplatFilter(gm, radius=0.05, alpha=0.5, beta=0.25).rows(x)
    A_ref, b_ref, _ = _published_rows(x, gm, 0.05, 0.5, 0.25)
    np.testing.assert_allclose(A, A_ref, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(b, b_ref, rtol=1e-9, atol=1e-9)


# -------------------------------------------------------------------------------------- QP
def test_qp_solution_matches_another_solver_on_all_rows():
    """solve(x, u_des).u is the daqp optimum over every row (all Gaussians, unreduced) and
    the box, so the reduction lost no active row; it satisfies each row and the box; and
    ``last_rows`` are the rows the QP was given (daqp on them gives the same ``u``)."""
    rng = np.random.default_rng(3)
    gm = _scene(4, n=60)
    filt = SaferSplatFilter(gm, radius=0.06, a_max=[2.0, 1.5, 1.0], alpha=ALPHA, beta=BETA)
    assert filt.last_rows is None  # no step yet
    bA, bb = _box([2.0, 1.5, 1.0])
    active = 0
    for _ in range(5):
        x = _state(rng)
        x[3] = rng.uniform(0.8, 1.4)  # fast toward the spheres
        u_des = np.r_[2.0, rng.normal(size=2)]
        res = filt.solve(x, u_des)
        assert res.success and res.status == "Solved" and res.reduced is True
        A, b, _ = _published_rows(x, gm, 0.06, ALPHA, BETA)
        A_all, b_all = np.vstack([A, bA]), np.r_[b, bb]
        np.testing.assert_allclose(res.u, _daqp(A_all, b_all, u_des), atol=1e-6)
        assert np.all(A_all @ res.u <= b_all + 1e-6)
        A_qp, b_qp = filt.last_rows
        assert len(b_qp) == res.rows_qp < len(b_all) == res.rows_total
        np.testing.assert_array_equal(A_qp[-6:], bA)  # the box rows close the QP's rows
        np.testing.assert_allclose(res.u, _daqp(A_qp, b_qp, u_des), atol=1e-6)
        active += not np.allclose(res.u, np.clip(u_des, -bb[3:], bb[:3]), atol=1e-3)
    assert active >= 3  # the CBF rows, not the box alone, shaped most solutions


def test_kept_rows_imply_every_dropped_row():
    """The minimal H-representation inside solve() keeps the feasible set of the CBF rows:
    for each row of the full set, its largest value over the kept CBF rows (an LP) is at
    most its bound."""
    rng = np.random.default_rng(5)
    gm = _scene(6, n=50)
    filt = SaferSplatFilter(gm, radius=0.05, alpha=ALPHA, beta=BETA, box=False)
    for _ in range(2):
        x = _state(rng)
        res = filt.solve(x, np.zeros(3))
        assert res.reduced is True
        A, b, _ = _published_rows(x, gm, 0.05, ALPHA, BETA)
        A_k, b_k = filt.last_rows
        assert len(b_k) < len(b)
        for a_i, b_i in zip(A, b):
            lp = linprog(-a_i, A_ub=A_k, b_ub=b_k, bounds=[(None, None)] * 3, method="highs")
            assert lp.status == 0 and -lp.fun <= b_i + 1e-7 * max(1.0, abs(b_i))


def test_one_row_qp_is_the_projection_on_the_halfspace():
    """One Gaussian, no box: the reduction does not apply (fewer rows than 3) and the QP is
    the Euclidean projection of ``u_des`` on ``{aᵀu ≤ b}``:
    ``u = u_des − max(0, aᵀu_des − b) a / ‖a‖²``."""
    gm = _spheres([[0.6, 0.1, -0.05]], [0.1])
    filt = SaferSplatFilter(gm, radius=0.05, alpha=ALPHA, beta=BETA, box=False)
    x = np.r_[0.0, 0.0, 0.0, 1.0, 0.2, 0.0]
    (a,), (b,), _ = _published_rows(x, gm, 0.05, ALPHA, BETA)
    u_des = np.array([2.0, 0.0, 0.5])
    assert a @ u_des > b + 0.1  # the row is active
    res = filt.solve(x, u_des)
    want = u_des - (a @ u_des - b) / (a @ a) * a
    assert res.success and res.reduced is False
    assert res.rows_total == res.rows_qp == 1 and res.rows_collision == 0
    np.testing.assert_allclose(res.u, want, atol=1e-7)


def test_no_rows_returns_u_des_as_solved():
    """An empty map without the box has no constraint: ``u = u_des``, ``success`` and the
    status ``"Solved"`` (success ⇔ Clarabel's status ``Solved``, SaferSplatResult)."""
    filt = SaferSplatFilter(GaussianMap.empty(), radius=0.1, box=False)
    u_des = np.array([5.0, -4.0, 3.0])
    res = filt.solve(np.zeros(6), u_des)
    assert res.success is True and res.status == "Solved"
    assert res.rows_total == res.rows_qp == 0 and res.reduced is False
    np.testing.assert_array_equal(res.u, u_des)


def test_box_is_the_acceleration_limit():
    """Without Gaussians the QP is the projection on the box: ``clip(u_des, ±a_max)``, with
    the default ``a_max`` = 1 m/s² (the signature's) and a per-axis ``a_max``."""
    u_des = np.array([5.0, -4.0, 0.3])
    for kw, a in [({}, np.ones(3)), (dict(a_max=[2.0, 0.5, 0.2]), np.array([2.0, 0.5, 0.2]))]:
        res = SaferSplatFilter(GaussianMap.empty(), radius=0.1, **kw).solve(np.zeros(6), u_des)
        assert res.success and res.rows_total == res.rows_qp == 6
        np.testing.assert_allclose(res.u, np.clip(u_des, -a, a), atol=1e-7)


def test_qp_is_quiet(capfd):
    """Clarabel runs quiet (``_qp``: "default settings, quiet"): nothing is printed."""
    filt = SaferSplatFilter(_scene(7), radius=0.05)
    capfd.readouterr()
    res = filt.solve(np.r_[0.0, 0.0, 0.0, 0.2, 0.0, 0.0], np.array([1.0, 0.0, 0.0]))
    out, err = capfd.readouterr()
    assert res.success and out == "" and err == ""


# ----------------------------------------------------------------------------- bookkeeping
def test_result_counts_and_clearances():
    """rows_total (N, + 6 with the box), rows_collision (the Gaussians with h ≤ 0, counted
    here in closed form: two overlaps and one exact touch, h = 0), h_min, dist_min
    (``φ‖x − y‖ − r``) and ``reduced`` (False without the reduction); the rows in collision
    are in the QP's rows as they are."""
    gm = _scene(8, n=30)
    # the robot sphere (radius 0.5 at (1, 0, 0), far from the scene's spheres in y/z):
    # inside the first extra sphere, overlapping the second, exactly touching the third
    far = np.array([0.0, 3.0, 0.0])
    extra = np.array([[1.1, 0.0, 0.0], [1.5, 0.3, 0.0], [0.0, 0.0, 0.0]]) + far
    gm = _spheres(np.r_[gm.means, extra], np.r_[gm.scales[:, 0], 0.3, 0.2, 0.5])
    x = np.r_[1.0, 0.0, 0.0, 0.0, 0.0, 0.0] + np.r_[far, 0.0, 0.0, 0.0]
    x[3:] = [0.0, -0.3, 0.0]
    radius = 0.5
    A_ref, b_ref, h_ref = _published_rows(x, gm, radius, ALPHA, BETA)
    assert h_ref[-1] == 0.0 and np.count_nonzero(h_ref <= 0.0) == 3
    clear = np.linalg.norm(x[:3] - gm.means, axis=1) - gm.scales[:, 0] - radius
    for minimal in (True, False):
        for box in (True, False):
            kw = dict(alpha=ALPHA, beta=BETA, minimal=minimal, box=box)
            filt = SaferSplatFilter(gm, radius=radius, **kw)
            res = filt.solve(x, np.zeros(3))
            assert res.rows_total == len(gm) + (6 if box else 0)
            assert res.rows_collision == 3
            assert res.reduced is minimal
            assert res.h_min == pytest.approx(h_ref.min(), rel=1e-10)
            assert res.dist_min == pytest.approx(clear.min(), rel=1e-10)
            A_qp, b_qp = filt.last_rows
            for i in (-3, -2):  # the overlapping Gaussians' rows reach the QP
                hit = np.all(np.isclose(A_qp, A_ref[i], atol=1e-9), axis=1)
                assert np.any(hit & np.isclose(b_qp, b_ref[i], rtol=1e-9))


def test_reduction_fallback_keeps_every_row():
    """Two collision-free Gaussians (fewer rows than 3: the reduction is not defined): all
    rows reach the QP and ``reduced`` is False; the solution is daqp's on those rows."""
    gm = _spheres([[0.6, 0.1, 0.0], [0.6, -0.15, 0.05]], [0.1, 0.08])
    filt = SaferSplatFilter(gm, radius=0.05, alpha=ALPHA, beta=BETA, box=False)
    x = np.r_[0.0, 0.0, 0.0, 1.0, 0.0, 0.0]
    u_des = np.array([2.0, 0.0, 0.0])
    res = filt.solve(x, u_des)
    A, b, _ = _published_rows(x, gm, 0.05, ALPHA, BETA)
    assert res.success and res.reduced is False and res.rows_qp == 2
    np.testing.assert_allclose(filt.last_rows[1], b, rtol=1e-9)
    np.testing.assert_allclose(res.u, _daqp(A, b, u_des), atol=1e-6)
    # contrast: three rows with independent normals are enough (minimal_rows: "fewer than
    # d rows" fail); their dual points and 0 span a simplex, so all three are facets
    gm3 = _spheres([[0.6, 0.1, 0.0], [0.6, -0.15, 0.05], [0.5, 0.1, -0.2]], [0.1, 0.08, 0.1])
    res3 = SaferSplatFilter(gm3, radius=0.05, alpha=ALPHA, beta=BETA, box=False).solve(x, u_des)
    assert res3.success and res3.reduced is True and res3.rows_qp == 3


def test_robust_path_count():
    """``last_redone``: 0 before any step; after one, at least the Gaussians that contain
    the robot's centre (the fast pass certifies only points outside)."""
    gm = _spheres([[0.0, 0.0, 0.0], [0.05, 0.0, 0.0], [2.0, 0.0, 0.0]], [0.2, 0.3, 0.1])
    filt = SaferSplatFilter(gm, radius=0.05)
    assert filt.last_redone == 0
    filt.solve(np.zeros(6), np.zeros(3))
    assert 2 <= filt.last_redone <= 3


def test_timings_are_milliseconds_of_the_call():
    """The phases (distance, rows + reduction, QP) add up to step_ms, and step_ms is at most
    the wall time of the call measured here (perf_counter, ms)."""
    filt = SaferSplatFilter(_scene(9, n=200), radius=0.05)
    x = np.r_[0.0, 0.0, 0.0, 0.6, 0.0, 0.0]
    for _ in range(2):
        t0 = time.perf_counter()
        res = filt.solve(x, np.array([1.0, 0.0, 0.0]))
        wall = 1e3 * (time.perf_counter() - t0)
        parts = (res.t_distance_ms, res.t_prune_ms, res.t_qp_ms)
        assert all(0.0 < p for p in parts)
        assert sum(parts) == pytest.approx(res.step_ms, rel=1e-9, abs=1e-9)
        assert res.step_ms <= wall


# ------------------------------------------------------------------------- minimal_rows
def _lp_max(a, A, b):
    """``max aᵀu s.t. A u ≤ b`` (HiGHS); +inf when unbounded."""
    lp = linprog(-a, A_ub=A, b_ub=b, bounds=[(None, None)] * len(a), method="highs")
    assert lp.status in (0, 3)
    return np.inf if lp.status == 3 else -lp.fun


def test_minimal_rows_against_linear_programs():
    """Every dropped row is implied by the kept rows, every kept row is needed (without it
    the LP exceeds its bound); the kept rows keep their input order.  The first row is a
    facet (a dropped first row would be caught)."""
    rng = np.random.default_rng(10)
    for m in (12, 60):
        A = rng.normal(size=(m, 3))
        A /= np.linalg.norm(A, axis=1, keepdims=True)
        u0 = rng.normal(size=3)
        b = A @ u0 + rng.uniform(0.1, 2.0, m)
        b[0] = A[0] @ u0 + 0.01  # the plane nearest to u0: a facet
        Am, bm = minimal_rows(A, b, u0)
        kept = [int(np.flatnonzero(np.all(A == r, axis=1))[0]) for r in Am]
        assert kept == sorted(kept) and kept[0] == 0 and len(kept) < m
        np.testing.assert_array_equal(bm, b[kept])
        for i in range(m):
            if i in kept:
                others = [j for j in range(m) if j != i]
                assert _lp_max(A[i], A[others], b[others]) > b[i] + 1e-9
            else:
                assert _lp_max(A[i], Am, bm) <= b[i] + 1e-9


def test_minimal_rows_needs_a_strictly_interior_point():
    """A point that violates (or lies on) a row is no interior point: the rows come back
    unchanged, although one of them (x ≤ 2 against x ≤ 1) is redundant."""
    cube_A, cube_b = _box(1.0)
    A = np.vstack([cube_A, [[1.0, 0.0, 0.0], [0.0, 1.0, 1.0]]])
    for last_b in (-0.5, 0.0):  # violated at u0 = 0, and tight at u0 = 0
        b = np.r_[cube_b, 2.0, last_b]
        Am, bm = minimal_rows(A, b, np.zeros(3))
        np.testing.assert_array_equal(Am, A)
        np.testing.assert_array_equal(bm, b)
    # control: with the last row interior, the redundant x ≤ 2 is dropped
    Am, bm = minimal_rows(A, np.r_[cube_b, 2.0, 0.5], np.zeros(3))
    assert len(Am) == 7 and 2.0 not in bm


# -------------------------------------------------------------------------------- errors
def test_errors_name_the_argument():
    """Bad input raises the package's typed errors naming the offending argument
    (_validate.as_array / check_scalar)."""
    gm = _scene(11, n=5)
    for kw, err, name in [
        (dict(radius=0.0), ParameterError, "radius"),
        (dict(radius=-0.1), ParameterError, "radius"),
        (dict(radius=0.1, alpha=0.0), ParameterError, "alpha"),
        (dict(radius=0.1, alpha=-1.0), ParameterError, "alpha"),
        (dict(radius=0.1, beta=0.0), ParameterError, "beta"),
        (dict(radius=0.1, beta=-1.0), ParameterError, "beta"),
        (dict(radius=0.1, a_max=0.0), ParameterError, "a_max"),
        (dict(radius=0.1, a_max=[1.0, 0.0, 1.0]), ParameterError, "a_max"),
        (dict(radius=0.1, a_max=[1.0, 2.0]), ShapeError, "a_max"),
        (dict(radius=0.1, a_max=None), ShapeError, "a_max"),  # no limit: NaN, refused
    ]:
        with pytest.raises(err, match=f"^{name}: "):
            SaferSplatFilter(gm, **kw)
    filt = SaferSplatFilter(gm, radius=0.1)
    with pytest.raises(ShapeError, match="^x: "):
        filt.rows(np.zeros(5))
    with pytest.raises(ShapeError, match="^x: "):
        filt.solve(np.zeros(5), np.zeros(3))
    with pytest.raises(ShapeError, match="^u_des: "):
        filt.solve(np.zeros(6), np.zeros(2))
    with pytest.raises(ShapeError, match="^A: "):
        minimal_rows(np.ones(3), np.ones(3), np.zeros(3))
    with pytest.raises(ShapeError, match="^b: "):
        minimal_rows(np.ones((3, 3)), np.ones(2), np.zeros(3))
    with pytest.raises(ShapeError, match="^interior: "):
        minimal_rows(np.ones((3, 3)), np.ones(3), np.zeros(2))


# ---------------------------------------------------------------------- forward invariance
def test_short_episode_stays_collision_free():
    """A double integrator (exact zero-order-hold step, integrated here) started at rest
    (inside the safe set: ``h > 0``, ``ḣ = 0``) and pulled through a cluster of spheres,
    gains (2, 3): the closed-form clearance ``‖p − μ‖ − s − r`` stays ≥ 0 (up to the
    sampling) at every step, and the robot got close (the rows acted)."""
    rng = np.random.default_rng(12)
    centres = np.c_[rng.uniform(0.6, 1.2, 12), rng.uniform(-0.15, 0.15, (12, 2))]
    gm = _spheres(centres, np.full(12, 0.08))
    r, dt = 0.05, 0.02
    filt = SaferSplatFilter(gm, radius=r, a_max=2.0, alpha=ALPHA, beta=BETA)
    x = np.r_[0.4, 0.0, 0.0, 0.0, 0.0, 0.0]
    goal = np.array([2.0, 0.0, 0.0])
    closest = np.inf
    for _ in range(100):
        u_des = np.clip(4.0 * (goal - x[:3]) - 3.0 * x[3:], -2.0, 2.0)
        res = filt.solve(x, u_des)
        assert res.success, res.status
        u = res.u
        x = np.r_[x[:3] + dt * x[3:] + 0.5 * dt**2 * u, x[3:] + dt * u]
        clear = np.min(np.linalg.norm(x[:3] - centres, axis=1) - 0.08 - r)
        assert clear >= -1e-4
        closest = min(closest, clear)
    assert closest < 0.05
