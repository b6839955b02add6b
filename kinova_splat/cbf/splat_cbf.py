"""The Splat-CBF controller: every hard safety row, the soft perception row, one QP.

:class:`SplatCBFController` wires the pieces of :mod:`kinova_splat.cbf` together:

* hard rows: joint limits, self-collision, singularity and the AV@R soft-min environment
  barrier over the current Gaussian map (:func:`~kinova_splat.cbf.default_barriers`), plus
  a half-space barrier per known plane (``planes``: the mounting surface, known a priori);
* with ``perception=True`` (Splat-CBF) the soft perception row
  (:class:`~kinova_splat.cbf.perception.PerceptionBarrier`) over the trajectory mask of
  the nominal command, with the slack weight of :class:`~kinova_splat.cbf.slack.SlackWeight`
  (``adaptive`` as in §III-C, ``fixed`` or ``hard`` for the ablations), whose frontier cue
  ``d_k`` is the distance from the predicted camera path to the frontier of an
  :class:`~kinova_splat.splat.mapping.occupancy.OccupancyGrid`;
* with ``perception=False`` the same filter without it (the Safety-Only baseline).

:meth:`step` returns the filter result and a flat per-step log: the minimum ``h`` of every
hard barrier (and with ``log_rows`` every hard row by name), ``h_p``, ``δ_p``, ``λ_p``,
``ξ``, EIG and its reference, the masked-set size, the frontier distance and the
solve/perception/step times.

The map frontier
----------------
``d_k`` (the frontier cue of the adaptive slack weight) is
``min_τ dist(p̄_τ, frontier)`` over the predicted camera path ``p̄_0..p̄_H`` of the
trajectory mask, where the frontier is that of the
:class:`~kinova_splat.splat.mapping.occupancy.OccupancyGrid` built from the same depth frames as
the map: free voxels (observed free by ray casting) with an unknown face neighbour.
Without a grid (or with no frontier yet) ``d_k = inf``.

Ablations: ``slack_mode="fixed"`` (ξ = ``xi_fixed``) and ``slack_mode="hard"`` (the
perception row is hard; a conflict with the safety rows makes the QP infeasible and the
filter brakes, ``u = 0``, flagged ``fallback`` — see :mod:`kinova_splat.cbf.filter`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from kinova_splat.cbf import default_barriers
from kinova_splat.cbf.filter import FilterConfig, FilterResult, SafetyFilter
from kinova_splat.cbf.halfspace import HalfSpaceBarrier
from kinova_splat.cbf.perception import PerceptionBarrier, PerceptionConfig
from kinova_splat.cbf.slack import SlackWeight
from kinova_splat.splat.gaussian_map import GaussianMap

# log column -> prefixes of the filter's row names
HARD_BARRIERS = {
    "joint_limits": ("joint_upper", "joint_lower"),
    "self_collision": ("self[",),
    "singularity": ("singularity",),
    "environment": ("environment",),
    "halfspace": ("halfspace",),
}


def _nanmin(values) -> float:
    v = [x for x in values if np.isfinite(x)]
    return float(min(v)) if v else float("nan")


@dataclass
class ControllerConfig:
    perception: bool = True  # False: Safety-Only
    slack_mode: str = "adaptive"  # "adaptive" | "fixed" | "hard"
    xi_fixed: float = 10.0  # weight of the "fixed" mode
    perception_config: PerceptionConfig = field(default_factory=PerceptionConfig)
    filter_config: FilterConfig = field(default_factory=FilterConfig)
    env_kwargs: dict = field(default_factory=dict)  # EnvironmentBarrier options
    planes: list = field(default_factory=list)  # known planes [(normal [3], offset)]: the floor
    log_rows: bool = False  # also log h of every hard row as "h[<row name>]"


class SplatCBFController:
    """Safety filter (+ perception row) over an online map; see the module docstring."""

    def __init__(self, robot, config: ControllerConfig | None = None, occupancy=None):
        self.robot = robot
        self.config = config or ControllerConfig()
        c = self.config
        barriers = default_barriers(robot, GaussianMap.empty(), **c.env_kwargs)
        self.env_barrier = barriers[-1]
        for k, (normal, offset) in enumerate(c.planes):
            barriers.append(HalfSpaceBarrier(robot, normal, offset, label=f"plane{k}"))
        self.perception = None
        if c.perception:
            self.perception = PerceptionBarrier(robot, c.perception_config)
            barriers.append(self.perception)
        self.slack = SlackWeight(mode=c.slack_mode, xi_fixed=c.xi_fixed)
        self.filter = SafetyFilter(robot, barriers, self.slack, c.filter_config)
        self.occupancy = occupancy

    def update_map(self, gmap: GaussianMap, fisher_prior=None, K=None) -> None:
        """Point the barriers at the current map (call after every integrated frame)."""
        self.env_barrier.set_map(gmap)
        if self.perception is not None:
            if fisher_prior is None:
                raise ValueError("Splat-CBF needs the mapper's Fisher prior")
            from kinova_splat.splat.info.fisher import param_columns

            cols = param_columns(fisher_prior.params)
            scale = fisher_prior.scale_for(int(np.prod(self.config.perception_config.resolution)))
            # the barrier divides H_obs (at its resolution) by the prior; fold the pixel
            # rescaling of the prior (reference image -> barrier image) into the prior
            self.perception.set_map(
                gmap,
                fisher_prior.H[:, cols["colors"]] / scale,
                fisher_prior.H[:, cols["opacity_logits"]][:, 0] / scale,
                K,
            )

    def start_motion(self) -> None:
        """A new motion begins: the next step's view sets the perception reference."""
        if self.perception is not None:
            self.perception.start_motion()

    def step(self, q, u_ref) -> tuple[FilterResult, dict]:
        t0 = time.perf_counter()
        d_k = float("inf")
        log: dict = {}
        if self.perception is not None:
            m = self.perception.prepare(q, u_ref)
            if self.occupancy is not None:
                d_k = float(np.min(self.occupancy.distance_to_frontier(m.path)))
            log["masked"] = len(m.index)
        res = self.filter.solve(q, u_ref, frontier_distance=d_k)
        n_hard = len(res.names) - res.slack.size
        for name, prefixes in HARD_BARRIERS.items():
            vals = [
                h
                for n, h in zip(res.names[:n_hard], res.h[:n_hard])
                if n.startswith(prefixes) and np.isfinite(h)
            ]
            log[f"h_{name}"] = float(min(vals)) if vals else float("nan")
        if self.config.log_rows:
            for n, h in zip(res.names[:n_hard], res.h[:n_hard]):
                log[f"h[{n}]"] = float(h)
        if self.perception is not None:
            last = self.perception.last
            i_p = res.names.index("perception[0]") if "perception[0]" in res.names else None
            log.update(
                h_p=last.get("h", np.nan),
                eig=last.get("eig", np.nan),
                eig_ref=last.get("eig_ref", np.nan),
                in_view=last.get("in_view", 0),
                lambda_p=float(res.multipliers[i_p]) if i_p is not None else np.nan,
                perception_ms=last.get("prepare_ms", 0.0) + last.get("compute_ms", 0.0),
            )
        log.update(
            delta_p=float(res.slack.sum()) if res.slack.size else 0.0,
            xi=res.xi,
            frontier_distance=d_k,
            solve_ms=res.solve_ms,
            step_ms=(time.perf_counter() - t0) * 1e3,
            fallback=int(res.fallback),
            h_min=_nanmin([log[f"h_{n}"] for n in HARD_BARRIERS]),
        )
        return res, log
