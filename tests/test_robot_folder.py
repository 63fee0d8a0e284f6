"""User robot folders: a URDF written by another project, and malformed folders.

The fixture ``tests/data/toybot`` has CamelCase joint names, a root link that is not
``waist``, arms beyond the legs, a continuous head joint (which the loader locks) and a
``package://`` mesh for the head.  Its geometry: hips 0.05 m below the base origin,
thigh 0.11 m, shank 0.11 m, ankle to sole 0.04 m; base box top 0.02 m above the base
origin, head mesh a 0.05 m block standing on a point 0.02 m above it.
"""
from __future__ import annotations

import math
import shutil
from pathlib import Path

import numpy as np
import pytest

from gait_designer.robots import RobotError, load_robot
from gait_designer.robots.catalog import robot_summary
from gait_designer.robots.geometry import leg_length, standing_height, standing_waist_height
from gait_designer.robots.servos import TYPICAL_SUPPLY, motor_constant, motor_constants

TOYBOT = Path(__file__).parent / "data" / "toybot"
SOLE_BELOW_BASE = 0.05 + 0.11 + 0.11 + 0.04


@pytest.fixture
def folder(tmp_path: Path) -> Path:
    target = tmp_path / "toybot"
    shutil.copytree(TOYBOT, target)
    return target


def edit(path: Path, old: str, new: str) -> None:
    text = path.read_text()
    assert old in text, f"fixture changed: '{old}' not in {path.name}"
    path.write_text(text.replace(old, new))


def test_foreign_urdf_loads_with_its_own_names(folder: Path):
    robot = load_robot(folder)
    assert robot.name == "toybot"
    assert robot.locked_joints == ("HeadSpin",)
    assert robot.dof == 14  # 12 leg joints + 2 shoulders; the continuous joint is locked
    assert robot.legs["left"].joints[3] == "LeftKnee" and robot.legs["left"].knee == "LeftKnee"
    assert robot.legs["right"].sole_frame == "RightSoleLink"
    for leg in robot.legs.values():
        assert [robot.joint_names[c] for c in leg.columns] == list(leg.joints)
    assert {"LeftShoulder", "RightShoulder"} <= set(robot.joint_names)
    assert robot.servos["RightKnee"].type == "dynamixel-ax" and robot.servos["RightKnee"].direction == -1
    assert robot.stand_com_height == pytest.approx(0.25)
    assert robot.model.existFrame("Head")  # the locked joint's link is still a frame


def test_geometry_of_a_foreign_robot_uses_the_package_mesh(folder: Path):
    robot = load_robot(folder)
    assert leg_length(robot) == pytest.approx(0.11 + 0.11 + 0.04)
    assert standing_waist_height(robot) == pytest.approx(SOLE_BELOW_BASE)
    assert standing_height(robot) == pytest.approx(SOLE_BELOW_BASE + 0.02 + 0.05)


def test_unresolvable_mesh_falls_back_to_its_origin(folder: Path):
    shutil.rmtree(folder / "meshes")
    robot = load_robot(folder)
    # the mesh origin and the base box top are both 0.02 m above the base origin
    assert standing_height(robot) == pytest.approx(SOLE_BELOW_BASE + 0.02)


def test_summary_of_a_foreign_robot(folder: Path):
    summary = robot_summary(load_robot(folder))
    assert summary["name"] == "toybot" and summary["dof"] == 14
    assert summary["sole"] == {"length_m": 0.10, "width_m": 0.06}
    assert summary["mass_kg"] == pytest.approx(0.5 + 2 * (0.05 + 0.05 + 0.1 + 0.1 + 0.05 + 0.08 + 0.06) + 0.1)
    assert Path(summary["urdf"]).is_absolute() and Path(summary["urdf"]).samefile(folder / "robot.urdf")
    assert np.isfinite(summary["height_m"])


def test_loading_by_the_toml_path(folder: Path):
    assert load_robot(folder / "robot.toml").dof == 14


# --------------------------------------------------------------------------- malformed folders
def expect_error(folder: Path, *fragments: str) -> RobotError:
    with pytest.raises(RobotError) as info:
        load_robot(folder)
    message = str(info.value)
    for fragment in fragments:
        assert fragment in message, f"'{fragment}' not in: {message}"
    assert "Traceback" not in message and "\n" not in message
    return info.value


