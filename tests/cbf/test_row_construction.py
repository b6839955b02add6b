"""The safety rows' constructors, pruning bounds and diagnostics against their contracts.

Written against the survivors of the mutation run (docs/mutation.md): parameter checks
that name the parameter and keep their boundary, the pruning cut that must cover every
pair it may drop (composite: spheres × Gaussians), the per-sphere rows' conservative
bound against brute force, the empty-map diagnostics, self-collision witness points and
the messages that name the pair coal failed on, and the unknown-space bound's refusal
when a sphere could move its own radius inside the grid box."""

import copy

import coal
import numpy as np
import pinocchio as pin
import pytest
from scipy.special import logsumexp

from kinova_splat.cbf import MapView, StepContext
from kinova_splat.cbf.barriers import self_collision as sc_mod
from kinova_splat.cbf.barriers.environment import (
    EnvironmentBarrier,
    EnvironmentInfo,
    prune_bound,
    prune_delta,
)
from kinova_splat.cbf.barriers.halfspace import HalfSpaceBarrier
from kinova_splat.cbf.barriers.self_collision import SelfCollisionBarrier
from kinova_splat.cbf.barriers.unknown_space import UnknownSpaceBarrier
from kinova_splat.errors import KinovaSplatError, ParameterError, ShapeError
from kinova_splat.splat.mapping.occupancy import OccupancyGrid
from tests.cbf.helpers import random_map
from tests.cbf.test_branches import FLOOR, _q

# (constructor, parameter, a rejected value, an accepted value at or next to the boundary)
CHECKS = [
    (HalfSpaceBarrier, "beta", 0.0, 0.5),
    (HalfSpaceBarrier, "margin", -1e-6, 0.0),
    (EnvironmentBarrier, "beta", 0.0, 0.5),
    (EnvironmentBarrier, "margin", -1e-6, 0.0),
    (EnvironmentBarrier, "prune_tol", 0.0, 1e-9),
    (EnvironmentBarrier, "cell", 0.0, 0.5),
    (EnvironmentBarrier, "activation", -1e-6, 0.0),
]


@pytest.mark.parametrize("cls,name,bad,good", CHECKS, ids=lambda x: getattr(x, "__name__", x))
def test_parameter_checks_name_the_parameter_and_keep_their_boundary(robot, cls, name, bad, good):
    with pytest.raises(ParameterError, match=rf"^{name}:"):
        cls(robot, **{name: bad})
    bar = cls(robot, **{name: good})
    if hasattr(bar, name):
        assert getattr(bar, name) == good


def test_environment_defaults_are_the_documented_ones(robot):
    """activation 0.3 m and the index cell 0.04 m (docs/barriers.md), and the grid index
    the row shares is built with the row's own cell size."""
    bar = EnvironmentBarrier(robot)
    assert bar.activation == 0.3 and bar.cell == 0.04
    gmap = random_map(np.random.default_rng(0), 50)
    coarse = EnvironmentBarrier(robot, cell=0.1)
    assert coarse.index_of(MapView(gmap)).cell == pytest.approx(0.1)


def test_halfspace_shape_errors_name_the_plane(robot):
    with pytest.raises(ShapeError, match=r"^planes\[1\] normal:"):
        HalfSpaceBarrier(robot, planes=[((0.0, 0.0, 1.0), 0.0), ((0.0, 1.0), 0.0)])


@pytest.mark.parametrize("n_terms", [1, 2, 7, 1000, 10**6])
def test_prune_cut_is_the_smallest_that_keeps_the_bound(n_terms):
    beta, tol = 300.0, 1e-4
    d = prune_delta(beta, n_terms, tol)
    assert prune_bound(beta, n_terms, d) == pytest.approx(tol, rel=1e-9)
    assert prune_bound(beta, n_terms, d - 1e-6) > tol
    assert prune_delta(beta, 0, tol) == 0.0


