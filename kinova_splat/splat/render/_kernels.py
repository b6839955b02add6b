"""Numba kernels of the CPU Gaussian-splat rasteriser (private; see :mod:`.render`).

Pipeline (one call of :func:`kinova_splat.splat.render.render`):

1. :func:`preprocess` (float64, prange over Gaussians): camera-frame mean, EWA 2D
   covariance + 0.3 px low-pass, conic, opacity, 3σ radius, and the pixel rectangle a
   Gaussian may touch (the 3σ square intersected with the bounding box of its
   ``alpha >= 1/255`` ellipse, clipped to the image).
2. Python: depth sort (stable, by camera z) of the Gaussians with a non-empty rectangle;
   :func:`pack` gathers them in that order into a compact array of the raster ``dtype``.
3. :func:`bin_count` / :func:`bin_fill` (prange over tile rows): per-16x16-tile lists of
   sorted indices, kept only when the tile's pixel centres meet the alpha ellipse
   (exact rectangle-ellipse test).  Filling in sorted order keeps every list depth sorted.
4. :func:`raster_forward` (prange over tiles): front-to-back compositing (:func:`_sweep`),
   Gaussian-major inside a tile (each Gaussian visits only the pixels of its rectangle).
5. :func:`raster_backward` (prange over tiles): back-to-front replay; the gradient of each
   (tile, Gaussian) instance goes to its own slot, so no atomics are needed.  With
   ``fisher=True`` the same per-pixel derivatives are mapped through each Gaussian's
   parameter Jacobian and squared before being summed over pixels (diagonal Fisher).
6. :func:`reduce_instances` (serial) sums the slots per Gaussian;
   :func:`gauss_backward` (float64, prange over Gaussians) chains them to the map
   parameters and to the camera twist (:func:`gauss_backward_twist`: the twist only).

Appearance EIG (:mod:`.eig_grad`): :func:`raster_forward_eig` replaces step 4 (same
contributions; per-pixel EIG term and the totals its reverse pass needs) and
:func:`raster_eig` replaces step 5 (dEIG/d(u, v, conic, o, z, colour) into the same
instance slots), so steps 1-3 and 6 are shared.

Structure: the kernels take the packed per-frame structures of :mod:`._frame` (``View``
for the projection and the chain rule, ``Frame`` for the raster).  The compositing loop
(the instances of a tile in depth order, each Gaussian's row spans, alpha at a pixel,
the transmittance update and the early-termination rule) is written once, in
:func:`_sweep`.  Each raster kernel ``raster_X`` is a ``prange`` over tiles calling
``_X_tile``, which allocates and loads the tile's buffers, calls ``_X_run`` (the sweep,
front to back or back to front, with the kernel's inlined hooks ``begin`` / ``visit`` /
``end``: what the kernel does with an instance and with each contribution) and writes
the tile's outputs.  Per-contribution math lives in small inlined helpers shared by the
forward, backward and Fisher kernels.  fastmath is off: the results match the PyTorch
reference to float32 round-off and the kernels are deterministic for a given thread
count.

Numba notes (0.68), both measured:

* ``_X_run`` is compiled with ``_nrt=False`` (no reference counting; it allocates
  nothing and only borrows the arrays of its caller).  With reference counting on, each
  inlined call of a multi-branch hook that takes arrays costs an incref/decref pair per
  array per pixel (atomic operations numba's pruning pass does not remove): the backward
  raster ran 2.2x slower than with the loop written out by hand; without, at par.
* Inside a ``prange`` body, a store into an array reached through a named-tuple
  attribute or through tuple unpacking may be silently dropped (the parfor pass loses
  the alias).  So the ``prange`` bodies only call a per-tile (or per-chunk) ``@njit``
  function, or write to arrays bound to a plain name before the loop.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

TILE = 16
ALPHA_MAX = 0.999
ALPHA_MIN = 1.0 / 255.0
T_MIN = 1e-4
LOWPASS = 0.3
SIGMA_CUT = 3.0
GUARD = 1.3  # cull means projecting beyond 1.3x the image half-extent from its centre

# columns of the packed per-Gaussian array P [n_vis, NPACK] (raster dtype)
PU, PV, PA, PB, PC, PO, PZ, PR, PG, PBL, PPMIN = range(11)
NPACK = 11
# columns of the per-instance / per-Gaussian intermediate gradient [*, NINT]
GU, GV, GA, GB, GC, GO, GZ, GR, GG, GBL = range(10)
NINT = 10
# intermediate quantities whose Jacobian w.r.t. (means, quats, log_scales) the Fisher pass
# uses: rows (u, v, a, b, c, z) of JAC [n_vis, 6, 10]
NGEO = 6
NTHETA = 14  # means 3, quats 4, log_scales 3, opacity_logit 1, colors 3
SCRATCH = 128  # float64 scratch per chunk of Gaussians (views, no per-Gaussian allocation)
NCHUNK = 64  # chunks of Gaussians per per-Gaussian parallel loop
_LIVE = 2**31 - 1  # stop[] of a pixel that has not terminated (int32 max)
# the per-tile functions are called from prange bodies, which numba compiles with the numpy
# error model (no ZeroDivisionError checks); a plain @njit would check every division
TILE_ERROR_MODEL = "numpy"
# options of the _X_run functions (the sweeps; see "Numba notes" above)
_RUN = dict(cache=True, error_model=TILE_ERROR_MODEL, _nrt=False)


# --------------------------------------------------------------------- geometry helpers
@njit(cache=True, inline="always")
def _rotmat(qw, qx, qy, qz, R):
    R[0, 0] = 1.0 - 2.0 * (qy * qy + qz * qz)
    R[0, 1] = 2.0 * (qx * qy - qw * qz)
    R[0, 2] = 2.0 * (qx * qz + qw * qy)
    R[1, 0] = 2.0 * (qx * qy + qw * qz)
    R[1, 1] = 1.0 - 2.0 * (qx * qx + qz * qz)
    R[1, 2] = 2.0 * (qy * qz - qw * qx)
    R[2, 0] = 2.0 * (qx * qz - qw * qy)
    R[2, 1] = 2.0 * (qy * qz + qw * qx)
    R[2, 2] = 1.0 - 2.0 * (qx * qx + qy * qy)


@njit(cache=True, inline="always")
def _project(view, i, S):
    """Camera-frame mean p [3], rotation R [3,3], scales s [3], camera cov Sc [3,3],
    EWA Jacobian J [2,3] and the low-passed 2D covariance (A, B, C) of Gaussian i of
    ``view`` (:class:`._frame.View`).

    The arrays are views into the scratch buffer S [SCRATCH] (no heap allocation)."""
    means, quats, log_scales, Wcw, tcw = view.means, view.quats, view.log_scales, view.Wcw, view.tcw
    fx, fy = view.fx, view.fy
    p = S[0:3]
    R = S[3:12].reshape((3, 3))
    s = S[12:15]
    M = S[15:24].reshape((3, 3))
    Sc = S[24:33].reshape((3, 3))
    J = S[33:39].reshape((2, 3))
    T = S[39:45].reshape((2, 3))
    for r in range(3):
        p[r] = Wcw[r, 0] * means[i, 0] + Wcw[r, 1] * means[i, 1] + Wcw[r, 2] * means[i, 2] + tcw[r]
    qn = math.sqrt(quats[i, 0] ** 2 + quats[i, 1] ** 2 + quats[i, 2] ** 2 + quats[i, 3] ** 2)
    _rotmat(quats[i, 0] / qn, quats[i, 1] / qn, quats[i, 2] / qn, quats[i, 3] / qn, R)
    for k in range(3):
        s[k] = math.exp(log_scales[i, k])
    # M = W R diag(s): camera-frame covariance Sc = M M^T
    for r in range(3):
        for k in range(3):
            M[r, k] = (Wcw[r, 0] * R[0, k] + Wcw[r, 1] * R[1, k] + Wcw[r, 2] * R[2, k]) * s[k]
    for r in range(3):
        for k in range(3):
            Sc[r, k] = M[r, 0] * M[k, 0] + M[r, 1] * M[k, 1] + M[r, 2] * M[k, 2]
    z = p[2]
    J[:] = 0.0
    J[0, 0] = fx / z
    J[0, 2] = -fx * p[0] / (z * z)
    J[1, 1] = fy / z
    J[1, 2] = -fy * p[1] / (z * z)
    # T = J Sc (2x3); Sigma2 = T J^T
    for r in range(2):
        for k in range(3):
            T[r, k] = J[r, 0] * Sc[0, k] + J[r, 1] * Sc[1, k] + J[r, 2] * Sc[2, k]
    A = T[0, 0] * J[0, 0] + T[0, 1] * J[0, 1] + T[0, 2] * J[0, 2] + LOWPASS
    B = T[0, 0] * J[1, 0] + T[0, 1] * J[1, 1] + T[0, 2] * J[1, 2]
    C = T[1, 0] * J[1, 0] + T[1, 1] * J[1, 1] + T[1, 2] * J[1, 2] + LOWPASS
    return p, R, s, Sc, J, A, B, C


@njit(cache=True, inline="always")
def _ellipse_hits(u, v, a, b, c, k, x0, x1, y0, y1):
    """Whether min over the pixel centres' rectangle (pixels x0..x1-1, y0..y1-1) of the
    Mahalanobis form a dx² + 2b dx dy + c dy² is <= k (convex: minimum on the boundary
    unless the centre is inside)."""
    lx = x0 + 0.5 - u
    hx = x1 - 0.5 - u
    ly = y0 + 0.5 - v
    hy = y1 - 0.5 - v
    if lx <= 0.0 <= hx and ly <= 0.0 <= hy:
        return True
    best = np.inf
    for e in range(2):
        dx = lx if e == 0 else hx
        dy = min(max(-b * dx / c, ly), hy)
        best = min(best, a * dx * dx + 2.0 * b * dx * dy + c * dy * dy)
        dy = ly if e == 0 else hy
        dx = min(max(-b * dy / a, lx), hx)
        best = min(best, a * dx * dx + 2.0 * b * dx * dy + c * dy * dy)
    return best <= k


# --------------------------------------------------------------------- 1. preprocess
@njit(cache=True, parallel=True)
def preprocess(view, pr):
    """Project the Gaussians of ``view`` (:class:`._frame.View`) into the per-Gaussian
    outputs ``pr`` (:class:`._frame.Projected`); ``rect[i] = (x0, x1, y0, y1)`` (pixel
    indices, end exclusive) is empty (x0 == x1 == 0) for culled Gaussians."""
    fx, fy, cx, cy, width, height = view.fx, view.fy, view.cx, view.cy, view.width, view.height
    near, opacity_logits = view.near, view.opacity_logits
    # outputs: bound to plain names before the prange (see the numba caveat above)
    uv = pr.uv
    z = pr.z
    conic = pr.conic
    opac = pr.opac
    radius = pr.radius
    kk = pr.kk
    rect = pr.rect
    n = view.means.shape[0]
    nch = min(n, NCHUNK)
    for ch in prange(nch):
        S = np.empty(SCRATCH)
        for i in range(ch * n // nch, (ch + 1) * n // nch):
            rect[i, 0] = 0
            rect[i, 1] = 0
            rect[i, 2] = 0
            rect[i, 3] = 0
            p, R, s, Sc, J, A, B, C = _project(view, i, S)
            zc = p[2]
            z[i] = zc
            if not zc >= near:
                continue
            u = fx * p[0] / zc + cx
            v = fy * p[1] / zc + cy
            # guard band: a mean far outside the view (e.g. beside the camera, where the
            # linearised projection blows up to cover the whole image) is culled
            if abs(u - cx) > GUARD * max(cx, width - cx) or abs(v - cy) > GUARD * max(
                cy, height - cy
            ):
                continue
            uv[i, 0] = u
            uv[i, 1] = v
            det = A * C - B * B
            conic[i, 0] = C / det
            conic[i, 1] = -B / det
            conic[i, 2] = A / det
            lam = 0.5 * (A + C) + math.sqrt(0.25 * (A - C) ** 2 + B * B)
            r = math.ceil(SIGMA_CUT * math.sqrt(lam))
            radius[i] = r
            o = 1.0 / (1.0 + math.exp(-opacity_logits[i]))
            opac[i] = o
            k = 2.0 * math.log(255.0 * o)  # alpha >= 1/255  <=>  Mahalanobis² <= k
            if not k > 0.0:
                continue
            k = k * (1.0 + 1e-4) + 1e-4  # margin: the raster decides in float32
            kk[i] = k
            ex = min(float(r), math.sqrt(k * A) + 1e-3)
            ey = min(float(r), math.sqrt(k * C) + 1e-3)
            # pixels whose centre c + 0.5 lies within [u - e, u + e]
            x0 = max(math.ceil(u - ex - 0.5), 0.0)
            x1 = min(math.floor(u + ex - 0.5) + 1.0, float(width))
            y0 = max(math.ceil(v - ey - 0.5), 0.0)
            y1 = min(math.floor(v + ey - 0.5) + 1.0, float(height))
            if x0 < x1 and y0 < y1:
                rect[i, 0] = int(x0)
                rect[i, 1] = int(x1)
                rect[i, 2] = int(y0)
                rect[i, 3] = int(y1)


@njit(cache=True, parallel=True)
def pack(pr, order, colors, P, H64, rect_s):
    """Gather the visible Gaussians of ``pr`` (:class:`._frame.Projected`) in depth order:
    P (raster dtype), H64 = (u, v, a, b, c, k) in float64 for the tile test, and their
    rectangles."""
    uv, z, conic, opac, kk, rect = pr.uv, pr.z, pr.conic, pr.opac, pr.kk, pr.rect
    for j in prange(order.shape[0]):
        i = order[j]
        P[j, PU] = uv[i, 0]
        P[j, PV] = uv[i, 1]
        P[j, PA] = conic[i, 0]
        P[j, PB] = conic[i, 1]
        P[j, PC] = conic[i, 2]
        P[j, PO] = opac[i]
        P[j, PZ] = z[i]
        P[j, PR] = colors[i, 0]
        P[j, PG] = colors[i, 1]
        P[j, PBL] = colors[i, 2]
        # skip a pixel early when power < log(1/(255 o)) - margin (then alpha < 1/255 surely)
        P[j, PPMIN] = -math.log(255.0 * opac[i]) - 1e-3
        H64[j, 0] = uv[i, 0]
        H64[j, 1] = uv[i, 1]
        H64[j, 2] = conic[i, 0]
        H64[j, 3] = conic[i, 1]
        H64[j, 4] = conic[i, 2]
        H64[j, 5] = kk[i]
        for q in range(4):
            rect_s[j, q] = rect[i, q]


# --------------------------------------------------------------------- 3. binning
@njit(cache=True, inline="always")
def _tile_hit(H64, rect_s, j, tx, ty):
    x0 = max(tx * TILE, rect_s[j, 0])
    x1 = min(tx * TILE + TILE, rect_s[j, 1])
    y0 = max(ty * TILE, rect_s[j, 2])
    y1 = min(ty * TILE + TILE, rect_s[j, 3])
    return _ellipse_hits(
        H64[j, 0], H64[j, 1], H64[j, 2], H64[j, 3], H64[j, 4], H64[j, 5], x0, x1, y0, y1
    )


@njit(cache=True, parallel=True)
def bin_count(H64, rect_s, n_tx, n_ty, counts):
    """counts[ty * n_tx + tx] = number of sorted Gaussians touching that tile."""
    n = rect_s.shape[0]
    for ty in prange(n_ty):
        y0 = ty * TILE
        for j in range(n):
            if rect_s[j, 2] >= y0 + TILE or rect_s[j, 3] <= y0:
                continue
            for tx in range(rect_s[j, 0] // TILE, (rect_s[j, 1] - 1) // TILE + 1):
                if _tile_hit(H64, rect_s, j, tx, ty):
                    counts[ty * n_tx + tx] += 1


@njit(cache=True, parallel=True)
def bin_fill(H64, rect_s, n_tx, n_ty, tile_start, inst):
    """inst[tile_start[t]:tile_start[t+1]] = sorted indices touching tile t, ascending."""
    n = rect_s.shape[0]
    for ty in prange(n_ty):
        y0 = ty * TILE
        fill = tile_start[ty * n_tx : (ty + 1) * n_tx].copy()
        for j in range(n):
            if rect_s[j, 2] >= y0 + TILE or rect_s[j, 3] <= y0:
                continue
            for tx in range(rect_s[j, 0] // TILE, (rect_s[j, 1] - 1) // TILE + 1):
                if _tile_hit(H64, rect_s, j, tx, ty):
                    inst[fill[tx]] = j
                    fill[tx] += 1


# --------------------------------------------------------------------- 4. compositing
@njit(cache=True, inline="always")
def _power(P, j, dx, dy):
    """-½ dᵀ Σ₂⁻¹ d of sorted Gaussian j at offset d = (dx, dy) = pixel centre - mean."""
    return -0.5 * (P[j, PA] * dx * dx + P[j, PC] * dy * dy) - P[j, PB] * dx * dy


@njit(cache=True, inline="always")
def _row_span(P, j, dy, u, pmin, xa, xb):
    """Columns [xa', xb') of the row at offset dy where power >= pmin may hold (solving the
    quadratic in dx), within [xa, xb).  Conservative; the per-pixel tests still decide."""
    a, b = P[j, PA], P[j, PB]
    q = b * dy
    disc = q * q - a * (P[j, PC] * dy * dy + 2 * pmin)
    if disc < 0:
        return 0, 0
    sd = math.sqrt(disc)
    lo = math.ceil(u + (-q - sd) / a - 0.5005)
    hi = math.floor(u + (-q + sd) / a - 0.4995) + 1
    return max(xa, lo), min(xb, hi)


def balanced_tile_order(counts, n_threads):
    """Tiles by decreasing work, dealt round-robin so that each thread's contiguous prange
    chunk gets a similar share (numba's prange splits the range statically)."""
    by_work = np.argsort(-counts, kind="stable")
    return np.concatenate([by_work[k::n_threads] for k in range(n_threads)])


@njit(cache=True, inline="always")
def _tile_box(fr, t):
    """Pixel box ``[x0, x1) x [y0, y1)`` of tile t (clipped to the image)."""
    x0 = (t % fr.n_tx) * TILE
    y0 = (t // fr.n_tx) * TILE
    return x0, y0, min(x0 + TILE, fr.xc.shape[0]), min(y0 + TILE, fr.yc.shape[0])


@njit(cache=True, inline="always")
def _front_step(T, li, one_m, tmin):
    """Front to back: (T in front of the Gaussian, T behind it, whether the pixel takes it).

    The early-termination rule: a pixel stops *before* the first Gaussian that would
    bring its transmittance below T_min."""
    T_new = T[li] * one_m
    return T[li], T_new, not T_new < tmin


@njit(cache=True, inline="always")
def _back_step(T, li, one_m, tmin):
    """Back to front (replay from the final T): (T in front, T in front, True)."""
    Ti = T[li] / one_m
    return Ti, Ti, True


@njit(cache=True, inline="always")
def _sweep(fr, t, front, step, T, last, stop, state, begin, visit, end):
    """The compositing loop of every raster kernel, over the instances of tile t.

    Instance k = sorted Gaussian j at position pos of the tile's (depth-sorted) list,
    taken front to back (``front``) or back to front.  Per instance: ``g = begin(fr,
    state, j)``; then, for every pixel li of the tile that j contributes to,
    ``visit(fr, state, g, j, li, dx, dy, power, oG, alpha, T_front, one_m)`` with d =
    pixel centre - mean, power = -½ dᵀ Σ₂⁻¹ d, oG = o·exp(power), alpha = min(oG,
    alpha_max), T_front = the transmittance in front of j and one_m = 1 - alpha; then
    ``end(fr, state, g, k, j)``.

    j contributes to pixel li iff li is in j's row spans, alpha >= alpha_min and the
    pixel is live (pos < stop[li]).  ``step`` updates the per-tile transmittance T:
    :func:`_front_step` (forward; enter with T = 1, last = 0, stop = _LIVE) stops a pixel
    by the early-termination rule (stop[li] = pos) and records last[li] = pos + 1 of each
    contribution, the sweep ending once every pixel stopped; :func:`_back_step` (replay;
    enter with T = T_final and stop = last = the forward's) divides by 1 - alpha.

    The hooks are inlined (``inline="always"``) and run inside an ``_X_run`` function
    compiled without reference counting: they must not allocate."""
    x0, y0, x1, y1 = _tile_box(fr, t)
    tw = x1 - x0
    npix = tw * (y1 - y0)
    P, rect, xc, yc = fr.P, fr.rect, fr.xc, fr.yc
    amax, amin, tmin = fr.consts[0], fr.consts[1], fr.consts[2]
    one = amax - amax + 1
    s = fr.tile_start[t]
    n = fr.tile_start[t + 1] - s
    ndone = 0
    for q in range(n):
        pos = q if front else n - 1 - q
        k = s + pos
        j = fr.inst[k]
        u, v, pmin, oj = P[j, PU], P[j, PV], P[j, PPMIN], P[j, PO]
        g = begin(fr, state, j)
        for py in range(max(rect[j, 2], y0), min(rect[j, 3], y1)):
            dy = yc[py] - v
            row = (py - y0) * tw - x0
            xa, xb = _row_span(P, j, dy, u, pmin, max(rect[j, 0], x0), min(rect[j, 1], x1))
            for px in range(xa, xb):
                li = row + px
                if pos >= stop[li]:
                    continue
                dx = xc[px] - u
                power = _power(P, j, dx, dy)
                if power < pmin:  # then alpha < 1/255 for sure: skip the exp
                    continue
                oG = oj * math.exp(power)
                alpha = min(oG, amax)
                if alpha < amin:
                    continue
                one_m = one - alpha
                T_front, T_new, live = step(T, li, one_m, tmin)
                if not live:
                    stop[li] = pos
                    ndone += 1
                    continue
                visit(fr, state, g, j, li, dx, dy, power, oG, alpha, T_front, one_m)
                T[li] = T_new
                if front:
                    last[li] = pos + 1
        end(fr, state, g, k, j)
        if front and ndone == npix:
            break


@njit(cache=True, inline="always")
def _sweep_front(fr, t, T, last, stop, state, begin, visit, end):
    """:func:`_sweep` front to back (the forward passes)."""
    _sweep(fr, t, True, _front_step, T, last, stop, state, begin, visit, end)


@njit(cache=True, inline="always")
def _sweep_back(fr, t, T, last, state, begin, visit, end):
    """:func:`_sweep` back to front from the forward's T_final and last (the replays)."""
    _sweep(fr, t, False, _back_step, T, last, last, state, begin, visit, end)


@njit(cache=True, inline="always")
def _no_end(fr, state, g, k, j):
    pass


@njit(cache=True, inline="always")
def _rgbz(fr, state, j):
    """(z, r, g, b) of sorted Gaussian j."""
    P = fr.P
    return P[j, PZ], P[j, PR], P[j, PG], P[j, PBL]


@njit(cache=True, inline="always")
def _forward_visit(fr, state, g, j, li, dx, dy, power, oG, alpha, T_front, one_m):
    C, D, cnt = state
    zj, cr, cg, cb = g
    w = alpha * T_front
    C[li, 0] += w * cr
    C[li, 1] += w * cg
    C[li, 2] += w * cb
    D[li] += w * zj
    cnt[li] += 1


@njit(cache=True, parallel=True)
def raster_forward(fr, out_C, out_D, out_A, out_n):
    """Front-to-back compositing of the frame ``fr`` (:func:`_sweep`), Gaussian-major
    inside a tile (each Gaussian visits only the pixels of its rectangle).

    Outputs per pixel: raw colour C, raw depth D = Σ w z, alpha A = Σ w and ``n`` = the
    number of contributing Gaussians; the forward state ``fr.T_final`` (final
    transmittance) and ``fr.last`` (1 + position in its tile list of the last
    contributing Gaussian, 0: none) are written for the replays."""
    for it in prange(fr.tile_start.shape[0] - 1):
        _forward_tile(fr, fr.tile_order[it], out_C, out_D, out_A, out_n)


@njit(cache=True, error_model=TILE_ERROR_MODEL)
def _forward_tile(fr, t, out_C, out_D, out_A, out_n):
    """Tile t of :func:`raster_forward`."""
    one = fr.consts[0] - fr.consts[0] + 1
    x0, y0, x1, y1 = _tile_box(fr, t)
    tw = x1 - x0
    npix = tw * (y1 - y0)
    T = np.ones(npix, dtype=fr.xc.dtype)
    C = np.zeros((npix, 3), dtype=fr.xc.dtype)
    D = np.zeros(npix, dtype=fr.xc.dtype)
    last = np.zeros(npix, dtype=np.int32)
    cnt = np.zeros(npix, dtype=np.int32)
    stop = np.full(npix, _LIVE, dtype=np.int32)
    _forward_run(fr, t, T, last, stop, (C, D, cnt))
    for py in range(y0, y1):
        for px in range(x0, x1):
            li = (py - y0) * tw + px - x0
            out_C[py, px, 0] = C[li, 0]
            out_C[py, px, 1] = C[li, 1]
            out_C[py, px, 2] = C[li, 2]
            out_D[py, px] = D[li]
            out_A[py, px] = one - T[li]
            fr.T_final[py, px] = T[li]
            fr.last[py, px] = last[li]
            out_n[py, px] = cnt[li]


@njit(**_RUN)
def _forward_run(fr, t, T, last, stop, state):
    _sweep_front(fr, t, T, last, stop, state, _rgbz, _forward_visit, _no_end)


@njit(cache=True, inline="always")
def _load_forward_state(fr, x0, y0, x1, y1, T, last):
    """The tile's T and last from the forward state of ``fr`` (to replay it)."""
    tw = x1 - x0
    for py in range(y0, y1):
        for px in range(x0, x1):
            li = (py - y0) * tw + px - x0
            T[li] = fr.T_final[py, px]
            last[li] = fr.last[py, px]


# --------------------------------------------------------------------- 5. backward raster
@njit(cache=True, inline="always")
def _contrib_grads(P, j, dx, dy, power, oG, alpha, dL_dalpha, amax):
    """d(pixel loss)/d(u, v, a, b, c, o) of one contribution, given dL/dalpha.

    alpha = min(amax, o·exp(power)); the clamp has zero derivative when active."""
    if oG > amax:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    gp = dL_dalpha * alpha  # dL/dpower
    a, b, c = P[j, PA], P[j, PB], P[j, PC]
    return (
        gp * (a * dx + b * dy),
        gp * (b * dx + c * dy),
        gp * (-0.5 * dx * dx),
        gp * (-dx * dy),
        gp * (-0.5 * dy * dy),
        dL_dalpha * (alpha / P[j, PO]),
    )


@njit(cache=True, inline="always")
def _fisher_finish(st, JAC, j, acc):
    """acc[0:14] from the per-instance Fisher sums ``st`` of :func:`raster_backward`."""
    for q in range(10):
        j0, j1, j2, j3, j4 = JAC[j, 0, q], JAC[j, 1, q], JAC[j, 2, q], JAC[j, 3, q], JAC[j, 4, q]
        quad = (
            j0 * (j0 * st[0] + 2.0 * (j1 * st[1] + j2 * st[2] + j3 * st[3] + j4 * st[4]))
            + j1 * (j1 * st[5] + 2.0 * (j2 * st[6] + j3 * st[7] + j4 * st[8]))
            + j2 * (j2 * st[9] + 2.0 * (j3 * st[10] + j4 * st[11]))
            + j3 * (j3 * st[12] + 2.0 * j4 * st[13])
            + j4 * j4 * st[14]
        )
        lin = j0 * st[15] + j1 * st[16] + j2 * st[17] + j3 * st[18] + j4 * st[19]
        j5 = JAC[j, 5, q]
        acc[q] = quad + 2.0 * j5 * lin + j5 * j5 * st[20]
    acc[10] = st[21]
    acc[11] = st[22]
    acc[12] = st[23]
    acc[13] = st[24]


@njit(cache=True, inline="always")
def _backward_begin(fr, state, j):
    G, rest, acc, st, fisher, JAC, out = state
    acc[:] = 0.0
    st[:] = 0.0
    return _rgbz(fr, state, j)


@njit(cache=True, inline="always")
def _backward_visit(fr, state, g, j, li, dx, dy, power, oG, alpha, Ti, one_m):
    G, rest, acc, st, fisher, JAC, out = state
    P, amax = fr.P, fr.consts[0]
    zj, cr, cg, cb = g
    w = alpha * Ti
    g0, g1, g2, g3, g4 = G[li, 0], G[li, 1], G[li, 2], G[li, 3], G[li, 4]
    if not fisher:
        dL_dalpha = (
            Ti * (g0 * cr + g1 * cg + g2 * cb + g3 * zj + g4)
            - (
                g0 * rest[li, 0]
                + g1 * rest[li, 1]
                + g2 * rest[li, 2]
                + g3 * rest[li, 3]
                + g4 * rest[li, 4]
            )
            / one_m
        )
        gu, gv, ga, gb, gc, go = _contrib_grads(P, j, dx, dy, power, oG, alpha, dL_dalpha, amax)
        acc[GU] += gu
        acc[GV] += gv
        acc[GA] += ga
        acc[GB] += gb
        acc[GC] += gc
        acc[GO] += go
        acc[GZ] += w * g3
        acc[GR] += w * g0
        acc[GG] += w * g1
        acc[GBL] += w * g2
    else:
        # Each weighted output channel Y_ch = G_ch·X_ch is one observation.
        # dY_ch/d(u, v, a, b, c, o) = dl_ch · base (linear in dL/dalpha, see
        # _contrib_grads) and only depth adds its z term w·G_d·∂z/∂θ, so
        # Σ_px Σ_ch (dY_ch/dθ_q)² = J_qᵀ M J_q + 2 J5_q (J_q·V) + J5_q² Z with
        # J_q = JAC[j, 0:5, q], J5_q = JAC[j, 5, q] and per-instance sums
        # M = Σ s·base baseᵀ, V = Σ dl_d·w G_d·base, Z = Σ (w G_d)²; the 10 geometric
        # entries are formed once per instance, not per pixel.
        dl0 = g0 * (Ti * cr - rest[li, 0] / one_m)
        dl1 = g1 * (Ti * cg - rest[li, 1] / one_m)
        dl2 = g2 * (Ti * cb - rest[li, 2] / one_m)
        dl3 = g3 * (Ti * zj - rest[li, 3] / one_m)
        dl4 = g4 * (Ti - rest[li, 4] / one_m)
        s_all = dl0 * dl0 + dl1 * dl1 + dl2 * dl2 + dl3 * dl3 + dl4 * dl4
        gzz = w * g3
        st[20] += gzz * gzz
        if oG <= amax:  # else the clamp is active: alpha flat in base
            b0 = alpha * (P[j, PA] * dx + P[j, PB] * dy)
            b1 = alpha * (P[j, PB] * dx + P[j, PC] * dy)
            b2 = alpha * (-0.5 * dx * dx)
            b3 = alpha * (-dx * dy)
            b4 = alpha * (-0.5 * dy * dy)
            sb0, sb1, sb2, sb3 = s_all * b0, s_all * b1, s_all * b2, s_all * b3
            st[0] += sb0 * b0
            st[1] += sb0 * b1
            st[2] += sb0 * b2
            st[3] += sb0 * b3
            st[4] += sb0 * b4
            st[5] += sb1 * b1
            st[6] += sb1 * b2
            st[7] += sb1 * b3
            st[8] += sb1 * b4
            st[9] += sb2 * b2
            st[10] += sb2 * b3
            st[11] += sb2 * b4
            st[12] += sb3 * b3
            st[13] += sb3 * b4
            st[14] += s_all * b4 * b4
            t3 = dl3 * gzz
            st[15] += t3 * b0
            st[16] += t3 * b1
            st[17] += t3 * b2
            st[18] += t3 * b3
            st[19] += t3 * b4
            # ∂alpha/∂logit(o) = alpha (1 - o) per unit dL/dalpha, with 1 - o taken from
            # the logit in float64 (in float32, 1 - o is 0 from logit ~17 on)
            d = alpha * fr.omo[j]
            st[21] += d * d * s_all
        st[22] += (w * g0) ** 2
        st[23] += (w * g1) ** 2
        st[24] += (w * g2) ** 2
    rest[li, 0] += w * cr
    rest[li, 1] += w * cg
    rest[li, 2] += w * cb
    rest[li, 3] += w * zj
    rest[li, 4] += w


@njit(cache=True, inline="always")
def _backward_end(fr, state, g, k, j):
    G, rest, acc, st, fisher, JAC, out = state
    if fisher:
        _fisher_finish(st, JAC, j, acc)
    for q in range(out.shape[1]):
        out[k, q] = acc[q]


@njit(cache=True, parallel=True)
def raster_backward(fr, gC, gD, gA, fisher, JAC, out):
    """Back-to-front replay (:func:`_sweep`) of :func:`raster_forward`; the gradient of
    each (tile, Gaussian) instance goes to its own slot, so no atomics are needed.

    gC [H,W,3], gD [H,W], gA [H,W]: dL/d(raw colour, raw depth, alpha) per pixel.
    ``fisher=False``: out [M, NINT] receives, per (tile, Gaussian) instance, Σ_pixels of
    dL/d(u, v, a, b, c, o, z, r, g, b).  ``fisher=True``: out [M, NTHETA] receives
    Σ_pixels (dY/dθ)², θ = (means, quats, log_scales, opacity_logit, colors), where
    JAC [n_vis, 6, 10] maps (u, v, a, b, c, z) to (means, quats, log_scales); the
    five weighted outputs Y = (gC_r·R, gC_g·G, gC_b·B, gD·D, gA·A) of every pixel are
    separate observations: out = Σ_pixels Σ_channels (dY/dθ)²."""
    for it in prange(fr.tile_start.shape[0] - 1):
        _backward_tile(fr, fr.tile_order[it], gC, gD, gA, fisher, JAC, out)


@njit(cache=True, error_model=TILE_ERROR_MODEL)
def _backward_tile(fr, t, gC, gD, gA, fisher, JAC, out):
    """Tile t of :func:`raster_backward`."""
    x0, y0, x1, y1 = _tile_box(fr, t)
    tw = x1 - x0
    npix = tw * (y1 - y0)
    T = np.empty(npix, dtype=fr.xc.dtype)
    last = np.empty(npix, dtype=np.int32)
    G = np.empty((npix, 5), dtype=fr.xc.dtype)  # gC (3), gD, gA
    rest = np.zeros((npix, 5), dtype=fr.xc.dtype)  # Σ_{later} w·(r, g, b, z, 1)
    _load_forward_state(fr, x0, y0, x1, y1, T, last)
    for py in range(y0, y1):
        for px in range(x0, x1):
            li = (py - y0) * tw + px - x0
            G[li, 0] = gC[py, px, 0]
            G[li, 1] = gC[py, px, 1]
            G[li, 2] = gC[py, px, 2]
            G[li, 3] = gD[py, px]
            G[li, 4] = gA[py, px]
    acc = np.empty(out.shape[1])
    st = np.empty(25, dtype=np.float64)  # Fisher sums, see _backward_visit
    _backward_run(fr, t, T, last, (G, rest, acc, st, fisher, JAC, out))


@njit(**_RUN)
def _backward_run(fr, t, T, last, state):
    _sweep_back(fr, t, T, last, state, _backward_begin, _backward_visit, _backward_end)


# --------------------------------------------------------------------- 5b. appearance EIG
# Per pixel, over its contributions k (front to back, w_k = α_k T_k), with the outputs
# Y = (C_r, C_g, C_b, depth_raw, alpha), x_k = (c_k, z_k, 1), channel weights W_ch,
# R_k = Σ_{i>k} x_i α_i Π_{k<l<i}(1-α_l) (the image behind k, normalised) and
# β_k = α_k unless the 0.999 clamp is active (then 0), the appearance EIG term is
#
#     F = Σ_k wa_k w_k² + b_k β_k² T_k² Σ_ch W_ch (x_k,ch - R_k,ch)²,  b_k = wo_k (1-o_k)²,
#
# i.e. wa_k (∂C/∂c_k)² + wo_k Σ_ch W_ch (∂Y_ch/∂ℓ_k)²: the colour and opacity-logit entries
# of the Fisher mode of raster_backward, weighted.  Its reverse pass needs the prefix sums
# Q_k,ch = Σ_{i<k} c_i (x_i,ch - R_i,ch), c_i = b_i β_i² T_i / (1 - α_i)  (see raster_eig).


@njit(cache=True, inline="always")
def _eig_front_update(li, alpha, Ti, x, a_k, b_k, beta, chw, Fc, U, V, G0, G1, G2):
    """Add one contribution (front to back) to the pixel's EIG accumulators (float64).

    With A_i the part of R_i composited so far and P_i = Π(1-α) between i and the front
    of the unseen rest, R_i = A_i + P_i R_rest, the accumulators are
    G0 = Σ c'_i (x_i - A_i)², G1 = Σ c'_i P_i (x_i - A_i), G2 = Σ c'_i P_i² (c'_i =
    b_i β_i² T_i²), U = Σ c_i (x_i - A_i), V = Σ c_i P_i.  Once the pixel is done
    (R_rest = 0): F = Fc + Σ W G0 and Q_total = U."""
    w = alpha * Ti
    Fc[li] += a_k * w * w
    om = 1.0 - alpha
    cp = b_k * beta * beta * Ti * Ti
    cq = cp / (Ti * om) if cp != 0.0 else 0.0
    g2, v = G2[li], V[li]
    for ch in range(5):
        if chw[ch] == 0.0:
            continue
        ax = alpha * x[ch]
        g1 = G1[li, ch]
        G0[li, ch] += ax * (ax * g2 - 2.0 * g1) + cp * x[ch] * x[ch]
        G1[li, ch] = om * (g1 - ax * g2) + cp * x[ch]
        U[li, ch] += cq * x[ch] - ax * v
    G2[li] = om * om * g2 + cp
    V[li] = om * v + cq


@njit(cache=True, inline="always")
def _eig_x(fr, j, x):
    """x = (r, g, b, z, 1) of sorted Gaussian j."""
    P = fr.P
    x[0] = P[j, PR]
    x[1] = P[j, PG]
    x[2] = P[j, PBL]
    x[3] = P[j, PZ]
    x[4] = 1.0


@njit(cache=True, inline="always")
def _eig_forward_begin(fr, state, j):
    Fc, U, V, G0, G1, G2, x, ew = state
    _eig_x(fr, j, x)
    omo = fr.omo[j]
    return ew.wa[j], ew.wo[j] * omo * omo  # a_k, b_k


@njit(cache=True, inline="always")
def _eig_forward_visit(fr, state, g, j, li, dx, dy, power, oG, alpha, T_front, one_m):
    Fc, U, V, G0, G1, G2, x, ew = state
    a_k, b_k = g
    beta = float(alpha) if oG <= fr.consts[0] else 0.0
    _eig_front_update(
        li, float(alpha), float(T_front), x, a_k, b_k, beta, ew.chw, Fc, U, V, G0, G1, G2
    )


@njit(cache=True, parallel=True)
def raster_forward_eig(fr, ew, out_F, out_Q):
    """:func:`raster_forward` (the same compositing, the same contributions) that returns
    the appearance EIG term F per pixel (out_F [H, W]) and the totals Q [H, W, 5] of the
    reverse pass (both float64) instead of the images; writes ``fr.T_final`` and
    ``fr.last`` like :func:`raster_forward`.

    ``ew`` (:class:`._frame.EigWeights`): per sorted Gaussian k ``wa[k]`` (colour weight
    times the RGB channel weight) and ``wo[k]`` (opacity weight); chw [5] = W of (r, g, b,
    depth_raw, alpha).  ``1 - o_k`` is ``fr.omo[k]`` (float64)."""
    for it in prange(fr.tile_start.shape[0] - 1):
        _eig_forward_tile(fr, fr.tile_order[it], ew, out_F, out_Q)


@njit(cache=True, error_model=TILE_ERROR_MODEL)
def _eig_forward_tile(fr, t, ew, out_F, out_Q):
    """Tile t of :func:`raster_forward_eig`."""
    chw = ew.chw
    x0, y0, x1, y1 = _tile_box(fr, t)
    tw = x1 - x0
    npix = tw * (y1 - y0)
    T = np.ones(npix, dtype=fr.xc.dtype)
    last = np.zeros(npix, dtype=np.int32)
    stop = np.full(npix, _LIVE, dtype=np.int32)
    Fc = np.zeros(npix)
    U = np.zeros((npix, 5))
    V = np.zeros(npix)
    G0 = np.zeros((npix, 5))
    G1 = np.zeros((npix, 5))
    G2 = np.zeros(npix)
    x = np.empty(5)
    _eig_forward_run(fr, t, T, last, stop, (Fc, U, V, G0, G1, G2, x, ew))
    for py in range(y0, y1):
        for px in range(x0, x1):
            li = (py - y0) * tw + px - x0
            f = Fc[li]
            for ch in range(5):
                f += chw[ch] * G0[li, ch]
                out_Q[py, px, ch] = U[li, ch]
            out_F[py, px] = f
            fr.T_final[py, px] = T[li]
            fr.last[py, px] = last[li]


@njit(**_RUN)
def _eig_forward_run(fr, t, T, last, stop, state):
    _sweep_front(fr, t, T, last, stop, state, _eig_forward_begin, _eig_forward_visit, _no_end)


@njit(cache=True, inline="always")
def _eig_backward_begin(fr, state, j):
    Rb, Qt, E, xk, dk, acc, ew, out = state
    _eig_x(fr, j, xk)
    acc[:] = 0.0
    omo_k = fr.omo[j]
    return ew.wa[j], omo_k, ew.wo[j] * omo_k * omo_k  # a_k, 1 - o_k, b_k


@njit(cache=True, inline="always")
def _eig_backward_visit(fr, state, g, j, li, dx, dy, power, oG, alpha, Ti, one_m):
    Rb, Qt, E, xk, dk, acc, ew, out = state
    a_k, omo_k, b_k = g
    chw, amax = ew.chw, fr.consts[0]
    T64 = float(Ti)
    al = float(alpha)
    om = 1.0 - al
    w = al * T64
    beta = al if oG <= amax else 0.0
    bt2 = b_k * beta * beta * T64 * T64
    cq = bt2 / (T64 * om) if bt2 != 0.0 else 0.0
    sq = 0.0  # Σ W (x - R)²
    tq = 0.0  # Σ W (x - R) Q
    for ch in range(5):
        if chw[ch] == 0.0:
            continue
        d = xk[ch] - Rb[li, ch]
        dk[ch] = d
        sq += chw[ch] * d * d
        q = Qt[li, ch] - cq * d  # Q_k = Σ_{i<k} c_i (x_i - R_i)
        Qt[li, ch] = q
        tq += chw[ch] * d * q
        Rb[li, ch] = xk[ch] * al + om * Rb[li, ch]
    dF_da = 2.0 * T64 * T64 * (a_k * al + b_k * beta * sq) - 2.0 * E[li] / om - 2.0 * T64 * tq
    gu, gv, ga, gb, gc, go = _contrib_grads(fr.P, j, dx, dy, power, oG, alpha, dF_da, amax)
    acc[GU] += gu
    acc[GV] += gv
    acc[GA] += ga
    acc[GB] += gb
    acc[GC] += gc
    acc[GO] += go
    if omo_k > 0.0:
        acc[GO] -= 2.0 * bt2 * sq / omo_k
    acc[GR] += 2.0 * chw[0] * (bt2 * dk[0] - w * Qt[li, 0])
    acc[GG] += 2.0 * chw[1] * (bt2 * dk[1] - w * Qt[li, 1])
    acc[GBL] += 2.0 * chw[2] * (bt2 * dk[2] - w * Qt[li, 2])
    acc[GZ] += 2.0 * chw[3] * (bt2 * dk[3] - w * Qt[li, 3])
    E[li] += a_k * w * w + bt2 * sq


@njit(cache=True, inline="always")
def _eig_backward_end(fr, state, g, k, j):
    Rb, Qt, E, xk, dk, acc, ew, out = state
    for q in range(NINT):
        out[k, q] = acc[q]


@njit(cache=True, parallel=True)
def raster_eig(fr, ew, Q_img, out):
    """Reverse pass of the appearance EIG (back-to-front replay, like
    :func:`raster_backward`): out [M, NINT] receives, per (tile, Gaussian) instance,
    Σ_pixels dF/d(u, v, a, b, c, o, z, r, g, b), for :func:`reduce_instances` and
    :func:`gauss_backward`.  Q_img [H, W, 5] and the forward state of ``fr`` come from
    :func:`raster_forward_eig` (same weights ``ew``).  With E_k = Σ_{i>k} (F-term of i) and
    Q_k = Q_total - Σ_{i>=k} c_i (x_i - R_i) (suffix sums of this sweep; float64)::

        dF/dα_k = 2 wa_k α_k T_k² + 2 b_k β_k T_k² Σ W (x_k - R_k)²
                  - 2 E_k / (1 - α_k) - 2 T_k Σ_ch W_ch (x_k,ch - R_k,ch) Q_k,ch
        dF/dx_k,ch = 2 W_ch [b_k β_k² T_k² (x_k,ch - R_k,ch) - w_k Q_k,ch]
        dF/do_k (direct, through b_k) = -2 wo_k (1-o_k) β_k² T_k² Σ W (x_k - R_k)²

    and dF/d(u, v, conic, o) through α_k by :func:`_contrib_grads` (zero under the clamp).
    """
    for it in prange(fr.tile_start.shape[0] - 1):
        _eig_backward_tile(fr, fr.tile_order[it], ew, Q_img, out)


@njit(cache=True, error_model=TILE_ERROR_MODEL)
def _eig_backward_tile(fr, t, ew, Q_img, out):
    """Tile t of :func:`raster_eig`."""
    wa, wo = ew.wa, ew.wo
    x0, y0, x1, y1 = _tile_box(fr, t)
    tw = x1 - x0
    npix = tw * (y1 - y0)
    s = fr.tile_start[t]
    e = fr.tile_start[t + 1]
    weighted = False
    for k in range(s, e):
        j = fr.inst[k]
        if wa[j] != 0.0 or wo[j] != 0.0:
            weighted = True
            break
    if not weighted:  # no weighted Gaussian touches the tile: a zero gradient
        for k in range(s, e):
            for q in range(out.shape[1]):
                out[k, q] = 0.0
        return
    T = np.empty(npix, dtype=fr.xc.dtype)
    last = np.empty(npix, dtype=np.int32)
    Rb = np.zeros((npix, 5))  # R of the next contribution (towards the front)
    Qt = np.empty((npix, 5))  # Q of the next contribution
    E = np.zeros(npix)  # Σ F-terms behind
    xk = np.empty(5)
    dk = np.zeros(5)
    acc = np.zeros(NINT)
    _load_forward_state(fr, x0, y0, x1, y1, T, last)
    for py in range(y0, y1):
        for px in range(x0, x1):
            li = (py - y0) * tw + px - x0
            for ch in range(5):
                Qt[li, ch] = Q_img[py, px, ch]
    _eig_backward_run(fr, t, T, last, (Rb, Qt, E, xk, dk, acc, ew, out))


@njit(**_RUN)
def _eig_backward_run(fr, t, T, last, state):
    _sweep_back(fr, t, T, last, state, _eig_backward_begin, _eig_backward_visit, _eig_backward_end)


@njit(cache=True)
def reduce_instances(inst, inst_vals, out):
    """out[inst[k]] += inst_vals[k] (serial: deterministic, race free)."""
    for k in range(inst.shape[0]):
        j = inst[k]
        for q in range(inst_vals.shape[1]):
            out[j, q] += inst_vals[k, q]


# --------------------------------------------------------------------- 6. chain rule
@njit(cache=True, inline="always")
def _gauss_chain(view, i, gi, S):
    """Map dL/d(u, v, a, b, c, z) of Gaussian i (gi [6]) to dL/d(means [3], quats [4],
    log_scales [3]) and to the camera twist (v, ω) [6]; returns (g_theta [10], g_twist [6])."""
    quats, Wcw, fx, fy = view.quats, view.Wcw, view.fx, view.fy
    gu, gv, ga, gb, gc, gz = gi[0], gi[1], gi[2], gi[3], gi[4], gi[5]
    p, R, s, Sc, J, A, B, C = _project(view, i, S)
    G2 = S[45:49].reshape((2, 2))
    GJ_ = S[49:55].reshape((2, 3))  # G2 J
    GSc = S[55:64].reshape((3, 3))
    GJ = S[64:70].reshape((2, 3))
    gp = S[70:73]
    g_theta = S[73:83]
    g_tw = S[83:89]
    K = S[89:98].reshape((3, 3))  # G_Sc Sc - Sc G_Sc
    GS3 = S[98:107].reshape((3, 3))
    GR = S[107:116].reshape((3, 3))
    x, y, z = p[0], p[1], p[2]
    det = A * C - B * B
    a, b, c = C / det, -B / det, A / det
    # dL/dSigma2 = -Q G_Q Q with Q = [[a, b], [b, c]], G_Q = [[ga, gb/2], [gb/2, gc]]
    h = 0.5 * gb
    q00 = a * ga + b * h
    q01 = a * h + b * gc
    q10 = b * ga + c * h
    q11 = b * h + c * gc
    G2[0, 0] = -(q00 * a + q01 * b)
    G2[0, 1] = -(q00 * b + q01 * c)
    G2[1, 0] = -(q10 * a + q11 * b)
    G2[1, 1] = -(q10 * b + q11 * c)
    # Sigma2 = J Sc J^T:  G_Sc = J^T G2 J,  G_J = 2 G2 J Sc
    for r in range(2):
        for k in range(3):
            GJ_[r, k] = G2[r, 0] * J[0, k] + G2[r, 1] * J[1, k]
    for r in range(3):
        for k in range(3):
            GSc[r, k] = J[0, r] * GJ_[0, k] + J[1, r] * GJ_[1, k]
    for r in range(2):
        for k in range(3):
            GJ[r, k] = 2.0 * (GJ_[r, 0] * Sc[0, k] + GJ_[r, 1] * Sc[1, k] + GJ_[r, 2] * Sc[2, k])
    # camera-frame mean: through u, v, z and J(p)
    iz = 1.0 / z
    iz2 = iz * iz
    gp[0] = gu * fx * iz + GJ[0, 2] * (-fx * iz2)
    gp[1] = gv * fy * iz + GJ[1, 2] * (-fy * iz2)
    gp[2] = (
        gz
        - gu * fx * x * iz2
        - gv * fy * y * iz2
        + GJ[0, 0] * (-fx * iz2)
        + GJ[0, 2] * (2.0 * fx * x * iz2 * iz)
        + GJ[1, 1] * (-fy * iz2)
        + GJ[1, 2] * (2.0 * fy * y * iz2 * iz)
    )
    g_theta[:] = 0.0
    for k in range(3):  # means: p = W mu + t
        g_theta[k] = Wcw[0, k] * gp[0] + Wcw[1, k] * gp[1] + Wcw[2, k] * gp[2]
    # twist of T_world_cam·exp(ξ^):  dp = -v - ω×p,  dSc = Sc[ω]× - [ω]×Sc
    g_tw[0] = -gp[0]
    g_tw[1] = -gp[1]
    g_tw[2] = -gp[2]
    for r in range(3):
        for k in range(3):
            K[r, k] = 0.0
            for m in range(3):
                K[r, k] += GSc[r, m] * Sc[m, k] - Sc[r, m] * GSc[m, k]
    g_tw[3] = gp[1] * z - gp[2] * y + 2.0 * K[1, 2]
    g_tw[4] = gp[2] * x - gp[0] * z + 2.0 * K[2, 0]
    g_tw[5] = gp[0] * y - gp[1] * x + 2.0 * K[0, 1]
    # world covariance Sigma3 = R S² R^T, Sc = W Sigma3 W^T:  G_S3 = W^T G_Sc W
    for r in range(3):
        for k in range(3):
            acc = 0.0
            for m in range(3):
                for n in range(3):
                    acc += Wcw[m, r] * GSc[m, n] * Wcw[n, k]
            GS3[r, k] = acc
    # Sigma3 = Mw Mw^T, Mw = R diag(s):  G_Mw = 2 G_S3 Mw;  G_R = G_Mw diag(s)
    for r in range(3):
        for k in range(3):
            gm = 2.0 * (GS3[r, 0] * R[0, k] + GS3[r, 1] * R[1, k] + GS3[r, 2] * R[2, k]) * s[k]
            GR[r, k] = gm * s[k]
            if r == 0:
                g_theta[7 + k] = 0.0
            g_theta[7 + k] += R[r, k] * gm * s[k]  # d/dlog s = s · d/ds
    qn = math.sqrt(quats[i, 0] ** 2 + quats[i, 1] ** 2 + quats[i, 2] ** 2 + quats[i, 3] ** 2)
    w, qx, qy, qz = quats[i, 0] / qn, quats[i, 1] / qn, quats[i, 2] / qn, quats[i, 3] / qn
    gw = 2.0 * (
        -qz * GR[0, 1]
        + qy * GR[0, 2]
        + qz * GR[1, 0]
        - qx * GR[1, 2]
        - qy * GR[2, 0]
        + qx * GR[2, 1]
    )
    gx = 2.0 * (
        qy * GR[0, 1]
        + qz * GR[0, 2]
        + qy * GR[1, 0]
        - 2.0 * qx * GR[1, 1]
        - w * GR[1, 2]
        + qz * GR[2, 0]
        + w * GR[2, 1]
        - 2.0 * qx * GR[2, 2]
    )
    gy = 2.0 * (
        -2.0 * qy * GR[0, 0]
        + qx * GR[0, 1]
        + w * GR[0, 2]
        + qx * GR[1, 0]
        + qz * GR[1, 2]
        - w * GR[2, 0]
        + qz * GR[2, 1]
        - 2.0 * qy * GR[2, 2]
    )
    gzq = 2.0 * (
        -2.0 * qz * GR[0, 0]
        - w * GR[0, 1]
        + qx * GR[0, 2]
        + w * GR[1, 0]
        - 2.0 * qz * GR[1, 1]
        + qy * GR[1, 2]
        + qx * GR[2, 0]
        + qy * GR[2, 1]
    )
    # through the normalisation q / |q|
    dot = w * gw + qx * gx + qy * gy + qz * gzq
    g_theta[3] = (gw - w * dot) / qn
    g_theta[4] = (gx - qx * dot) / qn
    g_theta[5] = (gy - qy * dot) / qn
    g_theta[6] = (gzq - qz * dot) / qn
    return g_theta, g_tw


@njit(cache=True, parallel=True)
def gauss_backward(view, order, g_int, d_means, d_quats, d_ls, d_ol, d_col, d_twist):
    """Chain the per-Gaussian intermediate gradients g_int [n_vis, NINT] (sorted order:
    map rows ``order``) to the parameters of ``view`` (full-size outputs) and per-Gaussian
    twist terms d_twist [n_vis, 6]."""
    n = order.shape[0]
    nch = min(n, NCHUNK)
    for ch in prange(nch):
        S = np.empty(SCRATCH)
        gi = S[116:122]
        for j in range(ch * n // nch, (ch + 1) * n // nch):
            i = order[j]
            gi[0] = g_int[j, GU]
            gi[1] = g_int[j, GV]
            gi[2] = g_int[j, GA]
            gi[3] = g_int[j, GB]
            gi[4] = g_int[j, GC]
            gi[5] = g_int[j, GZ]
            g_theta, g_tw = _gauss_chain(view, i, gi, S)
            for k in range(3):
                d_means[i, k] = g_theta[k]
                d_ls[i, k] = g_theta[7 + k]
            for k in range(4):
                d_quats[i, k] = g_theta[3 + k]
            for k in range(6):
                d_twist[j, k] = g_tw[k]
            o = 1.0 / (1.0 + math.exp(-view.opacity_logits[i]))
            d_ol[i] = g_int[j, GO] * o * (1.0 - o)
            d_col[i, 0] = g_int[j, GR]
            d_col[i, 1] = g_int[j, GG]
            d_col[i, 2] = g_int[j, GBL]


@njit(cache=True, parallel=True)
def gauss_backward_twist(view, order, g_int, d_twist):
    """The camera-twist part of :func:`gauss_backward` alone (same chain, without the map
    parameters): d_twist [n_vis, 6] per sorted Gaussian from g_int [n_vis, NINT]."""
    fx, fy = view.fx, view.fy
    n = order.shape[0]
    nch = min(n, NCHUNK)
    for ch in prange(nch):
        S = np.empty(SCRATCH)
        GSc = S[45:54].reshape((3, 3))
        Hm = S[54:60].reshape((2, 3))
        for j in range(ch * n // nch, (ch + 1) * n // nch):
            i = order[j]
            gu, gv, ga, gb, gc, gz = (
                g_int[j, GU],
                g_int[j, GV],
                g_int[j, GA],
                g_int[j, GB],
                g_int[j, GC],
                g_int[j, GZ],
            )
            p, R, s, Sc, J, A, B, C = _project(view, i, S)
            x, y, z = p[0], p[1], p[2]
            det = A * C - B * B
            a, b, c = C / det, -B / det, A / det
            h = 0.5 * gb
            q00 = a * ga + b * h
            q01 = a * h + b * gc
            q10 = b * ga + c * h
            q11 = b * h + c * gc
            g00 = -(q00 * a + q01 * b)  # dL/dSigma2 = -Q G_Q Q
            g01 = -(q00 * b + q01 * c)
            g10 = -(q10 * a + q11 * b)
            g11 = -(q10 * b + q11 * c)
            j00, j02, j11, j12 = J[0, 0], J[0, 2], J[1, 1], J[1, 2]  # J[0,1] = J[1,0] = 0
            # Hm = G2 J;  G_Sc = Jᵀ Hm;  G_J = 2 Hm Sc
            Hm[0, 0] = g00 * j00
            Hm[0, 1] = g01 * j11
            Hm[0, 2] = g00 * j02 + g01 * j12
            Hm[1, 0] = g10 * j00
            Hm[1, 1] = g11 * j11
            Hm[1, 2] = g10 * j02 + g11 * j12
            for k in range(3):
                GSc[0, k] = j00 * Hm[0, k]
                GSc[1, k] = j11 * Hm[1, k]
                GSc[2, k] = j02 * Hm[0, k] + j12 * Hm[1, k]
            gj00 = 2.0 * (Hm[0, 0] * Sc[0, 0] + Hm[0, 1] * Sc[1, 0] + Hm[0, 2] * Sc[2, 0])
            gj02 = 2.0 * (Hm[0, 0] * Sc[0, 2] + Hm[0, 1] * Sc[1, 2] + Hm[0, 2] * Sc[2, 2])
            gj11 = 2.0 * (Hm[1, 0] * Sc[0, 1] + Hm[1, 1] * Sc[1, 1] + Hm[1, 2] * Sc[2, 1])
            gj12 = 2.0 * (Hm[1, 0] * Sc[0, 2] + Hm[1, 1] * Sc[1, 2] + Hm[1, 2] * Sc[2, 2])
            iz = 1.0 / z
            iz2 = iz * iz
            gp0 = gu * fx * iz + gj02 * (-fx * iz2)
            gp1 = gv * fy * iz + gj12 * (-fy * iz2)
            gp2 = (
                gz
                - gu * fx * x * iz2
                - gv * fy * y * iz2
                + gj00 * (-fx * iz2)
                + gj02 * (2.0 * fx * x * iz2 * iz)
                + gj11 * (-fy * iz2)
                + gj12 * (2.0 * fy * y * iz2 * iz)
            )
            k12 = 0.0
            k20 = 0.0
            k01 = 0.0
            for mm in range(3):  # K = G_Sc Sc - Sc G_Sc
                k12 += GSc[1, mm] * Sc[mm, 2] - Sc[1, mm] * GSc[mm, 2]
                k20 += GSc[2, mm] * Sc[mm, 0] - Sc[2, mm] * GSc[mm, 0]
                k01 += GSc[0, mm] * Sc[mm, 1] - Sc[0, mm] * GSc[mm, 1]
            d_twist[j, 0] = -gp0
            d_twist[j, 1] = -gp1
            d_twist[j, 2] = -gp2
            d_twist[j, 3] = gp1 * z - gp2 * y + 2.0 * k12
            d_twist[j, 4] = gp2 * x - gp0 * z + 2.0 * k20
            d_twist[j, 5] = gp0 * y - gp1 * x + 2.0 * k01


@njit(cache=True, inline="always")
def _conic_diff(dA, dB, dC, A, B, C, idet):
    """d(a, b, c) of the conic (a, b, c) = (C, −B, A)/det from d(A, B, C) of Σ2."""
    ddet = dA * C + A * dC - 2.0 * B * dB
    a, b, c = C * idet, -B * idet, A * idet
    return (dC - a * ddet) * idet, (-dB - b * ddet) * idet, (dA - c * ddet) * idet


@njit(cache=True, inline="always")
def _drot(qw, qx, qy, qz, dR):
    """dR[m] = ∂R/∂q̂_m of :func:`_rotmat` for the unit quaternion (w, x, y, z)."""
    dR[0, 0, 0], dR[0, 0, 1], dR[0, 0, 2] = 0.0, -2.0 * qz, 2.0 * qy
    dR[0, 1, 0], dR[0, 1, 1], dR[0, 1, 2] = 2.0 * qz, 0.0, -2.0 * qx
    dR[0, 2, 0], dR[0, 2, 1], dR[0, 2, 2] = -2.0 * qy, 2.0 * qx, 0.0
    dR[1, 0, 0], dR[1, 0, 1], dR[1, 0, 2] = 0.0, 2.0 * qy, 2.0 * qz
    dR[1, 1, 0], dR[1, 1, 1], dR[1, 1, 2] = 2.0 * qy, -4.0 * qx, -2.0 * qw
    dR[1, 2, 0], dR[1, 2, 1], dR[1, 2, 2] = 2.0 * qz, 2.0 * qw, -4.0 * qx
    dR[2, 0, 0], dR[2, 0, 1], dR[2, 0, 2] = -4.0 * qy, 2.0 * qx, 2.0 * qw
    dR[2, 1, 0], dR[2, 1, 1], dR[2, 1, 2] = 2.0 * qx, 0.0, 2.0 * qz
    dR[2, 2, 0], dR[2, 2, 1], dR[2, 2, 2] = -2.0 * qw, 2.0 * qz, -4.0 * qy
    dR[3, 0, 0], dR[3, 0, 1], dR[3, 0, 2] = -4.0 * qz, -2.0 * qw, 2.0 * qx
    dR[3, 1, 0], dR[3, 1, 1], dR[3, 1, 2] = 2.0 * qw, -4.0 * qz, 2.0 * qy
    dR[3, 2, 0], dR[3, 2, 1], dR[3, 2, 2] = 2.0 * qx, 2.0 * qy, 0.0


@njit(cache=True, parallel=True)
def gauss_jacobians(view, order, JAC):
    """JAC[j, r, q] = d(u, v, a, b, c, z)[r] / d(means, quats, log_scales)[q] of sorted j.

    Closed form (one projection per Gaussian; the same derivatives as the reverse chain
    :func:`_gauss_chain`, against which the tests check it): with p = W μ + t,
    Σ2 = J(p) Sc Jᵀ + low-pass, Sc = M Mᵀ, M = W R(q̂) diag(s), conic = Σ2⁻¹:
    d(u, v, z)/dμ through p; dΣ2/dμ through J(p) only; dΣ2/d log s_k = 2 t_k t_kᵀ with
    t_k = (J M)[:, k]; dΣ2/dq̂_m = dT Tᵀ + T dTᵀ with T = J M, dT = J W ∂R/∂q̂_m diag(s),
    then through the normalisation q̂ = q/|q|."""
    quats, Wcw, fx, fy = view.quats, view.Wcw, view.fx, view.fy
    n = order.shape[0]
    nch = min(n, NCHUNK)
    for ch in prange(nch):
        S = np.empty(SCRATCH)
        JS = np.empty((2, 3))  # J Sc
        JW = np.empty((2, 3))
        TM = np.empty((2, 3))
        dR = np.empty((4, 3, 3))
        gq = np.empty((4, 3))
        for j in range(ch * n // nch, (ch + 1) * n // nch):
            i = order[j]
            p, R, s, Sc, J, A, B, C = _project(view, i, S)
            x, y, z = p[0], p[1], p[2]
            iz = 1.0 / z
            iz2 = iz * iz
            idet = 1.0 / (A * C - B * B)
            for r in range(2):
                for k in range(3):
                    JS[r, k] = J[r, 0] * Sc[0, k] + J[r, 1] * Sc[1, k] + J[r, 2] * Sc[2, k]
            for k in range(3):  # means
                dx, dy, dz = Wcw[0, k], Wcw[1, k], Wcw[2, k]
                JAC[j, 0, k] = fx * (dx * iz - x * dz * iz2)
                JAC[j, 1, k] = fy * (dy * iz - y * dz * iz2)
                JAC[j, 5, k] = dz
                dJ00 = -fx * dz * iz2
                dJ02 = -fx * (dx * iz2 - 2.0 * x * dz * iz2 * iz)
                dJ11 = -fy * dz * iz2
                dJ12 = -fy * (dy * iz2 - 2.0 * y * dz * iz2 * iz)
                e00 = dJ00 * JS[0, 0] + dJ02 * JS[0, 2]  # (dJ Sc Jᵀ)[0, 0]
                e01 = dJ00 * JS[1, 0] + dJ02 * JS[1, 2]
                e10 = dJ11 * JS[0, 1] + dJ12 * JS[0, 2]
                e11 = dJ11 * JS[1, 1] + dJ12 * JS[1, 2]
                JAC[j, 2, k], JAC[j, 3, k], JAC[j, 4, k] = _conic_diff(
                    2.0 * e00, e01 + e10, 2.0 * e11, A, B, C, idet
                )
            for q in range(3, 10):  # u, v, z do not depend on the shape
                JAC[j, 0, q] = 0.0
                JAC[j, 1, q] = 0.0
                JAC[j, 5, q] = 0.0
            for r in range(2):
                for k in range(3):
                    JW[r, k] = J[r, 0] * Wcw[0, k] + J[r, 1] * Wcw[1, k] + J[r, 2] * Wcw[2, k]
            for r in range(2):
                for k in range(3):
                    TM[r, k] = (JW[r, 0] * R[0, k] + JW[r, 1] * R[1, k] + JW[r, 2] * R[2, k]) * s[k]
            for k in range(3):  # log scales
                t0, t1 = TM[0, k], TM[1, k]
                JAC[j, 2, 7 + k], JAC[j, 3, 7 + k], JAC[j, 4, 7 + k] = _conic_diff(
                    2.0 * t0 * t0, 2.0 * t0 * t1, 2.0 * t1 * t1, A, B, C, idet
                )
            qn = math.sqrt(
                quats[i, 0] ** 2 + quats[i, 1] ** 2 + quats[i, 2] ** 2 + quats[i, 3] ** 2
            )
            qh0, qh1, qh2, qh3 = (
                quats[i, 0] / qn,
                quats[i, 1] / qn,
                quats[i, 2] / qn,
                quats[i, 3] / qn,
            )
            _drot(qh0, qh1, qh2, qh3, dR)
            for m in range(4):
                dA, dB, dC = 0.0, 0.0, 0.0
                for k in range(3):
                    d0 = (
                        JW[0, 0] * dR[m, 0, k] + JW[0, 1] * dR[m, 1, k] + JW[0, 2] * dR[m, 2, k]
                    ) * s[k]
                    d1 = (
                        JW[1, 0] * dR[m, 0, k] + JW[1, 1] * dR[m, 1, k] + JW[1, 2] * dR[m, 2, k]
                    ) * s[k]
                    dA += 2.0 * d0 * TM[0, k]
                    dB += d0 * TM[1, k] + TM[0, k] * d1
                    dC += 2.0 * d1 * TM[1, k]
                gq[m, 0], gq[m, 1], gq[m, 2] = _conic_diff(dA, dB, dC, A, B, C, idet)
            for c in range(3):  # through q̂ = q / |q|
                dot = qh0 * gq[0, c] + qh1 * gq[1, c] + qh2 * gq[2, c] + qh3 * gq[3, c]
                JAC[j, 2 + c, 3] = (gq[0, c] - qh0 * dot) / qn
                JAC[j, 2 + c, 4] = (gq[1, c] - qh1 * dot) / qn
                JAC[j, 2 + c, 5] = (gq[2, c] - qh2 * dot) / qn
                JAC[j, 2 + c, 6] = (gq[3, c] - qh3 * dot) / qn
