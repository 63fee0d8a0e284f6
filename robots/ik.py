"""Inverse kinematics of the legs, of the whole body and of the centre of mass.

Leg IK (:func:`leg_ik`) puts a sole frame at a target pose, for all frames
at once.  Two solvers (``robots._kernels.leg_analytic``, ``.leg_numeric``),
chosen per leg automatically (:func:`leg_geometry`):

* **analytic**, for 6-joint legs whose first three axes meet in one point
  (the hip centre H) and whose last two axes meet in one point (the ankle
  centre A).  With the product-of-exponentials form of the leg,
  ``M_sole(q) = e^{ξ1 q1} ... e^{ξ6 q6} M_sole(0)`` (axes and points read
  from the pinocchio joint placements at the zero pose), the knee angle
  follows from the hip–ankle distance (the cosine rule, Kurazume Eq. 20, in
  its general form with the thigh and shank measured from the knee axis),
  the ankle pair from the direction of the hip seen from the foot, and the
  hip triple from the remaining rotation.  When the hip–ankle distance
  exceeds the stretched leg, the knee is set straight (Eq. 21, q_knee = 0)
  and the leg points at the target; the distance still missing is reported
  as the shortfall.  Angles are never NaN.
* **numeric**, for any other leg (5 joints, offset axes, other layouts):
  damped least squares (Levenberg–Marquardt with the error-dependent damping
  of Sugihara 2011) on the sole frame's Jacobian, all frames in one batch.
  The knee is kept on its flexion side, so an unreachable target gives the
  stretched knee too.

The analytic solver is checked against forward kinematics on random
configurations when a leg is first used; a leg that fails the check takes
the numeric path.

Units: positions [m], angles [rad].  ``base (N, 7)`` = x y z qw qx qy qz.
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from gait_designer.robots._kernels import compiled
from gait_designer.robots._kernels import stacked as bt
from gait_designer.robots._kernels.forward import joint_poses, quat_matrix, total_com
from gait_designer.robots._kernels.leg_geometry import LegGeometry, leg_geometry, leg_of
from gait_designer.robots._kernels.leg_numeric import solve_leg, solve_legs
from gait_designer.robots._kernels.tree import KinematicTree, check_frame_rows, check_inputs, kinematic_tree
from gait_designer.robots.errors import KinematicsError
from gait_designer.robots.model import Robot
from gait_designer.robots.rotations import matrix_to_quat, yaw_matrix

__all__ = ["LegGeometry", "LegIK", "com_ik", "leg_geometry", "leg_ik", "whole_body_ik"]


@dataclass(frozen=True)
class LegIK:
    """Result of :func:`leg_ik`.

    ``q (N, n)``: leg joint angles [rad] in ``leg.joints`` order (hip to ankle);
    ``shortfall (N,)``: how far [m] the target lies beyond the leg's reach,
    0 where it is reached.
    """

    q: np.ndarray
    shortfall: np.ndarray


def _frames(base: np.ndarray) -> int:
    b = np.asarray(base)
    if b.ndim != 2 or b.shape[1] != 7:
        raise KinematicsError(f"base must have shape (N, 7) = x y z qw qx qy qz, got {b.shape}")
    return b.shape[0]


def _rest(tree: KinematicTree, q_rest: np.ndarray | None, robot: Robot | None = None) -> np.ndarray:
    """``q_rest`` checked; when None the robot's hold pose (``Robot.hold_q``: its ``[hold]``, else 0)."""
    if q_rest is None:
        hold = getattr(robot, "hold_q", None)
        return np.zeros(tree.nq_joints) if hold is None else np.asarray(hold, dtype=float)
    r = np.asarray(q_rest, dtype=float)
    if r.shape != (tree.nq_joints,) or not np.all(np.isfinite(r)):
        raise KinematicsError(f"q_rest must be {tree.nq_joints} finite joint angles in robot.joint_names order, "
                              f"got shape {r.shape}")
    return r


