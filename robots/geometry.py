"""Standing geometry of a robot model: height, leg length, waist height, crouched COM height.

All quantities are taken at the zero pose (every joint at 0, the waist at the
world origin with identity orientation) and then measured from the floor, the
floor being the height of the lower sole frame:

    standing_height       = max over visuals of the top of the visual - z_sole   [m]
    leg_length            = mean over legs of z_hip_pitch_joint - z_sole         [m]
    standing_waist_height = z_waist - z_sole                                      [m]

:func:`standing_height` is the project's one notion of a robot's height (the
``height_m`` of ``gait-designer robots --json``).  The ``height_m`` of a
``robot.toml``'s ``[info]`` table is the figure a paper publishes, kept for
display and tests only.

Visual tops come from the URDF primitives: a box of size s placed with
rotation R at centre c reaches c_z + 1/2 sum_j |R_zj| s_j; a cylinder of
radius r, length h, axis a reaches c_z + |a_z| h/2 + r sqrt(1 - a_z^2); a
sphere c_z + r.  Meshes are read with trimesh when their file resolves
(``package://pkg/path`` beside the URDF); otherwise their origin stands in.
"""
from __future__ import annotations

import functools
import math
import re
from dataclasses import dataclass
from pathlib import Path

import defusedxml.ElementTree as SafeET
import numpy as np
import pinocchio as pin
from defusedxml import DefusedXmlException

from gait_designer.robots.errors import KinematicsError, RobotError
from gait_designer.robots.model import Robot

__all__ = [
    "Visual", "crouch_com_height", "crouch_configuration", "hip_pitch_joint", "leg_length", "resolve_mesh",
    "shape_points", "standing_height", "standing_waist_height", "urdf_shapes", "urdf_visuals", "visual_z_range",
]


@dataclass(frozen=True)
class Visual:
    """One ``<visual>`` of a URDF link: ``shape`` box|cylinder|sphere|mesh, placement in the link frame."""

    link: str
    shape: str
    size: tuple[float, ...]
    xyz: np.ndarray
    rotation: np.ndarray
    vertices: np.ndarray | None = None  # mesh vertices in the visual frame (scaled), when loadable


MESH_SEARCH_DEPTH = 4   # ancestor folders of the URDF searched for package:// meshes


def _floats(text: str | None, n: int, default: float = 0.0) -> tuple[float, ...]:
    if text is None:
        return (default,) * n
    values = tuple(float(v) for v in text.split())
    return values if len(values) == n else (default,) * n


def _rpy_matrix(rpy: tuple[float, ...]) -> np.ndarray:
    return np.asarray(pin.rpy.rpyToMatrix(*rpy))


def resolve_mesh(filename: str, urdf_dir: Path) -> Path | None:
    """A mesh file of the URDF: ``package://pkg/rest`` is looked for in the URDF's folder and its ancestors (a
    folder named ``pkg`` holding ``rest``, or ``rest`` / ``pkg/rest`` below one), up to ``MESH_SEARCH_DEPTH``
    levels up; a plain path is relative to the URDF's folder."""
    name = filename[len("file://"):] if filename.startswith("file://") else filename
    if name.startswith("package://"):
        pkg, _, rest = name[len("package://"):].partition("/")
        folders = [urdf_dir, *list(urdf_dir.parents)[:MESH_SEARCH_DEPTH]]
        candidates = [c for a in folders for c in ((a / rest) if a.name == pkg else None, a / rest, a / pkg / rest)
                      if c is not None]
    else:
        path = Path(name)
        candidates = [path if path.is_absolute() else urdf_dir / path]
    return next((c for c in candidates if c.is_file()), None)


#: a COLLADA file's declared up axis → the rotation that puts it on z, as URDF viewers and simulators read it
#: (trimesh leaves the file's coordinates as they are)
COLLADA_UP: dict[str, np.ndarray] = {
    "Y": np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]]),      # +90° about x: y → z
    "X": np.array([[0.0, -1.0, 0.0], [0.0, 0.0, -1.0], [1.0, 0.0, 0.0]]),     # x → z (and y → −x)
}
_UP_AXIS = re.compile(rb"<up_axis>\s*([XYZ])_UP\s*</up_axis>")


