"""A session's parameter values (app.param_values): defaults that follow other sliders, robots and planners."""
from __future__ import annotations

import shutil

import pytest

from gait_designer.app import param_values as pvals
from gait_designer.planners import get_planner
from gait_designer.robots import load_robot


def _natural(spec, robot, values):
    return next(p for p in spec.params_for(robot) if p.name == "sway_width").followed(robot, values)


def test_the_sway_width_follows_a_slider_unless_moved_and_ignores_a_value_out_of_range():
    robot, spec = load_robot("mk1"), get_planner("sway")
    before = pvals.defaults(spec, robot)
    now = {**before, "step_period": 1.2}
    moved = pvals.follow_params(spec, robot, before, now, "step_period")
    assert moved == {"sway_width": _natural(spec, robot, now)} and moved["sway_width"] != before["sway_width"]
    assert pvals.follow_params(spec, robot, before, {**now, "sway_width": 0.05}, "step_period") == {}
    assert pvals.follow_params(spec, robot, before, {**before, "step_period": 9.0}, "step_period") == {}
    assert pvals.follow_params(spec, robot, before, {**before, "com_height": 0.0}, "com_height") == {}
    assert pvals.follow_params(get_planner("vip"), robot, before, now, "step_period") == {}


def test_a_following_width_keeps_following_on_another_robot():
    spec, mk1, hoap1 = get_planner("sway"), load_robot("mk1"), load_robot("hoap1")
    values = {**pvals.defaults(spec, mk1), "step_period": 1.2}
    values["sway_width"] = _natural(spec, mk1, values)
    out = pvals.follow_robot(spec, values, mk1, hoap1)
    assert out["step_period"] == 1.2 and out["sway_width"] == _natural(spec, hoap1, out)
    assert out["sway_width"] != values["sway_width"]


def test_switching_planner_takes_the_robots_setting_for_it_over_another_planners_default():
    """Mk.5: sway at its defaults → vip gives the robot.toml's [defaults.vip] (0.7 s, 50 mm), not sway's 0.6 s, 40 mm;
    a value the user moved is carried."""
    mk5 = load_robot("mk5")
    sway, vip = get_planner("sway"), get_planner("vip")
    at_defaults = pvals.defaults(sway, mk5)
    out = pvals.carried_over(vip, mk5, at_defaults, source_defaults=at_defaults)
    assert (out["step_period"], out["step_length"]) == (0.7, 0.05)
    moved = {**at_defaults, "step_length": 0.03}
    assert pvals.carried_over(vip, mk5, moved, source_defaults=at_defaults)["step_length"] == 0.03


def test_a_preset_without_a_sway_width_gets_the_width_of_its_period():
    robot, spec = load_robot("hoap1"), get_planner("sway")
    out = pvals.completed(spec, robot, {"step_period": 2.0})
    assert out["step_period"] == 2.0 and out["sway_width"] == pytest.approx(_natural(spec, robot, out))


def test_planners_listing_survives_a_robot_default_out_of_range(tmp_path):
    """One bad [defaults] value: the listing still answers for every other parameter (the follow needs all)."""
    folder = tmp_path / "bot"
    shutil.copytree(load_robot("mk1").folder, folder)
    toml = folder / "robot.toml"
    toml.write_text(toml.read_text().replace("[info]", "[defaults]\nstep_length = 0.5\n\n[info]", 1))
    entry = get_planner("sway").to_json_for(load_robot(folder))
    names = {e["name"]: e for e in entry["params"]}
    assert names["sway_width"]["default"] > 0 and names["step_period"]["default"] > 0
