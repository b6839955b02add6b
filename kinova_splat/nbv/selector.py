"""Base class and registry of next-best-view selectors.

A selector ranks reachable candidate views and picks a batch of ``k``.  Adding a
selector is one new file in ``kinova_splat/nbv/``: subclass :class:`ViewSelector`, give
it a ``name``, decorate it with :func:`register`; :func:`make_selector` finds it.

>>> sel = make_selector("random", seed=0)
>>> sel.name
'random'
"""

from __future__ import annotations

import importlib
import pkgutil
from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from kinova_splat.errors import ParameterError, UnknownNameError
from kinova_splat.nbv.candidates import ViewCandidate

_REGISTRY: dict[str, type[ViewSelector]] = {}


def register(cls: type[ViewSelector]) -> type[ViewSelector]:
    """Class decorator adding a selector to the registry under ``cls.name``."""
    _REGISTRY[cls.name] = cls
    return cls


@dataclass
class SelectionContext:
    """What a selector may look at: the current map and what the mapper knows of it.

    ``mapper`` is the :class:`~kinova_splat.splat.mapping.OnlineMapper` (or None for
    selectors that need nothing); ``extra`` carries anything else an experiment passes.
    """

    gmap: Any = None
    mapper: Any = None
    extra: dict = field(default_factory=dict)


class ViewSelector(ABC):
    """Picks ``k`` of the candidate views."""

    name: str = ""

    def __init__(self, seed: int = 0, **params):
        self.seed = seed
        self.rng = np.random.default_rng(seed)
        self.params = params

    @abstractmethod
    def select(
        self, candidates: list[ViewCandidate], k: int, context: SelectionContext
    ) -> list[int]:
        """Indices of the chosen candidates, best first (``min(k, len(candidates))``)."""

    def _check(self, candidates, k) -> int:
        if k < 1:
            raise ParameterError(f"{self.name}: k must be >= 1, got {k}")
        return min(k, len(candidates))


def available_selectors() -> list[str]:
    pkg = Path(__file__).parent
    for m in pkgutil.iter_modules([str(pkg)]):
        if m.name not in ("selector", "candidates", "__init__"):
            importlib.import_module(f"kinova_splat.nbv.{m.name}")
    return sorted(_REGISTRY)


def make_selector(name: str, seed: int = 0, **params) -> ViewSelector:
    names = available_selectors()
    if name not in _REGISTRY:
        raise UnknownNameError(f"unknown selector {name!r}; available: {names}")
    return _REGISTRY[name](seed=seed, **params)
