"""``gait-designer sweep`` and ``gait-designer tune``: the design space on the command line.

``sweep`` plans every point of a grid (``--vary KEY=LO:HI:N`` / ``KEY=a,b,c``)
or of a sample (``--samples N``: Sobol or random points of ``KEY=LO:HI``) into
one table (:mod:`app.explore.sweep`); ``tune`` searches the space with
Optuna for the best design under constraints and writes it as a preset,
with the trade-off table beside it (:mod:`app.explore.tune`).  Both run on a
local process pool, or with ``--cluster ADDRESS`` on a Dask cluster.  Bad
input is exit 2 before anything is written or planned.
"""
from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

from gait_designer.app.cli_simulate import DEFAULT_RATE_HZ, add_sim_args, check_rate
from gait_designer.app.errors import ExploreError

EXIT_NO_DESIGN = 5       # tune: searched, but no design meets the constraints (the trade-off table is written)
Request = Callable[[argparse.Namespace], tuple[Any, str, dict[str, Any]]]


def add_explore_parsers(sub: argparse._SubParsersAction, plan_args: Callable[[argparse.ArgumentParser], None]) -> None:
    """The ``sweep`` and ``tune`` commands (``plan_args`` adds --robot, --planner, --set and --preset)."""
    sweep = sub.add_parser("sweep", help="plan a grid or a sample of designs into one table (CSV or Parquet)")
    plan_args(sweep)
    sweep.add_argument("--vary", action="append", default=[], metavar="KEY=LO:HI:N",
                       help="a varied parameter: KEY=LO:HI:N (grid), KEY=a,b,c (list), KEY=LO:HI (with "
                            "--samples); one to four")
    sweep.add_argument("--samples", type=int, help="N Sobol (or random) points instead of the grid")
    sweep.add_argument("--sampling", choices=("sobol", "random"), default="sobol", help="with --samples")
    sweep.add_argument("--seed", type=int, default=0, help="seed of the sample (default 0)")
    sweep.add_argument("--out", type=Path, required=True, help="the table: .csv or .parquet")
    sweep.add_argument("--max-points", type=int, default=None, help="raise the cap on the number of points")
    _common(sweep)

    tune = sub.add_parser("tune", help="search for the best design under constraints (Optuna); writes a preset")
    plan_args(tune)
    tune.add_argument("--minimize", dest="objectives", action=_Objective, default=[], metavar="METRIC")
    tune.add_argument("--maximize", dest="objectives", action=_Objective, default=[], metavar="METRIC")
    tune.add_argument("--subject-to", dest="constraints", action="append", default=[], metavar="'METRIC>=X'",
                      help="a constraint, e.g. 'zmp_margin_min_m>=0.005'; may repeat")
    tune.add_argument("--vary", action="append", default=[], metavar="KEY=LO:HI",
                      help="a searched parameter: KEY=LO:HI or KEY=a,b,c; one to four")
    tune.add_argument("--budget", type=int, default=50, help="trials (default 50)")
    tune.add_argument("--batch", type=int, default=4,
                      help="trials asked and planned together (default 4; the same batch and seed give the same "
                           "search on any machine)")
    tune.add_argument("--seed", type=int, default=0, help="seed of the sampler (default 0)")
    tune.add_argument("--out", type=Path, required=True, help="the best design, a gait-preset/1 JSON file")
    tune.add_argument("--table", type=Path, help="the trade-off table (default: OUT with .trials.csv)")
    _common(tune)


class _Objective(argparse.Action):
    """``--minimize`` / ``--maximize``, kept in the order given."""

    def __call__(self, parser: Any, namespace: Any, values: Any, option_string: str | None = None) -> None:
        items = list(getattr(namespace, self.dest) or [])
        items.append(("maximize" if option_string == "--maximize" else "minimize", values))
        setattr(namespace, self.dest, items)


def _common(p: argparse.ArgumentParser) -> None:
    p.add_argument("--simulate", action="store_true",
                   help="also play each design's servo table in the physics engine (adds the sim_* columns)")
    add_sim_args(p)
    p.add_argument("--workers", type=int, help="local worker processes (default: one per core)")
    p.add_argument("--cluster", metavar="ADDRESS",
                   help="run on the Dask cluster whose scheduler is at ADDRESS (tcp://host:8786)")


