"""The half-space barrier (known planes): sign, soft-min bound and gradient."""

import numpy as np

from kinova_splat.cbf.halfspace import HalfSpaceBarrier


def test_halfspace_value_bounds_and_fd_gradient(robot):
    rng = np.random.default_rng(0)
    b = HalfSpaceBarrier(robot, normal=(0.3, 0.1, 1.0), offset=0.05)
    n = b.normal
    moving = b._mask.any(axis=1)
    for _ in range(5):
        q = robot.random_configuration(rng)
        v = b.value(robot, q)
        P = robot.sphere_centers(q)
        rho = (P @ n - 0.05 - b.radii)[moving]
        assert rho.min() - np.log(rho.size) / b.beta <= v.h[0] <= rho.min() + 1e-12
        eps = 1e-6
        fd = np.array(
            [
                (b.value(robot, q + eps * e).h[0] - b.value(robot, q - eps * e).h[0]) / (2 * eps)
                for e in np.eye(robot.nv)
            ]
        )
        np.testing.assert_allclose(v.grad[0], fd, atol=1e-6)


def test_halfspace_sign(robot):
    q = robot.configuration("home")
    assert HalfSpaceBarrier(robot, (0, 0, 1), 0.0).value(robot, q).h[0] > 0  # above the floor
    assert HalfSpaceBarrier(robot, (0, 0, 1), 0.5).value(robot, q).h[0] < 0  # a plane at 0.5 m