def collada_up(path: Path) -> np.ndarray | None:
    """The rotation (3, 3) from a ``.dae`` file's declared ``<up_axis>`` (Y_UP or X_UP) to z up, or None (Z_UP, no
    declaration, another format).  Read from the file's first 64 kB, its ``<asset>``."""
    if path.suffix.lower() != ".dae":
        return None
    try:
        with path.open("rb") as f:
            head = f.read(65536)
    except OSError:
        return None
    m = _UP_AXIS.search(head)
    return COLLADA_UP.get(m.group(1).decode()) if m else None


def _mesh_vertices(path: Path | None, scale: tuple[float, ...]) -> np.ndarray | None:
    if path is None:
        return None
    try:
        import trimesh

        mesh = trimesh.load(str(path), force="mesh")
        vertices = np.asarray(mesh.vertices, dtype=float)
    except Exception:  # an unreadable mesh falls back to its origin
        return None
    if vertices.ndim != 2 or vertices.shape[0] == 0:
        return None
    up = collada_up(path)
    if up is not None:
        vertices = vertices @ up.T
    return vertices * np.asarray(scale, dtype=float)


@functools.lru_cache(maxsize=64)
def _visuals_cached(urdf_path: str, _mtime: int, kind: str = "visual") -> tuple[Visual, ...]:
    try:
        root = SafeET.parse(urdf_path).getroot()
    except (SafeET.ParseError, DefusedXmlException, OSError) as exc:
        raise RobotError(f"cannot read the URDF {kind}s ({exc})", path=urdf_path) from None
    urdf_dir = Path(urdf_path).parent
    visuals: list[Visual] = []
    for link in root.iter("link"):
        for vis in link.findall(kind):
            origin = vis.find("origin")
            xyz = np.asarray(_floats(origin.get("xyz") if origin is not None else None, 3))
            rot = _rpy_matrix(_floats(origin.get("rpy") if origin is not None else None, 3))
            geom = vis.find("geometry")
            if geom is None or len(geom) == 0:
                continue
            g = geom[0]
            if g.tag == "box":
                visuals.append(Visual(link.get("name"), "box", _floats(g.get("size"), 3), xyz, rot))
            elif g.tag == "cylinder":
                visuals.append(Visual(link.get("name"), "cylinder",
                                      (float(g.get("radius", 0)), float(g.get("length", 0))), xyz, rot))
            elif g.tag == "sphere":
                visuals.append(Visual(link.get("name"), "sphere", (float(g.get("radius", 0)),), xyz, rot))
            elif g.tag == "mesh":
                scale = _floats(g.get("scale"), 3, 1.0)
                verts = _mesh_vertices(resolve_mesh(g.get("filename", ""), urdf_dir), scale)
                visuals.append(Visual(link.get("name"), "mesh", scale, xyz, rot, verts))
    return tuple(visuals)


def urdf_visuals(robot: Robot) -> tuple[Visual, ...]:
    """The visuals of the robot's URDF (parsed once per file version)."""
    path = robot.urdf_path
    return _visuals_cached(str(path), path.stat().st_mtime_ns)


def urdf_shapes(urdf_path: Path, kind: str = "collision") -> tuple[Visual, ...]:
    """The ``<collision>`` (or ``<visual>``) shapes of a URDF file, as :class:`Visual` records."""
    if kind not in ("collision", "visual"):
        raise ValueError(f"kind must be 'collision' or 'visual', got {kind!r}")
    return _visuals_cached(str(urdf_path), Path(urdf_path).stat().st_mtime_ns, kind)


