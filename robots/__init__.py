"""Robot models, kinematics, inverse kinematics, multi-body ZMP, inverse dynamics and servos.

The public API is the names below and the public modules (``model``,
``servos``, ``geometry``, ``catalog``, ``rotations``, ``kinematics``,
``ik``, ``zmp``, ``dynamics``, ``indices``, ``walk_quantities``, ``errors``,
``constants``), each listing its names in ``__all__``.  The numerical
kernels behind them live in the private subpackage ``robots._kernels``;
:func:`preload_kernels` switches a long-lived process to their compiled form
(``robots._kernels.compiled``), :func:`compiled_kernels` says whether it has.
"""
from gait_designer.robots._kernels.compiled import enabled as compiled_kernels
from gait_designer.robots._kernels.compiled import preload as preload_kernels
from gait_designer.robots.constants import GRAVITY
from gait_designer.robots.dynamics import (
    InverseDynamics,
    electrical_energy,
    electrical_power,
    energy,
    inverse_dynamics,
    joint_velocities,
)
from gait_designer.robots.errors import KinematicsError, RobotError, UnknownRobotError
from gait_designer.robots.geometry import standing_height
from gait_designer.robots.ik import LegGeometry, LegIK, com_ik, leg_geometry, leg_ik, whole_body_ik
from gait_designer.robots.indices import knee_angle_deg, knee_stretch_index, knee_torque_index
from gait_designer.robots.kinematics import body_poses, center_of_mass, frame_poses
from gait_designer.robots.model import SHIPPED_ROBOTS, Leg, Robot, list_robots, load_robot, robot_folder
from gait_designer.robots.rotations import base_pose, matrix_to_quat, quat_to_matrix, yaw_matrix
from gait_designer.robots.servos import Servo, encoding, motor_constants
from gait_designer.robots.zmp import multibody_zmp, zmp_and_com, zmp_from_com

__all__ = [
    # constants and errors
    "GRAVITY", "KinematicsError", "RobotError", "UnknownRobotError",
    # robot models
    "SHIPPED_ROBOTS", "Leg", "Robot", "list_robots", "load_robot", "robot_folder", "standing_height",
    # servos
    "Servo", "encoding", "motor_constants",
    # kinematics
    "body_poses", "center_of_mass", "frame_poses",
    # inverse kinematics
    "LegGeometry", "LegIK", "com_ik", "leg_geometry", "leg_ik", "whole_body_ik",
    # ZMP
    "multibody_zmp", "zmp_and_com", "zmp_from_com",
    # dynamics
    "InverseDynamics", "electrical_energy", "electrical_power", "energy", "inverse_dynamics", "joint_velocities",
    # knee indices
    "knee_angle_deg", "knee_stretch_index", "knee_torque_index",
    # rotations
    "base_pose", "matrix_to_quat", "quat_to_matrix", "yaw_matrix",
    # the compiled kernels
    "compiled_kernels", "preload_kernels",
]
