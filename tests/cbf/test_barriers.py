"""Barrier values, signs and gradients (finite differences) of every barrier."""

import numpy as np
import pytest

from kinova_splat.cbf import (
    EnvironmentBarrier,
    JointLimitBarrier,
    MapView,
    PerGaussianBarrier,
    SelfCollisionBarrier,
    SingularityBarrier,
)
from kinova_splat.splat.gaussian_map import GaussianMap
from tests.cbf.helpers import ctx_at, fd_grad


def _configs(robot, n=4, seed=0):
    rng = np.random.default_rng(seed)
    home = robot.configuration("home")
    return [home + rng.normal(size=robot.nq) * 0.4 for _ in range(n)]


def _check_grad(robot, bar, q, eps=1e-6, atol=1e-6, rtol=1e-4, world=None):
    v = bar.evaluate(robot, q, world)
    G = fd_grad(lambda x: bar.evaluate(robot, x, world).h, q, eps)
    ok = np.isfinite(v.h)
    assert ok.any()
    np.testing.assert_allclose(v.grad[ok], G[ok], atol=atol, rtol=rtol)


def test_joint_limits_rows_and_gradient(robot):
    bar = JointLimitBarrier(robot, margin=0.0)
    assert bar.n_rows() == 2 * int(robot.limited.sum())
    for q in _configs(robot):
        _check_grad(robot, bar, q)
    q = robot.configuration("home")
    i = int(np.flatnonzero(robot.limited)[0])
    q_out = q.copy()
    q_out[i] = robot.q_upper[i] + 0.1
    assert bar.evaluate(robot, q).h.min() > 0
    assert bar.evaluate(robot, q_out).h.min() < 0
    rows, _ = bar.rows(ctx_at(robot, q))
    assert np.all(np.isfinite(rows.A)) and np.all(np.isfinite(rows.b))


def test_self_collision_gradient_and_sign(robot):
    bar = SelfCollisionBarrier(robot, margin=0.0)
    for q in _configs(robot):
        # coal's GJK distance is accurate to ~1e-9 m: use a larger step
        _check_grad(robot, bar, q, eps=1e-4, atol=2e-5, rtol=1e-3)
    assert bar.evaluate(robot, robot.configuration("home")).h.min() > 0
    # fold the wrist back onto the upper arm: bracelet meets half_arm_1/2
    q = robot.configuration("home").copy()
    q[3] = -2.55
    q[5] = -2.05
    h = bar.evaluate(robot, q).h
    d = SelfCollisionBarrier(robot, margin=0.0).distances(robot)
    np.testing.assert_allclose(h, d)


def test_singularity_gradient_and_sign(robot):
    bar = SingularityBarrier(robot, tol=1e-3)
    for q in _configs(robot):
        _check_grad(robot, bar, q, atol=1e-8)
    # the straight "vertical" posture is singular (shoulder and wrist axes aligned)
    assert bar.evaluate(robot, robot.configuration("vertical")).h[0] < 0
    assert bar.evaluate(robot, robot.configuration("home")).h[0] > 0


@pytest.mark.parametrize("mode", ["composite", "per_sphere"])
def test_environment_gradient(robot, shelf_map, mode):
    bar = EnvironmentBarrier(robot, mode=mode)
    world = MapView(shelf_map)
    for q in _configs(robot, 3, seed=1):
        _check_grad(robot, bar, q, atol=1e-7, rtol=1e-4, world=world)


def test_per_gaussian_gradient(robot, shelf_map):
    bar = PerGaussianBarrier(robot, activation=0.2)
    world = MapView(shelf_map)
    q = robot.configuration("home")
    v = bar.evaluate(robot, q, world)
    assert v.h.size > 0

    def f(x):  # same pairs: evaluate the pairs chosen at q
        return bar.evaluate(robot, x, world).h

    G = fd_grad(lambda x: f(x)[: v.h.size] if f(x).size >= v.h.size else np.zeros(v.h.size), q)
    np.testing.assert_allclose(v.grad, G, atol=1e-6)


def test_environment_sign_inside_outside(robot):
    home = robot.configuration("home")
    p = robot.sphere_centers(home)
    far = GaussianMap.from_arrays(
        p[-1:] + [0.0, 0.0, 1.0], np.full((1, 3), 0.01), np.full((1, 3), 0.5), np.full(1, 0.9)
    )
    inside = GaussianMap.from_arrays(
        p[-1:], np.full((1, 3), 0.01), np.full((1, 3), 0.5), np.full(1, 0.9)
    )
    bar = EnvironmentBarrier(robot)
    assert bar.compute(ctx_at(robot, home, far)).h[0] > 0
    # a fresh map view is a new map for the barrier even where Python reuses the freed
    # view's id (the barrier keys its index on the view's token and version)
    import gc

    gc.collect()
    assert bar.compute(ctx_at(robot, home, inside)).h[0] < 0
    assert MapView().token != MapView().token
    # empty map: no constraint (row marked invalid, h = +inf)
    v = bar.compute(ctx_at(robot, home, GaussianMap.empty()))
    assert np.isinf(v.h[0]) and not v.valid[0]


def test_environment_matches_unpruned_reference(robot, shelf_map):
    bar = EnvironmentBarrier(robot)
    world = MapView(shelf_map)
    for q in _configs(robot, 3):
        h = bar.evaluate(robot, q, world).h[0]
        ref = bar.reference(robot, shelf_map)
        # pruned value minus the bound is a lower bound within the bound of the exact value
        assert ref - bar.prune_error - 1e-12 <= h <= ref + 1e-12


def test_panda_sphere_self_collision_matches_coal():
    import coal

    from kinova_splat.robot.model import RobotModel

    panda = RobotModel.load("franka_panda")
    assert len(panda.spheres.radius) == 21
    bar = SelfCollisionBarrier(panda, margin=0.0)
    assert bar._sph.all()
    rng = np.random.default_rng(5)
    q = panda.configuration("home") + rng.normal(size=7) * 0.3
    h = bar.evaluate(panda, q).h
    od, gm = panda.geom_data.oMg, panda.geom_model
    req, res = coal.DistanceRequest(), coal.DistanceResult()
    for k, (i, j) in enumerate(bar.geom_pairs):
        res.clear()
        d = coal.distance(
            gm.geometryObjects[i].geometry, od[i], gm.geometryObjects[j].geometry, od[j], req, res
        )
        assert abs(d - h[k]) < 1e-9
        np.testing.assert_allclose(bar.witness[k, 0], res.getNearestPoint1(), atol=1e-9)
    _check_grad(panda, bar, q)


@pytest.mark.slow
def test_panda_barriers_gradients(shelf_map):
    from kinova_splat.robot.model import RobotModel

    panda = RobotModel.load("franka_panda")
    q = panda.configuration("home")
    for bar in (
        JointLimitBarrier(panda),
        SingularityBarrier(panda),
        EnvironmentBarrier(panda),
    ):
        _check_grad(panda, bar, q, atol=1e-7, world=MapView(shelf_map))
