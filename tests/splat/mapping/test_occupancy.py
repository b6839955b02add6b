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
    # walking sideways toward the edge of the viewing cone approaches the frontier
    path = np.stack([np.full(5, 0.3), np.linspace(0.0, 0.11, 5), np.zeros(5)], axis=1)
    assert np.all(g.state_at(path) == FREE)
    d = g.distance_to_frontier(path)
    assert np.all(np.diff(d) < 0)
    # a second view of the same wall does not create frontier behind the wall
    g.integrate(_wall_frame(0.6))
    assert np.all(g.state_at(np.array([[0.8, 0.0, 0.0]])) == UNKNOWN)


def test_projective_free_space_has_no_holes_and_stays_in_front_of_every_surface():
    """Free evidence is the voxels wholly in front of the measured depth: a coarse ray
    stride leaves no unknown voxels inside the cone, and no voxel that reaches behind the
    surface anywhere in its pixel footprint (a step in the depth image) is cleared."""
    g = OccupancyGrid(lower=(-0.1, -0.5, -0.5), upper=(1.0, 0.5, 0.5), voxel=0.02, stride=8)
    f = _wall_frame(0.6)
    h, w = f.depth.shape
    f.depth[:, w // 2 :] = 0.4  # a nearer surface on one half of the image
    g.integrate(f)
    s = g.state()
    centres = _all_centres(g)
    pc = (centres - f.camera.T_world_cam[:3, 3]) @ f.camera.T_world_cam[:3, :3]
    z = pc[:, 2]
    K = f.camera.K
    with np.errstate(divide="ignore", invalid="ignore"):
        u, v = K[0, 0] * pc[:, 0] / z + K[0, 2], K[1, 1] * pc[:, 1] / z + K[1, 2]
    free = s.reshape(-1) == FREE
    # every free voxel: wholly in front, and in front of the nearer surface if its ball
    # can project onto that half (brute force over the voxel's corners)
    corners = centres[free][:, None, :] + 0.5 * g.voxel * np.array(
        [[a, b, c] for a in (-1, 1) for b in (-1, 1) for c in (-1, 1)]
    )
    pcc = (corners - f.camera.T_world_cam[:3, 3]) @ f.camera.T_world_cam[:3, :3]
    assert np.all(pcc[..., 2] > 0)
    uc = K[0, 0] * pcc[..., 0] / pcc[..., 2] + K[0, 2]
    inside = (uc >= 0) & (uc < w)
    assert np.all(inside)
    dz = np.where(uc >= w // 2, 0.4, 0.6)
    assert np.all(pcc[..., 2] < dz + 1e-9)
    # deep inside the cone, in front of the nearer surface: free everywhere (no holes)
    core = (z > 0.2) & (z < 0.36) & (np.abs(u - w / 2) < w / 4) & (np.abs(v - h / 2) < h / 4)
    assert core.sum() > 100 and np.all(s.reshape(-1)[core] == FREE)


def test_invalid_depth_marks_nothing():
    f = _wall_frame()
    f.depth[:] = 0
    g = OccupancyGrid(voxel=0.05)
    g.integrate(f)
    assert g.state_counts()["free"] == 0 and g.state_counts()["occupied"] == 0


# ---------------------------------------------------------------- known free space
_CORNERS = np.array([[i, j, k] for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)], float)


def _all_centres(g):
    ijk = np.stack(np.meshgrid(*[np.arange(n) for n in g.shape], indexing="ij"), -1)
    return g.lower + (ijk.reshape(-1, 3) + 0.5) * g.voxel


def test_mark_free_spheres_marks_exactly_the_covered_voxels():
    P = np.array([[0.1, 0.0, 0.3], [0.17, 0.02, 0.35], [2.0, 2.0, 2.0]])  # the last: outside
    r = np.array([0.12, 0.08, 0.3])
    for cover in ("inside", "center"):
        g = OccupancyGrid(lower=(-0.3, -0.3, 0.0), upper=(0.4, 0.3, 0.6), voxel=0.03)
        rev = g.revision
        n = g.mark_free_spheres(P, r, cover=cover)
        X = _all_centres(g)
        if cover == "inside":
            c = X[:, None, :] + 0.5 * g.voxel * _CORNERS[None]
            hit = [np.all(np.linalg.norm(c - p, axis=2) <= rs, axis=1) for p, rs in zip(P, r)]
        else:
            hit = [np.linalg.norm(X - p, axis=1) <= rs for p, rs in zip(P, r)]
        want = np.any(hit, axis=0)
        st = g.state_at(X)
        assert want.sum() > 10 and n >= want.sum()
        np.testing.assert_array_equal(st == FREE, want)
        assert np.all(st[~want] == UNKNOWN)
        assert g.revision > rev
    import pytest

    from kinova_splat.errors import KinovaSplatError

    with pytest.raises(KinovaSplatError):
        g.mark_free_spheres(P, r, cover="touch")


def test_mark_free_box_identity_and_outside():
    g = OccupancyGrid(lower=(0.0, 0.0, 0.0), upper=(0.6, 0.6, 0.6), voxel=0.05)
    # box [0.1, 0.4]^3 holds 6 whole voxels per axis
    assert g.mark_free_box((0.25, 0.25, 0.25), (0.15, 0.15, 0.15)) == 6**3
    assert g.state_counts()["free"] == 6**3
    assert g.mark_free_box((5.0, 5.0, 5.0), (0.2, 0.2, 0.2)) == 0  # outside the grid
    # cover="center" also takes voxels whose centre is inside (0.11..0.39: still 6 per axis)
    g2 = OccupancyGrid(lower=(0.0, 0.0, 0.0), upper=(0.6, 0.6, 0.6), voxel=0.05)
    assert g2.mark_free_box((0.25, 0.25, 0.25), (0.14, 0.14, 0.14)) == 4**3
    assert g2.mark_free_box((0.25, 0.25, 0.25), (0.14, 0.14, 0.14), cover="center") == 6**3


def test_known_free_voxels_are_free_for_state_and_frontier_and_evidence_still_counts():
    g = OccupancyGrid(lower=(-0.1, -0.5, -0.5), upper=(1.0, 0.5, 0.5), voxel=0.02, stride=1)
    assert len(g.frontier()) == 0
    g.mark_free_box((0.6, 0.0, 0.0), (0.1, 0.1, 0.1))
    wall = np.array([[0.61, 0.0, 0.0]])
    assert g.state_at(wall)[0] == FREE
    F = g.frontier()  # the known-free box borders unknown space: frontier on its faces
    assert len(F) > 0 and np.all(np.abs(F - [0.6, 0.0, 0.0]).max(axis=1) < 0.1)
    # a wall observed inside the box: occupied evidence wins after enough hits (−5 + 6·0.85)
    for k in range(6):
        g.integrate(_wall_frame(0.6))
        assert g.state_at(wall)[0] == (FREE if k < 5 else OCCUPIED)
    assert g.state_at(np.array([[0.3, 0.0, 0.0]]))[0] == FREE  # free rays keep free voxels


# ---------------------------------------------------------------- the per-ray free test
def _floor_frame(height=0.35, w=80, h=60, fovy=60.0, wall=3.0):
    """A camera ``height`` m above the floor z = 0, looking along +x, with a wall at
    x = ``wall``: the depth image is exact (the nearer of floor and wall per pixel ray)."""
    T = np.eye(4)
    T[:3, :3] = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])
    T[:3, 3] = (0.0, 0.0, height)
    K = intrinsics_from_fovy(fovy, w, h)
    dy = (np.arange(h)[:, None] + 0.5 - K[1, 2]) / K[1, 1] * np.ones((1, w))
    with np.errstate(divide="ignore"):
        floor = np.where(dy > 0, height / dy, np.inf)
    depth = np.minimum(floor, wall).astype(np.float32)
    return RGBDFrame(np.zeros((h, w, 3), np.uint8), depth, Camera(K, w, h, T))


