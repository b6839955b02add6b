"""ShelfEnv: camera conventions, depth accuracy, stepping, contacts, scene errors."""

import mujoco
import numpy as np
import pytest

from kinova_splat.camera import Camera, intrinsics_from_fovy
from kinova_splat.errors import SceneFormatError, ShapeError, UnknownNameError
from kinova_splat.sim.shelf_env import ShelfEnv

BACK_FACE_X = 0.75 + 0.16 - 0.01  # front face of the shelf's back panel


def test_depth_of_a_known_plane_is_within_a_millimetre(env):
    """A camera square to the back panel, 0.5 m away: every pixel on it reads 0.5 m."""
    cam = env.look_at_camera(
        [BACK_FACE_X - 0.5, 0.0, 0.57], [BACK_FACE_X, 0.0, 0.57], 160, 120, fovy=20
    )
    frame = env.render_rgbd(cam)
    centre = frame.depth[40:80, 50:110]
    assert np.all(np.abs(centre - 0.5) < 1e-3), np.abs(centre - 0.5).max()


def test_backprojected_depth_lies_on_scene_geometry(env):
    """Back-projected wrist pixels agree with MuJoCo's ray caster to a few millimetres."""
    env.reset("home")
    frame = env.render_rgbd()
    cam = frame.camera
    v, u = np.nonzero(frame.depth > 0)
    pick = np.random.default_rng(0).choice(len(u), 300, replace=False)
    geomgroup = np.array(
        [1, 0, 1, 1, 1, 1], dtype=np.uint8
    )  # robot (group 1) hidden, as in the render
    Kinv = np.linalg.inv(cam.K)
    errs = []
    gid = np.zeros(1, dtype=np.int32)
    for i in pick:
        ray_c = Kinv @ [u[i] + 0.5, v[i] + 0.5, 1.0]
        dir_w = cam.T_world_cam[:3, :3] @ (ray_c / np.linalg.norm(ray_c))
        dist = mujoco.mj_ray(env.model, env.data, cam.position, dir_w, geomgroup, 1, -1, gid)
        assert dist > 0
        point_ray = cam.position + dist * dir_w
        point_depth = cam.T_world_cam[:3, :3] @ (ray_c * frame.depth[v[i], u[i]]) + cam.position
        errs.append(np.linalg.norm(point_depth - point_ray))
    # depth-buffer quantisation and silhouette pixels: median sub-mm, nearly all within 5 mm
    assert np.median(errs) < 1e-3
    assert np.mean(np.array(errs) < 5e-3) > 0.95


MARKER_SCENE = """
<mujoco>
  <compiler angle="radian"/>
  <visual>
    <global offwidth="640" offheight="480"/><headlight ambient="1 1 1" diffuse="0 0 0"/>
  </visual>
  <worldbody>
    <site name="robot_mount" pos="-2 0 0"/>
    <site name="target" pos="0.5 0 0.5"/>
    <geom name="wall" type="box" pos="1.5 0 0.5" size="0.01 2 2" rgba="1 1 1 1"/>
    <geom name="marker" type="sphere" pos="{x} {y} {z}" size="0.01" rgba="1 0 0 1"/>
  </worldbody>
</mujoco>
"""


def test_marker_appears_at_its_projected_pixel(tmp_path):
    """A red marker at a known world point is drawn where Camera.project puts it."""
    p = np.array([0.6, 0.15, 0.62])
    scene = tmp_path / "marker.xml"
    scene.write_text(MARKER_SCENE.format(x=p[0], y=p[1], z=p[2]))
    env = ShelfEnv(scene)
    # an off-axis, rolled camera, so that any axis flip or transpose moves the marker
    cam = env.look_at_camera(
        [-0.2, -0.3, 0.3], [0.7, 0.3, 0.55], 320, 240, fovy=40, up=(0.3, 0.2, 1.0)
    )
    frame = env.render_rgbd(cam)
    red = (frame.rgb[..., 0] > 200) & (frame.rgb[..., 1] < 60) & (frame.rgb[..., 2] < 60)
    assert red.sum() > 5
    vs, us = np.nonzero(red)
    centroid = np.array([us.mean() + 0.5, vs.mean() + 0.5])
    uv, z = cam.project(p[None])
    assert np.linalg.norm(centroid - uv[0]) < 1.0, (centroid, uv)
    # and the depth there is the marker's camera z (minus its radius, at the front)
    assert abs(frame.depth[int(uv[0, 1]), int(uv[0, 0])] - (z[0] - 0.01)) < 2e-3
    env.close()


def test_wrist_camera_hides_the_robot_and_sees_the_shelf(env):
    env.reset("home")
    frame = env.render_rgbd()
    assert frame.rgb.dtype == np.uint8 and frame.rgb.shape == (120, 160, 3)
    assert frame.depth.dtype == np.float32
    assert np.all(frame.depth > 0.05)  # nothing of the arm right in front of the lens
    np.testing.assert_allclose(frame.T_world_cam, env.robot.camera_pose(env.q), atol=1e-9)


def test_velocity_commands_move_the_arm_and_are_tracked(env):
    env.reset("retract")
    q0 = env.q
    u = np.array([0.3, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    for _ in range(25):
        env.step(u)
    moved = env.q - q0
    assert abs(moved[0] - 0.3 * 25 * env.control_dt) < 0.03
    assert np.all(np.abs(moved[1:]) < 0.02)


def test_driving_into_the_shelf_is_stopped_and_reported(env):
    """The arm is stopped by contact (no pass-through) and the contacts are reported."""
    env.reset("home")
    # joint 2 forward tips the arm down-forward into the shelf's middle board
    u = np.zeros(7)
    u[1] = 0.8
    seen = []
    for _ in range(100):
        env.step(u)
        seen += env.contacts()
    scene = [c for c in seen if c.kind == "scene"]
    assert scene, "no arm–scene contact reported"
    assert all(c.distance > -0.02 for c in scene)  # stopped at the surface, not passed through
    env.reset("home")


def test_bad_inputs_raise_clear_errors(env, tmp_path):
    with pytest.raises(ShapeError):
        env.step(np.zeros(3))
    with pytest.raises(ShapeError):
        env.step(np.full(7, np.nan))
    with pytest.raises(UnknownNameError):
        env.reset("nowhere")
    with pytest.raises(UnknownNameError):
        env.site_position("nope")
    with pytest.raises(ShapeError, match="principal point"):
        K = intrinsics_from_fovy(50, 160, 120)
        K[0, 2] += 5
        env.render_rgbd(Camera(K, 160, 120, np.eye(4)))
    bad = tmp_path / "bad.xml"
    bad.write_text("<mujoco><worldbody><geom type='box' size='1 1 1'/></worldbody></mujoco>")
    with pytest.raises(SceneFormatError, match="robot_mount"):
        ShelfEnv(bad)
    broken = tmp_path / "broken.xml"
    broken.write_text("<mujoco><worldbody><geom type=")
    with pytest.raises(SceneFormatError):
        ShelfEnv(broken)
