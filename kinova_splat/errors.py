"""Exception hierarchy of kinova_splat.

Every error raised on purpose by the toolkit derives from :class:`KinovaSplatError`,
so a caller can catch them all at once; each subclass also derives from the matching
built-in (``ValueError``, ``KeyError``) so that generic handlers keep working.
"""

from __future__ import annotations


class KinovaSplatError(Exception):
    """Root of every error raised on purpose by kinova_splat."""


class ShapeError(KinovaSplatError, ValueError):
    """An array has the wrong shape or contains non-finite values."""


class ParameterError(KinovaSplatError, ValueError):
    """A scalar argument or configuration value is out of its valid range (or NaN, or of
    the wrong kind, e.g. a non-integer image width).  The message names the parameter,
    the value and the valid range."""


class ConfigError(KinovaSplatError, ValueError):
    """A configuration (file or ``--set key=value``) names an unknown key or holds a value
    of the wrong type; the message lists the valid keys."""


class UnknownNameError(KinovaSplatError, KeyError):
    """An unknown frame, joint, body, configuration or scene element was requested.

    The message lists the valid choices.
    """

    def __str__(self) -> str:  # KeyError would quote the message
        return str(self.args[0]) if self.args else ""


class PlyFormatError(KinovaSplatError, ValueError):
    """A PLY file is malformed, truncated, or lacks the 3DGS vertex properties."""


class SceneFormatError(KinovaSplatError, ValueError):
    """A scene file is missing the sites/bodies the toolkit expects, or fails to load."""


class BackendUnavailableError(KinovaSplatError, RuntimeError):
    """An optional backend (e.g. gsplat on CUDA, the torch reference) cannot run here."""


class InfeasibleQPError(KinovaSplatError):
    """The safety-filter QP is infeasible or the solver failed.

    ``problem`` is the :class:`~kinova_splat.cbf.filter.QPProblem` that was sent to the
    solver (cost, rows, bounds and row names), ``status`` the solver's status string;
    both are kept for inspection.
    """

    def __init__(self, message: str, problem=None, status: str = ""):
        super().__init__(message)
        self.problem = problem
        self.status = status
