"""The active-perception barrier (paper §III-B): information gain near the predicted path.

Trajectory mask
---------------
:class:`TrajectoryMask` rolls the nominal command out over a short horizon,
``q_τ = q + τ·dt·s·u_ref`` (τ = 0..H, position limits clipped), takes the camera-frame
positions ``p̄_τ`` and gives each a radius

    r_τ = r_min + β₁ exp(−β₂ min_i ρ_i(p̄_τ)),   ρ_i(p) = ‖μ_i − p‖ − c_ε σ_i − r_rob

(the AV@R clearance of the environment barrier, ``σ_i = max scale``; the minimum is
taken over the ``k`` nearest means, floored at 0).  The masked set is every Gaussian whose
mean lies in the union of the balls ``B(p̄_τ, r_τ)`` — larger where the path runs close to
the map.  Two additions to the paper's mask, both documented choices for a wrist camera:

* **minimum look-ahead**: at the start of a motion ``u_ref`` is ≈ 0 and the rollout
  collapses to a ball of ``r_min`` around the camera (often empty).  When the
  first-order camera travel ``‖J_cam,v u_ref‖·H·dt`` is below ``min_lookahead`` the
  command is stretched by ``s`` (direction kept, ``s ≤ max_stretch``) so that the
  predicted path reaches ``min_lookahead`` metres ahead; otherwise ``s = 1``.
* **view look-ahead**: balls (same radius rule) at the points ``d·forward`` ahead of the
  current camera for ``d`` in ``view_lookahead``: the part of the scene the camera is
  about to approach / is looking at, which a wrist camera must see before the arm
  gets there.  ``view_lookahead = ()`` gives the paper's mask exactly.

**Soft mask** (``mask_band`` > 0, off by default).  Membership in the union of balls is a
step: a Gaussian that crosses a ball's edge as the command or the state moves enters or
leaves the EIG, and the goal mode's ``I_ref`` (the goal view's EIG over the same set)
jumps with it.  With a band ``b`` each Gaussian's weight is ``max_τ S((r_τ + b − ‖μᵢ −
p̄_τ‖) / b)`` (``S(t) = t²(3 − 2t)`` on [0, 1]): 1 inside a ball as before, falling
smoothly to 0 at ``b`` beyond its edge, so that the EIG, ``I_ref`` and ``h_p`` are
continuous in the path.  It multiplies the masked Gaussian's EIG weights (appearance,
range and, for ``geometry_eig="full"``, every column).

``MaskResult.path`` is the predicted camera path (used for the frontier distance ``d_k``),
``centers``/``radii`` the balls (path, then view points).

Barrier
-------
The information of the current wrist view about the masked Gaussians is FisherRF's
``EIG = Σ_j H_obs[j] / (H_prior[j] + λ)`` over the **appearance parameters** (colour and
opacity) of the masked set and their **range** (position along the viewing ray), over
RGB and depth (see :mod:`kinova_splat.splat.info.eig_grad`): the observed Fisher
information of these parameters is a function of the compositing weights alone, which
makes an exact first-order (reverse-mode) camera-pose gradient possible.  The FisherRF
*selector* scores views with all parameters.  ``geometry_eig = "none"`` leaves the range
term out (appearance only).

Geometry (``geometry_eig = "range"``, the default).  Each masked Gaussian also carries
its position along its viewing ray, ``zᵢ = dᵢ·μᵢ`` (``dᵢ`` the unit ray from the camera
to ``μᵢ``).  The depth channel ``D = Σ wᵢ zᵢ`` gives ``∂D/∂zᵢ = wᵢ`` (the compositing
weights held, as for colour: ``∂C/∂cᵢ = wᵢ``), so its observed information is
``w_depth Σ_p wᵢp²``, the colour channel's with another weight, and its prior is the
means' prior Fisher along the ray, ``dᵢᵀ diag(H_prior[μᵢ]) dᵢ``.  The term folds into the
colour weights, ``w_colorᵢ += (w_depth / w_rgb) / (dᵢᵀ H dᵢ + λ_μ)`` (``λ_μ`` the
relative damping of the means' columns), so the value and the exact reverse-mode
gradient come from the same kernel; the ray directions are taken at the evaluated view
and held during the step (like the mask and the prior).  What it leaves out of the
means' Fisher is the image-plane part (``∂α/∂μ``: footprints moving across pixels), whose
pose gradient needs the renderer's second derivatives (see
:mod:`kinova_splat.splat.info.eig_grad`).  ``geometry_eig = "full"`` takes FisherRF's EIG
over every parameter the prior carries instead (means with their image-plane part,
scales, opacity, colours; each group with its damped ``λ``), rendered on the same support
window, with the pose gradient by forward differences over the camera twist (6 more
renders a step, ``fd_eps`` per component; the map, the mask and the support held as in
the ``"fd"`` mode).  How close the two EIGs rank views to
FisherRF's EIG over every parameter is measured by
:mod:`kinova_splat.experiments.eig_study` (docs/protocol.md).

Conditioning.  With FisherRF's absolute ``λ = 1e-6`` a Gaussian the prior has (almost)
never informed weighs ~1e6 while a well-observed one weighs ~1: the EIG of the online map
is then the count of a few barely-observed Gaussians in view (values 1e3–4e4 in the
shelf) and jumps by orders of magnitude when one of them enters or leaves the view.
Two documented changes, neither altering the paper's semantics ``h_p = I − I_c``:

* ``damping_rel`` (default 0.1): ``λ = max(damping, damping_rel · median of the positive
  prior entries)``, per parameter group (colour, opacity).  A never-observed Gaussian
  then counts as ``1/damping_rel`` (= 10) typical observations, and EIG is in units of
  "typical observations' worth of information".  ``damping_rel = 0`` gives FisherRF's λ.
* ``info_threshold_mode`` fixes the threshold ``I_c`` and the scale of the row::

      h_p = (EIG − κ I_ref) / max(I_ref, EIG, ref_floor)     (zero set of EIG − κ I_ref)

  (``κ = info_ratio``) with the divisor floored at ``ref_floor`` (no division by 0) and
  held fixed within a step, and the goal mode's ``I_ref`` (the goal view's EIG) not
  floored: the goal view then always satisfies the row (``EIG_goal ≥ κ EIG_goal``).  The
  run and motion modes floor their ``I_ref`` (a first view that sees nothing still sets
  a threshold).  With the goal's ``I_ref`` floored too (as the reference scale has it), a
  goal view that sees less than ``κ·ref_floor`` of the mask lies outside the row's safe
  set: on test/side_wall ``I_ref`` sat at the floor on 75 % of the Splat-CBF view steps,
  the row held the camera on its zero set short of the goal, and 8 of 54 motions ended
  short of it, 5 of them stalled (docs/protocol.md, "The floor of I_ref").  ``h_p`` is
  dimensionless, lies in ``[−κ, 1]``, and the slack weight ``ξ`` (in units of
  ``h_p⁻²``) means the same on every map.  Where the view holds less than the reference
  (``EIG ≤ I_ref`` with ``I_ref ≥ ref_floor``) this is ``EIG / I_ref − κ``.  Dividing by ``I_ref``
  alone (``h_scale = "reference"``) leaves ``h_p`` unbounded above: when the
  reference view sees little of the mask (the goal view of a motion whose path runs far
  from the goal's target: ``I_ref`` at its floor), ``h_p`` read 400–700 with a gradient of
  1e4, and the row, though satisfied, in effect forbade any loss of the current view's
  information faster than ``γ/h_p`` (≈ 2 % per second; the slack could pay for more, at a
  cost far above a deviation's), as the ``"motion"`` mode would; measured against the
  bounded scale in docs/protocol.md ("The scale of h_p").

  ``"goal"`` (default): ``I_ref`` is the EIG of the motion's *goal view* (``ctx.goal``)
  over the same mask, evaluated every step, and ``κ`` fades linearly to 0 within
  ``goal_radius`` of the goal: the row asks the camera to hold at least ``κ``
  of the path information the goal view would give, and is satisfied at the goal, so a
  motion can come to rest there (without a goal ``I_ref`` keeps its last value, the first
  view's EIG if none was set, as in ``"run"``; the modes are compared in
  docs/protocol.md).  ``"goal_held"``: the same reference, taken at the first step after a
  map update or a motion's start and held until the next: the goal view's EIG over a mask
  that follows the command changes from step to step (in a quick paired run on the shelf
  it jumped by a median 52 % a step, ``h_p`` changed sign on 70 of 124 steps and the
  command turned back with it: docs/barriers.md, "The k nearest cubes"); held, the row
  value moves only with the camera.  ``κ`` fades within ``goal_radius`` as in ``"goal"``,
  so the row is satisfied at the goal.  ``"run"``: ``I_ref`` is the EIG of the
  first controlled view of the run and is **never reset**: ``I_c = κ I_ref`` is the
  paper's fixed threshold, with its value taken from the run's own first view instead of
  a number written for one scene.  As the map improves, views hold less information,
  ``h_p`` falls below 0 and the row asks for views that hold more (slack-arbitrated by
  ``ξ``).  ``"motion"`` (formerly
  ``"relative"``, kept as an alias): ``I_ref`` is reset at every map update and at the start
  of every motion, so every segment starts satisfied (``κ < 1``) and the row only slows the
  loss of the current view's information; it never asks for new information (measured
  against ``"run"`` in docs/protocol.md).  ``"reachable"``: ``I_ref`` is the best EIG,
  over this step's mask, of the current view and the four views the camera reaches within
  the horizon by turning about its x and y axes (:meth:`PerceptionBarrier.turn_angles`,
  the occupancy term's reachable set below), held fixed during the step, and ``κ`` fades
  within ``goal_radius`` of the goal as in ``"goal"``.  The threshold is attainable by
  construction: the best of those views meets it (``EIG ≥ κ I_ref``), so the row asks for
  a turn toward more information within reach, never for the goal view's information far
  from the goal; ``h_p`` lies in ``[−κ, 1 − κ]`` and is ``1 − κ`` at a view that is best
  among its neighbours.  Four more EIG evaluations (no gradient) a step.
  ``"absolute"``: ``h_p = EIG − info_threshold`` in EIG units (the paper's form with a
  hand-set number).

Occupancy information (``occupancy_weight`` ω > 0; issue 27).  The Gaussian EIG scores
Gaussians that exist; unknown space holds none.  With ω > 0 and an occupancy grid in the
map view, ``h_p`` is the weighted share of two parts on the same bounded relative scale,
``h_p = (1 − ω) h_gauss + ω h_occ`` (each in ``[−κ, 1]``), with

    h_occ = (I_occ − κ I_occ,ref) / max(I_occ,ref, I_occ, occupancy_floor)

``I_occ`` (:mod:`kinova_splat.splat.info.occupancy_gain`) is the occupancy entropy [nats]
the view would see of the voxels the next motion needs: the robot's moving spheres along
the trajectory mask's rollout (``robot.sphere_path``) plus ``occupancy_margin``, voxels at
the grid's clamp left out; a smooth frustum on the viewing angles, soft walls of the
angle the camera can turn within the horizon (:meth:`PerceptionBarrier.turn_angles`: the
largest turn about the camera's x and y axes over ``occupancy_speed`` times the input
box, capped at π/4), occlusion by occupied voxels held during the step.  Its reference
is attainable by construction: the best of the current view, the four views turned by
those angles (:meth:`reachable_views`) and the goal view, so ``h_occ ≥ 0`` at the best
of them; κ and its fade near the goal are the Gaussian part's.  The gradient is exact
(the twist gradient of ``I_occ`` through the LOCAL camera Jacobian; tested against the
row's own joint differences).  ω = 0 (the default, and the paper's row) leaves the term
out; the relative modes only (``absolute`` with ω > 0 is a :class:`ConfigError`).

Frontier cue.  ``d_k`` (the slack weight's frontier distance) is the distance *ahead of
the motion* to the frontier: the arc length along the predicted camera path, continued
beyond its end along its last direction (along the optical axis when the camera does not
move) up to ``frontier_range`` metres in all, to the first point whose occupancy voxel is
not known free (inf: none within the range).  The paper's ``min_τ d_front(p̄_τ)`` over
*all* frontier voxels (``frontier_mode = "path"``) is ≈ 1–2 cm at every step for a wrist
camera, which always sits at the edge of its own observed cone, with the frontier right
beside and behind it: ξ then stayed near ξ_max throughout (ξ ≈ 84 at every step).

Cost per step: the view's *support* — the image window (at the barrier resolution)
covering the projected masked Gaussians with a ``cull_guard``-σ band, and the Gaussians of
the whole map inside that window's frustum (occluders included) — is found once, and only
that sub-map is rendered in the cropped window (exact: other pixels and Gaussians carry no
information about the masked set).  These renders are small (a ≤ 40×30 window over a
few thousand Gaussians), so the numba kernels run single-threaded (``threads = 1``): the
parallel fork/join costs more than it saves, and on a shared 2-core CPU a parallel launch
waits for a busy core (measured 95 ms vs 24 ms per controller step at 1e5 Gaussians).
The support is held fixed during one step (the FD mode evaluates the same function).

``∂h_p/∂q = (∂h_p/∂ξ) · J_cam(q)`` with ``ξ`` the camera twist (right perturbation,
camera frame) and ``J_cam`` Pinocchio's LOCAL Jacobian of the camera frame.
``gradient="fd"`` instead differentiates the EIG by central finite differences over the
joints (the paper's approach; ``2·nv`` EIG evaluations), for comparison and tests; both
modes then scale it as the value (``(∇EIG − I_ref ∇κ) / max(I_ref, EIG, ref_floor)``).
The map, the prior, the mask, the support, ``I_ref`` and the divisor are held fixed during
one step.
A robot whose camera moves at zero input (the kinematic bicycle: ``ξ = ξ₀ + J_cam u`` with
``ξ₀ = robot.camera_drift()``) also gets the drift ``L_f h_p = (∂h_p/∂ξ) · ξ₀``, scaled as
the gradient (in the ``"goal"`` mode less the fade's rate along the camera's drift
velocity), in :attr:`BarrierValue.drift`; ``gradient="fd"`` assumes ``q̇ = u`` and refuses
such a robot, and any whose state size is not ``nu`` (:class:`ConfigError`).

The row is soft: ``∇h_pᵀ u + δ_p ≥ −α_p(h_p)`` with slack cost ``½ ξ_k δ_p²`` (see
:class:`~kinova_splat.cbf.slack.SlackWeight`).  The default ``α_p`` is
``TanhClassK(γ = 10 s⁻¹, scale = 1)``: linear (``γ h_p``) for ``|h_p| ≲ 1`` — the range of
the dimensionless relative barrier — and saturating at ``γ`` beyond, so that a far-violated
row asks for a bounded rate (an unbounded ``b_p`` of ~1e5, as the absolute EIG of the online
map produced, leaves the QP so badly scaled that the solver fails and the filter brakes).
"""

