"""Benchmark harness behind ``kinova-splat bench SUITE``.

Each suite is one module ``kinova_splat/bench/<suite>.py`` exposing
``run(quick: bool = False) -> Suite``; adding a suite is one new file.  A suite collects
timed cases (:func:`time_call`) and ratios between cases measured in the same run.
The JSON written by ``--json PATH`` has the shape::

    {"suite": str,
     "results": [{"name": str, "params": {...}, "median_ms": float, "p90_ms": float, "n": int}],
     "ratios": {name: float}}

A suite may also register figures (``Suite.figures``: name → a function that writes a PNG
to the path it is given); with ``--json PATH`` they are written beside it, as
``<PATH stem>_<name>.png``.
"""

from __future__ import annotations

import importlib
import json
import pkgutil
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from kinova_splat.errors import UnknownNameError


@dataclass
class Result:
    name: str
    params: dict
    median_ms: float
    p90_ms: float
    n: int
    extra: dict = field(default_factory=dict)  # anything else worth reporting (not timed)


@dataclass
class Suite:
    suite: str
    results: list[Result] = field(default_factory=list)
    ratios: dict[str, float] = field(default_factory=dict)
    figures: dict[str, Callable[[Path], None]] = field(default_factory=dict)

    def get(self, name: str, **params) -> Result:
        for r in self.results:
            if r.name == name and all(r.params.get(k) == v for k, v in params.items()):
                return r
        raise UnknownNameError(f"no result {name} {params} in suite {self.suite}")

    def to_json(self) -> dict:
        return {
            "suite": self.suite,
            "results": [
                {k: v for k, v in asdict(r).items() if k != "extra" or v} for r in self.results
            ],
            "ratios": self.ratios,
        }

    def table(self) -> str:
        """A readable plain-text table of the results and ratios."""
        rows = [("name", "params", "median_ms", "p90_ms", "n")]
        for r in self.results:
            p = " ".join(f"{k}={v}" for k, v in r.params.items())
            rows.append((r.name, p, f"{r.median_ms:.4f}", f"{r.p90_ms:.4f}", str(r.n)))
        widths = [max(len(row[i]) for row in rows) for i in range(5)]
        lines = [f"suite: {self.suite}"]
        for i, row in enumerate(rows):
            lines.append("  ".join(c.ljust(w) for c, w in zip(row, widths)))
            if i == 0:
                lines.append("  ".join("-" * w for w in widths))
        for k, v in self.ratios.items():
            lines.append(f"ratio {k} = {v:.2f}")
        return "\n".join(lines)


def time_call(
    fn: Callable[[int], object], n: int, warmup: int = 5, name: str = "", params: dict | None = None
) -> Result:
    """Time ``fn(i)`` for ``i`` in ``range(n)`` after ``warmup`` untimed calls.

    ``fn`` receives the iteration index so it can cycle through seeded states.
    """
    for i in range(warmup):
        fn(i)
    times = np.empty(n)
    for i in range(n):
        t0 = time.perf_counter()
        fn(i)
        times[i] = time.perf_counter() - t0
    ms = times * 1e3
    return Result(name, dict(params or {}), float(np.median(ms)), float(np.percentile(ms, 90)), n)


def available_suites() -> list[str]:
    pkg = Path(__file__).parent
    return sorted(m.name for m in pkgutil.iter_modules([str(pkg)]) if not m.name.startswith("_"))


def run_suite(name: str, quick: bool = False, json_path: str | None = None) -> Suite:
    """Run the suite ``name``, print its table, optionally write its JSON."""
    if name not in available_suites():
        raise UnknownNameError(f"unknown bench suite {name!r}; available: {available_suites()}")
    mod = importlib.import_module(f"kinova_splat.bench.{name}")
    suite: Suite = mod.run(quick=quick)
    print(suite.table())
    if json_path:
        Path(json_path).parent.mkdir(parents=True, exist_ok=True)
        Path(json_path).write_text(json.dumps(suite.to_json(), indent=2))
        for fig, write in suite.figures.items():
            out = Path(json_path).with_name(f"{Path(json_path).stem}_{fig}.png")
            write(out)
            print(f"figure {fig}: {out}")
    return suite
