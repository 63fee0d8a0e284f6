"""A conventional twin of any biped, for the Furuta pendulum models, and the walk retargeted back to the robot.

The Furuta strategies think in link angles of legs whose joints turn about
+z, +x and +y at the zero pose, hip yaw–roll–pitch, knee, ankle pitch–roll
in that order, with hip, knee, ankle and sole on one vertical line
(:func:`planners.furuta.leg_geometry.leg_layout` checks it).  A robot whose
URDF says otherwise — negated axes, another order, a root link away from the
hips, small offsets between the joint lines — is planned on its **twin**:

* the twin's root frame lies above the middle of the two hip centres
  (``robots.ik.leg_geometry``), at the robot root's height, so its waist
  height is the robot's;
* each twin leg has the canonical joints at the points of the robot's leg,
  moved onto the vertical through its hip centre: the hip axes at the hip
  centre, the knee at the knee joint's height, the ankle axes at the ankle
  centre's height, the sole frame at the sole's height, level;
* every body of the robot is re-attached to the twin body of the same role
  (the leg joint nearest above it) with its mass, centre of mass and inertia
  as they are in the world at the zero pose; bodies outside the legs (arms,
  head) join the root, held at the robot's hold pose (``[hold]``, else zero).

At the zero pose the twin and the robot have the same mass distribution,
leg lengths and soles; a robot already in the conventions is its own twin
(:func:`needs_twin`).  The planned motion is brought back (:func:`retarget`):
the waist keeps its pose (shifted by the fixed offset between the two root
frames), each sole of the robot is put where the twin's sole is, by the
robot's own leg inverse kinematics (``robots.ik.leg_ik``: any axes, any
order, any offsets), and the evaluation then computes the robot's own
multi-body ZMP — what the twin's simplifications cost is measured there.
"""
from __future__ import annotations

import dataclasses
import functools
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin

from gait_designer.planners.common.gait import Motion
from gait_designer.planners.common.robot_cache import per_robot_model
from gait_designer.planners.errors import InfeasiblePlanError
from gait_designer.planners.furuta.leg_geometry import SIDES, leg_layout
from gait_designer.robots.ik import leg_geometry, leg_ik
from gait_designer.robots.kinematics import frame_poses
from gait_designer.robots.model import Leg
from gait_designer.robots.rotations import quat_to_matrix
from gait_designer.robots.urdf_legs import joint_roles, zero_pose

if TYPE_CHECKING:
    from gait_designer.robots import Robot

ROLE_AXES = {"yaw": (pin.JointModelRZ, 2), "roll": (pin.JointModelRX, 0), "pitch": (pin.JointModelRY, 1)}


def needs_twin(robot: Robot) -> bool:
    """Whether the Furuta models cannot read ``robot``'s legs as they are (module docstring)."""
    try:
        for side in SIDES:
            leg_layout(robot, side)
    except InfeasiblePlanError:
        return True
    hips = [np.asarray(leg_geometry(robot, side).hip, dtype=float) for side in SIDES]
    return bool(np.abs((hips[0][:2] + hips[1][:2]) / 2).max() > 1e-9)      # the root is not above the hips


def _leg_joints(robot: Robot) -> dict[str, list[tuple[str, str, int]]]:
    """Each leg's joints in chain order as (name, canonical role ``hip_yaw`` … ``ankle_roll``, axis sign ±1)."""
    zp = zero_pose(robot.model, robot.urdf_path)
    out = {}
    for side in SIDES:
        names = robot.legs[side].joints
        kinds, signs = joint_roles(zp, [robot.model.getJointId(j) for j in names])
        knee = [i for i, k in enumerate(kinds) if k == "pitch"][1]
        roles = [("knee" if i == knee else ("hip_" if i < knee else "ankle_") + k) for i, k in enumerate(kinds)]
        out[side] = list(zip(names, roles, signs))
    return out


def _role_order(roles: list[str]) -> list[str]:
    canonical = ("hip_yaw", "hip_roll", "hip_pitch", "knee", "ankle_pitch", "ankle_roll")
    return [r for r in canonical if r in roles]


def _owner(robot: Robot, roles: dict[int, tuple[str, str]]) -> dict[int, tuple[str, str] | None]:
    """For every joint id of the robot, the (side, role) of the nearest leg joint at or above it, or None."""
    model = robot.model
    out: dict[int, tuple[str, str] | None] = {}
    for jid in range(1, model.njoints):
        j = jid
        while j > 1 and j not in roles:
            j = model.parents[j]
        out[jid] = roles.get(j)
    return out


def _world_inertia(model: pin.Model, data: pin.Data, jid: int) -> pin.Inertia:
    """A joint's body inertia as it lies in the world at the zero pose."""
    return data.oMi[jid].act(model.inertias[jid])


