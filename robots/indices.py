"""Knee angle, Knee Stretch Index and Knee Torque Index (Kurazume Section III, Eqs. 17–18).

Notation: p the ZMP on the floor, c the centre of gravity, u = (c − p)/|c − p|,
k the knee joint origin (a point on the knee axis), a the unit knee axis in
world axes, L the stretched leg length (hip centre to sole, from the model).

* **KSI** (Eq. 17) = D1 / L, with D1 the common-perpendicular distance between
  the knee axis and the line through the ZMP and the COG,

      D1 = |a · ((k − p) × u)| / √(1 − (a · u)²)

  (the point-to-line distance |(k − p) × u| when the two lines are parallel).
* **KTI** (Eq. 18) = D2 / L, with D2 = |a × (p_k − k)| the distance from the
  knee axis of the knee-plane ZMP p_k: the ZMP (Eqs. 7–8, rotational terms
  included) of the links above the support knee — every link except the
  knee's own subtree (shank and foot) — on the horizontal plane through k.

The signed variants are positive when the load flexes the knee (the knee
must push towards extension) and negative when it pushes the knee straight.
"""
from __future__ import annotations

import numpy as np

from gait_designer.robots._kernels import knee
from gait_designer.robots._kernels.forward import joint_poses, quat_matrix, total_com
from gait_designer.robots._kernels.leg_geometry import leg_geometry
from gait_designer.robots._kernels.link_terms import link_terms
from gait_designer.robots._kernels.tree import KinematicTree, check_frame_rows, check_inputs, kinematic_tree
from gait_designer.robots.errors import KinematicsError
from gait_designer.robots.model import Robot

__all__ = [
    "knee_angle_deg", "knee_flexion", "knee_plane_zmp", "knee_stretch_index", "knee_stretch_index_signed",
    "knee_torque_index", "knee_torque_index_signed",
]


def knee_flexion(robot: Robot, side: str, q: np.ndarray) -> np.ndarray:
    """The knee flexion ``(N,)`` [rad] of leg ``side`` in the joint trajectory ``q (N, J)``: 0 stretched."""
    tree = kinematic_tree(robot)
    qq = np.asarray(q, dtype=float)
    if qq.ndim != 2 or qq.shape[1] != tree.nq_joints:
        raise KinematicsError(f"q must have shape (N, {tree.nq_joints}), got {qq.shape}")
    geo = leg_geometry(robot, side)
    return geo.flexion_sign * (qq[:, geo.columns[geo.knee_index]] - geo.knee_straight)


def knee_angle_deg(robot: Robot, side: str, q: np.ndarray) -> np.ndarray:
    """The paper's knee angle ``(N,)`` [deg]: 180 stretched, smaller when bent (180° − knee flexion)."""
    return 180.0 - np.degrees(knee_flexion(robot, side, q))


def _knee_line(robot: Robot, side: str, base: np.ndarray, q: np.ndarray,
               need_com: bool) -> tuple[KinematicTree, np.ndarray, np.ndarray, int]:
    tree = kinematic_tree(robot)
    b, qq = check_inputs(tree, base, q)
    kid = knee.knee_id(robot, side)
    ids = None if need_com else tree.closure([kid])
    R, p = joint_poses(tree, quat_matrix(b[:, 3:7]), np.ascontiguousarray(b[:, :3].T), np.ascontiguousarray(qq.T), ids)
    return tree, R, p, kid


def knee_stretch_index_signed(robot: Robot, side: str, base: np.ndarray, q: np.ndarray, zmp: np.ndarray,
                              com: np.ndarray | None = None, *, plane_z: float = 0.0) -> np.ndarray:
    """Signed KSI ``(N,)``: D1 / L, positive when the ground reaction flexes the ``side`` knee (Eq. 17)."""
    b, _ = check_inputs(kinematic_tree(robot), base, q)
    n = b.shape[0]
    z = check_frame_rows("zmp", zmp, n, 2)
    if z is None:
        raise KinematicsError(f"zmp must be an ({n}, 2) array of floor points [m]")
    c = check_frame_rows("com", com, n, 3)
    tree, R, p, kid = _knee_line(robot, side, base, q, c is None)
    if c is None:
        c = total_com(tree, R, p)
    return knee.knee_stretch(robot, side, R, p, z, c, plane_z)


def knee_stretch_index(robot: Robot, side: str, base: np.ndarray, q: np.ndarray, zmp: np.ndarray,
                       com: np.ndarray | None = None, *, plane_z: float = 0.0) -> np.ndarray:
    """Knee Stretch Index ``(N,)`` of the ``side`` leg (Eq. 17): D1 / L, ≥ 0.

    ``base (N, 7)``, ``q (N, J)``; ``zmp (N, 2)`` [m] on the floor z = ``plane_z``;
    ``com (N, 3)`` [m] (default: the model's centre of mass).
    """
    return np.abs(knee_stretch_index_signed(robot, side, base, q, zmp, com, plane_z=plane_z))


def knee_plane_zmp(robot: Robot, side: str, base: np.ndarray, q: np.ndarray,
                   dt: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Knee-plane ZMP ``(N, 3)`` of the links above the ``side`` knee, the knee point ``(N, 3)`` and axis ``(N, 3)``."""
    terms = link_terms(kinematic_tree(robot), base, q, dt)
    P, k, a = knee.knee_plane_zmp(robot, side, terms)
    return P.T, k.T, a.T


def knee_torque_index_signed(robot: Robot, side: str, base: np.ndarray, q: np.ndarray, dt: float) -> np.ndarray:
    """Signed KTI ``(N,)``: D2 / L, positive when the links above the ``side`` knee flex it (Eq. 18)."""
    return knee.knee_torque(robot, side, link_terms(kinematic_tree(robot), base, q, dt))


def knee_torque_index(robot: Robot, side: str, base: np.ndarray, q: np.ndarray, dt: float) -> np.ndarray:
    """Knee Torque Index ``(N,)`` of the ``side`` leg (Eq. 18): D2 / L, ≥ 0; motion sampled every ``dt`` [s]."""
    return np.abs(knee_torque_index_signed(robot, side, base, q, dt))