def test_bad_toml_syntax(folder: Path):
    edit(folder / "robot.toml", 'name = "toybot"', 'name = "toybot')
    expect_error(folder, "robot.toml", "TOML")


def test_missing_left_leg(folder: Path):
    edit(folder / "robot.toml", "[legs.left]", "[legs.front]")
    err = expect_error(folder, "robot.toml", "legs.left")
    assert err.key == "legs.left"


def test_leg_joint_not_in_the_urdf(folder: Path):
    edit(folder / "robot.toml", '"LeftKnee"', '"LeftKneeJoint"')
    expect_error(folder, "robot.toml", "legs.left.joints", "LeftKneeJoint")


def test_sole_frame_missing(folder: Path):
    edit(folder / "robot.toml", 'sole_frame = "RightSoleLink"', 'sole_frame = "RightToe"')
    expect_error(folder, "robot.toml", "legs.right.sole_frame", "RightToe")


def test_sole_frame_key_absent(folder: Path):
    edit(folder / "robot.toml", 'sole_frame = "LeftSoleLink"\n', "")
    expect_error(folder, "robot.toml", "legs.left.sole_frame")


def test_bad_servo_type(folder: Path):
    edit(folder / "robot.toml", 'type = "kondo-ics"', 'type = "stepper"')
    expect_error(folder, "robot.toml", "servos.LeftKnee.type", "stepper", "pwm")


def test_servo_supply_keys_are_optional_with_typical_figures(folder: Path):
    robot = load_robot(folder)
    ax = robot.servos["RightKnee"]                 # no voltage_V / stall_current_A in the fixture
    assert ax.voltage_V is None and ax.stall_current_A is None
    volts, amps = TYPICAL_SUPPLY["dynamixel-ax"]
    assert motor_constant(ax) == pytest.approx(1.5 / math.sqrt(volts * amps))
    k = motor_constants(robot)                     # joints without a servo count as mechanical only
    assert np.isinf(k[robot.column("LeftHipYaw")]) and np.isfinite(k[robot.column("RightKnee")])


def test_servo_supply_keys_are_read(folder: Path):
    edit(folder / "robot.toml", "stall_torque_Nm = 1.5", "stall_torque_Nm = 1.5\nstall_current_A = 1.2\nvoltage_V = 9")
    ax = load_robot(folder).servos["RightKnee"]
    assert (ax.stall_current_A, ax.voltage_V) == (1.2, 9.0)
    assert motor_constant(ax) == pytest.approx(1.5 / math.sqrt(9.0 * 1.2))


@pytest.mark.parametrize("line", ["stall_current_A = -1.5", "stall_current_A = 0", 'voltage_V = "12 V"',
                                  "voltage_V = true", "voltage_V = nan"])
def test_malformed_servo_supply(folder: Path, line: str):
    edit(folder / "robot.toml", "stall_torque_Nm = 1.5", "stall_torque_Nm = 1.5\n" + line)
    key = line.split(" =")[0]
    expect_error(folder, "robot.toml", f"servos.RightKnee.{key}", "positive number")


def test_urdf_that_does_not_parse(folder: Path):
    edit(folder / "robot.urdf", "</robot>", "</robo")
    expect_error(folder, "robot.urdf", "URDF")


def test_missing_urdf_file(folder: Path):
    (folder / "robot.urdf").unlink()
    expect_error(folder, "robot.toml", "urdf", "robot.urdf")


def test_folder_without_robot_toml(tmp_path: Path):
    expect_error(tmp_path, "robot.toml")


def test_the_designer_starts_a_robot_at_its_robot_toml_defaults(tmp_path):
    """A robot.toml [defaults] value is what the designer's sliders start at, as on the command line."""
    import shutil

    from gait_designer.app.param_values import defaults
    from gait_designer.planners import get_planner
    from gait_designer.robots import load_robot

    folder = tmp_path / "bot"
    shutil.copytree(load_robot("mk3").folder, folder)
    toml = folder / "robot.toml"
    toml.write_text(toml.read_text() + "\n[defaults]\nstep_length = 0.03\nstep_period = 0.8\n")
    robot = load_robot(folder)
    values = defaults(get_planner("sway"), robot)
    assert values["step_length"] == 0.03 and values["step_period"] == 0.8
    assert defaults(get_planner("sway"), load_robot("mk3"))["step_length"] == 0.04