from __future__ import annotations

import time
from contextlib import contextmanager
from dataclasses import dataclass, field, replace
from itertools import chain

import numpy as np
from numba import njit

from kinova_splat.cbf.barrier import (
    Barrier,
    BarrierValue,
    ClassK,
    Diagnostics,
    TanhClassK,
    make_class_k,
)
from kinova_splat.cbf.barriers.environment import avar_factor
from kinova_splat.cbf.interface import MapView, StepContext
from kinova_splat.cbf.registry import register_barrier
from kinova_splat.errors import ConfigError, KinovaSplatError, UnknownNameError
from kinova_splat.splat.gaussian_map import GaussianMap
from kinova_splat.splat.info.fisher import range_prior, relative_damping
from kinova_splat.splat.render import NEAR

GEN3_WRIST_FOVY = 41.83792730009236  # [deg] the Gen3 wrist camera (robots/kinova_gen3/gen3.xml)
THRESHOLD_MODES = ("goal", "goal_held", "reachable", "run", "motion", "relative", "absolute")
H_SCALES = ("bounded", "reference")  # h_p's divisor: max(I_ref, EIG, ref_floor) | I_ref


@dataclass
class PerceptionConfig:
    horizon: int = 10  # H: rollout steps
    dt: float = 0.05  # [s] rollout step
    r_min: float = 0.10  # [m] minimum look-ahead radius
    beta1: float = 0.15  # [m] radius gain
    beta2: float = 10.0  # [1/m] decay of the radius with clearance
    r_rob: float = 0.05  # [m] radius of the camera body in ρ
    epsilon: float = 0.3  # AV@R level of ρ
    k_nearest: int = 8  # neighbours searched for min ρ
    min_lookahead: float = 0.15  # [m] predicted camera travel the rollout is stretched to
    max_stretch: float = 50.0  # cap on that stretch factor s
    view_lookahead: tuple[float, ...] = (0.15, 0.3)  # [m] mask balls ahead of the camera
    # [m] soft edge of the mask balls (module docstring, "Soft mask"): a Gaussian's weight
    # falls smoothly from 1 at a ball's radius to 0 at radius + mask_band; 0: the paper's
    # binary mask
    mask_band: float = 0.0
    # goal | goal_held | reachable | run | motion (relative) | absolute
    info_threshold_mode: str = "goal"
    info_ratio: float = 0.8  # κ of the "goal", "run" and "motion" modes
    goal_radius: float = 0.1  # [m] "goal" mode: κ fades linearly to 0 within this of the goal
    info_threshold: float = 0.0  # I_c of the absolute mode (EIG units)
    ref_floor: float = 1.0  # floor of h_p's divisor (bounded scale), of I_ref (reference)
    # scale of h_p in the goal / run / motion modes: "bounded" divides EIG − κ I_ref by
    # max(I_ref, EIG, ref_floor) (h_p in [−κ, 1]); "reference" divides by I_ref alone
    h_scale: str = "bounded"
    resolution: tuple[int, int] = (40, 30)  # EIG render size (W, H)
    fovy: float = GEN3_WRIST_FOVY  # [deg] used when the map view has no K
    weight_rgb: float = 1.0
    weight_depth: float = 1.0
    # geometry in the EIG: "range" (default) adds each masked Gaussian's position along its
    # viewing ray (information from the depth channel; module docstring); "none": the
    # appearance parameters only; "full": FisherRF's EIG over every parameter the prior
    # carries (means, scales, opacity, colours), its pose gradient by forward differences
    # over the camera twist (6 more renders a step)
    geometry_eig: str = "range"
    damping: float = 1e-6  # absolute λ (FisherRF); the floor of the relative one
    damping_rel: float = 0.1  # λ = max(damping, damping_rel · median positive prior)
    gradient: str = "analytic"  # "analytic" or "fd"
    # [rad] joint step of the FD gradient; with geometry_eig="full" also the twist step of
    # its gradient ([m] for the linear, [rad] for the angular components)
    fd_eps: float = 1e-4
    max_masked: int = 20000  # cap on the masked set (nearest to the path kept)
    cull_guard: float = 3.5  # σ band of the support window / frustum cull
    precision: str = "float32"  # raster precision of the EIG
    # numba threads of the EIG kernels (None: numba's setting, every core in a lone process;
    # the experiment pool gives each of N workers cpu_count // N)
    threads: int | None = None
    frontier_mode: str = "ahead"  # d_k: free run ahead of the motion | "path" (the paper's)
    frontier_range: float = 1.0  # [m] how far ahead d_k looks (along path + extension)
    # information about the occupancy the next motion needs (module docstring, "Occupancy
    # information"): its share ω of h_p (0, the paper's row: left out; 1: alone).  The
    # swept volume: the robot's spheres along the rollout plus occupancy_margin [m]
    occupancy_weight: float = 0.0
    occupancy_margin: float = 0.05  # [m]
    occupancy_near: float = 0.1  # [m] the depth camera's nearest useful range
    occupancy_far: float = 2.0  # [m] and its farthest
    # the share of the joint speed limits the reachable turn is computed at (the filter's
    # near_velocity_scale: the speed near known space's edge)
    occupancy_speed: float = 0.3
    occupancy_floor: float = 0.6931471805599453  # [nats] floor of the divisor: one voxel