def shape_points(shape: Visual) -> np.ndarray:
    """Points ``(K, 3)`` [m] of a shape in its link's frame that bound it: box corners, a cylinder's rims
    (16 points each), a sphere's six poles, a mesh's vertices (its origin when the mesh did not load)."""
    if shape.shape == "box":
        half = np.asarray(shape.size, dtype=float) / 2
        local = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * half
    elif shape.shape == "cylinder":
        r, h = shape.size
        a = np.linspace(0.0, 2 * math.pi, 16, endpoint=False)
        rim = np.stack([r * np.cos(a), r * np.sin(a)], axis=1)
        local = np.concatenate([np.c_[rim, np.full(16, -h / 2)], np.c_[rim, np.full(16, h / 2)]])
    elif shape.shape == "sphere":
        local = np.vstack([np.eye(3), -np.eye(3)]) * shape.size[0]
    else:
        local = shape.vertices if shape.vertices is not None else np.zeros((1, 3))
    return shape.xyz + local @ shape.rotation.T


def _zero_pose(robot: Robot) -> tuple[pin.Model, pin.Data]:
    model = robot.model
    data = model.createData()
    q = pin.neutral(model)
    pin.forwardKinematics(model, data, q)
    pin.updateFramePlacements(model, data)
    return model, data


def _sole_z(robot: Robot, data: pin.Data) -> float:
    return min(float(data.oMf[leg.frame_id].translation[2]) for leg in robot.legs.values())


def _visual_z_range(visual: Visual, placement: pin.SE3) -> tuple[float, float]:
    """Lowest and highest z [m] of one visual given its link's world placement."""
    rot = placement.rotation @ visual.rotation
    centre = placement.rotation @ visual.xyz + placement.translation
    if visual.shape == "box":
        half = 0.5 * float(np.abs(rot[2]) @ np.asarray(visual.size))
    elif visual.shape == "cylinder":
        r, h = visual.size
        az = min(abs(float(rot[2, 2])), 1.0)
        half = az * h / 2 + r * math.sqrt(max(0.0, 1.0 - az * az))
    elif visual.shape == "sphere":
        half = visual.size[0]
    elif visual.vertices is not None:
        z = (visual.vertices @ rot.T)[:, 2] + centre[2]
        return float(z.min()), float(z.max())
    else:
        half = 0.0
    return float(centre[2]) - half, float(centre[2]) + half


def visual_z_range(robot: Robot) -> tuple[float, float]:
    """Lowest and highest point [m] of all visuals at the zero pose, soles on the floor (z = 0)."""
    model, data = _zero_pose(robot)
    floor = _sole_z(robot, data)
    lows, highs = [], []
    for vis in urdf_visuals(robot):
        if not model.existFrame(vis.link, pin.BODY):
            continue
        lo, hi = _visual_z_range(vis, data.oMf[model.getFrameId(vis.link, pin.BODY)])
        lows.append(lo)
        highs.append(hi)
    if not highs:  # no visuals: the frame origins stand in
        zs = [float(f.translation[2]) for f in data.oMf]
        return min(zs) - floor, max(zs) - floor
    return min(lows) - floor, max(highs) - floor


def standing_height(robot: Robot) -> float:
    """The robot's height [m]: the top of its highest visual at the zero pose (upright, straight legs), soles on
    the floor.

    Computed from the URDF (visual primitives and meshes), so it holds for any
    robot folder; it is not the published ``info["height_m"]`` of ``robot.toml``
    (within 2 % of it for the shipped robots), nor the waist height
    (:func:`standing_waist_height`) or a centre-of-mass height.
    """
    return visual_z_range(robot)[1]


def hip_pitch_joint(robot: Robot, side: str) -> str:
    """The hip-pitch joint of a leg: the joint just above the knee."""
    joints = robot.legs[side].joints
    return joints[len(joints) - 4]


def leg_length(robot: Robot) -> float:
    """Mean over both legs of the height [m] of the hip centre (the hip-pitch joint origin) over the sole, zero pose."""
    model, data = _zero_pose(robot)
    lengths = []
    for side, leg in robot.legs.items():
        hip = data.oMi[model.getJointId(hip_pitch_joint(robot, side))].translation
        lengths.append(float(hip[2] - data.oMf[leg.frame_id].translation[2]))
    return float(np.mean(lengths))