def _check_options(args: argparse.Namespace, usage_error: type[Exception]) -> None:
    if args.simulate:
        check_rate(DEFAULT_RATE_HZ if args.rate is None else args.rate, usage_error)
    elif args.rate is not None or not args.compensation:
        raise usage_error("--rate and --no-compliance-compensation apply to the simulation; add --simulate")
    if args.workers is not None and args.workers < 1:
        raise usage_error(f"--workers {args.workers}: expected 1 or more")
    if args.workers is not None and args.cluster:
        raise usage_error("--workers sizes the local pool; with --cluster the cluster's workers run the plans")


def _setup(args: argparse.Namespace, request: Request, *, intervals: bool):
    """Robot, planner, fixed values and axes of the request, all checked (nothing planned yet)."""
    from gait_designer.app.explore.space import parse_axes
    from gait_designer.planners import get_planner
    from gait_designer.planners.common.params import params_for, resolve

    robot, planner, values = request(args)
    spec = get_planner(planner)
    params = params_for(spec.params, robot)
    axes = parse_axes(args.vary, params, planner=spec.name, intervals=intervals)
    fixed = {k: v for k, v in values.items() if k not in {a.key for a in axes}}
    resolve(spec.params, fixed, robot=robot, planner=spec.name)      # a bad --set is refused before planning
    return robot, spec.name, fixed, axes


def _runner(args: argparse.Namespace, robot: Any):
    """The runner and the robot's source for it: a local pool, or the Dask cluster (the robot bundled)."""
    from gait_designer.app.explore.robot_bundle import local_source, pack_robot
    from gait_designer.app.explore.runners import DaskRunner, LocalRunner

    if args.cluster:
        source, bundle = pack_robot(robot)
        return DaskRunner(args.cluster, bundle=bundle), source
    return LocalRunner(args.workers), local_source(robot)


def _fingerprint_files(robot: Any) -> dict[str, bytes]:
    """The robot's files a sweep's results depend on (its robot.toml and URDF), for the checkpoint's key."""
    return {"robot.toml": robot.toml_path.read_bytes(), "urdf": robot.urdf_path.read_bytes()}


def cmd_sweep(args: argparse.Namespace, request: Request, usage_error: type[Exception],
              check_out: Callable[[Path], None]) -> int:
    """``gait-designer sweep``: every point planned into the table ``--out`` (module docstring); exit status."""
    from gait_designer.app.explore.checkpoint import checkpoint_path
    from gait_designer.app.explore.progress import Progress
    from gait_designer.app.explore.rows import columns_of
    from gait_designer.app.explore.space import MAX_POINTS, check_size
    from gait_designer.app.explore.sweep import SweepSpec, run_sweep
    from gait_designer.app.explore.table import table_format, write_table

    _check_options(args, usage_error)
    check_out(args.out)
    table_format(args.out)
    if args.max_points is not None and args.max_points < 1:
        raise usage_error(f"--max-points {args.max_points}: expected 1 or more")
    robot, planner, fixed, axes = _setup(args, request, intervals=args.samples is not None)
    total = check_size(axes, args.samples, args.max_points or MAX_POINTS)
    runner, source = _runner(args, robot)
    spec = SweepSpec(source=source, planner=planner, axes=axes, fixed=fixed, samples=args.samples,
                     sampling=args.sampling, seed=args.seed, simulate=args.simulate,
                     rate_hz=DEFAULT_RATE_HZ if args.rate is None else float(args.rate),
                     compensation=args.compensation)
    fingerprint = spec.fingerprint(_fingerprint_files(robot))
    ckpt = checkpoint_path(args.out)
    progress: Progress | None = None
    try:
        from gait_designer.app.explore.checkpoint import load_rows

        resumed = load_rows(ckpt, fingerprint)
        if resumed:
            print(f"resuming from {ckpt}: {len(resumed)} of {total} points done", file=sys.stderr)
        progress = Progress(total, done=len(resumed), label="sweep")
        rows = run_sweep(spec, runner, checkpoint=ckpt, fingerprint=fingerprint, resumed=resumed,
                         on_row=lambda r: progress.update())
    except KeyboardInterrupt:
        print(f"\ninterrupted; the points done are kept in {ckpt}: run the same command again to resume",
              file=sys.stderr)
        return 130
    finally:
        if progress is not None:
            progress.close()
        runner.close()
    write_table(args.out, rows, columns_of(rows, [a.key for a in axes]))
    ckpt.unlink(missing_ok=True)
    failed = sum(1 for r in rows if r.get("error"))
    print(f"wrote {args.out}: {len(rows)} designs of {planner} on {robot.name}"
          + (f", {failed} could not be planned (see the error column)" if failed else ""))
    return 0