@dataclass
class MaskResult:
    index: np.ndarray  # [M] masked Gaussian indices
    centers: np.ndarray  # [B, 3] ball centres: the path, then the view look-ahead points
    radii: np.ndarray  # [B]
    min_rho: np.ndarray  # [B]
    path: np.ndarray | None = None  # [H+1, 3] predicted camera positions
    stretch: float = 1.0  # factor s applied to u_ref in the rollout
    # [M] membership in (0, 1] (None: 1 each, the binary mask)
    weight: np.ndarray = None  # type: ignore[assignment]

    def __post_init__(self) -> None:
        if self.path is None:
            self.path = self.centers
        if self.weight is None:
            self.weight = np.ones(len(self.index))


class TrajectoryMask:
    """Gaussians near the camera's predicted path (see the module docstring).

    Reads the map (its shared k-d tree and σ) from the step's
    :class:`~kinova_splat.cbf.interface.MapView`; the robot is at its current state.
    """

    def __init__(self, config: PerceptionConfig | None = None):
        self.config = config or PerceptionConfig()
        self.c_eps = avar_factor(self.config.epsilon)

    def stretch(self, robot, u_ref) -> float:
        """The factor ``s`` of the minimum look-ahead (1 when the path is long enough)."""
        c = self.config
        if c.min_lookahead <= 0:
            return 1.0
        v = robot.camera_jacobian(reference="world")[:3] @ u_ref
        travel = float(np.linalg.norm(v)) * c.horizon * c.dt
        if travel >= c.min_lookahead or travel < 1e-9:
            return 1.0
        return float(min(c.min_lookahead / travel, c.max_stretch))

    def compute(self, robot, u_ref, world: MapView) -> MaskResult:
        c = self.config
        u_ref = np.asarray(u_ref, float)
        s = self.stretch(robot, u_ref)
        path = robot.camera_path(s * u_ref, c.horizon, c.dt)
        T = robot.camera_pose()
        ahead = [T[:3, 3] + d * T[:3, 2] for d in c.view_lookahead]
        P = np.vstack([path, *ahead]) if ahead else path
        tree = world.kdtree()
        if tree is None:
            z = np.zeros(len(P))
            return MaskResult(np.zeros(0, dtype=np.int64), P, z + c.r_min, z + np.inf, path, s)
        means, sigma = world.gmap.means, world.max_sigma()
        k = min(c.k_nearest, len(means))
        d, idx = tree.query(P, k=k)
        d, idx = d.reshape(len(P), k), idx.reshape(len(P), k)
        rho = d - self.c_eps * sigma[idx] - c.r_rob
        min_rho = rho.min(axis=1)
        radii = c.r_min + c.beta1 * np.exp(-c.beta2 * np.maximum(min_rho, 0.0))
        band = c.mask_band
        # each ball's members in any order: the mask is the sorted union (and each
        # Gaussian's weight a max over its balls), so the k-d tree need not sort them
        hits = tree.query_ball_point(P, radii + band, return_sorted=False)
        lens = np.fromiter((len(h) for h in hits), dtype=np.int64, count=len(hits))
        flat = (
            np.fromiter(chain.from_iterable(hits), dtype=np.int64, count=int(lens.sum()))
            if lens.sum()
            else np.zeros(0, dtype=np.int64)
        )
        weight = None
        if band == 0 or len(flat) == 0:
            index = np.unique(flat)
        else:
            # the smoothstep weight of each (Gaussian, path point) pair within reach: a
            # pair out of the ball has t = 0 and adds nothing to the max, so only the
            # ball's pairs are evaluated (not the [M, B] matrix of every pair)
            index, weight = _ball_weights(flat, lens, means, P, radii, band, len(means))
        if len(index) > c.max_masked:  # keep those nearest to the path
            dist = np.min(np.linalg.norm(means[index, None] - P[None], axis=2), axis=1)
            keep = np.sort(np.argsort(dist)[: c.max_masked])
            index = index[keep]
            weight = None if weight is None else weight[keep]
        if weight is None or len(index) == 0:  # the binary mask: weight 1 each
            return MaskResult(index, P, radii, min_rho, path, s)
        return MaskResult(index, P, radii, min_rho, path, s, weight)


