"""``Barrier.rows`` (issue 31, survivors of ``kinova_splat/cbf/barrier.py``): the rows carry
the barrier's kind (hard or soft), one bool live flag per row that is not the value's own
array, the bound ``−α(h − buffer)`` on live rows and the unviolable ``−1e20`` on padding;
and the AV@R factor's domain, both ends of ``(0, 1)`` refused."""

import numpy as np
import pytest

from kinova_splat.cbf.barrier import Barrier, BarrierValue
from kinova_splat.cbf.barriers.environment import avar_factor
from kinova_splat.errors import ParameterError


class _Fixed(Barrier):
    """Two rows with given values, gradient and validity."""

    name = "fixed"

    def __init__(self, h, valid=None, **kw):
        super().__init__(**kw)
        self._h, self._valid = np.asarray(h, float), valid

    def n_rows(self):
        return self._h.size

    def compute(self, ctx):
        return BarrierValue(self._h.copy(), np.ones((self._h.size, 2)), valid=self._valid)


@pytest.mark.parametrize("valid", [None, np.array([True, False])])
@pytest.mark.parametrize("soft", [False, True])
def test_rows_carry_the_barriers_kind_and_one_live_flag_per_row(soft, valid):
    """``Barrier.rows`` labels its constraint hard or soft as the barrier is (a caller that
    stacks rows by ``Constraint.soft``, as ``Constraint.stack`` does, must not read a soft
    row as hard), and its ``valid`` is a bool array of one flag per row, not the value's
    own array (the filter edits it)."""
    bar = _Fixed([0.3, 0.7], valid=None if valid is None else valid.copy(), soft=soft)
    c, v = bar.rows(None)
    assert c.soft is soft
    assert isinstance(c.valid, np.ndarray) and c.valid.dtype == bool and c.valid.shape == (2,)
    expect = np.ones(2, bool) if valid is None else valid
    np.testing.assert_array_equal(c.valid, expect)
    if v.valid is not None:
        assert c.valid is not v.valid
    # the live rows' bound is −α(h − buffer); a padding row's is the −1e20 that no command
    # can violate
    np.testing.assert_allclose(c.b[expect], -bar.alpha(np.array([0.3, 0.7]))[expect])
    assert np.all(c.b[~expect] <= -1e19)


@pytest.mark.parametrize("eps", [0.0, 1.0, -0.1, 1.5])
def test_avar_factor_refuses_both_ends_of_the_unit_interval(eps):
    """``c_ε = φ(Φ⁻¹(ε))/ε`` is 0/0 at ε = 0 and 0 at ε = 1: neither is a risk level."""
    with pytest.raises(ParameterError, match="epsilon"):
        avar_factor(eps)
