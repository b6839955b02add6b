import numpy as np
import pytest

from kinova_splat.errors import ParameterError, ShapeError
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
    # a subset is not validated again (its rows passed when the map was built), so an
    # index that is not a 1-D integer or boolean array is refused up front
    for bad in (np.array([0.0, 1.0]), np.zeros((2, 1), dtype=int), np.int64(3)):
        with pytest.raises(ShapeError, match="1-D integer"):
            g.subset(bad)
    e = g.subset([])
    assert len(e) == 0 and e.quats.shape == (0, 4)
    c = g.subset([2, 2, 5])  # copies: editing the subset leaves the map as it was
    c.means[:] = 0.0
    assert np.all(g.means[[2, 5]] != 0.0) and c.quats.shape == (3, 4)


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


@pytest.mark.parametrize(
    "bad", [[1.2, 0.5, 0.5], [0.5, -0.01, 0.5], [np.nan, 0.5, 0.5], [0.5, 0.5, np.inf], [255, 0, 0]]
)
def test_colors_outside_unit_interval_or_nan_raise_parameter_error(bad):
    colors = np.full((3, 3), 0.5)
    colors[1] = bad
    with pytest.raises(ParameterError, match="colors"):
        GaussianMap(np.zeros((3, 3)), np.tile([1.0, 0, 0, 0], (3, 1)), np.zeros((3, 3)),
                    np.zeros(3), colors)  # fmt: skip
    with pytest.raises(ParameterError, match="colors"):
        GaussianMap.from_arrays(np.zeros((3, 3)), np.full((3, 3), 0.1), colors, np.full(3, 0.5))


def test_colors_at_the_bounds_and_round_off_are_accepted():
    colors = np.array([[0.0, 1.0, 0.5], [1.0 + 1e-9, -1e-9, 0.5]])  # e.g. float32 files
    g = GaussianMap.from_arrays(np.zeros((2, 3)), np.full((2, 3), 0.1), colors, [0.5, 0.5])
    np.testing.assert_array_equal(g.colors, colors)
