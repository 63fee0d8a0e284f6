"""Every shipped robot × planner in MuJoCo: the default plan's exported table, compensation on and off.

Each planner's default plan (every parameter at the robot's default, the
robot.toml's ``[defaults.<planner>]`` included) is exported at ``--rate``
(50 Hz, as ``gait-designer export``) and played open-loop
(:func:`gait_designer.app.physics_check.check_in_physics`) with the
servo-compliance compensation and without it.  Per run: walks or falls (and
when), the distance walked over the planned one, the contact COP against
the planned ZMP (rms and max), the joint whose torque cap was hit longest
and for how long, and the largest peak torque over stall.  Not a timing: the
closing figures of the physics check, on demand.

    python -m benchmarks.bench_sim_matrix [--rate HZ] [--workers N]
"""
from __future__ import annotations

import argparse
from concurrent.futures import ProcessPoolExecutor

from benchmarks.harness import print_table


def _row(job: tuple[str, str, float]) -> list[object]:
    from gait_designer.app.physics_check import check_in_physics, walks_fully
    from gait_designer.planners import plan
    from gait_designer.robots import load_robot

    robot_name, planner, rate = job
    robot = load_robot(robot_name)
    p = plan(robot, planner)
    row: list[object] = [robot_name, planner]
    full = False
    for compensation in (True, False):
        r = check_in_physics(robot, p, rate_hz=rate, compensation=compensation).result
        sim = r.to_json()
        verdict = "walks" if r.walked else (f"falls {r.fell_at_s:.1f} s" if r.fell else "short")
        row += [verdict, f"{r.distance_ratio or 0:.2f}", f"{(r.cop_zmp_rms or 0) * 1e3:.1f}",
                f"{(r.cop_zmp_max or 0) * 1e3:.0f}"]
        if compensation:
            full = walks_fully(r)
            sat = sim.get("saturated_s") or {}
            joint = max(sat, key=sat.get) if sat and max(sat.values()) > 0 else ""
            peak = max((v for v in (sim.get("peak_torque_ratio") or {}).values() if v is not None), default=0.0)
            row += [f"{joint} {sat.get(joint, 0):.2f} s" if joint else "-", f"{peak:.2f}"]
    return row + [full]


def main(argv: list[str] | None = None) -> None:
    from gait_designer.planners import available_planners
    from gait_designer.robots import SHIPPED_ROBOTS

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rate", type=float, default=50.0)
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args(argv)
    jobs = [(r, p, args.rate) for r in SHIPPED_ROBOTS for p in available_planners()]
    with ProcessPoolExecutor(args.workers) as ex:
        rows = list(ex.map(_row, jobs))
    full = sum(1 for r in rows if r.pop())
    print_table(f"MuJoCo, default plans exported at {args.rate:g} Hz: {full} of {len(rows)} walk their whole plan "
                "(≥ 0.9 of the distance, COP ≤ 35 mm rms) with compensation",
                ["robot", "planner", "comp: verdict", "dist", "COP rms mm", "max mm", "longest saturation",
                 "peak/stall", "off: verdict", "dist", "rms mm", "max mm"], rows)


if __name__ == "__main__":
    main()
