"""kinova_splat: safe active perception on robot arms over 3D Gaussian-splat maps."""

from kinova_splat.errors import (
    KinovaSplatError,
    PlyFormatError,
    SceneFormatError,
    ShapeError,
    UnknownNameError,
)

__version__ = "0.1.0"

__all__ = [
    "KinovaSplatError",
    "PlyFormatError",
    "SceneFormatError",
    "ShapeError",
    "UnknownNameError",
    "__version__",
]
