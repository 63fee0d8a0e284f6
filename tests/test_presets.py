"""gait-preset/1 parsing: size cap, schema, planner and parameter validation."""
import json

import pytest

from gait_designer.planners.common.presets import MAX_PRESET_BYTES, Preset, parse_preset
from gait_designer.planners.errors import PresetError


def test_round_trip():
    preset = Preset(robot="mk3", planner="sway", params={"step_length": 0.03}, name="demo")
    back = parse_preset(json.dumps(preset.to_json()).encode())
    assert back == preset


@pytest.mark.parametrize("doc, needle", [
    (b"\xff\xfe", "UTF-8"),
    (b"[1, 2]", "JSON object"),
    (b'{"schema": "gait-preset/2", "robot": "mk3", "planner": "sway"}', "schema"),
    (b'{"schema": "gait-preset/1", "planner": "sway"}', "'robot'"),
    (b'{"schema": "gait-preset/1", "robot": "mk3", "planner": "nosuch"}', "unknown planner"),
    (b'{"schema": "gait-preset/1", "robot": "mk3", "planner": "sway", "params": [1]}', "'params'"),
    (b'{"schema": "gait-preset/1", "robot": "mk3", "planner": "sway", "params": {"step_length": 5}}', "out of range"),
    (b'{"schema": "gait-preset/1", "robot": "mk3", "planner": "sway", "params": {"nope": 1}}', "unknown parameter"),
])
def test_malformed_presets_are_refused_with_a_message(doc, needle):
    with pytest.raises(PresetError, match=needle):
        parse_preset(doc, source="upload")


def test_size_cap():
    big = b'{"schema": "gait-preset/1", "pad": "' + b"x" * MAX_PRESET_BYTES + b'"}'
    with pytest.raises(PresetError, match="too large"):
        parse_preset(big)


def test_a_parameter_under_its_older_name_is_read_as_the_current_one(tmp_path):
    """double-support's pendulum_length_ratio is now lateral_height_ratio (the lateral_* name set of the lateral
    pendulums; vip's lateral_length_ratio has another reference length, so another name): a preset, a --set, a
    sweep axis and a robot.toml default written with the older name mean what they meant, and the preset says
    so once; both names at once is an error."""
    import json

    import numpy as np

    from gait_designer.app.explore.space import parse_axis
    from gait_designer.planners import ParamError, get_planner, plan
    from gait_designer.planners.common.presets import parse_preset

    doc = {"schema": "gait-preset/1", "robot": "mk3", "planner": "double-support",
           "params": {"pendulum_length_ratio": 1.3, "n_steps": 4}}
    preset = parse_preset(json.dumps(doc), source="old.json")
    assert preset.params == {"lateral_height_ratio": 1.3, "n_steps": 4}
    assert len(preset.notes) == 1 and "pendulum_length_ratio (now lateral_height_ratio)" in preset.notes[0]
    assert parse_preset(json.dumps({**doc, "params": {"n_steps": 4}}), source="new.json").notes == ()
    a = plan("mk3", "double-support", {"pendulum_length_ratio": 1.3, "n_steps": 4})
    b = plan("mk3", "double-support", preset.params)
    assert np.array_equal(a.com, b.com) and a.params["lateral_height_ratio"] == 1.3
    with pytest.raises(ParamError, match="name the same parameter"):
        plan("mk3", "double-support", {"pendulum_length_ratio": 1.3, "lateral_height_ratio": 1.0})
    spec = get_planner("double-support")
    axis = parse_axis("pendulum_length_ratio=1.0,1.2", {p.name: p for p in spec.params}, planner=spec.name,
                      intervals=False)
    assert axis.param.name == "lateral_height_ratio"
    entry = next(p for p in spec.to_json()["params"] if p["name"] == "lateral_height_ratio")
    assert entry["aliases"] == ["pendulum_length_ratio"]
    import shutil
    from pathlib import Path

    from gait_designer.robots import load_robot

    folder = tmp_path / "mk3"
    shutil.copytree(Path(__file__).resolve().parent.parent / "robots" / "mk3", folder)
    with (folder / "robot.toml").open("a") as f:
        f.write('\n[defaults.double-support]\npendulum_length_ratio = 1.3\n')
    assert plan(load_robot(folder), "double-support", {"n_steps": 4}).params["lateral_height_ratio"] == 1.3
