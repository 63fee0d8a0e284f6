"""Robot models, kinematics, inverse kinematics, multi-body ZMP and inverse dynamics."""
from .errors import KinematicsError, RobotError, UnknownRobotError
from .model import SHIPPED_ROBOTS, Leg, Robot, Servo, list_robots, load_robot, robot_folder

__all__ = [
    "KinematicsError", "Leg", "Robot", "RobotError", "SHIPPED_ROBOTS", "Servo", "UnknownRobotError",
    "list_robots", "load_robot", "robot_folder",
]
