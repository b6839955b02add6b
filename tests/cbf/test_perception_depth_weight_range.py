"""With the range term (``geometry_eig="range"``, the default) the depth channel's weight
reaches the EIG through the kernel as well as through the range weights: the EIG is
linear in the two channel weights and they are not interchangeable (the ``none`` and
``full`` modes are checked in test_perception_edge_contracts.py).  Written against a
mutation survivor of the sixth pass (issue 31): the kernel called without the depth
weight."""

import pytest

from kinova_splat.cbf.interface import MapView, StepContext
from tests.cbf.test_perception import U_TOWARD, prior_of, spread_prior
from tests.cbf.test_perception_edge_contracts import _bar


def test_the_depth_weight_reaches_the_range_eig(robot, shelf_map):
    world = MapView(shelf_map, prior_of(*spread_prior(len(shelf_map))))
    q = robot.configuration("home") + 0.05
    ctx = StepContext.at(robot, q, U_TOWARD, world)
    T = robot.camera_pose(q)
    e = {}
    for wr, wd in ((1.0, 1.0), (2.0, 1.0), (1.0, 2.0), (1.0, 0.0)):
        b = _bar(robot, geometry_eig="range", weight_rgb=wr, weight_depth=wd)
        b.select(ctx)
        e[wr, wd] = b.eig(T)[0]
    assert e[2.0, 1.0] + e[1.0, 2.0] == pytest.approx(3 * e[1.0, 1.0], rel=1e-6)
    # the depth channel's share: E(1, 2) − E(1, 1) = E(1, 1) − E(1, 0) > 0
    assert e[1.0, 2.0] - e[1.0, 1.0] == pytest.approx(e[1.0, 1.0] - e[1.0, 0.0], rel=1e-6)
    assert e[1.0, 1.0] - e[1.0, 0.0] > 1e-6 * e[1.0, 1.0]
