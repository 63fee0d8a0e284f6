"""Robot defaults found by planning: a planner's first use on a robot (the search and its plan) against a re-plan.

    python -m benchmarks.bench_default_search [--repeat N] [ROBOT ...]

ROBOT: a shipped robot's name or a robot folder (e.g. one written by ``gait-designer robot init`` from
example-robot-data's TALOS).  Each sample loads the robot afresh (a new model: the per-robot caches start
empty), then times the first plan of each searched planner at its defaults — the search for its defaults
plus the plan, which the search's accepted plan serves — with nothing on disk; then the first plan of a
later process (a new model again, the defaults read from the disk cache, ``planners.common.derived_cache``);
then a second plan of the same parameters.  The ratio first/re-plan is the cost of the search in plans.  On
the shipped robots the paper's setting is clean: the ratio stays near 1.
"""
from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time

from benchmarks.harness import print_table

PLANNERS = ("straight", "vip", "final-states", "double-support", "multiphase")


def _first(robot_ref: str, planner: str):
    """The time of the first plan on a freshly loaded robot model, and the plan."""
    from gait_designer.planners import plan
    from gait_designer.robots import load_robot
    from gait_designer.robots.model import _load_cached

    _load_cached.cache_clear()
    robot = load_robot(robot_ref)
    start = time.perf_counter()
    first = plan(robot, planner)
    return time.perf_counter() - start, robot, first


def _sample(robot_ref: str, planner: str) -> tuple[float, float, float]:
    from gait_designer.planners import plan

    with tempfile.TemporaryDirectory() as cache:
        os.environ["GAIT_DESIGNER_CACHE"] = cache
        searched, _, _ = _first(robot_ref, planner)
        from_disk, robot, first = _first(robot_ref, planner)
    start = time.perf_counter()
    plan(robot, planner, first.params)
    return searched, from_disk, time.perf_counter() - start


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("robots", nargs="*", default=["mk3", "hoap1"])
    args = ap.parse_args(argv)
    rows = []
    for ref in args.robots:
        for planner in PLANNERS:
            samples = [_sample(ref, planner) for _ in range(args.repeat)]
            first = statistics.median(s[0] for s in samples)
            later = statistics.median(s[1] for s in samples)
            again = statistics.median(s[2] for s in samples)
            rows.append((ref, planner, first * 1000, later * 1000, again * 1000, first / again))
    print_table("first use of a planner on a robot (defaults searched, accepted plan reused), first use in a later "
                "process (defaults from the disk cache), re-plan",
                ("robot", "planner", "first median ms", "later process ms", "re-plan median ms", "first/re-plan"),
                rows)


if __name__ == "__main__":
    main()
