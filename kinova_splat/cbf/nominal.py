"""Nominal controller: operational-space velocity control of the camera frame (mink).

mink's differential IK on the MuJoCo model gives ``u_ref``: a :class:`mink.FrameTask` pulls the
camera frame (an MJCF site) toward a target pose and a :class:`mink.PostureTask` regularises
the null space toward a rest posture.  Only a velocity limit is passed to mink (so that
``u_ref`` is a sensible command); mink's configuration limits are *not* used: the
:class:`~kinova_splat.cbf.filter.SafetyFilter` is what enforces joint limits and clearance.

>>> from kinova_splat.sim.shelf_env import ShelfEnv
>>> env = ShelfEnv()
>>> ctrl = NominalController(env.model, env.robot)
>>> u = ctrl.compute(env.q, position=env.target)
>>> u.shape
(7,)
"""

from __future__ import annotations

import mink
import numpy as np
import qpsolvers

from kinova_splat._validate import as_array
from kinova_splat.errors import KinovaSplatError


def _default_solver() -> str:
    for s in ("daqp", "proxqp", "quadprog", "osqp"):
        if s in qpsolvers.available_solvers:
            return s
    raise KinovaSplatError(f"no QP solver for mink; available: {qpsolvers.available_solvers}")


class NominalController:
    """Camera-frame pose task + posture task, solved by mink each step.

    Parameters: ``position_cost`` [cost/m], ``orientation_cost`` [cost/rad], ``posture_cost``
    [cost/rad], ``gain`` (fraction of the task error removed per ``dt``), ``dt`` [s],
    ``max_speed`` [m/s] cap on the commanded camera-frame speed (target clamped along the
    error), ``velocity_scale`` (mink velocity limit = scale · v_max).
    """

    def __init__(
        self,
        mj_model,
        robot,
        frame: str | None = None,
        position_cost: float = 1.0,
        orientation_cost: float = 0.1,
        posture_cost: float = 1e-2,
        gain: float = 0.5,
        dt: float = 0.02,
        max_speed: float = 0.5,
        velocity_scale: float = 1.0,
        damping: float = 1e-3,
        solver: str | None = None,
    ):
        self.robot = robot
        self.frame = frame or robot.camera_frame
        self.config = mink.Configuration(mj_model)
        if self.config.nq != robot.nq:
            raise KinovaSplatError(
                f"mink model has nq={self.config.nq}, robot {robot.nq}: the scene must have "
                "no other joints"
            )
        self.task = mink.FrameTask(
            self.frame,
            "site",
            position_cost=position_cost,
            orientation_cost=orientation_cost,
            gain=gain,
        )
        self.posture = mink.PostureTask(mj_model, cost=posture_cost)
        self.posture.set_target(robot.configuration("home"))
        vel = {n: velocity_scale * v for n, v in zip(robot.joint_names, robot.v_max)}
        self.limits = [mink.VelocityLimit(mj_model, vel)]
        self.dt, self.damping = float(dt), float(damping)
        self.max_speed = float(max_speed)
        self.solver = solver or _default_solver()

    def set_posture(self, q) -> None:
        self.posture.set_target(self.robot.check_q(q))

    def compute(self, q, position=None, rotation=None) -> np.ndarray:
        """``u_ref`` [nv] driving the frame toward ``position`` [3] / ``rotation`` [3, 3].

        A missing ``position``/``rotation`` keeps the current one.
        """
        q = self.robot.check_q(q)
        self.config.update(q)
        T = self.config.get_transform_frame_to_world(self.frame, "site").as_matrix()
        target = T.copy()
        if position is not None:
            p = as_array("position", position, (3,))
            err = p - T[:3, 3]
            step = self.max_speed * self.dt / max(self.task.gain, 1e-9)
            n = np.linalg.norm(err)
            target[:3, 3] = T[:3, 3] + (err if n <= step else err * (step / n))
        if rotation is not None:
            target[:3, :3] = as_array("rotation", rotation, (3, 3))
        self.task.set_target(mink.SE3.from_matrix(target))
        return mink.solve_ik(
            self.config,
            [self.task, self.posture],
            self.dt,
            self.solver,
            damping=self.damping,
            limits=self.limits,
        )
