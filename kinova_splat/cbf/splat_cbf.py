"""The Splat-CBF controller: the barriers of its configuration, one QP per step.

:class:`SplatCBFController` wires the pieces of :mod:`kinova_splat.cbf` together: the
barriers listed in :attr:`ControllerConfig.barriers` (names with parameters, built by the
:mod:`~kinova_splat.cbf.registry`; the defaults of the two controllers of the comparison
are :data:`~kinova_splat.cbf.registry.DEFAULT_BARRIERS`), a
:class:`~kinova_splat.cbf.slack.SlackWeight` (``adaptive`` as in §III-C, ``fixed`` or
``hard`` for the ablations) and one :class:`~kinova_splat.cbf.filter.SafetyFilter` over a
shared :class:`~kinova_splat.cbf.interface.MapView`.

* ``safety_only`` = every hard row: joint limits, self-collision, singularity, the AV@R
  soft-min environment barrier over the current Gaussian map, a half-space barrier per
  known plane of the scene and the unknown-space row over the map view's occupancy grid;
* ``splat_cbf`` = the same plus the soft perception row
  (:class:`~kinova_splat.cbf.barriers.perception.PerceptionBarrier`), whose frontier cue
  ``d_k`` sets the adaptive slack weight: by default (``frontier_mode = "ahead"``) the
  free run ahead of the motion, the arc length along the predicted camera path (continued
  beyond its end) to the first voxel of the occupancy grid that is not known free, up to
  ``frontier_range``; with ``"path"`` the paper's distance from the predicted path to the
  grid's frontier (free voxels with an unknown face neighbour); inf without a grid.

:meth:`step` returns the filter result and a flat per-step log: ``h_<label>`` (the minimum
live ``h``) of every hard barrier and ``h_min`` over them, with ``log_rows`` every hard row
by name (``h[<row name>]``), the scalar diagnostics of every soft barrier (perception:
``masked``, ``h_p``, ``eig``, ``eig_ref``, ``in_view``, ``perception_ms``), ``λ`` of the first
soft row (``lambda_p``), ``δ_p``, ``ξ``, the frontier distance, the solve/step times, the
speed scale of the input box (and the barrier that set it), and ``blocked``: 1 when an
active hard row holds the camera below 10 % of the speed the nominal asks for
(:meth:`SplatCBFController._held`; ``blocked_by``: the labels of the barriers whose rows
are active, ``;``-separated).

Ablations: ``slack_mode="fixed"`` (ξ = ``xi_fixed``) and ``slack_mode="hard"`` (soft rows are
hard; a conflict with the safety rows makes the QP infeasible and the filter brakes,
``u = 0``, flagged ``fallback`` — see :mod:`kinova_splat.cbf.filter`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from kinova_splat.cbf.filter import FilterConfig, FilterResult, SafetyFilter
from kinova_splat.cbf.interface import MapView
from kinova_splat.cbf.registry import BarrierSpec, SceneInfo, build_barriers, default_specs
from kinova_splat.cbf.slack import SlackWeight
from kinova_splat.splat.gaussian_map import GaussianMap

# the perception log fields of a step without the perception row (perceive=False)
_NAN_PERCEPTION = dict.fromkeys(
    (
        "masked",
        "h_p",
        "eig",
        "eig_ref",
        "in_view",
        "perception_ms",
        "occ_info",
        "occ_voxels",
        "occ_visible",
        "occ_ms",
    ),
    np.nan,
)


@dataclass
class ControllerConfig:
    barriers: list[BarrierSpec] = field(default_factory=lambda: default_specs("splat_cbf"))
    slack_mode: str = "adaptive"  # "adaptive" | "fixed" | "hard"
    xi_fixed: float = 10.0  # weight of the "fixed" mode
    filter_config: FilterConfig = field(default_factory=FilterConfig)
    log_rows: bool = False  # also log h of every hard row as "h[<row name>]"


class SplatCBFController:
    """Safety filter (+ soft rows) over an online map; see the module docstring.

    ``scene``: what the scene declares as known (its planes), for barriers built from it;
    ``occupancy``: the occupancy grid of the map view (the perception row's frontier).
    """

    def __init__(
        self,
        robot,
        config: ControllerConfig | None = None,
        occupancy=None,
        scene: SceneInfo | None = None,
    ):
        self.robot = robot
        self.config = config or ControllerConfig()
        c = self.config
        self.world = MapView(occupancy=occupancy)
        barriers = build_barriers(c.barriers, robot, scene)
        self.slack = SlackWeight(mode=c.slack_mode, xi_fixed=c.xi_fixed)
        self.filter = SafetyFilter(robot, barriers, self.slack, c.filter_config, self.world)
        self.hard = [b for b in barriers if not b.soft]
        self.soft = [b for b in barriers if b.soft]
        self.motion = 0
        self.goal: np.ndarray | None = None

    def _held(self, u_ref, u) -> bool:
        """The command moves the camera at less than 10 % of the nominal's camera speed
        (linear, world frame; the joint-space norms when the nominal barely translates the
        camera).  Measured on the camera, not on ‖u‖: with the operational-space cost the
        filter can keep the arm moving in the null space while the camera stands still."""
        J = self.robot.camera_jacobian(reference="world")[:3]
        v_ref = float(np.linalg.norm(J @ u_ref))
        if v_ref > 1e-3:  # [m/s]
            return float(np.linalg.norm(J @ u)) < 0.1 * v_ref
        n_ref = float(np.linalg.norm(u_ref))
        return n_ref > 1e-3 and float(np.linalg.norm(u)) < 0.1 * n_ref

    @property
    def barriers(self):
        return self.filter.barriers

    def barrier(self, label: str):
        """The barrier with this label (None if the controller has none)."""
        return next((b for b in self.filter.barriers if b.label == label), None)

    def update_map(self, gmap: GaussianMap, fisher_prior=None, K=None) -> None:
        """The current map and its Fisher prior (call after every integrated frame)."""
        self.world.update(gmap, fisher_prior, K)

    def start_motion(self, goal=None) -> None:
        """A new motion begins, toward the camera pose ``goal`` [4, 4] if it has one
        (per-motion barrier state is keyed on the motion counter)."""
        self.motion += 1
        self.goal = None if goal is None else np.asarray(goal, float)

    def _owners(self, rows) -> list[str]:
        """Sorted labels of the hard barriers that own the QP rows named ``rows`` (a
        barrier's row names need not start with its label: the joint-limit rows are
        ``joint_upper[i]`` / ``joint_lower[i]``)."""
        rows = set(rows)
        return sorted({b.label for b in self.hard if rows.intersection(b.row_names())})

    def step(self, q, u_ref, perceive: bool = True) -> tuple[FilterResult, dict]:
        """One filtered step; ``perceive=False`` (no frame of this motion will be integrated)
        leaves the soft rows out (their log fields are then NaN, ``perceive`` = 0)."""
        t0 = time.perf_counter()
        res = self.filter.solve(q, u_ref, motion=self.motion, perceive=perceive, goal=self.goal)
        log: dict = {}
        for b in self.hard:
            h = res.values[b.label].live_h()
            h = h[np.isfinite(h)]
            log[f"h_{b.label}"] = float(h.min()) if h.size else float("nan")
        if self.config.log_rows:
            n_hard = len(res.names) - res.slack.size
            for n, h in zip(res.names[:n_hard], res.h[:n_hard]):
                log[f"h[{n}]"] = float(h)
        for b in self.soft:
            value = res.values.get(b.label)
            if value is not None and value.info is not None:
                log.update(value.info.log())
            elif value is None:
                log.update(_NAN_PERCEPTION)
        if self.soft:
            name = self.soft[0].row_names()[0]
            i_p = res.names.index(name) if name in res.names else None
            log["lambda_p"] = float(res.multipliers[i_p]) if i_p is not None else np.nan
        hs = [log[f"h_{b.label}"] for b in self.hard]
        n_hard = len(res.names) - res.slack.size
        hard_active = [n for n in res.active if n in res.names[:n_hard]]
        blocked = bool(hard_active) and self._held(u_ref, res.u)
        log.update(
            blocked=int(blocked),
            blocked_by=";".join(self._owners(hard_active)) if blocked else "",
            speed_scale=res.speed_scale,
            speed_limiter=res.speed_limiter,
            delta_p=float(res.slack.sum()) if res.slack.size else 0.0,
            xi=res.xi,
            frontier_distance=res.frontier_distance,
            solve_ms=res.solve_ms,
            step_ms=(time.perf_counter() - t0) * 1e3,
            fallback=int(res.fallback),
            # why, when it fell back: the solver's status and the action taken
            fallback_reason=self.filter.events[-1].message
            if res.fallback and self.filter.events
            else "",
            next_state_resolves=int(res.next_state_resolves),
            active_hard=";".join(self._owners(hard_active)),
            perceive=int(perceive),
            h_min=float(np.nanmin(hs)) if np.isfinite(hs).any() else float("nan"),
        )
        return res, log
