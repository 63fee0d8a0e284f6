"""Robot folders: ``robot.toml`` beside a URDF, loaded into a pinocchio model.

A robot folder holds a ``robot.toml`` (schema in the project's CONTRACT) and
the URDF it names.  :func:`load_robot` parses both and returns a
:class:`Robot`: the pinocchio ``Model`` with a free-flyer root (the waist),
the legs, the sole, the optional standing height and the servo map.

Model and data are kept apart, as in pinocchio's examples: a ``Robot`` never
holds a ``pin.Data``; functions that need one make it from ``robot.model``.

Joints that are not 1-DOF (continuous joints, mimic joints the URDF parser
cannot honour) are locked at zero with ``pin.buildReducedModel`` so that
URDFs written by other projects load; they are reported in
``Robot.locked_joints``.
"""
from __future__ import annotations

import functools
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from gait_designer.robots.errors import RobotError, UnknownRobotError
from gait_designer.robots.servos import SERVO_TYPES, Servo
from gait_designer.robots.urdf_model import pinocchio_model, root_rotation, turn_root

__all__ = ["ROBOTS_DIR", "SHIPPED_ROBOTS", "SIDES", "Leg", "Robot", "list_robots", "load_robot", "robot_folder"]

ROBOTS_DIR = Path(__file__).resolve().parent
SHIPPED_ROBOTS: tuple[str, ...] = ("mk1", "mk2", "mk3", "mk4", "mk5", "hoap1")
SIDES: tuple[str, ...] = ("left", "right")


@dataclass(frozen=True)
class Leg:
    """One leg: its joints from hip to ankle and its sole frame.

    ``columns`` are the indices of the leg joints in the robot's joint columns
    (``Robot.joint_names``); ``frame_id`` is the pinocchio frame id of the sole.
    """

    side: str
    joints: tuple[str, ...]
    sole_frame: str
    columns: tuple[int, ...]
    frame_id: int

    @property
    def knee(self) -> str:
        """The knee joint: the joint after the two (5-joint leg) or three (6-joint leg) hip joints."""
        return self.joints[len(self.joints) - 3]


