"""``gait-designer robot init URDF [--out FOLDER] [--servo TYPE] [--force]``: a robot folder from any URDF.

The robot.toml is inferred (:func:`gait_designer.robots.robot_init.infer_robot`),
loaded from a scratch copy to prove it loads and stands
(:func:`gait_designer.robots.stand.stand_configuration`), and only then
written, whole (``app.fileio.write_atomic``), beside the URDF or in
``--out``; the URDF and its meshes stay where they are (the robot.toml
names the URDF by a path relative to itself).
"""
from __future__ import annotations

import argparse
import dataclasses
import os
import tempfile
from pathlib import Path

from gait_designer.app.errors import AppError

__all__ = ["add_robot_parser", "cmd_robot"]


def add_robot_parser(sub: argparse._SubParsersAction) -> None:
    """The ``robot`` command and its ``init`` subcommand."""
    from gait_designer.robots.servos import SERVO_TYPES

    robot = sub.add_parser("robot", help="make a robot folder from a URDF (robot init)")
    actions = robot.add_subparsers(dest="robot_command", parser_class=type(robot))
    init = actions.add_parser("init", help="infer a robot.toml from a URDF: legs, joint roles, soles, servo limits")
    init.add_argument("urdf", type=Path, help="a URDF file, or a folder holding exactly one")
    init.add_argument("--out", type=Path, help="robot folder to write robot.toml in (default: the URDF's folder)")
    init.add_argument("--servo", choices=SERVO_TYPES, help="fill the servo map for this servo type from <limit>")
    init.add_argument("--force", action="store_true", help="replace an existing robot.toml")


def _urdf_file(path: Path) -> Path:
    from gait_designer.robots.robot_init import folder_urdf

    if path.is_dir():
        return folder_urdf(path)
    if not path.is_file():
        raise AppError(f"{path}: no such URDF file or folder")
    return path.resolve()


def _relative(urdf: Path, folder: Path) -> str:
    try:
        return Path(os.path.relpath(urdf, folder)).as_posix()
    except ValueError:  # another drive
        return str(urdf)


def _checked(inferred, folder: Path) -> tuple[str, float]:
    """The robot.toml text for ``folder``, after loading it from a scratch folder; and the derived stand height."""
    from gait_designer.robots import load_robot
    from gait_designer.robots.robot_toml import robot_toml_text
    from gait_designer.robots.stand import stand_com_height

    with tempfile.TemporaryDirectory(prefix="robot-init-") as scratch:
        (Path(scratch) / "robot.toml").write_text(robot_toml_text(inferred, urdf=str(inferred.urdf_path)))
        robot = load_robot(scratch)
        height = stand_com_height(dataclasses.replace(robot, stand_com_height=None))
    return robot_toml_text(inferred, urdf=_relative(inferred.urdf_path, folder), stand_com_height=height), height


def _report(inferred, target: Path, height: float) -> str:
    lines = [f"wrote {target}"]
    for side in ("left", "right"):
        leg = inferred.legs[side]
        lines.append(f"  {side} leg: " + ", ".join(f"{j} ({r})" for j, r in zip(leg.joints, leg.roles)))
    lines.append(f"  sole {1000 * inferred.sole_length:.1f} x {1000 * inferred.sole_width:.1f} mm; standing COG "
                 f"height {1000 * height:.1f} mm (derived); mass {inferred.mass:.3f} kg")
    at_zero = [n for n in inferred.held if n not in inferred.hold]
    if at_zero:
        lines.append(f"  held at zero: {', '.join(at_zero)}")
    if inferred.hold:
        held = ", ".join(f"{n} {v:g}°" for n, v in inferred.hold.items())
        lines.append(f"  held inside their limits ([hold]): {held}")
    lines.append(f"  next: gait-designer plan --robot {target.parent} --planner sway")
    return "\n".join(lines)


def cmd_robot(args: argparse.Namespace) -> int:
    """``robot init``: see the module docstring; 0 when written, a RobotError/AppError otherwise (exit 2)."""
    from gait_designer.app.fileio import write_atomic
    from gait_designer.robots.robot_init import infer_robot

    if args.robot_command != "init":
        raise AppError("expected a subcommand: gait-designer robot init URDF [--out FOLDER]")
    urdf = _urdf_file(args.urdf)
    folder = (args.out or urdf.parent).resolve()
    if folder.exists() and not folder.is_dir():
        raise AppError(f"--out {folder}: is a file; give a folder")
    target = folder / "robot.toml"
    if target.exists() and not args.force:
        raise AppError(f"{target} exists; pass --force to replace it, or --out another folder")
    inferred = infer_robot(urdf, servo_type=args.servo)
    text, height = _checked(inferred, folder)
    folder.mkdir(parents=True, exist_ok=True)
    write_atomic(target, text)
    print(_report(inferred, target, height))
    return 0
