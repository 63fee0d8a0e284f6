"""Searched robot defaults kept on disk: a later process takes them without planning, keyed by the robot's files
and the code."""
from __future__ import annotations

import shutil

import pytest

from gait_designer.planners import get_planner
from gait_designer.planners.common import default_search, derived_cache
from gait_designer.robots import load_robot
from gait_designer.robots.model import _load_cached


@pytest.fixture
def robot_copy(tmp_path, monkeypatch):
    monkeypatch.setenv("GAIT_DESIGNER_CACHE", str(tmp_path / "cache"))
    shipped = load_robot("mk4")
    folder = tmp_path / "mk4_copy"
    shutil.copytree(shipped.folder, folder)
    return folder


def _vip_search():
    p = next(p for p in get_planner("vip").params if p.name == "step_period")
    return p.robot_default


def test_a_later_process_takes_the_searched_defaults_from_disk_without_planning(robot_copy, monkeypatch):
    robot = load_robot(robot_copy)
    first = get_planner("vip").param("step_period").default_for(robot)
    stored = list((derived_cache.cache_dir() / "defaults").glob("*.json"))
    assert len(stored) == 1
    calls = []
    monkeypatch.setattr(default_search, "first_clean", lambda *a, **k: calls.append(1) or {})
    _load_cached.cache_clear()                             # as a new process: a new robot model, nothing in memory
    fresh = load_robot(robot_copy)
    assert fresh.model is not robot.model
    again = get_planner("vip").param("step_period").default_for(fresh)
    assert again == first and calls == []


def test_an_edited_robot_is_searched_again(robot_copy, monkeypatch):
    get_planner("vip").param("step_period").default_for(load_robot(robot_copy))
    toml = robot_copy / "robot.toml"
    toml.write_text(toml.read_text() + "\n# edited\n")
    calls = []
    real = default_search.first_clean
    monkeypatch.setattr(default_search, "first_clean", lambda *a, **k: calls.append(1) or real(*a, **k))
    get_planner("vip").param("step_period").default_for(load_robot(robot_copy))
    assert calls == [1] and len(list((derived_cache.cache_dir() / "defaults").glob("*.json"))) == 2


def test_off_keeps_nothing_on_disk(robot_copy, monkeypatch, tmp_path):
    monkeypatch.setenv("GAIT_DESIGNER_CACHE", "off")
    get_planner("vip").param("step_period").default_for(load_robot(robot_copy))
    assert derived_cache.cache_dir() is None and not (tmp_path / "cache").exists()
