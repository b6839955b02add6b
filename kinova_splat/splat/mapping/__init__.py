"""Online mapping from RGB-D frames: the 3DGS mapper (:mod:`.mapper`), the occupancy grid
with its frontier (:mod:`.occupancy`) and per-Gaussian observation statistics
(:mod:`.observations`).

>>> from kinova_splat.splat.mapping import MapperConfig, OnlineMapper, OccupancyGrid
"""

from kinova_splat.splat.mapping.mapper import MapperConfig, OnlineMapper, in_view
from kinova_splat.splat.mapping.observations import ObservationStats, visible_gaussians
from kinova_splat.splat.mapping.occupancy import OccupancyGrid

__all__ = [
    "MapperConfig",
    "ObservationStats",
    "OccupancyGrid",
    "OnlineMapper",
    "in_view",
    "visible_gaussians",
]
