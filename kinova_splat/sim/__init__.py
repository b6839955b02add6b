"""Simulation: cameras (OpenCV convention), RGB-D frames and the MuJoCo shelf environment."""

from kinova_splat.sim.camera import Camera, RGBDFrame, intrinsics_from_fovy

__all__ = ["Camera", "RGBDFrame", "intrinsics_from_fovy"]
