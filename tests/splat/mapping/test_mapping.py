import numpy as np
import pytest

from kinova_splat.bench.mapping import heldout_metrics, shelf_frames
from kinova_splat.errors import ShapeError
from kinova_splat.splat.mapping import MapperConfig, OnlineMapper, in_view
from kinova_splat.splat.ply import read_ply, write_ply
from kinova_splat.splat.render import render

# floors set from measurement (20 frames, 4 held-out views, 2 cores: PSNR 19.0 dB,
# SSIM 0.66, depth RMSE 0.048 m; after 10 frames 16.0, 0.56, 0.085), with margin
PSNR_FLOOR, SSIM_FLOOR, DEPTH_RMSE_CEIL = 16.5, 0.58, 0.07


@pytest.fixture(scope="module")
def frames(env):
    return shelf_frames(env, 0, 20), shelf_frames(env, 1, 4)


def test_single_frame_seeding_and_fit(frames):
    train, _ = frames
    f = train[0]
    m = OnlineMapper(MapperConfig(), seed=0)
    info = m.integrate(f)
    assert info["added"] > 1000 and info["size"] == len(m.gmap) == len(m.stats)
    assert len(m.fisher_prior) == len(m.gmap) and m.fisher_prior.n_views == 1
    assert set(info) == {"added", "pruned", "size", "loss", "time"}
    q = heldout_metrics(m, [f])  # the integrated view itself
    assert q["psnr"] > 25.0 and q["depth_rmse"] < 0.03
    # every Gaussian seen once at most, most of them seen
    assert m.stats.counts.max() == 1 and m.stats.counts.mean() > 0.5
    assert np.all(m.fisher_prior.H >= 0) and m.fisher_prior.H.sum() > 0
    # a second integrate of the same frame adds (almost) nothing: the map explains it
    info2 = m.integrate(f)
    assert info2["added"] < 0.05 * info["added"]
    assert len(m.stats) == len(m.gmap) == len(m.fisher_prior)


def test_deterministic_and_bounded(frames):
    train, _ = frames
    cfg = MapperConfig(max_gaussians=6000, n_iters=2)
    runs = []
    for _ in range(2):
        m = OnlineMapper(cfg, seed=3)
        for f in train[:4]:
            info = m.integrate(f)
            assert info["size"] <= 6000
        runs.append(m)
    a, b = runs
    assert 5000 < len(a.gmap) <= 6000  # 4 frames would seed ~19000 without the cap
    assert a.gmap.allclose(b.gmap) and np.array_equal(a.stats.bins, b.stats.bins)
    np.testing.assert_array_equal(a.fisher_prior.H, b.fisher_prior.H)
    c = OnlineMapper(cfg, seed=4)
    for f in train[:4]:
        c.integrate(f)
    assert not (len(c.gmap) == len(a.gmap) and c.gmap.allclose(a.gmap))


def test_config_validation():
    with pytest.raises(ShapeError, match="ψ"):
        MapperConfig(depth_weight=1.0)
    with pytest.raises(ShapeError):
        MapperConfig(init_opacity=1.5)


@pytest.mark.slow
def test_mapping_shelf_heldout_quality_and_ply(frames, tmp_path):
    train, test = frames
    m = OnlineMapper(MapperConfig(), seed=0)
    q10 = None
    for i, f in enumerate(train):
        m.integrate(f)
        if i + 1 == 10:
            q10 = heldout_metrics(m, test)
    q20 = heldout_metrics(m, test)
    print("heldout after 10:", q10, "after 20:", q20, "size", len(m.gmap))
    assert q20["psnr"] > PSNR_FLOOR
    assert q20["ssim"] > SSIM_FLOOR
    assert q20["depth_rmse"] < DEPTH_RMSE_CEIL
    # more frames do not make the held-out views worse
    assert q20["psnr"] >= q10["psnr"] - 0.5
    assert q20["ssim"] >= q10["ssim"] - 0.02
    assert q20["depth_rmse"] <= q10["depth_rmse"] + 0.01
    assert len(m.gmap) <= m.config.max_gaussians
    assert len(m.stats) == len(m.fisher_prior) == len(m.gmap)
    assert m.stats.counts.max() <= 20 and m.fisher_prior.n_views == 20
    # PLY export reloads and renders identically (float32 tolerance)
    g32 = read_ply(write_ply(m.gmap, tmp_path / "map.ply"))
    assert len(g32) == len(m.gmap) and g32.allclose(m.gmap, atol=1e-5)
    cam = test[0].camera
    a = render(m.gmap.subset(in_view(m.gmap, cam)), cam)
    b = render(g32.subset(in_view(g32, cam)), cam)
    np.testing.assert_allclose(a.rgb, b.rgb, atol=2e-3)
    np.testing.assert_allclose(a.alpha, b.alpha, atol=2e-3)
    np.testing.assert_allclose(a.depth_raw, b.depth_raw, atol=2e-3)
