import numpy as np
import pytest

from kinova_splat.errors import ShapeError
from kinova_splat.splat import GaussianMap, quat_to_rotmat


def random_map(n, seed=0):
    rng = np.random.default_rng(seed)
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    return GaussianMap(
        rng.normal(size=(n, 3)),
        q,
        rng.normal(size=(n, 3)) - 4,
        rng.normal(size=n),
        rng.uniform(size=(n, 3)),
    )


def test_covariance_is_r_s2_rt_and_max_sigma_is_its_top_eigenvalue():
    g = random_map(50)
    S = g.covariances()
    R = g.rotations()
    np.testing.assert_allclose(
        np.einsum("nji,njk->nik", R, R), np.tile(np.eye(3), (50, 1, 1)), atol=1e-12
    )
    np.testing.assert_allclose(np.linalg.det(R), 1.0, atol=1e-12)
    np.testing.assert_allclose(np.linalg.eigvalsh(S), np.sort(g.scales**2, axis=1), rtol=1e-9)
    np.testing.assert_allclose(g.max_sigma() ** 2, np.linalg.eigvalsh(S)[:, -1], rtol=1e-9)


def test_quaternion_convention_is_wxyz():
    # 90° about z: (w, x, y, z) = (cos 45°, 0, 0, sin 45°) maps x to y
    R = quat_to_rotmat(np.array([[np.cos(np.pi / 4), 0, 0, np.sin(np.pi / 4)]]))[0]
    np.testing.assert_allclose(R @ [1, 0, 0], [0, 1, 0], atol=1e-12)


def test_subset_and_concatenate():
    g = random_map(10)
    a, b = g.subset(np.arange(4)), g.subset(np.arange(4, 10))
    assert g.allclose(GaussianMap.concatenate([a, b]))
    m = np.zeros(10, dtype=bool)
    m[[1, 3]] = True
    assert len(g.subset(m)) == 2
    assert len(GaussianMap.concatenate([])) == 0
    with pytest.raises(ShapeError):
        g.subset(np.zeros(3, dtype=bool))


def test_validation_errors():
    with pytest.raises(ShapeError, match="means"):
        GaussianMap(
            np.zeros((2, 2)), np.zeros((2, 4)), np.zeros((2, 3)), np.zeros(2), np.zeros((2, 3))
        )
    with pytest.raises(ShapeError, match="quats"):
        GaussianMap(
            np.zeros((2, 3)), np.zeros((3, 4)), np.zeros((2, 3)), np.zeros(2), np.zeros((2, 3))
        )
    with pytest.raises(ShapeError, match="unit"):
        GaussianMap(
            np.zeros((1, 3)), [[2.0, 0, 0, 0]], np.zeros((1, 3)), np.zeros(1), np.zeros((1, 3))
        )
    with pytest.raises(ShapeError, match="NaN"):
        GaussianMap(
            [[np.nan, 0, 0]], [[1.0, 0, 0, 0]], np.zeros((1, 3)), np.zeros(1), np.zeros((1, 3))
        )
    with pytest.raises(ShapeError, match="opacities"):
        GaussianMap.from_arrays(np.zeros((1, 3)), np.ones((1, 3)), np.zeros((1, 3)), [1.5])
    assert len(GaussianMap.empty()) == 0
