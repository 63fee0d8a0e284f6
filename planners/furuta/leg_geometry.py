"""The legs of a robot as the Furuta pendulum models see them, and the geometry of a standing leg.

The Furuta strategies describe a leg by the angles of its links (the
convention of docs/planner-math.md §B1, :mod:`planners.furuta.joint_solving`):
θ1, θ2 the leans of the shank and the thigh from the vertical, positive
forward, and the leg's roll ρ about the foot's x axis.  :class:`LegLayout`
holds what those models need of a leg — its joints' columns, the pitch
joints' origins, the thigh and shank lengths — read once from the robot's
zero pose (:func:`leg_layout`, which also checks the joint conventions the
models rely on).

With a leg as its ankle→hip line (lean ψ, length from the cosine rule) and
its knee: :func:`inner_angle`, :func:`hip_distance`, :func:`support_angles`
(a support leg with its hip at a given place), :func:`crouch_angles` (the hip
above the ankle); :func:`turn_leg` and :func:`swing_in_own_frame` re-express a
leg in a frame turned about the vertical (the swing leg of a turning walk
keeps the models' posture in the world); :func:`support_link_angles` reads a
standing leg's link angles from the waist in closed form; :func:`hovering_swing`
re-times the swing ankle's forward travel, keeping its height.

Lengths [m], angles [rad], arrays batched over N frames.
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin

from gait_designer.planners.errors import InfeasiblePlanError

if TYPE_CHECKING:
    from gait_designer.robots import Robot

SIDES = ("left", "right")


def other(side: str) -> str:
    """The other leg."""
    return "right" if side == "left" else "left"


def side_sign(side: str) -> float:
    """+1 for the left leg (at +y), −1 for the right."""
    return 1.0 if side == "left" else -1.0


@dataclass(frozen=True)
class LegLayout:
    """One leg of a robot as the pendulum models see it.

    ``columns`` maps a role (``hip_yaw`` — absent on 5-joint legs —,
    ``hip_roll``, ``hip_pitch``, ``knee``, ``ankle_pitch``, ``ankle_roll``) to
    the joint's column in ``robot.joint_names``; ``ids`` to its pinocchio
    joint id.  At the zero pose: ``hip``, ``knee``, ``ankle`` are the pitch
    joint origins and ``sole`` the sole centre (waist at the origin) [m];
    ``thigh`` and ``shank`` the hip–knee and knee–ankle distances [m];
    ``ankle_height`` the height of the ankle over the sole [m];
    ``hip_roll_point`` and ``ankle_roll_point`` the origins of the two roll
    joints at the zero pose [m] (points of their axes).
    """

    side: str
    columns: dict[str, int]
    ids: dict[str, int]
    sole_frame_id: int
    hip: np.ndarray
    knee: np.ndarray
    ankle: np.ndarray
    sole: np.ndarray
    thigh: float
    shank: float
    ankle_height: float
    hip_roll_point: np.ndarray
    ankle_roll_point: np.ndarray

    @property
    def length(self) -> float:
        """Hip-pitch axis to ankle-pitch axis with the leg stretched [m]."""
        return self.thigh + self.shank


_ROLES_6 = ("hip_yaw", "hip_roll", "hip_pitch", "knee", "ankle_pitch", "ankle_roll")
_ROLES_5 = ("hip_roll", "hip_pitch", "knee", "ankle_pitch", "ankle_roll")
_ROLE_AXIS = {"hip_yaw": 2, "hip_roll": 0, "hip_pitch": 1, "knee": 1, "ankle_pitch": 1, "ankle_roll": 0}


def leg_layout(robot: Robot, side: str) -> LegLayout:
    """The :class:`LegLayout` of ``robot``'s ``side`` leg (cached per model).

    Raises :class:`InfeasiblePlanError` when the leg does not follow the
    conventions the pendulum models rely on (joint order, axes along world
    x/y/z at the zero pose, hip, knee and ankle pitch axes one above the other).
    """
    return _layouts(robot.model, tuple((s, tuple(robot.legs[s].joints), robot.legs[s].frame_id) for s in SIDES),
                    robot.joint_names, robot.name)[side]


@functools.lru_cache(maxsize=32)
def _layouts(model: pin.Model, legs: tuple, joint_names: tuple[str, ...], name: str) -> dict[str, LegLayout]:
    """Both legs' :class:`LegLayout` from the model's zero pose (``legs``: side, joint names, sole frame id)."""
    data = model.createData()
    pin.framesForwardKinematics(model, data, pin.neutral(model))
    out = {}
    for side, joints, fid in legs:
        roles = _ROLES_6 if len(joints) == 6 else _ROLES_5
        columns, ids = {}, {}
        for role, joint in zip(roles, joints):
            jid = model.getJointId(joint)
            jm = model.joints[jid]
            jd = jm.createData()
            jm.calc(jd, np.zeros(1))
            axis_local = np.asarray(jd.S, dtype=float).reshape(6)[3:]
            axis = data.oMi[jid].rotation @ axis_local
            k = _ROLE_AXIS[role]
            if abs(abs(axis[k]) - 1.0) > 1e-6 or axis[k] < 0:
                raise InfeasiblePlanError(
                    f"robot '{name}': joint '{joint}' ({role}) must turn about +{'xyz'[k]} at the zero pose "
                    "for the Furuta planners (yaw +z, roll +x, pitch +y)")
            columns[role] = joint_names.index(joint)
            ids[role] = jid
        hip = np.array(data.oMi[ids["hip_pitch"]].translation)
        knee = np.array(data.oMi[ids["knee"]].translation)
        ankle = np.array(data.oMi[ids["ankle_pitch"]].translation)
        sole = np.array(data.oMf[fid].translation)
        for a, b in ((hip, knee), (knee, ankle), (ankle, sole)):
            if abs(a[0] - b[0]) > 1e-6 or abs(a[1] - b[1]) > 1e-6:
                raise InfeasiblePlanError(f"robot '{name}': the {side} hip, knee, ankle and sole must lie on one "
                                          "vertical line at the zero pose for the Furuta planners")
        out[side] = LegLayout(side=side, columns=columns, ids=ids, sole_frame_id=int(fid), hip=hip, knee=knee,
                              ankle=ankle, sole=sole, thigh=float(hip[2] - knee[2]), shank=float(knee[2] - ankle[2]),
                              ankle_height=float(ankle[2] - sole[2]),
                              hip_roll_point=np.array(data.oMi[ids["hip_roll"]].translation),
                              ankle_roll_point=np.array(data.oMi[ids["ankle_roll"]].translation))
    return out


def inner_angle(layout: LegLayout, knee: np.ndarray) -> np.ndarray:
    """Angle [rad] between the shank and the ankle→hip line of a leg whose knee is flexed by ``knee`` [rad].

    With it a leg is its line (lean ψ of the ankle→hip line) and its knee:
    θ1 = ψ + inner(knee), θ2 = θ1 − knee.
    """
    knee = np.asarray(knee, dtype=float)
    return np.arctan2(layout.thigh * np.sin(knee), layout.shank + layout.thigh * np.cos(knee))


def hip_distance(layout: LegLayout, knee: np.ndarray) -> np.ndarray:
    """Ankle–hip distance [m] of a leg with the knee flexed by ``knee`` [rad] (cosine rule)."""
    knee = np.asarray(knee, dtype=float)
    return np.sqrt(layout.thigh ** 2 + layout.shank ** 2 + 2 * layout.thigh * layout.shank * np.cos(knee))


def support_angles(layout: LegLayout, hip_x: float, knee: float) -> tuple[float, float]:
    """(θ1, θ2) [rad] of a support leg whose hip is ``hip_x`` [m] ahead of the ankle, its knee flexed by ``knee``."""
    d = float(hip_distance(layout, knee))
    if abs(hip_x) >= d:
        raise InfeasiblePlanError("the crouched landing posture is out of reach; lower knee_bend or the step")
    th1 = math.atan2(hip_x, math.sqrt(d * d - hip_x * hip_x)) + float(inner_angle(layout, knee))
    return th1, th1 - knee


def crouch_angles(layout: LegLayout, knee: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(θ1, θ2) of a leg flexed by ``knee`` [rad] with the ankle right below the hip."""
    th1 = inner_angle(layout, knee)
    return th1, th1 - np.asarray(knee, dtype=float)


