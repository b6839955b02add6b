"""The project's Gen3 against Kinova's published description (skipped when absent).

Tolerances: forward kinematics of every link and of the colour-camera frame within
1e-4 m (and 1e-4 rad); every vertex of each official link mesh inside the project's
collision primitives of that link within 0.5 mm.
"""

import numpy as np
import pinocchio as pin
import pytest

from kinova_splat.robot import RobotModel
from kinova_splat.robot.stl import read_stl_vertices

from ..conftest import OFFICIAL

pytestmark = pytest.mark.skipif(
    not (OFFICIAL / "gen3.urdf").exists(), reason="Kinova reference files absent"
)

MESH_TOL = 5e-4  # m


def _angle(Ra, Rb):
    return float(np.arccos(np.clip((np.trace(Ra.T @ Rb) - 1) / 2, -1, 1)))


def _urdf_q(ref, q):
    """Our q (one angle per joint) as the URDF model's q (continuous joints: cos, sin)."""
    out = pin.neutral(ref)
    for k, j in enumerate(range(1, ref.njoints)):
        jm = ref.joints[j]
        if jm.nq == 2:
            out[jm.idx_q : jm.idx_q + 2] = [np.cos(q[k]), np.sin(q[k])]
        else:
            out[jm.idx_q] = q[k]
    return out


def test_fk_matches_kinova_urdf(robot):
    ref = pin.buildModelFromUrdf(str(OFFICIAL / "gen3.urdf"))
    rdata = ref.createData()
    assert [ref.names[j] for j in range(1, ref.njoints)] == robot.joint_names
    frames = robot.links + ["camera_color_frame", "camera_depth_frame"]
    rng = np.random.default_rng(7)
    worst_p = worst_r = 0.0
    for _ in range(100):
        q = robot.random_configuration(rng)
        robot.update(q)
        pin.framesForwardKinematics(ref, rdata, _urdf_q(ref, q))
        for f in frames:
            Ta = robot.frame_pose(f)
            Tb = rdata.oMf[ref.getFrameId(f)].homogeneous
            worst_p = max(worst_p, np.abs(Ta[:3, 3] - Tb[:3, 3]).max())
            worst_r = max(worst_r, _angle(Ta[:3, :3], Tb[:3, :3]))
        # the URDF's end_effector_link is our end_effector site
        Tb = rdata.oMf[ref.getFrameId("end_effector_link")].homogeneous
        worst_p = max(worst_p, np.abs(robot.frame_pose("end_effector")[:3, 3] - Tb[:3, 3]).max())
    assert worst_p <= 1e-4, worst_p
    assert worst_r <= 1e-4, worst_r


def test_limits_and_masses_match_kinova_urdf(robot):
    ref = pin.buildModelFromUrdf(str(OFFICIAL / "gen3.urdf"))
    for k, j in enumerate(range(1, ref.njoints)):
        jm = ref.joints[j]
        assert abs(robot.v_max[k] - ref.velocityLimit[jm.idx_v]) < 1e-9
        if jm.nq == 1:  # limited joint
            assert robot.limited[k]
            assert abs(robot.q_lower[k] - ref.lowerPositionLimit[jm.idx_q]) < 1e-9
            assert abs(robot.q_upper[k] - ref.upperPositionLimit[jm.idx_q]) < 1e-9
        else:
            assert not robot.limited[k]
    for j in range(1, ref.njoints):
        a, b = robot.model.inertias[j], ref.inertias[j]
        assert abs(a.mass - b.mass) < 1e-9
        np.testing.assert_allclose(a.lever, b.lever, atol=1e-9)
        np.testing.assert_allclose(a.inertia, b.inertia, atol=1e-9)


def _capsule_depth(points, p0, p1, r):
    d = p1 - p0
    t = np.clip((points - p0) @ d / max(d @ d, 1e-18), 0.0, 1.0)
    return np.linalg.norm(points - (p0 + t[:, None] * d), axis=1) - r


def _cylinder_depth(points, T, r, hl):
    local = (points - T[:3, 3]) @ T[:3, :3]
    radial = np.hypot(local[:, 0], local[:, 1]) - r
    axial = np.abs(local[:, 2]) - hl
    return np.maximum(radial, axial)


def test_collision_primitives_cover_kinova_meshes():
    robot = RobotModel.gen3()
    q = np.zeros(robot.nq)
    robot.update_geometry(q)
    mesh_of = {link: link for link in robot.links}
    mesh_of["bracelet_link"] = "bracelet_with_vision_link"
    worst = {}
    for link in robot.links:
        V = read_stl_vertices(OFFICIAL / "meshes" / f"{mesh_of[link]}.stl")
        T_link = robot.frame_pose(link)
        P = V @ T_link[:3, :3].T + T_link[:3, 3]  # mesh vertices in the world at q = 0
        depth = np.full(len(P), np.inf)
        for gi in robot.link_geoms[link]:
            go = robot.geom_model.geometryObjects[gi]
            T = robot.geometry_pose(gi)
            shape = go.geometry
            if type(shape).__name__ == "Capsule":
                ax = T[:3, 2] * shape.halfLength
                depth = np.minimum(
                    depth, _capsule_depth(P, T[:3, 3] - ax, T[:3, 3] + ax, shape.radius)
                )
            else:
                depth = np.minimum(depth, _cylinder_depth(P, T, shape.radius, shape.halfLength))
        worst[link] = float(depth.max())
    assert all(v <= MESH_TOL for v in worst.values()), worst
