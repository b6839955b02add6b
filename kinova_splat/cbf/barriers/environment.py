"""The risk-aware Gaussian-splat barrier (paper §III-A), for every sphere of the arm.

For collision sphere ``s`` (centre ``p_s(q)``, radius ``r_s`` + ``margin``) and Gaussian ``i``
(mean ``μ_i``, ``σ_i² = λ_max(Σ_i)``), the distance is modelled as ``N(‖μ_i − p_s‖, σ_i²)`` and
its lower-tail AV@R is closed form (:func:`avar_factor`)::

    ρ_si = ‖μ_i − p_s‖ − c_ε σ_i − r_s,      c_ε = φ(Φ⁻¹(ε)) / ε

The composite barrier is the log-sum-exp soft-min over every pair (one smooth hard row)::

    h = −(1/β) log Σ_{s,i} exp(−β ρ_si),     min ρ − ln(M)/β ≤ h ≤ min ρ

and ``∂h/∂q = Σ_s g_sᵀ J_s`` with ``g_s = Σ_i w_si n_si`` (softmax weights ``w``, unit vectors
``n_si = (p_s − μ_i)/‖p_s − μ_i‖``, sphere Jacobians ``J_s``).  ``mode="per_sphere"`` gives one
row per sphere (soft-min over that sphere's Gaussians) instead; spheres whose nearest
clearance exceeds ``activation`` get an inactive padding row.

Pruning and its error bound
---------------------------
Only pairs with ``ρ_si ≤ ρ_min + Δ`` are summed (found with :class:`GaussianGridIndex`).  Each
dropped term is ``< e^{−βΔ}`` relative to the largest one, so with ``M_far ≤ S·N`` dropped
terms the summed value ``h_kept`` satisfies ``h ≤ h_kept ≤ h + ε``,
``ε = (1/β) log(1 + M_far e^{−βΔ})``.  The barrier reports ``h_kept − ε`` (with ``M_far = S·N``),
a lower bound on the exact ``h`` within ``ε`` of it, so pruning never makes the row less
conservative.  ``Δ`` is chosen from ``prune_tol``: ``ε ≤ prune_tol``.

>>> import numpy as np
>>> from kinova_splat.robot.model import RobotModel
>>> from kinova_splat.splat.gaussian_map import GaussianMap
>>> from kinova_splat.cbf.interface import MapView, StepContext
>>> robot = RobotModel.gen3()
>>> g = GaussianMap.from_arrays(np.array([[0.6, 0.0, 0.5]]), np.full((1, 3), 0.01),
...                             np.full((1, 3), 0.5), np.full(1, 0.9))
>>> ctx = StepContext.at(robot, robot.configuration("home"), world=MapView(g))
>>> v = EnvironmentBarrier(robot).compute(ctx); v.h.shape, v.grad.shape
((1,), (1, 7))
"""

from __future__ import annotations

from dataclasses import dataclass

import numba as nb
import numpy as np
from scipy.special import logsumexp
from scipy.stats import norm

from kinova_splat._validate import check_scalar
from kinova_splat.cbf.barrier import Barrier, BarrierValue, ClassK, Diagnostics
from kinova_splat.cbf.interface import MapView, StepContext
from kinova_splat.cbf.registry import register_barrier
from kinova_splat.cbf.spatial_index import GaussianGridIndex
from kinova_splat.errors import ParameterError, UnknownNameError

_HINT_REACH = 0.3  # [m] one sphere: reuse the last closest Gaussian within this move


def avar_factor(epsilon: float) -> float:
    """``c_ε = φ(Φ⁻¹(ε)) / ε``: AV@R_ε of N(m, σ²) (lower tail) is ``m − c_ε σ``."""
    if not 0.0 < epsilon < 1.0:
        raise ParameterError(f"epsilon must lie in (0, 1), got {epsilon}")
    return float(norm.pdf(norm.ppf(epsilon)) / epsilon)


