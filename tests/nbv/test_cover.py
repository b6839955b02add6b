import numpy as np

from kinova_splat.camera import Camera, intrinsics_from_fovy
from kinova_splat.nbv import SelectionContext, ViewCandidate, look_at_pose, make_selector
from kinova_splat.nbv.cover import coverage_score
from kinova_splat.splat import GaussianMap
from kinova_splat.splat.mapping.observations import ObservationStats


def _two_patches():
    """Patch A around (1, -0.5, 0.5), patch B around (1, 0.5, 0.5), facing -x."""
    g = np.linspace(-0.1, 0.1, 12)
    Y, Z = np.meshgrid(g, g)
    pa = np.stack([np.ones(Y.size), Y.ravel() - 0.5, Z.ravel() + 0.5], axis=1)
    pb = pa + [0.0, 1.0, 0.0]
    means = np.concatenate([pa, pb])
    n = len(means)
    return GaussianMap.from_arrays(
        means, np.full((n, 3), 0.015), np.full((n, 3), 0.5), np.full(n, 0.9)
    )


def _cand(eye, target):
    T = look_at_pose(np.array(eye, float), np.array(target, float))
    return ViewCandidate(
        np.zeros(7), Camera(intrinsics_from_fovy(50, 80, 60), 80, 60, T), np.array(target)
    )


class _Mapper:
    def __init__(self, gmap, stats):
        self.gmap, self.stats = gmap, stats


def test_cover_prefers_never_seen_gaussians():
    gmap = _two_patches()
    stats = ObservationStats(len(gmap))
    a = np.arange(len(gmap) // 2)
    for _ in range(5):  # patch A well covered from the front
        stats.add(a, gmap.means, np.array([0.4, -0.5, 0.5]))
    cands = [_cand([0.4, -0.5, 0.5], [1, -0.5, 0.5]), _cand([0.4, 0.5, 0.5], [1, 0.5, 0.5])]
    ctx = SelectionContext(gmap=gmap, mapper=_Mapper(gmap, stats))
    sa, _ = coverage_score(gmap, stats, cands[0].camera)
    sb, _ = coverage_score(gmap, stats, cands[1].camera)
    assert sa > 0.95 and sb == 0.0
    assert make_selector("cover", seed=0).select(cands, 1, ctx) == [1]


def test_cover_batch_rescores_after_each_pick():
    gmap = _two_patches()
    stats = ObservationStats(len(gmap))
    # B unseen; two candidates view B (nearly the same), one views A from a new side
    stats.add(np.arange(len(gmap) // 2), gmap.means, np.array([0.4, -0.5, 0.5]))
    cands = [
        _cand([0.4, 0.5, 0.5], [1, 0.5, 0.5]),
        _cand([0.42, 0.5, 0.52], [1, 0.5, 0.5]),
        _cand([0.5, -0.9, 0.5], [1, -0.5, 0.5]),
    ]
    ctx = SelectionContext(gmap=gmap, mapper=_Mapper(gmap, stats))
    picks = make_selector("cover", seed=0).select(cands, 2, ctx)
    # after one B view is taken, the other B view is covered; the oblique A view wins
    assert picks[0] in (0, 1) and picks[1] == 2
    assert stats.counts[len(gmap) // 2 :].sum() == 0  # the caller's statistics are untouched
