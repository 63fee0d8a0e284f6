"""The ``gait-designer`` command line (CONTRACT: command line).

Exit status: 0 done; 2 bad input (one line on stderr saying what and how to
mend it, no traceback, no output file); 3 the result is unsafe to use (an
export that breaks a servo's angle or speed limit, without
``--allow-violations``); 4 planned, but it does not walk in simulation
(``simulate``, ``plan --simulate``: it falls, or falls short of the planned
distance) — the file is still written.  Every output file is written whole or
not at all.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from gait_designer.app.cli_explore import add_explore_parsers, cmd_sweep, cmd_tune
from gait_designer.app.cli_robot import add_robot_parser, cmd_robot
from gait_designer.app.cli_simulate import EXIT_FALLS as EXIT_FALLS  # re-exported: exit status 4
from gait_designer.app.cli_simulate import add_compensation_arg, add_sim_args
from gait_designer.app.errors import AppError
from gait_designer.planners import GaitPlan
from gait_designer.planners.errors import PlannerError, PresetError
from gait_designer.planners.kurazume.table1 import paper_energy_cycle
from gait_designer.robots import Robot
from gait_designer.robots.errors import RobotError

EXIT_OK, EXIT_BAD_INPUT, EXIT_UNSAFE = 0, 2, 3


class UsageError(Exception):
    """Bad command-line input that argparse itself did not catch."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # one line, exit 2, as the contract asks
        raise UsageError(f"{message} (see '{self.prog} --help')")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="gait-designer", description="Interactive walking-pattern designer for small biped robots.")
    sub = parser.add_subparsers(dest="command", parser_class=_Parser)

    serve = sub.add_parser("serve", help="start the web designer (the default command)")
    _serve_args(serve)

    robots = sub.add_parser("robots", help="list the robots")
    robots.add_argument("--json", action="store_true", help="print JSON")

    planners = sub.add_parser("planners", help="list the planners and their parameters")
    planners.add_argument("--json", action="store_true", help="print JSON")
    planners.add_argument("--robot", help="give the defaults and ranges for this robot's size (name or folder)")

    plan = sub.add_parser("plan", help="plan a walk and write the gait-plan/1 file")
    _plan_args(plan)
    plan.add_argument("--out", type=Path, help="plan file to write (JSON); omit to print only the summary")
    plan.add_argument("--simulate", action="store_true",
                      help="also play the exported servo table in the physics engine; adds the 'sim' block "
                           "(exit 4 when it does not walk)")
    add_sim_args(plan)

    simulate = sub.add_parser("simulate", help="plan a walk and check in the physics engine that it walks")
    _plan_args(simulate)
    add_sim_args(simulate)
    simulate.add_argument("--out", type=Path, help="file to write: the plan file plus the 'sim' block (JSON)")

    export = sub.add_parser("export", help="write a joint table for servo upload")
    _plan_args(export)
    export.add_argument("--format", required=True, choices=("csv", "json", "servo-csv", "c-header"))
    export.add_argument("--rate", type=float, default=50.0, help="frames per second (default 50)")
    export.add_argument("--out", type=Path, required=True)
    export.add_argument("--allow-violations", action="store_true",
                        help="write the table even if it breaks servo limits")
    add_compensation_arg(export)

    replay = sub.add_parser("replay", help="write a self-contained HTML file that plays the walk in 3D")
    _plan_args(replay)
    replay.add_argument("--out", type=Path, required=True)
    add_robot_parser(sub)
    add_explore_parsers(sub, _plan_args)
    return parser


def _serve_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--robot", default="mk3", help="robot name or robot folder (default mk3)")
    p.add_argument("--planner", default="sway", help="planner shown first (default sway)")
    p.add_argument("--host", default="127.0.0.1", help="address to bind (default 127.0.0.1; 0.0.0.0 for a classroom)")
    p.add_argument("--port", type=int, default=8080, help="port (default 8080; the next free one if taken)")
    p.add_argument("--shared", action="store_true", help="every browser shows and drives one session (projector demo)")