@dataclass
class ViewSupport:
    """What one EIG evaluation renders: a sub-map in a cropped camera window."""

    gmap: GaussianMap  # the Gaussians of the map inside the window's frustum
    w_color: np.ndarray  # [n] EIG weights (zero outside the masked set)
    w_opacity: np.ndarray  # [n]
    K: np.ndarray  # [3, 3] intrinsics of the cropped window
    width: int
    height: int
    n_masked_in_view: int
    ids: np.ndarray  # [n] map indices of the sub-map's Gaussians
    masked_rows: np.ndarray  # rows of the sub-map in the masked set ("full" EIG only)


def _project(means, sigma, R, t, K, guard):
    """Pixel (u, v) of the means, in front of the near plane (ok), guard radii (ru, rv)."""
    pc = (means - t) @ R
    z = pc[:, 2]
    ok = z > NEAR
    zs = np.where(ok, z, 1.0)
    u = K[0, 0] * pc[:, 0] / zs + K[0, 2]
    v = K[1, 1] * pc[:, 1] / zs + K[1, 2]
    r = guard * sigma / zs
    return ok, u, v, K[0, 0] * r + 2.0, K[1, 1] * r + 2.0


@njit(cache=True)
def _cull_window(means, sigma, R, t, K, guard, window):  # pragma: no cover - numba
    """Bool [N]: the guard-σ footprint of Gaussian i may touch the pixel window
    ``[u0, u1) × [v0, v1)`` (same test as :func:`_project`, one pass, no temporaries)."""
    n = means.shape[0]
    out = np.zeros(n, dtype=np.bool_)
    fx, fy, cx, cy = K[0, 0], K[1, 1], K[0, 2], K[1, 2]
    u0, u1, v0, v1 = window[0], window[1], window[2], window[3]
    for i in range(n):
        dx, dy, dz = means[i, 0] - t[0], means[i, 1] - t[1], means[i, 2] - t[2]
        z = dx * R[0, 2] + dy * R[1, 2] + dz * R[2, 2]
        if z <= NEAR:
            continue
        x = dx * R[0, 0] + dy * R[1, 0] + dz * R[2, 0]
        y = dx * R[0, 1] + dy * R[1, 1] + dz * R[2, 1]
        r = guard * sigma[i] / z
        ru, rv = fx * r + 2.0, fy * r + 2.0
        u = fx * x / z + cx
        v = fy * y / z + cy
        out[i] = (u > u0 - ru) and (u < u1 + ru) and (v > v0 - rv) and (v < v1 + rv)
    return out


@njit(cache=True)
def _ball_weights(flat, lens, means, P, radii, band, n_map):  # pragma: no cover - numba
    """The sorted union ``index`` [M] of the balls' members ``flat`` (ball b holds the next
    ``lens[b]`` entries) and each member's weight [M], the largest smoothstep
    ``t²(3 − 2t)``, ``t = clip((radii[b] + band − ‖μ − P[b]‖) / band, 0, 1)``, over its
    balls (one pass over the pairs, a dense [n_map] scratch instead of a sort)."""
    best = np.full(n_map, -1.0)
    k = 0
    for b in range(lens.shape[0]):
        reach = radii[b] + band
        for _ in range(lens[b]):
            i = flat[k]
            k += 1
            dx, dy, dz = means[i, 0] - P[b, 0], means[i, 1] - P[b, 1], means[i, 2] - P[b, 2]
            t = (reach - np.sqrt(dx * dx + dy * dy + dz * dz)) / band
            t = min(max(t, 0.0), 1.0)
            w = t * t * (3.0 - 2.0 * t)
            if w > best[i]:
                best[i] = w
    m = 0
    for i in range(n_map):
        if best[i] >= 0.0:
            m += 1
    index = np.empty(m, dtype=np.int64)
    weight = np.empty(m)
    m = 0
    for i in range(n_map):
        if best[i] >= 0.0:
            index[m] = i
            weight[m] = best[i]
            m += 1
    return index, weight


@contextmanager
def _numba_threads(n: int | None):
    """Run numba's parallel kernels on ``n`` threads inside the block (None: unchanged)."""
    if n is None:
        yield
        return
    import numba

    old = numba.get_num_threads()
    n_max = numba.config.NUMBA_NUM_THREADS
    numba.set_num_threads(max(1, min(int(n), n_max)))
    try:
        yield
    finally:
        numba.set_num_threads(old)


@dataclass(frozen=True)
class PerceptionInfo(Diagnostics):
    """Diagnostics of one :meth:`PerceptionBarrier.compute`."""

    h: float  # h_p
    eig: float  # EIG of the current view over the masked set
    eig_ref: float  # I_ref (relative mode; NaN before it is set)
    masked: int  # Gaussians in the trajectory mask
    in_view: int  # Gaussians rendered in the support window
    masked_in_view: int
    grad_norm: float
    frontier_distance: float  # d_k: predicted camera path to the map frontier [m] (inf: none)
    compute_ms: float
    mask: MaskResult | None = field(default=None, repr=False)
    occ_info: float = 0.0  # I_occ of the current view [nats]
    occ_ref: float = 0.0  # its reference: the best of the reachable views [nats]
    h_occ: float = float("nan")  # the occupancy part of h_p (NaN: the term is off)
    occ_voxels: int = 0  # voxels of the swept volume
    occ_visible: int = 0  # of them seen (visibility > 0.5, not occluded)
    occ_ms: float = 0.0  # time of the occupancy term

    def log(self) -> dict[str, float]:
        return {
            "masked": self.masked,
            "h_p": self.h,
            "eig": self.eig,
            "eig_ref": self.eig_ref,
            "in_view": self.in_view,
            "perception_ms": self.compute_ms,
            "occ_info": self.occ_info,
            "occ_ref": self.occ_ref,
            "h_occ": self.h_occ,
            "occ_voxels": self.occ_voxels,
            "occ_visible": self.occ_visible,
            "occ_ms": self.occ_ms,
        }


