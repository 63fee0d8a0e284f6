"""The two legs of a biped URDF found from its kinematics alone: chains, joint roles, feet.

Whatever the joint names, a leg is read from the URDF's zero pose (every
joint at 0, the root link level), as it stands:

* the **feet** are the two lowest links (their collision geometry's lowest
  point, else their visual's, else their origin) whose chains of revolute
  joints from the root part at a common body (the pelvis) with at least
  five joints on each side — arms, a head or grippers above do not count;
  fixed joints inside a leg are merged into their parent link by pinocchio
  (their links become frames of the same joint);
* each leg joint's **role** follows from its axis in the world frame at the
  zero pose, whatever its sign: ``yaw`` about ±z, ``roll`` about ±x,
  ``pitch`` about ±y (within ``AXIS_TOLERANCE`` of the axis);
* a leg has three pitch joints — the middle one is the **knee** — one roll
  joint above the knee and one below it, at most one yaw joint, above the
  knee: 5 or 6 joints, in any order along the chain (roll before pitch,
  pitch before roll);
* the **left** leg is the one whose foot lies at larger y.

Anything else raises :class:`~gait_designer.robots.errors.RobotError` with
the joint or link and the robot.toml key that settles it.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

from gait_designer.robots.errors import RobotError
from gait_designer.robots.geometry import shape_points, urdf_shapes

__all__ = ["AXIS_TOLERANCE", "LegChain", "ZeroPose", "find_legs", "joint_roles", "zero_pose"]

AXIS_TOLERANCE = 0.9          # [-] |cos| between a joint axis and the world axis of its role
ROLE_OF_AXIS = ("roll", "pitch", "yaw")   # world x, y, z


@dataclass(frozen=True)
class ZeroPose:
    """A pinocchio model at its zero pose: data with frame placements and joint Jacobians, and the points
    ``(K, 3)`` [m, world] bounding each link's geometry (``points[frame_id]``)."""

    model: pin.Model
    data: pin.Data
    points: dict[int, np.ndarray]

    def lowest(self, frame_id: int) -> float:
        """Lowest point [m] of a link's geometry (its origin when it has none)."""
        pts = self.points.get(frame_id)
        return float(pts[:, 2].min()) if pts is not None else float(self.data.oMf[frame_id].translation[2])


@dataclass(frozen=True)
class LegChain:
    """One leg: its joint ids and names from the pelvis down, their roles, the ankle joint's link frames."""

    side: str
    joint_ids: tuple[int, ...]
    joints: tuple[str, ...]
    roles: tuple[str, ...]
    signs: tuple[int, ...]
    foot_frames: tuple[int, ...]


def zero_pose(model: pin.Model, urdf_path: Path | None) -> ZeroPose:
    """Frame placements, Jacobians and link geometry of ``model`` (from ``urdf_path``; none when it is None,
    for a caller that needs only the joint axes) at the zero pose."""
    data = model.createData()
    q = pin.neutral(model)
    pin.computeJointJacobians(model, data, q)
    pin.framesForwardKinematics(model, data, q)
    if urdf_path is None:
        return ZeroPose(model=model, data=data, points={})
    shapes = urdf_shapes(urdf_path, "collision")
    have = {s.link for s in shapes}
    shapes = shapes + tuple(s for s in urdf_shapes(urdf_path, "visual") if s.link not in have)
    points: dict[int, list[np.ndarray]] = {}
    for shape in shapes:
        if not model.existFrame(shape.link, pin.FrameType.BODY):
            continue
        fid = model.getFrameId(shape.link, pin.FrameType.BODY)
        M = data.oMf[fid]
        points.setdefault(fid, []).append(shape_points(shape) @ M.rotation.T + M.translation)
    return ZeroPose(model=model, data=data, points={k: np.vstack(v) for k, v in points.items()})


def _chain(model: pin.Model, joint_id: int) -> list[int]:
    """Joint ids from below the root free-flyer down to ``joint_id``."""
    out = []
    while joint_id > 1:
        out.append(joint_id)
        joint_id = model.parents[joint_id]
    return out[::-1]


