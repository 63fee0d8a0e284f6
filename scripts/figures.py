"""Regenerate the papers' figures as PNG files from our planners.

    python scripts/figures.py OUT_DIR [--only fig10,fig12] [--dt 0.01] [--steps 8] [--list]

Without ``--only`` it also writes ``OUT_DIR/fidelity.md``, the papers' numbers beside ours (``fidelity.py``).

Figure functions live in plotting modules beside this file that do not plan
(``figs_kurazume.py``, and ``figs_furuta.py`` when it exists); each defines
``FIGURES = {name: Figure(scenario, draw, caption)}``.  This script builds the
scenarios those figures need — it runs the planners once per scenario — and
hands them to the drawing functions.  A plotting module may add scenario
builders of its own with ``SCENARIOS = {name: build(args) -> data}``.
"""
from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
for p in (str(ROOT), str(HERE)):
    if p not in sys.path:
        sys.path.insert(0, p)

PLOT_MODULES = ("figs_kurazume", "figs_furuta")


KURAZUME_PRESET = ROOT / "static" / "presets" / "01_kurazume_hoap1_conventional.json"


def kurazume_scenario(args: argparse.Namespace) -> dict[str, Any]:
    """HOAP-1 at the paper's settings: 4 s walking period (step_period 2 s), 100 iterations, 500 rad/s², both
    patterns from the conventional pattern's low waist (Fig. 8) — the COG height and sway width of the built-in
    "Kurazume HOAP-1, conventional" preset."""
    from gait_designer.planners import plan
    from gait_designer.planners.common.presets import parse_preset
    from gait_designer.robots import load_robot

    robot = load_robot("hoap1")
    conventional = parse_preset(KURAZUME_PRESET.read_bytes(), source=KURAZUME_PRESET.name).params
    common = dict(n_steps=args.steps, step_period=2.0, sway_width=conventional["sway_width"],
                  com_height=conventional["com_height"], dt=args.dt)
    sway = plan(robot, "sway", common)
    waist: dict[int, Any] = {}
    keep = {1, 3, 10, 30, 100}

    def seen(progress) -> None:
        if progress.motion is None:
            return
        it = progress.iteration or 0
        if it == 0 or it in keep:
            waist[it] = progress.motion.base[:, 2].copy()

    straight = plan(robot, "straight", dict(common, iterations=100, knee_acc_max=500.0), on_progress=seen)
    waist[straight.metrics["iterations_run"]] = straight.base[:, 2].copy()
    from gait_designer.robots.servos import motor_constants

    return {"sway": sway, "straight": straight, "waist_by_iteration": waist, "motor_constants": motor_constants(robot)}


SCENARIOS: dict[str, Callable[[argparse.Namespace], dict[str, Any]]] = {"kurazume": kurazume_scenario}


def load_figures() -> dict[str, Any]:
    """Every figure of the plotting modules present, and their extra scenario builders."""
    figures: dict[str, Any] = {}
    for name in PLOT_MODULES:
        try:
            mod = importlib.import_module(name)
        except ModuleNotFoundError as exc:
            if exc.name == name:
                continue
            raise
        figures.update(getattr(mod, "FIGURES", {}))
        SCENARIOS.update(getattr(mod, "SCENARIOS", {}))
    return figures


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description="Regenerate the papers' figures as PNG files.")
    ap.add_argument("out", nargs="?", type=Path, help="folder for the PNG files")
    ap.add_argument("--only", default="", help="comma-separated figure names (default: all)")
    ap.add_argument("--dt", type=float, default=0.01, help="time step of the plans [s]")
    ap.add_argument("--steps", type=int, default=8, help="steps of the walks")
    ap.add_argument("--list", action="store_true", help="list the figures and exit")
    args = ap.parse_args(argv)
    figures = load_figures()
    if args.list:
        for name, fig in figures.items():
            print(f"{name:8s} {fig.scenario:10s} {fig.caption}")
        return 0
    if args.out is None:
        ap.error("give the output folder")
    wanted = [s for s in args.only.split(",") if s] or list(figures)
    unknown = [w for w in wanted if w not in figures]
    if unknown:
        print(f"unknown figure(s): {', '.join(unknown)}; known: {', '.join(figures)}", file=sys.stderr)
        return 2
    args.out.mkdir(parents=True, exist_ok=True)
    data: dict[str, Any] = {}
    for name in wanted:
        fig = figures[name]
        if fig.scenario not in data:
            builder = SCENARIOS.get(fig.scenario)
            if builder is None:
                print(f"no scenario '{fig.scenario}' for {name}", file=sys.stderr)
                return 2
            data[fig.scenario] = builder(args)
        path = fig.draw(data[fig.scenario], args.out)
        print(path)
    if not args.only:                 # the whole set: the papers' numbers beside ours too
        from fidelity import write_fidelity

        print(write_fidelity(args.out / "fidelity.md", args.dt))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
