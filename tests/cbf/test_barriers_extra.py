"""The half-space barrier (known planes): sign, soft-min bound and gradient."""

import numpy as np

from kinova_splat.cbf.barriers.halfspace import HalfSpaceBarrier
from kinova_splat.cbf.registry import BarrierSpec, SceneInfo, build_barrier


def test_halfspace_value_bounds_and_fd_gradient(robot):
    rng = np.random.default_rng(0)
    b = HalfSpaceBarrier(robot, planes=[((0.3, 0.1, 1.0), 0.05)])
    n = b.normals[0]
    moving = robot.spheres.moving
    for _ in range(5):
        q = robot.random_configuration(rng)
        v = b.evaluate(robot, q)
        P = robot.sphere_centers(q)
        # the plane n·x = 0.05 of the unnormalised normal: offset 0.05/|n| for the unit one
        assert b.offsets[0] == 0.05 / np.linalg.norm([0.3, 0.1, 1.0])
        rho = (P @ n - b.offsets[0] - b.radii)[moving]
        assert rho.min() - np.log(rho.size) / b.beta <= v.h[0] <= rho.min() + 1e-12
        eps = 1e-6
        fd = np.array(
            [
                (b.evaluate(robot, q + eps * e).h[0] - b.evaluate(robot, q - eps * e).h[0])
                / (2 * eps)
                for e in np.eye(robot.nv)
            ]
        )
        np.testing.assert_allclose(v.grad[0], fd, atol=1e-6)


def test_halfspace_sign(robot):
    q = robot.configuration("home")
    floor = HalfSpaceBarrier(robot, planes=[((0, 0, 1), 0.0)])
    assert floor.evaluate(robot, q).h[0] > 0  # above the floor
    high = HalfSpaceBarrier(robot, planes=[((0, 0, 1), 0.5)])
    assert high.evaluate(robot, q).h[0] < 0  # a plane at 0.5 m
    # several planes: one row each, in order; from the scene by configuration
    both = HalfSpaceBarrier(robot, planes=[((0, 0, 1), 0.0), ((0, 0, 1), 0.5)])
    np.testing.assert_allclose(
        both.evaluate(robot, q).h, [floor.evaluate(robot, q).h[0], high.evaluate(robot, q).h[0]]
    )
    assert both.row_names() == ("halfspace[plane0]", "halfspace[plane1]")
    scene = SceneInfo(planes=[(np.array([0.0, 0.0, 1.0]), 0.5)])
    spec = build_barrier(BarrierSpec("halfspace"), robot, scene)
    assert spec.evaluate(robot, q).h[0] == high.evaluate(robot, q).h[0]
