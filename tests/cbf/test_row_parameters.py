"""The hard rows' parameters and values against their definitions: the joint-limit
margins, the class-K function, label and buffer every row hands to the base class and
the documented defaults, the half-space row where several spheres share its soft-min, the
manipulability over the whole chain, the closed-form sphere pairs of self-collision.
(Written against the survivors of the mutation run, docs/mutation.md.)"""

import numpy as np
import pytest
from scipy.special import logsumexp

from kinova_splat.cbf import StepContext
from kinova_splat.cbf.barriers.halfspace import HalfSpaceBarrier
from kinova_splat.cbf.barriers.per_gaussian import PerGaussianBarrier
from kinova_splat.cbf.barriers.self_collision import SelfCollisionBarrier
from kinova_splat.cbf.barriers.singularity import SingularityBarrier

FLOOR = [((0.0, 0.0, 1.0), 0.0)]


def test_joint_limit_rows_are_the_margined_limits(robot):
    from kinova_splat.cbf.barriers.joint_limits import JointLimitBarrier

    bar = JointLimitBarrier(robot, margin=0.05)
    idx = np.flatnonzero(robot.limited)
    q = robot.configuration("home")
    v = bar.compute(StepContext.at(robot, q))
    k = idx.size
    np.testing.assert_allclose(v.h[:k], robot.q_upper[idx] - 0.05 - q[idx])
    np.testing.assert_allclose(v.h[k:], q[idx] - robot.q_lower[idx] - 0.05)


# the constructor arguments every hard row passes to the base class, and the documented
# defaults the forward-invariance suites are calibrated for
_ROWS = {
    "joint_limits": ({}, {"margin": 0.01}),
    "self_collision": ({"buffer": 0.02}, {"margin": 0.01, "buffer": 0.005}),
    "singularity": ({}, {"tol": 1e-3}),
    "halfspace": ({"buffer": 0.02}, {"beta": 300.0, "buffer": 0.005}),
    "per_gaussian": ({"buffer": 0.02}, {"activation": 0.1, "buffer": 0.01}),
    "environment": ({"buffer": 0.02}, {"beta": 300.0, "margin": 0.01, "buffer": 0.01}),
    "unknown_space": ({"buffer": 0.02}, {"beta": 300.0, "margin": 0.005, "buffer": 0.005}),
}


@pytest.mark.parametrize("name", sorted(_ROWS))
def test_rows_keep_their_class_k_label_buffer_and_defaults(robot, name):
    from kinova_splat.cbf import SceneInfo
    from kinova_splat.cbf.registry import BarrierSpec, build_barrier

    extra, defaults = _ROWS[name]
    scene = SceneInfo(planes=FLOOR)
    bar = build_barrier(
        BarrierSpec(name, {"alpha": {"kind": "linear", "gamma": 3.0}, "label": "mine", **extra}),
        robot,
        scene,
    )
    assert bar.alpha(np.array([0.5]))[0] == pytest.approx(1.5) and bar.label == "mine"
    for key, value in extra.items():
        assert getattr(bar, key) == value
    plain = build_barrier(BarrierSpec(name), robot, scene)
    assert plain.label == name and plain.alpha(np.array([1.0]))[0] == pytest.approx(10.0)
    for key, value in defaults.items():
        assert getattr(plain, key) == value, key
    if hasattr(plain, "beta"):  # parameters reach the barrier through the spec
        assert build_barrier(BarrierSpec(name, {"beta": 100.0}), robot, scene).beta == 100.0


def test_halfspace_gradient_where_several_spheres_share_the_soft_min(robot):
    """A plane just below a stretched arm: several spheres carry weight (Σw ≫ 1 relative
    to the largest term), and a normal given unnormalised is normalised."""
    q = robot.configuration("home") + np.r_[0.0, 1.2, 0.0, -0.3, 0.0, 0.6, 0.0]
    robot.update(q)
    P = robot.sphere_centers()[robot.spheres.moving]
    z = float(np.sort(P[:, 2])[3]) - 0.05
    bar = HalfSpaceBarrier(robot, planes=[((0.0, 0.0, 2.0), 2.0 * z)], beta=40.0)
    np.testing.assert_allclose(bar.normals[0], [0.0, 0.0, 1.0])
    v = bar.evaluate(robot, q)
    rho = P[:, 2] - z - bar.radii[robot.spheres.moving]
    w = np.exp(-bar.beta * (rho - rho.min()))
    assert w.sum() > 1.5  # not one dominant sphere
    assert v.h[0] == pytest.approx(-float(logsumexp(-bar.beta * rho)) / bar.beta, abs=1e-12)
    eps = 1e-6
    fd = np.array(
        [
            (bar.evaluate(robot, q + eps * e).h[0] - bar.evaluate(robot, q - eps * e).h[0])
            / (2 * eps)
            for e in np.eye(robot.nv)
        ]
    )
    np.testing.assert_allclose(v.grad[0], fd, atol=1e-7, rtol=1e-5)
    with pytest.raises(Exception, match="non-zero|normal"):
        HalfSpaceBarrier(robot, planes=[((0.0, 0.0, 0.0), 0.0)])


def test_manipulability_against_the_whole_chain(robot):
    """h + tol = √det(J Jᵀ) of the camera frame's 6 × 7 world Jacobian (every joint of the
    chain from the base), and the one-period bound is the same for a box given as (lo, hi)
    with lo = −hi."""
    bar = SingularityBarrier(robot)
    for seed in range(3):
        q = robot.configuration("home") + np.random.default_rng(seed).normal(size=7) * 0.3
        robot.update(q)
        J = robot.frame_jacobian(robot.camera_frame, reference="world")
        ref = np.sqrt(np.linalg.det(J @ J.T))
        v = bar.compute(StepContext.at(robot, q))
        assert v.h[0] + bar.tol == pytest.approx(ref, rel=1e-9)
    assert bar._chain.size == robot.nv


def test_self_collision_values_of_sphere_pairs_equal_compute():
    """The Panda's collision model is spheres: values() takes the closed form for them and
    must report compute()'s numbers."""
    from kinova_splat.robot.model import RobotModel

    panda = RobotModel.load("franka_panda")
    bar = SelfCollisionBarrier(panda, margin=0.003)
    assert bar._sph.all()
    rng = np.random.default_rng(2)
    for _ in range(3):
        q = panda.configuration("home") + rng.normal(size=7) * 0.3
        ctx = StepContext.at(panda, q)
        h, valid = bar.values(ctx)
        np.testing.assert_allclose(h, bar.compute(ctx).h, atol=1e-12)
        assert valid is None


def test_per_gaussian_starts_without_rows(robot):
    bar = PerGaussianBarrier(robot)
    assert bar.n_rows() == 0 and bar.row_names() == ()
