"""Speed against its aims: every aim measured in one run, with its ratio to the aim and to the earlier figure.

    python -m benchmarks.bench_aims [--repeat N]

Each row: the measured median and p95, aim / median (≥ 1 is met) and earlier / median (the speed-up since the
figures below were taken, on the same 2-core machine).  The kinematics rows time the per-frame pinocchio loop in
the same run (``benchmarks.bench_kinematics.loop``), so a noisy machine still gives a fair ratio.  The LIPM-QP
comparison walk and the 30-tab server load are not measured here (``python -m benchmarks.bench_server``).

Earlier figures (``EARLIER``), medians on a quiet machine: kinematics core (leg IK + multi-body ZMP, 1000 frames)
9.6 ms on mk3 and 11.2 ms on hoap1; warm plans at mk3 defaults — sway 107 ms, straight 1.5 s, vip 45 ms,
final-states 39 ms, double-support 39 ms, multiphase 98 ms, preview 85 ms; hoap1 at the paper's settings (the two
Kurazume presets) — conventional 151 ms, straight-legged 3.4 s; the first sway plan in a process 0.47 s;
``gait-designer plan`` for mk3 sway as a fresh process 0.96 s wall.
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
           "hoap1 conventional": 0.151, "hoap1 straight-legged": 3.4, "first sway plan": 0.47, "fresh cli": 0.96}


@dataclass(frozen=True)
class Aim:
    """One aim: its name, the aim [s], and the measurement: ``measure()`` → (median, p95) [s]."""

    name: str
    aim: float
    measure: Callable[[], tuple[float, float]]
    earlier: float | None = None
    reference: float | None = None     # [s] the per-frame pinocchio loop's median, same run (kinematics rows)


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


FIRST_PLAN = ("import time; from gait_designer.planners import plan; from gait_designer.robots import load_robot; "
              "r = load_robot('mk3'); t = time.perf_counter(); plan(r, 'sway'); print(time.perf_counter() - t)")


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


def aims(repeat: int) -> tuple[list[Aim], dict[str, float]]:
    """The aims (each measured when its row is printed) and the pinocchio loop's medians [s] per robot."""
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
    warm = _warm_plan("mk3", "sway", {}, max(3, repeat // 3))[0]
    out.append(Aim("first sway plan in a process (aim 2 × warm)", 2 * warm, lambda: _fresh(FIRST_PLAN, 3),
                   EARLIER["first sway plan"]))
    out.append(Aim("gait-designer plan, mk3 sway, fresh process", 0.8, lambda: _cli(3), EARLIER["fresh cli"]))
    return out, loops


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=15)
    args = ap.parse_args(argv)
    rows_aims, loops = aims(args.repeat)
    rows = []
    for a in rows_aims:
        t0 = time.perf_counter()
        median, p95 = a.measure()
        ratio_earlier = f"{a.earlier / median:.2f}x" if a.earlier else "—"
        ratio_loop = f"{a.reference / median:.0f}x" if a.reference else "—"
        rows.append([a.name, f"{a.aim * 1000:.1f}", f"{median * 1000:.1f}", f"{p95 * 1000:.1f}",
                     f"{a.aim / median:.2f}", ratio_earlier, ratio_loop, "yes" if median <= a.aim else "NO",
                     f"{time.perf_counter() - t0:.0f} s"])
    print_table("speed against its aims (ms; aim/median ≥ 1 is met)",
                ["aim", "aim ms", "median", "p95", "aim/median", "earlier/median", "loop/median", "met", "took"],
                rows)
    print("pinocchio per-frame loop, same run (ms, 1000 frames): "
          + ", ".join(f"{k} {v * 1000:.0f}" for k, v in loops.items()))


if __name__ == "__main__":
    main()
