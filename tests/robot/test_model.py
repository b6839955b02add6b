"""RobotModel: Pinocchio vs MuJoCo forward kinematics, Jacobians, errors."""

import mujoco
import numpy as np
import pytest

from kinova_splat.errors import ShapeError, UnknownNameError
from kinova_splat.robot import RobotModel


def _mj_pose(m, d, kind, name):
    T = np.eye(4)
    if kind == "body":
        i = m.body(name).id
        T[:3, :3] = d.xmat[i].reshape(3, 3)
        T[:3, 3] = d.xpos[i]
    elif kind == "site":
        i = m.site(name).id
        T[:3, :3] = d.site_xmat[i].reshape(3, 3)
        T[:3, 3] = d.site_xpos[i]
    else:
        i = m.camera(name).id
        T[:3, :3] = d.cam_xmat[i].reshape(3, 3) @ np.diag([1.0, -1.0, -1.0])  # MuJoCo cam -> OpenCV
        T[:3, 3] = d.cam_xpos[i]
    return T


def _rot_angle(Ra, Rb):
    c = (np.trace(Ra.T @ Rb) - 1.0) / 2.0
    return float(np.arccos(np.clip(c, -1.0, 1.0)))


def test_fk_agrees_with_mujoco_in_the_scene(env):
    """≥100 random configurations, every link, the camera site and the MuJoCo camera."""
    robot, m = env.robot, env.model
    d = mujoco.MjData(m)
    rng = np.random.default_rng(0)
    worst_p = worst_r = 0.0
    for _ in range(120):
        q = robot.random_configuration(rng)
        d.qpos[env._qadr] = q
        mujoco.mj_kinematics(m, d)
        mujoco.mj_camlight(m, d)
        robot.update(q)
        checks = [(link, "body", link) for link in robot.links]
        checks += [
            (robot.camera_frame, "site", robot.camera_frame),
            ("end_effector", "site", "end_effector"),
        ]
        checks += [(robot.camera_frame, "camera", robot.mujoco_camera)]
        for frame, kind, mj_name in checks:
            Tp = robot.frame_pose(frame)
            Tm = _mj_pose(m, d, kind, mj_name)
            worst_p = max(worst_p, np.abs(Tp[:3, 3] - Tm[:3, 3]).max())
            worst_r = max(worst_r, _rot_angle(Tp[:3, :3], Tm[:3, :3]))
    assert worst_p <= 1e-6, worst_p
    assert worst_r <= 1e-6, worst_r


def test_base_pose_is_folded_in():
    T = np.eye(4)
    T[:3, :3] = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    T[:3, 3] = [0.3, -0.2, 0.5]
    a, b = RobotModel.gen3(), RobotModel.gen3(T_world_base=T)
    q = a.configuration("home")
    for f in a.links + ["end_effector", a.camera_frame]:
        np.testing.assert_allclose(b.frame_pose(f, q), T @ a.frame_pose(f, q), atol=1e-12)


@pytest.mark.parametrize("reference", ["world", "local"])
def test_frame_jacobians_match_finite_differences(robot, reference):
    rng = np.random.default_rng(1)
    eps = 1e-6
    for _ in range(5):
        q = robot.random_configuration(rng)
        for frame in ["end_effector", robot.camera_frame, "forearm_link"]:
            J = robot.frame_jacobian(frame, q, reference)
            T0 = robot.frame_pose(frame, q)
            Jfd = np.zeros_like(J)
            for i in range(robot.nv):
                dq = np.zeros(robot.nv)
                dq[i] = eps
                Tp, Tm = robot.frame_pose(frame, q + dq), robot.frame_pose(frame, q - dq)
                dT = (Tp - Tm) / (2 * eps)
                if reference == "world":
                    v = dT[:3, 3]
                    W = dT[:3, :3] @ T0[:3, :3].T  # [ω]x in world axes
                else:
                    v = T0[:3, :3].T @ dT[:3, 3]
                    W = T0[:3, :3].T @ dT[:3, :3]  # [ω]x in local axes
                Jfd[:3, i] = v
                Jfd[3:, i] = [W[2, 1], W[0, 2], W[1, 0]]
            np.testing.assert_allclose(J, Jfd, atol=1e-6)


def test_sphere_jacobians_match_finite_differences(robot):
    rng = np.random.default_rng(2)
    q = robot.random_configuration(rng)
    c, J = robot.sphere_jacobians(q)
    eps = 1e-6
    for i in range(robot.nv):
        dq = np.zeros(robot.nv)
        dq[i] = eps
        fd = (robot.sphere_centers(q + dq) - robot.sphere_centers(q - dq)) / (2 * eps)
        np.testing.assert_allclose(J[:, :, i], fd, atol=1e-7)