def standing_waist_height(robot: Robot) -> float:
    """Height [m] of the waist (root joint) origin over the floor at the zero pose, soles on the floor."""
    _, data = _zero_pose(robot)
    return float(data.oMi[1].translation[2]) - _sole_z(robot, data)


def crouch_configuration(robot: Robot, ratio: float) -> np.ndarray:
    """Pinocchio configuration of a symmetric bent-knee stance, soles flat on the floor (z = 0).

    Each leg's hip-pitch-to-ankle-pitch distance becomes ``ratio`` times its zero-pose
    value d0 with the ankle kept below the hip.  With thigh l1 and shank l2 (joint
    origin distances), d = ratio d0:

        knee  theta = pi - acos((l1^2 + l2^2 - d^2) / (2 l1 l2))
        hip   phi   = -atan2(l2 sin theta, l1 + l2 cos theta)
        ankle psi   = -(phi + theta)                (sole parallel to the floor)

    Assumes the project's conventions (pitch axes +y, positive knee = flexion) and
    raises :class:`KinematicsError` when the result breaks a joint limit or does not
    keep the soles flat and below the hips.
    """
    if not 0.0 < ratio <= 1.0:
        raise KinematicsError(f"ratio {ratio!r}: expected 0 < ratio <= 1 "
                              "(hip-to-ankle distance over the stretched leg)")
    model, data0 = _zero_pose(robot)
    q = pin.neutral(model)
    for leg in robot.legs.values():
        n = len(leg.joints)
        ids = [model.getJointId(leg.joints[n - k]) for k in (4, 3, 2)]
        ph, pk, pa = (data0.oMi[i].translation for i in ids)
        l1, l2, d0 = float(np.linalg.norm(pk - ph)), float(np.linalg.norm(pa - pk)), float(np.linalg.norm(pa - ph))
        d = ratio * d0
        cos_k = (l1 * l1 + l2 * l2 - d * d) / (2 * l1 * l2)
        theta = math.pi - math.acos(max(-1.0, min(1.0, cos_k)))
        phi = -math.atan2(l2 * math.sin(theta), l1 + l2 * math.cos(theta))
        for jid, angle in zip(ids, (phi, theta, -(phi + theta))):
            iq = model.joints[jid].idx_q
            if not model.lowerPositionLimit[iq] - 1e-9 <= angle <= model.upperPositionLimit[iq] + 1e-9:
                raise KinematicsError(f"crouch ratio {ratio}: joint '{model.names[jid]}' needs "
                                      f"{math.degrees(angle):.1f} deg, outside its limits; choose a ratio closer to 1")
            q[iq] = angle
    data = model.createData()
    pin.forwardKinematics(model, data, q)
    pin.updateFramePlacements(model, data)
    q[2] = -_sole_z(robot, data)
    pin.forwardKinematics(model, data, q)
    pin.updateFramePlacements(model, data)
    for side, leg in robot.legs.items():
        rot0, rot = data0.oMf[leg.frame_id].rotation, data.oMf[leg.frame_id].rotation
        hip_id = model.getJointId(hip_pitch_joint(robot, side))
        dx0 = data0.oMf[leg.frame_id].translation[0] - data0.oMi[hip_id].translation[0]
        dx = data.oMf[leg.frame_id].translation[0] - data.oMi[hip_id].translation[0]
        if not np.allclose(rot, rot0, atol=1e-6) or abs(dx - dx0) > 1e-6:
            raise KinematicsError(f"the {side} leg of '{robot.name}' does not follow the pitch conventions "
                                  "(axes +y, positive knee = flexion); the crouch is undefined for it")
    return q


def crouch_com_height(robot: Robot, ratio: float = 0.93) -> float:
    """Height [m] of the centre of mass over the floor in :func:`crouch_configuration`."""
    q = crouch_configuration(robot, ratio)
    data = robot.model.createData()
    return float(pin.centerOfMass(robot.model, data, q)[2])
