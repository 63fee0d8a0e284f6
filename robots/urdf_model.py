"""A URDF file as a pinocchio model: checked XML, a free-flyer root, joints that are not 1-DOF locked, and the
root link turned so that the model's root frame has x forward, y left, z up.

A URDF's root link may face any way (iCub's root link has x backward and y to the right).  The planners,
the robot.toml's sole frames and every plan's ``base`` use the robot's own walking frame: x forward, y to
its left, z up.  ``[root] rpy`` in robot.toml gives the root link's orientation in that frame (roll,
pitch, yaw [rad], fixed axes x, y, z); :func:`turn_root` re-expresses the root body in it — the joints,
frames and the inertia hanging on the root joint — so the free-flyer's pose is the walking frame's and
the root link lies at ``base · R``.  ``gait-designer robot init`` finds R from the knees (a flexing knee
moves the ankle backwards) and writes it when it is not the identity.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from gait_designer.robots.errors import RobotError

URDF_MAX_BYTES = 20_000_000   # [bytes] a larger URDF is refused (meshes are separate files)


def check_urdf_xml(urdf_path: Path) -> None:
    """Refuse a URDF that is too large or whose XML declares a DTD or entities (parsed with defusedxml)."""
    import defusedxml.ElementTree as SafeET
    from defusedxml import DefusedXmlException

    size = urdf_path.stat().st_size
    if size > URDF_MAX_BYTES:
        raise RobotError(f"the URDF is {size / 1e6:.1f} MB, over the {URDF_MAX_BYTES / 1e6:.0f} MB cap; "
                         "move meshes out of it", path=urdf_path)
    try:
        root = SafeET.parse(str(urdf_path)).getroot()
    except DefusedXmlException:
        raise RobotError("the URDF declares a DTD or XML entities, which are refused; remove the <!DOCTYPE> "
                         "and <!ENTITY> lines", path=urdf_path) from None
    except SafeET.ParseError as exc:
        raise RobotError(f"the URDF is not well-formed XML ({exc}); fix it", path=urdf_path) from None
    if root.tag != "robot":
        raise RobotError(f"expected a <robot> root element, found <{root.tag}>", path=urdf_path)
    _check_tree(urdf_path, root)


def _check_tree(urdf_path: Path, root: Any) -> None:
    """The links and joints form one tree: known links, one parent per link, one root, no loop."""
    links = [el.get("name") for el in root.findall("link")]
    parent_of: dict[str, str] = {}
    for joint in root.findall("joint"):
        name = joint.get("name")
        parent, child = joint.find("parent"), joint.find("child")
        if parent is None or child is None or parent.get("link") not in links or child.get("link") not in links:
            raise RobotError(f"joint '{name}' must name an existing <parent link> and <child link>", path=urdf_path)
        if child.get("link") in parent_of:
            raise RobotError(f"link '{child.get('link')}' has two parent joints; a URDF is a tree", path=urdf_path)
        parent_of[child.get("link")] = parent.get("link")
    roots = [link for link in links if link not in parent_of]
    if len(roots) != 1:
        raise RobotError(f"expected one root link, found {len(roots)} ({', '.join(roots) or 'a loop'}); a URDF is a "
                         "tree", path=urdf_path)
    for link in links:
        seen = set()
        while link in parent_of:
            if link in seen:
                raise RobotError(f"the joints around link '{link}' form a loop; a URDF is a tree", path=urdf_path)
            seen.add(link)
            link = parent_of[link]


def pinocchio_model(urdf_path: Path) -> tuple[pin.Model, tuple[str, ...]]:
    """The URDF as a pinocchio model with a free-flyer root, and the joints locked at zero (not 1-DOF).

    The XML is checked first (:func:`check_urdf_xml`).  Raises :class:`RobotError` naming the file.
    """
    check_urdf_xml(urdf_path)
    try:
        model = pin.buildModelFromUrdf(str(urdf_path), pin.JointModelFreeFlyer())
    except Exception as exc:  # pinocchio raises plain ValueError/RuntimeError with a parser message
        reason = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise RobotError(f"cannot parse the URDF ({reason})", path=urdf_path) from None
    locked_ids = [jid for jid in range(2, model.njoints) if model.joints[jid].nq != 1 or model.joints[jid].nv != 1]
    locked = tuple(model.names[jid] for jid in locked_ids)
    if locked_ids:
        model = pin.buildReducedModel(model, locked_ids, pin.neutral(model))
    if model.njoints < 2 or model.joints[1].nq != 7:
        raise RobotError("expected a URDF with a single root link and actuated joints", path=urdf_path)
    return model, locked


def turn_root(model: pin.Model, rotation: np.ndarray) -> pin.Model:
    """``model`` with its root body re-expressed in a frame turned by ``rotation (3, 3)``: the root link lies at
    ``rotation`` in the new root frame (module docstring).  The identity returns ``model`` itself."""
    R = np.asarray(rotation, dtype=float)
    if np.allclose(R, np.eye(3), atol=1e-12):
        return model
    out = model.copy()
    turn = pin.SE3(R, np.zeros(3))
    for j in range(2, out.njoints):
        if out.parents[j] == 1:
            out.jointPlacements[j] = turn * out.jointPlacements[j]
    out.inertias[1] = turn.act(out.inertias[1])
    for f in out.frames:
        if f.parentJoint == 1 and f.name != "root_joint":
            f.placement = turn * f.placement
    return out


def root_rotation(rpy: Any) -> np.ndarray:
    """The rotation (3, 3) of a robot.toml ``[root] rpy`` (roll, pitch, yaw [rad])."""
    return np.asarray(pin.rpy.rpyToMatrix(*(float(v) for v in rpy)))
