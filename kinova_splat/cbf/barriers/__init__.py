"""The built-in barriers, one module each, registered by name (:mod:`kinova_splat.cbf.registry`).

Hard: ``joint_limits``, ``self_collision`` (coal), ``singularity`` (manipulability),
``environment`` (the AV@R soft-min over the Gaussian map), ``halfspace`` (known planes),
``per_gaussian`` (the one-row-per-Gaussian baseline).  Soft: ``perception`` (EIG in the
trajectory mask).
"""