def turn_leg(layout: LegLayout, th1: np.ndarray, th2: np.ndarray, roll: np.ndarray,
             delta: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A leg given by its shank and thigh angles θ1, θ2 (the support-leg convention of
    docs/planner-math.md §B1) and its roll ρ in one frame, seen from a frame turned by ``delta`` [rad] about
    the vertical: (θ1', θ2', ρ'), its knee kept.

    The ankle→hip line (length and lean from :func:`hip_distance`,
    :func:`inner_angle`) is the vector (x, −w sin ρ, w cos ρ); turned into
    the other frame it gives the new roll and lean.  The Furuta models live
    in the support foot's frame; with it a leg whose foot has another heading
    (the swing leg of a turning walk) keeps the models' posture in the world.
    """
    th1, th2, roll, delta = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (th1, th2, roll, delta)))
    knee = th1 - th2
    inner = inner_angle(layout, knee)
    line = th1 - inner
    d = hip_distance(layout, knee)
    x, w = d * np.sin(line), d * np.cos(line)
    y, z = -w * np.sin(roll), w * np.cos(roll)
    c, s = np.cos(delta), np.sin(delta)
    x, y = c * x + s * y, -s * x + c * y
    t1 = np.arctan2(x, np.hypot(y, z)) + inner
    return t1, t1 - knee, np.arctan2(-y, z)


def swing_in_own_frame(layout: LegLayout, theta: np.ndarray, roll: np.ndarray,
                       delta: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(θ4, θ5, ρ) of the swing leg, given in the support foot's frame by ``theta (N, 5)`` and ``roll``, in its own
    foot's frame turned by ``delta`` [rad] (:func:`turn_leg` with θ1 = −θ5, θ2 = −θ4)."""
    a, b, r = turn_leg(layout, -theta[:, 4], -theta[:, 3], roll, delta)
    return -b, -a, r


def support_link_angles(robot: Robot, side: str, waist: np.ndarray, waist_yaw: Any, sole_xy: np.ndarray,
                        sole_yaw: float) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """(θ1, θ2, φ1) ``(M,)`` of ``side``'s leg standing flat on ``sole_xy`` [m] with yaw ``sole_yaw`` [rad]
    below an upright waist at ``waist (M, 3)`` [m] with yaw ``waist_yaw`` [rad] (scalar or (M,)) — the
    inverse of :func:`planners.furuta.joint_solving.single_support_joints` in closed form.

    Between its two roll joints a leg is a planar chain (hip pitch, knee,
    ankle pitch) in the plane that contains both roll axes, so the leg's roll
    is the direction of the hip-roll point seen from the ankle-roll point
    across the foot, and θ1, θ2 follow from the hip–ankle vector in that
    plane by the cosine rule.  Returns None for a leg whose roll joints do
    not lie on its vertical line (the caller then uses inverse kinematics).
    """
    lay = leg_layout(robot, side)
    if (np.abs(lay.hip_roll_point[:2] - lay.hip[:2]).max() > 1e-9
            or np.abs(lay.ankle_roll_point[:2] - lay.ankle[:2]).max() > 1e-9):
        return None
    b = np.asarray(waist, dtype=float)
    cw, sw = np.cos(waist_yaw), np.sin(waist_yaw)
    hx, hy, hz = lay.hip_roll_point
    hip = np.column_stack([b[:, 0] + cw * hx - sw * hy, b[:, 1] + sw * hx + cw * hy, b[:, 2] + hz])
    c, s = math.cos(sole_yaw), math.sin(sole_yaw)
    d = hip - np.array([sole_xy[0], sole_xy[1], lay.ankle_roll_point[2] - lay.sole[2]])
    dx, dy, dz = c * d[:, 0] + s * d[:, 1], -s * d[:, 0] + c * d[:, 1], d[:, 2]
    rho = np.arctan2(-dy, dz)
    offset = (lay.hip_roll_point[2] - lay.hip[2]) + (lay.ankle[2] - lay.ankle_roll_point[2])
    v_w = -np.sin(rho) * dy + np.cos(rho) * dz - offset
    line = np.arctan2(dx, v_w)
    dist2 = dx * dx + v_w * v_w
    cos_k = (dist2 - lay.thigh ** 2 - lay.shank ** 2) / (2.0 * lay.thigh * lay.shank)
    knee = np.arccos(np.clip(cos_k, -1.0, 1.0))
    th1 = line + inner_angle(lay, knee)
    return th1, th1 - knee, side_sign(side) * rho


def require_hip_yaw(robot: Robot, turn: float) -> None:
    """Raise :class:`InfeasiblePlanError` when ``turn`` [rad] ≠ 0 asks a robot without hip yaw joints to turn."""
    if turn and any("hip_yaw" not in leg_layout(robot, s).columns for s in SIDES):
        raise InfeasiblePlanError(f"robot '{robot.name}' has no hip yaw joints: it cannot turn; set turn=0")



def hovering_swing(sup: LegLayout, sw: LegLayout, theta: np.ndarray, s: np.ndarray, dwell: float) -> np.ndarray:
    """``theta (N, 5)`` with the swing leg (θ4, θ5) re-solved so that its ankle does not travel forward for the
    first and last ``dwell`` of the single support (it only rises and sinks there): its forward travel re-timed
    to the smoothstep 10u³ − 15u⁴ + 6u⁵ of u = (s − dwell)/(1 − 2 dwell) (no speed and no acceleration at either
    end), its height that of ``theta`` (the lift of Eq. 11).  ``s (N,)`` the phase t/T ∈ [0, 1] of each frame.

    With straight legs at the support exchange (Eq. 10) the swing sole can only rise as the fourth power of the
    time from lift-off (its height goes as the square of the knee flexion, Eq. 11's sin²), so with the paper's
    timing it travels the last fifth of its way a millimetre or two above the floor: a servo that gives way by
    that much scuffs it, and the foot lands early and short.  Hovering lands it where it was planned to.

    Geometry: the sagittal 5-link model (the hip above the support ankle by the shank and thigh vectors, the
    swing ankle below the hip by its thigh and shank vectors); the swing leg follows from the hip–ankle vector
    by the cosine rule, knee forward.  Near the ends the re-timed point can lie just beyond the stretched leg
    (by up to 0.8 % of its length on Mk.3): the leg then stays stretched and the ankle is that much higher
    (up to 1.4 mm, more clearance) and a fraction of a millimetre off its forward place.
    """
    t1, t2, t4, t5 = theta[:, 0], theta[:, 1], theta[:, 3], theta[:, 4]
    hip_x = sup.shank * np.sin(t1) + sup.thigh * np.sin(t2)
    hip_z = sup.shank * np.cos(t1) + sup.thigh * np.cos(t2)
    ankle_x = hip_x + sw.thigh * np.sin(t4) + sw.shank * np.sin(t5)
    ankle_z = hip_z - sw.thigh * np.cos(t4) - sw.shank * np.cos(t5)
    u = np.clip((np.asarray(s, dtype=float) - dwell) / (1.0 - 2.0 * dwell), 0.0, 1.0)
    x = ankle_x[0] + (ankle_x[-1] - ankle_x[0]) * u ** 3 * (10.0 - 15.0 * u + 6.0 * u * u)
    vx, vz = x - hip_x, ankle_z - hip_z
    r = np.minimum(np.hypot(vx, vz), (sw.thigh + sw.shank) * (1.0 - 1e-12))
    lean = np.arctan2(vx, -vz)
    at_hip = np.arccos(np.clip((sw.thigh ** 2 + r * r - sw.shank ** 2) / (2.0 * sw.thigh * r), -1.0, 1.0))
    at_ankle = np.arccos(np.clip((sw.shank ** 2 + r * r - sw.thigh ** 2) / (2.0 * sw.shank * r), -1.0, 1.0))
    out = np.array(theta, dtype=float, copy=True)
    out[:, 3], out[:, 4] = lean + at_hip, lean - at_ankle
    return out
