"""Soft rows in command units (``FilterConfig.soft_scale``, cbf/filter.py "Soft rows in
command units"; issue 27 item 6): the slack weight of each soft row is ξ divided by the
squared norm of its gradient in the cost's metric, so the QP does not depend on the units
the row's ``h`` is written in; ``"raw"`` is the paper's ``½ ξ δ²``."""

import numpy as np
import pytest

from kinova_splat.cbf.barrier import Barrier, BarrierValue
from kinova_splat.cbf.barriers.joint_limits import JointLimitBarrier
from kinova_splat.cbf.filter import FilterConfig, SafetyFilter
from kinova_splat.cbf.interface import MapView
from kinova_splat.cbf.slack import SlackWeight
from kinova_splat.errors import UnknownNameError

XI = 20.0


class _Tilted(Barrier):
    """A soft row ``h = c·(a·(q − q₀) − 0.2)`` [arbitrary units]: its gradient is ``c·a``."""

    name = "tilted"

    def __init__(self, a, q0, c=1.0):
        super().__init__(soft=True)
        self.a, self.q0, self.c = np.asarray(a, float), np.asarray(q0, float), float(c)

    def n_rows(self):
        return 1

    def compute(self, ctx):
        h = self.c * (self.a @ (ctx.robot.q - self.q0) - 0.2)
        return BarrierValue(np.array([h]), (self.c * self.a)[None])


def _filter(robot, soft, scale, weighting="operational"):
    cfg = FilterConfig(weighting=weighting, speed="fixed", velocity_scale=0.3, soft_scale=scale)
    return SafetyFilter(
        robot,
        [JointLimitBarrier(robot), soft],
        SlackWeight(mode="fixed", xi_fixed=XI),
        cfg,
        MapView(),
    )


def _a(robot):
    return np.linspace(1.0, -0.5, robot.nu)


def test_the_slack_weight_is_xi_raw_and_xi_over_the_rows_cost_norm_in_command_units(robot):
    q = robot.configuration("home")
    u_ref = np.full(robot.nu, 0.4)
    for c in (0.1, 40.0):  # a row below and above one unit of rate per unit of command
        weights = {}
        for scale in ("raw", "command"):
            f = _filter(robot, _Tilted(_a(robot), q, c), scale)
            f.solve(q, u_ref)
            p = f.last_problem
            P = f.cost_matrix()
            a = c * _a(robot)
            assert p.H[robot.nu, robot.nu] == pytest.approx(
                XI if scale == "raw" else XI / max(a @ np.linalg.solve(P, a), 1.0), rel=1e-10
            )
            weights[scale] = p.H[robot.nu, robot.nu]
        if c > 1.0:
            assert weights["command"] < 1e-2 * weights["raw"]  # a steep row is softened
        else:
            assert weights["command"] == weights["raw"]  # never stiffened


def test_in_command_units_the_command_does_not_depend_on_the_rows_units(robot):
    """The same row written in units 100 times larger (both above one unit of rate per
    unit of command): in command units the filtered command is the same (the slack
    scales with the row, its weight with the inverse square); with the paper's weight
    the larger row is all but hard."""
    q = robot.configuration("home").copy()
    u_ref = np.zeros(robot.nu)
    u_ref[:3] = [0.6, -0.5, 0.4]  # a nominal that lowers the row
    out = {}
    for scale in ("raw", "command"):
        for c in (0.2, 20.0):
            f = _filter(robot, _Tilted(_a(robot), q, c), scale)
            res = f.solve(q, u_ref)
            assert not res.fallback
            out[scale, c] = res.u
    np.testing.assert_allclose(out["command", 0.2], out["command", 20.0], atol=1e-6)
    assert np.abs(out["raw", 0.2] - out["raw", 20.0]).max() > 1e-2


def test_the_hard_rows_are_the_same_in_either_unit(robot):
    """Only the slacks' weights change: a filter with hard rows only solves alike."""
    q = robot.configuration("home")
    u = np.full(robot.nu, 2.0)
    outs = [
        SafetyFilter(robot, [JointLimitBarrier(robot)], config=FilterConfig(soft_scale=s))
        .solve(q, u)
        .u
        for s in ("raw", "command")
    ]
    np.testing.assert_array_equal(outs[0], outs[1])


def test_an_unknown_soft_scale_is_a_typed_error(robot):
    with pytest.raises(UnknownNameError, match="soft_scale"):
        SafetyFilter(robot, [JointLimitBarrier(robot)], config=FilterConfig(soft_scale="metres"))


def test_the_papers_filter_keeps_the_raw_weight():
    assert FilterConfig().soft_scale == "raw"


def test_a_cost_without_null_space_weight_gives_finite_weights_and_a_solved_command(robot):
    """``joint_weight = 0`` leaves the cost matrix all but singular (its null-space
    direction weighs 1e-9): the weights stay finite and positive and the QP is solved."""
    q = robot.configuration("home")
    cfg = FilterConfig(speed="fixed", velocity_scale=0.3, soft_scale="command", joint_weight=0.0)
    f = SafetyFilter(
        robot,
        [JointLimitBarrier(robot), _Tilted(_a(robot), q, 20.0)],
        SlackWeight(mode="fixed", xi_fixed=XI),
        cfg,
        MapView(),
    )
    res = f.solve(q, np.full(robot.nu, 0.4))
    w = f.last_problem.H[robot.nu, robot.nu]
    assert np.isfinite(w) and 0.0 < w < XI
    assert not res.fallback and np.all(np.isfinite(res.u))