def prune_delta(beta: float, n_terms: int, tol: float) -> float:
    """Smallest cut ``Δ`` with ``(1/β) log(1 + n_terms e^{−βΔ}) ≤ tol``."""
    return float(np.log(max(n_terms, 1) / np.expm1(beta * tol)) / beta) if n_terms else 0.0


def prune_bound(beta: float, n_far: int, delta: float) -> float:
    """``(1/β) log(1 + n_far e^{−βΔ})``: the most pruning can raise the soft-min."""
    return float(np.log1p(n_far * np.exp(-beta * delta)) / beta)


def softmin_scale_bound(
    U: float,
    sums: np.ndarray,
    pruned: float,
    prune_error: float,
    lam: np.ndarray,
    beta: float,
    tol: float,
    iters: int = 10,
) -> float:
    """Largest box share ``s ∈ [0, 1]`` (1: the full box) that keeps a pruned composite
    soft-min ``≥ tol`` after one period, from per-sphere displacement bounds.

    With ``S_s = Σ_i exp(−β(ρ_si − U))`` over the summed pairs of sphere ``s`` (``sums``),
    the pruned pairs' mass ``≤ pruned`` (each ``ρ > U + Δ``), and sphere ``s`` moving at most
    ``s·λ_s`` under any command of the box scaled by ``s`` (``lam`` at the full box; the
    bound is at least linear in the scale), every ``ρ_si`` drops by at most ``s·λ_s``, so the
    reported value after the period is at least

        g(s) = U − (1/β) log(Σ_s S_s e^{β s λ_s} + pruned · e^{β s max λ}) − prune_error.

    ``g`` decreases in ``s``; bisection for ``g(s) ≥ tol`` (``iters`` halvings).  Spheres far
    from every obstacle (``S_s`` tiny) may move fast; the single-Λ bound
    ``(h − tol)/max λ`` is the special case of one sphere carrying all the mass.
    """
    lam = np.ascontiguousarray(lam, dtype=np.float64)
    sums = np.ascontiguousarray(sums, dtype=np.float64)
    if lam.shape != sums.shape or not np.isfinite(lam).all():
        # (a NaN bound fails every comparison of the bisection: it would prove the full box)
        from kinova_splat.errors import ShapeError

        raise ShapeError(
            f"softmin_scale_bound: lam must be finite, one per sphere of sums {sums.shape} "
            f"(got shape {lam.shape})"
        )
    return float(_softmin_scale_kernel(U, sums, pruned, prune_error, lam, beta, tol, iters))


@nb.njit(cache=True)
def _g_softmin(U, log_s, lam, beta, prune_error, x):  # pragma: no cover - numba
    top = -np.inf
    for i in range(log_s.shape[0]):
        z = log_s[i] + beta * x * lam[i]
        if z > top:
            top = z
    acc = 0.0
    for i in range(log_s.shape[0]):
        acc += np.exp(log_s[i] + beta * x * lam[i] - top)
    return U - (top + np.log(acc)) / beta - prune_error


@nb.njit(cache=True)
def _softmin_terms(sums, pruned, lam):  # pragma: no cover - numba
    """(log S_s, λ_s) of the spheres with summed pairs, then the pruned pairs' (log mass,
    max λ): the terms of ``g``."""
    n = 0
    for i in range(sums.shape[0]):
        if sums[i] > 0.0:
            n += 1
    log_s = np.empty(n + 1)
    lam_k = np.empty(n + 1)
    lmax, k = 0.0, 0
    for i in range(sums.shape[0]):
        if lam[i] > lmax:
            lmax = lam[i]
        if sums[i] > 0.0:
            log_s[k] = np.log(sums[i])
            lam_k[k] = lam[i]
            k += 1
    # the pruned pairs, each of a sphere moving at most max λ (log-space: far spheres may
    # carry e^{βsλ} beyond floats)
    log_s[n] = np.log(pruned) if pruned > 0.0 else -690.0
    lam_k[n] = lmax
    return log_s, lam_k, lmax


