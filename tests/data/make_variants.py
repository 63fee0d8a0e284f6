"""Write the URDF variants of mk3 that ``tests/test_robot_init.py`` reads: ``python tests/data/make_variants.py``.

Each variant keeps mk3's legs but writes them in another maker's conventions; ``conventional`` is their
twin in the shipped robots' conventions (mk3 without its sole links):

* ``renamed_negated``: every joint and link renamed (``LLEG_JOINT0`` ...), every revolute axis negated
  (limits mirrored), no sole links;
* ``torso_root``: a massless root link ``base_link`` 40 mm above the waist and 10 mm ahead, no sole links;
* ``fixed_in_legs``: a fixed joint inside each shank (the ankle hangs from a massless ``*_shank_end`` link);
* ``package_meshes``: the feet's collision geometry as an STL box by ``package://`` (in ``meshes/``);
* ``roll_before_pitch``: hips pitch-then-roll and ankles roll-then-pitch (the axes of each pair swapped);
* ``arms_head``: mk3 plus two 3-joint arms, a head on a continuous joint and a gripper finger with a mimic joint;
* ``backward_root``: a massless root link ``base_link`` whose x axis points backwards and y to the right (iCub's
  convention), the feet's collision geometry a COLLADA box that declares ``Y_UP``, no sole links;
* ``sideways_root``: a massless root link whose x axis points to the robot's left (a quarter turn), no sole links;
* ``scaled_x4``: mk3 four times as large (lengths × 4, masses × 64, inertias × 1024), a robot of a 0.84 m leg.

The kinematics and masses of the first four (and of ``backward_root``) equal the twin's exactly, so their walks
must equal its walk.
"""
from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

HERE = Path(__file__).resolve().parent
SOURCE = HERE.parent.parent / "robots" / "mk3" / "robot.urdf"
OUT = HERE / "variants"
SIDES = ("l", "r")


def _load() -> ET.Element:
    return ET.parse(SOURCE).getroot()


def _drop_soles(root: ET.Element) -> None:
    for side in SIDES:
        for el in list(root):
            if (el.tag == "link" and el.get("name") == f"{side}_sole") or \
                    (el.tag == "joint" and el.get("name") == f"{side}_sole_fixed"):
                root.remove(el)


def _rename(root: ET.Element, mapping: dict[str, str]) -> None:
    for el in root.iter():
        for attr in ("name", "link"):
            if el.tag in ("link", "joint", "parent", "child") and el.get(attr) in mapping:
                el.set(attr, mapping[el.get(attr)])


def conventional() -> ET.Element:
    root = _load()
    _drop_soles(root)
    root.set("name", "conventional")
    return root


def renamed_negated() -> ET.Element:
    root = _load()
    _drop_soles(root)
    mapping = {}
    for el in root.findall("joint"):
        name = el.get("name")
        leg = "LLEG" if name.startswith("l_") else "RLEG"
        mapping[name] = f"{leg}_JOINT{len([k for k in mapping if k.startswith(name[:2])])}"
    for el in root.findall("link"):
        name = el.get("name")
        mapping[name] = "BODY" if name == "waist" else f"{name.upper()}_LK"
    for el in root.findall("joint"):
        axis, limit = el.find("axis"), el.find("limit")
        if axis is not None and el.get("type") == "revolute":
            axis.set("xyz", " ".join(str(-float(v) + 0.0) for v in axis.get("xyz").split()))
            lo, hi = float(limit.get("lower")), float(limit.get("upper"))
            limit.set("lower", repr(-hi))
            limit.set("upper", repr(-lo))
    _rename(root, mapping)
    root.set("name", "renamed_negated")
    return root


def _root_link(root: ET.Element, *, xyz: str, rpy: str = "0 0 0") -> None:
    """A massless root link ``base_link`` above the waist, joined to it by a fixed joint at ``xyz`` / ``rpy``."""
    base = ET.Element("link", name="base_link")
    joint = ET.Element("joint", name="base_to_waist", type="fixed")
    ET.SubElement(joint, "parent", link="base_link")
    ET.SubElement(joint, "child", link="waist")
    ET.SubElement(joint, "origin", xyz=xyz, rpy=rpy)
    root.insert(0, joint)
    root.insert(0, base)


def torso_root() -> ET.Element:
    root = _load()
    _drop_soles(root)
    _root_link(root, xyz="-0.01 0 -0.04")
    root.set("name", "torso_root")
    return root


