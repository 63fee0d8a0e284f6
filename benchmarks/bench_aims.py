"""Speed against its aims: every aim measured in one run, with its ratio to the aim and to the earlier figure.

    python -m benchmarks.bench_aims [--repeat N]

Each row: the measured median and p95, aim / median (≥ 1 is met) and earlier / median (the speed-up since the
figures below were taken, on the same 2-core machine).  The kinematics rows time the per-frame pinocchio loop in
the same run (``benchmarks.bench_kinematics.loop``), so a noisy machine still gives a fair ratio; the walk of
``benchmarks.bench_lipm`` is timed against the LIPM-QP generator in the same run (its aim: half that time), and
the server rows run ``benchmarks.bench_server`` (one tab; then 30 tabs × 2 edits/s, ``--server-seconds``, with
every tab stepping through ten shared step lengths, and again each through its own).  The plans run with the
compiled kernels (``benchmarks/__init__``); the cold rows start fresh processes, which do not load them.  The
first plan in a process is timed with the planner's modules imported first (the first-call set-up: robot
tables, leg geometry, caches) and with their import (scipy.linalg alone takes 0.25–0.4 s here: scipy's
array-API layer imports numpy.f2py and numpy.testing); the earlier figure included the import.

Earlier figures (``EARLIER``), medians on a quiet machine: kinematics core (leg IK + multi-body ZMP, 1000 frames)
9.6 ms on mk3 and 11.2 ms on hoap1; warm plans at mk3 defaults — sway 107 ms, straight 1.5 s, vip 45 ms,
final-states 39 ms, double-support 39 ms, multiphase 98 ms, preview 85 ms; hoap1 at the paper's settings (the two
Kurazume presets) — conventional 151 ms, straight-legged 3.4 s; the first sway plan in a process 0.47 s;
``gait-designer plan`` for mk3 sway as a fresh process 0.96 s wall; the walk of ``bench_lipm`` by sway 86 ms;
the server under 30 tabs × 2 edits/s, p95 to the next traces 1.1 s, with edits left unanswered.
"""
from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from benchmarks.harness import median_time, print_table

PRESETS = Path(__file__).resolve().parent.parent / "static" / "presets"
PLANNERS = ("sway", "straight", "vip", "final-states", "double-support", "multiphase", "preview")
EARLIER = {"kinematics mk3": 9.6e-3, "kinematics hoap1": 11.2e-3, "sway": 0.107, "straight": 1.5, "vip": 0.045,
           "final-states": 0.039, "double-support": 0.039, "multiphase": 0.098, "preview": 0.085,
           "hoap1 conventional": 0.151, "hoap1 straight-legged": 3.4, "first sway plan": 0.47, "fresh cli": 0.96,
           "walk": 0.086, "server load": 1.1}


@dataclass(frozen=True)
class Aim:
    """One aim: its name, the aim [s], and the measurement: ``measure()`` → (median, p95) [s]."""

    name: str
    aim: float
    measure: Callable[[], tuple[float, float]]
    earlier: float | None = None
    reference: float | None = None     # [s] the per-frame pinocchio loop's median, same run (kinematics rows)
    on_p95: bool = False               # the aim is on the p95 (the server's), not the median


