"""A robot.toml inferred from a URDF alone: what ``gait-designer robot init`` writes.

From the zero pose of the URDF (``robots.urdf_legs``: the legs, their
joints' roles and the feet) this module reads

* the **sole** of each foot: the lowest face of the foot's collision geometry
  (box, cylinder, sphere or mesh; the visual when there is no collision
  geometry) — the points within ``SOLE_FACE_TOLERANCE`` of its lowest point
  — as a rectangle along the world axes; its centre is the sole centre.  A
  frame of the URDF already there (within ``SOLE_FRAME_TOLERANCE``, level)
  is the sole frame; otherwise ``sole_xyz`` / ``sole_rpy`` place one in the
  foot link's frame (the loader adds it, CONTRACT "robot.toml");
* the **servo map** when a servo type is named: ids in chain order (left leg
  hip to ankle, right leg, then every other actuated joint in the model's
  order), direction 1, offset 0, limits from the URDF's ``<limit>`` (angle,
  velocity, effort = stall torque);
* published-style figures for ``[info]``: mass from the inertials, leg length
  (hip centre to sole), the DOF;
* the way the root link faces (:func:`root_yaw`, from the knees' flexion):
  when its x axis is not the robot's forward direction (iCub: backwards),
  ``[root] rpy`` turns it, and everything above is read in the walking frame.

``[stand] com_height`` is left out: the loader derives it
(``robots.stand``).  Joints outside the legs are held at zero by the
planners, or ``HOLD_CLEARANCE_DEG`` inside a URDF limit that zero lies on
(written to ``[hold]``).  Whatever cannot be decided raises
:class:`~gait_designer.robots.errors.RobotError` naming the joint or link
and the robot.toml key to write.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pinocchio as pin

from gait_designer.robots.errors import RobotError
from gait_designer.robots.model import SIDES
from gait_designer.robots.servos import SERVO_TYPES
from gait_designer.robots.urdf_legs import LegChain, ZeroPose, find_legs, zero_pose
from gait_designer.robots.urdf_model import pinocchio_model, root_rotation, turn_root

__all__ = ["InferredLeg", "InferredRobot", "folder_urdf", "infer_robot"]

SOLE_FACE_TOLERANCE = 1e-3    # [m] points this close to a foot's lowest point make its sole face
SOLE_FRAME_TOLERANCE = 2e-3   # [m] an existing frame this close to the sole centre, and level, is the sole frame
MIN_SOLE_SIZE = 0.01          # [m] a sole face narrower than this is no sole (a point or an edge)
HOLD_CLEARANCE_DEG = 5.0      # [deg] a joint outside the legs is held at least this far inside its URDF limits
FACING_SNAP_DEG = 5.0         # [deg] a root yaw this close to a multiple of 90° is taken as that multiple


@dataclass(frozen=True)
class InferredLeg:
    """A leg as robot.toml will state it: joints hip to ankle, their roles and axis signs, the sole frame
    (an existing frame, or the foot link with ``sole_xyz`` [m] / ``sole_rpy`` [rad] in its frame), the sole
    rectangle (length along x, width along y) [m] and its centre at the zero pose [m, world]."""

    side: str
    joints: tuple[str, ...]
    roles: tuple[str, ...]
    signs: tuple[int, ...]
    foot_link: str
    sole_frame: str
    sole_xyz: tuple[float, float, float] | None
    sole_rpy: tuple[float, float, float] | None
    sole_size: tuple[float, float]
    sole_centre: tuple[float, float, float]


@dataclass(frozen=True)
class InferredRobot:
    """Everything ``robot init`` writes (module docstring); ``held`` the actuated joints outside the legs,
    ``locked`` the URDF joints the loader locks at zero (not 1-DOF), ``servos`` joint → servo entry."""

    name: str
    urdf_path: Path
    legs: dict[str, InferredLeg]
    sole_length: float
    sole_width: float
    mass: float
    leg_length: float
    dof: int
    held: tuple[str, ...]
    locked: tuple[str, ...]
    servos: dict[str, dict[str, float | int | str]] = field(default_factory=dict)
    hold: dict[str, float] = field(default_factory=dict)
    root_yaw: float = 0.0


def _sole_face(zp: ZeroPose, chain: LegChain) -> tuple[np.ndarray, tuple[float, float]]:
    """Sole centre (3,) [m, world] and size (length, width) [m] of the foot of ``chain``."""
    pts = [zp.points[f] for f in chain.foot_frames if f in zp.points]
    foot = zp.model.frames[chain.foot_frames[0]].name if chain.foot_frames else zp.model.names[chain.joint_ids[-1]]
    if not pts:
        raise RobotError(f"link '{foot}' has no collision or visual geometry to read a sole from; give [sole] length "
                         f"and width and legs.{chain.side}.sole_frame in robot.toml")
    p = np.vstack(pts)
    face = p[p[:, 2] <= p[:, 2].min() + SOLE_FACE_TOLERANCE]
    lo, hi = face[:, :2].min(axis=0), face[:, :2].max(axis=0)
    size = hi - lo
    if size.min() < MIN_SOLE_SIZE:
        raise RobotError(f"the lowest face of link '{foot}' is {1000 * size[0]:.1f} × {1000 * size[1]:.1f} mm, no "
                         f"flat sole; give [sole] length and width and legs.{chain.side}.sole_frame in robot.toml")
    centre = np.r_[(lo + hi) / 2, p[:, 2].min()]
    return centre, (round(float(size[0]), 6), round(float(size[1]), 6))


def _sole_frame(zp: ZeroPose, chain: LegChain, centre: np.ndarray) -> tuple[str, tuple | None, tuple | None, str]:
    """(sole_frame, sole_xyz, sole_rpy, foot link): an existing level frame at the centre, else the foot link
    with the centre's placement in its frame."""
    model, data = zp.model, zp.data
    ankle = chain.joint_ids[-1]
    candidates = [fid for fid, frame in enumerate(model.frames)
                  if frame.parentJoint == ankle
                  and np.linalg.norm(data.oMf[fid].translation - centre) <= SOLE_FRAME_TOLERANCE
                  and np.allclose(data.oMf[fid].rotation, np.eye(3), atol=1e-6)]
    if candidates:    # a link (BODY frame) before a joint's frame, a name with "sole" first
        best = min(candidates, key=lambda f: (model.frames[f].type != pin.FrameType.BODY,
                                              "sole" not in model.frames[f].name.lower(), f))
        return model.frames[best].name, None, None, model.frames[best].name
    foot = chain.foot_frames[0] if chain.foot_frames else None
    if foot is None:
        raise RobotError(f"the {chain.side} ankle joint '{model.names[ankle]}' carries no link; "
                         f"give legs.{chain.side}.sole_frame in robot.toml")
    M = data.oMf[foot]
    local = M.actInv(pin.SE3(np.eye(3), centre))
    xyz = tuple(round(float(v), 9) for v in local.translation)
    rpy = tuple(round(float(v), 12) + 0.0 for v in pin.rpy.matrixToRpy(local.rotation))
    return model.frames[foot].name, xyz, rpy, model.frames[foot].name


