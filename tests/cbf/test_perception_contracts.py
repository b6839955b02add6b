"""Contracts of the soft perception row that its value tests do not reach (issue 31, the
perception row's survivors): the log fields other modules read, the threshold of each
mode, the reference's reset, the row count, JSON lists of a spec and the occlusion the
joint differences hold."""

import numpy as np
import pytest

from kinova_splat.cbf.barrier import Constraint
from kinova_splat.cbf.barriers.perception import (
    THRESHOLD_MODES,
    PerceptionBarrier,
    PerceptionConfig,
    PerceptionInfo,
)
from kinova_splat.cbf.interface import MapView
from kinova_splat.cbf.splat_cbf import _NAN_PERCEPTION
from tests.cbf.test_perception import prior_of, spread_prior
from tests.cbf.test_perception_occupancy import _ctx, _grid, _row


def _info(**kw):
    """Diagnostics whose fields all hold different values, so that a key reading the wrong
    field shows."""
    base = dict(
        h=0.1,
        eig=2.0,
        eig_ref=3.0,
        masked=4,
        in_view=5,
        masked_in_view=6,
        grad_norm=7.0,
        frontier_distance=8.0,
        compute_ms=9.0,
        occ_info=10.0,
        occ_ref=11.0,
        h_occ=12.0,
        occ_voxels=13,
        occ_visible=14,
        occ_ms=15.0,
    )
    base.update(kw)
    return PerceptionInfo(**base)


def test_log_has_every_field_a_step_without_the_row_logs():
    """The controller logs NaN under these names when the row is off; with the row on the
    same names must carry the row's values (a renamed key leaves a NaN column in
    results.jsonl, and the reports read these columns)."""
    log = _info().log()
    assert set(_NAN_PERCEPTION) <= set(log)
    expected = {
        "masked": 4,
        "h_p": 0.1,
        "eig": 2.0,
        "eig_ref": 3.0,
        "in_view": 5,
        "perception_ms": 9.0,
        "occ_info": 10.0,
        "occ_ref": 11.0,
        "h_occ": 12.0,
        "occ_voxels": 13,
        "occ_visible": 14,
        "occ_ms": 15.0,
    }
    assert log == expected


def test_threshold_of_each_mode(robot):
    """``I_c``: the absolute mode's constant; every other mode κ·I_ref once I_ref is set and
    NaN before; reset forgets I_ref."""
    absolute = PerceptionBarrier(robot, info_threshold_mode="absolute", info_threshold=0.7)
    assert absolute.threshold() == 0.7
    absolute.reference = 5.0  # the absolute mode ignores a reference
    assert absolute.threshold() == 0.7
    for mode in THRESHOLD_MODES:
        if mode == "absolute":
            continue
        row = PerceptionBarrier(robot, info_threshold_mode=mode, info_ratio=0.6)
        assert np.isnan(row.threshold()), mode
        row.reference = 4.0
        assert row.threshold() == pytest.approx(0.6 * 4.0), mode
        row.reset()
        assert row.reference is None and np.isnan(row.threshold()), mode


def test_one_soft_row(robot, shelf_map):
    """``n_rows`` is the number of rows the row really gives (the filter sizes the soft
    block and its padding from it)."""
    world = MapView(shelf_map, prior_of(*spread_prior(len(shelf_map))))
    row = PerceptionBarrier(robot, PerceptionConfig(precision="float64"))
    cons, _ = row.rows(_ctx(robot, robot.configuration("home"), world))
    assert isinstance(cons, Constraint)
    assert row.n_rows() == cons.m == 1


def test_json_lists_of_a_spec_become_the_config_tuples(robot):
    """A spec read from JSON carries lists; the config's tuple fields get tuples, the
    scalars stay as given."""
    row = PerceptionBarrier(robot, resolution=[48, 36], info_ratio=0.5)
    assert row.config.resolution == (48, 36)
    assert isinstance(row.config.resolution, tuple)
    assert row.config.info_ratio == 0.5


def test_joint_differences_hold_the_steps_occlusion(robot, shelf_map):
    """The ``"fd"`` gradient re-evaluates ``I_occ`` at shifted poses with this step's
    occlusion held: at the same pose the held value is the step's value, and with every
    voxel held occluded it is zero, whatever the grid would say (a re-marched or dropped
    occlusion gives the unoccluded value instead)."""
    grid = _grid(robot)
    world = MapView(shelf_map, prior_of(*spread_prior(len(shelf_map))), occupancy=grid)
    row = _row(robot, occupancy_weight=0.5, gradient="fd")
    q = robot.configuration("home") + np.array([0.05, -0.05, 0.0, 0.1, 0.0, -0.1, 0.0])
    row.compute(_ctx(robot, q, world))
    robot.update(q)
    T = robot.camera_pose()
    occ = row.occupancy_info(T, grid)
    free = row.occupancy_info(T, None)  # no occlusion at all
    assert occ.value > 0.0
    assert row._occ_held(T, occ.occluded) == pytest.approx(occ.value, rel=1e-12)
    assert row._occ_held(T, np.ones_like(occ.occluded)) == 0.0
    assert free.value > 0.0