@dataclass(frozen=True)
class Robot:
    """A robot model loaded from a folder.

    ``model`` is a pinocchio model with a free-flyer root, so a configuration is
    ``[x, y, z, qx, qy, qz, qw, q_1 ... q_J]``; ``joint_names`` lists the
    actuated joints in column order (pinocchio's order, depth first).
    ``servo_stiffness`` holds the ``stiffness_Nm_per_rad`` overrides of the
    servo map ({joint: N m/rad}, used by the simulation's servo model);
    ``defaults`` the ``[defaults]`` table: parameter defaults of this robot
    ({name: number or choice}) that the planners use where the user sets none;
    ``planner_defaults`` its ``[defaults.<planner>]`` sub-tables ({planner: {name:
    number or choice}}), one planner's defaults, which take precedence over the others
    (the shipped robots' are findings of the physics check); ``paper_defaults`` the
    ``[paper.<planner>]`` tables: the walking settings a paper gives for this robot and
    planner, its defaults after ``defaults`` and before ``planner_defaults``; ``hold``
    the ``[hold]`` table: joints outside the legs and the angle [rad] the planners hold them at
    (0 for the others, :attr:`hold_q`); ``limits``
    the ``[limits]`` table (``step_length_max_m``), checked by the planners' evaluation; ``root_rotation``
    the ``[root] rpy``: the URDF root link's orientation (3, 3) in the walking frame that ``model``'s root
    joint carries (``robots.urdf_model``; a viewer of the URDF poses its root link at base · root_rotation).
    """

    name: str
    folder: Path
    toml_path: Path
    urdf_path: Path
    model: pin.Model = field(repr=False, compare=False)
    joint_names: tuple[str, ...]
    legs: dict[str, Leg]
    sole_length: float
    sole_width: float
    stand_com_height: float | None
    servos: dict[str, Servo]
    info: dict[str, Any]
    locked_joints: tuple[str, ...] = ()
    servo_stiffness: dict[str, float] = field(default_factory=dict)
    defaults: dict[str, float | str] = field(default_factory=dict)
    planner_defaults: dict[str, dict[str, float | str]] = field(default_factory=dict)
    paper_defaults: dict[str, dict[str, float | str]] = field(default_factory=dict)
    hold: dict[str, float] = field(default_factory=dict)
    limits: dict[str, float] = field(default_factory=dict)
    root_rotation: np.ndarray = field(default_factory=lambda: np.eye(3), repr=False, compare=False)

    @property
    def hold_q(self) -> np.ndarray:
        """Joint angles ``(J,)`` [rad] the planners hold the joints outside the legs at: ``[hold]``, else 0."""
        q = np.zeros(len(self.joint_names))
        for joint, angle in self.hold.items():
            q[self.joint_names.index(joint)] = angle
        return q

    @property
    def dof(self) -> int:
        """Number of actuated joints."""
        return len(self.joint_names)

    @property
    def mass(self) -> float:
        """Total mass [kg]."""
        return float(sum(inertia.mass for inertia in self.model.inertias))

    @property
    def lower_limits(self) -> np.ndarray:
        """Joint lower limits [rad], column order."""
        return np.asarray(self.model.lowerPositionLimit[7:], dtype=float)

    @property
    def upper_limits(self) -> np.ndarray:
        """Joint upper limits [rad], column order."""
        return np.asarray(self.model.upperPositionLimit[7:], dtype=float)

    @property
    def velocity_limits(self) -> np.ndarray:
        """Joint speed limits [rad/s], column order (the URDF's, else the servo map's, else inf)."""
        v = np.asarray(self.model.velocityLimit[6:], dtype=float).copy()
        for j, name in enumerate(self.joint_names):
            if name in self.servos:
                v[j] = self.servos[name].max_speed_rad_s
            elif not np.isfinite(v[j]) or v[j] <= 0:
                v[j] = np.inf
        return v

    @functools.cached_property
    def zero_pose_soles(self) -> dict[str, np.ndarray]:
        """Sole-centre positions [m] at the zero pose with the waist at the origin."""
        data = self.model.createData()
        pin.framesForwardKinematics(self.model, data, pin.neutral(self.model))
        return {side: np.array(data.oMf[leg.frame_id].translation) for side, leg in self.legs.items()}

    @property
    def tread(self) -> float:
        """Lateral distance between the sole centres at the zero pose [m]."""
        soles = self.zero_pose_soles
        return float(abs(soles["left"][1] - soles["right"][1]))

    def column(self, joint: str) -> int:
        """Column of ``joint`` in ``joint_names``."""
        try:
            return self.joint_names.index(joint)
        except ValueError:
            raise RobotError(f"no actuated joint named '{joint}'", path=self.urdf_path) from None


def robot_folder(name_or_path: str | Path) -> Path:
    """The folder of a shipped robot's name, or of a path to a folder or to its ``robot.toml``."""
    text = str(name_or_path)
    if text in SHIPPED_ROBOTS:
        return ROBOTS_DIR / text
    path = Path(text).expanduser()
    if path.is_file() and path.name == "robot.toml":
        return path.resolve().parent
    if path.is_dir():
        if not (path / "robot.toml").is_file():
            raise RobotError("this folder has no robot.toml; add one (see the CONTRACT's robot folder schema)",
                             path=path)
        return path.resolve()
    raise UnknownRobotError(
        f"unknown robot '{text}': give one of {', '.join(SHIPPED_ROBOTS)} or a folder holding a robot.toml"
    )


