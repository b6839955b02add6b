"""A re-solve of the next-state check whose buffered rows cannot all be met in the smaller
box is relaxed as the first solve is (buffers dropped, a cold retry), not given up for the
fallback brake: with several rows inside their buffers (per-sphere unknown-space rows at the
edge of known space) the brake would otherwise hold the same state step after step
(measured: 112 of 200 steps braked in one test/side_wall episode, docs/barriers.md)."""

import numpy as np
import pytest

from kinova_splat.cbf import SafetyFilter
from tests.cbf.test_next_state_contracts import GAMMA, _at_home, _cfg, _Probe, _spy


def test_a_re_solve_infeasible_with_its_buffers_is_relaxed_not_braked(robot):
    """Two rows inside their buffers ask ``u₀ ≥ a`` and ``u₁ − u₀ ≥ b``, each capped at half
    of what the box allows it alone.  In the full box (±H per joint) the asks are the raw
    0.3·H and 0.6·H (feasible: a + b ≤ H); in the half box the caps give 0.25·H and 0.5·H,
    and a + b > H/2: no command meets both.  A second barrier falls short at ``q⁺`` whatever
    the command (its h there is fixed), so the check re-solves in the half box: that
    re-solve must be relaxed (buffers dropped, rows ``A u ≥ −γh``) and solved, and the least
    short command taken, not the brake."""
    q = _at_home(robot)
    H = robot.control_bounds()[1][0]
    assert robot.control_bounds()[1][1] == H
    buffer = 0.1
    g = np.zeros((2, robot.nu))
    g[0, 0] = 1.0
    g[1, 0], g[1, 1] = -1.0, 1.0
    h = buffer - np.array([0.3 * H, 0.6 * H]) / GAMMA  # raw asks γ(buffer − h) = 0.3H, 0.6H
    assert np.all(h > 0)
    opposed = _Probe(g, h, buffer=buffer, label="opposed")
    opposed.next_state_check = False
    short = _Probe(np.zeros((1, robot.nu)), [0.5], [0.3], label="short")  # target 0.4: short
    f = SafetyFilter(robot, [opposed, short], config=_cfg(speed="fixed"))
    probs = _spy(f)
    res = f.solve(q, np.r_[0.2, np.zeros(robot.nu - 1)])
    assert not res.fallback
    assert res.next_state_resolves == f.config.next_state_iters and f.short_accepted == 1
    # the first solve met the raw asks; the half-box re-solve was relaxed once, after which
    # the step's rows are buffer-free
    assert f.relaxations == 1
    assert probs[0].l[:2] == pytest.approx([0.3 * H, 0.6 * H], rel=1e-12)
    relaxed = [p for p in probs if p.l[0] < 0]
    assert relaxed and relaxed[0].l[:2] == pytest.approx(-GAMMA * h, rel=1e-12)
    assert relaxed[0].u_box[0] == pytest.approx(0.5 * H, rel=1e-12)
    # the command taken meets the raw asks (the least short one is the full box's)
    assert res.u[0] >= 0.3 * H - 1e-7 and res.u[1] - res.u[0] >= 0.6 * H - 1e-7


def test_a_re_solve_that_stays_infeasible_ends_the_check(robot):
    """A row outside its safe set (h = −0.01, no buffer) asks ``0.1·u₀ ≥ γ·0.01 = 0.1``: the
    full box (|u₀| ≤ 1.396) meets it, the half box does not, and dropping buffers changes
    nothing.  Its next value falls short and stays below zero, so no command is kept: the
    check ends (it does not keep shrinking the box) with the documented fallback, the
    recovery command of a state outside the safe set, and says why."""
    q = _at_home(robot)
    g = np.zeros((1, robot.nu))
    g[0, 0] = 0.1
    probe = _Probe(g, [-0.01], [-0.009], label="outside")  # target −0.008: short, below 0
    f = SafetyFilter(robot, [probe], config=_cfg(speed="fixed"))
    probs = _spy(f)
    res = f.solve(q, np.zeros(robot.nu))
    assert res.fallback
    assert f.events and f.events[-1].status == "NEXT_STATE_CHECK"
    assert "next-state check" in f.events[-1].message
    # the full box, then the half box (first try, cold retry, relaxed retry): no quarter box
    assert min(float(p.u_box[0]) for p in probs) == 0.5 * robot.control_bounds()[1][0]
