import numpy as np

from kinova_splat.camera import Camera, intrinsics_from_fovy
from kinova_splat.splat.mapping.observations import (
    ObservationStats,
    fibonacci_directions,
    visible_gaussians,
)


def test_fibonacci_directions_are_unit_and_spread():
    d = fibonacci_directions(128)
    np.testing.assert_allclose(np.linalg.norm(d, axis=1), 1.0)
    assert np.abs(d.mean(axis=0)).max() < 0.02
    # nearest-neighbour angles are all similar (near-uniform)
    cos = d @ d.T
    np.fill_diagonal(cos, -1)
    nn = np.degrees(np.arccos(cos.max(axis=1)))
    assert nn.max() / nn.min() < 1.6


def test_coverage_is_one_from_a_seen_direction_and_zero_when_unseen():
    s = ObservationStats(3)
    means = np.array([[1.0, 0, 0], [0, 1.0, 0], [0, 0, 1.0]])
    s.add(np.array([0, 1]), means, np.zeros(3))
    assert s.counts.tolist() == [1, 1, 0]
    cov_same = s.coverage(means, np.zeros(3))
    assert cov_same[0] > 0.99 and cov_same[1] > 0.99 and cov_same[2] == 0.0
    # from the opposite side the seen Gaussian is barely covered
    cov_opp = s.coverage(means[:1], np.array([2.0, 0, 0]))
    assert cov_opp[0] < 0.01
    s.keep(np.array([True, False, True]))
    assert len(s) == 2 and s.counts.tolist() == [1, 0]


def test_visibility_respects_image_bounds_and_occlusion():
    cam = Camera(intrinsics_from_fovy(60, 40, 30), 40, 30, np.eye(4))
    means = np.array([[0, 0, 1.0], [0, 0, 2.0], [5.0, 0, 1.0], [0, 0, -1.0]])
    assert visible_gaussians(means, cam).tolist() == [0, 1]
    depth = np.full((30, 40), 1.0)
    assert visible_gaussians(means, cam, depth).tolist() == [0]  # the far one is hidden
