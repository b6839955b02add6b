"""After a fallback the soft rows' trust starts afresh (``SafetyFilter._fallback`` clears
it: the fallback command is not the QP's, so it promised the soft rows nothing).  Written
against a mutation survivor of the sixth pass (issue 31)."""

import numpy as np

from kinova_splat.cbf.barrier import Barrier, BarrierValue
from kinova_splat.cbf.filter import FilterConfig, SafetyFilter
from kinova_splat.cbf.interface import MapView
from kinova_splat.cbf.slack import SlackWeight
from tests.cbf.test_soft_trust import _Ridge


class _Switch(Barrier):
    """Two hard rows on joint 0: compatible (h = 1 each) or, with ``clash``, both violated
    with opposite gradients (``u₀ ≥ 10`` and ``−u₀ ≥ 10``): no command satisfies them."""

    name = "switch"
    next_state_check = False

    def __init__(self):
        super().__init__(buffer=0.0)
        self.clash = False

    def n_rows(self):
        return 2

    def compute(self, ctx):
        g = np.zeros((2, ctx.robot.nu))
        g[0, 0], g[1, 0] = 1.0, -1.0
        h = np.full(2, -1.0 if self.clash else 1.0)
        return BarrierValue(h, g)


def test_a_fallback_clears_the_trust_and_the_next_solve_starts_uncapped(robot):
    switch = _Switch()
    cfg = FilterConfig(weighting="identity", speed="fixed", velocity_scale=0.3, soft_trust=True)
    f = SafetyFilter(
        robot, [switch, _Ridge()], SlackWeight("fixed", xi_fixed=200.0), cfg, MapView()
    )
    q = robot.configuration("home").copy()
    res = f.solve(q, np.zeros(robot.nu))
    assert not res.fallback and f._trust is not None  # the QP's command promised a rise
    switch.clash = True
    assert f.solve(q, np.zeros(robot.nu)).fallback
    assert f._trust is None
    switch.clash = False
    res = f.solve(q, np.zeros(robot.nu))
    assert not res.fallback
    assert np.all(np.isinf(f._trust[5]))  # the cap this step used: none


def test_extra_soft_rows_alone_are_promised_their_own_rate(robot):
    """Soft rows given to ``solve`` (no soft barrier in the filter) carry no drift: the
    trust records ``A u`` as the rate the command promised them."""
    from kinova_splat.cbf.barrier import Constraint
    from kinova_splat.cbf.barriers.joint_limits import JointLimitBarrier

    cfg = FilterConfig(weighting="identity", speed="fixed", velocity_scale=0.3, soft_trust=True)
    f = SafetyFilter(robot, [JointLimitBarrier(robot)], SlackWeight(), cfg, MapView())
    A = np.zeros((1, robot.nu))
    A[0, 2] = 1.0
    extra = Constraint(A, np.array([0.05]), np.array([-0.1]), ("extra",), soft=True)
    q = robot.configuration("home").copy()
    for _ in range(2):
        res = f.solve(q, np.zeros(robot.nu), soft_rows=extra)
        assert not res.fallback
        np.testing.assert_allclose(f._trust[4], A @ res.u, rtol=0, atol=0)
