"""``gait-designer robot init``: robot folders from URDFs in other makers' conventions (tests/data/variants).

The variants are written by ``tests/data/make_variants.py`` from mk3: renamed joints with negated axes, a
root link above the waist, a root link facing backwards with COLLADA (Y_UP) feet, fixed joints inside the
legs, feet meshes by ``package://``, pitch-before-roll
hips and roll-before-pitch ankles, arms with a head on a continuous joint and a mimic finger.  Their twin
``conventional`` is mk3 without its sole links, so every sole frame there is inferred too.
"""
from __future__ import annotations

import dataclasses
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

from gait_designer.app.cli import main
from gait_designer.robots import SHIPPED_ROBOTS, load_robot
from gait_designer.robots.kinematics import frame_poses
from gait_designer.robots.robot_init import infer_robot
from gait_designer.robots.stand import stand_com_height

ROOT = Path(__file__).resolve().parent.parent
VARIANTS = ROOT / "tests" / "data" / "variants"
SAME_AS_TWIN = ("renamed_negated", "torso_root", "fixed_in_legs", "package_meshes", "backward_root", "sideways_root")
IK_PLANNERS = ("sway", "straight", "preview")
FURUTA = ("vip", "final-states", "double-support", "multiphase")
#: [m] agreement of a variant's walk with its twin's: the multiphase planner's double support stops its
#: lateral search at DS_TOLERANCE (1e-5 rad), which a 0.2 m leg turns into ~1e-5 m
SAME_WALK = {"multiphase": 1e-4}
ROLES6 = ("yaw", "roll", "pitch", "pitch", "pitch", "roll")


def _init(tmp_path: Path, variant: str, *extra: str) -> Path:
    out = tmp_path / variant
    assert main(["robot", "init", str(VARIANTS / variant), "--out", str(out), *extra]) == 0
    return out


@pytest.fixture(scope="module")
def folders(tmp_path_factory) -> dict[str, Path]:
    base = tmp_path_factory.mktemp("variants")
    return {v.name: _init(base, v.name) for v in sorted(VARIANTS.iterdir()) if v.is_dir()}


@pytest.mark.parametrize("variant", ["conventional", *SAME_AS_TWIN, "roll_before_pitch", "arms_head"])
def test_init_writes_a_robot_toml_that_loads_with_the_legs_and_soles(folders, variant):
    robot = load_robot(folders[variant])
    doc = tomllib.loads((folders[variant] / "robot.toml").read_text())
    assert "stand" not in doc and robot.stand_com_height is None
    assert (robot.sole_length, robot.sole_width) == pytest.approx((0.075, 0.060), abs=1e-6)
    twin = load_robot(folders["conventional"])
    for side in ("left", "right"):
        assert np.allclose(robot.zero_pose_soles[side] - _root_offset(robot),
                           twin.zero_pose_soles[side], atol=1e-9), side
    inferred = infer_robot(next((VARIANTS / variant).glob("*.urdf")))
    expected = ("yaw", "pitch", "roll", "pitch", "roll", "pitch") if variant == "roll_before_pitch" else ROLES6
    assert inferred.legs["left"].roles == expected
    if variant == "renamed_negated":
        assert set(inferred.legs["left"].signs) == {-1}


def test_a_root_link_facing_backwards_is_turned_by_root_rpy(folders):
    """iCub's convention (root x backwards, y to the right): robot init reads the forward direction from the
    knees' flexion and writes ``[root] rpy`` (yaw π), so left is left and the walk goes where the robot
    faces; a forward root writes no [root]."""
    import math

    doc = tomllib.loads((folders["backward_root"] / "robot.toml").read_text())
    assert abs(abs(doc["root"]["rpy"][2]) - math.pi) < 1e-12 and doc["root"]["rpy"][:2] == [0.0, 0.0]
    assert "root" not in tomllib.loads((folders["conventional"] / "robot.toml").read_text())
    sideways = tomllib.loads((folders["sideways_root"] / "robot.toml").read_text())   # a quarter turn: x to the left
    assert sideways["root"]["rpy"] == pytest.approx([0.0, 0.0, math.pi / 2], abs=1e-12)
    robot = load_robot(folders["backward_root"])
    assert robot.legs["left"].joints[0] == "l_hip_yaw" and robot.zero_pose_soles["left"][1] > 0
    assert np.allclose(robot.root_rotation, np.diag([-1.0, -1.0, 1.0]), atol=1e-12)


