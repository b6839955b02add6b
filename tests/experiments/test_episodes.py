"""Test scenes, derived start views and the online-map episode harness (fast checks).

The baseline measurement itself (≥ 100 episodes) is a batch run
(``python -m kinova_splat.experiments.episodes scenes/test/*.xml``), not a test.
"""

from pathlib import Path

import numpy as np
import pytest

from kinova_splat.cbf import Barrier, BarrierSpec, BarrierValue
from kinova_splat.cbf.registry import register_barrier
from kinova_splat.experiments.episodes import (
    GOAL_KINDS,
    episode_targets,
    hard_specs,
    run_episode,
    summarize,
)
from kinova_splat.experiments.evaluation import true_clearance
from kinova_splat.experiments.start_views import (
    StartViewInfo,
    frame_coverage,
    make_grid,
    roi_mask,
    shoulder_point,
    start_views,
)
from kinova_splat.sim.shelf_env import SCENES_DIR, ShelfEnv

TEST_SCENES = sorted((SCENES_DIR / "test").glob("*.xml"))


@pytest.fixture(scope="module")
def pillar():
    e = ShelfEnv(SCENES_DIR / "test" / "pillar.xml", width=80, height=60)
    yield e
    e.close()


def test_there_are_several_test_scenes():
    assert len(TEST_SCENES) >= 4
    assert not any(p.name == "shelf.xml" for p in TEST_SCENES)


@pytest.mark.parametrize("path", TEST_SCENES, ids=lambda p: p.stem)
def test_scene_loads_renders_and_home_is_free(path: Path):
    env = ShelfEnv(path, width=80, height=60)
    try:
        env.reset("home")
        assert env.contacts() == []
        assert true_clearance(env) > 0.05
        frame = env.render_rgbd()
        assert frame.rgb.shape == (60, 80, 3)
        assert (frame.depth > 0).mean() > 0.2  # the wrist camera sees the scene
        # a floor plane, more than a floor, and a target in front of the robot within reach
        m = env.model
        types = m.geom_type[env.scene_geoms]
        assert (types == 0).sum() == 1 and len(env.scene_geoms) >= 4  # mjGEOM_PLANE = 0
        t_base = np.linalg.solve(env.robot.T_world_base, np.r_[env.target, 1.0])[:3]
        assert t_base[0] > 0.3
        assert np.linalg.norm(env.target - shoulder_point(env)) < 0.85
    finally:
        env.close()


def test_start_views_are_free_and_observe_the_space_before_the_target(pillar):
    env = pillar
    info = StartViewInfo()
    qs = start_views(env, n=3, n_candidates=16, info=info)
    assert 1 <= len(qs) <= 3
    grid = make_grid(env)
    roi = roi_mask(grid, env)
    covered = np.zeros(grid.shape, dtype=bool)
    for q in qs:
        env.reset(q)
        assert env.contacts() == []
        assert true_clearance(env) >= 0.02
        covered |= frame_coverage(env, q, grid, 80, 60)
    # the views see a good part of the capsule between the shoulder and the target (free
    # evidence is conservative near depth edges and the image border: projective carving,
    # kinova_splat/splat/mapping/occupancy.py; three 80x60 views covered 22 % of it) ...
    assert (covered & roi).sum() > 0.15 * roi.sum()
    assert (covered & roi).sum() == info.covered_roi
    # ... including its middle, half-way from the shoulder to the target
    mid = 0.5 * (shoulder_point(env) + env.target)
    near_mid = np.linalg.norm(grid.centers(np.argwhere(covered)) - mid, axis=1) < 0.1
    assert near_mid.any()
    assert info.gains == sorted(info.gains, reverse=True)  # greedy: gains do not grow
    assert np.allclose(start_views(env, n=3, n_candidates=16)[0], qs[0])  # seeded


def test_start_views_around_the_robot_see_beside_its_links():
    """test/side_wall boxes the arm in: of the capsule rule's 40 poses two are kept and the
    space beside the links stays unseen.  With the shell around the robot (``robot_shell``:
    in the ROI and a share of the look-at points there) and more draws in a cramped scene
    (``max_candidates``) the rule keeps more views, still free, and they see a quarter of
    that shell or more; the capsule's ROI is kept."""
    env = ShelfEnv(SCENES_DIR / "test" / "side_wall.xml", width=80, height=60)
    try:
        grid = make_grid(env)
        capsule = roi_mask(grid, env)
        both = roi_mask(grid, env, robot_shell=0.15)
        shell = both & ~capsule
        assert np.all(both >= capsule) and shell.sum() > 0.1 * capsule.sum()

        def seen(**kw):
            info = StartViewInfo()
            qs = start_views(env, n=6, info=info, **kw)
            covered = np.zeros(grid.shape, dtype=bool)
            for q in qs:
                env.reset(q)
                assert env.contacts() == [] and true_clearance(env) >= 0.06
                covered |= frame_coverage(env, q, grid, 80, 60)
            return info, int((covered & shell).sum())

        plain, plain_shell = seen()
        wide, wide_shell = seen(robot_shell=0.15, max_candidates=200)
        assert plain.tried == 40 and len(plain.candidates) < 12  # 2n: more are drawn
        assert 40 < wide.tried <= 200 and len(wide.candidates) > len(plain.candidates)
        # measured: 10 and 733 of 2102 shell voxels (21 without the look-at points there)
        assert plain_shell < 0.05 * shell.sum() < 0.25 * shell.sum() < wide_shell
        assert wide.roi_voxels == int(both.sum())
    finally:
        env.close()


