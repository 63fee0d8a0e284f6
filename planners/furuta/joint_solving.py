"""From the Furuta pendulum models' link angles to a robot's joints and waist pose (docs/planner-math.md §B1).

The four Furuta strategies describe the walk by the angles of a few links:

* **sagittal** (Furuta Fig. 8, the 5-link model): ``θ = (θ1 … θ5)`` in the
  convention of docs/planner-math.md §B1 — θ1, θ2, θ3 are the leans of the
  upward link vectors (support ankle→knee, knee→hip, hip→trunk) from the
  vertical, positive forward; θ4, θ5 the angles of the downward swing-leg
  vectors (hip→knee, knee→ankle) from the downward vertical, positive when
  the distal end is forward.  In absolute rotations about the world +y axis
  (``ϑ``, what pinocchio's ``JointModelRY`` measures) ``ϑ = (θ1, θ2, θ3, −θ4, −θ5)``.
* **lateral** (Furuta Figs. 10, 12): the roll of each leg line about the
  foot's x axis and the roll of the pelvis, in world terms (positive = a
  rotation about +x, which tilts an upward vector towards −y).

With the project's joint conventions (yaw +z, roll +x, pitch +y, positive
knee = flexion, zero pose = standing straight) the joints follow directly,
for a trunk pitch θ3 and sole pitches ``p`` (0 = flat):

    support leg:  hip pitch = θ2 − θ3,  knee = θ1 − θ2,  ankle pitch = p_s − θ1,
                  hip roll = ρ_s − β,   ankle roll = −ρ_s
    swing leg:    hip pitch = −θ4 − θ3, knee = θ4 − θ5,  ankle pitch = p_w + θ5,
                  hip roll = ρ_w − β,   ankle roll = −ρ_w
    hip yaw:      (foot yaw − pelvis yaw)

(ρ leg rolls, β pelvis roll).  The waist pose then follows from the support
sole, which stays where it is on the floor:
``T_world_waist = T_world_sole · T_waist_sole(q)⁻¹`` with ``T_waist_sole``
from forward kinematics (:func:`robots.kinematics.frame_poses`), so the
multi-body ZMP and every metric come from the same robots code as for the
other planners.  In double support both soles are fixed and the legs come
from inverse kinematics (:func:`robots.ik.whole_body_ik`) for a given waist
pose — the closed-chain constraint of Furuta Sec. 3.6.

:func:`joint_link_angles` reads the link angles back from the joints (and
:func:`planners.furuta.leg_geometry.support_link_angles` from the waist, in
closed form); :func:`waist_exit` gives the waist's state as a single
support ends, what the double support after it starts from.

Lengths [m], angles [rad], arrays batched over N frames.
"""
from __future__ import annotations

import threading
from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin

from gait_designer.planners.errors import InfeasiblePlanError
from gait_designer.planners.furuta.leg_geometry import SIDES, LegLayout, leg_layout, other, side_sign
from gait_designer.robots.ik import whole_body_ik
from gait_designer.robots.kinematics import frame_poses
from gait_designer.robots.rotations import base_pose, matrix_yaw, yaw_matrix

if TYPE_CHECKING:
    from gait_designer.robots import Robot


def _column(n: int, value: Any) -> np.ndarray:
    """``value`` (None: 0, a scalar or an ``(n,)`` array) as a float column of ``n`` frames."""
    a = np.asarray(0.0 if value is None else value, dtype=float)
    return np.broadcast_to(a, (n,)).astype(float)