def test_root_rpy_is_checked(tmp_path):
    from gait_designer.robots.errors import RobotError

    folder = _init(tmp_path, "conventional")
    text = (folder / "robot.toml").read_text()
    for bad, key in (("[root]\nrpy = [0, 0]\n", "root.rpy"), ("[root]\nyaw = 1.0\n", "root.yaw")):
        (folder / "robot.toml").write_text(text + "\n" + bad)
        with pytest.raises(RobotError, match=key.replace(".", r"\.")):
            load_robot(folder)


def test_a_collada_mesh_declaring_y_up_is_read_with_z_up():
    """A COLLADA file's <up_axis> Y_UP is turned onto z (as URDF viewers read it; trimesh leaves the file's
    coordinates): the Y_UP foot box of backward_root is 75 × 60 mm along x and y, 6 mm high."""
    from gait_designer.robots.geometry import collada_up, urdf_shapes

    path = VARIANTS / "backward_root" / "meshes" / "foot_plate.dae"
    assert collada_up(path) is not None
    assert collada_up(VARIANTS / "package_meshes" / "meshes" / "foot_plate.stl") is None
    foot = next(s for s in urdf_shapes(VARIANTS / "backward_root" / "robot.urdf") if s.link == "l_foot")
    assert np.ptp(foot.vertices, axis=0) == pytest.approx((0.075, 0.06, 0.006), abs=1e-7)   # float32 in the file


def test_the_viewer_poses_a_turned_root_link_at_base_times_root_rpy(folders):
    """The 3D view hangs the URDF under a fixed frame turned by [root] rpy, so the robot faces where it walks."""
    from gait_designer.app.urdf_view import robot_urdf

    class Scene:
        def __init__(self):
            self.frames = {}

        def add_frame(self, name, **kw):
            self.frames[name] = kw

    class Target:
        scene = Scene()

    import gait_designer.app.urdf_view as uv

    made = []
    real, uv.ViserUrdf = uv.ViserUrdf, lambda target, urdf, root_node_name, **kw: made.append(root_node_name)
    try:
        robot_urdf(Target, load_robot(folders["backward_root"]), "/robot")
        robot_urdf(Target, load_robot(folders["conventional"]), "/other")
    finally:
        uv.ViserUrdf = real
    assert made == ["/robot/root_link", "/other"]
    assert np.allclose(np.abs(Target.scene.frames["/robot/root_link"]["wxyz"]), (0.0, 0.0, 0.0, 1.0), atol=1e-12)


def _root_offset(robot) -> np.ndarray:
    """Where the mk3 waist origin lies in the root link's frame (the torso_root variant puts the root above it)."""
    return np.array([-0.01, 0.0, -0.04]) if robot.name == "torso_root" else np.zeros(3)


def test_the_derived_standing_height_equals_the_shipped_one():
    """robots.stand derives what scripts/build_models.py wrote into the shipped [stand] (same ratio, 0.93)."""
    for name in SHIPPED_ROBOTS:
        robot = load_robot(name)
        derived = stand_com_height(dataclasses.replace(robot, stand_com_height=None))
        assert derived == pytest.approx(robot.stand_com_height, abs=6e-4), name


@pytest.mark.parametrize("variant", SAME_AS_TWIN)
@pytest.mark.parametrize("planner", IK_PLANNERS + FURUTA)
def test_a_variant_walks_exactly_as_its_conventional_twin(folders, variant, planner):
    """Same COG and feet trajectories (1e-6 m) whatever the names, axis signs, root link or fixed joints;
    the Furuta planners plan such a robot on its conventional twin (planners.furuta.twin)."""
    from gait_designer.planners import plan

    tol = SAME_WALK.get(planner, 1e-6)
    a = plan(load_robot(folders["conventional"]), planner, {"n_steps": 4})
    b = plan(load_robot(folders[variant]), planner, {"n_steps": 4})
    assert np.abs(a.com - b.com).max() < tol
    for side in ("left", "right"):
        assert np.abs(a.feet[side] - b.feet[side]).max() < tol
    assert b.metrics["zmp_margin_min_m"] == pytest.approx(a.metrics["zmp_margin_min_m"], abs=tol)
    assert b.metrics["sole_error_max_m"] < 1e-9