def fixed_in_legs() -> ET.Element:
    root = _load()
    _drop_soles(root)
    for side in SIDES:
        ankle = next(j for j in root.findall("joint") if j.get("name") == f"{side}_ankle_pitch")
        origin = ankle.find("origin")
        link = ET.Element("link", name=f"{side}_shank_end")
        fixed = ET.Element("joint", name=f"{side}_shank_fixed", type="fixed")
        ET.SubElement(fixed, "parent", link=f"{side}_shank")
        ET.SubElement(fixed, "child", link=f"{side}_shank_end")
        ET.SubElement(fixed, "origin", xyz=origin.get("xyz"), rpy="0 0 0")
        origin.set("xyz", "0 0 0")
        ankle.find("parent").set("link", f"{side}_shank_end")
        root.append(link)
        root.append(fixed)
    root.set("name", "fixed_in_legs")
    return root


def _box_stl(path: Path, size: tuple[float, float, float]) -> None:
    import trimesh

    path.parent.mkdir(parents=True, exist_ok=True)
    trimesh.creation.box(extents=size).export(path)


def _foot_meshes(root: ET.Element, filename: str) -> None:
    """Both feet's collision geometry replaced by the mesh ``filename``."""
    for side in SIDES:
        foot = next(link for link in root.findall("link") if link.get("name") == f"{side}_foot")
        geometry = foot.find("collision").find("geometry")
        geometry.clear()
        ET.SubElement(geometry, "mesh", filename=filename)


def package_meshes(folder: Path) -> ET.Element:
    root = _load()
    _drop_soles(root)
    _box_stl(folder / "meshes" / "foot_plate.stl", (0.075, 0.06, 0.006))
    _foot_meshes(root, "package://mk3_variant/meshes/foot_plate.stl")
    root.set("name", "package_meshes")
    return root


def _box_dae_y_up(path: Path, size: tuple[float, float, float]) -> None:
    """A box of ``size`` (x, y, z, z up) as a COLLADA file that declares ``Y_UP``: its coordinates are the box
    turned so that its height lies along the file's y (and its width along −z)."""
    import re

    import trimesh

    path.parent.mkdir(parents=True, exist_ok=True)
    x, y, z = size
    text = trimesh.creation.box(extents=(x, z, y)).export(file_type="dae")
    text = text.decode() if isinstance(text, bytes) else text
    if "<up_axis>" in text:
        text = re.sub(r"<up_axis>\s*[XYZ]_UP\s*</up_axis>", "<up_axis>Y_UP</up_axis>", text)
    else:
        text = text.replace("</asset>", "<up_axis>Y_UP</up_axis></asset>", 1)
    path.write_text(text)


def backward_root(folder: Path) -> ET.Element:
    root = _load()
    _drop_soles(root)
    _root_link(root, xyz="0 0 0", rpy="0 0 3.141592653589793")
    _box_dae_y_up(folder / "meshes" / "foot_plate.dae", (0.075, 0.06, 0.006))
    _foot_meshes(root, "meshes/foot_plate.dae")
    root.set("name", "backward_root")
    return root


def sideways_root() -> ET.Element:
    root = _load()
    _drop_soles(root)
    _root_link(root, xyz="0 0 0", rpy="0 0 -1.5707963267948966")
    root.set("name", "sideways_root")
    return root


def roll_before_pitch() -> ET.Element:
    root = _load()
    joints = {j.get("name"): j for j in root.findall("joint")}
    for side in SIDES:
        for a, b in ((f"{side}_hip_roll", f"{side}_hip_pitch"), (f"{side}_ankle_pitch", f"{side}_ankle_roll")):
            ja, jb = joints[a], joints[b]
            if ja.find("origin").get("xyz") != "0 0 0" and jb.find("origin").get("xyz") != "0 0 0":
                raise SystemExit(f"{a}/{b}: both offset; cannot swap")
            for tag in ("axis", "limit"):
                ea, eb = ja.find(tag), jb.find(tag)
                attrs_a, attrs_b = dict(ea.attrib), dict(eb.attrib)
                ea.attrib.clear(), eb.attrib.clear()
                ea.attrib.update(attrs_b), eb.attrib.update(attrs_a)
            ja.set("name", b + "_first"), jb.set("name", a + "_second")
    root.set("name", "roll_before_pitch")
    return root


def _limb_link(name: str, mass: float, z: float) -> ET.Element:
    link = ET.Element("link", name=name)
    inertial = ET.SubElement(link, "inertial")
    ET.SubElement(inertial, "origin", xyz=f"0 0 {z}", rpy="0 0 0")
    ET.SubElement(inertial, "mass", value=str(mass))
    ET.SubElement(inertial, "inertia", ixx="1e-5", ixy="0", ixz="0", iyy="1e-5", iyz="0", izz="1e-5")
    visual = ET.SubElement(link, "visual")
    ET.SubElement(visual, "origin", xyz=f"0 0 {z}", rpy="0 0 0")
    ET.SubElement(ET.SubElement(visual, "geometry"), "box", size="0.02 0.02 0.04")
    return link