def _leg(zp: ZeroPose, chain: LegChain) -> InferredLeg:
    centre, size = _sole_face(zp, chain)
    frame, xyz, rpy, foot = _sole_frame(zp, chain, centre)
    return InferredLeg(side=chain.side, joints=chain.joints, roles=chain.roles, signs=chain.signs, foot_link=foot,
                       sole_frame=frame, sole_xyz=xyz, sole_rpy=rpy, sole_size=size,
                       sole_centre=tuple(float(v) for v in centre))


def _servo_entry(model: pin.Model, joint: str, servo_id: int, servo_type: str) -> dict[str, float | int | str]:
    jid = model.getJointId(joint)
    iq, iv = model.joints[jid].idx_q, model.joints[jid].idx_v
    lo, hi = float(model.lowerPositionLimit[iq]), float(model.upperPositionLimit[iq])
    speed, effort = float(model.velocityLimit[iv]), float(model.effortLimit[iv])
    key = f"servos.{joint}"
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi) or max(abs(lo), abs(hi)) > 1e3:
        raise RobotError(f"joint '{joint}' has no finite <limit lower upper> in the URDF; write {key}.min_deg and "
                         f"{key}.max_deg in robot.toml, or give the URDF joint its limits")
    if not (math.isfinite(speed) and speed > 0):
        raise RobotError(f"joint '{joint}' has no <limit velocity> in the URDF; write {key}.max_speed_rad_s")
    if not (math.isfinite(effort) and effort > 0):
        raise RobotError(f"joint '{joint}' has no <limit effort> in the URDF; write {key}.stall_torque_Nm")
    return {"id": servo_id, "type": servo_type, "direction": 1, "offset_deg": 0.0,
            "min_deg": round(math.degrees(lo), 4), "max_deg": round(math.degrees(hi), 4),
            "max_speed_rad_s": round(speed, 6), "stall_torque_Nm": round(effort, 6)}


