import numpy as np

from kinova_splat.camera import Camera, RGBDFrame, intrinsics_from_fovy
from kinova_splat.splat.mapping.occupancy import FREE, OCCUPIED, UNKNOWN, OccupancyGrid


def _wall_frame(dist=0.6, w=64, h=48):
    """A camera at the origin looking along +x at a wall dist metres away."""
    T = np.eye(4)
    T[:3, :3] = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])  # z_cam = +x
    cam = Camera(intrinsics_from_fovy(40, w, h), w, h, T)
    depth = np.full((h, w), dist, dtype=np.float32)  # z-depth of a plane x = dist
    return RGBDFrame(np.zeros((h, w, 3), np.uint8), depth, cam)


def test_free_before_the_surface_occupied_at_it_unknown_behind():
    g = OccupancyGrid(lower=(-0.1, -0.5, -0.5), upper=(1.0, 0.5, 0.5), voxel=0.02, stride=1)
    g.integrate(_wall_frame(0.6))
    pts = np.array([[0.3, 0.0, 0.0], [0.61, 0.0, 0.0], [0.8, 0.0, 0.0], [0.3, 0.45, 0.0]])
    np.testing.assert_array_equal(g.state_at(pts), [FREE, OCCUPIED, UNKNOWN, UNKNOWN])


def test_frontier_distance_shrinks_towards_unobserved_space():
    g = OccupancyGrid(lower=(-0.1, -0.5, -0.5), upper=(1.0, 0.5, 0.5), voxel=0.02, stride=1)
    assert np.isinf(g.distance_to_frontier(np.zeros((1, 3))))[0]
    g.integrate(_wall_frame(0.6))
    F = g.frontier()
    assert len(F) > 0
    st = g.state_at(F)
    assert np.all(st == FREE)
    # walking sideways out of the viewing cone approaches the frontier
    path = np.stack([np.full(5, 0.3), np.linspace(0.0, 0.15, 5), np.zeros(5)], axis=1)
    d = g.distance_to_frontier(path)
    assert np.all(np.diff(d) < 0)
    # a second view of the same wall does not create frontier behind the wall
    g.integrate(_wall_frame(0.6))
    assert np.all(g.state_at(np.array([[0.8, 0.0, 0.0]])) == UNKNOWN)


def test_invalid_depth_marks_nothing():
    f = _wall_frame()
    f.depth[:] = 0
    g = OccupancyGrid(voxel=0.05)
    g.integrate(f)
    assert g.state_counts()["free"] == 0 and g.state_counts()["occupied"] == 0
