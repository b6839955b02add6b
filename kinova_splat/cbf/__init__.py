"""Control barrier functions and the safety filter (one proxsuite QP per control step).

* :mod:`.interface`: what a barrier sees (the robot protocol, the map view, the step context);
* :mod:`.barrier`: the barrier base class and the QP pieces; :mod:`.barriers`: the built-in
  barriers, one module each; :mod:`.registry`: names, specs and the default lists;
* :mod:`.filter`: the QP; :mod:`.slack`: the adaptive slack weight; :mod:`.splat_cbf`: the
  controller; :mod:`.nominal`: the mink nominal command; :mod:`.spatial_index`: the grid
  index the environment barrier sums over.

>>> from kinova_splat.cbf import SafetyFilter, BarrierSpec, build_barriers
"""

from kinova_splat.cbf.barrier import (
    Barrier,
    BarrierValue,
    ClassK,
    Constraint,
    Diagnostics,
    LinearClassK,
    PowerClassK,
    TanhClassK,
)
from kinova_splat.cbf.barriers.environment import EnvironmentBarrier, avar_factor, prune_bound
from kinova_splat.cbf.barriers.halfspace import HalfSpaceBarrier
from kinova_splat.cbf.barriers.joint_limits import JointLimitBarrier
from kinova_splat.cbf.barriers.per_gaussian import PerGaussianBarrier
from kinova_splat.cbf.barriers.perception import PerceptionBarrier, PerceptionConfig
from kinova_splat.cbf.barriers.self_collision import SelfCollisionBarrier
from kinova_splat.cbf.barriers.singularity import SingularityBarrier
from kinova_splat.cbf.filter import FilterConfig, FilterResult, QPProblem, SafetyFilter
from kinova_splat.cbf.interface import MapView, RobotState, StepContext
from kinova_splat.cbf.registry import (
    DEFAULT_BARRIERS,
    BarrierSpec,
    SceneInfo,
    available_barriers,
    build_barriers,
    default_specs,
    register_barrier,
)
from kinova_splat.cbf.slack import SlackWeight
from kinova_splat.cbf.spatial_index import GaussianGridIndex

__all__ = [
    "DEFAULT_BARRIERS",
    "Barrier",
    "BarrierSpec",
    "BarrierValue",
    "ClassK",
    "Constraint",
    "Diagnostics",
    "EnvironmentBarrier",
    "FilterConfig",
    "FilterResult",
    "GaussianGridIndex",
    "HalfSpaceBarrier",
    "JointLimitBarrier",
    "LinearClassK",
    "MapView",
    "PerGaussianBarrier",
    "PerceptionBarrier",
    "PerceptionConfig",
    "PowerClassK",
    "QPProblem",
    "RobotState",
    "SafetyFilter",
    "SceneInfo",
    "SelfCollisionBarrier",
    "SingularityBarrier",
    "SlackWeight",
    "StepContext",
    "TanhClassK",
    "available_barriers",
    "avar_factor",
    "build_barriers",
    "default_specs",
    "prune_bound",
    "register_barrier",
]
