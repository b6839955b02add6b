"""A real browser draws the viewer's scene: headless Chromium screenshots, checked by pixels.

The scene: the arm in a distinctive green with one link tinted red (an active hard
row), and the ground-truth map of the shelf and its objects as magenta points.  The
browser camera is set with ``set_view(eye, target)``; the expected image positions
come from the project's own pinhole camera (``ShelfEnv.look_at_camera`` with
meshcat's field of view), so the checks say "drawn, and drawn where it should be".
"""

from __future__ import annotations

import os
from pathlib import Path

import mujoco
import numpy as np
import pytest
from scipy import ndimage

from kinova_splat.sim.ground_truth import sample_scene_gaussians
from kinova_splat.viz.meshcat import MESHCAT_FOVY_DEG, MeshcatViewer, capsule_mesh

REPO = Path(__file__).resolve().parents[2]
OUT = Path(os.environ.get("KINOVA_SPLAT_TEST_OUT", REPO / "out" / "viz"))
W, H = 800, 600
EYE, TARGET = np.array([-0.6, -1.4, 1.4]), np.array([0.5, 0.0, 0.4])
ARM = (0.1, 0.85, 0.2)  # green: no blend of magenta, red and the blue background is green
MAGENTA = (1.0, 0.0, 1.0)
TINTED = "bracelet_link"
POINT_SIZE = 0.02  # m
GUI_BAR = 22  # rows at the top right covered by meshcat's "Open Controls" bar


def _geom_points(robot, gi: int) -> np.ndarray:
    """Surface points [P, 3] (world) of robot collision geometry ``gi`` at the current q."""
    shape = robot.geom_model.geometryObjects[gi].geometry
    r, hl = float(shape.radius), float(shape.halfLength)
    if type(shape).__name__ == "Capsule":  # spheres swept along the axis
        d = capsule_mesh(1.0, 0.0, segments=32, cap_rings=8)[0]
        t = np.linspace(-hl, hl, max(2, int(2 * hl / 0.005)))
        p = (r * d[None, :, :] + np.stack([0 * t, 0 * t, t], 1)[:, None, :]).reshape(-1, 3)
    else:  # the base cylinder
        a, z = np.meshgrid(np.linspace(0, 2 * np.pi, 64), np.linspace(-hl, hl, 24))
        p = np.stack([r * np.cos(a), r * np.sin(a), z], -1).reshape(-1, 3)
    T = robot.geometry_pose(gi)
    return p @ T[:3, :3].T + T[:3, 3]


def _mask(cam, pts: np.ndarray, radius: int) -> np.ndarray:
    """Pixels [H, W] within ``radius`` px of the projections of ``pts``."""
    uv, z = cam.project(pts)
    ok = (z > 0) & (uv[:, 0] >= 0) & (uv[:, 0] < W) & (uv[:, 1] >= 0) & (uv[:, 1] < H)
    m = np.zeros((H, W), bool)
    m[uv[ok, 1].astype(int), uv[ok, 0].astype(int)] = True
    return ndimage.binary_dilation(m, iterations=radius) if radius else m


def _arm_like(img: np.ndarray) -> np.ndarray:
    r, g, b = (img[..., i].astype(float) for i in range(3))
    return (g > 50) & (g > 1.4 * r) & (g > 1.4 * b)


def _magenta(img: np.ndarray) -> np.ndarray:
    r, g, b = (img[..., i].astype(int) for i in range(3))
    return (r > 225) & (b > 225) & (g < 40)


def _red(img: np.ndarray) -> np.ndarray:
    r, g, b = (img[..., i].astype(float) for i in range(3))
    return (r > 90) & (g < 0.35 * r) & (b < 0.35 * r)