def _body_frames(model: pin.Model) -> list[int]:
    return [fid for fid, f in enumerate(model.frames) if f.type == pin.FrameType.BODY and f.parentJoint > 1]


def _split(model: pin.Model, a: int, b: int) -> tuple[list[int], list[int]] | None:
    """The two legs below the deepest common body of the chains to joints ``a`` and ``b``, if both have ≥ 5 joints."""
    ca, cb = _chain(model, a), _chain(model, b)
    k = 0
    while k < min(len(ca), len(cb)) and ca[k] == cb[k]:
        k += 1
    legs = ca[k:], cb[k:]
    return legs if min(len(legs[0]), len(legs[1])) >= 5 else None


def joint_roles(zp: ZeroPose, joint_ids: list[int]) -> tuple[tuple[str, ...], tuple[int, ...]]:
    """Role (yaw/roll/pitch) and axis sign (+1/−1) of each joint, from its world axis at the zero pose."""
    roles, signs = [], []
    for jid in joint_ids:
        J = pin.getJointJacobian(zp.model, zp.data, jid, pin.ReferenceFrame.WORLD)
        axis = J[3:, zp.model.joints[jid].idx_v]
        k = int(np.argmax(np.abs(axis)))
        if np.linalg.norm(axis) < 1e-9 or abs(axis[k]) < AXIS_TOLERANCE * np.linalg.norm(axis):
            name = zp.model.names[jid]
            raise RobotError(f"joint '{name}' turns about ({axis[0]:.2f}, {axis[1]:.2f}, {axis[2]:.2f}) at the zero "
                             "pose: neither yaw, roll nor pitch; list the leg joints in robot.toml "
                             "(legs.<side>.joints)")
        roles.append(ROLE_OF_AXIS[k])
        signs.append(1 if axis[k] > 0 else -1)
    return tuple(roles), tuple(signs)


def _check_pattern(names: tuple[str, ...], roles: tuple[str, ...]) -> None:
    described = ", ".join(f"{n} ({r})" for n, r in zip(names, roles))
    pitch = [i for i, r in enumerate(roles) if r == "pitch"]
    if len(names) not in (5, 6) or len(pitch) != 3:
        raise RobotError(f"a leg of {len(names)} joints [{described}]: expected 5 or 6 joints with three pitch "
                         "joints (hip, knee, ankle); list them in robot.toml (legs.<side>.joints)")
    knee = pitch[1]
    above, below = roles[:knee], roles[knee + 1:]
    if above.count("roll") != 1 or below.count("roll") != 1 or below.count("yaw") or above.count("yaw") > 1:
        raise RobotError(f"leg [{described}]: expected one roll joint above the knee and one below, and at most "
                         "one yaw joint, above the knee; list the leg joints in robot.toml (legs.<side>.joints)")


def find_legs(zp: ZeroPose) -> dict[str, LegChain]:
    """The left and right :class:`LegChain` of a biped (module docstring)."""
    model = zp.model
    frames = sorted(_body_frames(model), key=zp.lowest)
    if not frames:
        raise RobotError("the URDF has no moving link; a biped needs two legs of 5 or 6 joints")
    first = frames[0]
    split = None
    for other in frames[1:]:
        split = _split(model, model.frames[first].parentJoint, model.frames[other].parentJoint)
        if split is not None:
            break
    if split is None:
        raise RobotError(f"found one leg ending at link '{model.frames[first].name}' but no second chain of "
                         "≥ 5 joints reaching the floor; write [legs.left] and [legs.right] in robot.toml")
    legs = []
    for ids in split:
        names = tuple(model.names[j] for j in ids)
        roles, signs = joint_roles(zp, ids)
        _check_pattern(names, roles)
        feet = tuple(f for f in _body_frames(model) if model.frames[f].parentJoint == ids[-1])
        legs.append((ids, names, roles, signs, feet))
    y = [float(zp.data.oMi[leg[0][-1]].translation[1]) for leg in legs]
    order = ("left", "right") if y[0] > y[1] else ("right", "left")
    return {side: LegChain(side, tuple(leg[0]), leg[1], leg[2], leg[3], leg[4]) for side, leg in zip(order, legs)}
