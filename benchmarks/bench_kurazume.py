"""The Kurazume planners on HOAP-1, 10 steps, dt = 0.01 s: medians of the planning time.

Rows: the sway compensation trajectory alone (Eqs. 1–6, footsteps included);
``sway`` with 0 iterations (the single-mass trajectory, its IK and multi-body
ZMP); ``sway`` with 20 iterations of the convergent calculation; ``straight``
with 100 iterations.  For each: the planner's own time (``Planner.run``) and
the whole ``planners.plan`` call (planning plus the shared evaluation:
COM, ZMP, indices, inverse dynamics), with the aims of this machine.

    python -m benchmarks.bench_kurazume [--repeat N]
"""
from __future__ import annotations

import argparse

from benchmarks.harness import median_time, print_table

CASES = (
    ("sway, 0 iterations", "sway", {"iterations": 0}, 0.005),
    ("sway, 20 iterations", "sway", {"iterations": 20, "tolerance": 1e-7}, 0.150),
    ("straight, 100 iterations", "straight", {"iterations": 100, "tolerance": 1e-7}, 1.0),
)


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5, help="timed runs per case (fewer for the slow cases)")
    args = ap.parse_args([] if argv is None else argv)

    from planners import get_planner, plan
    from planners.context import PlanContext
    from planners.footsteps import footsteps_from_params
    from planners.params import resolve
    from planners.sway_compensation import sway_compensation
    from robots import load_robot

    robot = load_robot("hoap1")
    base = {"n_steps": 10, "dt": 0.01}
    rows = []
    sway = get_planner("sway")
    p0 = resolve(sway.params, base, robot=robot, planner="sway")

    def trajectory():
        fs = footsteps_from_params(p0, robot.tread)
        return sway_compensation(fs, com_height=p0["com_height"], sway_width=p0["sway_width"],
                                 sole=(robot.sole_length, robot.sole_width))

    med, p95 = median_time(trajectory, repeat=max(args.repeat, 15))
    fs = footsteps_from_params(p0, robot.tread)
    rows.append(["sway compensation trajectory", fs.n, "-", med * 1000, "-", p95 * 1000, "-"])
    for label, name, values, aim in CASES:
        spec = get_planner(name)
        params = resolve(spec.params, {**base, **values}, robot=robot, planner=name)
        repeat = args.repeat if aim < 0.5 else max(2, args.repeat // 2)
        run_med, _ = median_time(lambda: spec.run(robot, params, PlanContext()), repeat=repeat)
        result = {}
        plan_med, plan_p95 = median_time(lambda: result.setdefault("p", plan(robot, name, {**base, **values})),
                                         repeat=repeat, warmup=0)
        p = result["p"]
        rows.append([label, p.n, p.metrics["iterations_run"], run_med * 1000, plan_med * 1000, plan_p95 * 1000,
                     f"{aim * 1000:g}"])
    print_table("Kurazume planners, hoap1, 10 steps, dt = 0.01 s (times in ms)",
                ["case", "frames", "iterations", "run median", "plan median", "p95", "aim"], rows)
    print("run: the planner alone (Planner.run); plan: planners.plan (planning and the shared evaluation).\n"
          "The sway row with 0 iterations is bounded below by the IK of the trajectory and the evaluation\n"
          "(inverse dynamics frame by frame); the trajectory row is the analytic part alone.")


if __name__ == "__main__":
    main()
