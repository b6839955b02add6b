"""Next-best-view selection: candidate views and selectors (Random, COVER, FisherRF)."""

from kinova_splat.nbv.candidates import (
    ViewCandidate,
    look_at_pose,
    sample_view_poses,
    solve_camera_ik,
)
from kinova_splat.nbv.selector import (
    SelectionContext,
    ViewSelector,
    available_selectors,
    make_selector,
)

__all__ = [
    "SelectionContext",
    "ViewCandidate",
    "ViewSelector",
    "available_selectors",
    "look_at_pose",
    "make_selector",
    "sample_view_poses",
    "solve_camera_ik",
]