def _target(name: str, n: int, pos: np.ndarray, rot: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
    p = np.asarray(pos, dtype=float)
    if p.shape != (n, 3) or not np.all(np.isfinite(p)):
        raise KinematicsError(f"{name} position must be finite with shape ({n}, 3), got {p.shape}")
    if rot is None:
        R = np.broadcast_to(np.eye(3)[:, :, None], (3, 3, n))
    else:
        r = np.asarray(rot, dtype=float)
        if r.shape != (n, 3, 3) or not np.all(np.isfinite(r)):
            raise KinematicsError(f"{name} rotation must be finite with shape ({n}, 3, 3), got {r.shape}")
        R = np.moveaxis(r, 0, -1)
    return np.ascontiguousarray(R), np.ascontiguousarray(p.T)


def leg_ik(robot: Robot, side: str, base: np.ndarray, sole_pos: np.ndarray, sole_rot: np.ndarray | None = None,
           *, q_rest: np.ndarray | None = None, q_init: np.ndarray | None = None, max_iter: int = 80) -> LegIK:
    """Joint angles that put the ``side`` sole frame at ``sole_pos (N, 3)`` [m], ``sole_rot (N, 3, 3)``.

    ``sole_rot`` None means a flat sole with yaw 0.  ``base (N, 7)`` is the
    waist pose.  Joints between the waist and the hip (if any) are held at
    ``q_rest (J,)`` (default zeros).  ``q_init (N, n)`` is an optional start
    for the numeric solver (ignored by the analytic one).  ``max_iter`` (≥ 1)
    bounds the numeric solver's steps per frame; a frame still moving then
    reports what it still misses as its shortfall.  Analytic or numeric
    path: see the module docstring; Kurazume Eqs. 20–21 for the knee.
    """
    tree = kinematic_tree(robot)
    geo = leg_geometry(robot, side)
    n = _frames(base)
    rest = _rest(tree, q_rest, robot)
    b, _ = check_inputs(tree, base, np.broadcast_to(rest, (n, rest.size)))
    R_t, p_t = _target(f"{side} sole", n, sole_pos, sole_rot)
    base_R, base_p = quat_matrix(b[:, 3:7]), np.ascontiguousarray(b[:, :3].T)
    qT = np.ascontiguousarray(np.broadcast_to(rest[:, None], (rest.size, n)))
    q0 = check_frame_rows("q_init", q_init, n, len(geo.columns))
    if isinstance(max_iter, bool) or not isinstance(max_iter, (int, np.integer)) or max_iter < 1:
        raise KinematicsError(f"max_iter must be a whole number of solver steps ≥ 1, got {max_iter!r}")
    q, short = solve_leg(geo, tree, base_R, base_p, qT, R_t, p_t, q0, int(max_iter))
    return LegIK(q=np.ascontiguousarray(q.T), shortfall=short)


def _feet_targets(robot: Robot, n: int, feet: Mapping[str, np.ndarray],
                  sole_rot: Mapping[str, np.ndarray] | None) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    if not isinstance(feet, Mapping) or not feet:
        raise KinematicsError("feet must map 'left' and/or 'right' to (N, 4) arrays of x y z yaw")
    out = {}
    for side, arr in feet.items():
        leg_of(robot, side)
        f = np.asarray(arr, dtype=float)
        if f.shape != (n, 4) or not np.all(np.isfinite(f)):
            raise KinematicsError(f"feet['{side}'] must be finite with shape ({n}, 4) = x y z yaw, got {f.shape}")
        rot = None if sole_rot is None else sole_rot.get(side)
        out[side] = _target(f"{side} sole", n, f[:, :3], yaw_matrix(f[:, 3]) if rot is None else rot)
    return out


def whole_body_ik(robot: Robot, base: np.ndarray, feet: Mapping[str, np.ndarray], q_rest: np.ndarray | None = None,
                  sole_rot: Mapping[str, np.ndarray] | None = None, *,
                  q_init: np.ndarray | None = None) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Joint angles ``q (N, J)`` for a waist trajectory ``base (N, 7)`` and sole targets.

    ``feet[side] (N, 4)`` = sole-centre x y z [m] and yaw [rad]; the sole is
    flat with that yaw unless ``sole_rot[side] (N, 3, 3)`` is given.  Joints
    outside the legs in ``feet`` are held at ``q_rest (J,)`` (default zeros).
    ``q_init (N, J)``, e.g. the previous solution of an iteration, starts the
    numeric leg solver (legs without the analytic form only).
    Returns ``q`` and the shortfall ``(N,)`` [m] of each leg.
    """
    tree = kinematic_tree(robot)
    n = _frames(base)
    rest = _rest(tree, q_rest, robot)
    b, _ = check_inputs(tree, base, np.broadcast_to(rest, (n, rest.size)))
    targets = _feet_targets(robot, n, feet, sole_rot)
    q0 = check_frame_rows("q_init", q_init, n, tree.nq_joints)
    qT, short = solve_legs(robot, tree, quat_matrix(b[:, 3:7]), np.ascontiguousarray(b[:, :3].T), rest, targets, q0)
    return np.ascontiguousarray(qT.T), short


def _mean_yaw(feet: Mapping[str, np.ndarray], n: int) -> np.ndarray:
    s = np.zeros(n)
    c = np.zeros(n)
    for f in feet.values():
        yaw = np.asarray(f, dtype=float)[:, 3]
        s += np.sin(yaw)
        c += np.cos(yaw)
    return np.arctan2(s, c)


def com_ik(robot: Robot, com: np.ndarray, feet: Mapping[str, np.ndarray], *, base_rot: np.ndarray | None = None,
           q_rest: np.ndarray | None = None, tol: float = 1e-7, max_iter: int = 20,
           sole_rot: Mapping[str, np.ndarray] | None = None) -> tuple[np.ndarray, np.ndarray, dict[str, np.ndarray]]:
    """Waist pose and joint angles whose multi-body centre of mass is ``com (N, 3)`` [m].

    Kurazume's step 2: from a COG trajectory to joints.  The waist keeps the
    orientation ``base_rot (N, 3, 3)`` (default: upright, facing the mean
    yaw of the feet) and moves; the legs follow by :func:`whole_body_ik`.
    Fixed-point iteration on the waist position,

        base <- base + B⁻¹ (com_target - com(base)),

    where ``B`` (3×3 per frame) estimates d com / d base: it starts as κ I,
    κ the share of the mass that moves with the waist when the feet stay put
    (B = I is the plain iteration), and is refined by Broyden updates, until
    ``max |com - com_target| < tol`` [m] or ``max_iter`` rounds.  A
    target beyond reach gives the stretched-knee pose and the legs' shortfall.
    Returns ``base (N, 7)``, ``q (N, J)``, ``shortfall`` per leg.
    """
    tree = kinematic_tree(robot)
    c_t = np.asarray(com, dtype=float)
    if c_t.ndim != 2 or c_t.shape[1] != 3 or not np.all(np.isfinite(c_t)):
        raise KinematicsError(f"com must be finite with shape (N, 3), got {c_t.shape}")
    n = c_t.shape[0]
    rest = _rest(tree, q_rest, robot)
    targets = _feet_targets(robot, n, feet, sole_rot)
    if base_rot is None:
        rot = yaw_matrix(_mean_yaw(feet, n))
    else:
        rot = np.asarray(base_rot, dtype=float)
        if rot.shape != (n, 3, 3) or not np.all(np.isfinite(rot)):
            raise KinematicsError(f"base_rot must be finite with shape ({n}, 3, 3), got {rot.shape}")
    base_R = np.ascontiguousarray(np.moveaxis(rot, 0, -1))
    cT = np.ascontiguousarray(c_t.T)
    # start: the waist where it sits relative to the COM in the zero pose
    offset = _zero_pose_com_offset(tree, rest)
    bp = cT - bt.mv(base_R, np.broadcast_to(offset[:, None], cT.shape))
    # B (n, 3, 3) estimates d com / d base per frame; it starts as the share of the mass that rides on the
    # waist when the feet stay put (the legs' mass counted half) and is refined by Broyden updates
    leg_mass = sum(tree.mass[b] for side in targets for b in tree.subtree(leg_geometry(robot, side).joint_ids[0]))
    kappa = max(0.2, 1.0 - 0.5 * leg_mass / tree.total_mass)
    B = np.broadcast_to(kappa * np.eye(3), (n, 3, 3)).copy()
    prev_b = prev_c = None
    q_prev = None
    qT, short = None, {}
    for _ in range(max(1, int(max_iter))):
        qT, short = solve_legs(robot, tree, base_R, bp, rest, targets, q_prev)
        q_prev = qT
        c = _com(tree, base_R, bp, qT)
        err = cT - c
        if np.abs(err).max() < tol:
            break
        if prev_b is not None:
            db = (bp - prev_b).T                                  # (n, 3)
            dc = (c - prev_c).T
            nn = np.einsum("ni,ni->n", db, db)
            ok = nn > 1e-24
            resid = dc - np.einsum("nij,nj->ni", B, db)
            B[ok] += resid[ok, :, None] * db[ok, None, :] / nn[ok, None, None]
        prev_b, prev_c = bp, c
        try:
            step = np.linalg.solve(B, err.T[:, :, None])[..., 0].T
        except np.linalg.LinAlgError:
            step = err / kappa
        bad = ~np.all(np.isfinite(step), axis=0) | (np.abs(step).max(axis=0) > 5.0 * np.abs(err).max(axis=0) / 0.2)
        if np.any(bad):  # a degenerate estimate: plain step for these frames, and start their estimate afresh
            step[:, bad] = err[:, bad] / kappa
            B[bad] = kappa * np.eye(3)
        bp = bp + step
    base = np.empty((n, 7))
    base[:, :3] = bp.T
    base[:, 3:] = matrix_to_quat(rot)
    return base, np.ascontiguousarray(qT.T), short


def _com(tree: KinematicTree, base_R: np.ndarray, base_p: np.ndarray, qT: np.ndarray) -> np.ndarray:
    """The centre of mass ``(3, N)`` of frames-last poses (compiled when the kernels are loaded)."""
    if compiled.enabled():
        from gait_designer.robots._kernels import compiled_zmp

        return compiled_zmp.total_com(compiled_zmp.tree_arrays(tree), base_R, base_p, qT)
    R, p = joint_poses(tree, base_R, base_p, qT)
    return total_com(tree, R, p)


def _zero_pose_com_offset(tree: KinematicTree, rest: np.ndarray) -> np.ndarray:
    """COM minus waist position (waist frame) with the joints at ``rest``."""
    R, p = joint_poses(tree, np.eye(3)[:, :, None].copy(), np.zeros((3, 1)), rest[:, None].copy())
    return total_com(tree, R, p)[:, 0]
