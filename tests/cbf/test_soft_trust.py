"""The soft rows' trust region (``FilterConfig.soft_trust``, issue 27 item 6): a soft row
with a ridge — ``h = −(q₀ − c)² − ½``, negative everywhere, its maximum at ``q₀ = c`` —
and a slack weight high enough that the QP follows its gradient to the edge of the input
box drives the closed loop into a two-cycle across the ridge (the arm's chatter with the
perception row at ξ's cap, docs/protocol.md); with the trust cap the same loop settles on
the ridge.  Paired on the same start, robot and rows; the hard rows are untouched."""

import numpy as np
import pytest

from kinova_splat.cbf.barrier import Barrier, BarrierValue
from kinova_splat.cbf.barriers.joint_limits import JointLimitBarrier
from kinova_splat.cbf.filter import FilterConfig, SafetyFilter
from kinova_splat.cbf.interface import MapView
from kinova_splat.cbf.slack import SlackWeight

C = 0.3  # [rad] the ridge, in joint 0


class _Ridge(Barrier):
    name = "ridge"

    def __init__(self):
        super().__init__(soft=True)

    def n_rows(self):
        return 1

    def compute(self, ctx):
        e = ctx.robot.q[0] - C
        g = np.zeros(ctx.robot.nu)
        g[0] = -2.0 * e
        return BarrierValue(np.array([-e * e - 0.5]), g[None])


def _loop(robot, trust, steps=150, bump=None):
    cfg = FilterConfig(weighting="identity", speed="fixed", velocity_scale=0.3, soft_trust=trust)
    f = SafetyFilter(
        robot,
        [JointLimitBarrier(robot), _Ridge()],
        SlackWeight(mode="fixed", xi_fixed=200.0),
        cfg,
        MapView(),
    )
    q = robot.configuration("home").copy()
    q[0] = C + 0.1
    err, caps = [], []
    for k in range(steps):
        if bump is not None and k == bump:  # a map update: the trust starts afresh
            f.world = MapView()
        res = f.solve(q, np.zeros(robot.nu))
        assert not res.fallback
        q = q + res.u * cfg.dt
        err.append(q[0] - C)
        caps.append(None if f._trust is None else float(f._trust[5][0]))
    return np.array(err), caps


def _reversals(e):
    d = np.diff(e)
    return float(np.mean(d[1:] * d[:-1] < 0))


def test_the_trust_cap_settles_the_two_cycle_across_a_ridge(robot):
    plain, _ = _loop(robot, trust=False)
    held, caps = _loop(robot, trust=True)
    tail = slice(-40, None)
    # without it: a two-cycle across the ridge, every step the box's whole step (0.3 of
    # the joint's speed limit for one period) and every step reversing
    box_step = 0.3 * robot.control_bounds()[1][0] * FilterConfig().dt
    jumps = np.abs(np.diff(plain[tail]))
    assert jumps.min() > 0.9 * box_step and _reversals(plain[tail]) > 0.9
    assert np.abs(plain[tail]).max() > 0.4 * box_step  # it never comes to the ridge
    # with it: the same loop ends on the ridge
    assert np.abs(held[tail]).max() < 1e-3 * box_step
    assert all(c is None or c > 0 for c in caps)
    assert any(c is not None and np.isfinite(c) for c in caps)  # the cap acted


def test_the_cap_starts_afresh_after_a_map_update_and_leaves_hard_rows_alone(robot):
    _, caps = _loop(robot, trust=True, steps=60, bump=30)
    assert np.isinf(caps[30])  # the first step on the new map: no cap yet
    # a filter with hard rows only solves the same with and without the option
    q = robot.configuration("home")
    u = np.full(robot.nu, 2.0)
    outs = []
    for trust in (False, True):
        f = SafetyFilter(robot, [JointLimitBarrier(robot)], config=FilterConfig(soft_trust=trust))
        outs.append(f.solve(q, u).u)
    np.testing.assert_array_equal(outs[0], outs[1])


def test_the_paper_filter_has_no_trust_cap():
    assert FilterConfig().soft_trust is False


class _Drifting(_Ridge):
    """The ridge with a drift term ``L_f h`` (a camera that moves at zero input)."""

    name = "drifting"

    def compute(self, ctx):
        v = super().compute(ctx)
        return BarrierValue(v.h, v.grad, drift=np.array([0.25]))


def test_the_promised_rate_counts_the_rows_drift(robot):
    """The rate a command promises a soft row is ``A u + L_f h``: what ``h`` changes by
    along the dynamics, the measure its delivered change is compared with."""
    cfg = FilterConfig(weighting="identity", speed="fixed", velocity_scale=0.3, soft_trust=True)
    f = SafetyFilter(robot, [_Drifting()], SlackWeight(mode="fixed", xi_fixed=10.0), cfg)
    q = robot.configuration("home").copy()
    q[0] = C + 0.05
    res = f.solve(q, np.zeros(robot.nu))
    A = np.zeros(robot.nu)
    A[0] = -2.0 * 0.05
    assert f._trust[4][0] == pytest.approx(A @ res.u + 0.25, rel=1e-12)
