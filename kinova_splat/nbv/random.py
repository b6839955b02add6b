"""Random selector: uniform over the reachable candidates, reproducible under a seed."""

from __future__ import annotations

from kinova_splat.nbv.selector import SelectionContext, ViewSelector, register


@register
class RandomSelector(ViewSelector):
    name = "random"

    def select(self, candidates, k: int, context: SelectionContext) -> list[int]:
        k = self._check(candidates, k)
        return [int(i) for i in self.rng.choice(len(candidates), size=k, replace=False)]
