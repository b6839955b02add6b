"""Control barrier functions and the safety filter (one proxsuite QP per control step).

>>> from kinova_splat.cbf import SafetyFilter, JointLimitBarrier
"""

from kinova_splat.cbf.barrier import (
    Barrier,
    BarrierValue,
    ClassK,
    Constraint,
    LinearClassK,
    PowerClassK,
    TanhClassK,
)
from kinova_splat.cbf.environment import EnvironmentBarrier, avar_factor, prune_bound
from kinova_splat.cbf.filter import FilterConfig, FilterResult, QPProblem, SafetyFilter
from kinova_splat.cbf.joint_limits import JointLimitBarrier
from kinova_splat.cbf.per_gaussian import PerGaussianBarrier
from kinova_splat.cbf.self_collision import SelfCollisionBarrier
from kinova_splat.cbf.singularity import SingularityBarrier
from kinova_splat.cbf.slack import SlackWeight
from kinova_splat.cbf.spatial_index import GaussianGridIndex


def default_barriers(robot, gaussian_map=None, **env_kwargs) -> list[Barrier]:
    """Joint limits, self-collision, singularity and (with a map) the environment barrier."""
    out: list[Barrier] = [
        JointLimitBarrier(robot),
        SelfCollisionBarrier(robot),
        SingularityBarrier(robot),
    ]
    if gaussian_map is not None:
        out.append(EnvironmentBarrier(robot, gaussian_map, **env_kwargs))
    return out


__all__ = [
    "Barrier",
    "BarrierValue",
    "ClassK",
    "Constraint",
    "EnvironmentBarrier",
    "FilterConfig",
    "FilterResult",
    "GaussianGridIndex",
    "JointLimitBarrier",
    "LinearClassK",
    "PerGaussianBarrier",
    "PowerClassK",
    "QPProblem",
    "SafetyFilter",
    "SelfCollisionBarrier",
    "SingularityBarrier",
    "SlackWeight",
    "TanhClassK",
    "avar_factor",
    "default_barriers",
    "prune_bound",
]
