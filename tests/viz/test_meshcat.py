"""MeshcatViewer: geometry helpers, the localhost-only server, the scene it sends, exports."""

from __future__ import annotations

import socket
from urllib.parse import urlparse

import numpy as np
import psutil
import pytest

from kinova_splat.errors import KinovaSplatError, UnknownNameError
from kinova_splat.runlog import RunLog
from kinova_splat.sim.ground_truth import sample_scene_gaussians
from kinova_splat.viz.meshcat import MeshcatViewer, capsule_mesh, frustum_segments


# ---------------------------------------------------------------------- geometry helpers
@pytest.mark.parametrize("r, hl", [(0.05, 0.1), (0.03, 0.0), (0.1, 0.5)])
def test_capsule_mesh_lies_on_the_capsule_and_winds_outward(r, hl):
    v, f = capsule_mesh(r, hl)
    closest = np.stack([0 * v[:, 2], 0 * v[:, 2], np.clip(v[:, 2], -hl, hl)], 1)
    np.testing.assert_allclose(np.linalg.norm(v - closest, axis=1), r, atol=1e-12)
    assert f.min() == 0 and f.max() == len(v) - 1
    a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    normal = np.cross(b - a, c - a)
    centroid = (a + b + c) / 3
    outward = centroid - np.stack(
        [0 * centroid[:, 0], 0 * centroid[:, 0], np.clip(centroid[:, 2], -hl, hl)], 1
    )
    assert np.all(np.einsum("ij,ij->i", normal, outward) > 0)
    # closed surface: the divergence theorem gives the enclosed volume, close to the capsule's
    vol = np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6
    exact = np.pi * r * r * 2 * hl + 4 / 3 * np.pi * r**3
    assert 0.9 * exact < vol < exact


def test_frustum_corners_project_to_the_image_corners(env):
    cam = env.wrist_camera()
    seg = frustum_segments(cam, 0.3)
    assert seg.shape == (16, 3)
    far = seg[np.abs(seg[:, 2] - 0.3) < 1e-12]
    uv = far[:, :2] / far[:, 2:] @ cam.K[:2, :2].T + cam.K[:2, 2]
    corners = {(0.0, 0.0), (cam.width, 0.0), (cam.width, cam.height), (0.0, cam.height)}
    assert {tuple(np.round(p, 6)) for p in uv} == corners


# ---------------------------------------------------------------------- the server
def _listening(pid: int) -> list[tuple[str, int]]:
    conns = psutil.Process(pid).net_connections(kind="inet")
    return [(c.laddr.ip, c.laddr.port) for c in conns if c.status == psutil.CONN_LISTEN]


def _other_address() -> str | None:
    for addrs in psutil.net_if_addrs().values():
        for a in addrs:
            if a.family == socket.AF_INET and not a.address.startswith("127."):
                return a.address
    return None


def test_server_listens_on_localhost_only():
    with MeshcatViewer() as viewer:
        web = urlparse(viewer.url)
        zmq_port = int(viewer.zmq_url.rsplit(":", 1)[1])
        assert web.hostname == "127.0.0.1" and viewer.zmq_url.startswith("tcp://127.0.0.1:")
        listening = _listening(viewer.server_pid)
        assert {p for _, p in listening} == {web.port, zmq_port}, listening
        assert all(ip == "127.0.0.1" for ip, _ in listening), listening
        other = _other_address()
        if other is not None:  # the web port is closed on the machine's other addresses
            with pytest.raises(OSError):
                socket.create_connection((other, web.port), timeout=2).close()
        # and open on the loopback: the page is served
        with socket.create_connection(("127.0.0.1", web.port), timeout=2) as s:
            s.sendall(b"GET /static/ HTTP/1.0\r\n\r\n")
            assert b"200 OK" in s.recv(200)
        pid = viewer.server_pid
    assert not psutil.pid_exists(pid) or psutil.Process(pid).status() == psutil.STATUS_ZOMBIE


def test_attach_to_a_running_server(robot, meshcat_commands):
    with MeshcatViewer() as owner:
        guest = MeshcatViewer(zmq_url=owner.zmq_url)
        assert guest.server_pid is None and guest.url == owner.url
        guest.add_robot(robot)
        guest.close()  # leaves the owner's server running
        assert psutil.Process(owner.server_pid).is_running()
        paths = [c["path"] for c in meshcat_commands(owner.static_html())]
        assert any(p.endswith("/bracelet_link_c0/shape") for p in paths)


def test_attach_to_nothing_fails_clearly():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    with pytest.raises(KinovaSplatError, match="no meshcat server"):
        MeshcatViewer(zmq_url=f"tcp://127.0.0.1:{port}", timeout=1.0)


# ---------------------------------------------------------------------- scene and export
@pytest.fixture(scope="module")
def full_viewer(env):
    env.reset("home")
    gmap = sample_scene_gaussians(env.model, env.scene_geoms, density=300)
    viewer = MeshcatViewer.from_env(env)
    viewer.add_gaussian_map(gmap, max_points=500)
    near = viewer.add_gaussian_ellipsoids(gmap, env.target, n=12)
    viewer.add_views([env.look_at_camera([0.3, 0.3, 0.8], env.target)], [env.wrist_camera()])
    viewer.add_path(np.array([[0.3, 0, 0.5], [0.4, 0.1, 0.6], [0.5, -0.1, 0.6]]), "paths/nominal")
    viewer.tint_links({"bracelet_link": True, "forearm_link": True})
    viewer.tint_links({"forearm_link": False})  # restored to its own colour
    viewer.set_view([-0.6, -1.4, 1.4], env.target)
    yield viewer, gmap, near
    viewer.close()


