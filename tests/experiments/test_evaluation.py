import numpy as np

from kinova_splat.experiments.evaluation import (
    evaluate_map,
    ground_truth_views,
    heldout_cameras,
    true_clearance,
)
from kinova_splat.sim.ground_truth import sample_scene_gaussians
from kinova_splat.splat import GaussianMap
from kinova_splat.splat.render import render


def test_heldout_cameras_are_fixed_and_look_into_the_shelf(env):
    a = heldout_cameras(env, n=4)
    b = heldout_cameras(env, n=4)
    for ca, cb in zip(a, b):
        np.testing.assert_array_equal(ca.T_world_cam, cb.T_world_cam)
        assert ca.forward[0] > 0.5  # looking toward +x, into the shelf
    frames = ground_truth_views(env, a)
    assert all((f.depth > 0).mean() > 0.8 for f in frames)


def test_ground_truth_map_scores_far_better_than_an_empty_map(env):
    cams = heldout_cameras(env, n=3)
    frames = ground_truth_views(env, cams)
    gt = sample_scene_gaussians(env.model, env.scene_geoms, density=20000)
    good = evaluate_map(gt, frames)
    bad = evaluate_map(GaussianMap.empty(), frames)
    assert good["psnr"] > bad["psnr"] + 5
    assert good["ssim"] > bad["ssim"]
    # RMSE is dominated by silhouette pixels (Gaussians at object edges bleed ~1 px over
    # the background); away from them the depth is exact to millimetres
    assert good["depth_rmse"] < 0.4
    out = render(gt, cams[0])
    valid = (out.depth > 0) & (frames[0].depth > 0)
    assert np.median(np.abs(out.depth - frames[0].depth)[valid]) < 5e-3
    assert good["depth_median"] < 5e-3 < good["depth_rmse"]  # what the report now shows
    assert np.isnan(bad["depth_rmse"])  # no valid rendered depth at all


def test_true_clearance_shrinks_as_the_arm_nears_the_shelf(env):
    env.reset("retract")
    far = true_clearance(env)
    env.reset("home")
    near = true_clearance(env)
    assert far > near > 0
    env.reset("home")