def softmin_step_bound(U, sums, pruned, prune_error, lam, beta) -> float:
    """``g(1)`` of :func:`softmin_scale_bound`: a lower bound on the reported composite
    soft-min after one period in which sphere ``s`` moves at most ``lam[s]`` (e.g. the
    displacement bound of one command held for the period)."""
    lam = np.ascontiguousarray(lam, dtype=np.float64)
    sums = np.ascontiguousarray(sums, dtype=np.float64)
    log_s, lam_k, _ = _softmin_terms(sums, pruned, lam)
    return float(_g_softmin(U, log_s, lam_k, beta, prune_error, 1.0))


def softmin_next_value(robot, dt: float, u, softmin, prune_error: float, beta: float, subset):
    """The composite soft-min's proven value bound at ``q + u·dt`` (robot at ``q``) and the
    spheres' displacement bounds under ``u`` (``subset``: the barrier's spheres), or None
    where there is none: no ``softmin`` state, or a robot without the arm's per-command
    displacement bound (``RobotModel.point_step_bound``'s ``speeds``)."""
    if softmin is None or getattr(robot, "point_step_bound", None) is None:
        return None
    U, sums, pruned = softmin
    lam = robot.sphere_step_bound(dt, speeds=u)[subset]
    return softmin_step_bound(U, sums, pruned, prune_error, lam, beta), lam


@nb.njit(cache=True)
def _softmin_scale_kernel(U, sums, pruned, prune_error, lam, beta, tol, iters):  # pragma: no cover
    log_s, lam_k, lmax = _softmin_terms(sums, pruned, lam)
    if _g_softmin(U, log_s, lam_k, beta, prune_error, 1.0) >= tol:
        return 1.0
    g0 = _g_softmin(U, log_s, lam_k, beta, prune_error, 0.0)
    if g0 < tol:
        return 0.0
    # the single-Λ bound holds as well (g(s) ≥ g(0) − s·max λ): start the search there
    lo = min(max((g0 - tol) / lmax, 0.0), 1.0) if lmax > 0.0 else 0.0
    hi = 1.0
    for _ in range(iters):
        mid = 0.5 * (lo + hi)
        if _g_softmin(U, log_s, lam_k, beta, prune_error, mid) >= tol:
            lo = mid
        else:
            hi = mid
    return lo


@nb.njit(cache=True)
def _one_sphere_sums(p, means, cs, ids, r, beta, delta):  # pragma: no cover - numba
    """Over the candidates ``ids``: ``min ρ``, ``S = Σ exp(−β(ρ − min ρ))`` and the
    normalised gradient over the pairs with ``ρ ≤ min ρ + Δ``, those pairs' softmax
    weights, unit vectors and distances, and the candidate index of the minimum."""
    k = ids.size
    rho = np.empty(k)
    d = np.empty(k)
    n = np.empty((k, 3))
    m = np.inf
    arg = 0
    for a in range(k):
        i = ids[a]
        ex = p[0] - means[i, 0]
        ey = p[1] - means[i, 1]
        ez = p[2] - means[i, 2]
        da = np.sqrt(ex * ex + ey * ey + ez * ez)
        d[a] = da
        inv = 1.0 / da if da > 0.0 else 0.0
        n[a, 0], n[a, 1], n[a, 2] = ex * inv, ey * inv, ez * inv
        rho[a] = da - cs[i] - r
        if rho[a] < m:
            m = rho[a]
            arg = a
    keep = rho <= m + delta
    kk = int(keep.sum())
    wts = np.empty(kk)
    nk = np.empty((kk, 3))
    dk = np.empty(kk)
    S = 0.0
    g = np.zeros(3)
    b = 0
    for a in range(k):
        if keep[a]:
            e = np.exp(-beta * (rho[a] - m))
            wts[b] = e
            nk[b] = n[a]
            dk[b] = d[a]
            S += e
            g += e * n[a]
            b += 1
    wts /= S
    return m, S, g / S, wts, nk, dk, arg


