"""Barrier values, signs and gradients (finite differences) of every barrier."""

import numpy as np
import pytest

from kinova_splat.cbf import (
    EnvironmentBarrier,
    JointLimitBarrier,
    PerGaussianBarrier,
    SelfCollisionBarrier,
    SingularityBarrier,
)
from kinova_splat.splat.gaussian_map import GaussianMap
from tests.cbf.helpers import fd_grad


def _configs(robot, n=4, seed=0):
    rng = np.random.default_rng(seed)
    home = robot.configuration("home")
    return [home + rng.normal(size=robot.nq) * 0.4 for _ in range(n)]


def _check_grad(robot, bar, q, eps=1e-6, atol=1e-6, rtol=1e-4):
    v = bar.value(robot, q)
    G = fd_grad(lambda x: bar.value(robot, x).h, q, eps)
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
    assert bar.value(robot, q).h.min() > 0
    assert bar.value(robot, q_out).h.min() < 0
    rows = bar.rows(robot)
    assert np.all(np.isfinite(rows.A)) and np.all(np.isfinite(rows.b))


def test_self_collision_gradient_and_sign(robot):
    bar = SelfCollisionBarrier(robot, margin=0.0)
    for q in _configs(robot):
        # coal's GJK distance is accurate to ~1e-9 m: use a larger step
        _check_grad(robot, bar, q, eps=1e-4, atol=2e-5, rtol=1e-3)
    assert bar.value(robot, robot.configuration("home")).h.min() > 0
    # fold the wrist back onto the upper arm: bracelet meets half_arm_1/2
    q = robot.configuration("home").copy()
    q[3] = -2.55
    q[5] = -2.05
    h = bar.value(robot, q).h
    d = SelfCollisionBarrier(robot, margin=0.0).distances(robot)
    np.testing.assert_allclose(h, d)


def test_singularity_gradient_and_sign(robot):
    bar = SingularityBarrier(robot, tol=1e-3)
    for q in _configs(robot):
        _check_grad(robot, bar, q, atol=1e-8)
    # the straight "vertical" posture is singular (shoulder and wrist axes aligned)
    assert bar.value(robot, robot.configuration("vertical")).h[0] < 0
    assert bar.value(robot, robot.configuration("home")).h[0] > 0


@pytest.mark.parametrize("mode", ["composite", "per_sphere"])
def test_environment_gradient(robot, shelf_map, mode):
    bar = EnvironmentBarrier(robot, shelf_map, mode=mode)
    for q in _configs(robot, 3, seed=1):
        _check_grad(robot, bar, q, atol=1e-7, rtol=1e-4)


def test_per_gaussian_gradient(robot, shelf_map):
    bar = PerGaussianBarrier(robot, shelf_map, activation=0.2)
    q = robot.configuration("home")
    v = bar.value(robot, q)
    assert v.h.size > 0

    def f(x):  # same pairs: evaluate the pairs chosen at q
        bar.value(robot, x)
        return bar.value(robot, x).h

    G = fd_grad(lambda x: f(x)[: v.h.size] if f(x).size >= v.h.size else np.zeros(v.h.size), q)
    np.testing.assert_allclose(v.grad, G, atol=1e-6)


def test_environment_sign_inside_outside(robot):
    robot.update(robot.configuration("home"))
    p = EnvironmentBarrier(robot, GaussianMap.empty()).sphere_centers(robot)
    far = GaussianMap.from_arrays(
        p[-1:] + [0.0, 0.0, 1.0], np.full((1, 3), 0.01), np.full((1, 3), 0.5), np.full(1, 0.9)
    )
    inside = GaussianMap.from_arrays(
        p[-1:], np.full((1, 3), 0.01), np.full((1, 3), 0.5), np.full(1, 0.9)
    )
    assert EnvironmentBarrier(robot, far).compute(robot).h[0] > 0
    assert EnvironmentBarrier(robot, inside).compute(robot).h[0] < 0
    # empty map: no constraint (row marked invalid, h = +inf)
    bar = EnvironmentBarrier(robot, GaussianMap.empty())
    assert np.isinf(bar.compute(robot).h[0]) and not bar.valid_rows()[0]


def test_environment_matches_unpruned_reference(robot, shelf_map):
    bar = EnvironmentBarrier(robot, shelf_map)
    for q in _configs(robot, 3):
        robot.update(q)
        h = bar.compute(robot).h[0]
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
    h = bar.value(panda, q).h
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


def test_panda_barriers_gradients(shelf_map):
    from kinova_splat.robot.model import RobotModel

    panda = RobotModel.load("franka_panda")
    q = panda.configuration("home")
    for bar in (
        JointLimitBarrier(panda),
        SingularityBarrier(panda),
        EnvironmentBarrier(panda, shelf_map),
    ):
        _check_grad(panda, bar, q, atol=1e-7)
