"""Simulation: the MuJoCo scene environment (:mod:`.shelf_env`) and the ground-truth
Gaussian sampler of its geometry (:mod:`.ground_truth`).  Cameras and RGB-D frames are
:mod:`kinova_splat.camera`."""