def _servo_map(model: pin.Model, legs: dict[str, InferredLeg], servo_type: str | None) -> dict[str, dict]:
    if servo_type is None:
        return {}
    if servo_type not in SERVO_TYPES:
        raise RobotError(f"unknown servo type '{servo_type}': use one of {', '.join(SERVO_TYPES)}")
    order = [*legs["left"].joints, *legs["right"].joints]
    order += [n for n in model.names[2:] if n not in order]
    return {joint: _servo_entry(model, joint, k + 1, servo_type) for k, joint in enumerate(order)}


def _name(model: pin.Model, urdf_path: Path) -> str:
    """The URDF's robot name (as pinocchio read it), cleaned for a robot.toml; the file's stem without one."""
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", model.name or urdf_path.stem).strip("_") or "robot"


def folder_urdf(folder: Path, *, hint: str = "name the file") -> Path:
    """The one ``.urdf`` file directly in ``folder``; :class:`RobotError` (ending with ``hint``) for none or several."""
    found = sorted(p for p in Path(folder).glob("*.urdf") if p.is_file())
    if len(found) != 1:
        names = ", ".join(p.name for p in found) or "none"
        raise RobotError(f"expected exactly one .urdf file in the folder, found {names}; {hint}", path=folder)
    return found[0].resolve()


def _hold_inside_limits(model: pin.Model, held: tuple[str, ...]) -> dict[str, float]:
    """A ``[hold]`` angle [deg] for each held joint whose zero is within ``HOLD_CLEARANCE_DEG`` of a URDF limit.

    A servo holding a joint at its limit is commanded past it as soon as a load bends it (the compliance
    feed-forward adds τ/K); such a joint is held ``HOLD_CLEARANCE_DEG`` (at most a quarter of its range) inside.
    """
    out = {}
    for name in held:
        j = model.joints[model.getJointId(name)]
        lo, hi = float(model.lowerPositionLimit[j.idx_q]), float(model.upperPositionLimit[j.idx_q])
        if not (np.isfinite(lo) and np.isfinite(hi)) or hi <= lo or hi - lo > 2 * np.pi + 1e-6:
            continue
        clear = min(np.radians(HOLD_CLEARANCE_DEG), 0.25 * (hi - lo))
        if min(0.0 - lo, hi - 0.0) < clear:
            out[name] = round(float(np.degrees(np.clip(0.0, lo + clear, hi - clear))), 3)
    return out