@nb.njit(cache=True)
def _softmin_curvature(wts, n, d, w, beta):  # pragma: no cover - numba
    """``wᵀ∇²h w`` of the soft-min over the pairs (see :meth:`EnvironmentBarrier.curvature`)."""
    ww = w[0] * w[0] + w[1] * w[1] + w[2] * w[2]
    s1 = 0.0
    s2 = 0.0
    gw = 0.0
    for a in range(wts.size):
        nw = n[a, 0] * w[0] + n[a, 1] * w[1] + n[a, 2] * w[2]
        s1 += wts[a] * (ww - nw * nw) / d[a]
        s2 += wts[a] * nw * nw
        gw += wts[a] * nw
    return np.array([s1 - beta * (s2 - gw * gw)])


def effective_sigma(sigma, fisher_prior, position_prior: float, position_noise: float = 1.0):
    """``σ_eff = √(σ² + σ_μ²)`` [N] per Gaussian (issue 27, item 4): the Gaussian's largest
    scale ``σ`` [N] and the standard deviation of its mean,

        σ_μ² = 1 / (1/σ₀² + Ī_μ / σ_n²),

    ``Ī_μ`` the mean over the three coordinates of the mapper's accumulated Fisher
    information on the mean (``fisher_prior``'s ``means`` columns: Σ of Jᵀ J over the
    integrated views), ``σ₀ = position_prior`` [m] the prior of a just-seeded Gaussian's
    position and ``σ_n = position_noise`` the residual noise of that information's units.
    ``σ₀ = 0`` gives ``σ`` itself (the paper's barrier); without a prior (None, or one
    without the means' columns) ``σ_μ = σ₀``.  The margin ``c_ε σ_eff`` falls monotonically
    toward ``c_ε σ`` as the information grows."""
    from kinova_splat.errors import ShapeError
    from kinova_splat.splat.info.fisher import param_columns

    sigma = np.asarray(sigma, float)
    if position_prior <= 0.0:
        return sigma
    info = np.zeros(sigma.size)
    if fisher_prior is not None and "means" in fisher_prior.params:
        H = np.asarray(fisher_prior.H)
        if H.shape[0] != sigma.size:
            raise ShapeError(f"fisher_prior: {H.shape[0]} rows for a map of {sigma.size} Gaussians")
        info = H[:, param_columns(fisher_prior.params)["means"]].mean(axis=1)
    var_mu = 1.0 / (1.0 / position_prior**2 + np.maximum(info, 0.0) / position_noise**2)
    return np.sqrt(sigma**2 + var_mu)


def composite_reference(centers, radii, means, sigmas, c_eps: float, beta: float):
    """Unpruned composite ``h`` and ``∂h/∂p_s`` [S, 3] by brute force (the slow reference)."""
    diff = centers[:, None, :] - means[None, :, :]  # [S, N, 3]
    d = np.linalg.norm(diff, axis=2)
    rho = d - c_eps * sigmas[None, :] - radii[:, None]
    h = -logsumexp(-beta * rho) / beta
    w = np.exp(-beta * (rho - h))  # softmax weights, sum to 1
    g = np.einsum("sn,snk->sk", w / np.maximum(d, 1e-12), diff)
    return float(h), g, rho


@dataclass(frozen=True)
class EnvironmentInfo(Diagnostics):
    """Diagnostics of one :meth:`EnvironmentBarrier.compute`."""

    min_rho: float  # exact min clearance ρ over all pairs [m] (margin included)
    per_sphere_min: np.ndarray  # [S] (inf where pruned)
    n_terms: int  # pairs summed
    prune_error_bound: float  # ε subtracted from h [m]
    delta: float  # cut Δ [m]
    # composite mode: (U, per-sphere sums S_s [S], pruned mass) for softmin_scale_bound
    softmin: tuple | None = None
    path: str = "composite"  # composite, per_sphere, one_sphere or empty (no Gaussian)
    n_pairs: int = 0  # pairs before pruning (spheres × Gaussians)

    def branches(self) -> frozenset[str]:
        """The pass that computed h (``composite``, ``per_sphere``, ``one_sphere``,
        ``empty``), with ``pruned`` when the cut left out pairs and ``inactive_rows`` when a
        per-sphere row was padding."""
        out = {self.path}
        if self.path != "empty" and self.n_terms < self.n_pairs:
            out.add("pruned")
        if self.path == "per_sphere" and not np.all(np.isfinite(self.per_sphere_min)):
            out.add("inactive_rows")
        return frozenset(out)

    def log(self) -> dict[str, float]:
        return {"env_min_rho": self.min_rho, "env_terms": float(self.n_terms)}