def single_support_joints(robot: Robot, support: str, theta: np.ndarray, *, roll_support: Any = None,
                          roll_swing: Any = None, pelvis_roll: Any = None, pelvis_yaw: Any = None,
                          support_yaw: Any = None, swing_yaw: Any = None, support_pitch: Any = None,
                          swing_pitch: Any = None, q_rest: np.ndarray | None = None) -> np.ndarray:
    """Joint angles ``(N, J)`` from the link angles (module docstring).

    ``theta (N, 5)`` sagittal link angles [rad]; the optional ``(N,)`` (or
    scalar) arguments are the leg rolls ``roll_support``/``roll_swing``, the
    pelvis roll, the yaws of the pelvis and of both soles, and the sole
    pitches (positive = heel up).  Joints outside the legs keep ``q_rest`` (default: the robot's hold pose).
    """
    th = np.asarray(theta, dtype=float)
    n = th.shape[0]
    rest = robot.hold_q if q_rest is None else np.asarray(q_rest, dtype=float)
    q = np.tile(rest, (n, 1))
    sup, sw = leg_layout(robot, support), leg_layout(robot, other(support))
    beta = _column(n, pelvis_roll)
    rs, rw = _column(n, roll_support), _column(n, roll_swing)
    ps, pw = _column(n, support_pitch), _column(n, swing_pitch)
    t1, t2, t3, t4, t5 = th.T
    c = sup.columns
    q[:, c["hip_pitch"]] = t2 - t3
    q[:, c["knee"]] = t1 - t2
    q[:, c["ankle_pitch"]] = ps - t1
    q[:, c["hip_roll"]] = rs - beta
    q[:, c["ankle_roll"]] = -rs
    c = sw.columns
    q[:, c["hip_pitch"]] = -t4 - t3
    q[:, c["knee"]] = t4 - t5
    q[:, c["ankle_pitch"]] = pw + t5
    q[:, c["hip_roll"]] = rw - beta
    q[:, c["ankle_roll"]] = -rw
    yaw_p = _column(n, pelvis_yaw)
    for layout, yaw in ((sup, support_yaw), (sw, swing_yaw)):
        rel = _column(n, yaw) - yaw_p
        if "hip_yaw" in layout.columns:
            q[:, layout.columns["hip_yaw"]] = rel
        elif np.any(np.abs(rel) > 1e-9):
            raise InfeasiblePlanError(f"robot '{robot.name}' has no hip yaw joint: it cannot turn; set turn=0")
    return q


