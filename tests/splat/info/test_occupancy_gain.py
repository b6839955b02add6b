"""The occupancy information term: its value against its definition, its twist gradient
against finite differences, the mask against brute force, occlusion and bad input."""

import numpy as np
import pinocchio as pin
import pytest

from kinova_splat.camera import intrinsics_from_fovy
from kinova_splat.errors import KinovaSplatError, ParameterError, ShapeError
from kinova_splat.nbv import look_at_pose
from kinova_splat.splat.info.occupancy_gain import (
    Visibility,
    VoxelMask,
    occluded,
    occupancy_entropy,
    occupancy_gain,
    swept_voxels,
)
from kinova_splat.splat.mapping.occupancy import OccupancyGrid

K = intrinsics_from_fovy(42.0, 160, 120)
VIS = Visibility(K, 160, 120, near=0.1, far=2.0, edge=0.05)


def _grid():
    return OccupancyGrid(lower=(-0.5, -0.5, 0.0), upper=(0.5, 0.5, 1.0), voxel=0.05)


def test_entropy_of_the_occupancy_probability():
    lo = np.array([0.0, -0.4, 0.85, -5.0, 5.0, 0.0])
    touched = np.array([True, True, True, True, True, False])
    h = occupancy_entropy(lo, touched)
    assert h[0] == pytest.approx(np.log(2)) and h[5] == pytest.approx(np.log(2))
    p = 1 / (1 + np.exp(0.4))
    assert h[1] == pytest.approx(-(p * np.log(p) + (1 - p) * np.log(1 - p)))
    assert h[3] == pytest.approx(h[4]) and h[3] < 0.05
    assert h[0] > h[1] > h[3]


def test_swept_voxels_against_brute_force():
    grid = _grid()
    rng = np.random.default_rng(0)
    P = rng.uniform((-0.6, -0.6, -0.1), (0.6, 0.6, 1.1), (12, 3))
    r = rng.uniform(0.02, 0.15, 12)
    m = swept_voxels(grid, P, r, margin=0.03)
    grid.mark_free_spheres(P[:1], r[:1] + 0.1)  # settled voxels: left out unless asked
    assert len(swept_voxels(grid, P, r, 0.03)) < len(m) == len(swept_voxels(grid, P, r, 0.03, True))
    idx = np.stack(np.meshgrid(*[np.arange(n) for n in grid.shape], indexing="ij"), -1)
    idx = idx.reshape(-1, 3)
    C = grid.centers(idx)
    near = (np.linalg.norm(C[:, None] - P[None], axis=2) <= r + 0.03).any(axis=1)
    ref = np.ravel_multi_index(tuple(idx[near].T), grid.shape)
    np.testing.assert_array_equal(m.flat, np.sort(ref))
    np.testing.assert_allclose(m.centers, C[near][np.argsort(ref)])
    assert np.allclose(m.entropy, np.log(2)) and m.total == pytest.approx(len(m) * np.log(2))
    assert len(swept_voxels(grid, np.zeros((0, 3)), np.zeros(0), 0.0)) == 0
    assert len(swept_voxels(grid, [[5.0, 5.0, 5.0]], [0.1], 0.0)) == 0  # outside the box
    with pytest.raises(ParameterError, match="^margin:"):
        swept_voxels(grid, P, r, margin=-0.01)


def test_visibility_is_the_soft_frustum():
    p = np.array(
        [
            [0.0, 0.0, 1.0],  # straight ahead, mid range
            [0.0, 0.0, -1.0],  # behind
            [3.0, 0.0, 1.0],  # far outside the field of view
            [0.0, 0.0, 0.02],  # nearer than near
            [0.0, 0.0, 3.0],  # beyond far
            [0.0, 0.0, 0.0],  # at the centre of projection
        ]
    )
    v, _ = VIS.of(p)
    assert v[0] > 0.99
    assert v[1] < 1e-12 and v[5] == 0.0
    assert np.all(v[2:5] < 1e-6)
    with pytest.raises(KinovaSplatError):
        Visibility(K, 160, 120, near=0.01, range_edge=0.005)
    with pytest.raises(ParameterError, match="^far:"):
        Visibility(K, 160, 120, near=0.5, far=0.4)


