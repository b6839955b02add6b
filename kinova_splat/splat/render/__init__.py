"""Differentiable RGB-D rendering of a Gaussian map.

The public API (:mod:`.rasterizer`: forward, backward, diagonal Fisher) over the numba
kernels (:mod:`._kernels`), with a slow PyTorch reference of the same model
(:mod:`.reference`) that the tests compare against; :mod:`.types` holds the result types.

>>> from kinova_splat.splat.render import render, render_backward, render_fisher_diag
"""

from kinova_splat.splat.render.rasterizer import (
    BACKENDS,
    gsplat_available,
    render,
    render_backward,
    render_fisher_diag,
    set_threads,
)
from kinova_splat.splat.render.types import (
    DEPTH_MIN_ALPHA,
    NEAR,
    FisherDiag,
    RenderGrads,
    RenderOutput,
)

__all__ = [
    "BACKENDS",
    "DEPTH_MIN_ALPHA",
    "NEAR",
    "FisherDiag",
    "RenderGrads",
    "RenderOutput",
    "gsplat_available",
    "render",
    "render_backward",
    "render_fisher_diag",
    "set_threads",
]
