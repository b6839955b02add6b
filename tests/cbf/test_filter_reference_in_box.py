"""``FilterConfig.reference_in_box`` (cbf/filter.py, "Reference in the box"): the nominal is
scaled uniformly into this step's input box before the QP, so the cost's target keeps the
nominal's direction instead of lying far outside the box, where the QP's optimum jumps
between vertices of the active rows (the reversals at the edge of known space)."""

import numpy as np
import pytest

from kinova_splat.cbf.barriers.joint_limits import JointLimitBarrier
from kinova_splat.cbf.filter import FilterConfig, SafetyFilter
from tests.cbf.helpers import assert_joint_limit_invariant


def _filter(robot, on=True, **kw):
    mode = on if isinstance(on, str) else ("always" if on else "off")
    cfg = FilterConfig(weighting="identity", speed="fixed", reference_in_box=mode, **kw)
    return SafetyFilter(robot, [JointLimitBarrier(robot)], config=cfg)


def test_the_scaled_reference_is_the_largest_parallel_one_in_the_box(robot):
    f = _filter(robot)
    rng = np.random.default_rng(0)
    f.u_lo, f.u_hi = -rng.uniform(0.2, 0.6, robot.nu), rng.uniform(0.2, 0.6, robot.nu)
    for _ in range(50):
        u = rng.normal(0.0, 1.5, robot.nu)
        s = f._into_box(u)
        assert np.all(s >= f.u_lo - 1e-12) and np.all(s <= f.u_hi + 1e-12)
        k = float(s @ u / (u @ u))
        np.testing.assert_allclose(s, k * u, atol=1e-12)  # parallel, same direction
        assert 0.0 < k <= 1.0
        bound = np.where(s > 0, f.u_hi, f.u_lo)
        assert np.min(np.abs(np.abs(s) - np.abs(bound))) < 1e-12  # one component at its bound
        small = 0.1 * s
        np.testing.assert_array_equal(f._into_box(small), small)  # inside: unchanged


def test_the_optimum_keeps_the_direction_where_no_row_is_active(robot):
    """Far from every limit, a reference far outside the box: without the rule the QP clips
    component-wise (a turned direction), with it the command is the reference scaled."""
    q = robot.configuration("home")
    u_ref = np.linspace(-2.0, 3.0, robot.nu)
    on, off = _filter(robot, True), _filter(robot, False)
    u_on, u_off = on.solve(q, u_ref).u, off.solve(q, u_ref).u
    cos = lambda a, b: a @ b / np.linalg.norm(a) / np.linalg.norm(b)  # noqa: E731
    assert cos(u_on, u_ref) == pytest.approx(1.0, abs=1e-6)
    assert cos(u_off, u_ref) < 0.99
    np.testing.assert_allclose(u_off, np.clip(u_ref, off.u_lo, off.u_hi), atol=1e-6)


def test_a_reference_inside_the_box_is_the_filter_without_it(robot):
    q = robot.configuration("home")
    rng = np.random.default_rng(2)
    on, off = _filter(robot, True, rate_weight=2.0), _filter(robot, False, rate_weight=2.0)
    for _ in range(5):
        u_ref = rng.uniform(-0.1, 0.1, robot.nu)
        np.testing.assert_array_equal(on.solve(q, u_ref).u, off.solve(q, u_ref).u)


def test_the_joint_limits_stay_invariant(robot):
    """Driven hard into a joint's upper limit (a reference 10x the box), the plant never
    crosses it and still moves toward it."""
    cfg = FilterConfig(reference_in_box="always", rate_weight=3.0)
    assert_joint_limit_invariant(robot, cfg, push=10.0, others=-3.0)


def test_held_mode_scales_only_after_a_step_with_an_active_hard_row(robot):
    """``"held"``: a new motion and a step after a free optimum track the nominal as it is;
    a step after one whose optimum had an active hard row tracks it scaled into the box."""
    q = robot.configuration("home").copy()
    j = int(np.flatnonzero(robot.limited)[0])
    u_far = np.linspace(-2.0, 3.0, robot.nu)  # far outside the box
    held, off = _filter(robot, "held"), _filter(robot, False)
    # a free state: no active row, so the command stays the component-wise clip
    for _ in range(2):
        np.testing.assert_allclose(held.solve(q, u_far).u, off.solve(q, u_far).u, atol=1e-9)
    # at a joint's upper limit with the nominal pushing into it: the row is active
    q[j] = robot.q_upper[j] - 1e-4
    push = np.zeros(robot.nu)
    push[j] = 5.0
    res = held.solve(q, push, motion=1)
    assert any(n.startswith("joint_upper") for n in res.active)
    assert held._reference_into_box(1) and not held._reference_into_box(2)  # per motion
    q[j] = robot.q_upper[j] - 0.5  # away from it again: the next step is scaled
    u = held.solve(q, u_far, motion=1).u
    cos = u @ u_far / np.linalg.norm(u) / np.linalg.norm(u_far)
    assert cos == pytest.approx(1.0, abs=1e-6)
    assert not held._reference_into_box(1)  # that optimum was free: the next is not scaled


def test_an_unknown_mode_is_refused(robot):
    from kinova_splat.errors import UnknownNameError

    with pytest.raises(UnknownNameError, match="reference_in_box"):
        SafetyFilter(robot, [JointLimitBarrier(robot)], config=FilterConfig(reference_in_box="x"))


def test_held_mode_counts_a_fallback_as_held_and_the_rate_blend_reads_its_command(robot):
    """A fallback's command (the brake) is what the next step of the motion blends with,
    and in ``"held"`` mode it counts as held: the next step tracks the reference scaled."""
    from tests.cbf.test_soft_trust_fallback import _Switch

    switch = _Switch()
    cfg = FilterConfig(
        weighting="identity", speed="fixed", reference_in_box="held", rate_weight=1.0
    )
    f = SafetyFilter(robot, [switch], config=cfg)
    q = robot.configuration("home").copy()
    u_far = np.linspace(-2.0, 3.0, robot.nu)
    first = f.solve(q, u_far, motion=1)
    assert not first.fallback and not f._reference_into_box(1)
    switch.clash = True
    res = f.solve(q, u_far, motion=1)
    assert res.fallback
    assert f._reference_into_box(1)
    np.testing.assert_array_equal(f._u_last[1], res.u)
    switch.clash = False
    u = f.solve(q, u_far, motion=1).u  # blended with the brake: (scaled u_far + u_fb) / 2
    target = (f._into_box(u_far) + res.u) / 2.0
    np.testing.assert_allclose(u, target, atol=1e-6)
