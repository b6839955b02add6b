"""The barrier base class's defaults and the row containers (issue 31, the survivors of
``kinova_splat/cbf/barrier.py``): live values, the default one-period bound over an
asymmetric input box, the default speed-share bound's refusals, and the empty stack."""

from types import SimpleNamespace

import numpy as np
import pytest

from kinova_splat.cbf.barrier import Barrier, BarrierValue, Constraint


class _Row(Barrier):
    """A barrier with no bound of its own: the base class's defaults apply."""

    name = "base_defaults"

    def n_rows(self):  # pragma: no cover - not called
        return 1

    def compute(self, ctx):  # pragma: no cover - not called
        raise NotImplementedError


def _ctx(lo, hi, dt=0.02):
    robot = SimpleNamespace(control_bounds=lambda: (np.asarray(lo, float), np.asarray(hi, float)))
    return SimpleNamespace(robot=robot, dt=dt)


def test_live_h_keeps_only_live_rows_in_their_shape():
    h = np.array([1.0, 2.0, 3.0])
    all_live = BarrierValue(h, np.zeros((3, 2)))
    assert all_live.live_h().shape == (3,)
    np.testing.assert_array_equal(all_live.live_h(), h)
    some = BarrierValue(h, np.zeros((3, 2)), valid=np.array([True, False, True]))
    np.testing.assert_array_equal(some.live_h(), [1.0, 3.0])


def test_default_step_bound_over_an_asymmetric_box():
    """``2·dt·max_k Σ_i |∂h_k/∂u_i|·max(−lo_i, hi_i)``: the largest speed each input can
    take in either direction (here 2 and 3, not the upper bounds 2 and 1), over the live
    rows only (the padding row's large gradient does not count)."""
    bar = _Row()
    ctx = _ctx(lo=[-1.0, -3.0], hi=[2.0, 1.0])
    grad = np.array([[1.0, -1.0], [100.0, 100.0]])
    v = BarrierValue(np.zeros(2), grad, valid=np.array([True, False]))
    assert bar.step_bound(ctx, v) == pytest.approx(2 * 0.02 * (1 * 2 + 1 * 3))
    every = BarrierValue(np.zeros(2), grad)
    assert bar.step_bound(ctx, every) == pytest.approx(2 * 0.02 * (100 * 2 + 100 * 3))
    one = BarrierValue(np.zeros(1), np.array([[-2.0]]))  # one row, one input
    assert bar.step_bound(_ctx([-1.0], [0.5]), one) == pytest.approx(2 * 0.02 * 2 * 1.0)
    none_live = BarrierValue(np.zeros(1), np.ones((1, 2)), valid=np.array([False]))
    assert bar.step_bound(ctx, none_live) is None


def test_default_scale_bound_refuses_without_a_positive_step_bound():
    bar = _Row()
    v = BarrierValue(np.array([0.5, 0.2, np.inf]), np.zeros((3, 2)))
    assert bar.scale_bound(None, v, 0.1, 0.05) == pytest.approx((0.2 - 0.1) / 0.05)
    for lam in (None, 0.0, -0.05):  # no bound, a zero bound, a negative one: no share
        assert bar.scale_bound(None, v, 0.1, lam) is None
    empty = BarrierValue(np.array([np.inf]), np.zeros((1, 2)))  # no finite live value
    assert bar.scale_bound(None, empty, 0.1, 0.05) is None


def test_empty_stack_is_a_zero_row_constraint_of_the_asked_kind():
    for soft in (False, True):
        c = Constraint.stack([], nv=4, soft=soft)
        assert c.soft is soft
        assert c.A.shape == (0, 4) and c.b.shape == (0,) and c.h.shape == (0,)
        assert c.valid.shape == (0,) and c.valid.dtype == bool and c.m == 0


def test_rows_built_without_a_valid_flag_are_all_live():
    """``valid`` omitted: one True per row (a 0-d True would broadcast in masks, but the
    filter's counts and row selections need one flag per row)."""
    c = Constraint(np.ones((3, 2)), np.zeros(3), np.zeros(3), ("a", "b", "c"))
    assert c.valid.shape == (3,) and c.valid.dtype == bool and c.valid.all()
    assert int(np.count_nonzero(c.valid)) == c.m == 3


def test_evaluate_passes_the_reference_command_and_the_state(robot):
    """``evaluate(robot, q, world, u_ref)`` computes at ``q`` with ``u_ref`` in the context
    (rows that depend on the nominal, the perception row's mask, read it there)."""
    seen = []

    class _Seen(_Row):
        def compute(self, ctx):
            seen.append((ctx.robot.q.copy(), np.array(ctx.u_ref)))
            return BarrierValue(np.zeros(1), np.zeros((1, robot.nu)))

    q = robot.configuration("home") + 0.01
    u = np.arange(robot.nu, dtype=float)
    _Seen().evaluate(robot, q, None, u)
    np.testing.assert_array_equal(seen[0][0], q)
    np.testing.assert_array_equal(seen[0][1], u)
