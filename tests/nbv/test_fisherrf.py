import numpy as np

from kinova_splat.camera import Camera, intrinsics_from_fovy
from kinova_splat.nbv import SelectionContext, ViewCandidate, look_at_pose, make_selector
from kinova_splat.splat import GaussianMap
from kinova_splat.splat.info.fisher import FisherPrior, eig, observed_fisher


def _scene():
    """Patch A (y = -0.5) and patch B (y = +0.5) one metre ahead along +x."""
    g = np.linspace(-0.1, 0.1, 10)
    Y, Z = np.meshgrid(g, g)
    pa = np.stack([np.ones(Y.size), Y.ravel() - 0.5, Z.ravel() + 0.5], axis=1)
    means = np.concatenate([pa, pa + [0.0, 1.0, 0.0]])
    n = len(means)
    rng = np.random.default_rng(0)
    return GaussianMap.from_arrays(
        means, np.full((n, 3), 0.02), rng.uniform(0.2, 0.8, (n, 3)), np.full(n, 0.8)
    )


def _cand(eye, target):
    T = look_at_pose(np.array(eye, float), np.array(target, float))
    return ViewCandidate(
        np.zeros(7), Camera(intrinsics_from_fovy(50, 40, 30), 40, 30, T), np.array(target)
    )


class _Mapper:
    def __init__(self, gmap, prior):
        self.gmap, self.fisher_prior = gmap, prior


def test_first_pick_is_the_highest_eig_and_the_batch_rescores():
    gmap = _scene()
    prior = FisherPrior(len(gmap))
    # patch A observed well already
    seen = _cand([0.3, -0.5, 0.5], [1, -0.5, 0.5]).camera
    for _ in range(3):
        prior.add(observed_fisher(gmap, seen), seen.width * seen.height)
    cands = [
        _cand([0.35, -0.5, 0.5], [1, -0.5, 0.5]),  # A again: low gain
        _cand([0.35, 0.5, 0.5], [1, 0.5, 0.5]),  # B: high gain
        _cand([0.37, 0.5, 0.52], [1, 0.5, 0.5]),  # B again, nearly the same view
        _cand([0.4, -0.9, 0.5], [1, -0.5, 0.5]),  # A from a new angle
    ]
    scores = [eig(gmap, prior, c.camera) for c in cands]
    sel = make_selector("fisherrf", seed=0, resolution=(40, 30))
    picks = sel.select(cands, 2, SelectionContext(gmap=gmap, mapper=_Mapper(gmap, prior)))
    assert picks[0] == int(np.argmax(scores))
    # after taking one view of B, the second B view is no longer worth much: re-scored
    second_b = 2 if picks[0] == 1 else 1
    assert scores[second_b] > max(scores[0], scores[3])  # without re-scoring it would be next
    assert picks[1] != second_b
    assert prior.n_views == 3  # the caller's prior is not modified
