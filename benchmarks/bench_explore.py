"""Sweep throughput: plans per second of a 400-point mk3 ``sway`` sweep on 1 and 2 local workers and on a
two-worker local Dask cluster.

The sweep is a 20 × 20 grid of step length (0.02–0.06 m) and step period
(0.5–0.9 s) at mk3's other defaults, run by ``app.explore.sweep.run_sweep``
as ``gait-designer sweep`` runs it (no checkpoint).  Each runner is started
first and warmed on 4 points (its processes' imports and caches), then timed
on the whole grid.  Aims: 2 workers ≥ 1.8× the plans per second of 1, and the
cluster's overhead ≤ 20 % against the 2-worker pool.  The per-plan cost and
the overhead extrapolate to a bigger sweep on N machines.

    python -m benchmarks.bench_explore [--points-per-axis 20]
"""
from __future__ import annotations

import argparse
import time

from benchmarks.harness import print_table
from gait_designer.app.explore.robot_bundle import RobotSource
from gait_designer.app.explore.runners import DaskRunner, LocalRunner
from gait_designer.app.explore.space import parse_axes
from gait_designer.app.explore.sweep import SweepSpec, run_sweep, sweep_designs
from gait_designer.planners import get_planner
from gait_designer.planners.common.params import params_for
from gait_designer.robots import load_robot


def _spec(n: int) -> SweepSpec:
    params = params_for(get_planner("sway").params, load_robot("mk3"))
    axes = parse_axes([f"step_length=0.02:0.06:{n}", f"step_period=0.5:0.9:{n}"], params, planner="sway",
                      intervals=False)
    return SweepSpec(source=RobotSource("mk3"), planner="sway", axes=axes)


def _timed(runner, spec: SweepSpec) -> tuple[float, list]:
    list(runner.rows(sweep_designs(spec)[:4]))            # warm: imports, robot model, caches in every worker
    t0 = time.perf_counter()
    rows = run_sweep(spec, runner)
    return time.perf_counter() - t0, rows


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points-per-axis", type=int, default=20)
    args = parser.parse_args(argv)
    spec = _spec(args.points_per_axis)
    n = args.points_per_axis ** 2
    results = {}
    for label, make in (("local, 1 worker", lambda: LocalRunner(1)), ("local, 2 workers", lambda: LocalRunner(2))):
        runner = make()
        try:
            results[label] = _timed(runner, spec)
        finally:
            runner.close()
    from distributed import LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                      host="127.0.0.1", silence_logs=50) as cluster:
        runner = DaskRunner(cluster.scheduler_address)
        try:
            results["Dask cluster, 2 workers"] = _timed(runner, spec)
        finally:
            runner.close()
    one = results["local, 1 worker"][0]
    two = results["local, 2 workers"][0]
    rows = []
    for label, (wall, got) in results.items():
        per_plan = sum(r["plan_time_s"] or 0 for r in got) / max(len(got), 1)
        rows.append([label, n, f"{wall:.1f}", f"{n / wall:.1f}", f"{one / wall:.2f}x", f"{1e3 * per_plan:.0f}",
                     f"{100 * (wall / two - 1):+.0f} %" if "cluster" in label else ""])
    print_table(f"mk3 sway sweep, {n} points (aims: 2 workers >= 1.8x of 1; cluster overhead <= 20 %)",
                ["runner", "points", "wall s", "plans/s", "vs 1 worker", "ms/plan (in worker)", "vs local 2"], rows)


if __name__ == "__main__":
    main()
