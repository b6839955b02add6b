"""The view support of the perception row against brute force (mutation testing, issue
31): the masked Gaussians whose guard footprint touches the image, the pixel window that
holds all their footprints (clipped to the image), the window's intrinsics (the principal
point shifted by the window's corner), the sub-map of every Gaussian that may touch the
window, and its EIG weights (the masked colour weights plus the range weights, zero
outside the masked set)."""

import numpy as np

from kinova_splat.cbf.barriers.perception import NEAR, PerceptionBarrier, PerceptionConfig
from kinova_splat.cbf.interface import StepContext
from tests.cbf.test_perception import U_TOWARD
from tests.cbf.test_perception_compute_contracts import world  # noqa: F401


def _footprints(bar, T, ids):
    """Pixel centre and guard radii of the Gaussians ``ids`` at the view ``T`` (in front)."""
    K = bar.base_camera_K()
    pc = (bar.gmap.means[ids] - T[:3, 3]) @ T[:3, :3]
    z = pc[:, 2]
    front = z > NEAR
    zs = np.where(front, z, 1.0)
    u = K[0, 0] * pc[:, 0] / zs + K[0, 2]
    v = K[1, 1] * pc[:, 1] / zs + K[1, 2]
    r = bar.config.cull_guard * bar._sigma[ids] / zs
    return front, u, v, K[0, 0] * r + 2.0, K[1, 1] * r + 2.0


def test_support_window_and_weights_against_brute_force(robot, world):  # noqa: F811
    q = robot.configuration("home")
    bar = PerceptionBarrier(robot, PerceptionConfig(info_threshold_mode="run"))
    bar.compute(StepContext.at(robot, q, U_TOWARD, world))
    robot.update(q)
    T = robot.camera_pose()
    sup = bar.support(T)
    assert sup is not None
    W, H = bar.config.resolution
    idx = bar._index
    front, u, v, ru, rv = _footprints(bar, T, idx)
    seen = front & (u > -ru) & (u < W + ru) & (v > -rv) & (v < H + rv)
    assert 0 < seen.sum() < len(idx)  # some masked Gaussians lie outside the view
    assert sup.n_masked_in_view == int(seen.sum())
    u0 = int(max(0, np.floor(np.min(u[seen] - ru[seen]))))
    u1 = int(min(W, np.ceil(np.max(u[seen] + ru[seen]))))
    v0 = int(max(0, np.floor(np.min(v[seen] - rv[seen]))))
    v1 = int(min(H, np.ceil(np.max(v[seen] + rv[seen]))))
    assert (sup.width, sup.height) == (u1 - u0, v1 - v0)
    assert 0 < sup.width <= W and 0 < sup.height <= H
    K = bar.base_camera_K()
    want_K = K.copy()
    want_K[0, 2] -= u0
    want_K[1, 2] -= v0
    np.testing.assert_array_equal(sup.K, want_K)
    # the sub-map: every Gaussian whose guard footprint may touch the window
    every = np.arange(len(bar.gmap))
    f2, u2, v2, ru2, rv2 = _footprints(bar, T, every)
    touch = f2 & (u2 + ru2 > u0) & (u2 - ru2 < u1) & (v2 + rv2 > v0) & (v2 - rv2 < v1)
    assert set(np.flatnonzero(touch)) <= set(sup.ids.tolist())
    assert np.all(f2[sup.ids])  # nothing behind the camera
    np.testing.assert_array_equal(sup.gmap.means, bar.gmap.means[sup.ids])
    # weights: masked colour (+ range) and opacity weights, zero outside the mask
    wc = np.zeros(len(bar.gmap))
    wo = np.zeros(len(bar.gmap))
    wc[idx], wo[idx] = bar._w_color + bar.range_weights(T[:3, 3]), bar._w_opacity
    np.testing.assert_allclose(sup.w_color, wc[sup.ids], rtol=1e-12)
    np.testing.assert_allclose(sup.w_opacity, wo[sup.ids], rtol=1e-12)
    assert np.any(bar.range_weights(T[:3, 3]) != 0)  # the range term is on (the default)
    assert sup.masked_rows.size == 0  # only the full-geometry EIG lists them


def test_no_support_when_no_masked_gaussian_is_in_view(robot, world):  # noqa: F811
    q = robot.configuration("home")
    bar = PerceptionBarrier(robot, PerceptionConfig(info_threshold_mode="run"))
    bar.compute(StepContext.at(robot, q, U_TOWARD, world))
    away = q.copy()
    away[0] += np.pi
    assert bar.support(robot.camera_pose(away)) is None


def test_a_window_inside_the_image_shifts_the_principal_point(robot):
    """A few small Gaussians 0.3 m ahead on the optical axis: the window lies strictly
    inside the image, its size is its extent and its intrinsics are the image's with the
    principal point moved by the window's corner."""
    from kinova_splat.cbf.interface import MapView
    from kinova_splat.splat.gaussian_map import GaussianMap
    from tests.cbf.test_perception import prior_of, spread_prior

    q = robot.configuration("home")
    robot.update(q)
    T = robot.camera_pose()
    rng = np.random.default_rng(0)
    n = 12
    local = np.c_[rng.uniform(-0.01, 0.03, (n, 2)), rng.uniform(0.28, 0.32, n)]
    means = T[:3, 3] + local @ T[:3, :3].T
    gmap = GaussianMap.from_arrays(
        means, np.full((n, 3), 0.003), rng.uniform(0.2, 0.8, (n, 3)), np.full(n, 0.8)
    )
    w = MapView(gmap, prior_of(*spread_prior(n)))
    bar = PerceptionBarrier(robot, PerceptionConfig(info_threshold_mode="run"))
    bar.compute(StepContext.at(robot, q, U_TOWARD, w))
    assert len(bar._index) == n
    sup = bar.support(T)
    W, H = bar.config.resolution
    front, u, v, ru, rv = _footprints(bar, T, bar._index)
    u0, v0 = int(np.floor(np.min(u - ru))), int(np.floor(np.min(v - rv)))
    u1, v1 = int(np.ceil(np.max(u + ru))), int(np.ceil(np.max(v + rv)))
    assert 0 < u0 < u1 < W and 0 < v0 < v1 < H
    assert (sup.width, sup.height) == (u1 - u0, v1 - v0)
    K = bar.base_camera_K()
    np.testing.assert_array_equal(sup.K[:, :2], K[:, :2])
    assert (sup.K[0, 2], sup.K[1, 2], sup.K[2, 2]) == (K[0, 2] - u0, K[1, 2] - v0, K[2, 2])
    assert sup.n_masked_in_view == n and len(sup.gmap) == n
