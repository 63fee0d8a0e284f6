"""Sweeps and tuning on this machine: the tables' rows are the planner's own results, resumable, and bad input is
exit 2 with nothing written."""
from __future__ import annotations

import io
import json
import math
from pathlib import Path

import pandas as pd
import pytest

from gait_designer.app.cli import main
from gait_designer.app.explore.checkpoint import checkpoint_path
from gait_designer.app.explore.progress import Progress
from gait_designer.app.explore.robot_bundle import RobotSource
from gait_designer.app.explore.rows import Design, design_row
from gait_designer.app.explore.runners import LocalRunner
from gait_designer.app.explore.space import parse_axes, sample_points
from gait_designer.app.explore.sweep import SweepSpec, run_sweep, sweep_designs
from gait_designer.planners import get_planner, plan
from gait_designer.planners.common.params import params_for
from gait_designer.planners.common.presets import read_preset
from gait_designer.robots import load_robot

QUICK = ["--set", "n_steps=4", "--set", "iterations=3"]      # short sway walks: a sweep test plans in seconds
GRID = ["--vary", "step_length=0.02:0.05:3", "--vary", "step_period=0.6,0.8"]


@pytest.fixture(scope="module")
def grid_csv(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("sweep") / "grid.csv"
    assert main(["sweep", "--robot", "mk3", "--planner", "sway", *QUICK, *GRID, "--workers", "2",
                 "--out", str(out)]) == 0
    return out


def test_a_grid_sweep_holds_every_point_and_each_row_is_the_planners_own_plan(grid_csv):
    df = pd.read_csv(grid_csv)
    assert list(df["index"]) == list(range(6))
    assert list(zip(df["step_length"], df["step_period"], strict=True)) == [
        (a, b) for a in (0.02, 0.035, 0.05) for b in (0.6, 0.8)]           # row-major, the last axis fastest
    assert list(df.columns[:3]) == ["index", "step_length", "step_period"]
    assert df["error"].isna().all() and (df["warnings"] >= 0).all()
    for i in (0, 5):                                                         # a round trip through the planner
        p = plan("mk3", "sway", {"n_steps": 4, "iterations": 3, "step_length": df["step_length"][i],
                                 "step_period": df["step_period"][i]})
        for key in ("zmp_margin_min_m", "electrical_energy_cycle_J", "knee_angle_max_deg", "stall_torque_ratio_max"):
            assert df[key][i] == pytest.approx(p.metrics[key], rel=1e-9, abs=1e-12), key
        assert df["sway_width"][i] == p.params["sway_width"] and df["warnings"][i] == len(p.warnings)
    assert not checkpoint_path(grid_csv).exists()           # removed once the table is written


def test_parquet_holds_the_same_table(grid_csv, tmp_path):
    out = tmp_path / "grid.parquet"
    assert main(["sweep", "--robot", "mk3", "--planner", "sway", *QUICK, *GRID, "--workers", "1",
                 "--out", str(out)]) == 0
    a = pd.read_csv(grid_csv).drop(columns=["plan_time_s", "error"])
    b = pd.read_parquet(out).drop(columns=["plan_time_s", "error"])
    pd.testing.assert_frame_equal(a, b, check_dtype=False)


def test_sobol_samples_cover_the_box_deterministically():
    params = params_for(get_planner("sway").params, load_robot("mk3"))
    axes = parse_axes(["step_length=0.02:0.06", "n_steps=4:9", "iterations=0,5"], params, planner="sway",
                      intervals=True)
    a = sample_points(axes, 64, seed=3)
    assert a == sample_points(axes, 64, seed=3) and a != sample_points(axes, 64, seed=4)
    lengths = sorted(p["step_length"] for p in a)
    assert 0.02 <= lengths[0] and lengths[-1] < 0.06
    assert max(b - a for a, b in zip([0.02, *lengths], [*lengths, 0.06], strict=True)) < 0.04 / 64 * 4  # low gaps
    assert {p["n_steps"] for p in a} == set(range(4, 10)) and all(isinstance(p["n_steps"], int) for p in a)
    assert {p["iterations"] for p in a} == {0, 5}


class _Interrupting:
    """A runner that stops (as Ctrl-C would) after ``stop_after`` rows, and counts the designs it was given."""

    def __init__(self, inner, stop_after: int | None = None):
        self.inner, self.stop_after, self.workers, self.given = inner, stop_after, inner.workers, 0

    def rows(self, designs):
        self.given += len(designs)
        for k, row in enumerate(self.inner.rows(designs)):
            if self.stop_after is not None and k == self.stop_after:
                raise KeyboardInterrupt
            yield row

    def close(self):
        self.inner.close()


def test_an_interrupted_sweep_resumes_where_it_stopped(tmp_path):
    params = params_for(get_planner("sway").params, load_robot("mk3"))
    axes = parse_axes(["step_length=0.02:0.05:4"], params, planner="sway", intervals=False)
    spec = SweepSpec(source=RobotSource("mk3"), planner="sway", axes=axes, fixed={"n_steps": 4, "iterations": 2})
    ckpt, fingerprint = tmp_path / "t.csv.checkpoint.jsonl", spec.fingerprint({"robot.toml": b"x"})
    runner = _Interrupting(LocalRunner(1), stop_after=3)
    with pytest.raises(KeyboardInterrupt):
        run_sweep(spec, runner, checkpoint=ckpt, fingerprint=fingerprint)
    runner.close()
    kept = ckpt.read_text().splitlines()
    assert json.loads(kept[0])["checkpoint"] == "gait-sweep/1" and len(kept) == 1 + 3
    with ckpt.open("a") as f:
        f.write('{"index": 3, "cut sho')                      # the line being written when it stopped
    again = _Interrupting(LocalRunner(1))
    rows = run_sweep(spec, again, checkpoint=ckpt, fingerprint=fingerprint)
    again.close()
    assert again.given == 1 and [r["index"] for r in rows] == [0, 1, 2, 3]
    pool = LocalRunner(1)                                      # the same one-thread numerics as the workers
    fresh = sorted(pool.rows(sweep_designs(spec)), key=lambda r: r["index"])
    pool.close()
    for a, b in zip(rows, fresh, strict=True):
        assert {k: v for k, v in a.items() if k != "plan_time_s"} == {k: v for k, v in b.items() if k != "plan_time_s"}


def test_the_cli_resumes_and_refuses_the_checkpoint_of_another_sweep(tmp_path, capsys):
    out = tmp_path / "r.csv"
    args = ["sweep", "--robot", "mk3", "--planner", "sway", *QUICK, "--vary", "step_length=0.02:0.05:2",
            "--out", str(out)]
    spec = SweepSpec(source=RobotSource("mk3"), planner="sway", axes=(), fixed={})
    other = json.dumps({"checkpoint": "gait-sweep/1", "sweep": spec.fingerprint({})})
    checkpoint_path(out).write_text(other + "\n" + json.dumps({"index": 0}) + "\n")
    assert main(args) == 2
    err = capsys.readouterr().err
    assert "checkpoint of another sweep" in err and "delete the file" in err and not out.exists()
    checkpoint_path(out).write_text(other + "\n")           # stopped before its first row: replaced
    assert main(args) == 0 and len(pd.read_csv(out)) == 2 and not checkpoint_path(out).exists()


def test_a_design_that_cannot_be_planned_is_a_row_with_its_error():
    row = design_row(Design(index=7, robot=RobotSource("mk3"), planner="sway", values={"step_length": 5.0}))
    assert row["index"] == 7 and row["step_length"] == 5.0
    assert "step_length" in row["error"] and "range" in row["error"] and row.get("zmp_margin_min_m") is None


@pytest.mark.parametrize(("args", "message"), [
    (["--vary", "nope=1:2:3"], "unknown parameter"),
    (["--vary", "step_length=a:0.05:3"], "expected a number"),
    (["--vary", "step_length=0.05:0.02:3"], "inverted range"),
    (["--vary", "step_length=0.02:0.02:3"], "empty range"),
    (["--vary", "step_length=0.02:0.05:0"], "whole number"),
    (["--vary", "step_length=0.02:0.9:3"], "out of range"),
    (["--vary", "step_length=0.02:0.05:101", "--vary", "step_period=0.5:1:100"], "--max-points 10100"),
    (["--vary", "step_length=0.02:0.05:3", "--max-points", "2"], "--max-points 3"),
    (["--vary", "final_state=1:2:3"], "unknown parameter"),
    (["--vary", "step_length=0.02:0.05:3", "--vary", "step_length=0.01,0.02"], "twice"),
    (["--vary", "step_length=0.02:0.05:3", "--rate", "40"], "--simulate"),
    ([], "at least one --vary"),
])
def test_bad_sweep_input_is_exit_2_with_one_line_and_nothing_written(tmp_path, capsys, args, message):
    out = tmp_path / "t.csv"
    assert main(["sweep", "--robot", "mk3", "--planner", "sway", *args, "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert message in err and len(err.splitlines()) == 1 and "Traceback" not in err
    assert list(tmp_path.iterdir()) == []


def test_a_table_needs_a_known_extension(tmp_path, capsys):
    assert main(["sweep", "--robot", "mk3", "--planner", "sway", *GRID, "--out", str(tmp_path / "t.xlsx")]) == 2
    assert ".csv or .parquet" in capsys.readouterr().err


def test_an_unreachable_cluster_is_exit_2(tmp_path, capsys):
    out = tmp_path / "t.csv"
    assert main(["sweep", "--robot", "mk3", "--planner", "sway", *GRID, "--cluster", "tcp://127.0.0.1:9",
                 "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "cannot reach a Dask scheduler" in err and "dask scheduler" in err and not out.exists()


@pytest.fixture(scope="module")
def tuned(tmp_path_factory):
    folder = tmp_path_factory.mktemp("tune")
    out = folder / "best.json"
    code = main(["tune", "--robot", "mk3", "--planner", "sway", *QUICK, "--minimize", "electrical_energy_cycle_J",
                 "--subject-to", "zmp_margin_min_m>=0.005", "--vary", "sway_width=0.05:0.09",
                 "--vary", "step_period=0.5:1.0", "--budget", "12", "--workers", "2", "--out", str(out)])
    return code, out, folder / "best.trials.csv"


def test_tune_writes_the_best_feasible_design_as_a_preset_that_plans_to_the_same_numbers(tuned):
    code, out, table = tuned
    assert code == 0
    trials = pd.read_csv(table)
    assert len(trials) == 12 and trials["index"].tolist() == list(range(12))
    feasible = trials[trials["zmp_margin_min_m"] >= 0.005]
    assert trials["feasible"].tolist() == (trials["zmp_margin_min_m"] >= 0.005).tolist()
    best = feasible.loc[feasible["electrical_energy_cycle_J"].idxmin()]
    assert trials["pareto"].sum() == 1 and bool(trials.loc[best.name, "pareto"])
    preset = read_preset(out)
    assert (preset.robot, preset.planner) == ("mk3", "sway")
    assert preset.params["sway_width"] == pytest.approx(best["sway_width"], rel=1e-12)
    again = plan(preset.robot, preset.planner, preset.params)
    assert again.metrics["zmp_margin_min_m"] >= 0.005
    assert again.metrics["electrical_energy_cycle_J"] == pytest.approx(best["electrical_energy_cycle_J"], rel=1e-9)
    assert "minimize electrical_energy_cycle_J" in preset.description


def test_tune_with_no_feasible_design_is_exit_5_and_writes_only_the_trials(tmp_path, capsys):
    out = tmp_path / "best.json"
    code = main(["tune", "--robot", "mk3", "--planner", "sway", *QUICK, "--minimize", "energy_cycle_J",
                 "--subject-to", "zmp_margin_min_m>=0.5", "--vary", "sway_width=0.05:0.09", "--budget", "3",
                 "--workers", "1", "--out", str(out)])
    assert code == 5 and not out.exists() and (tmp_path / "best.trials.csv").is_file()
    assert "no design met the constraints" in capsys.readouterr().err


@pytest.mark.parametrize(("args", "message"), [
    (["--vary", "sway_width=0.05:0.09"], "give an objective"),
    (["--minimize", "speed", "--vary", "sway_width=0.05:0.09"], "unknown metric"),
    (["--minimize", "sim_cop_zmp_rms_m", "--vary", "sway_width=0.05:0.09"], "add --simulate"),
    (["--minimize", "energy_J", "--subject-to", "zmp_margin_min_m=>3", "--vary", "sway_width=0.05:0.09"],
     "expected METRIC>=NUMBER"),
    (["--minimize", "energy_J", "--vary", "sway_width=0.09:0.05"], "inverted range"),
    (["--minimize", "energy_J", "--vary", "sway_width=0.05:0.05"], "empty range"),
    (["--minimize", "energy_J", "--vary", "sway_width=0.05:0.09:3"], "expected sway_width=LO:HI"),
    (["--minimize", "energy_J", "--vary", "sway_width=0.05:0.09", "--budget", "0"], "--budget 0"),
])
def test_bad_tune_input_is_exit_2_with_one_line_and_nothing_written(tmp_path, capsys, args, message):
    assert main(["tune", "--robot", "mk3", "--planner", "sway", *args, "--out", str(tmp_path / "b.json")]) == 2
    err = capsys.readouterr().err.strip()
    assert message in err and len(err.splitlines()) == 1
    assert list(tmp_path.iterdir()) == []


def test_progress_prints_a_line_per_tenth_with_the_time_left():
    stream = io.StringIO()
    p = Progress(20, done=4, stream=stream)
    for _ in range(16):
        p.update()
    lines = stream.getvalue().splitlines()
    assert [ln.split(": ")[1].split(" %")[0] for ln in lines] == ["30", "40", "50", "60", "70", "80", "90", "100"]
    assert "(6/20)" in lines[0] and "left" in lines[0] and "left" not in lines[-1]


def test_the_stall_torque_ratio_bounds_each_knee_servos_own_share():
    robot = load_robot("mk3")
    p = plan(robot, "sway", {"n_steps": 4, "iterations": 3})
    ratio = p.metrics["stall_torque_ratio_max"]
    for side in ("left", "right"):
        knee = robot.legs[side].knee
        share = float(p.series[f"knee_torque_{side}_Nm"].max()) / robot.servos[knee].stall_torque_Nm
        assert share <= ratio + 1e-12
    assert 0 < ratio < 5 and math.isfinite(ratio)


def test_a_simulated_sweep_carries_the_physics_checks_verdict(tmp_path):
    from gait_designer.app.physics_check import check_in_physics

    out = tmp_path / "sim.csv"
    assert main(["sweep", "--robot", "mk3", "--planner", "sway", *QUICK, "--vary", "step_length=0.02,0.04",
                 "--simulate", "--workers", "2", "--out", str(out)]) == 0
    df = pd.read_csv(out)
    assert {"sim_walked", "sim_distance_ratio", "sim_cop_zmp_rms_m", "sim_peak_torque_ratio_max"} <= set(df.columns)
    robot = load_robot("mk3")
    check = check_in_physics(robot, plan(robot, "sway", {"n_steps": 4, "iterations": 3, "step_length": 0.04}))
    sim = check.to_json()
    assert bool(df["sim_walked"][1]) == sim["walked"]
    assert df["sim_distance_ratio"][1] == pytest.approx(sim["distance_ratio"], abs=2e-3)


def _dies_on_two(design):
    """A design whose planning kills its process (as a crash in a native library would)."""
    import os

    if design.index == 2:
        os._exit(1)
    return design_row(design)


def test_a_design_that_kills_its_worker_is_a_row_with_that_error_and_the_rest_are_planned(monkeypatch):
    import gait_designer.app.explore.runners as runners

    monkeypatch.setattr(runners, "design_row", _dies_on_two)
    params = params_for(get_planner("sway").params, load_robot("mk3"))
    axes = parse_axes(["step_length=0.02:0.05:5"], params, planner="sway", intervals=False)
    spec = SweepSpec(source=RobotSource("mk3"), planner="sway", axes=axes, fixed={"n_steps": 4, "iterations": 2})
    runner = LocalRunner(2)
    try:
        rows = run_sweep(spec, runner)
    finally:
        runner.close()
    assert [r["index"] for r in rows] == [0, 1, 2, 3, 4]
    assert "worker process died" in rows[2]["error"]
    assert all(r["error"] is None and r["zmp_margin_min_m"] is not None for r in rows if r["index"] != 2)


def test_a_table_of_designs_that_all_fail_still_has_every_parameter_and_metric_column(tmp_path):
    from gait_designer.app.explore.rows import METRIC_COLUMNS, columns_of
    from gait_designer.app.explore.table import write_table

    rows = [design_row(Design(index=i, robot=RobotSource("mk5"), planner="vip", values={"sigma": 1.5}))
            for i in range(2)]
    assert all(r["error"] and "lean" in r["error"] for r in rows)
    assert rows[0]["step_period"] == plan("mk5", "vip").params["step_period"]          # defaults filled in
    out = write_table(tmp_path / "t.csv", rows, columns_of(rows, ["sigma"]))
    df = pd.read_csv(out)
    assert set(METRIC_COLUMNS) <= set(df.columns) and "theta5s" in df.columns
    assert df["zmp_margin_min_m"].isna().all() and list(df.columns[:2]) == ["index", "sigma"]
