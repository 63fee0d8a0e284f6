"""Sweeps and tuning on a Dask distributed cluster (a local one, two worker processes, started here): the same rows
as the local pool, a user's robot shipped to the workers, a worker lost mid-sweep costing only its plans."""
from __future__ import annotations

import os
import shutil
import signal
import threading
from pathlib import Path

import pandas as pd
import pytest

from gait_designer.app.cli import main
from gait_designer.app.explore.robot_bundle import RobotSource, bundle_root, pack_robot
from gait_designer.app.explore.runners import DaskRunner, LocalRunner
from gait_designer.app.explore.space import parse_axes
from gait_designer.app.explore.sweep import SweepSpec, run_sweep, sweep_designs
from gait_designer.planners import get_planner
from gait_designer.planners.common.params import params_for
from gait_designer.robots import load_robot

distributed = pytest.importorskip("distributed")
QUICK = ["--set", "n_steps=4", "--set", "iterations=3"]
GRID = ["--vary", "step_length=0.02:0.05:3", "--vary", "step_period=0.6,0.8"]
WALL = ["plan_time_s"]          # the only column that differs between runs: a wall time


@pytest.fixture(scope="module")
def cluster():
    c = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                                 host="127.0.0.1", silence_logs=50)
    yield c
    c.close()


def _sweep(out: Path, *extra: str, robot: str = "mk3") -> pd.DataFrame:
    assert main(["sweep", "--robot", robot, "--planner", "sway", *QUICK, *GRID, *extra, "--out", str(out)]) == 0
    return pd.read_csv(out).drop(columns=WALL)


def test_a_cluster_sweep_gives_the_local_rows(cluster, tmp_path):
    local = _sweep(tmp_path / "local.csv", "--workers", "2")
    remote = _sweep(tmp_path / "cluster.csv", "--cluster", cluster.scheduler_address)
    pd.testing.assert_frame_equal(local, remote)


def test_a_users_robot_travels_to_the_workers_as_a_bundle(cluster, tmp_path):
    shipped = load_robot("mk3")
    folder = tmp_path / "my_robot"
    folder.mkdir()
    toml = shipped.toml_path.read_text().replace('urdf = "robot.urdf"', f'urdf = "{shipped.urdf_path}"')
    assert str(shipped.urdf_path) in toml                       # an absolute path outside the folder
    (folder / "robot.toml").write_text(toml)
    source, bundle = pack_robot(load_robot(folder))
    assert source.digest and bundle and source.ref.endswith("my_robot")
    local = _sweep(tmp_path / "local.csv", "--workers", "1", robot=str(folder))
    remote = _sweep(tmp_path / "cluster.csv", "--cluster", cluster.scheduler_address, robot=str(folder))
    pd.testing.assert_frame_equal(local, remote)
    with distributed.Client(cluster.scheduler_address) as client:
        seen = client.run(lambda d=source.digest: (bundle_root() / d / "robot.toml").exists()
                          or any((bundle_root() / d).rglob("robot.toml")))
    assert any(seen.values())                                   # the workers planned from their unpacked copy


def test_a_worker_lost_mid_sweep_costs_only_its_in_flight_plans(cluster, tmp_path):
    params = params_for(get_planner("sway").params, load_robot("mk3"))
    axes = parse_axes(["step_length=0.02:0.05:6", "step_period=0.6,0.8"], params, planner="sway", intervals=False)
    spec = SweepSpec(source=RobotSource("mk3"), planner="sway", axes=axes, fixed={"n_steps": 6, "iterations": 5})
    pool = LocalRunner(2)
    expected = {r["index"]: r for r in pool.rows(sweep_designs(spec))}
    pool.close()
    runner = DaskRunner(cluster.scheduler_address)
    pids = list(runner.client.run(os.getpid).values())
    killed = threading.Event()

    def kill_one(row):
        if not killed.is_set():
            killed.set()
            os.kill(pids[0], signal.SIGKILL)                   # a machine of the cluster goes away

    try:
        rows = run_sweep(spec, runner, on_row=kill_one)
    finally:
        runner.close()
    assert killed.is_set() and [r["index"] for r in rows] == list(range(12))
    for r in rows:
        assert {k: v for k, v in r.items() if k not in WALL} == \
            {k: v for k, v in expected[r["index"]].items() if k not in WALL}
    cluster.wait_for_workers(2, timeout=60)                     # the nanny restarts the lost worker


def test_tuning_on_the_cluster_takes_the_local_steps(cluster, tmp_path):
    common = ["tune", "--robot", "mk3", "--planner", "sway", *QUICK, "--minimize", "electrical_energy_cycle_J",
              "--subject-to", "zmp_margin_min_m>=0.005", "--vary", "sway_width=0.05:0.09", "--budget", "8",
              "--batch", "4"]
    assert main([*common, "--workers", "2", "--out", str(tmp_path / "local.json")]) == 0
    assert main([*common, "--cluster", cluster.scheduler_address, "--out", str(tmp_path / "remote.json")]) == 0
    a = pd.read_csv(tmp_path / "local.trials.csv").drop(columns=WALL)
    b = pd.read_csv(tmp_path / "remote.trials.csv").drop(columns=WALL)
    pd.testing.assert_frame_equal(a, b)
    assert (tmp_path / "local.json").read_text() == (tmp_path / "remote.json").read_text()
    shutil.rmtree(tmp_path)