def test_composite_cut_covers_every_sphere_gaussian_pair(robot, shelf_map):
    """The composite row sums over S·N pairs: its cut must bound the error of dropping any
    of them (a cut for N pairs would understate the error S-fold); a per-sphere row sums
    over N pairs."""
    world = MapView(shelf_map)
    q = robot.configuration("home")
    n = len(shelf_map)
    comp = EnvironmentBarrier(robot)
    comp.evaluate(robot, q, world)
    worst = prune_bound(comp.beta, comp.n_spheres * n, comp.delta)
    assert worst <= comp.prune_error * (1 + 1e-9)
    assert comp.prune_error == pytest.approx(comp.prune_tol, rel=1e-9)
    per = EnvironmentBarrier(robot, mode="per_sphere")
    per.evaluate(robot, q, world)
    assert prune_bound(per.beta, n, per.delta) <= per.prune_error * (1 + 1e-9)
    assert per.delta < comp.delta


def _per_sphere_reference(bar, robot, gmap):
    P = robot.sphere_centers()
    d = np.linalg.norm(P[:, None, :] - gmap.means[None], axis=2)
    rho = d - bar.c_eps * gmap.max_sigma()[None, :] - bar.radii[:, None]
    return -logsumexp(-bar.beta * rho, axis=1) / bar.beta, rho.min(axis=1)


def test_per_sphere_rows_are_conservative_against_brute_force(robot, shelf_map):
    """Each live per-sphere row is the pruned soft-min less its bound: within the bound
    below the unpruned soft-min, never above it.  The diagnostics' minimum clearance is
    the exact one.  Evaluated twice in a row (the second call visits the spheres in the
    order the first left)."""
    world = MapView(shelf_map)
    bar = EnvironmentBarrier(robot, mode="per_sphere", activation=0.5)
    for k in range(3):
        q = _q(robot, k)
        v = bar.evaluate(robot, q, world)
        ref, rmin = _per_sphere_reference(bar, robot, shelf_map)
        live = v.valid
        assert live.sum() >= 3
        assert np.all(v.h[live] <= ref[live] + 1e-12)
        assert np.all(v.h[live] >= ref[live] - bar.prune_error - 1e-12)
        assert np.all(np.isinf(v.h[~live])) and not np.any(v.grad[~live])
        assert v.info.min_rho == pytest.approx(rmin[live].min(), abs=1e-12)
        assert v.info.branches() >= {"per_sphere"}


def test_empty_map_rows_and_diagnostics(robot):
    empty = MapView()
    q = robot.configuration("home")
    for mode in ("composite", "per_sphere"):
        bar = EnvironmentBarrier(robot, mode=mode)
        v = bar.evaluate(robot, q, empty)
        assert v.h.shape == (bar.n_rows(),) and np.all(np.isinf(v.h))
        assert v.grad.shape == (bar.n_rows(), robot.nu) and not np.any(v.grad)
        assert v.valid.dtype == bool and not v.valid.any()
        info = v.info
        assert isinstance(info, EnvironmentInfo)
        assert np.isinf(info.min_rho) and info.n_terms == 0
        assert info.per_sphere_min.shape == (bar.n_spheres,)
        assert np.all(np.isinf(info.per_sphere_min))
        assert info.prune_error_bound == 0.0 and info.delta == bar.delta
        assert info.branches() == {"empty"}
        h, _ = bar.values(StepContext.at(robot, q, None, empty))
        assert h.shape == (bar.n_rows(),) and np.all(np.isinf(h))


def test_composite_diagnostics_against_brute_force(robot, shelf_map):
    world = MapView(shelf_map)
    bar = EnvironmentBarrier(robot)
    v = bar.evaluate(robot, _q(robot, 1), world)
    _, rmin = _per_sphere_reference(bar, robot, shelf_map)
    info = v.info
    assert info.min_rho == pytest.approx(rmin.min(), abs=1e-12)
    assert info.prune_error_bound == bar.prune_error and info.delta == bar.delta
    assert 0 < info.n_terms < info.n_pairs == bar.n_spheres * len(shelf_map)
    assert v.valid.dtype == bool and v.valid.all()
    assert bar.row_names() == ("environment",)
    per = EnvironmentBarrier(robot, mode="per_sphere")
    h, _ = per.values(StepContext.at(robot, _q(robot, 1), None, world))
    np.testing.assert_array_equal(h, per.evaluate(robot, _q(robot, 1), world).h)


