"""The command line of the CONTRACT: listings, plan files, exit codes, whole-or-nothing output."""
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from gait_designer.app.cli import main

ROOT = Path(__file__).resolve().parents[1]


def run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "gait_designer", *args], cwd=ROOT, capture_output=True, text=True,
                          timeout=300)


def test_robots_json_lists_the_six_robots_with_the_contract_keys(capsys):
    assert main(["robots", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert [r["name"] for r in rows] == ["mk1", "mk2", "mk3", "mk4", "mk5", "hoap1"]
    for r in rows:
        assert set(r) >= {"name", "dof", "height_m", "leg_length_m", "mass_kg", "sole", "urdf"}
        assert set(r["sole"]) == {"length_m", "width_m"}
        assert Path(r["urdf"]).is_absolute() and Path(r["urdf"]).is_file()


def test_planners_json_has_the_contract_shape(capsys):
    assert main(["planners", "--json"]) == 0
    specs = json.loads(capsys.readouterr().out)
    names = [s["name"] for s in specs]
    assert "sway" in names and "straight" in names
    for s in specs:
        assert s["summary"]
        for p in s["params"]:
            assert {"name", "default", "unit", "help"} <= set(p)
            if "choices" in p:
                assert p["default"] in p["choices"]
            else:
                assert p["min"] <= p["default"] <= p["max"] and p["step"] > 0


def test_plan_writes_a_gait_plan_file(tmp_path, capsys):
    out = tmp_path / "plan.json"
    code = main(["plan", "--robot", "mk3", "--planner", "sway", "--set", "n_steps=4", "--set", "iterations=3",
                 "--out", str(out)])
    assert code == 0
    assert "ZMP error" in capsys.readouterr().out
    doc = json.loads(out.read_text())
    assert doc["schema"] == "gait-plan/1" and doc["robot"] == "mk3" and doc["planner"] == "sway"
    n = len(doc["t"])
    assert len(doc["q"]) == n and len(doc["q"][0]) == len(doc["joint_names"])
    assert len(doc["com"][0]) == 3 and len(doc["base"][0]) == 7 and len(doc["feet"]["left"][0]) == 4
    assert set(doc["support"]) <= {"left", "right", "double"}
    assert doc["params"]["n_steps"] == 4 and "step_length" in doc["params"]  # defaults filled in
    for key in ("zmp_error_rms_m", "zmp_error_max_m", "zmp_margin_min_m", "ksi_mean", "kti_mean",
                "knee_angle_max_deg", "knee_torque_rms_Nm", "energy_J", "energy_cycle_J",
                "waist_height_range_m", "joint_speed_max_rad_s", "iterations_run", "converged", "plan_time_s"):
        assert key in doc["metrics"], key


@pytest.mark.parametrize("args, needle", [
    (["plan", "--robot", "nosuch", "--planner", "sway"], "unknown robot"),
    (["plan", "--robot", "mk3", "--planner", "nosuch"], "unknown planner"),
    (["plan", "--robot", "mk3", "--planner", "sway", "--set", "step_length=9"], "out of range"),
    (["plan", "--robot", "mk3", "--planner", "sway", "--set", "bogus=1"], "unknown parameter"),
    (["plan", "--robot", "mk3", "--planner", "sway", "--set", "step_length"], "KEY=VALUE"),
    (["plan", "--planner", "sway"], "--robot is required"),
])
def test_bad_input_exits_2_with_one_line_and_no_file(tmp_path, args, needle):
    out = tmp_path / "plan.json"
    proc = run(*args, "--out", str(out))
    assert proc.returncode == 2, proc.stderr
    assert needle in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1 and "Traceback" not in proc.stderr
    assert not out.exists() and list(tmp_path.iterdir()) == []


def test_malformed_preset_exits_2(tmp_path):
    preset = tmp_path / "p.json"
    preset.write_text('{"schema": "gait-preset/1", "robot": "mk3", "planner": "sway", "params": {"step_length": -1}}')
    proc = run("plan", "--preset", str(preset), "--out", str(tmp_path / "x.json"))
    assert proc.returncode == 2 and "out of range" in proc.stderr and "Traceback" not in proc.stderr
    preset.write_text("{not json")
    proc = run("plan", "--preset", str(preset))
    assert proc.returncode == 2 and "not valid JSON" in proc.stderr


def test_malformed_robot_folder_exits_2(tmp_path):
    folder = tmp_path / "bot"
    folder.mkdir()
    (folder / "robot.toml").write_text('name = "bot"\nurdf = "missing.urdf"\n')
    proc = run("plan", "--robot", str(folder), "--planner", "sway")
    assert proc.returncode == 2
    assert "robot.toml" in proc.stderr and "urdf" in proc.stderr and "Traceback" not in proc.stderr


def test_preset_then_set_overrides(tmp_path, capsys):
    preset = tmp_path / "p.json"
    preset.write_text(json.dumps({"schema": "gait-preset/1", "robot": "mk3", "planner": "sway",
                                  "params": {"n_steps": 4, "iterations": 2, "step_length": 0.03}}))
    out = tmp_path / "plan.json"
    assert main(["plan", "--preset", str(preset), "--set", "step_length=0.02", "--out", str(out)]) == 0
    params = json.loads(out.read_text())["params"]
    assert params["n_steps"] == 4 and params["step_length"] == 0.02


SIM_KEYS = {"engine", "walked", "fell_at_s", "fall_cause", "settle_s", "rate_hz", "compliance_compensation",
            "torso_tilt_max_deg", "distance_m", "planned_distance_m", "distance_ratio", "heading_deg",
            "planned_heading_deg", "lateral_drift_m", "cop_zmp_rms_m", "cop_zmp_max_m", "foot_slip_max_m",
            "saturated_s", "peak_torque_ratio", "real_time_factor"}
MK3_SWAY_4 = ["--robot", "mk3", "--planner", "sway", "--set", "n_steps=4"]


def test_simulate_writes_the_plan_file_with_the_sim_block(tmp_path, capsys):
    out = tmp_path / "sim.json"
    assert main(["simulate", *MK3_SWAY_4, "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "walks in simulation" in text and "compensation on" in text
    doc = json.loads(out.read_text())
    assert doc["schema"] == "gait-plan/1" and len(doc["q"]) == len(doc["t"])      # the plan file, plus:
    sim = doc["sim"]
    assert set(sim) >= SIM_KEYS
    assert sim["walked"] is True and sim["fell_at_s"] is None and sim["fall_cause"] is None
    assert sim["rate_hz"] == 50.0 and sim["compliance_compensation"] is True
    assert set(sim["saturated_s"]) == set(doc["joint_names"]) == set(sim["peak_torque_ratio"])
    rec = doc["compliance_compensation"]
    assert rec["enabled"] is True and set(rec["stiffness_Nm_per_rad"]) == set(doc["joint_names"])
    assert all(k > 0 for k in rec["stiffness_Nm_per_rad"].values())


def test_a_plan_that_must_fall_exits_4_with_the_words_and_the_file(tmp_path):
    out = tmp_path / "sim.json"
    proc = run("simulate", "--robot", "mk3", "--planner", "sway", "--set", "iterations=0", "--set", "sway_width=0",
               "--out", str(out))
    assert proc.returncode == 4, proc.stderr
    (line,) = proc.stderr.strip().splitlines()
    assert "falls in simulation at " in line and " s: " in line and "Traceback" not in proc.stderr
    sim = json.loads(out.read_text())["sim"]                     # the evidence is written
    assert sim["walked"] is False and sim["fell_at_s"] > 0 and sim["fall_cause"]
    assert f"at {sim['fell_at_s']:.2f} s" in line


def test_plan_simulate_adds_the_block_and_records_no_compensation(tmp_path, capsys):
    out = tmp_path / "plan.json"
    code = main(["plan", *MK3_SWAY_4, "--simulate", "--rate", "100", "--no-compliance-compensation",
                 "--out", str(out)])
    assert code in (0, 4)                                         # uncompensated, this walk may well fall
    doc = json.loads(out.read_text())
    assert set(doc["sim"]) >= SIM_KEYS and doc["sim"]["rate_hz"] == 100.0
    assert doc["sim"]["compliance_compensation"] is False and doc["compliance_compensation"]["enabled"] is False
    assert (code == 0) == doc["sim"]["walked"]
    assert "compensation off" in capsys.readouterr().out
    assert main(["plan", *MK3_SWAY_4, "--out", str(out)]) == 0
    assert "sim" not in json.loads(out.read_text())              # plan without --simulate: as before


@pytest.mark.parametrize("args, needle", [
    (["simulate", "--robot", "nosuch", "--planner", "sway"], "unknown robot"),
    (["simulate", *MK3_SWAY_4, "--rate", "0"], "--rate"),
    (["plan", *MK3_SWAY_4, "--simulate", "--rate", "nan"], "--rate"),
    (["plan", *MK3_SWAY_4, "--rate", "40"], "add --simulate"),
    (["plan", *MK3_SWAY_4, "--no-compliance-compensation"], "add --simulate"),
])
def test_simulate_bad_input_exits_2(tmp_path, args, needle):
    out = tmp_path / "sim.json"
    proc = run(*args, "--out", str(out))
    assert proc.returncode == 2 and needle in proc.stderr, proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1 and not out.exists()


def _tight_mk3(tmp_path: Path) -> tuple[Path, float]:
    """A copy of mk3 whose l_knee limit lies between the planned and the compensated maximum of MK3_SWAY_4."""
    from gait_designer.app.joint_table import commanded_table, resample
    from gait_designer.planners import plan
    from gait_designer.robots import load_robot

    robot = load_robot("mk3")
    p = plan(robot, "sway", {"n_steps": 4})
    j = robot.joint_names.index("l_knee")
    plain, comp = resample(p, 50.0).deg[:, j].max(), commanded_table(robot, p, 50.0).deg[:, j].max()
    assert comp > plain + 0.1
    folder = tmp_path / "mk3"
    shutil.copytree(robot.folder, folder)
    lines, section = [], ""
    for line in (folder / "robot.toml").read_text().splitlines():
        section = line.strip() if line.startswith("[") else section
        key = line.split("=")[0].strip()
        if section == "[servos.l_knee]" and key == "max_deg":
            line = f"max_deg = {(plain + comp) / 2:.3f}"
        elif section.endswith("ankle_roll]") and key in ("min_deg", "max_deg"):    # the plan's own ±20.5°
            line = f"{key} = {'-' if key == 'min_deg' else ''}25.0"
        lines.append(line)
    (folder / "robot.toml").write_text("\n".join(lines) + "\n")
    return folder, (plain + comp) / 2


def test_export_compensation_pushes_a_joint_past_its_limit_exit_3(tmp_path):
    folder, limit = _tight_mk3(tmp_path)
    base = ["export", "--robot", str(folder), "--planner", "sway", "--set", "n_steps=4", "--format", "json"]
    out = tmp_path / "walk.json"
    proc = run(*base, "--out", str(out))
    assert proc.returncode == 3, proc.stderr
    assert "l_knee" in proc.stderr and "angle above max_deg" in proc.stderr and not out.exists()
    proc = run(*base, "--out", str(out), "--no-compliance-compensation")
    assert proc.returncode == 0, proc.stderr
    assert "compensation off" in proc.stdout
    doc = json.loads(out.read_text())
    assert doc["compliance_compensation"]["enabled"] is False
    assert max(row[doc["joints"].index("l_knee")] for row in doc["frames"]) <= limit


def test_a_closed_output_pipe_ends_quietly():
    """``gait-designer planners | head -1``: the reader goes away first; no error, no traceback, status 0."""
    read_end, write_end = os.pipe()
    os.close(read_end)
    try:
        proc = subprocess.run([sys.executable, "-m", "gait_designer", "planners"], cwd=ROOT, stdout=write_end,
                              stderr=subprocess.PIPE, text=True, timeout=120)
    finally:
        os.close(write_end)
    assert proc.returncode == 0 and proc.stderr == "", proc.stderr
