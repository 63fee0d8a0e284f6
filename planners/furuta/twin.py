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
  centre's height, the sole frame at the sole's height, level; its sole is
  the largest rectangle centred under the ankle inside the robot's sole (a
  sole centre a few millimetres off the ankle shortens or narrows it);
* every body of the robot is re-attached to the twin body of the same role
  (the leg joint nearest above it) with its mass, centre of mass and inertia
  as they are in the world at the zero pose; bodies outside the legs (arms,
  head) join the root, held at the robot's hold pose (``[hold]``, else zero).

At the zero pose the twin and the robot have the same mass distribution
and leg lengths; a robot already in the conventions is its own twin
(:func:`needs_twin`).  The planned motion is brought back (:func:`retarget`):
the waist keeps its pose (shifted by the fixed offset between the two root
frames), each sole of the robot rides on its twin foot where it is at the
zero pose (so the leg is exactly as stretched as the twin's: a sole moved
onto the twin's sole centre would ask a straight leg for more length than
it has), put there by the robot's own leg inverse kinematics
(``robots.ik.leg_ik``: any axes, any order, any offsets), and the
evaluation then computes the robot's own multi-body ZMP on the robot's own
soles — what the twin's simplifications cost is measured there.  A planner
that corrects its walk on the multi-body ZMP (strategy IV's toe phases) reads
the robot's own (:func:`robot_zmp`).
"""
from __future__ import annotations

import dataclasses
import functools
from collections.abc import Callable
from dataclasses import dataclass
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
from gait_designer.robots.rotations import matrix_yaw, quat_to_matrix
from gait_designer.robots.urdf_legs import joint_roles, zero_pose
from gait_designer.robots.zmp import multibody_zmp

if TYPE_CHECKING:
    from gait_designer.robots import Robot

#: numeric leg IK steps per frame when retargeting: a reachable pose converges in under 20 (Unitree G1's legs);
#: a pose out of reach only creeps on (0.02° in steps 30–80), at twice the cost of the whole walk
RETARGET_IK_STEPS = 30
SINK_ROLL, SINK_PITCH = np.radians(12.0), np.radians(20.0)  # [rad] the stretched legs' poses Twin.sink is read on
SINK_FLOOR = 1e-6          # [m] a shortfall below this needs no sink
SINK_GAIN, SINK_MARGIN = 1.1, 2e-4   # the sink per metre of shortfall (a leaning leg gains less than it sinks), [m]
TWIN_CACHE = 16            # twins kept (and the robots they stand for, for robot_zmp)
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
    zp = zero_pose(robot.model, None)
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


def _build(robot: Robot) -> tuple[pin.Model, dict[str, Leg], np.ndarray, dict[str, SolePose]]:
    """The twin's pinocchio model, its legs, the robot's root origin in the twin's root frame, and each robot sole's
    pose in its twin sole's frame."""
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
    names, legs, soles = [], {}, {}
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
        sole = data.oMf[robot.legs[side].frame_id]
        sole_z = float(sole.translation[2])
        soles[side] = SolePose(np.array(sole.rotation), sole.translation - np.r_[hips[side][:2], sole_z])
        fid = twin.addFrame(pin.Frame(f"{side}_sole", parent, pin.SE3(np.eye(3), np.r_[hip[:2], sole_z] - at),
                                      pin.FrameType.OP_FRAME))
        legs[side] = Leg(side=side, joints=tuple(n for n in names if n.startswith(side)), sole_frame=f"{side}_sole",
                         columns=(), frame_id=int(fid))
    for jid, owner in _owner(robot, by_id).items():      # every body, at its zero-pose place in the world
        tid, origin = bodies[owner]
        twin.appendBodyToJoint(tid, pin.SE3(np.eye(3), -origin).act(_world_inertia(model, data, jid)),
                               pin.SE3.Identity())
    legs = {side: dataclasses.replace(leg, columns=tuple(names.index(j) for j in leg.joints)) for side, leg in
            legs.items()}
    return twin, legs, -root, soles


def _copy_limits(model: pin.Model, src: int, twin: pin.Model, jid: int, sign: int) -> None:
    """The robot joint ``src``'s angle, speed and effort limits on twin joint ``jid`` (angles mirrored for sign −1)."""
    sq, iq = model.joints[src].idx_q, twin.joints[jid].idx_q
    lo, hi = model.lowerPositionLimit[sq], model.upperPositionLimit[sq]
    twin.lowerPositionLimit[iq], twin.upperPositionLimit[iq] = sorted((sign * lo, sign * hi))
    twin.velocityLimit[twin.joints[jid].idx_v] = model.velocityLimit[model.joints[src].idx_v]
    twin.effortLimit[twin.joints[jid].idx_v] = model.effortLimit[model.joints[src].idx_v]


@dataclass(frozen=True)
class SolePose:
    """A robot sole's pose in its twin sole's frame: rotation ``R (3, 3)``, position ``p (3,)`` [m]."""

    R: np.ndarray
    p: np.ndarray


@dataclass(frozen=True)
class Twin:
    """The conventional twin of a robot (module docstring): ``robot`` the twin, ``root_offset`` the robot's root
    origin in the twin's root frame [m], ``soles`` side → the robot's sole in the twin's sole frame, ``sink``
    how much lower [m] the robot's waist walks than the twin's, so that its legs reach where the twin's do.

    The sink is for hips whose axes do not meet in one point (Unitree G1: pitch, roll and yaw 30 and 120 mm
    apart along a tilted thigh): such a leg reaches less far when rolled or pitched than the twin's, whose hip
    axes meet — 6.6 mm of G1's 0.63 m at 10° of roll with the knee stretched (Eq. 10).  Lowering the whole
    walk by a constant leaves the knee a few degrees of bend there and puts every sole where the twin has it,
    with no vertical acceleration: the ZMP moves by nothing but the 1.4 % the sink takes from the pendulum's
    height.  It is read once on the twin's stretched legs (:func:`_reach_sink`: 9.2 mm on G1, for up to 12° of
    roll and 20° of pitch); a walk beyond those poses shows what its legs miss as sole error (the plan warns);
    a robot whose legs are the twin's has none.
    """

    robot: Robot
    root_offset: np.ndarray
    soles: dict[str, SolePose]
    sink: float = 0.0


@per_robot_model(maxsize=TWIN_CACHE)
def twin(robot: Robot) -> Twin:
    """The :class:`Twin` of ``robot`` (cached per robot model).

    The twin's soles are the largest rectangles centred under its ankles that
    fit inside the robot's soles, so a walk that keeps the twin's ZMP inside
    them keeps the robot's inside its own.
    """
    return _make_twin(robot, toe=False)


@per_robot_model(maxsize=TWIN_CACHE)
def toe_twin(robot: Robot) -> Twin:
    """The twin of ``robot`` for a walk that turns its feet about their toe edges (strategy IV's toe phase): its
    soles, centred under the ankles, reach forward exactly to the robot's toe edges (so the foot turns about the
    robot's own toe, the ZMP on it), and behind the ankle as far; on a sole centred ahead of the ankle (Romeo,
    Unitree G1: 23 mm) that is longer than the robot's sole at the heel, which the evaluation's ZMP on the
    robot's own soles judges."""
    return _make_twin(robot, toe=True)


def _make_twin(robot: Robot, *, toe: bool) -> Twin:
    from gait_designer.robots.stand import stand_com_height

    model, legs, offset, soles = _build(robot)
    dx = max(abs(float(s.p[0])) for s in soles.values())
    dy = max(abs(float(s.p[1])) for s in soles.values())
    if dx >= 0.5 * robot.sole_length or dy >= 0.5 * robot.sole_width:
        raise InfeasiblePlanError(f"robot '{robot.name}': its sole centre lies {dx * 1000:.0f} mm ahead or behind and "
                                  f"{dy * 1000:.0f} mm beside the ankle, off the sole; check the robot.toml's "
                                  "sole_frame / sole_xyz")
    reach = min(float(s.p[0]) for s in soles.values()) + 0.5 * robot.sole_length   # ankle to the toe edge
    length = 2.0 * reach if toe else robot.sole_length - 2 * dx
    robot_twin = dataclasses.replace(robot, model=model, joint_names=tuple(model.names[2:]), legs=legs,
                                     stand_com_height=stand_com_height(robot), servos={}, servo_stiffness={},
                                     locked_joints=(), hold={}, sole_length=length,
                                     sole_width=robot.sole_width - 2 * dy)
    out = Twin(robot=robot_twin, root_offset=offset, soles=soles, sink=_reach_sink(robot, robot_twin, offset, soles))
    if len(_SOURCES) > 2 * TWIN_CACHE:     # emptied with the twins, so every cached twin finds its robot
        _SOURCES.clear()
        twin.cache_clear()  # type: ignore[attr-defined]
        toe_twin.cache_clear()  # type: ignore[attr-defined]
    _SOURCES[id(model)] = (model, robot, out)
    return out


def _on_robot(base: np.ndarray, q: np.ndarray, robot: Robot, t: Twin) -> tuple[np.ndarray, np.ndarray, dict]:
    """A twin's waist ``base (N, 7)`` and joints ``q (N, J)`` as the robot's, and the robot's soles (side → (R, p))."""
    out = base.copy()
    out[:, :3] += np.einsum("nij,j->ni", quat_to_matrix(base[:, 3:7]), t.root_offset)
    Rs, ps = frame_poses(t.robot, [t.robot.legs[s].frame_id for s in SIDES], base, q)
    soles = {side: (Rs[:, k] @ t.soles[side].R, ps[:, k] + Rs[:, k] @ t.soles[side].p) for k, side in enumerate(SIDES)}
    out[:, 2] -= t.sink
    q_robot, _ = _solve_legs(robot, out, soles)     # a pose beyond the sink's reach shows as sole error
    return out, q_robot, soles


def _solve_legs(robot: Robot, base: np.ndarray,
                soles: dict[str, tuple[np.ndarray, np.ndarray]]) -> tuple[np.ndarray, float]:
    """The robot's joints ``(N, J)`` with each sole at ``soles`` below the waist ``base``, and the largest
    shortfall [m] left."""
    q = np.tile(robot.hold_q, (len(base), 1))
    short = 0.0
    for side, (R, p) in soles.items():
        ik = leg_ik(robot, side, base, p, R, max_iter=RETARGET_IK_STEPS)
        q[:, list(robot.legs[side].columns)] = ik.q
        short = max(short, float(ik.shortfall.max()))
    return q, short


def _sunk(short: float) -> float:
    """The sink [m] that covers a shortfall ``short`` [m] (0 below ``SINK_FLOOR``): a leaning leg gains less length
    than its hip sinks, hence the gain, and a margin."""
    return 0.0 if short < SINK_FLOOR else SINK_GAIN * short + SINK_MARGIN


def _reach_sink(robot: Robot, t_robot: Robot, offset: np.ndarray, soles: dict[str, SolePose]) -> float:
    """:attr:`Twin.sink`: what the robot's legs miss [m] of the twin's stretched legs (Eq. 10) rolled by up to
    ``SINK_ROLL`` and pitched by up to ``SINK_PITCH``, feet flat, waist upright (0 when they miss nothing)."""
    rolls, pitches = np.meshgrid(np.linspace(-SINK_ROLL, SINK_ROLL, 9), np.linspace(-SINK_PITCH, SINK_PITCH, 9))
    rolls, pitches = rolls.ravel(), pitches.ravel()
    q = np.zeros((rolls.size, t_robot.model.nq - 7))
    names = list(t_robot.model.names[2:])
    for side in SIDES:
        for role, value in (("hip_roll", rolls), ("hip_pitch", pitches), ("ankle_pitch", -pitches),
                            ("ankle_roll", -rolls)):
            q[:, names.index(f"{side}_{role}")] = value
    base = np.tile(np.r_[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0], (rolls.size, 1))
    Rs, ps = frame_poses(t_robot, [t_robot.legs[s].frame_id for s in SIDES], base, q)
    targets = {side: (Rs[:, k] @ soles[side].R, ps[:, k] + Rs[:, k] @ soles[side].p) for k, side in enumerate(SIDES)}
    base[:, :3] += offset
    return _sunk(_solve_legs(robot, base, targets)[1])


def retarget(motion: Motion, robot: Robot, t: Twin) -> Motion:
    """``motion`` planned on the twin ``t`` as a motion of ``robot``: the same waist and feet (module docstring).

    Each robot sole keeps its zero-pose place on its twin foot (:attr:`Twin.soles`), so its leg is exactly
    as stretched as the twin's; ``feet`` and ``footsteps`` become the robot's sole centres.
    """
    base, q, soles = _on_robot(motion.base, motion.q, robot, t)
    feet = {side: np.c_[p, matrix_yaw(R)] for side, (R, p) in soles.items()}
    steps = []
    for f in motion.footsteps:
        (dx, dy), c, s = t.soles[f.side].p[:2], np.cos(f.yaw), np.sin(f.yaw)
        steps.append(dataclasses.replace(f, x=f.x + c * dx - s * dy, y=f.y + s * dx + c * dy))
    return dataclasses.replace(motion, base=base, q=q, feet=feet, footsteps=steps)


def robot_zmp(model_robot: Robot, base: np.ndarray, q: np.ndarray, dt: float) -> np.ndarray:
    """The multi-body ZMP ``(N, 2)`` [m] of a walk planned on ``model_robot``, as the robot it stands for makes it.

    For a twin, the robot's own (the walk retargeted, :func:`retarget`); else ``model_robot``'s.  The world
    is the same for both, so the point can be compared with the twin's design.
    """
    entry = _SOURCES.get(id(model_robot.model))
    if entry is None or entry[0] is not model_robot.model:
        return multibody_zmp(model_robot, base, q, dt)
    _, robot, t = entry
    base_r, q_r, _ = _on_robot(base, q, robot, t)
    return multibody_zmp(robot, base_r, q_r, dt)


_SOURCES: dict[int, tuple[pin.Model, Robot, Twin]] = {}   # twin model id → (twin model, robot, twin)


def on_twin(run: Callable[[Robot, dict[str, Any], Any], Motion], *,
            toe: bool = False) -> Callable[[Robot, dict[str, Any], Any], Motion]:
    """A Furuta planner's ``run`` that plans a robot outside the conventions on its twin and retargets;
    ``toe``: on the :func:`toe_twin` (a walk whose feet turn about their toe edges)."""
    @functools.wraps(run)
    def wrapped(robot: Robot, params: dict[str, Any], ctx: Any) -> Motion:
        if not needs_twin(robot):
            return run(robot, params, ctx)
        t = toe_twin(robot) if toe else twin(robot)
        return retarget(run(t.robot, params, ctx), robot, t)
    return wrapped
