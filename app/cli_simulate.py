"""``gait-designer simulate`` and ``gait-designer plan --simulate`` (CONTRACT: command line).

Both plan the walk, play the servo table ``gait-designer export`` would write
in the physics engine (:func:`app.physics_check.check_in_physics`) and
report the verdict: exit 0 when it walks; exit 4 when it was planned but does
not walk in simulation (it falls, or stays up but covers less than 80 % of the
planned distance) — one line on stderr with the time and the first cause, and
the file is still written (it is the evidence).  The file is the plan file
(``gait-plan/1``) plus the ``sim`` block and the ``compliance_compensation``
record.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from gait_designer.app.physics_check import PhysicsCheck
    from gait_designer.planners import GaitPlan
    from gait_designer.robots import Robot

EXIT_FALLS = 4


def add_sim_args(p: argparse.ArgumentParser) -> None:
    """``--rate`` and ``--no-compliance-compensation`` of a command that simulates."""
    p.add_argument("--rate", type=float, default=None,
                   help="frames per second of the simulated servo table (default 50, as export)")
    add_compensation_arg(p)


def add_compensation_arg(p: argparse.ArgumentParser) -> None:
    p.add_argument("--no-compliance-compensation", dest="compensation", action="store_false",
                   help="command the planned angles as they are, without the servo-compliance feed-forward "
                        "(planned torque / servo stiffness + damping and armature terms)")


DEFAULT_RATE_HZ = 50.0   # [Hz] the simulated table's frame rate when --rate is not given (export's default)


def sim_rate(args: argparse.Namespace) -> float:
    """The ``--rate`` of a simulating command, its default when not given."""
    return DEFAULT_RATE_HZ if args.rate is None else float(args.rate)


def check_rate(rate: float, usage_error: type[Exception]) -> None:
    if not (math.isfinite(rate) and 0 < rate <= 1000):
        raise usage_error(f"--rate {rate:g}: expected frames per second in (0, 1000]")


def sim_document(plan: GaitPlan, check: PhysicsCheck) -> dict[str, Any]:
    """The plan file of ``plan`` with the ``sim`` block and the ``compliance_compensation`` record."""
    doc = plan.to_json()
    doc["compliance_compensation"] = dict(check.compensation_record)
    doc["sim"] = check.to_json()
    return doc


def verdict_line(check: PhysicsCheck) -> str:
    """One line: ``falls in simulation at 2.31 s: tips over ...`` or ``walks in simulation: ...``."""
    r = check.result
    if r.fell:
        at = f" at {r.fell_at_s:.2f} s" if r.fell_at_s is not None else ""
        cause = check.cause_text()
        return f"falls in simulation{at}" + (f": {cause}" if cause else "")
    if not r.walked:
        return f"does not walk in simulation: {check.verdict_text()}"
    ratio = f" ({100 * r.distance_ratio:.0f} %)" if r.distance_ratio is not None else ""
    tilt = r.torso_tilt_max_deg
    return (f"walks in simulation: {r.distance:.3f} m of {r.planned_distance:.3f} m planned{ratio}, "
            f"torso tilt max {tilt if tilt is not None else float('nan'):.1f} deg")


def simulate_and_report(robot: Robot, plan: GaitPlan, args: argparse.Namespace) -> PhysicsCheck:
    """Run the physics check of ``args`` (``rate``, ``compensation``) and print how it was run."""
    from gait_designer.app.physics_check import check_in_physics

    check = check_in_physics(robot, plan, rate_hz=sim_rate(args), compensation=args.compensation)
    r = check.result
    print(f"simulated {check.table.frames} frames at {check.rate_hz:g} Hz in {r.wall_s:.2f} s "
          f"({r.real_time_factor:.0f}x real time), servo-compliance compensation "
          f"{'on' if check.compensation else 'off'}")
    return check


def exit_status(check: PhysicsCheck, ok: int) -> int:
    """Print the verdict (stdout when it walks, stderr otherwise) and return ``ok`` or :data:`EXIT_FALLS`."""
    line = verdict_line(check)
    if check.result.walked:
        print(line)
        return ok
    print(f"gait-designer: {line}", file=sys.stderr)
    return EXIT_FALLS


def write_sim_file(path: Path, plan: GaitPlan, check: PhysicsCheck) -> None:
    from gait_designer.app.fileio import write_atomic

    write_atomic(path, json.dumps(sim_document(plan, check), separators=(",", ":")))
    print(f"wrote {path}")