@register_barrier("environment")
class EnvironmentBarrier(Barrier):
    """AV@R soft-min clearance of the robot's spheres to the map of the step context.

    Parameters: ``epsilon`` (AV@R level), ``beta`` [1/m], ``margin`` [m] added to every sphere
    radius, ``buffer`` [m] sampled-data buffer of the row (see :mod:`..barrier`), ``mode``
    ``"composite"`` (one row) or ``"per_sphere"``, ``prune_tol`` [m] (pruning error bound),
    ``activation`` [m] (per-sphere mode only), ``cell`` [m] (voxel size of the index),
    ``position_prior`` [m] and ``position_noise`` (the position uncertainty of each
    Gaussian in its AV@R distance, :func:`effective_sigma`; 0: the paper's barrier).
    The spatial index is the map view's, built once per map update (shared by every
    environment barrier with the same ``epsilon`` and ``cell``).
    """

    candidate_check = True
    branches = ("composite", "per_sphere", "one_sphere", "empty", "pruned", "inactive_rows")

    def __init__(
        self,
        robot,
        epsilon: float = 0.3,
        beta: float = 300.0,
        margin: float = 0.01,
        mode: str = "composite",
        prune_tol: float = 1e-4,
        activation: float = 0.3,
        cell: float = 0.04,
        alpha: ClassK | dict | None = None,
        buffer: float = 0.01,
        label: str | None = None,
        position_prior: float = 0.0,
        position_noise: float = 1.0,
    ):
        super().__init__(alpha, buffer=buffer, label=label)
        self.position_prior = check_scalar("position_prior", position_prior, lo=0.0)
        self.position_noise = check_scalar("position_noise", position_noise, lo=0.0, lo_open=True)
        if mode not in ("composite", "per_sphere"):
            raise UnknownNameError(f"unknown mode {mode!r}; use 'composite' or 'per_sphere'")
        self.mode = mode
        check_scalar("beta", beta, lo=0.0, lo_open=True)
        check_scalar("margin", margin, lo=0.0)
        check_scalar("prune_tol", prune_tol, lo=0.0, lo_open=True)
        check_scalar("cell", cell, lo=0.0, lo_open=True)
        check_scalar("activation", activation, lo=0.0)
        self.epsilon, self.beta = float(epsilon), float(beta)
        self.c_eps = avar_factor(self.epsilon)
        self.margin = float(margin)
        self.prune_tol = float(prune_tol)
        self.activation = float(activation)
        self.cell = float(cell)
        sp = robot.spheres
        self.radii = sp.radius + self.margin  # [S]
        self.n_spheres = self.radii.size
        self._bodies = sp.body
        self._order = np.arange(self.n_spheres, dtype=np.int64)
        self._version: tuple[int, int] | None = None  # (id of the map view, its version)
        self.index: GaussianGridIndex | None = None
        self._pairs: tuple | None = None  # (p, token, version, weights, n, d): one sphere
        self._hint1: tuple | None = None  # (token, version, closest Gaussian, p): one sphere
        self.delta = 0.0
        self.prune_error = 0.0

    # ------------------------------------------------------------------ map updates
    def sigmas(self, world: MapView) -> np.ndarray:
        """The spread [N] of each Gaussian in its AV@R distance: its largest scale, and with
        ``position_prior`` > 0 its position uncertainty too (:func:`effective_sigma`;
        shared per map version)."""
        if self.position_prior <= 0.0:
            return world.max_sigma()
        return world.shared(
            ("effective_sigma", self.position_prior, self.position_noise),
            lambda: effective_sigma(
                world.max_sigma(), world.fisher_prior, self.position_prior, self.position_noise
            ),
        )

    def _sigma_key(self) -> tuple:
        return (self.position_prior, self.position_noise) if self.position_prior > 0 else ()

    def index_of(self, world: MapView) -> GaussianGridIndex:
        """The map view's grid index for this barrier's ``c_ε`` and cell (shared, cached)."""
        return world.shared(
            ("gaussian_grid", self.c_eps, self.cell, *self._sigma_key()),
            lambda: GaussianGridIndex(
                world.gmap.means, self.c_eps * self.sigmas(world), cell=self.cell
            ),
        )

    def _refresh(self, world: MapView) -> GaussianGridIndex | None:
        """Per map update: the grid index (None for a one-sphere robot, whose row comes from
        the map's k-d tree: :meth:`_one_sphere`), the cut ``Δ`` and the pruning bound."""
        key = (world.token, world.version)
        if key != self._version:
            one = self.mode == "composite" and self.n_spheres == 1
            self.index = None if one else self.index_of(world)
            n = len(world.gmap)
            n_terms = self.n_spheres * n if self.mode == "composite" else n
            self.delta = prune_delta(self.beta, n_terms, self.prune_tol)
            self.prune_error = prune_bound(self.beta, n_terms, self.delta) if n_terms else 0.0
            self._version = key
        return self.index

    # ------------------------------------------------------------------ barrier
    def n_rows(self) -> int:
        return 1 if self.mode == "composite" else self.n_spheres

    def row_names(self) -> tuple[str, ...]:
        return (
            ("environment",)
            if self.mode == "composite"
            else tuple(f"environment[sphere {s}]" for s in range(self.n_spheres))
        )

    def compute(self, ctx: StepContext) -> BarrierValue:
        robot = ctx.robot
        index = self._refresh(ctx.world)
        P = robot.sphere_centers()
        nu = robot.nu
        if len(ctx.world.gmap) == 0:
            info = EnvironmentInfo(
                np.inf, np.full(self.n_spheres, np.inf), 0, 0.0, self.delta, path="empty"
            )
            return BarrierValue(
                np.full(self.n_rows(), np.inf),
                np.zeros((self.n_rows(), nu)),
                np.zeros(self.n_rows(), dtype=bool),
                info=info,
            )
        if index is None:
            return self._one_sphere(ctx, P)
        if self.mode == "composite":
            U, S, G, cnt, smin = index.composite(P, self.radii, self.delta, self.beta)
            tot = S.sum()
            h = U - np.log(tot) / self.beta - self.prune_error
            g = G / tot  # [S, 3] = ∂h/∂p_s
            grad = robot.point_rows(self._bodies, P, g)
            info = EnvironmentInfo(
                float(smin.min()),
                smin,
                int(cnt.sum()),
                self.prune_error,
                self.delta,
                (float(U), S, float(np.expm1(self.beta * self.prune_error))),
                "composite",
                self.n_spheres * len(ctx.world.gmap),
            )
            return BarrierValue(
                np.array([h]), grad.sum(axis=0)[None, :], np.ones(1, dtype=bool), info=info
            )
        best = index.nearest(P, self.radii, self.delta, self.activation, True, self._order)
        # visit the closest spheres first next time (tighter running minimum, earlier stops)
        self._order = np.argsort(best, kind="stable").astype(np.int64)
        finite = np.isfinite(best)
        S, G, cnt = index.accumulate(P, self.radii, best, self.delta, self.beta)
        h = np.full(self.n_spheres, np.inf)
        g = np.zeros((self.n_spheres, 3))
        h[finite] = best[finite] - np.log(S[finite]) / self.beta - self.prune_error
        g[finite] = G[finite] / S[finite, None]
        grad = robot.point_rows(self._bodies, P, g)
        m = float(best[finite].min()) if finite.any() else np.inf
        info = EnvironmentInfo(
            m,
            best,
            int(cnt.sum()),
            self.prune_error,
            self.delta,
            path="per_sphere",
            n_pairs=int(finite.sum()) * len(ctx.world.gmap),
        )
        return BarrierValue(h, grad, finite, info=info)

    def values(self, ctx: StepContext) -> tuple[np.ndarray, np.ndarray | None]:
        """Composite mode over the grid index: the row's value without its gradient (the
        same pass and the same number as :meth:`compute`); otherwise :meth:`compute`'s."""
        index = self._refresh(ctx.world)
        if self.mode != "composite" or index is None or len(ctx.world.gmap) == 0:
            return super().values(ctx)
        U, S, _, _, _ = index.composite(
            ctx.robot.sphere_centers(), self.radii, self.delta, self.beta
        )
        return np.array([U - np.log(S.sum()) / self.beta - self.prune_error]), None

    def step_bound(self, ctx: StepContext, value: BarrierValue) -> float | None:
        """The soft-min of 1-Lipschitz clearances is 1-Lipschitz in the sphere positions:
        ``h`` drops by at most the largest sphere displacement of one period."""
        bound = getattr(ctx.robot, "sphere_step_bound", None)
        return None if bound is None else float(np.max(bound(ctx.dt), initial=0.0))

    def next_value_bound(self, ctx: StepContext, value: BarrierValue, u) -> np.ndarray | None:
        """Composite mode: :func:`softmin_step_bound` with each sphere's displacement bound
        under the command ``u`` (``robot.sphere_step_bound(dt, speeds=u)``)."""
        info = value.info
        if not isinstance(info, EnvironmentInfo):
            return None
        out = softmin_next_value(
            ctx.robot, ctx.dt, u, info.softmin, self.prune_error, self.beta, slice(None)
        )
        return None if out is None else np.array([out[0]])

    def scale_bound(self, ctx: StepContext, value: BarrierValue, tol: float, lam):
        """Composite mode: :func:`softmin_scale_bound` from each sphere's own displacement
        bound (spheres far from the map may move at full speed); else the default."""
        info = value.info
        bound = getattr(ctx.robot, "sphere_step_bound", None)
        if not isinstance(info, EnvironmentInfo) or info.softmin is None or bound is None:
            return super().scale_bound(ctx, value, tol, lam)
        U, sums, pruned = info.softmin
        return softmin_scale_bound(U, sums, pruned, self.prune_error, bound(ctx.dt), self.beta, tol)

    def _offsets(self, world: MapView):
        """``c_ε σ_i`` [N] and their maximum (shared per map version)."""
        key = (self.c_eps, *self._sigma_key())
        cs = world.shared(("avar_offsets", *key), lambda: self.c_eps * self.sigmas(world))
        cmax = world.shared(("avar_offsets_max", *key), lambda: float(cs.max()))
        return cs, cmax

    def _one_sphere(self, ctx: StepContext, P: np.ndarray) -> BarrierValue:
        """The composite row of a robot with one sphere (a mobile robot) from the map's k-d
        tree: the nearest mean gives an upper bound ``U₀ ≥ min ρ``, one ball query of radius
        ``U₀ + Δ + r + max c_ε σ`` holds every pair with ``ρ ≤ U₀ + Δ``, and the pairs with
        ``ρ ≤ min ρ + Δ`` are summed: the grid pass's value and pruning bound, with the exact
        minimum as the reference.  After a call, the closest Gaussian of that call gives
        ``U₀`` (any pair's ``ρ`` bounds the minimum) instead of a nearest-neighbour query while
        the sphere has moved less than 0.3 m (``U₀ ≤ min ρ + 2·move``: a farther jump would
        make the ball large).  For one sphere the grid pass scans every cell of a box of
        half-size ``U + Δ + r``; the two tree queries cost 2–4× less (measured on the
        navigation maps).  The summed pairs are kept for :meth:`curvature`."""
        world = ctx.world
        tree = world.kdtree()
        cs, cmax = self._offsets(world)
        p = np.ascontiguousarray(P[0], dtype=np.float64)
        r = float(self.radii[0])
        means = world.gmap.means
        hint = self._hint1
        if (
            hint is not None
            and hint[:2] == (world.token, world.version)
            and float(np.sum((p - hint[3]) ** 2)) < _HINT_REACH**2
        ):
            j = hint[2]  # the closest Gaussian of the last call: its ρ bounds min ρ here
            d1 = float(np.sqrt(np.sum((p - means[j]) ** 2)))
        else:  # first call, a new map, or a jump: its bound would make the ball query large
            d1, j = tree.query(p, k=1)
        U0 = float(d1 - cs[j] - r)
        ids = np.asarray(tree.query_ball_point(p, U0 + self.delta + r + cmax), dtype=np.int64)
        m, S, g, wts, n, d, arg = _one_sphere_sums(p, means, cs, ids, r, self.beta, self.delta)
        self._hint1 = (world.token, world.version, int(ids[arg]), p.copy())
        h = m - np.log(S) / self.beta - self.prune_error
        self._pairs = (p.copy(), world.token, world.version, wts, n, d)
        grad = ctx.robot.point_rows(self._bodies, P, g[None, :])
        info = EnvironmentInfo(
            m,
            np.array([m]),
            int(wts.size),
            self.prune_error,
            self.delta,
            (m, np.array([S]), float(np.expm1(self.beta * self.prune_error))),
            "one_sphere",
            len(means),
        )
        return BarrierValue(np.array([h]), grad.sum(axis=0)[None, :], np.ones(1, bool), info=info)

    def curvature(self, ctx: StepContext, value: BarrierValue, w: np.ndarray):
        """``wᵀ∇²h w`` [1/m · (units of w)²] of the composite row with respect to the sphere
        centre, for a robot of one sphere moved with the identity Jacobian (a point robot's
        kinematic view, :mod:`kinova_splat.nav.robots`); None otherwise.

        Over the pairs the row summed (``ρ ≤ min ρ + Δ``, kept by :meth:`_one_sphere`),
        with softmax weights ``w_i``, unit vectors ``n_i`` and distances ``d_i``::

            wᵀ∇²h w = Σ w_i (‖w‖² − (n_iᵀw)²)/d_i − β (Σ w_i (n_iᵀw)² − (∇hᵀw)²)

        (``∇²ρ_i = (I − n_i n_iᵀ)/d_i``; the second term is the soft-min's own coupling, β
        times the weighted variance of ``n_iᵀw``).  Exact for the summed pairs: a finite
        difference of the pruned gradient would amplify the pruned terms' jumps (up to
        ``expm1(β·prune_tol)`` of the total mass) by ``1/η``.
        """
        info = value.info
        if (
            self.mode != "composite"
            or self.n_spheres != 1
            or ctx.robot.nu != 3
            or not isinstance(info, EnvironmentInfo)
            or info.softmin is None
        ):
            return None
        world = ctx.world
        p = ctx.robot.sphere_centers()[0]
        pairs = self._pairs
        if not (
            pairs is not None
            and pairs[1:3] == (world.token, world.version)
            and np.array_equal(pairs[0], p)
        ):
            self.compute(ctx)  # the pairs of this position
            pairs = self._pairs
        assert pairs is not None
        wts, n, d = pairs[3], pairs[4], pairs[5]
        return _softmin_curvature(wts, n, d, np.asarray(w, dtype=np.float64), self.beta)

    def reference(self, robot, gaussian_map, fisher_prior=None) -> float:
        """Unpruned composite ``h`` by brute force over every pair (slow; for tests)."""
        P = robot.sphere_centers()
        sig = effective_sigma(
            gaussian_map.max_sigma(), fisher_prior, self.position_prior, self.position_noise
        )
        h, _, _ = composite_reference(P, self.radii, gaussian_map.means, sig, self.c_eps, self.beta)
        return h


__all__ = [
    "EnvironmentBarrier",
    "EnvironmentInfo",
    "avar_factor",
    "composite_reference",
    "effective_sigma",
    "prune_bound",
    "softmin_scale_bound",
    "prune_delta",
]