def test_spheres_cover_the_capsules(robot):
    """The barrier spheres contain every point of the moving links' capsules."""
    q = robot.configuration("home")
    robot.update_geometry(q)
    centers = robot.sphere_centers(q)
    rng = np.random.default_rng(3)
    for link in robot.links[1:]:
        mask = np.array([lk == link for lk in robot.spheres.link])
        for gi in robot.link_geoms[link]:
            cap = robot.geom_model.geometryObjects[gi].geometry
            T = robot.geometry_pose(gi)
            # random points inside the capsule
            d = rng.normal(size=(2000, 3))
            d *= (
                (rng.uniform(size=(2000, 1)) ** (1 / 3))
                * cap.radius
                / np.linalg.norm(d, axis=1, keepdims=True)
            )
            d[:, 2] += rng.uniform(-cap.halfLength, cap.halfLength, 2000)
            p = d @ T[:3, :3].T + T[:3, 3]
            dist = (
                np.linalg.norm(p[:, None] - centers[mask][None], axis=2)
                - robot.spheres.radius[mask]
            )
            assert np.all(dist.min(axis=1) <= 1e-12)


def test_self_collision_pairs_are_the_complement_of_the_srdf_exclusions(robot, env):
    excluded = {
        frozenset((env.model.body(int(b1)).name, env.model.body(int(b2)).name))
        for b1, b2 in zip(env.model.exclude_signature >> 16, env.model.exclude_signature & 0xFFFF)
    }
    links = robot.links
    all_pairs = {frozenset((a, b)) for i, a in enumerate(links) for b in links[i + 1 :]}
    assert {frozenset(p) for p in robot.self_collision_pairs} == all_pairs - excluded
    assert len(robot.self_collision_pairs) == 6


def test_named_configurations_and_limits(robot):
    assert set(robot.configurations) >= {"home", "retract", "vertical"}
    for name in robot.configurations:
        q = robot.configuration(name)
        lim = robot.limited
        assert np.all(q[lim] >= robot.q_lower[lim]) and np.all(q[lim] <= robot.q_upper[lim])
    assert robot.limited.tolist() == [False, True, False, True, False, True, False]
    np.testing.assert_allclose(robot.q_upper[robot.limited], [2.24, 2.57, 2.09])
    np.testing.assert_allclose(robot.v_max, [1.3963] * 4 + [1.2218] * 3)
    assert abs(robot.summary()["mass_kg"] - 8.19) < 0.02


def test_clear_errors(robot):
    with pytest.raises(UnknownNameError, match="available frames"):
        robot.frame_pose("no_such_frame", robot.configuration("home"))
    with pytest.raises(UnknownNameError, match="available joints"):
        robot.joint_index("joint_99")
    with pytest.raises(UnknownNameError, match="available"):
        robot.configuration("dance")
    with pytest.raises(ShapeError, match="expected shape"):
        robot.update(np.zeros(6))
    with pytest.raises(ShapeError, match="NaN"):
        robot.update(np.full(7, np.nan))
    with pytest.raises(UnknownNameError):
        RobotModel.load("no_such_robot")


def test_point_step_bound_covers_sampled_motions(robot):
    """No sphere moves farther in one period than the bound, under commands of the box."""
    rng = np.random.default_rng(7)
    dt = 0.02
    worst = 0.0
    for _ in range(20):
        q = robot.random_configuration(rng)
        robot.update(q)
        bound = robot.sphere_step_bound(dt)
        P0 = robot.sphere_centers().copy()
        for _ in range(10):
            # vertices of the box (the largest motions) and random interior commands
            u = robot.v_max * (rng.choice([-1.0, 1.0], robot.nv) if rng.uniform() < 0.5 else 1.0)
            u = u * rng.uniform(0.5, 1.0, robot.nv)
            d = np.linalg.norm(robot.sphere_centers(q + u * dt) - P0, axis=1)
            assert np.all(d <= bound + 1e-12)
            worst = max(worst, float(np.max(d / bound)))
            robot.update(q)
    assert 0.5 < worst < 1.0, worst  # the bound holds and is not vacuous


def test_sphere_path_is_the_spheres_along_the_clipped_rollout(robot):
    """sphere_path(u, H, dt)[τ] = sphere_centers(q + τ·dt·u) with limited joints clipped,
    and the state is left as it was; its camera twin is camera_path."""
    q = robot.configuration("home")
    robot.update(q)
    u = np.array([0.5, -3.0, 0.2, 4.0, -0.4, 3.0, 0.9])  # far enough to hit a limit
    path = robot.sphere_path(u, 6, 0.1)
    cams = robot.camera_path(u, 6, 0.1)
    np.testing.assert_array_equal(robot.q, q)
    clipped = False
    for t in range(7):
        qt = q + t * 0.1 * u
        lim = robot.limited
        clipped |= bool(np.any((qt[lim] < robot.q_lower[lim]) | (qt[lim] > robot.q_upper[lim])))
        qt[lim] = np.clip(qt[lim], robot.q_lower[lim], robot.q_upper[lim])
        np.testing.assert_allclose(path[t], robot.sphere_centers(qt), atol=1e-12)
        np.testing.assert_allclose(cams[t], robot.camera_pose(qt)[:3, 3], atol=1e-12)
    assert clipped
    robot.update(q)
