"""A MuJoCo model of a :class:`~gait_designer.robots.Robot`, built from its pinocchio model.

The MJCF is generated in code from ``robot.model`` (the pinocchio model that
:func:`~gait_designer.robots.load_robot` made from the URDF), not from the
URDF file itself, so the simulation sees exactly the kinematic tree and the
inertias every other number of the designer comes from:

* one MuJoCo body per pinocchio joint, placed at ``model.jointPlacements[j]``
  in its parent and carrying ``model.inertias[j]`` (mass, COM, full inertia
  tensor — pinocchio has already merged the links hanging on fixed joints);
  the body frame is the joint frame, so ``data.xpos``/``data.xmat`` equal
  pinocchio's ``data.oMi`` (tested to 1e-9 m);
* the root (the waist) has a free joint; every other joint is a hinge about
  the pinocchio axis (RX/RY/RZ or the unaligned axis), limited to the URDF
  position limits;
* a floor plane at z = 0 and, on each sole frame, a thin box of the
  ``robot.toml``'s sole rectangle (``SOLE_THICKNESS`` thick) whose bottom
  face lies in the sole plane.  The soles are the only geometry that touches
  anything: the rest of the robot has no collision geometry and the two
  soles do not collide with each other (a fall is detected from the torso
  tilt and the waist height before other parts would reach the floor);
* sites at the sole frames (``<sole_frame>``) for the tests and the
  contact-force centre of pressure.

Contact: sliding friction μ = 0.8 (``FRICTION``): plastic or rubber-padded
soles of small humanoids on a table top, laminate or a hard carpet have a
static friction coefficient of roughly 0.6-1.0; the walks planned here need
|F_t|/F_n of only a few tenths (the COM accelerations are a fraction of g),
so μ = 0.8 does not limit them, while a foot that does slide still slides.
Elliptic friction cones, ``condim=3`` (no torsional/rolling friction — the
four corner contacts of a flat box already resist yaw).  Contact softness
``solref = (0.005 s, 1)``: a 5 ms time constant (five timesteps, the
stability floor MuJoCo recommends is two) sinks a standing robot well under
a millimetre.  Integrator ``implicitfast`` (joint damping and the actuators'
velocity terms are integrated implicitly), timestep 1 ms by default.

The compiled model is cached per robot folder, file modification times and
options (:func:`mujoco_model`).
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import mujoco
import numpy as np
import pinocchio as pin

from gait_designer.robots.rotations import matrix_to_quat
from gait_designer.robots.simulation.servos import ServoParams, servo_params

if TYPE_CHECKING:
    from gait_designer.robots.model import Robot

TIMESTEP = 0.001          # [s] physics step (≤ 1 ms)
FRICTION = 0.8            # sliding friction coefficient of the soles on the floor (see the module docstring)
SOLE_THICKNESS = 0.002    # [m] the sole boxes are 2 mm thick, bottom face in the sole plane
SOLREF = (0.005, 1.0)     # contact time constant [s] and damping ratio


@dataclass(frozen=True)
class SimModel:
    """A compiled MuJoCo model of a robot and how its parts map to ours.

    ``qpos_adr[j]``/``dof_adr[j]`` index joint column ``j`` (``robot.joint_names``
    order) in ``qpos``/``qvel``; actuator ``j`` drives column ``j``.
    ``body_ids[b]`` is the MuJoCo body of pinocchio joint ``b`` (``b >= 1``;
    entry 0 is the world).  ``sole_geoms``/``sole_sites`` per side;
    ``servos`` the actuator parameters used.
    """

    model: Any = None
    xml: str = ""
    joint_names: tuple[str, ...] = ()
    qpos_adr: np.ndarray | None = None
    dof_adr: np.ndarray | None = None
    body_ids: np.ndarray | None = None
    sole_geoms: dict[str, int] | None = None
    sole_sites: dict[str, int] | None = None
    floor_geom: int = 0
    servos: ServoParams | None = None


def _f(x: float) -> str:
    return repr(float(x))


def _vec(v) -> str:
    return " ".join(_f(x) for x in np.asarray(v, dtype=float).ravel())


def _quat(R: np.ndarray) -> str:
    return _vec(matrix_to_quat(np.asarray(R, dtype=float)))


def _axis(jmodel: Any) -> np.ndarray:
    name = jmodel.shortname()
    if name.endswith("RX"):
        return np.array([1.0, 0.0, 0.0])
    if name.endswith("RY"):
        return np.array([0.0, 1.0, 0.0])
    if name.endswith("RZ"):
        return np.array([0.0, 0.0, 1.0])
    if "RevoluteUnaligned" in name:
        return np.asarray(jmodel.extract().axis, dtype=float)
    raise ValueError(f"joint type {name} is not a revolute joint; the simulation supports revolute joints only")


def _body_name(model: pin.Model, j: int) -> str:
    for f in model.frames:
        if f.parentJoint == j and f.type == pin.FrameType.BODY and f.placement.isIdentity():
            return f.name
    return f"{model.names[j]}_body"


def _inertial(inertia: pin.Inertia) -> str:
    I = np.asarray(inertia.inertia, dtype=float)
    full = [I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2]]
    return (f'<inertial pos="{_vec(inertia.lever)}" mass="{_f(inertia.mass)}" '
            f'fullinertia="{_vec(full)}"/>')


def build_xml(robot: Robot, *, timestep: float = TIMESTEP, friction: float = FRICTION,
              servos: ServoParams | None = None) -> str:
    """The MJCF text of ``robot`` (see the module docstring)."""
    model: pin.Model = robot.model
    sp = servos if servos is not None else servo_params(robot)
    g = np.asarray(model.gravity.linear, dtype=float)
    sole_of_joint: dict[int, list[tuple[str, Any]]] = {}
    for side, leg in robot.legs.items():
        fr = model.frames[leg.frame_id]
        sole_of_joint.setdefault(int(fr.parentJoint), []).append((side, fr))
    children: dict[int, list[int]] = {}
    for j in range(2, model.njoints):
        children.setdefault(int(model.parents[j]), []).append(j)
    lo, hi = model.lowerPositionLimit, model.upperPositionLimit
    half = (0.5 * robot.sole_length, 0.5 * robot.sole_width, 0.5 * SOLE_THICKNESS)

    def body(j: int, indent: str) -> list[str]:
        M = model.jointPlacements[j]
        out = [f'{indent}<body name="{_body_name(model, j)}" pos="{_vec(M.translation)}" quat="{_quat(M.rotation)}">']
        inner = indent + "  "
        out.append(inner + _inertial(model.inertias[j]))
        if j == 1:
            out.append(f'{inner}<freejoint name="{model.names[1]}"/>')
        else:
            iq = model.joints[j].idx_q
            k = iq - 7
            out.append(f'{inner}<joint name="{model.names[j]}" type="hinge" axis="{_vec(_axis(model.joints[j]))}" '
                       f'range="{_f(lo[iq])} {_f(hi[iq])}" limited="true" damping="{_f(sp.damping[k])}" '
                       f'armature="{_f(sp.armature[k])}"/>')
        for side, fr in sole_of_joint.get(j, []):
            P = fr.placement
            centre = P.translation + P.rotation @ np.array([0.0, 0.0, half[2]])
            out.append(f'{inner}<site name="{fr.name}" pos="{_vec(P.translation)}" quat="{_quat(P.rotation)}" '
                       'size="0.003"/>')
            out.append(f'{inner}<geom name="{side}_sole" type="box" size="{_vec(half)}" pos="{_vec(centre)}" '
                       f'quat="{_quat(P.rotation)}" contype="2" conaffinity="1" condim="3" '
                       f'friction="{_f(friction)} 0.005 0.0001" solref="{_f(SOLREF[0])} {_f(SOLREF[1])}" '
                       f'mass="0" rgba="0.2 0.2 0.2 1"/>')
        for c in children.get(j, []):
            out.extend(body(c, inner))
        out.append(f"{indent}</body>")
        return out

    acts = []
    for k, name in enumerate(robot.joint_names):
        acts.append(f'    <position name="{name}" joint="{name}" kp="{_f(sp.kp[k])}" '
                    f'forcerange="{_f(-sp.force_limit[k])} {_f(sp.force_limit[k])}" forcelimited="true" '
                    f'ctrlrange="{_f(sp.ctrl_lo[k])} {_f(sp.ctrl_hi[k])}" ctrllimited="true"/>')
    lines = [
        f'<mujoco model="{robot.name}">',
        '  <compiler angle="radian" inertiafromgeom="false" boundmass="0" boundinertia="0" autolimits="true"/>',
        f'  <option timestep="{_f(timestep)}" gravity="{_vec(g)}" integrator="implicitfast" cone="elliptic"/>',
        '  <worldbody>',
        f'    <geom name="floor" type="plane" size="0 0 0.05" contype="1" conaffinity="2" condim="3" '
        f'friction="{_f(friction)} 0.005 0.0001" solref="{_f(SOLREF[0])} {_f(SOLREF[1])}"/>',
        *body(1, "    "),
        '  </worldbody>',
        '  <actuator>', *acts, '  </actuator>',
        '</mujoco>',
    ]
    return "\n".join(lines) + "\n"


def mujoco_model(robot: Robot, *, timestep: float = TIMESTEP, friction: float = FRICTION) -> SimModel:
    """The compiled :class:`SimModel` of ``robot``, cached per folder, file mtimes and options."""
    folder = Path(robot.folder)
    stamp = tuple(Path(p).stat().st_mtime_ns if Path(p).is_file() else 0 for p in (robot.toml_path, robot.urdf_path))
    return _cached(str(folder), stamp, float(timestep), float(friction), robot)


_CACHE: dict[tuple, SimModel] = {}


def _cached(folder: str, stamp: tuple, timestep: float, friction: float, robot: Robot) -> SimModel:
    key = (folder, stamp, timestep, friction, robot.name, robot.joint_names)
    hit = _CACHE.get(key)
    if hit is None:
        hit = _compile(robot, timestep=timestep, friction=friction)
        if len(_CACHE) > 32:
            _CACHE.pop(next(iter(_CACHE)))
        _CACHE[key] = hit
    return hit


def check_inertias(robot: Robot) -> None:
    """Raise :class:`RobotError` naming the URDF link when a body with mass has a rotational inertia MuJoCo refuses
    (not positive definite: a URDF ``<inertia>`` left at zero, as some published models do for some links).  The
    planners do not need it; a simulation does, and no value is made up for it."""
    from gait_designer.robots.errors import RobotError

    model = robot.model
    for j in range(1, model.njoints):
        inertia = model.inertias[j]
        eig = np.linalg.eigvalsh(np.asarray(inertia.inertia, dtype=float))
        if inertia.mass > 0.0 and eig[0] <= 1e-12 * max(1.0, float(inertia.mass)):
            link = next((f.name for f in model.frames if f.parentJoint == j and f.type == pin.FrameType.BODY),
                        model.names[j])
            raise RobotError(f"link '{link}' has {inertia.mass:.3g} kg but no positive rotational inertia "
                             f"(eigenvalues {', '.join(f'{e:.2g}' for e in eig)} kg m²), which a physics simulation "
                             "needs; give its <inertial> an <inertia> (e.g. that of its shape: a box of mass m and "
                             "sides a, b, c has ixx = m (b² + c²)/12 …) and simulate again", path=robot.urdf_path)


def _compile(robot: Robot, *, timestep: float, friction: float) -> SimModel:
    check_inertias(robot)
    sp = servo_params(robot)
    xml = build_xml(robot, timestep=timestep, friction=friction, servos=sp)
    m = mujoco.MjModel.from_xml_string(xml)
    names = tuple(robot.joint_names)
    qpos_adr = np.array([m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, n)] for n in names], dtype=int)
    dof_adr = np.array([m.jnt_dofadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, n)] for n in names], dtype=int)
    pm = robot.model
    body_ids = np.zeros(pm.njoints, dtype=int)
    for j in range(1, pm.njoints):
        body_ids[j] = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, _body_name(pm, j))
    for k, n in enumerate(names):
        a = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, n)
        if a != k:
            raise RuntimeError(f"actuator order mismatch for {n}")
    sole_geoms = {s: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, f"{s}_sole") for s in robot.legs}
    sole_sites = {s: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, robot.legs[s].sole_frame) for s in robot.legs}
    return SimModel(model=m, xml=xml, joint_names=names, qpos_adr=qpos_adr, dof_adr=dof_adr, body_ids=body_ids,
                    sole_geoms=sole_geoms, sole_sites=sole_sites,
                    floor_geom=mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "floor"), servos=sp)


def set_configuration(sm: SimModel, data: Any, base: np.ndarray, q: np.ndarray) -> None:
    """Write our base pose ``x y z qw qx qy qz`` (MuJoCo's free-joint order too) and joint angles into ``data.qpos``."""
    b = np.asarray(base, dtype=float)
    data.qpos[:7] = b
    data.qpos[sm.qpos_adr] = np.asarray(q, dtype=float)
