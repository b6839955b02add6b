"""The depth channel's weight in the perception row's EIG: with the range term
(``geometry_eig="range"``, the default) the EIG is linear in the two channel weights; without
it the depth weight still reaches the kernel's opacity Fisher (the ``none`` and ``full``
identities are in test_perception_edge_contracts.py, whose tolerance does not resolve that
small share).  The second test was written against a mutation survivor of the sixth pass
(issue 31): the kernel called without the depth weight; the first does not catch it (the
range weights carry the depth weight themselves)."""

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


def test_the_depth_weight_reaches_the_opacity_term_in_the_kernel(robot, shelf_map):
    """Without the range term the depth channel enters only through the kernel's opacity
    Fisher (``w_rgb H_rgb + w_depth H_depth``): a small share here (about 1e-6 of the EIG
    per unit weight), linear in the weight and positive."""
    world = MapView(shelf_map, prior_of(*spread_prior(len(shelf_map))))
    q = robot.configuration("home") + 0.05
    ctx = StepContext.at(robot, q, U_TOWARD, world)
    T = robot.camera_pose(q)
    e = {}
    for wd in (0.0, 1.0, 10.0):
        b = _bar(robot, geometry_eig="none", weight_depth=wd)
        b.select(ctx)
        e[wd] = b.eig(T)[0]
    share = e[1.0] - e[0.0]
    assert share > 0
    assert e[10.0] - e[0.0] == pytest.approx(10 * share, rel=1e-3)
