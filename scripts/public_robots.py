"""Every planner at its defaults on public humanoids (PyPI example-robot-data): the ZMP margin and the period.

    python scripts/public_robots.py [NAME ...]      (names from gait_designer.testing.public_robots)

Runs ``robot init --servo dynamixel-x`` (as the tests do) into a temporary folder for each robot, then
plans each planner with nothing set and prints its smallest ZMP margin to the support polygon [mm]
(negative: outside), the step period it took, the plan time, and the time its first use took (the
robot-derived defaults are found then), or the reason it refused.
"""
from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

from gait_designer.planners import PlannerError, available_planners, plan
from gait_designer.robots import load_robot
from gait_designer.robots.robot_init import infer_robot
from gait_designer.robots.robot_toml import robot_toml_text
from gait_designer.testing.public_robots import PUBLIC_BIPEDS, public_biped


def _row(folder: Path) -> list[str]:
    robot = load_robot(folder)
    cells = []
    for name in available_planners():
        start = time.perf_counter()
        try:
            p = plan(robot, name)
        except PlannerError as exc:
            cells.append(f"  {name:15} refused: {str(exc)[:90]}")
            continue
        cells.append(f"  {name:15} margin {p.metrics['zmp_margin_min_m'] * 1000:+7.1f} mm   step_period "
                     f"{p.params.get('step_period', float('nan')):.2f} s   {p.metrics['plan_time_s']:.2f} s   "
                     f"first use {time.perf_counter() - start:.1f} s")
    return cells


def main(argv: list[str]) -> None:
    for name in argv or list(PUBLIC_BIPEDS):
        urdf = public_biped(name)
        with tempfile.TemporaryDirectory() as tmp:
            inferred = infer_robot(urdf, servo_type="dynamixel-x")
            (Path(tmp) / "robot.toml").write_text(robot_toml_text(inferred, urdf=str(urdf)))
            print(f"{name} ({urdf.name})")
            print("\n".join(_row(Path(tmp))), flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
