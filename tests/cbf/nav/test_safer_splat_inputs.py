"""SAFER-Splat's input checks and kernel layout (issue 31, the survivors of
``_check_map``, ``ball_to_ellipsoid`` and ``soa``): a map whose arrays disagree in length
or carry a zero scale is refused; the kernel copies are float64 whatever the map's dtype,
and the float32 map gives the float64 map's barrier."""

import numpy as np
import pytest

from kinova_splat.errors import ShapeError
from kinova_splat.nav.safer_splat import ball_to_ellipsoid, soa


def _map(n=5, seed=0):
    rng = np.random.default_rng(seed)
    means = rng.uniform(-1, 1, (n, 3))
    rots = np.stack([np.linalg.qr(rng.normal(size=(3, 3)))[0] for _ in range(n)])
    scales = rng.uniform(0.02, 0.2, (n, 3))
    return means, rots, scales


def test_arrays_of_another_length_are_refused():
    means, rots, scales = _map()
    with pytest.raises(ShapeError, match="rots"):
        ball_to_ellipsoid(np.zeros(3), 0.1, means, rots[:4], scales)
    with pytest.raises(ShapeError, match="scales"):
        ball_to_ellipsoid(np.zeros(3), 0.1, means, rots, scales[:4])


def test_a_zero_scale_is_refused():
    means, rots, scales = _map()
    scales[2, 1] = 0.0
    with pytest.raises(ShapeError, match="scales"):
        ball_to_ellipsoid(np.zeros(3), 0.1, means, rots, scales)


def test_kernel_copies_are_float64_and_a_float32_map_gives_the_same_barrier():
    means, rots, scales = _map()
    f32 = [a.astype(np.float32) for a in (means, rots, scales)]
    M, Rm, S = soa(*f32)
    assert M.dtype == Rm.dtype == S.dtype == np.float64
    assert M.shape == (3, 5) and Rm.shape == (9, 5) and S.shape == (3, 5)
    np.testing.assert_array_equal(Rm[:, 2], f32[1][2].astype(np.float64).reshape(9))
    x = np.array([0.1, -0.2, 0.3])
    h64 = ball_to_ellipsoid(x, 0.05, *[a.astype(np.float64) for a in f32])[0]
    h32 = ball_to_ellipsoid(x, 0.05, *f32)[0]
    np.testing.assert_array_equal(h32, h64)
