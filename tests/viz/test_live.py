"""LiveRunViewer: a fake run's events reach a real meshcat server (checked via the static page)."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from kinova_splat.cbf import FilterResult
from kinova_splat.sim.ground_truth import sample_scene_gaussians
from kinova_splat.viz.live import LIGHT_COLOR, LiveRunViewer

ROOT = "/meshcat/kinova_splat"
RED = [0.9, 0.1, 0.1]


@pytest.fixture(scope="module")
def own_env():
    from kinova_splat.sim.shelf_env import ShelfEnv

    e = ShelfEnv(width=32, height=24)
    yield e
    e.close()


def _result(names, active, n_soft=1, values=None):
    m = len(names)
    return FilterResult(
        u=np.zeros(7),
        slack=np.zeros(n_soft),
        multipliers=np.zeros(m),
        box_multipliers=np.zeros(7 + n_soft),
        names=tuple(names),
        active=tuple(active),
        h=np.ones(m),
        h_min=1.0,
        xi=1.0,
        solve_ms=0.1,
        step_ms=0.2,
        status="solved",
        iterations=3,
        fallback=False,
        values=values or {},
    )


def _fake_run(env, nearest_sphere=None):
    """What LiveRunViewer reads of a ShelfRun (env, robot), and the per-barrier values a
    filter result carries (``values``: the environment barrier's diagnostics)."""
    values = {}
    if nearest_sphere is not None:
        smin = np.full(len(env.robot.spheres.link), np.inf)
        smin[nearest_sphere] = 0.02
        smin[0] = 0.3  # finite but farther
        values["environment"] = SimpleNamespace(info=SimpleNamespace(per_sphere_min=smin))
    return SimpleNamespace(env=env, robot=env.robot, values=values)


def _colours(cmds):
    """The last colour sent to each link."""
    return {
        c["path"].split("/")[4]: c["value"][:3]
        for c in cmds
        if c["type"] == "set_property" and c["property"] == "color" and "/robot/" in c["path"]
    }


NAMES = (
    "joint_upper[joint_2]",
    "self[base_link_c0|bracelet_link_c0]",
    "singularity[0]",
    "environment",
    "perception",  # the soft row (last: one slack)
)


def test_live_viewer_draws_a_run(own_env, meshcat_commands):
    env, robot = own_env, own_env.robot
    forearm = robot.spheres.link.index("forearm_link")
    run = _fake_run(env, nearest_sphere=forearm)
    gmap = sample_scene_gaussians(env.model, env.scene_geoms, density=300)
    home, retract = robot.configuration("home"), robot.configuration("retract")
    with LiveRunViewer(step_every=3, max_points=400) as live:
        assert live.url.startswith("http://127.0.0.1:")
        live.notify(run, "map", gmap=gmap, frame=None, tag="start")
        cams = [env.look_at_camera([0.3, 0.3, 0.8], env.target), env.wrist_camera()]
        live.notify(run, "views", candidates=[SimpleNamespace(camera=c) for c in cams], picks=[1])
        qs = np.linspace(home, retract, 7)
        for k, q in enumerate(qs):
            cam = robot.camera_pose(q)[:3, 3]
            log = {"cam_x": cam[0], "cam_y": cam[1], "cam_z": cam[2]}
            active = ["perception"]  # soft: never tinted
            if k >= 4:  # the last drawn window (steps 4..6, drawn at step 6)
                active += ["joint_upper[joint_2]", "self[base_link_c0|bracelet_link_c0]"]
                active += ["environment"]
            live.notify(run, "step", q=q, log=log, result=_result(NAMES, active, values=run.values))
        live.notify(run, "end")
        assert live.counts == {"step": 7, "map": 1, "views": 1, "end": 1}
        assert live.draws["arm"] == 2 + 1  # steps 3 and 6, and the end
        cmds = meshcat_commands(live.viewer.static_html())

    objects = {c["path"]: c for c in cmds if c["type"] == "set_object"}
    for go in robot.geom_model.geometryObjects:
        assert f"{ROOT}/robot/" in "".join(objects) and any(
            p.endswith(f"/{go.name}/shape") for p in objects
        ), go.name
    for g in env.scene_geoms:
        assert f"{ROOT}/scene/{env.model.geom(int(g)).name}/shape" in objects
    pts = objects[f"{ROOT}/map"]["object"]["geometries"][0]["data"]["attributes"]["position"]
    assert len(pts["array"].data) == 400 * 3 * 4  # subsampled to max_points
    assert f"{ROOT}/views/candidate/0" in objects and f"{ROOT}/views/candidate/1" in objects
    assert f"{ROOT}/views/selected/0" in objects and f"{ROOT}/views/selected/1" not in objects
    line = objects[f"{ROOT}/paths/executed"]["object"]
    assert line["object"]["type"] == "Line"
    path = line["geometries"][0]["data"]["attributes"]["position"]["array"].data
    assert len(path) == 7 * 3 * 4  # every step's camera position (float32)

    # the arm is at the last q
    tr = {c["path"]: c["matrix"] for c in cmds if c["type"] == "set_transform"}
    robot.update_geometry(qs[-1])
    gi = robot.link_geoms["bracelet_link"][0]
    M = np.array(tr[f"{ROOT}/robot/bracelet_link/bracelet_link_c0"]).reshape(4, 4)
    np.testing.assert_allclose(M.T, robot.geometry_pose(gi), atol=1e-6)

    # tints: joint_2 moves half_arm_1_link; the self pair; the camera's link (singularity is
    # not active); the composite environment row -> the link of the sphere nearest the map
    colours = _colours(cmds)
    for link in ("half_arm_1_link", "base_link", "bracelet_link", "forearm_link"):
        assert colours[link] == pytest.approx(RED), link
    assert colours.get("shoulder_link", [0.0, 0.0, 0.0]) != pytest.approx(RED)


def test_row_mapping_and_the_light_fallback(own_env):
    env, robot = own_env, own_env.robot
    live = LiveRunViewer.__new__(LiveRunViewer)  # no server: only the mapping
    live._links_of = {}
    run = _fake_run(env)  # no environment barrier diagnostics
    res = _result(NAMES, NAMES, values=run.values)
    out = live.active_links(run, res)
    # 'environment' without diagnostics: every link, lightly; the others strongly
    assert out["half_arm_1_link"] and out["base_link"] and out["bracelet_link"]
    assert out["forearm_link"] is False and out["shoulder_link"] is False
    assert set(out) == set(robot.links)
    s = len(robot.spheres.link) - 1
    res = _result([f"environment[sphere {s}]", "joint_lower[joint_7]", "gaussian[0]"], [], 0)
    assert live.active_links(run, res) == {}
    res = _result(res.names, res.names[:2], 0)
    assert live.active_links(run, res) == {robot.spheres.link[s]: True, "bracelet_link": True}
    assert LIGHT_COLOR != tuple(RED)


def test_a_second_run_starts_afresh(own_env, meshcat_commands):
    env, robot = own_env, own_env.robot
    with LiveRunViewer(step_every=1) as live:
        first, second = _fake_run(env), _fake_run(env)
        live.notify(
            first, "views", candidates=[SimpleNamespace(camera=env.wrist_camera())], picks=[0]
        )
        q = robot.configuration("home")
        res = _result(NAMES, ["self[base_link_c0|bracelet_link_c0]"])
        for _ in range(3):
            live.notify(first, "step", q=q, log=None, result=res)
        live.notify(first, "end")
        live.notify(second, "step", q=q, log=None, result=_result(NAMES, []))
        cmds = meshcat_commands(live.viewer.static_html())
    objects = {c["path"] for c in cmds if c["type"] == "set_object"}
    assert not any(p.startswith(f"{ROOT}/views/") for p in objects)  # cleared for the new run
    assert _colours(cmds)["bracelet_link"] != pytest.approx(RED)
    assert f"{ROOT}/paths/executed" not in objects  # one step: no line yet
