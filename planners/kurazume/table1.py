"""Kurazume Table I: the actuators' energy per walking cycle of HOAP-1, as the paper gives it.

Table I: 13.3 J per cycle for the conventional (bent-knee) pattern and 6.5 J for the proposed straight-legged
one — all the actuators, one walking cycle of two steps at the paper's settings (4 s cycle, 100 iterations,
500 rad/s²); ratio 0.49.  The text of Sec. V-A gives 11.9 J and 7.6 J for the same walk (ratio 0.64).

Our figure beside it (``metrics.electrical_energy_cycle_J``, :mod:`robots.servos`' electrical model) is the
same quantity from an **estimated** actuator model: HOAP-1's own motors, gears and their efficiency are not
published, so its robot.toml maps it to bus servos of a stated class (``[info] servo_model``) with their
published stall torque, stall current and voltage.  The ratio of the two patterns is what can be compared;
the absolute joules differ by the ten times larger holding heat of those servos.
"""
from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from gait_designer.robots import Robot

TABLE1_ROBOT = "hoap1"
#: planner → the paper's actuator energy per cycle [J] (Table I)
TABLE1_ENERGY_CYCLE_J: dict[str, float] = {"sway": 13.3, "straight": 6.5}
#: the same walk's figures in the text of Sec. V-A [J]
TEXT_ENERGY_CYCLE_J: dict[str, float] = {"sway": 11.9, "straight": 7.6}


def paper_energy_cycle(robot_name: str, planner: str) -> float | None:
    """Table I's actuator energy per cycle [J] for this robot and planner, or None where the paper gives none."""
    return TABLE1_ENERGY_CYCLE_J.get(planner) if robot_name == TABLE1_ROBOT else None


def actuator_model_note(robot: Robot) -> str:
    """Where a robot's actuator figures come from, in a few words: its ``[info] servo_model`` said to be an
    estimate for HOAP-1 (its motors are not published), the servo table's types otherwise."""
    model = str(robot.info.get("servo_model", "")).strip()
    if robot.name == TABLE1_ROBOT:
        return (f"an estimated actuator model ({model or 'bus servos'}): HOAP-1's own motors, gears and their "
                "efficiency are not published")
    types = sorted({s.type for s in robot.servos.values()})
    return f"the servo table's figures ({', '.join(types) or 'no servos'})" if not model else model
