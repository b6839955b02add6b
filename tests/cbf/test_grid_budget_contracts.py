"""The dense voxel grid's size budget (issue 31, survivors of ``_Grid.__init__``): the grid
over a map's means is the finest ``cell · 1.5^k`` (k = 0, 1, …) whose box holds at most
8·10⁶ voxels (``grid_cell``), so that a spread-out map coarsens the grid instead of
allocating gigabytes, and a compact one keeps the asked cell; two boxes sit exactly on the
budget's edge (8·10⁶ voxels: kept; 8·10⁶ + 1: coarsened).  The grid's box is the means'
bounding box with 1e-6 m of slack."""

import numpy as np
import pytest

from kinova_splat.cbf.spatial_index import MAX_VOXELS, _Grid, grid_cell

EPS = 1e-6  # the box's slack on each side


def _dims(span, cell):
    return np.floor((np.asarray(span, float) + 2 * EPS) / cell) + 1


def _finest_cell(span, cell):
    """The specification: the first ``cell · 1.5^k`` with at most MAX_VOXELS voxels."""
    while np.prod(_dims(span, cell)) > MAX_VOXELS:
        cell *= 1.5
    return cell


def _box(span, lo):
    lo = np.asarray(lo, float)
    return lo - EPS, lo + np.asarray(span, float) + EPS


@pytest.mark.parametrize(
    "span, cell, lo",
    [
        ((20.0, 20.0, 20.0), 0.01, (5.0, 5.0, 5.0)),  # far from the origin: coarsened
        ((20.0, 20.0, 20.0), 0.01, (-10.0, -10.0, -10.0)),  # centred on it
        ((3.0, 1.0, 0.5), 0.05, (1.0, -2.0, 0.3)),  # compact: the asked cell
        ((40.0, 0.2, 0.2), 0.001, (2.0, 0.0, 0.0)),  # one long axis
    ],
)
def test_the_finest_cell_within_the_voxel_budget(span, cell, lo):
    got = grid_cell(*_box(span, lo), cell)
    assert got == pytest.approx(_finest_cell(span, cell), rel=1e-12)
    assert np.prod(_dims(span, got)) <= MAX_VOXELS
    if got > cell:  # coarsened: one step finer would have broken the budget
        assert np.prod(_dims(span, got / 1.5)) > MAX_VOXELS


def test_a_box_of_exactly_the_budget_keeps_the_asked_cell():
    """200³ = 8·10⁶ voxels: within the budget, not coarsened."""
    span = (19.95, 19.95, 19.95)
    assert np.prod(_dims(span, 0.1)) == 8_000_000
    assert grid_cell(*_box(span, (0.0, 0.0, 0.0)), 0.1) == 0.1


def test_one_voxel_over_the_budget_is_coarsened():
    """9 · 67 · 13267 = 8·10⁶ + 1 voxels at the asked cell: one too many."""
    span = (0.85, 6.65, 1326.65)
    assert np.prod(_dims(span, 0.1)) == 8_000_001
    assert grid_cell(*_box(span, (0.0, 0.0, 0.0)), 0.1) == pytest.approx(0.15)


@pytest.mark.parametrize(
    "span, cell, lo",
    [
        ((3.0, 1.0, 0.5), 0.05, (1.0, -2.0, 0.3)),
        ((0.4, 0.7, 0.2), 0.02, (-1.0, 0.5, -0.3)),
        ((60.0, 60.0, 60.0), 0.1, (0.0, 0.0, 0.0)),  # coarsened (216·10⁶ voxels asked)
    ],
)
def test_the_grid_is_the_bounding_box_at_the_budget_cell(span, cell, lo):
    lo = np.asarray(lo, float)
    means = np.stack([lo, lo + np.asarray(span, float), lo + 0.3 * np.asarray(span, float)])
    g = _Grid(means, np.ones(3), cell)
    assert g.cell == pytest.approx(grid_cell(*_box(span, lo), cell), rel=1e-12)
    np.testing.assert_array_equal(g.dims, _dims(span, g.cell))
    np.testing.assert_allclose(g.lo, lo - EPS, atol=1e-12)
    assert np.all(g.means >= g.lo) and np.all(g.means < g.lo + g.dims * g.cell)