def _random_mask(rng, n=400):
    C = rng.uniform((-0.5, -0.5, 0.0), (0.5, 0.5, 1.0), (n, 3))
    return VoxelMask(np.arange(n), C, rng.uniform(0.1, np.log(2), n))


@pytest.mark.parametrize("seed", range(4))
def test_twist_gradient_matches_finite_differences(seed):
    """Central differences over the right-perturbation twist (Pinocchio's exp6) of the
    value, occlusion held (none here), at poses whose frustum cuts through the mask."""
    rng = np.random.default_rng(seed)
    mask = _random_mask(rng)
    eye = rng.uniform((-1.2, -1.2, 0.2), (-0.8, 1.2, 0.8))
    T = look_at_pose(eye, rng.uniform((-0.3, -0.3, 0.3), (0.3, 0.3, 0.7)))
    g = occupancy_gain(mask, T, VIS, with_grad=True)
    assert 0.0 < g.value < mask.total
    fd = np.zeros(6)
    eps = 1e-6
    for k in range(6):
        xi = np.zeros(6)
        xi[k] = eps
        vp = occupancy_gain(mask, T @ pin.exp6(pin.Motion(xi)).homogeneous, VIS).value
        vm = occupancy_gain(mask, T @ pin.exp6(pin.Motion(-xi)).homogeneous, VIS).value
        fd[k] = (vp - vm) / (2 * eps)
    np.testing.assert_allclose(g.grad, fd, rtol=1e-5, atol=1e-6 * max(1.0, np.abs(fd).max()))
    assert np.abs(g.grad[3:]).max() > 1e-2  # turning the camera changes what it sees


def test_turning_toward_unknown_space_raises_the_gain():
    """A gradient step in the rotation turns the camera toward the mask."""
    rng = np.random.default_rng(7)
    C = rng.uniform((0.3, -0.1, 0.4), (0.5, 0.1, 0.6), (200, 3))
    mask = VoxelMask(np.arange(200), C, np.full(200, np.log(2)))
    T = look_at_pose(np.zeros(3) + [0.0, 0.0, 0.5], [0.4, 0.45, 0.5])  # the mask at the edge
    g = occupancy_gain(mask, T, VIS, with_grad=True)
    step = np.r_[0.0, 0.0, 0.0, g.grad[3:] / np.linalg.norm(g.grad[3:]) * 0.05]
    g2 = occupancy_gain(mask, T @ pin.exp6(pin.Motion(step)).homogeneous, VIS)
    assert g2.value > g.value


def test_occupied_voxels_occlude_and_unknown_ones_do_not():
    grid = _grid()
    eye = np.array([-0.4, 0.0, 0.5])
    target = np.array([[0.3, 0.0, 0.5]])
    wall = np.array([0.0, 0.0, 0.5])
    assert not occluded(grid, eye, target)[0]  # unknown space in between: visible
    i, _ = grid.index_of(wall[None])
    grid.log_odds[tuple(i[0])] = 2.0
    grid.touched[tuple(i[0])] = True
    assert occluded(grid, eye, target)[0]
    assert not occluded(grid, eye, wall[None])[0]  # a voxel does not hide itself
    T = look_at_pose(eye, target[0])
    mask = VoxelMask(np.array([0]), target, np.array([np.log(2)]))
    g = occupancy_gain(mask, T, VIS, grid=grid, with_grad=True)
    assert g.value == 0.0 and not g.grad.any() and g.n_visible == 0
    free = occupancy_gain(mask, T, VIS, grid=None)
    assert free.value == pytest.approx(np.log(2), rel=3e-3) and free.n_visible == 1
    held = occupancy_gain(mask, T, VIS, grid=grid, occlusion=np.array([False]))
    assert held.value == pytest.approx(free.value)
    with pytest.raises(ShapeError):
        occupancy_gain(mask, T, VIS, occlusion=np.array([False, True]))


def test_empty_mask_is_zero_information():
    g = occupancy_gain(
        VoxelMask(np.zeros(0, np.int64), np.zeros((0, 3)), np.zeros(0)),
        np.eye(4),
        VIS,
        with_grad=True,
    )
    assert g.value == 0.0 and g.grad.shape == (6,) and not g.grad.any()
