"""COVER selector: the view whose rendered direction coverage is lowest.

Every Gaussian keeps counts over 128 Fibonacci-sphere direction bins (the mapper's
:class:`~kinova_splat.splat.mapping.observations.ObservationStats`).  For a candidate view a
Gaussian's coverage is the maximum of ``(cos + 1)/2`` between the direction from the
candidate's centre to the Gaussian and its non-empty bins (0 if never seen).  The
coverage is rendered as a colour channel; the view's score is its mean over pixels
with accumulated alpha above ``min_alpha`` (the per-pixel value is ``C / alpha``, the
alpha-weighted mean coverage along the ray), and the **lowest** score wins.  A view
that renders no map pixel scores 0 (nothing it sees is covered).

Batches are greedy: after each pick, the Gaussians visible from the picked view are
added to a copy of the statistics from that view's centre, and the rest are re-scored.
Scores are rendered at ``resolution`` (default 80×60) for speed.
"""

from __future__ import annotations

import numpy as np

from kinova_splat.errors import KinovaSplatError
from kinova_splat.nbv.selector import SelectionContext, ViewSelector, register
from kinova_splat.splat.gaussian_map import GaussianMap
from kinova_splat.splat.mapping.observations import ObservationStats, visible_gaussians
from kinova_splat.splat.render import render


def coverage_score(
    gmap: GaussianMap, stats: ObservationStats, camera, min_alpha: float = 0.05
) -> tuple[float, np.ndarray]:
    """(score, rendered depth) of one camera; see the module docstring."""
    cov = stats.coverage(gmap.means, camera.position)
    shaded = GaussianMap(
        gmap.means, gmap.quats, gmap.log_scales, gmap.opacity_logits, np.repeat(cov[:, None], 3, 1)
    )
    out = render(shaded, camera)
    mask = out.alpha > min_alpha
    if not mask.any():
        return 0.0, out.depth
    per_pixel = out.rgb[..., 0][mask] / out.alpha[mask]
    return float(per_pixel.mean()), out.depth


@register
class CoverSelector(ViewSelector):
    name = "cover"

    def __init__(self, seed: int = 0, resolution=(80, 60), min_alpha: float = 0.05, **params):
        super().__init__(seed, **params)
        self.resolution = tuple(resolution)
        self.min_alpha = float(min_alpha)

    def select(self, candidates, k: int, context: SelectionContext) -> list[int]:
        k = self._check(candidates, k)
        gmap = context.gmap if context.gmap is not None else getattr(context.mapper, "gmap", None)
        stats = getattr(context.mapper, "stats", None) or context.extra.get("stats")
        if gmap is None or stats is None:
            raise KinovaSplatError("cover: needs the map and its ObservationStats (context.mapper)")
        stats = stats.copy()
        cams = [c.camera.scaled(*self.resolution) for c in candidates]
        chosen: list[int] = []
        for _ in range(k):
            best, best_score, best_depth = None, np.inf, None
            # random order breaks ties reproducibly
            for i in self.rng.permutation(len(cams)):
                if i in chosen:
                    continue
                s, depth = coverage_score(gmap, stats, cams[i], self.min_alpha)
                candidates[i].info["cover_score"] = s
                if s < best_score:
                    best, best_score, best_depth = int(i), s, depth
            if best is None:  # every candidate already chosen
                break
            chosen.append(best)
            seen = visible_gaussians(gmap.means, cams[best], best_depth)
            stats.add(seen, gmap.means, cams[best].position)
        return chosen
