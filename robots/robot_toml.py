"""The commented robot.toml text of an inferred robot (``robots.robot_init``), as ``robot init`` writes it."""
from __future__ import annotations

import json
import math

from gait_designer.robots.model import SIDES
from gait_designer.robots.robot_init import InferredLeg, InferredRobot

__all__ = ["robot_toml_text"]


def _num(x: float) -> str:
    text = f"{x:.9g}"
    return "0.0" if text in ("0", "-0") else text if any(c in text for c in ".e") else text + ".0"


def _list(values) -> str:
    return "[" + ", ".join(_num(float(v)) for v in values) + "]"


def _leg_lines(leg: InferredLeg) -> list[str]:
    roles = ", ".join(f"{j}: {r}{'' if s > 0 else ' (negative axis)'}" for j, r, s in zip(leg.joints, leg.roles,
                                                                                             leg.signs))
    out = [f"[legs.{leg.side}]", f"# read from the zero pose: {roles}",
           f"joints = {json.dumps(list(leg.joints))}"]
    if leg.sole_xyz is None:
        out.append(f"sole_frame = {json.dumps(leg.sole_frame)}   # a level URDF frame at the sole centre")
    else:
        out += [f"sole_frame = {json.dumps(leg.sole_frame)}   # the foot link; the sole centre is placed in its frame:",
                f"sole_xyz = {_list(leg.sole_xyz)}   # [m] the centre of the foot's lowest face",
                f"sole_rpy = {_list(leg.sole_rpy)}   # [rad] so the sole frame is level, x forward"]
    cx, cy, cz = leg.sole_centre
    out += [f"# sole {1000 * leg.sole_size[0]:.1f} x {1000 * leg.sole_size[1]:.1f} mm, centre at "
            f"({1000 * cx:.1f}, {1000 * cy:.1f}, {1000 * cz:.1f}) mm from the root frame at the zero pose", ""]
    return out


def _servo_lines(robot: InferredRobot) -> list[str]:
    if not robot.servos:
        return ["# No [servos.<joint>] entries: the joint tables export angles only.  Run `robot init` with",
                "# --servo TYPE to fill them from the URDF's <limit> tags, or write them (CONTRACT: robot.toml).", ""]
    out = ["# Servo map from the URDF's <limit> tags (angle, velocity, effort = stall torque); ids in chain order.",
           "# Set direction and offset_deg to your servos' mounting before exporting a table.", ""]
    for joint, entry in robot.servos.items():
        out.append(f"[servos.{json.dumps(joint) if not joint.replace('_', '').isalnum() else joint}]")
        for key, value in entry.items():
            text = json.dumps(value) if isinstance(value, str) else str(value) if isinstance(value, int) \
                else _num(value)
            out.append(f"{key} = {text}")
        out.append("")
    return out


def _facing(yaw: float) -> str:
    """Where a root link turned by ``yaw`` [rad] in the walking frame points its x axis, in words."""
    deg = round(math.degrees(yaw)) % 360
    return {180: "backwards", 90: "to the robot's left", 270: "to the robot's right"}.get(deg, f"{deg}° from forward")


def robot_toml_text(robot: InferredRobot, *, urdf: str, stand_com_height: float | None = None) -> str:
    """The robot.toml of ``robot``; ``urdf`` the path written to its ``urdf`` key (relative to the file or
    absolute); ``stand_com_height`` [m], when given, is shown as the derived value in a comment."""
    lines = [f"# {robot.name}: inferred by `gait-designer robot init` from {robot.urdf_path.name}.",
             "# Every value below was read from the URDF at its zero pose; edit what does not match your robot.",
             f"name = {json.dumps(robot.name)}", f"urdf = {json.dumps(urdf)}", ""]
    if robot.root_yaw:
        lines += [f"[root]   # the URDF root link faces {_facing(robot.root_yaw)}: its orientation in the robot's "
                  "walking frame", "# (x forward, y left, z up), read from the knees' flexion; the frames below "
                  "are in that frame",
                  f"rpy = [0.0, 0.0, {robot.root_yaw!r}]   # [rad] roll, pitch, yaw", ""]
    for side in SIDES:
        lines += _leg_lines(robot.legs[side])
    lines += ["[sole]   # the smaller of the two feet's lowest faces",
              f"length = {_num(round(robot.sole_length, 6))}   # along x [m]",
              f"width = {_num(round(robot.sole_width, 6))}    # along y [m]", ""]
    stand = "" if stand_com_height is None else f" (derived: {stand_com_height:.4f} m)"
    lines += ["# [stand] com_height is derived when absent: the COG height with each leg's hip-to-ankle distance",
              f"# at 0.93 of the stretched leg{stand}.  Uncomment to set it yourself:",
              "# [stand]", "# com_height = 0.2", ""]
    if robot.held:
        lines += [f"# Held by the planners (outside the legs), at zero unless [hold] says: {', '.join(robot.held)}"]
        if robot.hold:
            lines += ["# Zero lies at (or near) a URDF limit of these, so they are held inside it [deg]:", "[hold]",
                      *(f"{n} = {_num(v)}" for n, v in robot.hold.items()), ""]
        else:
            lines += ["# To hold some of them elsewhere (arms out, say), uncomment and give degrees:",
                      "# [hold]", f"# {robot.held[0]} = 0.0", ""]
    if robot.locked:
        lines += [f"# Locked at zero when loading (not 1-DOF joints): {', '.join(robot.locked)}", ""]
    lines += _servo_lines(robot)
    lines += ["[info]   # figures read from the URDF, for display", f"dof = {robot.dof}",
              f"mass_kg = {_num(round(robot.mass, 4))}", f"leg_length_m = {_num(round(robot.leg_length, 4))}",
              f"source = {json.dumps('robot init from ' + robot.urdf_path.name)}", ""]
    return "\n".join(lines)