def cmd_tune(args: argparse.Namespace, request: Request, usage_error: type[Exception],
             check_out: Callable[[Path], None]) -> int:
    """``gait-designer tune``: the best design as a preset and the trade-off table; exit status (5: none met the
    constraints)."""
    from gait_designer.app.explore.progress import Progress
    from gait_designer.app.explore.tune import MAX_BUDGET, TuneSpec, run_tune
    from gait_designer.planners import get_planner

    _check_options(args, usage_error)
    check_out(args.out)
    table = args.table or args.out.with_name(args.out.stem + ".trials.csv")
    check_out(table)
    from gait_designer.app.explore.table import table_format

    table_format(table, "--table")
    if not 1 <= args.budget <= MAX_BUDGET:
        raise usage_error(f"--budget {args.budget}: expected 1 to {MAX_BUDGET} trials")
    if args.batch < 1:
        raise usage_error(f"--batch {args.batch}: expected 1 or more")
    robot, planner, fixed, axes = _setup(args, request, intervals=True)
    numeric = [p.name for p in get_planner(planner).params if not p.is_choice]
    objectives, constraints = _objectives(args, numeric), _constraints(args, numeric)
    runner, source = _runner(args, robot)
    spec = TuneSpec(source=source, planner=planner, axes=axes, objectives=objectives, constraints=constraints,
                    fixed=fixed, budget=args.budget, batch=args.batch, seed=args.seed, simulate=args.simulate,
                    rate_hz=DEFAULT_RATE_HZ if args.rate is None else float(args.rate),
                    compensation=args.compensation)
    progress = Progress(args.budget, label="tune")
    try:
        result = run_tune(spec, runner, on_trial=lambda r: progress.update())
    except KeyboardInterrupt:
        print("\ninterrupted; nothing written", file=sys.stderr)
        return 130
    finally:
        progress.close()
        runner.close()
    return _write_tune(args, robot, planner, spec, result, table)


def _objectives(args: argparse.Namespace, params: list[str]):
    from gait_designer.app.explore.tune import Objective, check_metric

    if not args.objectives:
        raise ExploreError("give an objective: --minimize METRIC or --maximize METRIC (e.g. --minimize "
                           "electrical_energy_cycle_J)")
    return tuple(Objective(metric=check_metric(m, args.simulate, f"--{d}", params), direction=d)
                 for d, m in args.objectives)


def _constraints(args: argparse.Namespace, params: list[str]):
    from gait_designer.app.explore.tune import parse_constraint

    return tuple(parse_constraint(text, args.simulate, params) for text in args.constraints)


def _write_tune(args: argparse.Namespace, robot: Any, planner: str, spec: Any, result: Any, table: Path) -> int:
    import json

    from gait_designer.app.explore.rows import columns_of
    from gait_designer.app.explore.table import write_table
    from gait_designer.app.explore.tuned import tuned_preset
    from gait_designer.app.fileio import write_atomic

    write_table(table, result.rows, columns_of(result.rows, [a.key for a in spec.axes]))
    print(f"wrote {table}: {len(result.rows)} trials, {sum(r['feasible'] for r in result.rows)} feasible, "
          f"{sum(r['pareto'] for r in result.rows)} on the trade-off front")
    if result.best is None:
        print("gait-designer: no design met the constraints; the trials are in the table (loosen a constraint, "
              "widen the ranges or raise --budget)", file=sys.stderr)
        return EXIT_NO_DESIGN
    from gait_designer.app.explore.robot_bundle import local_source

    preset = tuned_preset(robot_label=local_source(robot).ref, planner=planner, spec=spec, best=result.best)
    write_atomic(args.out, json.dumps(preset.to_json(), indent=2, ensure_ascii=False) + "\n")
    print(f"wrote {args.out}: {preset.description}")
    return 0