@pytest.mark.parametrize("variant", ["roll_before_pitch", "arms_head"])
def test_other_layouts_plan_cleanly(folders, variant):
    """Pitch-before-roll hips, roll-before-pitch ankles, arms and a head: every planner plans inside the
    support polygon with 3 mm to spare (multiphase, whose default runs the ZMP to the sole's edge on mk3
    itself, 0.1 mm, is left out) and puts the soles where it planned them."""
    from gait_designer.planners import plan

    robot = load_robot(folders[variant])
    for planner in (*IK_PLANNERS, "vip", "final-states", "double-support"):
        p = plan(robot, planner, {"n_steps": 4})
        assert p.metrics["zmp_margin_min_m"] >= 0.003, (planner, p.metrics["zmp_margin_min_m"])
        assert p.metrics["sole_error_max_m"] < 1e-4, planner


def test_the_sole_frame_of_an_inferred_robot_sits_on_the_foots_lowest_face(folders):
    robot = load_robot(folders["renamed_negated"])
    ids = [robot.legs[s].frame_id for s in ("left", "right")]
    R, p = frame_poses(robot, ids, np.array([[0, 0, 0, 1, 0, 0, 0.0]]), np.zeros((1, robot.dof)))
    assert np.allclose(R[0], np.eye(3), atol=1e-9)
    assert p[0, :, 2] == pytest.approx([-0.062 - 0.0905 * 2 - 0.03] * 2, abs=1e-9)


def test_servo_map_from_the_urdf_limits(tmp_path):
    out = _init(tmp_path, "conventional", "--servo", "dynamixel-x")
    robot = load_robot(out)
    assert [robot.servos[j].id for j in robot.legs["left"].joints] == [1, 2, 3, 4, 5, 6]
    knee = robot.servos["l_knee"]
    assert (knee.min_deg, knee.max_deg) == pytest.approx((-1.0, 125.0), abs=1e-3)
    assert knee.stall_torque_Nm == pytest.approx(0.932) and knee.max_speed_rad_s == pytest.approx(11.6)


def _urdf(tmp_path: Path, name: str, text: str) -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


ONE_LEG = """<robot name="one_leg"><link name="base"/>
  <link name="a"><inertial><mass value="1"/><inertia ixx="1e-3" ixy="0" ixz="0" iyy="1e-3" iyz="0" izz="1e-3"/>
  </inertial></link>
  <joint name="j" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 1 0"/>
  <limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"""
LAUGHS = """<?xml version="1.0"?><!DOCTYPE robot [<!ENTITY a "aaaaaaaaaa"><!ENTITY b "&a;&a;&a;&a;&a;&a;&a;&a;">]>
<robot name="&b;"><link name="base"/></robot>"""
LOOP = """<robot name="loop"><link name="a"/><link name="b"/>
  <joint name="j1" type="fixed"><parent link="a"/><child link="b"/></joint>
  <joint name="j2" type="fixed"><parent link="b"/><child link="a"/></joint></robot>"""


def _without_masses(links: tuple[str, ...] | None) -> str:
    """The conventional variant with the <inertial> of ``links`` (every link when None) removed."""
    import re

    text = (VARIANTS / "conventional" / "robot.urdf").read_text()
    if links is None:
        return re.sub(r"<inertial>.*?</inertial>", "", text, flags=re.S)
    for link in links:
        i = text.index(f'<link name="{link}">')
        j = text.index("</link>", i)
        text = text[:i] + re.sub(r"<inertial>.*?</inertial>", "", text[i:j], flags=re.S) + text[j:]
    return text


