"""``grid_cell`` refuses a box or cell it could not size (an infinite mean would make the
coarsening loop run for ever), and sizes the largest finite boxes within its loop."""

import numpy as np
import pytest

from kinova_splat.cbf.spatial_index import MAX_VOXELS, grid_cell
from kinova_splat.errors import ShapeError


@pytest.mark.parametrize(
    "lo, hi, cell",
    [
        ((0.0, 0.0, 0.0), (np.inf, 1.0, 1.0), 0.01),
        ((np.nan, 0.0, 0.0), (1.0, 1.0, 1.0), 0.01),
        ((0.0, 0.0, 0.0), (1.0, 1.0, 1.0), 0.0),
        ((0.0, 0.0, 0.0), (1.0, 1.0, 1.0), -0.1),
        ((0.0, 0.0, 0.0), (1.0, 1.0, 1.0), np.inf),
    ],
)
def test_a_box_or_cell_it_cannot_size_is_a_typed_error(lo, hi, cell):
    with pytest.raises(ShapeError, match="grid_cell"):
        grid_cell(np.asarray(lo), np.asarray(hi), cell)


def test_a_huge_finite_box_is_sized_within_the_budget():
    lo, hi = np.full(3, -1e12), np.full(3, 1e12)
    cell = grid_cell(lo, hi, 1e-3)
    assert np.prod(np.floor((hi - lo) / cell) + 1) <= MAX_VOXELS
    assert np.prod(np.floor((hi - lo) / (cell / 1.5)) + 1) > MAX_VOXELS  # the finest such
