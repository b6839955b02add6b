"""The other hard rows' promises, each against an independent computation: one-period
decrease bounds (against the bound's definition and against sampled box commands), the
per-Gaussian baseline's rows against brute force, the class-K functions, checked
constraints and the self-collision distances.  (Written against the survivors of the
mutation run, docs/mutation.md.)"""

import coal
import numpy as np
import pytest

from kinova_splat.cbf import Constraint, MapView, StepContext
from kinova_splat.cbf.barrier import LinearClassK, PowerClassK, TanhClassK, make_class_k
from kinova_splat.cbf.barriers.environment import EnvironmentBarrier
from kinova_splat.cbf.barriers.halfspace import HalfSpaceBarrier
from kinova_splat.cbf.barriers.per_gaussian import PerGaussianBarrier
from kinova_splat.cbf.barriers.self_collision import SelfCollisionBarrier
from kinova_splat.cbf.barriers.singularity import SingularityBarrier
from kinova_splat.cbf.barriers.unknown_space import UnknownSpaceBarrier
from kinova_splat.errors import ShapeError
from tests.cbf.helpers import random_map

FLOOR = [((0.0, 0.0, 1.0), 0.0)]


class _Without:
    """A robot view without the named attributes (delegates the rest)."""

    def __init__(self, robot, *names):
        self._r, self._hidden = robot, set(names)

    def __getattr__(self, name):
        if name in self._hidden:
            raise AttributeError(name)
        return getattr(self._r, name)


def _box_commands(robot, n, seed):
    rng = np.random.default_rng(seed)
    lo, hi = robot.control_bounds()
    corners = np.where(rng.uniform(size=(n, robot.nu)) < 0.5, lo, hi)
    return np.vstack([corners, rng.uniform(lo, hi, size=(n, robot.nu))])


@pytest.mark.parametrize(
    "make",
    [
        lambda r: HalfSpaceBarrier(r, planes=FLOOR),
        lambda r: PerGaussianBarrier(r),
        lambda r: EnvironmentBarrier(r),
        lambda r: UnknownSpaceBarrier(r),
    ],
    ids=["halfspace", "per_gaussian", "environment", "unknown_space"],
)
def test_lipschitz_step_bound_is_the_largest_sphere_displacement(robot, make):
    """The soft-min rows are 1-Lipschitz in the sphere centres: one period moves h by at
    most the largest displacement bound of a sphere (``robot.sphere_step_bound``); no
    bound without per-sphere displacements."""
    bar = make(robot)
    ctx = StepContext.at(robot, robot.configuration("home"), None, MapView(), dt=0.02)
    v = bar.compute(ctx)
    lam = robot.sphere_step_bound(0.02)
    assert 0 < lam.max() < 0.5
    assert bar.step_bound(ctx, v) == pytest.approx(float(lam.max()), rel=1e-12)
    ctx5 = StepContext.at(robot, robot.configuration("home"), None, MapView(), dt=0.05)
    assert bar.step_bound(ctx5, v) == pytest.approx(float(robot.sphere_step_bound(0.05).max()))
    bare = _Without(robot, "sphere_step_bound")
    assert bar.step_bound(StepContext(bare, np.zeros(7), MapView()), v) is None


def test_self_collision_step_bound_holds_over_box_commands(robot):
    """Per pair the distance drops by at most the two witness points' displacement
    bounds; the bound is their largest sum, and no sampled box command held for one period
    lowers a pair's distance by more."""
    q = robot.configuration("home") + np.r_[0.0, 0.6, 0.0, 1.9, 0.0, 1.2, 0.0]
    bar = SelfCollisionBarrier(robot)
    ctx = StepContext.at(robot, q, None, MapView(), dt=0.02)
    v = bar.compute(ctx)
    b1 = robot.point_step_bound(bar._body1, bar.witness[:, 0], 0.02)
    b2 = robot.point_step_bound(bar._body2, bar.witness[:, 1], 0.02)
    lam = bar.step_bound(ctx, v)
    assert lam == pytest.approx(float(np.max(b1 + b2)), rel=1e-12)
    assert np.max(b1 + b2) > np.max(np.abs(b1 - b2)) + 1e-9
    drops = []
    for u in _box_commands(robot, 40, 1):
        robot.update(q + 0.02 * u)
        drops.append(np.max(v.h - bar.values(StepContext(robot, u, MapView()))[0]))
    robot.update(q)
    assert max(drops) <= lam + 1e-12 and max(drops) > 0
    bare = _Without(robot, "point_step_bound")
    assert bar.step_bound(StepContext(bare, np.zeros(7), MapView()), v) is None
    empty = SelfCollisionBarrier(robot, pairs=[])
    assert empty.step_bound(ctx, empty.compute(ctx)) is None


def test_self_collision_distances_are_coals(robot):
    q = robot.configuration("home")
    bar = SelfCollisionBarrier(robot, margin=0.02)
    robot.update(q)
    d = bar.distances(robot)
    robot.update_geometry()
    od, gm = robot.geom_data.oMg, robot.geom_model
    for k, (i, j) in enumerate(bar.geom_pairs[:8]):
        req, res = coal.DistanceRequest(), coal.DistanceResult()
        req.gjk_tolerance = 1e-9
        ref = coal.distance(
            gm.geometryObjects[i].geometry, od[i], gm.geometryObjects[j].geometry, od[j], req, res
        )
        assert d[k] == pytest.approx(ref, abs=1e-7)
    v = bar.compute(StepContext.at(robot, q))
    np.testing.assert_allclose(v.h, d - 0.02, atol=1e-12)