def test_a_cell_just_above_the_floor_is_cleared_when_its_rays_meet_the_floor_beyond_it():
    """The free test is per pixel ray: a 0.1 m cell whose top is 0.2 m up, 0.8 m ahead of a
    camera 0.35 m up, is free, since every ray through it meets the floor behind it.  A
    test against the minimum depth over a square window around the cell's projection (the
    test this replaced) saw nearer floor pixels beside the cell and left it unknown."""
    f = _floor_frame()
    g = OccupancyGrid(lower=(0.0, -0.5, 0.0), upper=(2.0, 0.5, 0.6), voxel=0.1, stride=1)
    g.integrate(f)
    row = np.array([[x, 0.05, 0.15] for x in (0.75, 0.85, 0.95, 1.05, 1.15, 1.25)])
    assert np.all(g.state_at(row) == FREE)
    assert np.all(g.state_at(np.array([[0.85, 0.05, 0.05]])) != FREE)  # the floor layer


def test_a_free_cell_is_in_front_of_the_surface_along_every_ray_of_every_pixel_it_meets():
    """Soundness against brute force: on depth images with steps and holes, every cell
    the test clears lies wholly inside the image and in front of the measured depth along
    a dense bundle of sub-pixel rays (each pixel's depth standing for its footprint)."""
    rng = np.random.default_rng(3)
    for trial in range(3):
        f = _floor_frame(height=0.3 + 0.1 * trial, wall=1.2 + 0.4 * trial)
        h, w = f.depth.shape
        for _ in range(4):  # boxes nearer than the floor, and holes
            v0, u0 = rng.integers(0, h - 8), rng.integers(0, w - 8)
            f.depth[v0 : v0 + 8, u0 : u0 + 8] = rng.uniform(0.3, 0.9)
        f.depth[rng.integers(0, h, 20), rng.integers(0, w, 20)] = 0.0
        g = OccupancyGrid(lower=(0.0, -0.6, -0.1), upper=(2.0, 0.6, 0.8), voxel=0.05, stride=1)
        g.integrate(f)
        free = _all_centres(g)[g.state().reshape(-1) == FREE]
        assert len(free) > 200
        K, T = f.camera.K, f.camera.T_world_cam
        sub = (np.arange(4) + 0.5) / 4  # 4 x 4 rays a pixel
        uu = (np.arange(w)[:, None] + sub[None]).reshape(-1)
        vv = (np.arange(h)[:, None] + sub[None]).reshape(-1)
        U, V = np.meshgrid(uu, vv)
        dirs = np.stack([(U - K[0, 2]) / K[0, 0], (V - K[1, 2]) / K[1, 1], np.ones_like(U)], -1)
        dirs = dirs.reshape(-1, 3)
        dpix = f.depth[V.astype(int), U.astype(int)].astype(float)
        corners = free[:, None, :] + 0.5 * g.voxel * _CORNERS[None]
        pcc = (corners - T[:3, 3]) @ T[:3, :3]
        assert np.all(pcc[..., 2] > 0)
        ucor = K[0, 0] * pcc[..., 0] / pcc[..., 2] + K[0, 2]
        vcor = K[1, 1] * pcc[..., 1] / pcc[..., 2] + K[1, 2]
        assert np.all((ucor >= 0) & (ucor < w) & (vcor >= 0) & (vcor < h))
        # slab test (world frame, axis-aligned cell) of the sub-rays in each cell's
        # projected bounding box; t is the z-depth (the rays' camera z is 1)
        dw = (dirs @ T[:3, :3].T).reshape(len(vv), len(uu), 3)
        dpix = dpix.reshape(len(vv), len(uu))
        with np.errstate(divide="ignore", invalid="ignore"):
            inv = 1.0 / dw
        o = T[:3, 3]
        for c, uc, vc in zip(free, ucor, vcor):
            iu = slice(int(4 * np.floor(uc.min())), int(4 * np.ceil(uc.max())))
            iv = slice(int(4 * np.floor(vc.min())), int(4 * np.ceil(vc.max())))
            t1 = (c - 0.5 * g.voxel - o) * inv[iv, iu]
            t2 = (c + 0.5 * g.voxel - o) * inv[iv, iu]
            tnear = np.nanmax(np.minimum(t1, t2), axis=-1)
            tfar = np.nanmin(np.maximum(t1, t2), axis=-1)
            hit = tfar >= np.maximum(tnear, 0.0)
            assert hit.any() and np.all(tfar[hit] < dpix[iv, iu][hit]), (trial, c)
