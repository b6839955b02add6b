"""Pinhole cameras and RGB-D frames in the OpenCV convention.

Convention, used everywhere in kinova_splat: a camera frame has x right, y down and
z forward (OpenCV).  ``T_world_cam`` is the 4x4 world-from-camera transform, so a point
``p_c`` in camera coordinates is ``T_world_cam @ [p_c, 1]`` in the world.  A pixel
``(u, v)`` (u = column, v = row, pixel centres at integer + 0.5) sees the ray
``K⁻¹ [u, v, 1]``.  Depth is z-depth in metres; invalid depth is 0.

MuJoCo cameras look down their -z axis with y up; the conversion happens once, in
:mod:`kinova_splat.sim.shelf_env`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from kinova_splat._validate import as_array, check_scalar
from kinova_splat.errors import ParameterError, ShapeError


def intrinsics_from_fovy(fovy_deg: float, width: int, height: int) -> np.ndarray:
    """Intrinsics ``K`` [3, 3] of a pinhole camera with square pixels and vertical FOV."""
    f = 0.5 * height / np.tan(0.5 * np.deg2rad(fovy_deg))
    return np.array([[f, 0.0, 0.5 * width], [0.0, f, 0.5 * height], [0.0, 0.0, 1.0]])


@dataclass
class Camera:
    """A posed pinhole camera.

    Validated on construction (and by :meth:`validate`): ``K`` [3, 3] finite with focal
    lengths ``fx = K[0, 0] > 0`` and ``fy = K[1, 1] > 0``, ``width`` and ``height``
    positive integers (integral floats are converted; 32.5 is rejected), ``T_world_cam``
    [4, 4] with a proper rotation block.  Out-of-range values raise
    :class:`~kinova_splat.errors.ParameterError`, wrong shapes or non-finite arrays
    :class:`~kinova_splat.errors.ShapeError`.

    >>> cam = Camera(intrinsics_from_fovy(60, 160, 120), 160, 120, np.eye(4))
    >>> cam.project(np.array([[0.0, 0.0, 2.0]]))
    (array([[80., 60.]]), array([2.]))
    """

    K: np.ndarray  # [3, 3]
    width: int  # pixels
    height: int  # pixels
    T_world_cam: np.ndarray  # [4, 4] world-from-camera, OpenCV axes

    def __post_init__(self) -> None:
        self.K = as_array("K", self.K, (3, 3))
        self.T_world_cam = as_array("T_world_cam", self.T_world_cam, (4, 4))
        self.width = _image_size("width", self.width)
        self.height = _image_size("height", self.height)
        _check_focal(self.K)
        R = self.T_world_cam[:3, :3]
        if not np.allclose(R.T @ R, np.eye(3), atol=1e-6) or np.linalg.det(R) < 0:
            raise ShapeError("T_world_cam: rotation block is not a proper rotation")

    def validate(self) -> Camera:
        """Re-check the fields (after an in-place change, e.g. of ``K`` or ``width``);
        returns the camera.  Used by the renderer before it sizes its images."""
        self.K = as_array("K", self.K, (3, 3))
        if not isinstance(self.width, (int, np.integer)) or isinstance(self.width, bool):
            raise ParameterError(f"camera width: expected an int, got {self.width!r}")
        if not isinstance(self.height, (int, np.integer)) or isinstance(self.height, bool):
            raise ParameterError(f"camera height: expected an int, got {self.height!r}")
        _image_size("width", self.width)
        _image_size("height", self.height)
        _check_focal(self.K)
        return self

    @property
    def T_cam_world(self) -> np.ndarray:
        """Camera-from-world transform [4, 4] (the 'view matrix')."""
        R, t = self.T_world_cam[:3, :3], self.T_world_cam[:3, 3]
        T = np.eye(4)
        T[:3, :3] = R.T
        T[:3, 3] = -R.T @ t
        return T

    @property
    def position(self) -> np.ndarray:
        """Camera centre in the world [3]."""
        return self.T_world_cam[:3, 3].copy()

    @property
    def forward(self) -> np.ndarray:
        """Viewing direction (camera +z) in the world [3]."""
        return self.T_world_cam[:3, 2].copy()

    def project(self, points_world: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Pixel coordinates [N, 2] (u, v) and z-depths [N] of world points [N, 3]."""
        p = as_array("points_world", points_world, (None, 3))
        pc = p @ self.T_cam_world[:3, :3].T + self.T_cam_world[:3, 3]
        z = pc[:, 2]
        with np.errstate(divide="ignore", invalid="ignore"):
            uv = (pc[:, :2] / z[:, None]) @ self.K[:2, :2].T + self.K[:2, 2]
        return uv, z

    def backproject(self, depth: np.ndarray) -> np.ndarray:
        """World points [M, 3] of the valid pixels (depth > 0, finite) of a depth image [H, W]."""
        d = np.asarray(depth, dtype=np.float64)
        if d.shape != (self.height, self.width):
            raise ShapeError(f"depth: expected shape ({self.height}, {self.width}), got {d.shape}")
        v, u = np.nonzero(np.isfinite(d) & (d > 0))
        z = d[v, u]
        pix = np.stack([u + 0.5, v + 0.5, np.ones_like(z)], axis=1)
        rays = pix @ np.linalg.inv(self.K).T
        pc = rays * z[:, None]
        return pc @ self.T_world_cam[:3, :3].T + self.T_world_cam[:3, 3]

    def scaled(self, width: int, height: int) -> Camera:
        """The same camera at another resolution (intrinsics scaled)."""
        sx, sy = width / self.width, height / self.height
        K = self.K.copy()
        K[0] *= sx
        K[1] *= sy
        return Camera(K, width, height, self.T_world_cam.copy())


def _image_size(name: str, value) -> int:
    try:
        return int(check_scalar(f"camera {name}", value, lo=1, integer=True))
    except (TypeError, ValueError) as exc:  # e.g. a string: float() fails
        if isinstance(exc, ParameterError):
            raise
        raise ParameterError(f"camera {name}: expected an integer, got {value!r}") from exc


def _check_focal(K: np.ndarray) -> None:
    check_scalar("K[0, 0] (fx)", float(K[0, 0]), lo=0.0, lo_open=True)
    check_scalar("K[1, 1] (fy)", float(K[1, 1]), lo=0.0, lo_open=True)


@dataclass
class RGBDFrame:
    """One RGB-D observation: ``rgb`` uint8 [H, W, 3], ``depth`` float32 [H, W] (m, 0 = invalid)."""

    rgb: np.ndarray
    depth: np.ndarray
    camera: Camera

    @property
    def K(self) -> np.ndarray:
        return self.camera.K

    @property
    def T_world_cam(self) -> np.ndarray:
        return self.camera.T_world_cam