def load_robot(name_or_path: str | Path) -> Robot:
    """Load a shipped robot by name, or a user's robot folder by path.

    Results are cached per folder and file modification time, so repeated
    calls are cheap and an edited ``robot.toml`` is re-read.
    """
    folder = robot_folder(name_or_path)
    toml_path = folder / "robot.toml"
    urdf_guess = _urdf_path_of(toml_path, _read_toml(toml_path))
    stamp = (toml_path.stat().st_mtime_ns, urdf_guess.stat().st_mtime_ns if urdf_guess.is_file() else 0)
    return _load_cached(str(folder), stamp)


def list_robots() -> list[Robot]:
    """The shipped robots, in the papers' order."""
    return [load_robot(name) for name in SHIPPED_ROBOTS]


@functools.lru_cache(maxsize=64)
def _load_cached(folder: str, _stamp: tuple[int, int]) -> Robot:
    return _build(Path(folder))


def _read_toml(path: Path) -> dict[str, Any]:
    try:
        with path.open("rb") as f:
            return tomllib.load(f)
    except FileNotFoundError:
        raise RobotError("file not found", path=path) from None
    except tomllib.TOMLDecodeError as exc:
        raise RobotError(f"not valid TOML ({exc}); fix the syntax", path=path) from None


def _urdf_path_of(toml_path: Path, data: dict[str, Any]) -> Path:
    urdf = data.get("urdf")
    if not isinstance(urdf, str) or not urdf:
        raise RobotError("expected a string: the URDF file, relative to robot.toml or absolute",
                         path=toml_path, key="urdf")
    path = Path(urdf).expanduser()
    return path if path.is_absolute() else (toml_path.parent / path).resolve()


def _build(folder: Path) -> Robot:
    toml_path = folder / "robot.toml"
    data = _read_toml(toml_path)
    urdf_path = _urdf_path_of(toml_path, data)
    if not urdf_path.is_file():
        raise RobotError(f"the URDF '{urdf_path}' does not exist", path=toml_path, key="urdf")
    model, locked = pinocchio_model(urdf_path)
    root_rot = _root(toml_path, data)
    model = turn_root(model, root_rot)
    joint_names = tuple(model.names[2:])  # names[0] is the universe, names[1] the free-flyer root
    legs = {side: _leg(toml_path, data, side, model, joint_names) for side in SIDES}
    _check_masses(urdf_path, model, legs)
    sole_length, sole_width = _sole(toml_path, data)
    stand = _table(toml_path, data, "stand", required=False)
    com_height = _positive(toml_path, stand, "stand.com_height", "com_height") if "com_height" in stand else None
    servos = _servos(toml_path, data, set(joint_names))
    stiffness = _servo_stiffness(toml_path, data)
    defaults, planner_defaults = _defaults(toml_path, data)
    paper_defaults = _paper_defaults(toml_path, data)
    hold = _hold(toml_path, data, model, joint_names, legs)
    limits = _limits(toml_path, data)
    name = data.get("name", folder.name)
    if not isinstance(name, str) or not name:
        raise RobotError("expected a non-empty string", path=toml_path, key="name")
    info = _table(toml_path, data, "info", required=False)
    return Robot(
        name=name, folder=folder, toml_path=toml_path, urdf_path=urdf_path, model=model,
        joint_names=joint_names, legs=legs, sole_length=sole_length, sole_width=sole_width,
        stand_com_height=com_height, servos=servos, info=dict(info), locked_joints=locked,
        servo_stiffness=stiffness, defaults=defaults, planner_defaults=planner_defaults,
        paper_defaults=paper_defaults, hold=hold, limits=limits, root_rotation=root_rot,
    )


def _root(path: Path, data: dict[str, Any]) -> np.ndarray:
    """The optional ``[root] rpy``: the URDF root link's orientation in the robot's walking frame."""
    table = _table(path, data, "root", required=False)
    unknown = sorted(set(table) - {"rpy"})
    if unknown:
        raise RobotError("unknown key; [root] takes rpy = [roll, pitch, yaw] (rad)", path=path,
                         key=f"root.{unknown[0]}")
    return root_rotation(_triple(path, table, "root", "rpy")) if "rpy" in table else np.eye(3)