def root_yaw(zp: ZeroPose, chains: dict[str, LegChain]) -> float:
    """The yaw [rad] of the URDF root link in the robot's walking frame (module ``robots.urdf_model``): the
    robot faces where a knee's flexion (the larger side of its range from zero) does not move the ankle —
    the ankle swings backwards.  Snapped to a multiple of 90° within ``FACING_SNAP_DEG``; 0 when the knees
    do not tell (a knee range symmetric about zero, or an axis that is not horizontal)."""
    model, data = zp.model, zp.data
    back = np.zeros(2)
    for chain in chains.values():
        knee = chain.joint_ids[[i for i, r in enumerate(chain.roles) if r == "pitch"][1]]
        iq = model.joints[knee].idx_q
        lo, hi = float(model.lowerPositionLimit[iq]), float(model.upperPositionLimit[iq])
        if not (np.isfinite(lo) and np.isfinite(hi)) or abs(hi + lo) < 1e-6:
            return 0.0
        J = pin.getJointJacobian(model, data, knee, pin.ReferenceFrame.WORLD)
        axis = J[3:, model.joints[knee].idx_v]
        ankle = data.oMi[chain.joint_ids[-1]].translation - data.oMi[knee].translation
        back += (1.0 if hi + lo > 0 else -1.0) * np.cross(axis, ankle)[:2]
    if np.linalg.norm(back) < 1e-9:
        return 0.0
    yaw = -math.atan2(-back[1], -back[0])           # the root link's x seen from the forward direction
    snap = round(yaw / (math.pi / 2)) * (math.pi / 2)
    out = snap if abs(yaw - snap) < math.radians(FACING_SNAP_DEG) else yaw
    out = math.atan2(math.sin(out), math.cos(out))
    return 0.0 if abs(out) < 1e-12 else out


def _in_walking_frame(model: pin.Model, urdf_path: Path) -> tuple[float, pin.Model, ZeroPose, dict[str, LegChain]]:
    """The root link's yaw in the walking frame (:func:`root_yaw`), and the model, its zero pose and its legs read
    in that frame.  A root turned by a quarter turn has its legs' pitch and roll axes swapped, so the legs are
    first looked for in the frame as it is, then turned by 90°; the first error stands when neither finds them."""
    first: RobotError | None = None
    for turn in (0.0, math.pi / 2):
        turned = turn_root(model, root_rotation((0.0, 0.0, turn)))
        zp = zero_pose(turned, urdf_path)
        try:
            chains = find_legs(zp)
        except RobotError as exc:
            first = first or exc
            continue
        extra = root_yaw(zp, chains)
        yaw = math.atan2(math.sin(turn + extra), math.cos(turn + extra))
        yaw = 0.0 if abs(yaw) < 1e-12 else yaw
        if extra:                     # read again in the frame that faces forward
            turned = turn_root(model, root_rotation((0.0, 0.0, yaw)))
            zp = zero_pose(turned, urdf_path)
            chains = find_legs(zp)
        return yaw, turned, zp, chains
    raise first  # type: ignore[misc]


def infer_robot(urdf_path: Path, *, servo_type: str | None = None) -> InferredRobot:
    """The :class:`InferredRobot` of a URDF file (module docstring)."""
    urdf_path = Path(urdf_path).resolve()
    model, locked = pinocchio_model(urdf_path)
    yaw, model, zp, chains = _in_walking_frame(model, urdf_path)   # iCub's root link faces backwards
    legs = {side: _leg(zp, chains[side]) for side in SIDES}
    in_legs = {j for leg in legs.values() for j in leg.joints}
    hips = [zp.data.oMi[chains[s].joint_ids[0]].translation[2] for s in SIDES]
    soles = [legs[s].sole_centre[2] for s in SIDES]
    held = tuple(n for n in model.names[2:] if n not in in_legs)
    return InferredRobot(
        name=_name(model, urdf_path), urdf_path=urdf_path, legs=legs,
        sole_length=min(leg.sole_size[0] for leg in legs.values()),
        sole_width=min(leg.sole_size[1] for leg in legs.values()),
        mass=float(sum(i.mass for i in model.inertias)), leg_length=float(np.mean(np.subtract(hips, soles))),
        dof=model.nv - 6, held=held, locked=locked, servos=_servo_map(model, legs, servo_type),
        hold=_hold_inside_limits(model, held), root_yaw=yaw)
