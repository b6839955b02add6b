"""What a barrier sees at one control step: the robot protocol, the map view, the step context.

Barriers never import a robot class.  They talk to the robot through :class:`RobotState`,
a small structural protocol: any object with these members can be filtered, an arm on
Pinocchio (:class:`kinova_splat.robot.model.RobotModel`) as well as a point robot written
in a test file.  Everything is expressed in the world frame, and every Jacobian is taken
with respect to the **control input** ``u`` (for a velocity-controlled arm ``u = q̇``, so
the Jacobians are the usual ones; a unicycle's input ``(v, ω)`` gives its own).

* ``nu``: number of inputs (the QP's variables); ``update(q)`` sets the state (``check_q``
  validates it) and ``q`` returns it; ``control_bounds()``: the box ``lo ≤ u ≤ hi``.
* ``spheres``: collision spheres (:class:`SphereSet`: radius, the body each is fixed to, and
  whether any input moves it); ``sphere_centers()``: their world centres at the current state.
* ``point_rows(bodies, points, directions)``: rows ``nᵀ ∂ṗ/∂u`` [k, nu] for world points
  ``p`` fixed on ``bodies`` and world directions ``n``: the chain rule every distance
  barrier needs (``ḣ = Σ (∂h/∂p)ᵀ ṗ``).
* ``camera_pose()`` [4, 4] (OpenCV axes) and ``camera_jacobian(reference=...)`` [6, nu]
  (``"local"``: the twist of ``T · exp(ξ)``, the default; ``"world"``: origin velocity and
  angular velocity in world axes); ``camera_path(u, horizon, dt)`` [H+1, 3]: the camera
  positions of the robot's own kinematic rollout of a constant ``u`` (leaving the state
  untouched).

Robot-specific barriers (joint limits, coal self-collision, manipulability) use the public
members of the robot they need (``q_lower``/``q_upper``, the coal geometry model, frame
Jacobians) and say so in their docstrings.

The map a barrier reads is a :class:`MapView`, updated by the controller after every
integrated frame; derived structures (spatial indices) are built once per map update and
shared by every barrier that asks for them.

>>> import numpy as np
>>> from kinova_splat.robot.model import RobotModel
>>> robot = RobotModel.gen3()
>>> ctx = StepContext.at(robot, robot.configuration("home"))
>>> ctx.robot.sphere_centers().shape[1], ctx.u_ref.shape
(3, (7,))
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

import numpy as np

from kinova_splat.splat.gaussian_map import GaussianMap


@runtime_checkable
class SphereSet(Protocol):
    """Collision spheres of a robot: ``radius`` [S] m, ``body`` [S] (the body id each is
    fixed to, as ``point_rows`` takes it), ``moving`` [S] bool (some input moves it)."""

    radius: np.ndarray
    body: np.ndarray
    moving: np.ndarray


@runtime_checkable
class RobotState(Protocol):
    """The robot as barriers see it (see the module docstring)."""

    nu: int
    spheres: SphereSet

    @property
    def q(self) -> np.ndarray: ...

    def check_q(self, q) -> np.ndarray: ...

    def update(self, q) -> None: ...

    def control_bounds(self) -> tuple[np.ndarray, np.ndarray]: ...

    def sphere_centers(self) -> np.ndarray: ...

    def point_rows(self, bodies, points: np.ndarray, directions: np.ndarray) -> np.ndarray: ...

    def camera_pose(self, q=None) -> np.ndarray: ...

    def camera_jacobian(self, q=None, reference: str = "local") -> np.ndarray: ...

    def camera_path(self, u: np.ndarray, horizon: int, dt: float) -> np.ndarray: ...


@runtime_checkable
class ArmState(RobotState, Protocol):
    """A jointed arm on Pinocchio with a coal collision model: what the arm-specific
    barriers (joint limits, self-collision, singularity) read besides :class:`RobotState`."""

    q_lower: np.ndarray
    q_upper: np.ndarray
    limited: np.ndarray
    joint_names: list[str]
    model: Any
    geom_model: Any
    geom_data: Any
    link_geoms: dict[str, list[int]]
    self_collision_pairs: list[tuple[str, str]]

    def frame_id(self, name: str) -> int: ...

    def frame_jacobian(self, name: str | int, q=None, reference: str = "world") -> np.ndarray: ...

    def update_geometry(self, q=None) -> None: ...


_VIEW_TOKENS = itertools.count()


class MapView:
    """The current map and what is derived from it, shared by every barrier of a filter.

    ``gmap`` (the Gaussian map), ``fisher_prior`` (the mapper's accumulated Fisher
    information, for the perception row), ``occupancy`` (an occupancy grid with a
    frontier, or None), ``K`` (intrinsics the perception row renders with, or None).
    ``version`` increases at every :meth:`update`; :meth:`shared` builds a derived object
    (a spatial index, per-Gaussian radii) once per version and key, so two barriers asking
    for the same index get the same object.
    """

    def __init__(self, gmap: GaussianMap | None = None, fisher_prior=None, occupancy=None, K=None):
        self.gmap = GaussianMap.empty() if gmap is None else gmap
        self.fisher_prior = fisher_prior
        self.occupancy = occupancy
        self.K = None if K is None else np.asarray(K, float)
        self.version = 0
        # a process-unique token: barriers key their per-map state on (token, version);
        # id(self) may be reused by a later view once this one is freed
        self.token = next(_VIEW_TOKENS)
        self._cache: dict[Any, Any] = {}
        self._tags: dict[Any, Any] = {}

    def update(self, gmap: GaussianMap, fisher_prior=None, K=None) -> None:
        """A new map (after an integrated frame): derived structures are rebuilt on demand."""
        self.gmap = gmap
        self.fisher_prior = fisher_prior
        if K is not None:
            self.K = np.asarray(K, float)
        self.version += 1
        self._cache.clear()
        self._tags.clear()

    def shared(self, key, build, tag=None):
        """``build()`` once per map version and ``key`` (hashable); the cached object after.
        With ``tag``, only the newest key of that tag is kept (an object derived from a
        grid that changes between map versions replaces its predecessor)."""
        if key not in self._cache:
            if tag is not None:
                old = self._tags.get(tag)
                if old is not None:
                    self._cache.pop(old, None)
                self._tags[tag] = key
            self._cache[key] = build()
        return self._cache[key]

    def max_sigma(self) -> np.ndarray:
        """Largest standard deviation [N] of every Gaussian (shared)."""
        return self.shared("max_sigma", self.gmap.max_sigma)

    def kdtree(self):
        """A SciPy k-d tree over the means (shared; None for an empty map)."""
        from scipy.spatial import cKDTree

        return self.shared("kdtree", lambda: cKDTree(self.gmap.means) if len(self.gmap) else None)

    def __len__(self) -> int:
        return len(self.gmap)


@dataclass
class StepContext:
    """Everything a barrier may read at one control step.

    ``robot`` (updated at the current state), ``u_ref`` [nu] (the reference command the
    filter is asked to make safe), ``world`` (the :class:`MapView`), ``dt`` [s] (the control
    period the command is held for), ``motion`` (a counter the controller increments when a
    new motion toward a new goal begins: barriers with per-motion state key it on this),
    ``perceive`` (False when no frame of this motion will be integrated into the map: the
    filter then leaves the soft perception rows out, since information the map will never
    receive is not worth a deviation from the nominal).
    """

    robot: RobotState
    u_ref: np.ndarray
    world: MapView = field(default_factory=MapView)
    dt: float = 0.02
    motion: int = 0
    perceive: bool = True
    goal: np.ndarray | None = None

    @classmethod
    def at(cls, robot, q, u_ref=None, world: MapView | None = None, **kw) -> StepContext:
        """``robot.update(q)`` and a context around it (zero ``u_ref`` unless given)."""
        robot.update(q)
        u = np.zeros(robot.nu) if u_ref is None else np.asarray(u_ref, float)
        return cls(robot, u, MapView() if world is None else world, **kw)