def _joint(name: str, kind: str, parent: str, child: str, xyz: str, axis: str = "0 1 0", **extra: str) -> ET.Element:
    joint = ET.Element("joint", name=name, type=kind)
    ET.SubElement(joint, "parent", link=parent)
    ET.SubElement(joint, "child", link=child)
    ET.SubElement(joint, "origin", xyz=xyz, rpy="0 0 0")
    if kind != "fixed":
        ET.SubElement(joint, "axis", xyz=axis)
        ET.SubElement(joint, "limit", lower="-1.5", upper="1.5", effort="0.9", velocity="6")
    for tag, attrs in extra.items():
        ET.SubElement(joint, tag, **dict(a.split("=") for a in attrs.split(",")))
    return joint


def arms_head() -> ET.Element:
    root = _load()
    for side, y in (("l", 0.06), ("r", -0.06)):
        root.append(_limb_link(f"{side}_upper_arm", 0.04, -0.03))
        root.append(_joint(f"{side}_shoulder_pitch", "revolute", "waist", f"{side}_upper_arm", f"0 {y} 0.05"))
        root.append(_limb_link(f"{side}_upper_arm_roll", 0.01, 0.0))
        root.append(_joint(f"{side}_shoulder_roll", "revolute", f"{side}_upper_arm", f"{side}_upper_arm_roll",
                           "0 0 -0.01", "1 0 0"))
        root.append(_limb_link(f"{side}_forearm", 0.03, -0.03))
        root.append(_joint(f"{side}_elbow", "revolute", f"{side}_upper_arm_roll", f"{side}_forearm", "0 0 -0.06"))
    root.append(_limb_link("head", 0.05, 0.02))
    root.append(_joint("neck_yaw", "continuous", "waist", "head", "0 0 0.07", "0 0 1"))
    root.append(_limb_link("finger_a", 0.005, -0.01))
    root.append(_joint("finger_a_joint", "revolute", "l_forearm", "finger_a", "0 0.005 -0.07", "1 0 0"))
    root.append(_limb_link("finger_b", 0.005, -0.01))
    root.append(_joint("finger_b_joint", "revolute", "l_forearm", "finger_b", "0 -0.005 -0.07", "1 0 0",
                       mimic="joint=finger_a_joint,multiplier=-1,offset=0"))
    root.set("name", "arms_head")
    return root


def _scale_vec(text: str, k: float) -> str:
    return " ".join(repr(float(v) * k) for v in text.split())


def scaled_x4() -> ET.Element:
    k = 4.0
    root = _load()
    _drop_soles(root)
    for el in root.iter():
        if el.tag == "origin" and el.get("xyz"):
            el.set("xyz", _scale_vec(el.get("xyz"), k))
        elif el.tag == "box":
            el.set("size", _scale_vec(el.get("size"), k))
        elif el.tag == "cylinder":
            el.set("radius", repr(float(el.get("radius")) * k))
            el.set("length", repr(float(el.get("length")) * k))
        elif el.tag == "mass":
            el.set("value", repr(float(el.get("value")) * k ** 3))
        elif el.tag == "inertia":
            for key in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"):
                el.set(key, repr(float(el.get(key)) * k ** 5))
        elif el.tag == "limit" and el.get("effort"):
            el.set("effort", repr(float(el.get("effort")) * k ** 4))
    root.set("name", "scaled_x4")
    return root


def main() -> None:
    for name, make in (("conventional", conventional), ("renamed_negated", renamed_negated), ("torso_root", torso_root),
                       ("sideways_root", sideways_root),
                       ("fixed_in_legs", fixed_in_legs), ("roll_before_pitch", roll_before_pitch),
                       ("arms_head", arms_head), ("scaled_x4", scaled_x4)):
        folder = OUT / name
        folder.mkdir(parents=True, exist_ok=True)
        ET.ElementTree(make()).write(folder / "robot.urdf", xml_declaration=True, encoding="utf-8")
    for name, make in (("package_meshes", package_meshes), ("backward_root", backward_root)):
        folder = OUT / name
        folder.mkdir(parents=True, exist_ok=True)
        ET.ElementTree(make(folder)).write(folder / "robot.urdf", xml_declaration=True, encoding="utf-8")


if __name__ == "__main__":
    main()