def _plan_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--robot", help="robot name or robot folder (required unless a preset names one)")
    p.add_argument("--planner", help="planner name (required unless a preset names one)")
    p.add_argument("--set", dest="sets", action="append", default=[], metavar="KEY=VALUE",
                   help="parameter value; may repeat")
    p.add_argument("--preset", type=Path, help="a gait-preset/1 JSON file")


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0].startswith("--") and argv[0] not in ("--help", "-h"):
        argv = ["serve", *argv]
    try:
        args = build_parser().parse_args(argv)
        if args.command is None:
            args = build_parser().parse_args(["serve"])
        return _COMMANDS[args.command](args)
    except _ExportUnsafe as exc:
        print(str(exc), file=sys.stderr)
        return EXIT_UNSAFE
    except (UsageError, RobotError, PlannerError, PresetError, AppError) as exc:
        print(f"gait-designer: error: {_one_line(exc)}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except BrokenPipeError:
        _quiet_stdout()
        return EXIT_OK
    except OSError as exc:
        where = f" '{exc.filename}'" if getattr(exc, "filename", None) else ""
        print(f"gait-designer: error: cannot write or read{where}: {exc.strerror or exc}; check the path",
              file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        return 130


def _quiet_stdout() -> None:
    """The reader of our output went away (``| head``): send what is still buffered nowhere, quietly."""
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, sys.stdout.fileno())


def _one_line(exc: BaseException) -> str:
    return " ".join(str(exc).split())


class _ExportUnsafe(Exception):
    pass


def _cmd_serve(args: argparse.Namespace) -> int:
    from gait_designer.app.server import serve
    from gait_designer.planners import get_planner
    from gait_designer.robots import load_robot

    load_robot(args.robot)
    get_planner(args.planner)
    if not 0 <= args.port <= 65535:
        raise UsageError(f"--port {args.port}: expected a port number 0-65535")
    serve(robot=args.robot, planner=args.planner, host=args.host, port=args.port, shared=args.shared)
    return EXIT_OK


def _cmd_robots(args: argparse.Namespace) -> int:
    from gait_designer.robots import list_robots
    from gait_designer.robots.catalog import robot_summary

    rows = [robot_summary(r) for r in list_robots()]
    if args.json:
        print(json.dumps(rows, indent=2))
        return EXIT_OK
    print(f"{'name':8} {'dof':>3} {'height':>8} {'leg':>8} {'mass':>7}  sole")
    for r in rows:
        print(f"{r['name']:8} {r['dof']:>3} {r['height_m']:>7.3f}m {r['leg_length_m']:>7.3f}m {r['mass_kg']:>6.3f}kg"
              f"  {r['sole']['length_m'] * 1000:.0f} x {r['sole']['width_m'] * 1000:.0f} mm")
    return EXIT_OK


def _cmd_planners(args: argparse.Namespace) -> int:
    from gait_designer.planners import all_planners
    from gait_designer.robots import load_robot

    robot = load_robot(args.robot) if args.robot else None
    specs = all_planners()
    if args.json:
        print(json.dumps([p.to_json_for(robot) for p in specs], indent=2, ensure_ascii=False))
        return EXIT_OK
    for p in specs:
        print(f"{p.name}: {p.summary}")
        for param in p.to_json_for(robot)["params"]:
            if "choices" in param:
                rng = "{" + ", ".join(param["choices"]) + "}"
            else:
                rng = f"[{param['min']:g}, {param['max']:g}] step {param['step']:g}"
            default = f"{param['default']:g}" if isinstance(param["default"], float) else str(param["default"])
            print(f"    {param['name']:22} default {default:>8} {param['unit']:8} {rng}")
    return EXIT_OK


def _request(args: argparse.Namespace) -> tuple[Robot, str, dict[str, Any]]:
    """Robot, planner name and parameter values from --preset, --robot, --planner and --set (later wins)."""
    from gait_designer.planners.common.params import parse_assignments
    from gait_designer.planners.common.presets import read_preset
    from gait_designer.robots import load_robot

    robot_name, planner, values = args.robot, args.planner, {}
    if args.preset is not None:
        preset = read_preset(args.preset)
        robot_name = robot_name or preset.robot
        if planner is None or planner == preset.planner:
            planner = preset.planner
            values.update(preset.params)
    if robot_name is None:
        raise UsageError("--robot is required (a shipped robot's name or a robot folder); see 'gait-designer robots'")
    if planner is None:
        raise UsageError("--planner is required; see 'gait-designer planners'")
    values.update(_current_names(planner, parse_assignments(args.sets)))
    return load_robot(robot_name), planner, values


def _current_names(planner: str, values: dict[str, Any]) -> dict[str, Any]:
    """``--set`` values under the parameters' current names (an older name means the same parameter, so a later
    ``--set`` of it overrides the preset's value); an unknown planner is left to the planning to report."""
    from gait_designer.planners import get_planner
    from gait_designer.planners.common.params import canonical

    try:
        return canonical(get_planner(planner).params, values, planner=planner)
    except PlannerError:
        return values


def _make_plan(args: argparse.Namespace) -> tuple[Robot, GaitPlan]:
    from gait_designer.planners import plan

    robot, planner, values = _request(args)
    return robot, plan(robot, planner, values)


def _check_out(path: Path) -> None:
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.is_dir():
        raise UsageError(f"--out {path}: the folder '{folder}' does not exist; create it or choose another path")
    if path.is_dir():
        raise UsageError(f"--out {path}: is a folder; give a file name")


def _cmd_plan(args: argparse.Namespace) -> int:
    from gait_designer.app.cli_simulate import check_rate, exit_status, sim_rate, simulate_and_report, write_sim_file
    from gait_designer.app.fileio import write_atomic

    if args.simulate:
        check_rate(sim_rate(args), UsageError)
    else:
        _check_no_sim_options(args)
    if args.out is not None:
        _check_out(args.out)
    robot, result = _make_plan(args)
    print(summary_text(result))
    if not args.simulate:
        if args.out is not None:
            write_atomic(args.out, json.dumps(result.to_json(), separators=(",", ":")))
            print(f"wrote {args.out}")
        return EXIT_OK
    check = simulate_and_report(robot, result, args)
    if args.out is not None:
        write_sim_file(args.out, result, check)
    return exit_status(check, EXIT_OK)


def _check_no_sim_options(args: argparse.Namespace) -> None:
    """``plan`` without ``--simulate``: the simulation's options would be ignored, so they are refused."""
    given = [flag for flag, used in (("--rate", args.rate is not None),
                                     ("--no-compliance-compensation", not args.compensation)) if used]
    if given:
        raise UsageError(f"{' and '.join(given)} only {'apply' if len(given) > 1 else 'applies'} to the "
                         "simulation; add --simulate, or drop "
                         f"{'them' if len(given) > 1 else 'it'} (export has its own --rate)")


def summary_text(result: GaitPlan) -> str:
    """A few lines describing a plan's metrics, for the terminal."""
    m = result.metrics
    fmt = lambda key, scale=1.0, unit="", spec=".2f": (  # noqa: E731
        f"{m[key] * scale:{spec}}{unit}" if isinstance(m.get(key), (int, float)) else "n/a")
    lines = [
        f"{result.planner} on {result.robot}: {result.n} frames, {result.duration:.2f} s, "
        f"plan time {fmt('plan_time_s', 1000, ' ms', '.0f')}",
        f"  ZMP error rms {fmt('zmp_error_rms_m', 1000, ' mm')}, max {fmt('zmp_error_max_m', 1000, ' mm')}; "
        f"support margin min {fmt('zmp_margin_min_m', 1000, ' mm')}",
        f"  knee max {fmt('knee_angle_max_deg', 1, ' deg', '.1f')}, KSI {fmt('ksi_mean', spec='.3f')}, "
        f"KTI {fmt('kti_mean', spec='.3f')}, knee torque rms {fmt('knee_torque_rms_Nm', 1, ' N m', '.3f')}",
        f"  actuator energy per cycle {fmt('electrical_energy_cycle_J', 1, ' J', '.1f')} (Kurazume Table I's "
        f"quantity), whole walk {fmt('electrical_energy_J', 1, ' J', '.1f')}; mechanical work per cycle "
        f"{fmt('energy_cycle_J', 1, ' J')}, whole walk {fmt('energy_J', 1, ' J')}; "
        f"waist height range {fmt('waist_height_range_m', 1000, ' mm', '.1f')}; "
        f"fastest joint {fmt('joint_speed_max_rad_s', 1, ' rad/s')}",
    ]
    paper = paper_energy_cycle(result.robot, result.planner)
    if paper is not None:
        lines.append(f"  Kurazume Table I gives {paper:.1f} J per cycle for this pattern at the paper's settings (4 s "
                     "cycle, 100 iterations), on HOAP-1's own motors; ours comes from an estimated actuator model "
                     "(the robot.toml's servo_model)")
    if m.get("iterations_run") is not None:
        lines.append(f"  iterations {m['iterations_run']}, converged {m.get('converged')}")
    if result.warnings:
        lines.append(f"  warnings ({len(result.warnings)}):")
        lines += [f"    - {w}" for w in result.warnings[:10]]
        if len(result.warnings) > 10:
            lines.append(f"    ... and {len(result.warnings) - 10} more (see the plan file)")
    return "\n".join(lines)


def _cmd_export(args: argparse.Namespace) -> int:
    from gait_designer.app.errors import ExportViolationError
    from gait_designer.app.export import export_table, format_violations
    from gait_designer.app.fileio import write_atomic

    _check_out(args.out)
    if not (0 < args.rate <= 1000):
        raise UsageError(f"--rate {args.rate:g}: expected frames per second in (0, 1000]")
    robot, result = _make_plan(args)
    try:
        table = export_table(robot, result, args.format, rate_hz=args.rate, allow_violations=args.allow_violations,
                             compliance_compensation=args.compensation)
    except ExportViolationError as exc:
        raise _ExportUnsafe(
            "gait-designer: the table breaks servo limits; nothing written "
            f"(pass --allow-violations to write it anyway):\n"
            f"{format_violations(exc.violations)}") from None
    for w in table.warnings:
        print(f"warning: {w}", file=sys.stderr)
    write_atomic(args.out, table.data)
    print(f"wrote {args.out} ({table.frames} frames at {table.rate_hz:g} Hz, {len(table.data)} bytes, "
          f"servo-compliance compensation {'on' if table.compliance_compensation else 'off'})")
    return EXIT_OK


def _cmd_replay(args: argparse.Namespace) -> int:
    from gait_designer.app.fileio import write_atomic
    from gait_designer.app.replay import replay_html

    _check_out(args.out)
    robot, result = _make_plan(args)
    html = replay_html(robot, result)
    write_atomic(args.out, html)
    print(f"wrote {args.out} ({len(html.encode()) / 1e6:.2f} MB)")
    return EXIT_OK


def _cmd_simulate(args: argparse.Namespace) -> int:
    """``simulate``: ``plan --simulate`` (the file, when ``--out`` is given, carries the ``sim`` block)."""
    args.simulate = True
    return _cmd_plan(args)


_COMMANDS = {
    "serve": _cmd_serve, "robots": _cmd_robots, "planners": _cmd_planners,
    "plan": _cmd_plan, "export": _cmd_export, "replay": _cmd_replay, "simulate": _cmd_simulate,
    "robot": cmd_robot,
    "sweep": lambda args: cmd_sweep(args, _request, UsageError, _check_out),
    "tune": lambda args: cmd_tune(args, _request, UsageError, _check_out),
}


if __name__ == "__main__":
    raise SystemExit(main())