@register_barrier("perception")
class PerceptionBarrier(Barrier):
    """Soft barrier ``h_p`` of the camera view over the trajectory mask (module docstring).

    Everything comes from the step context: the map and the mapper's Fisher prior
    (``ctx.world``; the prior's appearance columns are re-read when the map view's version
    changes), the nominal command (the trajectory mask) and the motion counter (in the
    ``"motion"`` threshold mode ``I_ref`` is reset on a new map and a new motion; in the
    default ``"goal"`` mode it is the goal view's EIG, every step; in ``"run"`` it is set
    once).  The frontier distance ``d_k`` of the adaptive
    slack weight (:meth:`frontier_distance`, from ``ctx.world.occupancy``) is returned in
    :class:`PerceptionInfo`.  The ``"fd"`` gradient
    needs a robot whose ``camera_pose(q)`` takes a configuration and whose state is the
    input's integral, ``q̇ = u`` (an arm; :class:`ConfigError` otherwise).  A robot with
    ``camera_drift`` (the bicycle) gets the row's drift ``L_f h_p`` in the value.

    Parameters: the fields of :class:`PerceptionConfig` (as keyword arguments or ``config``).
    """

    spec_params = tuple(PerceptionConfig.__dataclass_fields__) + ("alpha", "label")

    def __init__(
        self,
        robot,
        config: PerceptionConfig | None = None,
        alpha: ClassK | dict | None = None,
        label: str | None = None,
        **fields,
    ):
        alpha = make_class_k(alpha)
        super().__init__(alpha if alpha is not None else TanhClassK(10.0, 1.0), True, 0.0, label)
        if fields:
            bad = sorted(set(fields) - set(PerceptionConfig.__dataclass_fields__))
            if bad:
                raise ConfigError(
                    f"perception: unknown parameter(s) {bad}; "
                    f"valid: {sorted(PerceptionConfig.__dataclass_fields__)}"
                )
            config = replace(config or PerceptionConfig(), **_tuples(fields))
        self.config = config or PerceptionConfig()
        c = self.config
        if c.gradient not in ("analytic", "fd"):
            raise UnknownNameError(f"unknown gradient mode {c.gradient!r}; use 'analytic' or 'fd'")
        if c.info_threshold_mode not in THRESHOLD_MODES:
            raise UnknownNameError(
                f"unknown info_threshold_mode {c.info_threshold_mode!r}; "
                f"use one of {list(THRESHOLD_MODES)}"
            )
        if c.geometry_eig not in ("range", "none", "full"):
            raise UnknownNameError(
                f"unknown geometry_eig {c.geometry_eig!r}; use 'range', 'none' or 'full'"
            )
        if c.geometry_eig == "range" and not c.weight_rgb > 0:
            raise ConfigError("perception: geometry_eig='range' needs weight_rgb > 0")
        if c.h_scale not in H_SCALES:
            raise UnknownNameError(f"unknown h_scale {c.h_scale!r}; use one of {list(H_SCALES)}")
        if not c.ref_floor > 0:
            raise ConfigError(f"perception: ref_floor must be > 0 (got {c.ref_floor})")
        if c.frontier_mode not in ("ahead", "path"):
            raise UnknownNameError(
                f"unknown frontier_mode {c.frontier_mode!r}; use 'ahead' or 'path'"
            )
        if not (np.isfinite(c.occupancy_weight) and c.occupancy_weight >= 0):
            raise ConfigError(
                f"perception: occupancy_weight must be in [0, 1] (got {c.occupancy_weight})"
            )
        if c.occupancy_weight > 1:
            raise ConfigError(
                f"perception: occupancy_weight is a share of h_p, in [0, 1] (got "
                f"{c.occupancy_weight})"
            )
        if c.occupancy_weight > 0 and c.info_threshold_mode == "absolute":
            raise ConfigError(
                "perception: the occupancy term needs a relative threshold mode (goal, run, "
                "motion), not 'absolute'"
            )
        if c.occupancy_margin < 0:
            raise ConfigError(
                f"perception: occupancy_margin must be >= 0 (got {c.occupancy_margin})"
            )
        if not (0 < c.occupancy_speed <= 1 and c.occupancy_floor > 0):
            raise ConfigError(
                "perception: occupancy_speed must be in (0, 1] and occupancy_floor > 0 (got "
                f"{c.occupancy_speed}, {c.occupancy_floor})"
            )
        if not c.mask_band >= 0:
            raise ConfigError(f"perception: mask_band must be >= 0 (got {c.mask_band})")
        if c.gradient == "fd":
            _check_fd_robot(robot)
        self._occ_mask = None  # VoxelMask of this step's swept volume (occupancy_weight > 0)
        self._occ_vis: tuple | None = None
        self._occ_edge = 0.1  # [rad] this step's soft walls (turn_angles)
        # "relative" is the former name of "motion"; "goal_held" holds the goal view's
        # I_ref from a map update or a motion's start to the next
        self._per_motion = c.info_threshold_mode in ("motion", "relative", "goal_held")
        self.mask = TrajectoryMask(self.config)
        self.gmap = GaussianMap.empty()
        self.prior_color = np.zeros((0, 3))
        self.prior_opacity = np.zeros(0)
        self.prior_means = np.zeros((0, 3))
        self.prior_full = np.zeros((0, 0))  # geometry_eig="full": every prior column
        self.lam_full = np.zeros(0)  # its per-column λ
        self.full_params: tuple[str, ...] = ()
        self.K: np.ndarray | None = None
        self.lam_color = self.lam_opacity = self.lam_means = c.damping
        self.reference: float | None = None  # I_ref of the relative mode
        self._version: tuple[int, int] | None = None
        self._motion: int | None = None
        self._index = np.zeros(0, dtype=np.int64)
        self._w_color = np.zeros(0)  # [M] weights of the masked set
        self._w_mask = np.zeros(0)  # [M] their membership (the soft mask)
        self._w_opacity = np.zeros(0)
        self._sigma = np.zeros(0)

    # ------------------------------------------------------------------ inputs
    def _refresh(self, ctx: StepContext) -> None:
        """Re-read the map and the prior after a map update; in the ``"motion"`` mode reset
        ``I_ref`` on a new map or a new motion."""
        world = ctx.world
        key = (world.token, world.version)
        if key != self._version:
            self._set_map(world)
            self._version = key
            if self._per_motion:
                self.reference = None
        if ctx.motion != self._motion:
            self._motion = ctx.motion
            if self._per_motion:
                self.reference = None

    def _set_map(self, world: MapView) -> None:
        from kinova_splat.splat.info.fisher import param_columns

        c = self.config
        gmap, prior = world.gmap, world.fisher_prior
        if prior is None:
            if len(gmap):
                raise KinovaSplatError("the perception barrier needs the map's Fisher prior")
            color, opacity, means = np.zeros((0, 3)), np.zeros(0), np.zeros((0, 3))
        else:
            cols = param_columns(prior.params)
            scale = prior.scale_for(int(np.prod(c.resolution)))
            # the barrier divides H_obs (at its resolution) by the prior; fold the pixel
            # rescaling of the prior (reference image -> barrier image) into the prior
            color = prior.H[:, cols["colors"]] / scale
            opacity = prior.H[:, cols["opacity_logits"]][:, 0] / scale
            if c.geometry_eig == "range" and "means" not in cols:
                raise KinovaSplatError(
                    "perception: geometry_eig='range' needs the prior's 'means' columns"
                )
            means = prior.H[:, cols["means"]] / scale if "means" in cols else color * 0.0
        if color.shape != (len(gmap), 3) or opacity.shape != (len(gmap),):
            raise KinovaSplatError("perception: the Fisher prior does not match the map's size")
        self.gmap = gmap
        self.prior_color, self.prior_opacity, self.prior_means = color, opacity, means
        self._sigma = world.max_sigma()
        self.lam_color = relative_damping(color, c.damping_rel, c.damping)
        self.lam_opacity = relative_damping(opacity, c.damping_rel, c.damping)
        self.lam_means = relative_damping(means, c.damping_rel, c.damping)
        if c.geometry_eig == "full" and prior is not None:
            full = prior.H / prior.scale_for(int(np.prod(c.resolution)))
            lam = np.full(full.shape[1], c.damping)
            for sl in param_columns(prior.params).values():  # per parameter group
                lam[sl] = relative_damping(full[:, sl], c.damping_rel, c.damping)
            self.prior_full, self.lam_full, self.full_params = full, lam, tuple(prior.params)
        if world.K is not None:
            self.K = world.K

    def select(self, ctx: StepContext) -> MaskResult:
        """The trajectory mask of this step and the EIG weights of the masked set
        (:meth:`compute` calls it; public for inspection: :meth:`support` and :meth:`eig`
        then use this selection)."""
        self._refresh(ctx)
        m = self.mask.compute(ctx.robot, ctx.u_ref, ctx.world)
        self._occ_mask = self.swept_mask(ctx, m)
        idx = m.index
        self._index = idx
        w = self._w_mask = m.weight
        if len(idx):
            self._w_color = w * np.sum(1.0 / (self.prior_color[idx] + self.lam_color), axis=1)
            self._w_opacity = w / (self.prior_opacity[idx] + self.lam_opacity)
        else:
            self._w_color = self._w_opacity = np.zeros(0)
        return m

    # ------------------------------------------------------------------ occupancy term
    def swept_mask(self, ctx: StepContext, m: MaskResult):
        """The voxels of ``ctx.world.occupancy`` the next motion needs: within
        ``occupancy_margin`` of the robot's moving spheres along the mask's rollout
        (``robot.sphere_path``; a robot without it sweeps a ball of ``r_rob`` along the
        camera path).  None when the term is off or there is no grid."""
        from kinova_splat.splat.info.occupancy_gain import swept_voxels

        c, grid, robot = self.config, ctx.world.occupancy, ctx.robot
        if c.occupancy_weight <= 0 or grid is None:
            return None
        path = getattr(robot, "sphere_path", None)
        if path is not None:
            moving = np.asarray(robot.spheres.moving, bool)
            P = path(m.stretch * np.asarray(ctx.u_ref, float), c.horizon, c.dt)[:, moving]
            r = np.broadcast_to(np.asarray(robot.spheres.radius, float)[moving], P.shape[:2])
            P, r = P.reshape(-1, 3), r.reshape(-1)
        else:
            P = np.asarray(m.path, float)
            r = np.full(len(P), c.r_rob)
        return swept_voxels(grid, P, r, c.occupancy_margin)

    def turn_angles(self, robot) -> np.ndarray:
        """The angles [rad] the camera can turn about its own x and y axes within the row's
        horizon (``horizon · dt``) at ``occupancy_speed`` times the input box: for each axis
        ``e`` the largest ``eᵀ J_ω u`` over the box, ``Σ_i |(J_ωᵀ e)_i| · u_max,i``; capped
        at π/4 (a view turned further is another view, not this one's neighbourhood)."""
        c = self.config
        J = robot.camera_jacobian(reference="local")[3:5]  # ω about the camera's x and y
        lo, hi = robot.control_bounds()
        umax = np.maximum(np.abs(np.asarray(lo, float)), np.asarray(hi, float))
        rate = np.abs(J) @ umax * c.occupancy_speed
        return np.minimum(rate * c.horizon * c.dt, np.pi / 4)

    def visibility(self, edge: float):
        """The occupancy term's camera model (the row's intrinsics; soft walls ``edge``
        [rad], module docstring)."""
        from kinova_splat.splat.info.occupancy_gain import Visibility

        c = self.config
        K = self.base_camera_K()
        W, H = c.resolution
        key = (K.tobytes(), W, H, float(edge))
        if self._occ_vis is None or self._occ_vis[0] != key:
            vis = Visibility(K, W, H, c.occupancy_near, c.occupancy_far, float(edge))
            self._occ_vis = (key, vis)
        return self._occ_vis[1]

    def occupancy_info(self, T_world_cam, grid, with_grad: bool = False, occlusion=None, edge=None):
        """``I_occ`` [nats] of the view over this step's swept volume (module docstring) and
        its twist gradient [6]; ``(0, zeros)`` when the term is off.  ``edge``: the soft
        walls [rad] (default: this step's)."""
        from kinova_splat.splat.info.occupancy_gain import OccupancyGain, occupancy_gain

        mask = self._occ_mask
        if mask is None:
            return OccupancyGain(
                0.0, np.zeros(6) if with_grad else None, np.zeros(0), 0, np.zeros(0, bool)
            )
        vis = self.visibility(self._occ_edge if edge is None else edge)
        return occupancy_gain(mask, T_world_cam, vis, grid, with_grad, occlusion=occlusion)

    def reachable_views(self, T_world_cam, angles) -> list[np.ndarray]:
        """The camera turned by ``±angles[0]`` about its x axis and ``±angles[1]`` about
        its y axis (right perturbations): the views the reference compares with."""
        import pinocchio as pin

        T = np.asarray(T_world_cam, float)
        out = []
        for k, a in enumerate(angles):
            for sgn in (1.0, -1.0):
                xi = np.zeros(6)
                xi[3 + k] = sgn * a
                out.append(T @ pin.exp6(pin.Motion(xi)).homogeneous)
        return out

    def reachable_reference(self, robot, T_world_cam, eig_here: float) -> float:
        """``I_ref`` of the ``"reachable"`` mode: the largest EIG, over this step's mask, of
        the current view (``eig_here``) and the four views turned by :meth:`turn_angles`
        (:meth:`reachable_views`), the views the camera can reach within the horizon."""
        best = float(eig_here)
        for V in self.reachable_views(T_world_cam, self.turn_angles(robot)):
            best = max(best, float(self.eig(V)[0]))
        return best

    def _occupancy_part(self, ctx, T, kappa, dkappa, dkappa_drift, camera_drift):
        """The occupancy share of ``h_p`` (module docstring, "Occupancy information"):
        ``h_occ = (I_occ − κ I_occ,ref) / max(I_occ,ref, I_occ, floor)`` with ``I_occ,ref``
        the best of the current view, the reachable turned views and the goal view, its
        gradient over the inputs and its drift; None when the term is off."""
        from types import SimpleNamespace

        c, robot = self.config, ctx.robot
        if self._occ_mask is None:
            return None
        grid = ctx.world.occupancy
        angles = self.turn_angles(robot)
        self._occ_edge = float(np.clip(angles.mean(), 0.02, np.pi / 4))
        views = self.reachable_views(T, angles)
        if ctx.goal is not None:
            views.append(np.asarray(ctx.goal, float))
        if c.gradient == "analytic":
            occ = self.occupancy_info(T, grid, with_grad=True)
            g = occ.grad @ robot.camera_jacobian(reference="local")
            d = 0.0 if camera_drift is None else float(occ.grad @ camera_drift(reference="local"))
        else:  # central differences over the joints, the occlusion held
            occ = self.occupancy_info(T, grid)
            q0 = robot.q
            g = np.zeros(robot.nu)
            for i in range(robot.nu):
                dq = np.zeros(robot.nu)
                dq[i] = c.fd_eps
                ip = self._occ_held(robot.camera_pose(q0 + dq), occ.occluded)
                im = self._occ_held(robot.camera_pose(q0 - dq), occ.occluded)
                g[i] = (ip - im) / (2 * c.fd_eps)
            robot.update(q0)
            d = 0.0
        ref = max([occ.value] + [self.occupancy_info(V, grid).value for V in views])
        scale = max(ref, occ.value, c.occupancy_floor)
        return SimpleNamespace(
            h=(occ.value - kappa * ref) / scale,
            grad=(g - dkappa * ref) / scale,
            drift=(d - dkappa_drift * ref) / scale,
            value=occ.value,
            reference=ref,
            n_visible=occ.n_visible,
        )

    def _occ_held(self, T_world_cam, occluded: np.ndarray) -> float:
        """``I_occ`` at another pose with this step's occlusion held (the FD gradient)."""
        return self.occupancy_info(T_world_cam, None, occlusion=occluded).value

    # ------------------------------------------------------------------ support and EIG
    def base_camera_K(self) -> np.ndarray:
        from kinova_splat.camera import intrinsics_from_fovy

        w, h = self.config.resolution
        return intrinsics_from_fovy(self.config.fovy, w, h) if self.K is None else self.K

    def support(self, T_world_cam) -> ViewSupport | None:
        """The cropped window and sub-map of the view (None: no masked Gaussian in view)."""
        c = self.config
        idx = self._index
        if len(idx) == 0:
            return None
        K = self.base_camera_K()
        W, H = c.resolution
        R, t = T_world_cam[:3, :3], T_world_cam[:3, 3]
        Rt = np.ascontiguousarray(R)
        ok, u, v, ru, rv = _project(self.gmap.means[idx], self._sigma[idx], Rt, t, K, c.cull_guard)
        ok &= (u > -ru) & (u < W + ru) & (v > -rv) & (v < H + rv)
        if not ok.any():
            return None
        u0 = int(max(0, np.floor(np.min(u[ok] - ru[ok]))))
        u1 = int(min(W, np.ceil(np.max(u[ok] + ru[ok]))))
        v0 = int(max(0, np.floor(np.min(v[ok] - rv[ok]))))
        v1 = int(min(H, np.ceil(np.max(v[ok] + rv[ok]))))
        if u1 <= u0 or v1 <= v0:
            return None
        window = np.array([u0, u1, v0, v1], dtype=np.float64)
        keep = _cull_window(self.gmap.means, self._sigma, Rt, t, K, c.cull_guard, window)
        sub = np.flatnonzero(keep)
        wc = np.zeros(len(self.gmap))
        wo = np.zeros(len(self.gmap))
        wc[idx], wo[idx] = self._w_color + self.range_weights(t), self._w_opacity
        Kc = K.copy()
        Kc[0, 2] -= u0
        Kc[1, 2] -= v0
        return ViewSupport(
            self.gmap.subset(sub),
            wc[sub],
            wo[sub],
            Kc,
            u1 - u0,
            v1 - v0,
            int(ok.sum()),
            sub,
            np.flatnonzero(np.isin(sub, idx)) if c.geometry_eig == "full" else sub[:0],
        )

    def range_weights(self, position) -> np.ndarray:
        """The range term's share of the masked set's colour weights [M] for a camera at
        ``position``: ``(w_depth / w_rgb) / (dᵢᵀ diag(H_prior[μᵢ]) dᵢ + λ_μ)`` with ``dᵢ``
        the unit ray from the camera to ``μᵢ`` (zeros unless ``geometry_eig = "range"``)."""
        c = self.config
        idx = self._index
        if c.geometry_eig != "range" or len(idx) == 0:
            return np.zeros(len(idx))
        prior_range = range_prior(self.gmap.means[idx], self.prior_means[idx], position)
        return self._w_mask * (c.weight_depth / c.weight_rgb) / (prior_range + self.lam_means)

    def _eig_full(self, sup: ViewSupport, T_world_cam) -> float:
        """FisherRF's EIG over every prior column of the masked Gaussians in the support
        (``geometry_eig = "full"``), with the per-group damped λ."""
        from kinova_splat.camera import Camera
        from kinova_splat.splat.info.fisher import observed_fisher

        c = self.config
        with _numba_threads(c.threads):
            H = observed_fisher(
                sup.gmap,
                Camera(sup.K, sup.width, sup.height, np.asarray(T_world_cam, float)),
                weight_rgb=c.weight_rgb,
                weight_depth=c.weight_depth,
                params=self.full_params,
                precision=c.precision,
            )
        rows = sup.masked_rows
        ids = sup.ids[rows]
        w = self._w_mask[np.searchsorted(self._index, ids)]  # the mask is sorted
        return float(np.sum(w[:, None] * H[rows] / (self.prior_full[ids] + self.lam_full)))

    def _eig_on(self, sup: ViewSupport, T_world_cam, with_grad: bool):
        from kinova_splat.camera import Camera
        from kinova_splat.splat.info.eig_grad import appearance_eig

        c = self.config
        if c.geometry_eig == "full":
            e = self._eig_full(sup, T_world_cam)
            if not with_grad:
                return e, None
            # ∂EIG/∂ξ by forward differences over the camera twist (right perturbation,
            # camera frame, linear then angular: the LOCAL Jacobian's convention)
            import pinocchio as pin

            T = np.asarray(T_world_cam, float)
            g = np.zeros(6)
            for k in range(6):
                xi = np.zeros(6)
                xi[k] = c.fd_eps
                Tp = T @ pin.exp6(pin.Motion(xi)).homogeneous
                g[k] = (self._eig_full(sup, Tp) - e) / c.fd_eps
            return e, g
        with _numba_threads(c.threads):
            return appearance_eig(
                sup.gmap,
                Camera(sup.K, sup.width, sup.height, T_world_cam),
                sup.w_color,
                sup.w_opacity,
                weight_rgb=c.weight_rgb,
                weight_depth=c.weight_depth,
                with_grad=with_grad,
                precision=c.precision,
            )

    def eig(self, T_world_cam, with_grad: bool = False):
        """Raw EIG of the view ``T_world_cam`` over the masked set (and ∂/∂ξ [6] if asked)."""
        sup = self.support(np.asarray(T_world_cam, float))
        if sup is None:
            return 0.0, (np.zeros(6) if with_grad else None)
        return self._eig_on(sup, T_world_cam, with_grad)

    # ------------------------------------------------------------------ barrier
    def n_rows(self) -> int:
        return 1

    def threshold(self) -> float:
        """``I_c`` in EIG units (relative mode: κ·I_ref once the reference is set)."""
        c = self.config
        if c.info_threshold_mode == "absolute":
            return c.info_threshold
        return c.info_ratio * self.reference if self.reference is not None else np.nan

    def _goal_fade_position(self, T_world_cam, goal) -> tuple[float, np.ndarray]:
        """``κ·s`` and its gradient [3] over the camera position ``p``,
        ``s = min(1, ‖p − p_goal‖ / r)`` (``r = goal_radius``): the ask fades at the goal."""
        c = self.config
        if c.goal_radius <= 0:
            return c.info_ratio, np.zeros(3)
        e = T_world_cam[:3, 3] - np.asarray(goal)[:3, 3]
        dist = float(np.linalg.norm(e))
        if dist >= c.goal_radius:
            return c.info_ratio, np.zeros(3)
        if dist < 1e-12:
            return 0.0, np.zeros(3)
        return c.info_ratio * (dist / c.goal_radius), c.info_ratio * (e / (dist * c.goal_radius))

    def _goal_fade(self, robot, T_world_cam, goal) -> tuple[float, np.ndarray, float]:
        """``κ·s``, its gradient [nu] over the inputs (:meth:`_goal_fade_position` through
        ``∂p/∂u``, the world Jacobian of the camera position) and its rate along the
        camera's drift velocity (0 for a robot without ``camera_drift``)."""
        kappa, dp = self._goal_fade_position(T_world_cam, goal)
        if not dp.any():
            return kappa, np.zeros(robot.nu), 0.0
        grad = dp @ robot.camera_jacobian(reference="world")[:3]
        drift = getattr(robot, "camera_drift", None)
        return kappa, grad, 0.0 if drift is None else float(dp @ drift(reference="world")[:3])

    def reset(self) -> None:
        """Forget ``I_ref`` (a new run: the next view sets it again)."""
        self.reference = None

    def frontier_distance(self, occ, m: MaskResult, T_world_cam) -> float:
        """``d_k`` of the slack weight (module docstring, "Frontier cue"); inf without a grid
        or with known-free space all along the look-ahead."""
        if occ is None:
            return float("inf")
        path = np.asarray(m.path, float)
        if self.config.frontier_mode == "path":
            return float(np.min(occ.distance_to_frontier(path)))
        rng = self.config.frontier_range
        seg = np.diff(path, axis=0)
        length = np.linalg.norm(seg, axis=1)
        keep = length > 1e-9
        seg, length = seg[keep], length[keep]
        direction = seg[-1] / length[-1] if len(seg) else T_world_cam[:3, 2]
        used = float(length.sum())
        if used < rng:  # continue along the last direction
            seg = np.vstack([seg, direction * (rng - used)])
            length = np.append(length, rng - used)
        start = np.vstack([path[:1], path[:1] + np.cumsum(seg, axis=0)[:-1]])
        arc0 = np.concatenate([[0.0], np.cumsum(length)[:-1]])
        step = 0.5 * occ.voxel
        s_all = np.arange(0.0, min(rng, float(length.sum())) + 1e-12, step)
        k = np.clip(np.searchsorted(arc0, s_all, side="right") - 1, 0, len(seg) - 1)
        pts = start[k] + seg[k] * ((s_all - arc0[k]) / length[k])[:, None]
        bad = np.flatnonzero(~occ.free_at(pts))
        return float(s_all[bad[0]]) if len(bad) else float("inf")

    def compute(self, ctx: StepContext) -> BarrierValue:
        t0 = time.perf_counter()
        c = self.config
        robot = ctx.robot
        m = self.select(ctx)
        T = robot.camera_pose()
        d_k = self.frontier_distance(ctx.world.occupancy, m, T)
        sup = self.support(T)
        # ξ = ξ₀ + J u on a robot whose camera moves at u = 0 (module docstring)
        camera_drift = getattr(robot, "camera_drift", None)
        drift: float | None = None if camera_drift is None else 0.0
        if sup is None:
            eig, grad = 0.0, np.zeros(robot.nu)
        elif c.gradient == "analytic":
            eig, g_xi = self._eig_on(sup, T, with_grad=True)
            grad = g_xi @ robot.camera_jacobian(reference="local")
            if camera_drift is not None:
                drift = float(g_xi @ camera_drift(reference="local"))
        else:
            _check_fd_robot(robot)
            eig, _ = self._eig_on(sup, T, with_grad=False)
            q0 = robot.q
            grad = np.zeros(robot.nu)
            for i in range(robot.nu):
                dq = np.zeros(robot.nu)
                dq[i] = c.fd_eps
                ep, _ = self._eig_on(sup, robot.camera_pose(q0 + dq), False)
                em, _ = self._eig_on(sup, robot.camera_pose(q0 - dq), False)
                grad[i] = (ep - em) / (2 * c.fd_eps)
            robot.update(q0)
        kappa, dkappa, dkappa_drift = c.info_ratio, np.zeros(robot.nu), 0.0  # no fade
        if c.info_threshold_mode == "absolute":
            h = eig - c.info_threshold
        else:
            goal_mode = c.info_threshold_mode in ("goal", "goal_held")
            if c.info_threshold_mode == "reachable":
                # the best view within reach over this step's mask (held fixed during the
                # step): attainable by construction, κ fades at the goal as in "goal"
                self.reference = self.reachable_reference(robot, T, float(eig))
                if ctx.goal is not None:
                    kappa, dkappa, dkappa_drift = self._goal_fade(robot, T, ctx.goal)
            elif goal_mode and ctx.goal is not None:
                # the goal view's EIG over this step's mask (held fixed during the step;
                # "goal_held": over the mask of the first step after a map update or a
                # motion's start, held until the next); the bounded scale floors only the
                # divisor, so the goal view always satisfies the row (EIG ≥ κ EIG); the
                # reference scale floors I_ref (its threshold κ·ref_floor may put the goal
                # outside the row's safe set)
                if c.info_threshold_mode == "goal" or self.reference is None:
                    goal_eig, _ = self.eig(ctx.goal)
                    floor = 0.0 if c.h_scale == "bounded" else c.ref_floor
                    self.reference = max(float(goal_eig), floor)
                kappa, dkappa, dkappa_drift = self._goal_fade(robot, T, ctx.goal)
            elif self.reference is None:  # a first view that sees nothing still asks
                self.reference = max(float(eig), c.ref_floor)
            ref = self.reference
            if c.h_scale == "bounded":
                scale = max(ref, float(eig), c.ref_floor)
            else:
                scale = ref
            h = (eig - kappa * ref) / scale
            grad = (grad - dkappa * ref) / scale
            if drift is not None:
                drift = (drift - dkappa_drift * ref) / scale
        t_occ = time.perf_counter()
        occ = self._occupancy_part(ctx, T, kappa, dkappa, dkappa_drift, camera_drift)
        if occ is not None:
            w = c.occupancy_weight
            h = (1.0 - w) * h + w * occ.h
            grad = (1.0 - w) * grad + w * occ.grad
            if drift is not None:
                drift = (1.0 - w) * drift + w * occ.drift
        t_occ = time.perf_counter() - t_occ
        info = PerceptionInfo(
            h=float(h),
            eig=float(eig),
            eig_ref=float(self.reference) if self.reference is not None else np.nan,
            masked=int(len(m.index)),
            in_view=0 if sup is None else len(sup.gmap),
            masked_in_view=0 if sup is None else sup.n_masked_in_view,
            grad_norm=float(np.linalg.norm(grad)),
            frontier_distance=d_k,
            compute_ms=(time.perf_counter() - t0) * 1e3,
            mask=m,
            occ_info=0.0 if occ is None else occ.value,
            occ_ref=0.0 if occ is None else occ.reference,
            h_occ=np.nan if occ is None else occ.h,
            occ_voxels=0 if self._occ_mask is None else len(self._occ_mask),
            occ_visible=0 if occ is None else occ.n_visible,
            occ_ms=t_occ * 1e3,
        )
        return BarrierValue(
            np.array([h]),
            grad[None, :],
            drift=None if drift is None else np.array([drift]),
            info=info,
        )


def _check_fd_robot(robot) -> None:
    """``gradient="fd"`` differentiates over ``q ± ε eᵢ`` (i < nu): only meaningful when the
    state is the input's integral (``q̇ = u``); :class:`ConfigError` otherwise."""
    name = type(robot).__name__
    if getattr(robot, "camera_drift", None) is not None:
        raise ConfigError(
            f"perception: gradient='fd' needs q̇ = u, but {name}'s camera moves at zero input "
            "(it has camera_drift); use gradient='analytic'"
        )
    n = getattr(robot, "nq", None)
    if n is None:
        try:
            n = np.asarray(robot.q).size
        except KinovaSplatError:  # no state yet: checked again in compute
            return
    if int(n) != robot.nu:
        raise ConfigError(
            f"perception: gradient='fd' differentiates over the state as the input's integral "
            f"(q̇ = u), but {name} has {int(n)} state entries and {robot.nu} inputs; "
            "use gradient='analytic'"
        )


def _tuples(fields: dict) -> dict:
    """JSON lists -> tuples for the tuple-typed fields of :class:`PerceptionConfig`."""
    return {k: tuple(v) if isinstance(v, list) else v for k, v in fields.items()}