def test_a_planners_own_robot_toml_defaults_take_precedence_for_that_planner_only(tmp_path):
    """``[defaults.<planner>]`` sets one planner's defaults over ``[defaults]``; other planners keep ``[defaults]``."""
    import shutil

    from gait_designer.planners import get_planner
    from gait_designer.planners.common.params import resolve
    from gait_designer.robots import load_robot

    folder = tmp_path / "bot"
    shutil.copytree(load_robot("mk3").folder, folder)
    toml = folder / "robot.toml"
    toml.write_text(toml.read_text() + "\n[defaults]\nstep_period = 0.8\n\n[defaults.vip]\nstep_period = 0.7\n"
                    "lateral_length_ratio = 1.5\n")
    robot = load_robot(folder)
    assert robot.planner_defaults["vip"] == {"step_period": 0.7, "lateral_length_ratio": 1.5}
    vip = resolve(get_planner("vip").params, {}, robot=robot, planner="vip")
    assert (vip["step_period"], vip["lateral_length_ratio"]) == (0.7, 1.5)
    assert resolve(get_planner("vip").params, {"step_period": 0.9}, robot=robot, planner="vip")["step_period"] == 0.9
    assert resolve(get_planner("multiphase").params, {}, robot=robot, planner="multiphase")["step_period"] == 0.8


def test_a_papers_setting_comes_after_defaults_and_before_a_planners_findings(tmp_path):
    """``[paper.<planner>]`` (a paper's walking settings for the robot) takes precedence over ``[defaults]`` and
    gives way to ``[defaults.<planner>]``; a flat value in ``[paper]`` is an error naming the key."""
    import shutil

    from gait_designer.planners import get_planner
    from gait_designer.planners.common.params import resolve
    from gait_designer.robots import load_robot
    from gait_designer.robots.errors import RobotError

    folder = tmp_path / "bot"
    shutil.copytree(load_robot("mk3").folder, folder)
    toml = folder / "robot.toml"
    text = toml.read_text()
    toml.write_text(text + "\n[defaults]\nstep_period = 0.8\n\n[paper.multiphase]\nstep_period = 0.7\n"
                    "step_length = 0.05\n\n[defaults.multiphase]\nstep_length = 0.045\n")
    robot = load_robot(folder)
    assert robot.paper_defaults["multiphase"] == {"step_period": 0.7, "step_length": 0.05}
    got = resolve(get_planner("multiphase").params, {}, robot=robot, planner="multiphase")
    assert (got["step_period"], got["step_length"]) == (0.7, 0.045)
    assert load_robot("mk3").paper_defaults["final-states"] == {"step_period": 0.6}   # Table 3's 0.6 s
    toml.write_text(text + "\n[paper]\nstep_period = 0.7\n")
    with pytest.raises(RobotError, match="paper.step_period"):
        load_robot(folder)


@pytest.mark.parametrize(("block", "key", "words"), [
    ("[defaults.vip]\nsway_width = 0.02\n", "defaults.vip.sway_width", "has no parameter"),
    ("[defaults.vip]\nstep_period = 9.0\n", "defaults.vip.step_period", "out of range"),
    ("[defaults.vip]\nstep_period = true\n", "defaults.vip.step_period", "number or a choice"),
    ("[defaults.vipp]\nstep_period = 0.7\n", "defaults.vipp", "no planner is called"),
])
def test_bad_planner_defaults_name_the_key(tmp_path, block, key, words):
    import shutil

    from gait_designer.planners import plan
    from gait_designer.planners.errors import PlannerError
    from gait_designer.robots import RobotError, load_robot

    folder = tmp_path / "bot"
    shutil.copytree(load_robot("mk3").folder, folder)
    toml = folder / "robot.toml"
    toml.write_text(toml.read_text() + "\n" + block)
    with pytest.raises((RobotError, PlannerError)) as err:
        plan(load_robot(folder), "vip", {"n_steps": 2})
    assert key in str(err.value) and words in str(err.value)
