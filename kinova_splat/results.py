"""``results.jsonl``: one JSON row per finished run, appended and flushed at once.

Written by the experiment runners, read by the reports and the viewer (so neither of
those imports the other).
"""

from __future__ import annotations

import json
import math
from pathlib import Path


def _clean(v):
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v


def append_result(path: Path, row: dict) -> None:
    """Append one JSON row and flush it to disk."""
    with open(path, "a") as f:
        f.write(json.dumps({k: _clean(v) for k, v in row.items()}) + "\n")
        f.flush()


def load_results(path: str | Path) -> list[dict]:
    """Rows of a ``results.jsonl`` (a truncated last line is ignored)."""
    rows: list[dict] = []
    p = Path(path)
    if not p.exists():
        return rows
    for line in p.read_text().splitlines():
        line = line.strip()
        if not line:
            continue
        try:
            rows.append(json.loads(line))
        except json.JSONDecodeError:
            continue  # an interrupted write; the run is redone on --resume
    return rows
