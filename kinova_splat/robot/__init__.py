"""Robot models: Pinocchio kinematics, camera frame and collision primitives."""

from kinova_splat.robot.model import CollisionSpheres, RobotModel

__all__ = ["CollisionSpheres", "RobotModel"]
