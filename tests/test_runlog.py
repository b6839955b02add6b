"""RunLog: validation and the .npz/.json round trip."""

from __future__ import annotations

import json

import numpy as np
import pytest

from kinova_splat.errors import ShapeError
from kinova_splat.runlog import FORMAT, RunLog, RunLogFormatError


def _log(T=5, nq=7):
    rng = np.random.default_rng(0)
    return RunLog(
        t=np.arange(T) * 0.02,
        q=rng.normal(size=(T, nq)),
        joint_names=[f"joint_{i + 1}" for i in range(nq)],
        active_links=["a", "b"],
        active=rng.random((T, 2)) > 0.5,
        nominal_path=rng.normal(size=(3, 3)),
        candidate_views=np.tile(np.eye(4), (2, 1, 1)),
        camera_K=np.eye(3),
        camera_size=[160, 120],
        meta={"scene": "shelf", "selector": "random"},
    )


@pytest.mark.parametrize("suffix", [".npz", ".json"])
def test_round_trip(tmp_path, suffix):
    log = _log()
    back = RunLog.load(log.save(tmp_path / f"run{suffix}"))
    np.testing.assert_array_equal(back.t, log.t)
    np.testing.assert_array_equal(back.q, log.q)
    np.testing.assert_array_equal(back.active, log.active)
    np.testing.assert_array_equal(back.candidate_views, log.candidate_views)
    assert back.joint_names == log.joint_names and back.active_links == ["a", "b"]
    assert back.meta == log.meta
    assert back.executed_path is None and back.selected_views is None
    assert back.active_at(2) == {"a": bool(log.active[2, 0]), "b": bool(log.active[2, 1])}


def test_minimal_json_written_by_hand(tmp_path):
    p = tmp_path / "run.json"
    p.write_text(json.dumps({"format": FORMAT, "t": [0, 0.5], "q": [[0] * 7, [0.1] * 7]}))
    log = RunLog.load(p)
    assert len(log) == 2 and log.duration == 0.5 and log.active_at(0) == {}


def test_validation():
    with pytest.raises(ShapeError, match="q"):
        RunLog(t=[0, 1], q=np.zeros((3, 7)))
    with pytest.raises(ShapeError, match="non-decreasing"):
        RunLog(t=[1, 0], q=np.zeros((2, 7)))
    with pytest.raises(ShapeError, match="together"):
        RunLog(t=[0], q=np.zeros((1, 7)), active=np.zeros((1, 1), bool))
    with pytest.raises(ShapeError, match="nominal_path"):
        RunLog(t=[0], q=np.zeros((1, 7)), nominal_path=np.zeros((4, 2)))


def test_bad_files(tmp_path):
    p = tmp_path / "run.json"
    p.write_text(json.dumps({"format": "other/2", "t": [0], "q": [[0]]}))
    with pytest.raises(RunLogFormatError, match="other/2"):
        RunLog.load(p)
    p.write_text("{not json")
    with pytest.raises(RunLogFormatError, match="cannot read"):
        RunLog.load(p)
    with pytest.raises(RunLogFormatError, match=r"\.npz or \.json"):
        RunLog.load(tmp_path / "run.csv")
    with pytest.raises(RunLogFormatError, match="cannot read"):
        RunLog.load(tmp_path / "missing.npz")