def _kinematics(robot_name: str, repeat: int) -> tuple[Callable[[], tuple[float, float]], Callable]:
    from benchmarks.bench_kinematics import DT, batched, loop, walking_trajectory
    from gait_designer.robots import load_robot

    robot = load_robot(robot_name)
    base, feet, _ = walking_trajectory(robot)
    return (lambda: median_time(lambda: batched(robot, base, feet, DT), repeat=repeat),
            lambda: median_time(lambda: loop(robot, base, feet, DT), repeat=max(3, repeat // 5))[0])


def _dynamics(robot_name: str, repeat: int) -> tuple[float, float]:
    from benchmarks.bench_kinematics import DT, walking_trajectory
    from gait_designer.robots import load_robot
    from gait_designer.robots.dynamics import inverse_dynamics
    from gait_designer.robots.ik import whole_body_ik

    robot = load_robot(robot_name)
    base, feet, support = walking_trajectory(robot)
    q, _ = whole_body_ik(robot, base, feet)
    return median_time(lambda: inverse_dynamics(robot, base, q, DT, support, feet), repeat=repeat)


def _warm_plan(robot_name: str, planner: str, params: dict, repeat: int) -> tuple[float, float]:
    from gait_designer.planners import plan
    from gait_designer.robots import load_robot

    robot = load_robot(robot_name)
    return median_time(lambda: plan(robot, planner, dict(params)), repeat=repeat)


def _preset(kind: str, repeat: int) -> tuple[float, float]:
    from gait_designer.planners.common.presets import parse_preset

    path = next(PRESETS.glob(f"*kurazume_hoap1_{kind}*.json"))
    preset = parse_preset(path.read_bytes(), source=path.name)
    return _warm_plan(preset.robot, preset.planner, preset.params, repeat)


def _fresh(code: str, repeat: int) -> tuple[float, float]:
    """Median and p95 of a number a fresh Python process prints (``code`` prints one float [s])."""
    samples = sorted(float(subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                                          check=True).stdout.strip().splitlines()[-1]) for _ in range(repeat))
    return samples[len(samples) // 2], samples[min(len(samples) - 1, int(0.95 * len(samples)))]


FIRST_PLAN = ("import time; from gait_designer.planners import get_planner, plan; "
              "from gait_designer.robots import load_robot; r = load_robot('mk3'); {imported}"
              "t = time.perf_counter(); plan(r, 'sway'); print(time.perf_counter() - t)")


def _cli(repeat: int) -> tuple[float, float]:
    """Wall time [s] of ``gait-designer plan --robot mk3 --planner sway`` as a fresh process (``python -m``)."""
    samples = []
    with tempfile.TemporaryDirectory() as tmp:
        cmd = [sys.executable, "-m", "gait_designer", "plan", "--robot", "mk3", "--planner", "sway",
               "--out", str(Path(tmp) / "p.json")]
        for _ in range(repeat):
            t0 = time.perf_counter()
            subprocess.run(cmd, check=True, capture_output=True)
            samples.append(time.perf_counter() - t0)
    samples.sort()
    return samples[len(samples) // 2], samples[-1]


def _walk(repeat: int) -> tuple[Aim, Aim, dict[str, float]]:
    """The walk of ``bench_lipm``: sway against its aim and against half the LIPM-QP generator's time."""
    from benchmarks.bench_lipm import AIM_S, measure

    m = measure(max(5, repeat))
    fixed = lambda: (m["sway"], m["sway_p95"])  # noqa: E731
    return (Aim("the walk (mk3, 10 steps): sway plan + joint table", AIM_S, fixed, EARLIER["walk"]),
            Aim("the walk: sway ≤ ½ LIPM-QP + IK (same run)", 0.5 * m["lipm"], fixed), m)


def _server(seconds: float) -> tuple[list[Aim], list[str]]:
    """One tab's slider edit to the first traces; 30 tabs × 2 edits/s (shared values, then each its own)."""
    from benchmarks.bench_server import _pct, latency, load

    first, _ = latency("sway", 20)
    out = [Aim("server: slider edit → first traces, one tab (p95 ≤ aim)", 0.05,
               lambda: (_median(first), _pct(first, 0.95)), on_p95=True)]
    notes = []
    for distinct in (False, True):
        r = load("sway", 30, seconds, 2.0, distinct=distinct)
        lat = r["latencies"] or [float("nan")]
        label = "each tab its own values" if distinct else "ten shared values"
        out.append(Aim(f"server: 30 tabs × 2 edits/s, {label} (p95 ≤ aim)", 0.3,
                       lambda lat=lat: (_median(lat), _pct(lat, 0.95)), EARLIER["server load"], on_p95=True))
        notes.append(f"{label}: edits {r['edits']}, answered {len(r['latencies'])}, not in time {r['missed']}, "
                     f"errors {r['errors']}, memory {r['rss_before']:.0f} → {r['rss_after']:.0f} MB "
                     f"({r['rss_closed']:.0f} MB once the tabs closed)")
    return out, notes


def _median(values: list[float]) -> float:
    return sorted(values)[len(values) // 2] if values else float("nan")


def aims(repeat: int, server_seconds: float = 60.0) -> tuple[list[Aim], dict[str, float], list[str]]:
    """The aims (each measured when its row is printed), the pinocchio loop's medians [s] per robot, notes."""
    out, loops = [], {}
    for name in ("mk3", "hoap1"):
        fast, slow = _kinematics(name, repeat)
        loops[name] = slow()
        out.append(Aim(f"kinematics core, {name}, 1000 frames", 2e-3, fast, EARLIER[f"kinematics {name}"],
                       loops[name]))
        out.append(Aim(f"inverse dynamics, {name}, 1000 frames", 2e-3, lambda n=name: _dynamics(n, repeat)))
    for planner in PLANNERS:
        aim = 0.1 if planner == "straight" else 0.02
        out.append(Aim(f"warm plan, mk3 {planner}", aim,
                       lambda p=planner: _warm_plan("mk3", p, {"n_steps": 8}, max(3, repeat // 3)), EARLIER[planner]))
    out.append(Aim("hoap1 conventional preset", 0.1, lambda: _preset("conventional", 3), EARLIER["hoap1 conventional"]))
    out.append(Aim("hoap1 straight-legged preset", 0.5, lambda: _preset("straight", 3),
                   EARLIER["hoap1 straight-legged"]))
    walk, walk_lipm, m = _walk(repeat)
    out += [walk, walk_lipm]
    notes = [f"the walk's multi-body ZMP error: sway {m['sway_error'] * 1e3:.2f} mm (aim ≤ 0.2), LIPM-QP + IK "
             f"{m['lipm_error'] * 1e3:.2f} mm; LIPM-QP + IK {m['lipm'] * 1e3:.0f} ms, "
             f"{m['lipm'] / m['sway']:.2f}× sway"]
    warm = _warm_plan("mk3", "sway", {}, max(3, repeat // 3))[0]
    out.append(Aim("first sway plan in a process (aim 2 × warm)", 2 * warm,
                   lambda: _fresh(FIRST_PLAN.format(imported="get_planner('sway'); "), 3)))
    out.append(Aim("the same, importing the planner's modules (scipy.linalg) too", 2 * warm,
                   lambda: _fresh(FIRST_PLAN.format(imported=""), 3), EARLIER["first sway plan"]))
    out.append(Aim("gait-designer plan, mk3 sway, fresh process", 0.8, lambda: _cli(3), EARLIER["fresh cli"]))
    if server_seconds > 0:
        rows, server_notes = _server(server_seconds)
        out += rows
        notes += server_notes
    return out, loops, notes


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=15)
    ap.add_argument("--server-seconds", type=float, default=60.0, help="length of each server load (0: no server rows)")
    args = ap.parse_args(argv)
    rows_aims, loops, notes = aims(args.repeat, args.server_seconds)
    rows = []
    for a in rows_aims:
        t0 = time.perf_counter()
        median, p95 = a.measure()
        judged = p95 if a.on_p95 else median
        ratio_earlier = f"{a.earlier / judged:.2f}x" if a.earlier else "—"
        ratio_loop = f"{a.reference / median:.0f}x" if a.reference else "—"
        rows.append([a.name, f"{a.aim * 1000:.1f}", f"{median * 1000:.1f}", f"{p95 * 1000:.1f}",
                     f"{a.aim / judged:.2f}", ratio_earlier, ratio_loop, "yes" if judged <= a.aim else "NO",
                     f"{time.perf_counter() - t0:.0f} s"])
    print_table("speed against its aims (ms; aim/median ≥ 1 is met — the p95 for the server rows)",
                ["aim", "aim ms", "median", "p95", "aim/median", "earlier/median", "loop/median", "met", "took"],
                rows)
    print("pinocchio per-frame loop, same run (ms, 1000 frames): "
          + ", ".join(f"{k} {v * 1000:.0f}" for k, v in loops.items()))
    for note in notes:
        print(note)


if __name__ == "__main__":
    main()