@pytest.fixture(scope="module")
def scene(env):
    """The viewer (own server), the expected masks, and the static page."""
    env.reset("home")
    robot = env.robot
    shelf = [g for g in env.scene_geoms if env.model.geom_type[g] != mujoco.mjtGeom.mjGEOM_PLANE]
    gmap = sample_scene_gaussians(env.model, shelf, density=800)
    viewer = MeshcatViewer()
    viewer.add_robot(robot, color=ARM)
    viewer.show_configuration(env.q)
    viewer.tint_links({TINTED: True})
    n = viewer.add_gaussian_map(gmap, max_points=len(gmap), point_size=POINT_SIZE, color=MAGENTA)
    assert n == len(gmap)
    viewer.show_helpers(axes=False)  # the axes triad would add red lines at the origin
    viewer.set_view(EYE, TARGET)

    cam = env.look_at_camera(EYE, TARGET, W, H, fovy=MESHCAT_FOVY_DEG)
    robot.update_geometry(env.q)
    arm_pts = np.concatenate(
        [_geom_points(robot, gi) for gi in range(len(robot.geom_model.geometryObjects))]
    )
    tinted_pts = np.concatenate([_geom_points(robot, gi) for gi in robot.link_geoms[TINTED]])
    # a point is drawn as a square of POINT_SIZE·(H/2)/z pixels (three.js size attenuation)
    _, z = cam.project(gmap.means)
    half = int(np.ceil(POINT_SIZE * 0.5 * H / (2 * z.min()))) + 2
    expected = {
        "map": _mask(cam, gmap.means, half),
        "map_centres": _mask(cam, gmap.means, 0),
        "arm": _mask(cam, arm_pts, 4),
        "arm_core": ndimage.binary_erosion(_mask(cam, arm_pts, 1), iterations=1),
        "tinted": _mask(cam, tinted_pts, 4),
    }
    OUT.mkdir(parents=True, exist_ok=True)
    page = viewer.save_html(OUT / "browser_scene.html")
    yield viewer, expected, page
    viewer.close()


@pytest.mark.parametrize("source", ["static", "served"])
def test_browser_draws_arm_and_map(scene, shoot, source):
    viewer, exp, page = scene
    url = page.as_uri() if source == "static" else viewer.url
    png = OUT / f"browser_{source}.png"
    img = shoot(url, png, (W, H))
    print(f"\nscreenshot ({source}): {png}")
    assert img.shape == (H, W, 3)
    usable = np.ones((H, W), bool)
    usable[:GUI_BAR, W // 2 :] = False

    # not a blank canvas
    assert img.reshape(-1, 3).std(axis=0).max() > 20, "the page is blank"

    # the map: magenta points, where the map projects, covering its projection
    mag = _magenta(img) & usable
    assert mag.sum() > 3000, f"only {mag.sum()} magenta (map) pixels"
    map_inside = (mag & exp["map"]).sum() / mag.sum()
    assert map_inside > 0.99, f"{1 - map_inside:.1%} of the magenta pixels lie outside the map"
    arm_any = _arm_like(img) | _red(img)
    centres = exp["map_centres"] & usable & ~ndimage.binary_dilation(arm_any, iterations=3)
    seen = (mag & centres).sum() / centres.sum()
    assert seen > 0.8, f"only {seen:.0%} of the map's projected points are magenta"

    # the arm: green pixels, inside the arm's projected silhouette, filling it
    green = _arm_like(img) & usable
    assert green.sum() > 1500, f"only {green.sum()} arm-coloured pixels"
    arm_inside = (green & exp["arm"]).sum() / green.sum()
    assert arm_inside > 0.98, f"{1 - arm_inside:.1%} of the arm pixels lie outside the arm"
    core = exp["arm_core"] & ~exp["tinted"] & usable
    filled = ((green | mag) & core).sum() / core.sum()
    assert filled > 0.7, f"the arm covers only {filled:.0%} of its silhouette"

    # the tinted link: red, and only there
    red = _red(img) & usable
    assert red.sum() > 150, f"only {red.sum()} red (tinted link) pixels"
    red_inside = (red & exp["tinted"]).sum() / red.sum()
    assert red_inside > 0.97, f"{1 - red_inside:.1%} of the red pixels lie outside {TINTED}"
    print(
        f"map: {mag.sum()} px, {map_inside:.1%} inside, {seen:.1%} of its points seen; "
        f"arm: {green.sum()} px, {arm_inside:.1%} inside, {filled:.1%} of it filled; "
        f"{TINTED}: {red.sum()} red px, {red_inside:.1%} inside"
    )
