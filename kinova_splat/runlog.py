"""`RunLog`: what one run of the arm leaves behind for playback and reports.

A run log is a time series of joint positions plus optional annotations.  It is
stored as NumPy ``.npz`` (compact, exact) or ``.json`` (readable); both hold the
same keys:

====================  ===========  =====================================================
key                   shape        meaning
====================  ===========  =====================================================
``format``            str          ``"kinova_splat.runlog/1"`` (checked on load)
``t``                 [T]          time stamps [s], non-decreasing
``q``                 [T, nq]      measured joint positions [rad]
``joint_names``       [nq] str     optional; checked against the robot on playback
``active_links``      [L] str      optional link names for ``active``
``active``            [T, L] bool  optional; True where a hard barrier row of that
                                   link is active at step t (drawn as a red link)
``nominal_path``      [M, 3]       optional planned path of the camera (or tool) [m]
``executed_path``     [K, 3]       optional executed path [m]; when absent, viewers
                                   use the camera positions of ``q``
``candidate_views``   [C, 4, 4]    optional candidate camera poses (world-from-camera,
                                   OpenCV axes)
``selected_views``    [S, 4, 4]    optional selected camera poses
``camera_K``          [3, 3]       optional intrinsics of those views
``camera_size``       [2]          optional (width, height) [pixels] of those views
``meta``              dict         optional free-form metadata (JSON-serialisable;
                                   stored as a JSON string in ``.npz``)
====================  ===========  =====================================================

>>> import numpy as np
>>> log = RunLog(t=np.arange(3) * 0.02, q=np.zeros((3, 7)))
>>> log.duration
0.04
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from kinova_splat._validate import as_array
from kinova_splat.errors import KinovaSplatError, ShapeError

FORMAT = "kinova_splat.runlog/1"


class RunLogFormatError(KinovaSplatError, ValueError):
    """A run-log file is unreadable, of another format, or lacks ``t``/``q``."""


_OPTIONAL_ARRAYS = {
    "nominal_path": (None, 3),
    "executed_path": (None, 3),
    "candidate_views": (None, 4, 4),
    "selected_views": (None, 4, 4),
    "camera_K": (3, 3),
    "camera_size": (2,),
}


@dataclass(eq=False)
class RunLog:
    """A time series of joint positions with optional annotations (see the module docstring)."""

    t: np.ndarray  # [T] s
    q: np.ndarray  # [T, nq] rad
    joint_names: list[str] | None = None
    active_links: list[str] | None = None
    active: np.ndarray | None = None  # [T, L] bool
    nominal_path: np.ndarray | None = None  # [M, 3] m
    executed_path: np.ndarray | None = None  # [K, 3] m
    candidate_views: np.ndarray | None = None  # [C, 4, 4]
    selected_views: np.ndarray | None = None  # [S, 4, 4]
    camera_K: np.ndarray | None = None  # [3, 3]
    camera_size: np.ndarray | None = None  # [2] (width, height)
    meta: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.t = as_array("t", self.t, (None,))
        T = len(self.t)
        if T == 0:
            raise ShapeError("t: a run log needs at least one step")
        if np.any(np.diff(self.t) < 0):
            raise ShapeError("t: time stamps must be non-decreasing")
        self.q = as_array("q", self.q, (T, None))
        if self.joint_names is not None:
            self.joint_names = [str(n) for n in self.joint_names]
            if len(self.joint_names) != self.q.shape[1]:
                raise ShapeError(
                    f"joint_names: {len(self.joint_names)} names for {self.q.shape[1]} joints"
                )
        if (self.active is None) != (self.active_links is None):
            raise ShapeError("active and active_links must be given together")
        if self.active is not None:
            self.active_links = [str(n) for n in (self.active_links or [])]
            self.active = as_array("active", self.active, (T, len(self.active_links)), dtype=bool)
        for name, shape in _OPTIONAL_ARRAYS.items():
            v = getattr(self, name)
            if v is not None:
                setattr(self, name, as_array(name, v, shape))
        self.meta = dict(self.meta or {})

    def __len__(self) -> int:
        return len(self.t)

    @property
    def duration(self) -> float:
        """``t[-1] - t[0]`` in s."""
        return float(self.t[-1] - self.t[0])

    def active_at(self, k: int) -> dict[str, bool]:
        """``{link: active}`` at step ``k`` (empty when the log has no ``active``)."""
        if self.active is None:
            return {}
        return {n: bool(a) for n, a in zip(self.active_links or [], self.active[k])}

    # ------------------------------------------------------------------ I/O
    def _fields(self) -> dict:
        out = {"format": FORMAT, "t": self.t, "q": self.q}
        for name in ("joint_names", "active_links", "active", *_OPTIONAL_ARRAYS):
            v = getattr(self, name)
            if v is not None:
                out[name] = v
        if self.meta:
            out["meta"] = self.meta
        return out

    def save(self, path: str | Path) -> Path:
        """Write ``path`` (``.npz`` or ``.json``, by suffix); returns the path."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        data = self._fields()
        if path.suffix == ".json":
            plain = {k: (v.tolist() if isinstance(v, np.ndarray) else v) for k, v in data.items()}
            path.write_text(json.dumps(plain))
        elif path.suffix == ".npz":
            if "meta" in data:
                data["meta"] = json.dumps(data["meta"])
            arrays = {k: np.asarray(v) for k, v in data.items()}
            with open(path, "wb") as f:
                np.savez_compressed(f, **arrays)  # type: ignore[arg-type]
        else:
            raise RunLogFormatError(f"{path}: run logs are .npz or .json")
        return path

    @classmethod
    def load(cls, path: str | Path) -> RunLog:
        """Read a run log written by :meth:`save` (or by anything following the format)."""
        path = Path(path)
        try:
            if path.suffix == ".json":
                raw = json.loads(path.read_text())
            elif path.suffix == ".npz":
                with np.load(path, allow_pickle=False) as z:
                    raw = {k: z[k] for k in z.files}
                raw = {k: (v.item() if v.ndim == 0 else v) for k, v in raw.items()}
                if "meta" in raw:
                    raw["meta"] = json.loads(raw["meta"])
                for k in ("joint_names", "active_links"):
                    if k in raw:
                        raw[k] = [str(s) for s in raw[k]]
            else:
                raise RunLogFormatError(f"{path}: run logs are .npz or .json")
        except (OSError, ValueError) as exc:
            if isinstance(exc, RunLogFormatError):
                raise
            raise RunLogFormatError(f"cannot read run log {path}: {exc}") from exc
        if not isinstance(raw, dict) or raw.get("format") != FORMAT:
            got = raw.get("format") if isinstance(raw, dict) else type(raw).__name__
            raise RunLogFormatError(f"{path}: format {got!r}, expected {FORMAT!r}")
        missing = [k for k in ("t", "q") if k not in raw]
        if missing:
            raise RunLogFormatError(f"{path}: missing {missing}")
        known = {"t", "q", "joint_names", "active_links", "active", "meta", *_OPTIONAL_ARRAYS}
        return cls(**{k: v for k, v in raw.items() if k in known})
