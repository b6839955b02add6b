"""Candidate views with a feasible filtered approach (shelf protocol, unknown-space row on):
every candidate is in known-free space, and the simulated, filtered motion reaches it."""

import copy

import numpy as np
import pytest

from kinova_splat.cbf.interface import StepContext
from kinova_splat.cbf.registry import BarrierSpec
from kinova_splat.experiments.shelf import (
    ShelfRun,
    derived_start_views,
    generate_candidates,
    plan_goals,
    quick_config,
)

pytestmark = pytest.mark.slow


@pytest.mark.parametrize("scene", ["scenes/shelf.xml", "scenes/test/pillar.xml"])
def test_rollout_candidates_are_known_free_and_reached(scene):
    cfg = quick_config(scene)
    run = ShelfRun("random", "safety_only", 0, cfg)
    env = run.env
    for q0 in derived_start_views(env, cfg):
        env.reset(q0)
        run.mark_start_volume()
        run.capture("start")
    env.reset("home")
    run.mark_start_volume()
    q_now = env.q_ref.copy()
    cands = generate_candidates(
        env, run.ctrl, np.random.default_rng(0), cfg, q_now, rollout=run._rollout()
    )
    assert len(cands) >= cfg.views_per_iteration
    unknown = run.ctrl.barrier("unknown_space")
    for c in cands:
        assert c.info["known"]
        h = unknown.compute(StepContext.at(run.robot, c.q, world=run.ctrl.world)).live_h()
        assert h.min() > 0.0
    # the same candidates without the rollout: none is in known-free space (the reason for it)
    plain = generate_candidates(env, run.ctrl, np.random.default_rng(0), cfg, q_now)
    assert not any(c.info["known"] for c in plain)
    # the filtered motion in the simulator reaches (nearly) every one of them
    reached = 0
    for c in cands[: cfg.views_per_iteration]:
        env.reset(q_now)
        reached += run.move_to(c.camera.T_world_cam, "view1.0")
    assert reached == cfg.views_per_iteration
    assert run.contact_steps == 0


def test_candidate_region_from_the_scene_site_or_its_geometry():
    import mujoco

    from kinova_splat.experiments.region import REGION_RADIUS, candidate_region
    from kinova_splat.sim.shelf_env import ShelfEnv

    shelf = ShelfEnv("scenes/shelf.xml", width=80, height=60)
    lo, hi = candidate_region(shelf)  # the shelf declares a view_region box site
    np.testing.assert_allclose(lo, [0.62, -0.38, 0.12], atol=1e-9)
    np.testing.assert_allclose(hi, [0.88, 0.38, 0.92], atol=1e-9)
    env = ShelfEnv("scenes/test/corner.xml", width=80, height=60)  # no site: its geometry
    assert mujoco.mj_name2id(env.model, mujoco.mjtObj.mjOBJ_SITE, "view_region") < 0
    lo, hi = candidate_region(env)
    t = env.target
    assert np.all(lo <= t) and np.all(t <= hi)
    assert np.all(lo >= t - REGION_RADIUS - 1e-9) and np.all(hi <= t + REGION_RADIUS + 1e-9)
    # every geom point sampled inside the clipped cube near the target lies in the region
    m, d = env.model, env.data
    mujoco.mj_kinematics(m, d)
    near = [
        d.geom_xpos[g]
        for g in env.scene_geoms
        if m.geom_type[g] != mujoco.mjtGeom.mjGEOM_PLANE
        and np.all(np.abs(d.geom_xpos[g] - t) <= REGION_RADIUS)
    ]
    assert near and all(np.all(p >= lo - 1e-9) and np.all(p <= hi + 1e-9) for p in near)


@pytest.mark.parametrize("scene", ["scenes/shelf.xml", "scenes/test/corner.xml"])
def test_task_pose_looks_at_the_target_from_the_robot_side(scene):
    from kinova_splat.experiments.shelf import task_pose
    from kinova_splat.sim.shelf_env import ShelfEnv

    env = ShelfEnv(scene, width=80, height=60)
    T = task_pose(env, 0.3)
    eye, target = T[:3, 3], np.asarray(env.target)
    axis = (target - eye) / np.linalg.norm(target - eye)
    np.testing.assert_allclose(T[:3, 2], axis, atol=1e-9)  # optical axis on the target
    off = eye - target
    assert np.hypot(off[0], off[1]) == pytest.approx(0.3) and off[2] == pytest.approx(0.05)
    base = env.robot.T_world_base[:3, 3]
    assert np.linalg.norm(eye[:2] - base[:2]) < np.linalg.norm(target[:2] - base[:2])


def test_start_views_around_the_robot_open_a_cramped_scene():
    """On test/side_wall the capsule start views (``start_view_shell = 0``) see nothing
    beside the links, so under the composite unknown-space row no filtered approach leaves
    the start pose from ``home``: the plan keeps no candidate, the run selects no view and
    its row says so (``candidates_kept``).  Without the unknown-space row the same sampling
    keeps candidates: it is that row, not the sampling, that holds the arm.  The default
    row (each sphere's three nearest cubes, not the soft-min over every cube near it) lets
    the arm move in the thin known-free space the capsule views and its own body opened,
    and it reaches its views without contact.  With the protocol's start views around the
    robot (the default ``start_view_shell``) the plan keeps candidates in known-free space
    and the run reaches its views (all but one in the quick budget, none held) without
    contact."""
    capsule = quick_config("scenes/test/side_wall.xml")
    capsule.heldout_views = 1
    capsule.start_view_shell, capsule.start_view_candidates = 0.0, 0
    nearest = plan_goals("random", 0, capsule)
    assert nearest.n_goals == capsule.views_per_iteration
    row = ShelfRun("random", "safety_only", 0, capsule).run(plan=nearest)
    assert row["views_reached"] == row["views_selected"] == capsule.views_per_iteration
    assert row["contacts"] == 0
    capsule = copy.deepcopy(capsule)
    capsule.barriers = {
        k: [
            BarrierSpec(b.name, {"mode": "composite"}) if b.name == "unknown_space" else b
            for b in v
        ]
        for k, v in capsule.barriers.items()
    }
    plan = plan_goals("random", 0, capsule)
    assert plan.n_goals == 0 and [len(c) for c in plan.candidates] == [0]
    row = ShelfRun("random", "safety_only", 0, capsule).run(plan=plan)
    assert row["views_selected"] == 0 and row["candidates_kept"] == 0
    assert row["contacts"] == 0
    free = quick_config("scenes/test/side_wall.xml")
    free.heldout_views = 1
    free.start_view_shell, free.start_view_candidates = 0.0, 0
    free.barriers = {
        k: [b for b in v if b.name != "unknown_space"] for k, v in free.barriers.items()
    }
    assert len(plan_goals("random", 0, free).candidates[0]) > 0

    cfg = quick_config("scenes/test/side_wall.xml")
    cfg.heldout_views = 1
    assert cfg.start_view_shell > 0
    plan = plan_goals("random", 0, cfg)
    assert plan.n_goals == cfg.views_per_iteration and plan.unseen == 0
    row = ShelfRun("random", "safety_only", 0, cfg).run(plan=plan)
    assert row["candidates_kept"] >= cfg.views_per_iteration
    # no motion is held: at the protocol's filter (no command-rate weight) the third view
    # ends 7 cm short at the end of the quick budget, still moving (no motion stalled)
    assert row["views_selected"] == cfg.views_per_iteration
    assert row["views_reached"] >= cfg.views_per_iteration - 1
    assert row["stalled_motions"] == 0
    assert row["contacts"] == 0
