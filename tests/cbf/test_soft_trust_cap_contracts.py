"""The trust cap's update rule row by row (``SafetyFilter._trust_cap``, cbf/filter.py "Soft
rows' trust"), at its boundaries: written against the mutation survivors of the rule
(issue 31), which the closed-loop tests of test_soft_trust.py did not tell apart."""

from types import SimpleNamespace

import numpy as np

from kinova_splat.cbf.barrier import Constraint
from kinova_splat.cbf.barriers.joint_limits import JointLimitBarrier
from kinova_splat.cbf.filter import FilterConfig, SafetyFilter
from kinova_splat.cbf.interface import MapView
from kinova_splat.cbf.slack import SlackWeight


def test_the_cap_halves_keeps_or_doubles_each_row_at_its_boundaries(robot):
    cfg = FilterConfig(soft_trust=True)
    f = SafetyFilter(robot, [JointLimitBarrier(robot)], SlackWeight(), cfg, MapView())
    dt = cfg.dt
    ctx = SimpleNamespace(world=f.world, motion=0)
    names = ("short", "quarter", "three_quarters", "new_row", "tiny", "dropped")
    n = len(names)
    #                  delivered rate: 0.1, 0.25, 0.75, 0, 0, 1 (promised 1 except "tiny")
    rise = np.array([0.1, 0.25, 0.75, 0.0, 0.0, 1.0]) * dt
    got = rise / dt
    assert got[1] == 0.25 and got[2] == 0.75  # the boundaries are hit exactly
    promised = np.array([1.0, 1.0, 1.0, 1.0, 1e-9, 1.0])
    valid0 = np.array([True, True, True, False, True, True])  # "new_row": not live before
    valid = np.array([True, True, True, True, True, False])  # "dropped": not live now
    cap0 = np.full(n, 4.0)
    f._trust = (f._trust_key(ctx), names, np.zeros(n), valid0, promised, cap0)
    soft = Constraint(np.zeros((n, robot.nu)), np.zeros(n), rise, names, True, valid)
    cap = f._trust_cap(ctx, soft)
    np.testing.assert_array_equal(cap, [0.5, 4.0, 8.0, 4.0, 4.0, 4.0])
    np.testing.assert_array_equal(cap0, 4.0)  # the last cap is not changed in place
    # another motion, or other rows: no cap
    other = SimpleNamespace(world=f.world, motion=1)
    assert np.all(np.isinf(f._trust_cap(other, soft)))
    renamed = Constraint(soft.A, soft.b, soft.h, tuple(reversed(names)), True, valid)
    assert np.all(np.isinf(f._trust_cap(ctx, renamed)))
