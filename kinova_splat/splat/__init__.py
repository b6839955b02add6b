"""3D Gaussian-splat maps: the container and its PLY I/O, and one sub-package per concept.

* :mod:`.render`: differentiable RGB-D rasteriser (numba kernels, PyTorch reference);
* :mod:`.info`: Fisher information and expected information gain of views;
* :mod:`.mapping`: the online mapper, the occupancy grid, observation statistics.

The ground-truth sampler (MJCF scene -> map) lives with the simulator
(:mod:`kinova_splat.sim.ground_truth`).
"""

from kinova_splat.splat.gaussian_map import GaussianMap, quat_to_rotmat

__all__ = ["GaussianMap", "quat_to_rotmat"]
