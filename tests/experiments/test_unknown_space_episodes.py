"""Unknown space is an obstacle: filtered episodes over the online map on the test scenes.

Each episode builds its map only from its own wrist frames (three derived start views,
then one frame every 25 control steps) and drives the camera toward a goal inside,
behind or through a scene geom (:mod:`kinova_splat.experiments.episodes`).  With the
``unknown_space`` row the arm must never touch the scene and every hard barrier must stay
``h ≥ −1e-6``, at today's speed (0.3 of the joint-velocity limits) and at full speed; the
same episodes without the row must collide in most of them (so the test can fail).

``KINOVA_SPLAT_EPISODES`` sets the episodes per scene (default 1: 5 episodes per setting
in CI, about 2 minutes each; ≥ 100 per setting is ``KINOVA_SPLAT_EPISODES=20``, about
40 minutes per setting on one core).
"""

import os

import numpy as np
import pytest

from kinova_splat.cbf import BarrierSpec
from kinova_splat.experiments.episodes import hard_specs, run_episodes
from kinova_splat.sim.shelf_env import SCENES_DIR

SCENES = sorted((SCENES_DIR / "test").glob("*.xml"))
N = int(os.environ.get("KINOVA_SPLAT_EPISODES", "1"))
TOL = 1e-6


def _with_unknown_space() -> list[BarrierSpec]:
    return hard_specs() + [BarrierSpec("unknown_space")]


def _unsafe(rows: list[dict]) -> list[tuple]:
    out = []
    for r in rows:
        h = {k: v for k, v in r.items() if k.startswith("min_h_")}
        if r["contact_steps"] or min(h.values()) < -TOL:
            out.append((r["scene"], r["seed"], r["contact_steps"], min(h, key=h.get)))
    return out


@pytest.mark.slow
@pytest.mark.parametrize("speed", [0.3, 1.0])
def test_no_contact_and_h_nonnegative_with_the_unknown_space_row(speed):
    res = run_episodes(SCENES, N, _with_unknown_space(), velocity_scale=speed)
    rows = res["episodes"]
    assert len(rows) == N * len(SCENES)
    bad = _unsafe(rows)
    h_min = min(r["min_h_unknown_space"] for r in rows)
    print(f"\n[speed {speed}] {len(bad)}/{len(rows)} unsafe, min h_unknown {h_min:.2e}")
    assert not bad, f"{len(bad)} unsafe episodes, e.g. {bad[:3]}"
    assert all(np.isfinite(r["min_h_unknown_space"]) for r in rows)


@pytest.mark.slow
def test_without_the_row_most_episodes_collide():
    res = run_episodes(SCENES, N, hard_specs(), velocity_scale=0.3)
    rows = res["episodes"]
    n_coll = sum(r["contact_steps_scene"] > 0 for r in rows)
    print(f"\n[row off] {n_coll}/{len(rows)} episodes touch the scene")
    assert n_coll > len(rows) / 2
