"""The renderer's result types and constants, shared by the fast path and the reference.

See :mod:`kinova_splat.splat.render.rasterizer` for the forward model they describe.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

NEAR = 0.01  # [m] default near plane
DEPTH_MIN_ALPHA = 0.5  # depth is valid where alpha > this


@dataclass
class RenderOutput:
    """Rendered images; see the module docstring for their definitions."""

    rgb: np.ndarray  # [H, W, 3] composited colour (+ background if given)
    depth: np.ndarray  # [H, W] m, depth_raw / alpha where alpha > depth_min_alpha, else 0
    alpha: np.ndarray  # [H, W] accumulated opacity in [0, 1)
    depth_raw: np.ndarray  # [H, W] m·(opacity), Σ w_i z_i
    n_contrib: np.ndarray | None = None  # [H, W] int, Gaussians composited per pixel (numba)
    _ctx: Any = field(default=None, repr=False)  # forward state reused by the backward


@dataclass
class RenderGrads:
    """dL/d(parameters) of a scalar loss L, same shapes as the :class:`GaussianMap` fields."""

    means: np.ndarray  # [N, 3]
    quats: np.ndarray  # [N, 4] (orthogonal to the unit quaternion)
    log_scales: np.ndarray  # [N, 3]
    opacity_logits: np.ndarray  # [N]
    colors: np.ndarray  # [N, 3]
    cam_twist: np.ndarray  # [6] (v, ω) of T_world_cam · exp(ξ^)


@dataclass
class FisherDiag:
    """Diagonal Fisher information per parameter, same shapes as the map fields."""

    means: np.ndarray  # [N, 3]
    quats: np.ndarray  # [N, 4]
    log_scales: np.ndarray  # [N, 3]
    opacity_logits: np.ndarray  # [N]
    colors: np.ndarray  # [N, 3]