LIMIT_KEYS = ("step_length_max_m",)


def _limits(path: Path, data: dict[str, Any]) -> dict[str, float]:
    """The optional ``[limits]`` table: the robot's known walking limits (positive numbers, ``LIMIT_KEYS``)."""
    table = _table(path, data, "limits", required=False)
    unknown = sorted(set(table) - set(LIMIT_KEYS))
    if unknown:
        raise RobotError(f"unknown limit; known: {', '.join(LIMIT_KEYS)}", path=path, key=f"limits.{unknown[0]}")
    return {k: _positive(path, table, f"limits.{k}", k) for k in table}


def _hold(path: Path, data: dict[str, Any], model: pin.Model, joint_names: tuple[str, ...],
          legs: dict[str, Leg]) -> dict[str, float]:
    """The optional ``[hold]`` table: ``joint = degrees`` for joints outside the legs, within their limits."""
    table = _table(path, data, "hold", required=False)
    in_legs = {j for leg in legs.values() for j in leg.joints}
    out: dict[str, float] = {}
    for joint, deg in table.items():
        key = f"hold.{joint}"
        if joint not in joint_names or joint in in_legs:
            raise RobotError("expected an actuated joint outside the legs (the planners move the legs)",
                             path=path, key=key)
        if isinstance(deg, bool) or not isinstance(deg, (int, float)) or not math.isfinite(deg):
            raise RobotError(f"expected an angle in degrees, got {deg!r}", path=path, key=key)
        iq = model.joints[model.getJointId(joint)].idx_q
        lo, hi = model.lowerPositionLimit[iq], model.upperPositionLimit[iq]
        rad = math.radians(float(deg))
        if not lo - 1e-9 <= rad <= hi + 1e-9:
            raise RobotError(f"{deg:g} deg is outside the joint's limits [{math.degrees(lo):.1f}, "
                             f"{math.degrees(hi):.1f}] deg", path=path, key=key)
        out[joint] = rad
    return out


def _check_masses(urdf_path: Path, model: pin.Model, legs: dict[str, Leg]) -> None:
    """A robot with mass, and a leg whose every joint carries some (the dynamics and the physics check need it)."""
    masses = np.array([inertia.mass for inertia in model.inertias])
    if not np.all(np.isfinite(masses)) or np.any(masses < 0):
        raise RobotError("a link has a negative or non-finite <mass>; fix its <inertial>", path=urdf_path)
    if masses.sum() <= 0:
        raise RobotError("the URDF has no masses: give its links <inertial> elements with <mass> and <inertia>",
                         path=urdf_path)
    below = masses.copy()
    for jid in range(model.njoints - 1, 1, -1):
        below[model.parents[jid]] += below[jid]
    for leg in legs.values():
        for joint in leg.joints:
            if below[model.getJointId(joint)] <= 0:
                raise RobotError(f"nothing below joint '{joint}' has mass (zero-mass links); give the leg's links "
                                 "<inertial> elements with their masses", path=urdf_path)


def _table(path: Path, data: dict[str, Any], key: str, *, required: bool = True) -> dict[str, Any]:
    node: Any = data
    for part in key.split("."):
        if not isinstance(node, dict) or part not in node:
            if required:
                raise RobotError("missing table", path=path, key=key)
            return {}
        node = node[part]
    if not isinstance(node, dict):
        raise RobotError("expected a table", path=path, key=key)
    return node


def _positive(path: Path, table: dict[str, Any], key: str, name: str) -> float:
    value = table.get(name)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
        raise RobotError(f"expected a positive number, got {value!r}", path=path, key=key)
    return float(value)