def test_episode_targets_are_seeded_reachable_and_of_every_kind(pillar):
    env = pillar
    goals = episode_targets(env, 9, np.random.default_rng(3))
    again = episode_targets(env, 9, np.random.default_rng(3))
    assert all(np.array_equal(a.point, b.point) for a, b in zip(goals, again))
    assert [g.kind for g in goals] == list(GOAL_KINDS) * 3
    s = shoulder_point(env)
    names = {env.model.geom(int(i)).name for i in env.scene_geoms}
    for g in goals:
        assert 0.25 <= np.linalg.norm(g.point - s) <= 0.9
        assert g.point[0] > 0.15 and g.geom in names


def test_run_episode_schema_and_a_free_goal_is_reached(pillar):
    env = pillar
    specs = hard_specs()
    home = env.robot.configuration("home")
    cam = env.robot.camera_pose(home)[:3, 3]
    free_goal = cam + np.array([-0.05, 0.0, 0.10])  # above and behind the camera: free
    views = [home]
    rows = []
    for seed in (0, 1):
        r = run_episode(env, specs, free_goal, seed, start_views=views, steps=150, capture_every=40)
        rows.append({"scene": "pillar", "goal_kind": "free", "goal_geom": "", **r})
        assert r["reached"] and r["steps"] < 150
        assert r["contact_steps"] == 0 and r["contact_geoms"] == ""
        assert r["min_clearance"] > 0.0
        assert r["frames"] == 1 + (r["steps"] - 1) // 40
        assert r["blocked_steps"] == 0 and r["fallback_steps"] == 0
        for name in ("joint_limits", "self_collision", "singularity", "environment"):
            assert np.isfinite(r[f"min_h_{name}"]) and r[f"min_h_{name}"] >= -1e-6
        assert r["wall_s"] > 0 and r["gaussians"] > 0
    # a goal inside the bench: the arm stops at the map, the episode runs to its cap
    bench = np.array([0.72, 0.0, 0.2])
    r = run_episode(env, specs, bench, 2, start_views=views, steps=60, capture_every=30)
    assert not r["reached"] and r["steps"] == 60 and r["frames"] == 2
    s = summarize(rows)["pillar"]
    assert s["episodes"] == 2 and s["episodes_with_contact"] == 0 and s["reached"] == 2


@register_barrier("episodes_test_jam")
class Jam(Barrier):
    """One row ``0 · u ≥ −γh − L_f h > 0`` with ``h > 0`` (a drift ``L_f h = −1``): every QP
    is infeasible inside the safe set, with no buffer to drop, so the filter brakes
    (``u = 0``) at every step."""

    def __init__(self, robot, label=None):
        super().__init__(label=label)
        self.nu = robot.nu

    def n_rows(self):
        return 1

    def compute(self, ctx):
        return BarrierValue(np.array([0.001]), np.zeros((1, self.nu)), drift=np.array([-1.0]))


def test_a_braking_stall_is_counted_without_solving_it_and_counts_the_same(pillar):
    env = pillar
    home = env.robot.configuration("home")
    goal = env.robot.camera_pose(home)[:3, 3] + np.array([-0.05, 0.0, 0.10])
    specs = [BarrierSpec("joint_limits"), BarrierSpec("episodes_test_jam")]
    kw = dict(
        start_views=[home], steps=60, capture_every=25, start_noise=0.0,
        filter_overrides={"max_iter": 20},
    )  # fmt: skip
    fast = run_episode(env, specs, goal, 0, **kw)
    slow = run_episode(env, specs, goal, 0, stall_steps=0, **kw)
    # solved: steps 1-2, 26-27, 51-52 (two brakes prove the stall; a capture ends it)
    assert fast["skipped_steps"] == 54 and slow["skipped_steps"] == 0
    for r in (fast, slow):
        assert r["steps"] == 60 and r["fallback_steps"] == 60 and r["blocked_steps"] == 60
        assert r["frames"] == 3 and r["contact_steps"] == 0 and not r["reached"]
    assert fast["min_clearance"] == pytest.approx(slow["min_clearance"], abs=1e-3)


def test_the_protocol_filter_flag_passes_the_shelf_filter(monkeypatch):
    """``--protocol-filter``: the suites run the shelf protocol's filter (its fields that
    differ from FilterConfig's defaults, the speed left to --velocity-scale); without it
    FilterConfig's defaults."""
    import kinova_splat.experiments.episodes as ep
    from kinova_splat.cbf.filter import FilterConfig
    from kinova_splat.experiments.shelf import ShelfConfig

    over = ep.protocol_filter_overrides()
    proto = ShelfConfig().filter
    assert over and "velocity_scale" not in over
    for k, v in over.items():
        assert getattr(proto, k) == v != getattr(FilterConfig(), k)
    from dataclasses import replace

    assert replace(FilterConfig(), **over) == replace(proto, velocity_scale=1.0)
    seen = []

    def fake(scenes, n, specs, **kw):
        seen.append(kw.get("filter_overrides"))
        return {"summary": []}

    monkeypatch.setattr(ep, "run_episodes", fake)
    monkeypatch.setattr(ep, "format_table", lambda s: "")
    ep.main(["x.xml", "--n", "1", "--protocol-filter"])
    ep.main(["x.xml", "--n", "1"])
    assert seen == [over, None]