# ---------------------------------------------------------------- self-collision


def _panda():
    from kinova_splat.robot.model import RobotModel

    return RobotModel.load("franka_panda")


def test_sphere_pair_witness_points_lie_on_the_spheres():
    """Closed-form sphere pairs: p₁ on sphere a, p₂ on sphere b, p₂ − p₁ = d·n (the points
    step_bound moves), for every pair at three configurations."""
    panda = _panda()
    bar = SelfCollisionBarrier(panda, margin=0.0)
    assert bar._sph.all() and bar.witness.shape == (bar.n_rows(), 2, 3)
    rng = np.random.default_rng(4)
    gm, od = panda.geom_model, panda.geom_data.oMg
    for _ in range(3):
        q = panda.configuration("home") + rng.normal(size=7) * 0.3
        h = bar.evaluate(panda, q).h
        for k, (i, j) in enumerate(bar.geom_pairs):
            c1, c2 = od[i].translation, od[j].translation
            r1 = gm.geometryObjects[i].geometry.radius
            r2 = gm.geometryObjects[j].geometry.radius
            p1, p2 = bar.witness[k]
            assert np.linalg.norm(p1 - c1) == pytest.approx(r1, abs=1e-9)
            assert np.linalg.norm(p2 - c2) == pytest.approx(r2, abs=1e-9)
            assert np.linalg.norm(p2 - p1) == pytest.approx(abs(h[k]), abs=1e-9)


def test_mixed_sphere_capsule_pairs_go_to_coal():
    """Only sphere–sphere pairs take the closed form: with one sphere replaced by a
    capsule, every pair's distance still equals coal's."""
    panda = copy.deepcopy(_panda())
    gm = panda.geom_model
    bar0 = SelfCollisionBarrier(panda)
    i = bar0.geom_pairs[0][0]
    r = gm.geometryObjects[i].geometry.radius
    gm.geometryObjects[i].geometry = coal.Capsule(r, 0.2)
    panda.geom_data = pin.GeometryData(gm)
    bar = SelfCollisionBarrier(panda, margin=0.0)
    assert not bar._sph.all() and bar._sph.any()
    q = panda.configuration("home")
    h = bar.evaluate(panda, q).h
    od = panda.geom_data.oMg
    req, res = coal.DistanceRequest(), coal.DistanceResult()
    for k, (a, b) in enumerate(bar.geom_pairs):
        res.clear()
        d = coal.distance(
            gm.geometryObjects[a].geometry, od[a], gm.geometryObjects[b].geometry, od[b], req, res
        )
        assert h[k] == pytest.approx(d, abs=1e-8)


def test_explicit_pairs_and_their_validation(robot):
    pairs = [list(p) for p in robot.self_collision_pairs[:2]]
    bar = SelfCollisionBarrier(robot, pairs=pairs)
    full = SelfCollisionBarrier(robot)
    assert 0 < bar.n_rows() < full.n_rows()
    assert set(bar.row_names()) <= set(full.row_names())
    for bad in ([("base_link", "no_such_link")], [("no_such_link", "base_link")]):
        with pytest.raises(KinovaSplatError, match="no_such_link"):
            SelfCollisionBarrier(robot, pairs=bad)


def test_coincident_sphere_centres_raise_naming_the_pair():
    """Two spheres whose centres coincide have no normal: compute() raises naming the
    pair (the pair the closed form failed on, not the first)."""
    panda = _panda()
    bar = SelfCollisionBarrier(panda)
    q = panda.configuration("home")
    bar.evaluate(panda, q)
    k = bar.n_rows() - 1
    i, j = bar.geom_pairs[k]
    orig = sc_mod.np.linalg.norm

    def norm(x, *a, **kw):  # the sphere pair k's centre offset vanishes
        out = orig(x, *a, **kw)
        if kw.get("axis") == 1 and np.ndim(out) == 1 and out.size == bar._sph_idx.size:
            out = out.copy()
            out[-1] = 0.0
        return out

    sc_mod.np.linalg.norm = norm
    try:
        with pytest.raises(KinovaSplatError, match=r"no distance/normal for " + _re(bar, k)):
            bar.compute(StepContext.at(panda, q))
    finally:
        sc_mod.np.linalg.norm = orig