def test_static_html_contains_the_scene(full_viewer, env, tmp_path, meshcat_commands):
    viewer, gmap, near = full_viewer
    path = viewer.save_html(tmp_path / "report" / "scene.html")
    html = path.read_text()
    assert "MeshCat.Viewer" in html
    cmds = meshcat_commands(html)
    objects = {c["path"]: c for c in cmds if c["type"] == "set_object"}
    root = "/meshcat/kinova_splat"
    for go in env.robot.geom_model.geometryObjects:  # every geometry of the project's model
        assert any(p.endswith(f"/{go.name}/shape") for p in objects), go.name
    for g in env.scene_geoms:  # every scene geom
        assert f"{root}/scene/{env.model.geom(int(g)).name}/shape" in objects
    points = objects[f"{root}/map"]["object"]["geometries"][0]["data"]["attributes"]["position"]
    assert len(points["array"].data) == 500 * 3 * 4  # float32 [3, 500]: subsampled
    assert len([p for p in objects if p.startswith(f"{root}/map_ellipsoids/")]) == len(near) == 12
    assert f"{root}/views/candidate/0" in objects and f"{root}/views/selected/0" in objects
    assert objects[f"{root}/paths/nominal"]["object"]["object"]["type"] == "Line"
    colours = {  # the last colour sent to each link
        c["path"].split("/")[4]: c["value"]
        for c in cmds
        if c["type"] == "set_property" and c["property"] == "color"
    }
    assert colours["bracelet_link"][:3] == pytest.approx([0.9, 0.1, 0.1])
    assert colours["forearm_link"][:3] == pytest.approx([0.72, 0.74, 0.78])
    cam = [c for c in cmds if c["type"] == "set_property" and c["property"] == "position"]
    rel = np.array([-0.6, -1.4, 1.4]) - env.target
    assert cam[-1]["value"] == pytest.approx([rel[0], rel[2], -rel[1]])


def test_ellipsoids_are_the_nearest_gaussians(full_viewer, env):
    _, gmap, near = full_viewer
    d = np.linalg.norm(gmap.means - env.target, axis=1)
    assert set(near) == set(np.argsort(d)[: len(near)])


def test_tint_unknown_link_lists_the_links(full_viewer):
    viewer = full_viewer[0]
    with pytest.raises(UnknownNameError, match="bracelet_link"):
        viewer.tint_links({"gripper": True})


def test_show_configuration_moves_the_arm(robot, meshcat_commands):
    with MeshcatViewer() as viewer:
        viewer.add_robot(robot)
        q = robot.configuration("retract")
        viewer.show_configuration(q)
        cmds = meshcat_commands(viewer.static_html())
        tr = {c["path"]: c["matrix"] for c in cmds if c["type"] == "set_transform"}
        robot.update_geometry(q)
        gi = robot.link_geoms["bracelet_link"][0]
        M = np.array(tr["/meshcat/kinova_splat/robot/bracelet_link/bracelet_link_c0"]).reshape(4, 4)
        np.testing.assert_allclose(M.T, robot.geometry_pose(gi), atol=1e-6)  # column-major


def test_playback_of_a_run(robot, tmp_path, meshcat_commands):
    home, retract = robot.configuration("home"), robot.configuration("retract")
    s = np.linspace(0, 1, 21)[:, None]
    q = (1 - s) * home + s * retract
    active = np.zeros((21, 2), bool)
    active[10:, 0] = True
    log = RunLog(
        t=s[:, 0] * 2.0,
        q=q,
        joint_names=robot.joint_names,
        active_links=["bracelet_link", "forearm_link"],
        active=active,
        nominal_path=np.array([robot.camera_pose(qk)[:3, 3] for qk in q[::5]]),
        selected_views=np.stack([robot.camera_pose(home), robot.camera_pose(retract)]),
        camera_K=np.array([[100.0, 0, 80], [0, 100, 60], [0, 0, 1]]),
        camera_size=[160, 120],
    )
    path = log.save(tmp_path / "run.npz")
    with MeshcatViewer() as viewer:
        viewer.add_robot(robot)
        viewer.play(RunLog.load(path), realtime=False)
        viewer.show_run(RunLog.load(path), fps=10)
        html = viewer.save_html(tmp_path / "run.html").read_text()
    cmds = meshcat_commands(html)
    anim = [c for c in cmds if c["type"] == "set_animation"]
    assert len(anim) == 1 and anim[0]["options"]["play"] is False
    clips = {a["path"]: a["clip"] for a in anim[0]["animations"]}
    assert len(clips) == len(robot.geom_model.geometryObjects)
    clip = clips["/meshcat/kinova_splat/robot/bracelet_link/bracelet_link_c0"]
    assert clip["fps"] == pytest.approx(10.0)
    assert len(clip["tracks"][0]["keys"]) == 21  # 2 s at 10 frames/s
    paths = "\n".join(c.get("path", "") for c in cmds)
    for name in ("paths/nominal", "paths/executed", "views/selected/1"):
        assert f"/kinova_splat/{name}" in paths
    last = [c for c in cmds if c["type"] == "set_property" and "bracelet_link" in c["path"]]
    assert last[-1]["value"][:3] == pytest.approx([0.9, 0.1, 0.1])  # active at the last step


def test_playback_rejects_another_robot(robot):
    with MeshcatViewer() as viewer:
        viewer.add_robot(robot)
        with pytest.raises(KinovaSplatError, match="joints"):
            viewer.play(RunLog(t=[0.0], q=np.zeros((1, 6))))