def _leg(path: Path, data: dict[str, Any], side: str, model: pin.Model, joint_names: tuple[str, ...]) -> Leg:
    key = f"legs.{side}"
    table = _table(path, data, key)
    joints = table.get("joints")
    if not isinstance(joints, list) or not all(isinstance(j, str) for j in joints) or len(joints) not in (5, 6):
        raise RobotError("expected a list of 5 or 6 joint names, hip to ankle", path=path, key=f"{key}.joints")
    for j in joints:
        if j not in joint_names:
            raise RobotError(f"joint '{j}' is not an actuated joint of the URDF (it has: {', '.join(joint_names)})",
                             path=path, key=f"{key}.joints")
    sole = table.get("sole_frame")
    if not isinstance(sole, str) or not model.existFrame(sole):
        raise RobotError(f"expected the name of a URDF link or frame at the sole centre, got {sole!r}",
                         path=path, key=f"{key}.sole_frame")
    if "sole_xyz" in table or "sole_rpy" in table:
        sole = _add_sole_frame(path, table, key, model, side, sole)
    return Leg(side=side, joints=tuple(joints), sole_frame=sole,
               columns=tuple(joint_names.index(j) for j in joints), frame_id=int(model.getFrameId(sole)))


def _triple(path: Path, table: dict[str, Any], key: str, name: str) -> np.ndarray:
    value = table.get(name, [0.0, 0.0, 0.0])
    if (not isinstance(value, list) or len(value) != 3
            or not all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in value)):
        raise RobotError(f"expected a list of three numbers, got {value!r}", path=path, key=f"{key}.{name}")
    return np.asarray(value, dtype=float)


def _add_sole_frame(path: Path, table: dict[str, Any], key: str, model: pin.Model, side: str, link: str) -> str:
    """A frame ``<side>_sole_centre`` placed at ``sole_xyz`` [m] / ``sole_rpy`` [rad] in the frame ``link``."""
    xyz, rpy = _triple(path, table, key, "sole_xyz"), _triple(path, table, key, "sole_rpy")
    parent = model.frames[model.getFrameId(link)]
    placement = parent.placement * pin.SE3(pin.rpy.rpyToMatrix(*rpy), xyz)
    name = f"{side}_sole_centre"
    model.addFrame(pin.Frame(name, parent.parentJoint, model.getFrameId(link), placement, pin.FrameType.OP_FRAME))
    return name


def _sole(path: Path, data: dict[str, Any]) -> tuple[float, float]:
    table = _table(path, data, "sole")
    return _positive(path, table, "sole.length", "length"), _positive(path, table, "sole.width", "width")


_SERVO_KEYS: dict[str, type | tuple[type, ...]] = {
    "id": int, "type": str, "direction": int, "offset_deg": (int, float), "min_deg": (int, float),
    "max_deg": (int, float), "max_speed_rad_s": (int, float), "stall_torque_Nm": (int, float),
}
_OPTIONAL_SERVO_KEYS: tuple[str, ...] = ("stall_current_A", "voltage_V")   # positive numbers when present


