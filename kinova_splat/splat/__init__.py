"""3D Gaussian-splat map: container, PLY I/O, ground-truth sampler, renderer, mapper."""

from kinova_splat.splat.gaussian_map import GaussianMap, quat_to_rotmat

__all__ = ["GaussianMap", "quat_to_rotmat"]
