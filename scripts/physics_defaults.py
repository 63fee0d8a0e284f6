"""A planner's defaults on a robot that walk in physics: what a robot.toml's ``[defaults.<planner>]`` keeps.

Each candidate setting (the grid of ``--vary`` axes, other parameters at the
robot's defaults) is planned and played in MuJoCo with the servo-compliance
feed-forward, as the exported servo table
(:func:`gait_designer.app.physics_check.check_in_physics`), at every walk
length of ``--steps`` and every table rate of ``--rates``.  A setting
*walks* when every run walks its whole length
(:func:`gait_designer.app.physics_check.walks_fully`: distance ratio ≥ 0.9,
COP within 35 mm rms of the plan's ZMP) and the plan has no warning.  It is *robust* when its grid neighbours (the next
value up and down each axis) walk too.  Printed: every setting with its worst run, then the robust walking
setting nearest to the first candidate (the grid point of each axis's first
value), as a TOML block to paste.

    python scripts/physics_defaults.py --robot mk4 --planner vip \\
        --vary step_period=0.6,0.65,0.7,0.75 --vary lateral_length_ratio=1.7,1.5,2.0
"""
from __future__ import annotations

import argparse
import itertools
from concurrent.futures import ProcessPoolExecutor
from typing import Any


def _axis(text: str) -> tuple[str, list[Any]]:
    key, eq, values = text.partition("=")
    if not (key and eq and values):
        raise argparse.ArgumentTypeError(f"--vary {text!r}: expected KEY=v1,v2,...")
    out: list[Any] = []
    for v in values.split(","):
        try:
            out.append(float(v))
        except ValueError:
            out.append(v)
    return key, out


def _run(job: tuple[str, str, dict[str, Any], int, float]) -> dict[str, Any]:
    from gait_designer.app.physics_check import check_in_physics, walks_fully
    from gait_designer.planners import plan
    from gait_designer.robots import load_robot

    robot_name, planner, setting, n_steps, rate = job
    robot = load_robot(robot_name)
    try:
        p = plan(robot, planner, {**setting, "n_steps": n_steps})
    except Exception as exc:  # noqa: BLE001 - a setting that cannot be planned is a finding, not a crash
        return {"ok": False, "why": f"plan: {exc}"[:90]}
    res = check_in_physics(robot, p, rate_hz=rate).result
    ratio, rms = res.distance_ratio or 0.0, res.cop_zmp_rms or 1.0
    ok = walks_fully(res) and not p.warnings
    why = "" if ok else (f"warnings {len(p.warnings)}" if p.warnings else
                         f"fell {res.fell_at_s}" if not res.walked else f"ratio {ratio:.2f} rms {rms * 1e3:.0f} mm")
    return {"ok": ok, "why": why, "ratio": ratio, "rms": rms}


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--robot", required=True)
    ap.add_argument("--planner", required=True)
    ap.add_argument("--vary", action="append", required=True, type=_axis,
                    help="KEY=v1,v2,... (the first value preferred)")
    ap.add_argument("--steps", default="4,8,12")
    ap.add_argument("--rates", default="50,100")
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args(argv)
    axes = args.vary
    keys = [k for k, _ in axes]
    grid = list(itertools.product(*(range(len(vals)) for _, vals in axes)))
    steps = [int(s) for s in args.steps.split(",")]
    rates = [float(r) for r in args.rates.split(",")]
    jobs = [(args.robot, args.planner, {k: axes[i][1][g[i]] for i, k in enumerate(keys)}, n, r)
            for g in grid for n in steps for r in rates]
    with ProcessPoolExecutor(args.workers) as ex:
        results = list(ex.map(_run, jobs))
    per = len(steps) * len(rates)
    verdict: dict[tuple[int, ...], bool] = {}
    for k, g in enumerate(grid):
        runs = results[k * per:(k + 1) * per]
        verdict[g] = all(r["ok"] for r in runs)
        worst = min((r for r in runs if "ratio" in r), key=lambda r: r["ratio"], default=None)
        fails = "; ".join(sorted({r["why"] for r in runs if not r["ok"]}))
        setting = ", ".join(f"{key}={axes[i][1][g[i]]}" for i, key in enumerate(keys))
        summary = f"worst ratio {worst['ratio']:.2f}" if worst else ""
        print(f"{'WALKS' if verdict[g] else 'fails'}  {setting}  {summary}  {fails}")

    order = [sorted(range(len(vals)), key=lambda i, v=vals: (isinstance(v[i], str), v[i])) for _, vals in axes]

    def neighbours(g: tuple[int, ...]) -> list[tuple[int, ...]]:
        """The grid points one value up or down one axis, in each axis's value order (not its preference)."""
        out = []
        for i, rank in enumerate(order):
            at = rank.index(g[i])
            for j in (at - 1, at + 1):
                if 0 <= j < len(rank):
                    out.append(g[:i] + (rank[j],) + g[i + 1:])
        return out

    def robust(g: tuple[int, ...]) -> bool:
        return verdict[g] and all(verdict[n] for n in neighbours(g))

    chosen = sorted((g for g in grid if robust(g)), key=lambda g: (sum(g), g))
    if not chosen:
        print("no robust walking setting on this grid")
        return
    g = chosen[0]
    print(f"\n[defaults.{args.planner}]")
    for i, key in enumerate(keys):
        value = axes[i][1][g[i]]
        print(f"{key} = {value!r}" if isinstance(value, str) else f"{key} = {value:g}")


if __name__ == "__main__":
    main()