def _servos(path: Path, data: dict[str, Any], joints: set[str]) -> dict[str, Servo]:
    table = _table(path, data, "servos", required=False)
    servos: dict[str, Servo] = {}
    ids: dict[int, str] = {}
    for joint, entry in table.items():
        key = f"servos.{joint}"
        if joint not in joints:
            raise RobotError("no actuated joint of that name in the URDF", path=path, key=key)
        if not isinstance(entry, dict):
            raise RobotError("expected a table", path=path, key=key)
        for name, kind in _SERVO_KEYS.items():
            value = entry.get(name)
            if value is None or isinstance(value, bool) or not isinstance(value, kind):
                wanted = "an integer" if kind is int else "a string" if kind is str else "a number"
                raise RobotError(f"expected {wanted}, got {value!r}", path=path, key=f"{key}.{name}")
        if entry["type"] not in SERVO_TYPES:
            raise RobotError(f"expected one of {', '.join(SERVO_TYPES)}, got {entry['type']!r}",
                             path=path, key=f"{key}.type")
        if entry["direction"] not in (1, -1):
            raise RobotError("expected 1 or -1", path=path, key=f"{key}.direction")
        if not entry["min_deg"] < entry["max_deg"]:
            raise RobotError("expected min_deg < max_deg", path=path, key=f"{key}.min_deg")
        for name in ("max_speed_rad_s", "stall_torque_Nm"):
            if entry[name] <= 0:
                raise RobotError("expected a positive number", path=path, key=f"{key}.{name}")
        optional = {name: _positive(path, entry, f"{key}.{name}", name) if name in entry else None
                    for name in _OPTIONAL_SERVO_KEYS}
        if entry["id"] in ids:
            raise RobotError(f"servo id {entry['id']} is also used by '{ids[entry['id']]}'", path=path, key=f"{key}.id")
        ids[entry["id"]] = joint
        servos[joint] = Servo(joint=joint, id=entry["id"], type=entry["type"], direction=entry["direction"],
                              offset_deg=float(entry["offset_deg"]), min_deg=float(entry["min_deg"]),
                              max_deg=float(entry["max_deg"]), max_speed_rad_s=float(entry["max_speed_rad_s"]),
                              stall_torque_Nm=float(entry["stall_torque_Nm"]), **optional)
    return servos


def _servo_stiffness(path: Path, data: dict[str, Any]) -> dict[str, float]:
    """The optional ``stiffness_Nm_per_rad`` of each ``[servos.<joint>]`` entry (a positive number)."""
    table = _table(path, data, "servos", required=False)
    return {joint: _positive(path, entry, f"servos.{joint}.stiffness_Nm_per_rad", "stiffness_Nm_per_rad")
            for joint, entry in table.items() if isinstance(entry, dict) and "stiffness_Nm_per_rad" in entry}


def _defaults(path: Path, data: dict[str, Any]) -> tuple[dict[str, float | str], dict[str, dict[str, float | str]]]:
    """The optional ``[defaults]`` table (parameter name → a finite number or a choice name) and its
    ``[defaults.<planner>]`` sub-tables (the same, for one planner).  Only the types are checked here; the
    planners check names and ranges (:func:`gait_designer.planners.common.params.resolve`)."""
    table = _table(path, data, "defaults", required=False)
    flat = {name: _default_value(path, f"defaults.{name}", value)
            for name, value in table.items() if not isinstance(value, dict)}
    per_planner = {planner: {name: _default_value(path, f"defaults.{planner}.{name}", value)
                             for name, value in sub.items()}
                   for planner, sub in table.items() if isinstance(sub, dict)}
    return flat, per_planner


def _paper_defaults(path: Path, data: dict[str, Any]) -> dict[str, dict[str, float | str]]:
    """The optional ``[paper.<planner>]`` tables: a paper's walking settings for this robot, one table per
    planner (name → a finite number or a choice name; names and ranges are checked by the planners)."""
    table = _table(path, data, "paper", required=False)
    flat = [name for name, value in table.items() if not isinstance(value, dict)]
    if flat:
        raise RobotError(f"a paper's setting belongs to a planner: move '{flat[0]}' into a [paper.<planner>] "
                         f"table", path=path, key=f"paper.{flat[0]}")
    return {planner: {name: _default_value(path, f"paper.{planner}.{name}", value) for name, value in sub.items()}
            for planner, sub in table.items()}


def _default_value(path: Path, key: str, value: Any) -> float | str:
    """``value`` of robot.toml key ``key`` as a default: a finite number (as float) or a non-empty choice name."""
    ok_number = isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
    if not (ok_number or (isinstance(value, str) and value)):
        raise RobotError(f"expected a number or a choice name, got {value!r}", path=path, key=key)
    return value if isinstance(value, str) else float(value)