@pytest.mark.parametrize(("name", "text", "needle"), [
    ("one_leg.urdf", ONE_LEG, "leg"),
    ("no_inertials.urdf", _without_masses(None), "no masses"),
    ("massless_foot.urdf", _without_masses(("l_foot", "l_ankle_pitch_link")), "zero-mass links"),
    ("laughs.urdf", LAUGHS, "entities"),
    ("loop.urdf", LOOP, "URDF"),
    ("malformed.urdf", "<robot name='x'><link name='a'></robot>", "XML"),
])
def test_bad_urdfs_exit_2_with_one_line_and_nothing_written(tmp_path, name, text, needle):
    urdf = _urdf(tmp_path, name, text)
    out = tmp_path / "out"
    proc = subprocess.run([sys.executable, "-m", "gait_designer", "robot", "init", str(urdf), "--out", str(out)],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2, proc.stderr
    assert needle in proc.stderr and len(proc.stderr.strip().splitlines()) == 1 and "Traceback" not in proc.stderr
    assert not out.exists()


def test_an_existing_robot_toml_is_kept_without_force(tmp_path):
    folder = tmp_path / "bot"
    shutil.copytree(VARIANTS / "conventional", folder)
    assert main(["robot", "init", str(folder)]) == 0
    before = (folder / "robot.toml").read_text()
    assert main(["robot", "init", str(folder)]) == 2
    assert (folder / "robot.toml").read_text() == before
    assert main(["robot", "init", str(folder), "--force", "--servo", "pwm"]) == 0
    assert "[servos.l_knee]" in (folder / "robot.toml").read_text()


@pytest.mark.parametrize("name", SHIPPED_ROBOTS)
def test_init_on_a_shipped_urdf_finds_its_robot_toml(tmp_path, name):
    """Round trip: the legs, sole frames and sole of every shipped robot.toml, read back from its URDF alone."""
    shipped = load_robot(name)
    inferred = infer_robot(shipped.urdf_path)
    for side in ("left", "right"):
        assert inferred.legs[side].joints == shipped.legs[side].joints
        frame = inferred.legs[side].sole_frame
        assert frame == shipped.legs[side].sole_frame, (frame, shipped.legs[side].sole_frame)
    assert (inferred.sole_length, inferred.sole_width) == pytest.approx((shipped.sole_length, shipped.sole_width))


def test_the_shipped_robots_keep_the_declared_ranges():
    """Every shipped robot's legs lie in the size band: its parameters are the declared ones, unscaled — but for a
    range's lower end raised on the robot (``Param.robot_min``: sway's step period, the shortest that keeps the
    reference ZMP inside its soles)."""
    import dataclasses

    from gait_designer.planners import all_planners
    from gait_designer.planners.common.params import size_factor

    for name in SHIPPED_ROBOTS:
        robot = load_robot(name)
        assert size_factor(robot) == 1.0, name
        for spec in all_planners():
            for mine, declared in zip(spec.params_for(robot), spec.params):
                if declared.robot_min is not None:
                    assert mine.min >= declared.min and mine.max == declared.max, (name, spec.name, mine.name)
                    mine = dataclasses.replace(mine, min=declared.min)
                assert mine == declared, (name, spec.name, mine.name)


def test_a_four_times_larger_mk3_gets_scaled_ranges_and_plans_cleanly(folders):
    """Lengths scale by k = L / 0.30, periods by √k, rates by 1/√k (dynamic similarity); the defaults of the
    pendulum planners then plan inside the support polygon on a robot with a 0.84 m leg."""
    import math

    from gait_designer.planners import get_planner, plan
    from gait_designer.planners.common.params import size_factor

    robot = load_robot(folders["scaled_x4"])
    k = size_factor(robot)
    assert k == pytest.approx(4 * 0.211 / 0.30, rel=1e-6)
    spec = get_planner("sway")
    by_name = {p.name: p for p in spec.params_for(robot)}
    assert by_name["step_length"].max == pytest.approx(0.12 * k, abs=by_name["step_length"].step)
    assert by_name["step_period"].default == pytest.approx(0.6 * math.sqrt(k), abs=0.05)
    rate = {p.name: p for p in get_planner("final-states").params_for(robot)}["lateral_rate"]
    assert rate.default == pytest.approx(109.0 / math.sqrt(k), abs=rate.step)
    assert plan("mk3", "sway", {"step_length": 0.12}).params["step_length"] == 0.12
    for planner in ("sway", "preview", "vip", "final-states", "double-support", "multiphase"):
        p = plan(robot, planner)                 # its defaults
        assert p.metrics["zmp_margin_min_m"] > 0.0, (planner, p.metrics["zmp_margin_min_m"])


def test_planners_lists_the_ranges_for_a_robot(folders, capsys):
    import json

    assert main(["planners", "--json", "--robot", str(folders["scaled_x4"])]) == 0
    big = {p["name"]: p for p in json.loads(capsys.readouterr().out)[0]["params"]}
    assert main(["planners", "--json"]) == 0
    small = {p["name"]: p for p in json.loads(capsys.readouterr().out)[0]["params"]}
    assert big["step_length"]["max"] > 2.5 * small["step_length"]["max"]
    assert big["n_steps"] == small["n_steps"]


def test_the_twin_keeps_the_mass_distribution_and_the_shipped_robots_need_none(folders):
    from gait_designer.planners.furuta.twin import needs_twin, twin
    from gait_designer.robots.kinematics import center_of_mass

    zero = np.array([[0, 0, 0, 1, 0, 0, 0.0]])
    for variant in ("renamed_negated", "torso_root", "roll_before_pitch", "arms_head"):
        robot = load_robot(folders[variant])
        assert needs_twin(robot) == (variant != "arms_head"), variant
        t = twin(robot)
        assert not needs_twin(t.robot) and t.robot.mass == pytest.approx(robot.mass, rel=1e-12)
        com_robot = center_of_mass(robot, zero, np.zeros((1, robot.dof)))[0]
        com_twin = center_of_mass(t.robot, zero, np.zeros((1, t.robot.dof)))[0]
        assert np.allclose(com_twin - t.root_offset, com_robot, atol=1e-12), variant   # robot root in twin frame
    assert not any(needs_twin(load_robot(name)) for name in SHIPPED_ROBOTS)


def test_a_hold_pose_holds_the_arms_where_robot_toml_says(folders, tmp_path):
    """[hold]: the left arm out at 40 deg in every planner's joint table and in its models: the waist moves to
    carry it (sway plans the COG itself), and the sway planner's multi-body ZMP still follows its reference."""
    import re

    from gait_designer.planners import plan

    folder = tmp_path / "held"
    folder.mkdir()
    text = (folders["arms_head"] / "robot.toml").read_text()
    text = re.sub(r'^urdf = ".*"$', f'urdf = "{VARIANTS / "arms_head" / "robot.urdf"}"', text, flags=re.M)
    toml = folder / "robot.toml"
    toml.write_text(text + "\n[hold]\nl_shoulder_roll = 40.0\n")
    held, free = load_robot(folder), load_robot(folders["arms_head"])
    col = held.joint_names.index("l_shoulder_roll")
    for planner in ("sway", "vip", "double-support"):
        a, b = plan(held, planner, {"n_steps": 4}), plan(free, planner, {"n_steps": 4})
        assert np.allclose(a.q[:, col], np.radians(40.0)) and np.allclose(b.q[:, col], 0.0)
        moved = max(np.abs(a.base[:, :3] - b.base[:, :3]).max(), np.abs(a.com - b.com).max())
        assert moved > 1e-3, planner
        assert a.metrics["zmp_margin_min_m"] > 0.003, planner
    assert plan(held, "sway", {"n_steps": 4}).metrics["zmp_error_max_m"] < 5e-4
    toml.write_text(toml.read_text() + "l_knee = 10.0\n")
    with pytest.raises(Exception, match="hold.l_knee"):
        load_robot(folder)


def test_a_link_without_rotational_inertia_plans_but_is_refused_by_the_simulation_by_name(tmp_path):
    """Some published URDFs leave <inertia> at zero (iCub's reduced model, for most of its right leg): the
    planners need no rotational inertia of that link, but MuJoCo does, so the simulation refuses the robot
    with one message naming the link and how to mend it, instead of failing inside the physics engine."""
    import re

    from gait_designer.planners import plan
    from gait_designer.robots.errors import RobotError
    from gait_designer.robots.simulation import mujoco_model

    text = (VARIANTS / "conventional" / "robot.urdf").read_text()
    i = text.index('<link name="l_shank">')
    j = text.index("</link>", i)
    text = text[:i] + re.sub(r'<inertia [^/]*/>', '<inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0" />',
                             text[i:j]) + text[j:]
    (tmp_path / "robot.urdf").write_text(text)
    folder = tmp_path / "bot"
    assert main(["robot", "init", str(tmp_path / "robot.urdf"), "--out", str(folder)]) == 0
    robot = load_robot(folder)
    assert plan(robot, "sway", {"n_steps": 2}).metrics["zmp_margin_min_m"] > 0
    with pytest.raises(RobotError, match="link 'l_shank' has 0.102 kg but no positive rotational inertia"):
        mujoco_model(robot)
    assert main(["simulate", "--robot", str(folder), "--planner", "sway", "--set", "n_steps=2"]) == 2