def _re(bar, k):
    import re

    return re.escape(bar.row_names()[k]) + "$"


def test_values_raise_naming_the_pair_coal_gave_no_distance(robot, monkeypatch):
    bar = SelfCollisionBarrier(robot)
    q = robot.configuration("home")
    k = 2
    calls = {"n": 0}
    real = coal.distance

    def distance(*a):
        n = calls["n"]
        calls["n"] += 1
        return float("nan") if n == k else real(*a)

    monkeypatch.setattr(sc_mod.coal, "distance", distance)
    with pytest.raises(KinovaSplatError, match=r"no distance for " + _re(bar, k)):
        bar.values(StepContext.at(robot, q))


# ---------------------------------------------------------------- unknown space


def test_unknown_space_bound_refuses_a_step_of_a_sphere_radius_inside_the_box(robot):
    """In a free box far larger than one period's motion, the bound is given for small
    commands and refused as soon as one moving sphere could travel its own radius."""
    q = _q(robot, 0)
    robot.update(q)
    P = robot.sphere_centers()
    grid = OccupancyGrid(lower=P.min(axis=0) - 2.0, upper=P.max(axis=0) + 2.0, voxel=0.1)
    grid.log_odds[:] = -grid.clamp
    grid.touched[:] = True
    world = MapView(occupancy=grid)
    bar = UnknownSpaceBarrier(robot, planes=FLOOR)
    ctx = StepContext.at(robot, q, None, world)
    v = bar.compute(ctx)
    assert v.info.softmin is not None
    _, hi = robot.control_bounds()
    moving = np.asarray(robot.spheres.moving, bool)
    radii = bar.radii
    seen = set()
    for s in np.geomspace(0.05, 20.0, 40):
        u = s * hi
        lam = robot.sphere_step_bound(ctx.dt, speeds=u)[moving]
        if lam.max() >= 1.5:  # could leave the box: another rule
            break
        over = bool(np.any(lam >= radii))
        lb = bar.next_value_bound(ctx, v, u)
        assert (lb is None) == over, (s, lam.max())
        seen.add(over)
    assert seen == {True, False}


def test_per_sphere_diagnostics_carry_the_cut_and_the_bound(robot, shelf_map):
    bar = EnvironmentBarrier(robot, mode="per_sphere")
    info = bar.evaluate(robot, _q(robot, 2), MapView(shelf_map)).info
    assert info.prune_error_bound == bar.prune_error > 0.0
    assert info.delta == bar.delta > 0.0


def test_second_order_row_over_an_empty_map_is_padding_while_moving():
    """The inner row over an empty map is padding (h = +inf, invalid); the second-order row
    built on it stays padding (its curvature from the difference, whose points are padding
    too), so no infinite value reaches the QP as a row."""
    from kinova_splat.cbf.barriers.second_order import SecondOrderBarrier
    from kinova_splat.nav.robots import DoubleIntegrator

    plant = DoubleIntegrator(radius=0.1)
    bar = SecondOrderBarrier(EnvironmentBarrier(plant.kinematic()))
    plant.update(np.r_[0.0, 0.0, 0.5, 0.3, -0.2, 0.1])
    v = bar.compute(StepContext(plant, np.zeros(3), MapView(), 0.05))
    assert v.valid is not None and not v.valid.any()
    assert np.all(np.isinf(v.h)) and not np.any(v.grad) and not np.any(v.drift)
    assert v.info.curvature[0] == 0.0 and v.info.hdot[0] == 0.0
    assert v.info.curvature_from == "difference"
