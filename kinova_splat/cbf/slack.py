"""Adaptive slack weight of the perception row (paper §III-C) and its ablation modes.

Soft rows are ``A u + δ ≥ b`` with cost ``½ ξ δ²``.  The weight follows::

    δ̄_k = λ δ̄_{k−1} + δ*_{k−1}                 (leaky integrator of realised slack)
    z_k  = μ δ̄_k + a exp(−d_k / d_0)            (urgency: neglect + frontier proximity)
    ξ_k  = ξ_min + (ξ_max − ξ_min)(1 − e^{−z_k}) (bounded, monotone)

``d_k`` is the perception row's frontier cue (``inf`` when unknown): by default the free run
ahead of the motion to the first voxel not known free, with ``frontier_mode = "path"`` the
paper's distance from the predicted path to the map frontier
(:class:`~kinova_splat.cbf.barriers.perception.PerceptionConfig`).
Modes: ``"adaptive"`` (above), ``"fixed"`` (ξ = ``xi_fixed``) and ``"hard"`` (no slack: soft
rows become hard).  With a slack the perception multiplier is ``λ_p = ξ_k δ*`` (KKT).

>>> w = SlackWeight()
>>> w.weight(frontier_distance=float("inf")) == w.xi_min
True
>>> w.observe(0.5); w.weight(float("inf")) > w.xi_min
True
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from kinova_splat.errors import ParameterError, ShapeError, UnknownNameError

MODES = ("adaptive", "fixed", "hard")


@dataclass
class SlackWeight:
    mode: str = "adaptive"
    xi_min: float = 1.0  # [cost / slack²]
    xi_max: float = 100.0
    leak: float = 0.9  # λ ∈ (0, 1)
    mu: float = 5.0  # gain on the integrated slack
    a: float = 2.0  # gain on frontier proximity
    d0: float = 0.2  # [m] frontier length scale
    xi_fixed: float = 10.0
    integrated: float = field(default=0.0, init=False)  # δ̄
    _last: float = field(default=0.0, init=False)  # δ*_{k−1}

    def __post_init__(self) -> None:
        if self.mode not in MODES:
            raise UnknownNameError(f"unknown slack mode {self.mode!r}; available: {list(MODES)}")
        if not 0.0 < self.xi_min < self.xi_max:
            raise ParameterError(f"need 0 < xi_min < xi_max, got {self.xi_min}, {self.xi_max}")
        if not 0.0 < self.leak < 1.0:
            raise ParameterError(f"leak λ must lie in (0, 1), got {self.leak}")
        if self.d0 <= 0:
            raise ParameterError(f"d0 must be positive, got {self.d0}")

    @property
    def hard(self) -> bool:
        return self.mode == "hard"

    def observe(self, slack) -> None:
        """Record the realised slack δ* of the last solve (sum over soft rows, ≥ 0)."""
        v = float(np.sum(np.maximum(np.asarray(slack, dtype=float), 0.0)))
        if not np.isfinite(v):
            raise ShapeError("slack: contains NaN or inf")
        self._last = v

    def weight(self, frontier_distance: float = float("inf")) -> float:
        """ξ_k for this step (updates the integrator with the last observed slack)."""
        if self.mode == "fixed":
            return float(self.xi_fixed)
        if self.mode == "hard":
            return float("inf")
        d = float(frontier_distance)
        if np.isnan(d) or d < 0:
            raise ShapeError(f"frontier_distance must be ≥ 0 or inf, got {d}")
        self.integrated = self.leak * self.integrated + self._last
        z = self.mu * self.integrated + self.a * np.exp(-d / self.d0)
        return float(self.xi_min + (self.xi_max - self.xi_min) * (1.0 - np.exp(-z)))

    def reset(self) -> None:
        self.integrated = 0.0
        self._last = 0.0
