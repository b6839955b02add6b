import mujoco
import numpy as np

from kinova_splat.sim.ground_truth import sample_scene_gaussians


def test_samples_lie_on_the_surfaces_and_face_outwards(env):
    g = sample_scene_gaussians(env.model, env.scene_geoms, density=3000)
    m, d = env.model, env.data
    mujoco.mj_kinematics(m, d)
    R = g.rotations()
    normals = R[:, :, 2]
    rng = np.random.default_rng(0)
    idx = rng.choice(len(g), 400, replace=False)
    geomgroup = np.array([1, 0, 0, 0, 0, 0], dtype=np.uint8)
    gid = np.zeros(1, dtype=np.int32)
    hits = 0
    for i in idx:
        # a ray from 5 cm outside along the normal, pointing back, hits the surface at ~5 cm
        start = g.means[i] + 0.05 * normals[i]
        dist = mujoco.mj_ray(m, d, start, -normals[i], geomgroup, 1, -1, gid)
        hits += abs(dist - 0.05) < 1e-3
    # points hidden inside other geoms (a can's base in a board) cannot be hit from outside
    assert hits / len(idx) > 0.9


def test_density_scales_the_count_and_the_scales(env):
    a = sample_scene_gaussians(env.model, env.scene_geoms, density=1000)
    b = sample_scene_gaussians(env.model, env.scene_geoms, density=4000)
    assert 3.3 < len(b) / len(a) < 4.7
    assert np.isclose(np.median(a.scales[:, 0]) / np.median(b.scales[:, 0]), 2.0, rtol=0.05)
    np.testing.assert_allclose(a.scales[:, 2], 0.002)


def test_colours_come_from_the_geoms(env):
    m = env.model
    g = sample_scene_gaussians(m, [m.geom("cereal_box").id], density=2000)
    np.testing.assert_allclose(g.colors, np.tile([0.85, 0.12, 0.10], (len(g), 1)), atol=1e-6)
    textured = sample_scene_gaussians(m, [m.geom("checker_box").id], density=2000)
    # orange/white checker: mean colour between the two
    assert 0.9 < textured.colors[0, 0] <= 0.96 and 0.7 < textured.colors[0, 1] < 0.8
