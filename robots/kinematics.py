"""Forward kinematics and centres of mass, batched over frames.

The kinematic tree pinocchio parsed from the URDF is read once per model
(:func:`kinematic_tree`, cached); poses are then composed for all N frames
at once, looping over the joints only (pinocchio's ``forwardKinematics``
recursion, ``robots._kernels.forward``).  Body ``j`` is pinocchio joint
``j`` (0 = universe, 1 = the free-flyer root = the waist).

Array conventions:

* ``base (N, 7)`` = ``x y z qw qx qy qz``: the free-flyer configuration,
  i.e. the waist pose in the world frame [m];
* ``q (N, J)``: joint angles [rad] (or positions [m] for prismatic joints)
  in ``robot.joint_names`` order;
* results put the frames first: rotations ``(N, B, 3, 3)``, positions
  ``(N, B, 3)`` [m].
"""
from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from gait_designer.robots._kernels import compiled
from gait_designer.robots._kernels.forward import coms, frames_from_joints, joint_poses, quat_matrix, total_com
from gait_designer.robots._kernels.tree import KinematicTree, check_inputs, kinematic_tree
from gait_designer.robots.errors import KinematicsError
from gait_designer.robots.model import Robot

__all__ = ["KinematicTree", "body_coms", "body_poses", "center_of_mass", "frame_poses", "kinematic_tree"]


def _prepare(robot: Robot, base: np.ndarray, q: np.ndarray) -> tuple[KinematicTree, np.ndarray, np.ndarray, np.ndarray]:
    tree = kinematic_tree(robot)
    b, qq = check_inputs(tree, base, q)
    return tree, quat_matrix(b[:, 3:7]), np.ascontiguousarray(b[:, :3].T), np.ascontiguousarray(qq.T)


def body_poses(robot: Robot, base: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """World pose of every pinocchio joint frame: ``R (N, B, 3, 3)``, ``p (N, B, 3)`` [m].

    Index ``b`` is pinocchio joint id ``b`` (0 = universe, 1 = waist);
    equals ``data.oMi`` after ``pin.forwardKinematics``.
    """
    if compiled.enabled():
        return _compiled_poses(kinematic_tree(robot), base, q)
    tree, bR, bp, qT = _prepare(robot, base, q)
    R, p = joint_poses(tree, bR, bp, qT)
    return np.moveaxis(R, -1, 0), np.moveaxis(p, -1, 0)


def _compiled_poses(tree: KinematicTree, base: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Every body's world pose ``R (N, B, 3, 3)``, ``p (N, B, 3)`` by the compiled pass
    (:func:`robots._kernels.compiled_dynamics.body_poses`)."""
    from gait_designer.robots._kernels import compiled_dynamics

    b, qq = check_inputs(tree, base, q)
    return compiled_dynamics.body_poses(tree, np.ascontiguousarray(b), np.ascontiguousarray(qq))


def frame_poses(robot: Robot, frame_ids: Sequence[int], base: np.ndarray,
                q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """World pose of pinocchio frames ``frame_ids``: ``R (N, F, 3, 3)``, ``p (N, F, 3)`` [m].

    Equals ``data.oMf`` after ``pin.updateFramePlacements``; only the joints
    that carry these frames are computed.
    """
    fids = np.asarray(list(frame_ids), dtype=int)
    tree = kinematic_tree(robot)
    if fids.ndim != 1 or np.any(fids < 0) or np.any(fids >= len(tree.frame_parent)):
        raise KinematicsError(f"frame ids must be integers in 0..{len(tree.frame_parent) - 1}")
    parents = tree.frame_parent[fids]
    if compiled.enabled():
        R, p = _compiled_poses(tree, base, q)
        Rj = R[:, parents]
        return Rj @ tree.frame_R[fids], p[:, parents] + np.einsum("nfik,fk->nfi", Rj, tree.frame_p[fids])
    tree, bR, bp, qT = _prepare(robot, base, q)
    R, p = joint_poses(tree, bR, bp, qT, tree.closure(parents))
    Rf, pf = frames_from_joints(tree, R, p, fids)
    return np.moveaxis(Rf, -1, 0), np.moveaxis(pf, -1, 0)


def body_coms(robot: Robot, base: np.ndarray, q: np.ndarray) -> np.ndarray:
    """World centre of mass of every body ``(N, B, 3)`` [m] (body 0, the universe, has no mass)."""
    tree, bR, bp, qT = _prepare(robot, base, q)
    R, p = joint_poses(tree, bR, bp, qT)
    return np.moveaxis(coms(tree, R, p), -1, 0)


def center_of_mass(robot: Robot, base: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Centre of mass of the whole robot ``(N, 3)`` [m], world frame (pinocchio's ``centerOfMass``)."""
    tree, bR, bp, qT = _prepare(robot, base, q)
    R, p = joint_poses(tree, bR, bp, qT)
    return total_com(tree, R, p).T
