"""The per-frame context the numba kernels of :mod:`._kernels` read (private).

A render of one map seen by one camera goes through three stages, and each stage hands
the kernels one packed, typed structure instead of a dozen loose arrays:

* :class:`View` (the inputs, float64): the map parameters and the camera.  Read by the
  projection (:func:`._kernels.preprocess`) and the chain rule back to the parameters
  (:func:`._kernels.gauss_backward`, ``gauss_backward_twist``, ``gauss_jacobians``, which
  also take the depth order ``Frame.order``).
* :class:`Projected` (per Gaussian, full map order, float64): what the projection
  computes, from which the Python side sorts and :func:`._kernels.pack` gathers.
* :class:`Frame` (the raster context): the depth-sorted, packed visible Gaussians, their
  per-tile lists, the pixel grid, the compositing constants and the forward state
  (``T_final``, ``last``) that the forward raster writes and the backward replays.  Every
  raster kernel (``raster_forward``, ``raster_backward``, ``raster_forward_eig``,
  ``raster_eig``) takes a :class:`Frame` first.

These are :class:`typing.NamedTuple` classes: numba compiles them as (heterogeneous)
named tuples, passes them without copying, caches the kernels that take them
(``cache=True``), and a kernel is compiled once per combination of field types (here:
once per raster precision).  Their fields are arrays and scalars only: a ``prange`` loop
unpacks a tuple it captures into its fields, one level deep, so a tuple nested in
another cannot be used inside one; and a ``prange`` body must not store through a field
(numba may drop the store; see the notes in :mod:`._kernels`).
``rasterizer._prepare_numba`` builds them.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np


class View(NamedTuple):
    """Map parameters and camera of one frame (everything float64)."""

    means: np.ndarray  # [N, 3] world
    quats: np.ndarray  # [N, 4] (w, x, y, z), normalised in the kernels
    log_scales: np.ndarray  # [N, 3]
    opacity_logits: np.ndarray  # [N]
    Wcw: np.ndarray  # [3, 3] camera-from-world rotation
    tcw: np.ndarray  # [3] camera-from-world translation
    fx: float  # intrinsics [px]
    fy: float
    cx: float
    cy: float
    width: int  # image size [px]
    height: int
    near: float  # near plane [m]: means with camera z < near are culled


class Projected(NamedTuple):
    """Per-Gaussian outputs of :func:`._kernels.preprocess` (map order, float64 unless noted)."""

    uv: np.ndarray  # [N, 2] projected mean (u, v) [px]
    z: np.ndarray  # [N] camera z of the mean [m]
    conic: np.ndarray  # [N, 3] (a, b, c) of the inverse 2D covariance
    opac: np.ndarray  # [N] opacity sigmoid(logit)
    radius: np.ndarray  # [N] int64, 3σ radius [px]
    kk: np.ndarray  # [N] Mahalanobis² bound of the alpha >= 1/255 ellipse (with margin)
    rect: np.ndarray  # [N, 4] int64 pixel rectangle (x0, x1, y0, y1), end exclusive; empty: culled


class Frame(NamedTuple):
    """Raster context of one frame: sorted visible Gaussians, tiles, pixels, forward state.

    ``m`` visible Gaussians (depth order), ``M`` (tile, Gaussian) instances, ``H x W``
    pixels; "raster dtype" is the ``precision`` of the render (float32 or float64)."""

    order: np.ndarray  # [m] int64, map index of each sorted Gaussian
    P: np.ndarray  # [m, NPACK] raster dtype, columns PU..PPMIN of _kernels (u, v, conic, o, ...)
    omo: np.ndarray  # [m] float64, 1 - opacity, from the logit (exact for near-opaque ones)
    rect: np.ndarray  # [m, 4] int64, pixel rectangle (x0, x1, y0, y1) of each sorted Gaussian
    inst: np.ndarray  # [M] int64, sorted Gaussian of each instance, tile by tile, depth order
    tile_start: np.ndarray  # [n_tiles + 1] int64, tile t owns inst[tile_start[t]:tile_start[t+1]]
    tile_order: np.ndarray  # [n_tiles] int64, order the prange deals the tiles in (balance)
    n_tx: int  # tiles per image row
    xc: np.ndarray  # [W] raster dtype, pixel-centre x (col + 0.5)
    yc: np.ndarray  # [H] raster dtype, pixel-centre y (row + 0.5)
    consts: np.ndarray  # [3] raster dtype, (alpha_max, alpha_min, T_min)
    T_final: np.ndarray  # [H, W] raster dtype, transmittance after compositing (forward writes)
    last: np.ndarray  # [H, W] int32, 1 + tile-list position of the last contribution (0: none)


class EigWeights(NamedTuple):
    """Weights of the appearance-EIG raster kernels (float64), see :mod:`..info.eig_grad`."""

    wa: np.ndarray  # [m] per sorted Gaussian: colour weight times the RGB channel weight
    wo: np.ndarray  # [m] per sorted Gaussian: opacity weight
    chw: np.ndarray  # [5] channel weights of (r, g, b, depth_raw, alpha)
