import numpy as np
import pytest
from skimage.metrics import structural_similarity

from kinova_splat.errors import ShapeError
from kinova_splat.metrics import depth_median_error, depth_rmse, psnr, ssim


def test_psnr_identical_is_inf():
    a = np.random.default_rng(0).uniform(size=(8, 9, 3))
    assert psnr(a, a) == np.inf


def test_psnr_known_mse():
    a = np.zeros((4, 5, 3))
    b = a.copy()
    b[0, 0, 0] = 0.6  # MSE = 0.36 / 60 = 0.006
    assert psnr(a, b) == pytest.approx(10 * np.log10(1 / 0.006), rel=1e-12)
    assert psnr(a, np.full_like(a, 0.1)) == pytest.approx(20.0)
    assert psnr(a * 255, np.full_like(a, 25.5), data_range=255) == pytest.approx(20.0)


def test_ssim_settings_and_bounds():
    rng = np.random.default_rng(1)
    a = rng.uniform(size=(32, 32, 3))
    b = np.clip(a + rng.normal(0, 0.1, a.shape), 0, 1)
    assert ssim(a, a) == pytest.approx(1.0)
    s = ssim(a, b)
    want = structural_similarity(
        a, b, gaussian_weights=True, sigma=1.5, use_sample_covariance=False,
        channel_axis=-1, data_range=1.0,
    )  # fmt: skip
    assert s == pytest.approx(want) and 0 < s < 0.99
    # the window settings matter: the default uniform window gives another value
    assert abs(s - structural_similarity(a, b, channel_axis=-1, data_range=1.0)) > 1e-4


def test_depth_rmse_ignores_invalid():
    gt = np.array([[1.0, 2.0, 0.0], [np.nan, 3.0, 4.0]])
    pred = np.array([[1.5, 2.0, 9.0], [5.0, np.inf, -1.0]])
    # valid in both: (0,0) err 0.5 and (0,1) err 0
    assert depth_rmse(pred, gt) == pytest.approx(np.sqrt(0.25 / 2))
    assert np.isnan(depth_rmse(np.zeros((2, 2)), np.ones((2, 2))))


def test_depth_median_error_ignores_invalid_and_outliers():
    gt = np.array([[1.0, 2.0, 0.0, 1.0], [np.nan, 3.0, 4.0, 1.0]])
    pred = np.array([[1.5, 2.0, 9.0, 1.1], [5.0, np.inf, -1.0, 3.0]])
    # valid in both: errors 0.5, 0, 0.1, 2.0 -> median 0.3 (the 2 m outlier does not count)
    assert depth_median_error(pred, gt) == pytest.approx(0.3)
    assert depth_rmse(pred, gt) > 1.0
    assert np.isnan(depth_median_error(np.zeros((2, 2)), np.ones((2, 2))))


@pytest.mark.parametrize("fn", [psnr, ssim, depth_rmse, depth_median_error])
def test_shape_mismatch(fn):
    with pytest.raises(ShapeError):
        fn(np.zeros((8, 8, 3)), np.zeros((8, 9, 3)))
