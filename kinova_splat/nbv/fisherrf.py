"""FisherRF selector: the highest expected information gain, greedy batch.

Scores each candidate view by ``Σ_j H_obs[j] / (H_prior[j] + λ)`` over every map
parameter (means, log-scales, opacity, colour; RGB and depth) against the mapper's
Fisher prior (:mod:`kinova_splat.splat.info.fisher`); a batch is greedy: after each pick the
picked view's ``H_obs`` is added to a copy of the prior and the rest are re-scored.
Views are scored at ``resolution`` (default 80×60).

As FisherRF does, the prior is recomputed before each selection on the *current* map from
every integrated view (``recompute_prior=True``, default: the mapper's
:meth:`~kinova_splat.splat.mapping.mapper.OnlineMapper.recompute_fisher_prior`); the
accumulated prior (each view's information about the map as it was when the view was
integrated) gives Gaussians seeded after a view no information from it, so they weigh
up to ``1/λ``.  ``prior_time_s`` sums the wall time of the recomputations.
"""

from __future__ import annotations

from kinova_splat.errors import KinovaSplatError
from kinova_splat.nbv.selector import SelectionContext, ViewSelector, register
from kinova_splat.splat.info.fisher import greedy_select


@register
class FisherRFSelector(ViewSelector):
    name = "fisherrf"

    def __init__(
        self,
        seed: int = 0,
        resolution=(80, 60),
        weight_rgb=1.0,
        weight_depth=1.0,
        recompute_prior: bool = True,
        **params,
    ):
        super().__init__(seed, **params)
        self.resolution = tuple(resolution)
        self.weight_rgb, self.weight_depth = float(weight_rgb), float(weight_depth)
        self.recompute_prior = bool(recompute_prior)
        self.prior_time_s = 0.0  # total wall time of the prior recomputations

    def select(self, candidates, k: int, context: SelectionContext) -> list[int]:
        k = self._check(candidates, k)
        mapper = context.mapper
        gmap = context.gmap if context.gmap is not None else getattr(mapper, "gmap", None)
        prior = getattr(mapper, "fisher_prior", None) or context.extra.get("fisher_prior")
        if gmap is None or prior is None:
            raise KinovaSplatError("fisherrf: needs the map and its Fisher prior (context.mapper)")
        if self.recompute_prior and hasattr(mapper, "recompute_fisher_prior"):
            self.prior_time_s += mapper.recompute_fisher_prior()  # as FisherRF: current map
        chosen, gains = greedy_select(
            gmap,
            prior,
            [c.camera for c in candidates],
            k,
            resolution=self.resolution,
            weight_rgb=self.weight_rgb,
            weight_depth=self.weight_depth,
        )
        for i, g in zip(chosen, gains):
            candidates[i].info["eig"] = g
        return chosen