def test_singularity_step_bound_is_twice_the_first_order_drop(robot):
    q = robot.configuration("home")
    bar = SingularityBarrier(robot)
    ctx = StepContext.at(robot, q, None, MapView(), dt=0.02)
    v = bar.compute(ctx)
    lo, hi = robot.control_bounds()
    lam = bar.step_bound(ctx, v)
    assert lam == pytest.approx(2.0 * 0.02 * float(np.abs(v.grad[0]) @ np.maximum(-lo, hi)))
    assert bar.n_rows() == 1 and v.h.shape == (1,)
    drops = []
    for u in _box_commands(robot, 40, 2):
        robot.update(q + 0.02 * u)
        drops.append(v.h[0] - bar.compute(StepContext(robot, u, MapView())).h[0])
    robot.update(q)
    assert 0 < max(drops) <= lam


def test_per_gaussian_rows_are_every_pair_within_activation(robot):
    rng = np.random.default_rng(6)
    gmap = random_map(rng, 1500, lo=(0.2, -0.5, 0.0), hi=(0.9, 0.5, 1.0))
    q = robot.configuration("home")
    bar = PerGaussianBarrier(robot, activation=0.08, margin=0.015, label="pg")
    assert bar.label == "pg" and bar.buffer == 0.01
    v = bar.compute(StepContext.at(robot, q, None, MapView(gmap)))
    P = robot.sphere_centers()
    diff = P[:, None, :] - gmap.means[None]
    d = np.linalg.norm(diff, axis=2)
    rho = d - bar.c_eps * gmap.max_sigma()[None] - (robot.spheres.radius + 0.015)[:, None]
    s, i = np.nonzero(rho <= 0.08)
    assert 0 < s.size < rho.size
    np.testing.assert_allclose(np.sort(v.h), np.sort(rho[s, i]), atol=1e-12)
    assert bar.n_rows() == s.size and bar.row_names()[-1] == f"gaussian[{s.size - 1}]"
    assert len(bar.row_names()) == s.size
    # the gradient of the closest pair's row is its sphere's Jacobian along the unit normal
    k = int(np.argmin(v.h))
    sk, ik = np.unravel_index(np.argmin(rho), rho.shape)
    n = diff[sk, ik] / d[sk, ik]
    ref = robot.point_rows(robot.spheres.body[[sk]], P[[sk]], n[None])[0]
    np.testing.assert_allclose(v.grad[k], ref, atol=1e-12)
    # an empty map: no row at all
    empty = random_map(rng, 0)
    v0 = bar.compute(StepContext.at(robot, q, None, MapView(empty)))
    assert v0.h.shape == (0,) and v0.grad.shape == (0, robot.nu) and bar.n_rows() == 0
    assert bar.row_names() == ()


def test_class_k_functions():
    h = np.array([-0.3, -0.01, 0.0, 0.02, 0.5])
    p = PowerClassK(gamma=4.0, power=0.5)
    np.testing.assert_allclose(p(h), 4.0 * np.sign(h) * np.sqrt(np.abs(h)))
    assert p(0.0) == 0.0 and np.all(np.diff(p(h)) > 0)
    t = TanhClassK(gamma=5.0, scale=0.1)
    np.testing.assert_allclose(t(h), 0.5 * np.tanh(h / 0.1))
    assert t(10.0) == pytest.approx(0.5) and t(1e-6) == pytest.approx(5e-6)
    np.testing.assert_allclose(LinearClassK(3.0)(h), 3.0 * h)
    assert make_class_k({"kind": "power", "gamma": 2.0, "power": 2.0})(np.array([-0.5]))[0] == -0.5


def test_checked_constraints_name_what_is_wrong():
    c = Constraint.checked([[1.0, 0.0], [0.0, 1.0]], [0.1, 0.2], nv=2)
    assert c.names == ("row[0]", "row[1]") and not c.soft
    assert np.all(np.isnan(c.h)) and c.valid.dtype == bool and c.valid.all()
    s = Constraint.checked([[1.0, 0.0]], [0.1], [np.inf], ["look"], soft=True, nv=2)
    assert s.soft and s.names == ("look",) and s.h[0] == np.inf and s.valid.tolist() == [True]
    with pytest.raises(ShapeError, match=r"\bA\b"):
        Constraint.checked([[1.0, 0.0, 0.0]], [0.1], nv=2)
    with pytest.raises(ShapeError, match=r"\bb\b"):
        Constraint.checked([[1.0, 0.0]], [0.1, 0.2], nv=2)
    with pytest.raises(ShapeError, match=r"\bh\b"):
        Constraint.checked([[1.0, 0.0]], [0.1], [0.1, 0.2], nv=2)
    with pytest.raises(ShapeError, match="1 names for 2 rows"):
        Constraint.checked([[1.0, 0.0], [0.0, 1.0]], [0.1, 0.2], names=["a"], nv=2)