def sole_pose(x: np.ndarray, y: np.ndarray, yaw: np.ndarray, pitch: np.ndarray | None = None,
              toe: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """World pose ``(R (N,3,3), p (N,3))`` of a sole whose flat footprint has centre ``x, y`` and ``yaw``.

    A positive ``pitch`` [rad] rotates the sole about its toe edge, ``toe``
    [m] ahead of the centre (heel up, the toe edge stays on the floor).
    """
    x, y, yaw = (np.asarray(v, dtype=float) for v in (x, y, yaw))
    n = x.shape[0]
    Rz = yaw_matrix(yaw)
    p = np.column_stack([x, y, np.zeros(n)])
    if pitch is None:
        return Rz, p
    b = np.asarray(pitch, dtype=float)
    cb, sb = np.cos(b), np.sin(b)
    Ry = np.zeros((n, 3, 3))
    Ry[:, 0, 0], Ry[:, 0, 2], Ry[:, 1, 1], Ry[:, 2, 0], Ry[:, 2, 2] = cb, sb, 1.0, -sb, cb
    R = Rz @ Ry
    toe_point = p + Rz[:, :, 0] * toe
    return R, toe_point - R[:, :, 0] * toe


def sole_in_waist(robot: Robot, side: str, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Pose ``(R (N,3,3), p (N,3))`` of ``side``'s sole frame in the waist frame for joints ``q (N, J)``.

    Batched forward kinematics (:func:`robots.kinematics.frame_poses`); a few
    frames go through pinocchio one by one, which is quicker for them.
    """
    q = np.asarray(q, dtype=float)
    n = q.shape[0]
    fid = leg_layout(robot, side).sole_frame_id
    if n > 8:
        R, p = frame_poses(robot, [fid], base_pose(np.zeros((n, 3))), q)
        return R[:, 0], p[:, 0]
    model, data = robot.model, _pin_data(robot.model)
    R, p = np.empty((n, 3, 3)), np.empty((n, 3))
    cfg = np.zeros(7 + q.shape[1])
    cfg[6] = 1.0
    for i in range(n):
        cfg[7:] = q[i]
        pin.framesForwardKinematics(model, data, cfg)
        R[i], p[i] = data.oMf[fid].rotation, data.oMf[fid].translation
    return R, p


_LOCAL = threading.local()


def _pin_data(model: pin.Model) -> pin.Data:
    """A pinocchio workspace for ``model``, one per thread."""
    cache = getattr(_LOCAL, "data", None)
    if cache is None:
        cache = _LOCAL.data = {}
    entry = cache.get(id(model))
    if entry is None or entry[0] is not model:
        if len(cache) > 16:
            cache.clear()
        entry = cache[id(model)] = (model, model.createData())
    return entry[1]


def base_on_support(robot: Robot, q: np.ndarray, support: str, sole_R: np.ndarray, sole_p: np.ndarray) -> np.ndarray:
    """Waist poses ``(N, 7)`` that keep the ``support`` sole at ``(sole_R, sole_p)`` for joints ``q (N, J)``."""
    R_b, p_b = waist_from_sole(sole_R, sole_p, *sole_in_waist(robot, support, q))
    return base_pose(p_b, rotation=R_b)


def waist_from_sole(sole_R: np.ndarray, sole_p: np.ndarray, R_ws: np.ndarray,
                    p_ws: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Waist rotations ``(N,3,3)`` and positions ``(N,3)`` that put a sole whose pose in the waist frame is
    ``(R_ws, p_ws)`` at ``(sole_R, sole_p)`` in the world: ``T_world_waist = T_world_sole · T_waist_sole⁻¹``."""
    R_b = sole_R @ np.transpose(R_ws, (0, 2, 1))
    return R_b, sole_p - np.einsum("nij,nj->ni", R_b, p_ws)


def both_soles_ik(robot: Robot, base: np.ndarray, soles: dict[str, tuple[np.ndarray, np.ndarray]],
                  q_rest: np.ndarray | None = None) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """:func:`robots.ik.whole_body_ik` for a waist trajectory ``base (N, 7)`` with both soles at
    ``soles[side] = (R (N,3,3), p (N,3))``: the joints and each leg's shortfall ``(N,)`` [m]."""
    feet = {s: np.column_stack([p, matrix_yaw(R)]) for s, (R, p) in soles.items()}
    return whole_body_ik(robot, base, feet, q_rest=q_rest, sole_rot={s: R for s, (R, _) in soles.items()})


def double_support_joints(robot: Robot, base: np.ndarray, soles: dict[str, tuple[np.ndarray, np.ndarray]],
                          q_rest: np.ndarray | None = None) -> tuple[np.ndarray, float]:
    """Leg joints ``(N, J)`` for a waist trajectory with both soles fixed (closed chain, Sec. 3.6).

    ``soles[side] = (R (N,3,3), p (N,3))``.  Returns ``q`` and the largest
    shortfall [m] of the legs (0 when every pose is reachable).
    """
    q, short = both_soles_ik(robot, base, soles, q_rest)
    worst = max(float(np.max(v)) if v.size else 0.0 for v in short.values())
    return q, worst


def soles_from_motion(robot: Robot, base: np.ndarray, q: np.ndarray) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """World poses of both soles ``side → (R (N,3,3), p (N,3))`` by forward kinematics."""
    fids = [leg_layout(robot, s).sole_frame_id for s in SIDES]
    R, p = frame_poses(robot, fids, base, q)
    return {s: (R[:, i], p[:, i]) for i, s in enumerate(SIDES)}


def joint_link_angles(layout: LegLayout, side: str, q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(θ1, θ2, φ1) of a flat-footed leg below an upright waist, read from its joints ``q (M, J)``."""
    c = layout.columns
    return -q[:, c["ankle_pitch"]], q[:, c["hip_pitch"]], side_sign(side) * -q[:, c["ankle_roll"]]


def waist_exit(robot: Robot, q2: np.ndarray, support: str, sole: tuple[np.ndarray, np.ndarray],
               dt_fd: float) -> tuple[np.ndarray, np.ndarray]:
    """Waist position and velocity as a single support ends, from its last two frames ``q2 (2, J)``
    ``dt_fd`` [s] apart with the support sole at ``sole`` (one-sided difference; as :func:`base_on_support`)."""
    _, p = waist_from_sole(sole[0], sole[1], *sole_in_waist(robot, support, q2))
    return p[-1].copy(), (p[-1] - p[-2]) / dt_fd


def leg_columns(robot: Robot, side: str) -> list[int]:
    """Columns of ``side``'s leg joints in ``robot.joint_names``, in :func:`robots.ik.leg_ik` order (hip to ankle)."""
    return [robot.joint_names.index(j) for j in robot.legs[side].joints]
