"""Barrier registry and composition by configuration.

A barrier class registers itself under a name (:func:`register_barrier`); a controller's
barriers are a list of :class:`BarrierSpec` (name + parameters) in its configuration, built
by :func:`build_barriers`.  The default lists of the two controllers of the comparison live
here and nowhere else (:data:`DEFAULT_BARRIERS`).

The built-in barriers are the modules of :mod:`kinova_splat.cbf.barriers`, imported on the
first lookup; any other module (a user's, a test file) registers more by importing
:func:`register_barrier`::

    @register_barrier("my_plane")
    class MyPlane(Barrier):
        ...

    specs = [BarrierSpec("joint_limits"), BarrierSpec("my_plane", {"height": 0.2})]

Unknown names and unknown parameters are :class:`~kinova_splat.errors.ConfigError`\\ s that
list the valid choices.

>>> [s.name for s in DEFAULT_BARRIERS["splat_cbf"]]  # doctest: +NORMALIZE_WHITESPACE
['joint_limits', 'self_collision', 'singularity', 'environment', 'halfspace',
 'unknown_space', 'perception']
"""

from __future__ import annotations

import copy
import importlib
import inspect
import pkgutil
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from kinova_splat.cbf.barrier import Barrier
from kinova_splat.errors import ConfigError

_REGISTRY: dict[str, type[Barrier]] = {}
_BUILTINS_LOADED = False


@dataclass
class BarrierSpec:
    """One barrier of a controller: its registry ``name`` and constructor ``params``."""

    name: str
    params: dict[str, Any] = field(default_factory=dict)


@dataclass
class SceneInfo:
    """What a scene declares as known before any observation (given to ``from_spec``).

    ``planes``: ``[(normal [3], offset)]`` of known planes (points ``x`` with
    ``n·x = offset``, safe side ``n·x > offset``), e.g. the floor.
    """

    planes: list[tuple[np.ndarray, float]] = field(default_factory=list)

    def resolve_planes(self, planes="scene") -> list:
        """A barrier's ``planes`` parameter: ``"scene"`` (these planes) or an explicit list of
        ``(normal, offset)``."""
        if isinstance(planes, str):
            if planes != "scene":
                raise ConfigError(f"planes: 'scene' or a list of (normal, offset), got {planes!r}")
            return list(self.planes)
        return list(planes)


def register_barrier(name: str):
    """Class decorator: register a :class:`Barrier` subclass under ``name``."""

    def deco(cls: type[Barrier]) -> type[Barrier]:
        if not (isinstance(cls, type) and issubclass(cls, Barrier)):
            raise ConfigError(f"register_barrier({name!r}): {cls!r} is not a Barrier subclass")
        other = _REGISTRY.get(name)
        if other is not None and other.__qualname__ != cls.__qualname__:
            raise ConfigError(f"barrier name {name!r} is already registered by {other!r}")
        cls.name = name
        _REGISTRY[name] = cls
        return cls

    return deco


def _load_builtins() -> None:
    global _BUILTINS_LOADED
    if _BUILTINS_LOADED:
        return
    import kinova_splat.cbf.barriers as pkg

    for mod in pkgutil.iter_modules(pkg.__path__):
        importlib.import_module(f"{pkg.__name__}.{mod.name}")
    _BUILTINS_LOADED = True


def available_barriers() -> list[str]:
    """Registered barrier names (the built-ins and any registered since)."""
    _load_builtins()
    return sorted(_REGISTRY)


def barrier_class(name: str) -> type[Barrier]:
    _load_builtins()
    if name not in _REGISTRY:
        raise ConfigError(f"unknown barrier {name!r}; available: {available_barriers()}")
    return _REGISTRY[name]


def _check_params(cls: type[Barrier], spec: BarrierSpec) -> None:
    """Reject parameters the barrier does not take (listing the ones it does)."""
    sig = inspect.signature(cls.from_spec if "from_spec" in vars(cls) else cls.__init__)
    ps = [p for p in sig.parameters.values() if p.name not in ("self", "cls", "robot", "scene")]
    if any(p.kind is p.VAR_KEYWORD for p in ps):
        valid = getattr(cls, "spec_params", None)
        if valid is None:
            return
    else:
        valid = [p.name for p in ps if p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY)]
    bad = sorted(set(spec.params) - set(valid))
    if bad:
        raise ConfigError(
            f"barrier {spec.name!r}: unknown parameter(s) {bad}; valid: {sorted(valid)}"
        )


def check_specs(specs) -> None:
    """Raise :class:`ConfigError` for an unknown barrier name or parameter (no robot needed:
    a configuration is checked before any run starts)."""
    for spec in specs:
        spec = BarrierSpec(**spec) if isinstance(spec, dict) else spec
        _check_params(barrier_class(spec.name), spec)


def build_barrier(spec: BarrierSpec, robot, scene: SceneInfo | None = None) -> Barrier:
    """One barrier from its spec (see the module docstring)."""
    if isinstance(spec, dict):
        spec = BarrierSpec(**spec)
    cls = barrier_class(spec.name)
    _check_params(cls, spec)
    return cls.from_spec(robot, scene or SceneInfo(), **copy.deepcopy(spec.params))


def build_barriers(specs, robot, scene: SceneInfo | None = None) -> list[Barrier]:
    """Every barrier of ``specs``, in order (the QP's row order)."""
    return [build_barrier(s, robot, scene) for s in specs]


SAFETY_ONLY: tuple[BarrierSpec, ...] = (
    BarrierSpec("joint_limits"),
    BarrierSpec("self_collision"),
    BarrierSpec("singularity"),
    BarrierSpec("environment"),
    BarrierSpec("halfspace"),  # the scene's known planes (the floor)
    # space no frame has seen free is an obstacle (not in the paper; drop it to reproduce it):
    # each moving sphere's three nearest obstacle cubes (docs/barriers.md, "The k nearest
    # cubes"; the composite soft-min row chattered at the edge of known space)
    BarrierSpec("unknown_space", {"mode": "nearest", "nearest_k": 3}),
)
# the perception row with the soft mask (its band half the mask's smallest ball radius,
# r_min = 0.1 m; docs/protocol.md, "Soft mask"; mask_band = 0 is the paper's mask)
SPLAT_CBF: tuple[BarrierSpec, ...] = (*SAFETY_ONLY, BarrierSpec("perception", {"mask_band": 0.05}))

DEFAULT_BARRIERS: dict[str, tuple[BarrierSpec, ...]] = {
    "safety_only": SAFETY_ONLY,
    "splat_cbf": SPLAT_CBF,
}


def default_specs(controller: str) -> list[BarrierSpec]:
    """A fresh, editable copy of a controller's default barrier list."""
    if controller not in DEFAULT_BARRIERS:
        raise ConfigError(f"unknown controller {controller!r}; available: {list(DEFAULT_BARRIERS)}")
    return copy.deepcopy(list(DEFAULT_BARRIERS[controller]))