def _build(robot: Robot) -> tuple[pin.Model, dict[str, Leg], np.ndarray]:
    """The twin's pinocchio model, its legs, and the robot's root origin in the twin's root frame."""
    model, data = robot.model, robot.model.createData()
    q_hold = pin.neutral(model)
    q_hold[7:] = robot.hold_q                   # the arms (and the rest) as the planners hold them
    pin.framesForwardKinematics(model, data, q_hold)
    leg_joints = _leg_joints(robot)
    by_id = {model.getJointId(j): (side, role) for side in SIDES for j, role, _ in leg_joints[side]}
    hips = {side: np.asarray(leg_geometry(robot, side).hip, dtype=float) for side in SIDES}
    root = np.r_[(hips["left"][:2] + hips["right"][:2]) / 2, 0.0]
    twin = pin.Model()
    twin.name = f"{robot.name}-twin"
    base = twin.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "root_joint")
    twin.addJointFrame(base, -1)
    bodies: dict[tuple[str, str] | None, tuple[int, np.ndarray]] = {None: (base, root)}   # joint id, world origin
    names, legs = [], {}
    for side in SIDES:
        source = {role: (joint, sign) for joint, role, sign in leg_joints[side]}
        hip = hips[side] - root
        heights = {"hip": hip[2], "ankle": float(leg_geometry(robot, side).ankle[2]),
                   "knee": float(data.oMi[model.getJointId(source["knee"][0])].translation[2])}
        parent, at = base, np.zeros(3)
        for role in _role_order(list(source)):
            point = np.r_[hip[:2], heights[role.split("_")[0]]]
            kind = "pitch" if role == "knee" else role.split("_")[-1]
            parent = twin.addJoint(parent, ROLE_AXES[kind][0](), pin.SE3(np.eye(3), point - at), f"{side}_{role}")
            twin.addJointFrame(parent, -1)
            bodies[(side, role)] = (parent, root + point)
            _copy_limits(model, model.getJointId(source[role][0]), twin, parent, source[role][1])
            at = point
            names.append(f"{side}_{role}")
        sole_z = float(data.oMf[robot.legs[side].frame_id].translation[2])
        sole = twin.addFrame(pin.Frame(f"{side}_sole", parent, pin.SE3(np.eye(3), np.r_[hip[:2], sole_z] - at),
                                       pin.FrameType.OP_FRAME))
        legs[side] = Leg(side=side, joints=tuple(n for n in names if n.startswith(side)), sole_frame=f"{side}_sole",
                         columns=(), frame_id=int(sole))
    for jid, owner in _owner(robot, by_id).items():      # every body, at its zero-pose place in the world
        tid, origin = bodies[owner]
        twin.appendBodyToJoint(tid, pin.SE3(np.eye(3), -origin).act(_world_inertia(model, data, jid)),
                               pin.SE3.Identity())
    legs = {side: dataclasses.replace(leg, columns=tuple(names.index(j) for j in leg.joints)) for side, leg in
            legs.items()}
    return twin, legs, -root


def _copy_limits(model: pin.Model, src: int, twin: pin.Model, jid: int, sign: int) -> None:
    """The robot joint ``src``'s angle, speed and effort limits on twin joint ``jid`` (angles mirrored for sign −1)."""
    sq, iq = model.joints[src].idx_q, twin.joints[jid].idx_q
    lo, hi = model.lowerPositionLimit[sq], model.upperPositionLimit[sq]
    twin.lowerPositionLimit[iq], twin.upperPositionLimit[iq] = sorted((sign * lo, sign * hi))
    twin.velocityLimit[twin.joints[jid].idx_v] = model.velocityLimit[model.joints[src].idx_v]
    twin.effortLimit[twin.joints[jid].idx_v] = model.effortLimit[model.joints[src].idx_v]


@per_robot_model(maxsize=16)
def twin_of(robot: Robot) -> tuple[Robot, np.ndarray]:
    """The conventional twin of ``robot`` and the robot's root origin in the twin's root frame [m] (cached)."""
    from gait_designer.robots.stand import stand_com_height

    model, legs, offset = _build(robot)
    twin = dataclasses.replace(robot, model=model, joint_names=tuple(model.names[2:]), legs=legs,
                               stand_com_height=stand_com_height(robot), servos={}, servo_stiffness={},
                               locked_joints=(), hold={})
    return twin, offset


def retarget(motion: Motion, twin: Robot, robot: Robot, offset: np.ndarray) -> Motion:
    """``motion`` planned on ``twin`` as a motion of ``robot``: the same soles and waist (module docstring)."""
    base = motion.base.copy()
    R = quat_to_matrix(base[:, 3:7])
    base[:, :3] += np.einsum("nij,j->ni", R, offset)
    ids = [twin.legs[s].frame_id for s in SIDES]
    Rs, ps = frame_poses(twin, ids, motion.base, motion.q)
    q = np.tile(robot.hold_q, (motion.n, 1))
    for k, side in enumerate(SIDES):
        sol = leg_ik(robot, side, base, ps[:, k], Rs[:, k])
        q[:, list(robot.legs[side].columns)] = sol.q
    return dataclasses.replace(motion, base=base, q=q)


def on_twin(run: Callable[[Robot, dict[str, Any], Any], Motion]) -> Callable[[Robot, dict[str, Any], Any], Motion]:
    """A Furuta planner's ``run`` that plans a robot outside the conventions on its twin and retargets."""
    @functools.wraps(run)
    def wrapped(robot: Robot, params: dict[str, Any], ctx: Any) -> Motion:
        if not needs_twin(robot):
            return run(robot, params, ctx)
        twin, offset = twin_of(robot)
        return retarget(run(twin, params, ctx), twin, robot, offset)
    return wrapped
