"""Scalar-argument validation of the render entry points, and the float32 opacity Fisher of
near-opaque Gaussians (no torch needed)."""

import numpy as np
import pytest

from kinova_splat.camera import Camera, intrinsics_from_fovy
from kinova_splat.errors import ParameterError
from kinova_splat.splat.gaussian_map import GaussianMap
from kinova_splat.splat.info.eig_grad import appearance_eig
from kinova_splat.splat.render import render, render_backward, render_fisher_diag


def small_scene():
    cam = Camera(intrinsics_from_fovy(60, 16, 12), 16, 12, np.eye(4))
    g = GaussianMap.from_arrays(
        means=[[0.0, 0.0, 2.0], [0.1, 0.0, 3.0]],
        scales=np.full((2, 3), 0.1),
        colors=[[0.9, 0.1, 0.2], [0.2, 0.7, 0.3]],
        opacities=[0.8, 0.6],
    )
    return g, cam


ENTRY_POINTS = {
    "render": lambda g, cam, **kw: render(g, cam, **kw),
    "render_backward": lambda g, cam, **kw: render_backward(
        g, cam, grad_rgb=np.ones((12, 16, 3)), **kw
    ),
    "render_fisher_diag": lambda g, cam, **kw: render_fisher_diag(g, cam, **kw),
    "appearance_eig": lambda g, cam, **kw: appearance_eig(g, cam, np.ones(2), np.ones(2), **kw),
}


@pytest.mark.parametrize("entry", list(ENTRY_POINTS))
@pytest.mark.parametrize("near", [-0.1, 0.0, np.nan, np.inf, "far"])
def test_bad_near_raises_parameter_error(entry, near):
    g, cam = small_scene()
    with pytest.raises(ParameterError, match="near"):
        ENTRY_POINTS[entry](g, cam, near=near)


@pytest.mark.parametrize("entry", ["render", "render_backward"])
@pytest.mark.parametrize("value", [np.nan, -0.1, 1.0, 1.5])
def test_bad_depth_min_alpha_raises_parameter_error(entry, value):
    g, cam = small_scene()
    with pytest.raises(ParameterError, match="depth_min_alpha"):
        ENTRY_POINTS[entry](g, cam, depth_min_alpha=value)


def test_valid_scalars_are_accepted():
    g, cam = small_scene()
    for entry in ENTRY_POINTS.values():
        entry(g, cam, near=0.5)
    out = render(g, cam, depth_min_alpha=0.0)
    assert np.all(out.depth[out.alpha > 0] > 0)


@pytest.mark.parametrize("entry", list(ENTRY_POINTS))
@pytest.mark.parametrize(
    "field, value, name",
    [("width", 16.5, "width"), ("height", 12.0, "height"), ("width", 0, "width")],
)
def test_renderer_rejects_a_camera_changed_to_a_bad_size(entry, field, value, name):
    """The Camera validates on construction; the renderer re-checks (the dataclass is
    mutable), before sizing its images."""
    g, cam = small_scene()
    setattr(cam, field, value)
    with pytest.raises(ParameterError, match=name):
        ENTRY_POINTS[entry](g, cam)


@pytest.mark.parametrize("entry", list(ENTRY_POINTS))
@pytest.mark.parametrize("index, name", [((0, 0), "fx"), ((1, 1), "fy")])
def test_renderer_rejects_a_non_positive_focal_length(entry, index, name):
    g, cam = small_scene()
    cam.K[index] = -cam.K[index]
    with pytest.raises(ParameterError, match=name):
        ENTRY_POINTS[entry](g, cam)


def opaque_pair(logit):
    """A near-opaque Gaussian (opacity logit ``logit``) in front of a translucent one."""
    return GaussianMap(
        np.array([[0.01, -0.02, 2.0], [0.1, 0.05, 3.0]]),
        np.tile([1.0, 0.0, 0.0, 0.0], (2, 1)),
        np.log(np.full((2, 3), 0.08)),
        np.array([logit, 1.0]),
        np.array([[0.9, 0.2, 0.4], [0.1, 0.8, 0.3]]),
    )


def test_float32_opacity_fisher_of_near_opaque_gaussians():
    """H[ℓ] = Σ (∂Y/∂ℓ)², ∂α/∂ℓ = α (1 − o): the raster must not form 1 − o in float32
    (which is off by 12 % at logit 16 and exactly 0 from ~17 on).  The float32 path agrees
    with the float64 one, and both scale as (1 − o)² = sigmoid(−ℓ)² once o ≈ 1."""
    cam = Camera(intrinsics_from_fovy(60, 32, 24), 32, 24, np.eye(4))
    kw = dict(weight_rgb=1.0, weight_depth=1.0, weight_alpha=1.0)
    scaled = []
    for logit in (12.0, 16.0, 18.0, 25.0):
        g = opaque_pair(logit)
        h32 = render_fisher_diag(g, cam, precision="float32", **kw).opacity_logits[0]
        h64 = render_fisher_diag(g, cam, precision="float64", **kw).opacity_logits[0]
        assert h32 > 0 and h64 > 0, logit
        assert abs(h32 - h64) <= 1e-4 * h64, (logit, h32, h64)
        scaled.append(h64 * (1.0 + np.exp(logit)) ** 2)  # H / (1 - o)²
    np.testing.assert_allclose(scaled[1:], scaled[1], rtol=1e-4)
