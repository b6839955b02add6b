"""``_project``, the pixel footprint test of the perception row's support (mutation
testing, issue 31), against the pinhole formulas with an intrinsic matrix whose entries
all differ: pixel centre ``(f_x x/z + c_x, f_y y/z + c_y)``, guard radii
``f·guard·σ/z + 2`` px, and ``ok`` only in front of the near plane."""

import numpy as np

from kinova_splat.cbf.barriers.perception import NEAR, _project


def test_project_against_the_pinhole_formulas():
    rng = np.random.default_rng(3)
    K = np.array([[310.0, 0.0, 161.5], [0.0, 290.0, 118.25], [0.0, 0.0, 1.0]])
    th = 0.3
    R = np.array([[np.cos(th), -np.sin(th), 0.0], [np.sin(th), np.cos(th), 0.0], [0.0, 0.0, 1.0]])
    t = np.array([0.1, -0.2, 0.05])
    local = np.c_[rng.uniform(-0.5, 0.5, (20, 2)), rng.uniform(0.2, 3.0, 20)]
    local[:3, 2] = [-0.5, 0.5 * NEAR, 2 * NEAR]  # behind, inside and beyond the near plane
    means = t + local @ R.T
    sigma = rng.uniform(0.01, 0.1, 20)
    guard = 3.0
    ok, u, v, ru, rv = _project(means, sigma, R, t, K, guard)
    z = local[:, 2]
    np.testing.assert_array_equal(ok, z > NEAR)
    f = ok
    np.testing.assert_allclose(u[f], 310.0 * local[f, 0] / z[f] + 161.5, rtol=1e-12)
    np.testing.assert_allclose(v[f], 290.0 * local[f, 1] / z[f] + 118.25, rtol=1e-12)
    np.testing.assert_allclose(ru[f], 310.0 * guard * sigma[f] / z[f] + 2.0, rtol=1e-12)
    np.testing.assert_allclose(rv[f], 290.0 * guard * sigma[f] / z[f] + 2.0, rtol=1e-12)
    assert not ok[0] and not ok[1] and ok[2]
    assert np.all(np.isfinite(u)) and np.all(np.isfinite(v))  # no division by z ≤ 0
