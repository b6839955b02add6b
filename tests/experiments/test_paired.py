"""Paired runs of the shelf protocol: one goal plan, the same goals and frame budget for
both controllers, and the perception row only where frames are integrated."""

import itertools

import numpy as np
import pytest

from kinova_splat.experiments.shelf import GoalPlan, ShelfRun, plan_goals, quick_config


@pytest.fixture(scope="module")
def cfg():
    c = quick_config()
    c.heldout_views = 2
    return c


@pytest.fixture(scope="module")
def pair(cfg):
    plan = plan_goals("fisherrf", 0, cfg)
    runs = {}
    for name in ("safety_only", "splat_cbf"):
        r = ShelfRun("fisherrf", name, 0, cfg)
        row = r.run(plan=plan)
        runs[name] = (r, row)
    return plan, runs


def test_plan_is_deterministic_serialisable_and_cached(cfg, pair):
    plan, _ = pair
    assert plan_goals("fisherrf", 0, cfg) is plan  # cached per process
    back = GoalPlan.from_dict(plan.to_dict())
    assert back.n_goals == plan.n_goals == cfg.views_per_iteration * cfg.iterations
    for a, b in zip(itertools.chain(*plan.goals), itertools.chain(*back.goals)):
        np.testing.assert_array_equal(a, b)
    # a fresh planner (no cache) gives the same goals: the plan depends on (scene, selector,
    # seed, protocol) only, not on which controller asks
    fresh = ShelfRun("fisherrf", cfg.planner, 0, cfg).plan()
    for a, b in zip(itertools.chain(*plan.goals), itertools.chain(*fresh.goals)):
        np.testing.assert_allclose(a, b, atol=1e-12)


def test_goals_and_frame_budgets_are_equal_across_controllers(cfg, pair):
    plan, runs = pair
    (a, ra), (b, rb) = runs["safety_only"], runs["splat_cbf"]
    assert len(a.selected_poses) == len(b.selected_poses) == plan.n_goals
    for Ta, Tb in zip(a.selected_poses, b.selected_poses):
        np.testing.assert_array_equal(Ta, Tb)
    assert (
        ra["frames"] == rb["frames"] == cfg.n_start_views + plan.n_goals * (cfg.transit_frames + 1)
    )
    # every view motion integrates transit_frames + 1 frames, whatever happened on the way
    for run in (a, b):
        tags = [t for t, _ in run.frame_gains if t.startswith("view")]
        per_motion = {k: len(list(g)) for k, g in itertools.groupby(t.split("_")[0] for t in tags)}
        assert set(per_motion.values()) == {cfg.transit_frames + 1}, per_motion


def test_views_are_reached_by_both_controllers(pair, cfg):
    """Safety-Only reaches every view.  Splat-CBF may end one view motion short, and then
    only held by a named hard row (issue 27: where the goal view's threshold cannot be
    met short of the goal's fade radius the row, at its largest weight, pulls the camera
    sideways until unknown space holds it: on this pair view1.2 stalled 0.11 m from its
    goal, docs/protocol.md, "The soft row's two-cycle")."""
    _, runs = pair
    for _, row in runs.values():
        assert row["contacts"] == 0
    so = runs["safety_only"][1]
    assert so["views_reached"] == so["views_selected"] == cfg.views_per_iteration
    run, row = runs["splat_cbf"]
    assert row["views_reached"] >= row["views_selected"] - 1
    short = [
        list(g)
        for ph, g in itertools.groupby(run.steps, key=lambda s: s["phase"])
        if ph.startswith("view")
    ]
    short = [g for g in short if g[-1]["goal_error"] >= cfg.goal_tolerance]
    assert len(short) == row["views_selected"] - row["views_reached"]
    for g in short:  # held by a hard row at its end, not wandering off
        assert any(s["blocked_by"] for s in g[-cfg.stall_steps :]), g[-1]["phase"]


def test_perception_row_only_while_frames_are_integrated(pair):
    _, runs = pair
    run, _ = runs["splat_cbf"]
    task = [s for s in run.steps if s["phase"] == "task"]
    views = [s for s in run.steps if s["phase"].startswith("view")]
    assert task and views
    assert all(s["perceive"] == 0 and np.isnan(s["h_p"]) and s["delta_p"] == 0 for s in task)
    assert all(s["perceive"] == 1 and np.isfinite(s["h_p"]) for s in views)
    # Safety-Only has no perception row at all
    so, _ = runs["safety_only"]
    assert all("h_p" not in s for s in so.steps)


def test_the_slack_weight_varies_over_a_closed_loop_episode(pair):
    _, runs = pair
    run, row = runs["splat_cbf"]
    xi = np.array([s["xi"] for s in run.steps if s["perceive"]])
    d = np.array([s["frontier_distance"] for s in run.steps if s["perceive"]])
    assert xi.max() - xi.min() > 10.0, (xi.min(), xi.max())  # > 10 % of the range [1, 100]
    assert np.isfinite(d).any() and np.nanmax(d[np.isfinite(d)]) > 0.1  # frontier ahead
    # δ_p = 0 where the row does not conflict with the nominal (on this episode it never
    # needed the slack, max δ_p 1e-73, while h_p moved over its range); a conflict that does
    # (h_p < 0, δ_p > 0, λ_p = ξ δ_p) is tested in tests/cbf/test_splat_cbf.py
    delta = np.array([s["delta_p"] for s in run.steps if s["perceive"]])
    assert (delta < 1e-7).any() and np.all(delta >= 0.0)
    h_p = np.array([s["h_p"] for s in run.steps if s["perceive"]])
    assert np.all(np.isfinite(h_p)) and np.ptp(h_p) > 0.1, np.ptp(h_p)
