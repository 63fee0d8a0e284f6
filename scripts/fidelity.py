"""The papers' numbers beside ours: every figure and table of both papers the project reproduces.

    python scripts/fidelity.py [OUT.md] [--dt 0.01]      (also written by scripts/figures.py as fidelity.md)

Each :class:`Reproduction` names its source (table or figure), the paper's number, how ours is read from our
plans, and the tolerance within which it holds; ``tests/test_fidelity.py`` holds every row (at the same 10 ms
time step).  The plans are made once per :class:`Scenarios` — the paper's settings, from the built-in presets or
the robot's defaults — so the table and the test read the same walks.
"""
from __future__ import annotations

import argparse
import functools
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
PRESETS = ROOT / "static" / "presets"
COMMAND = "python scripts/fidelity.py fidelity.md"

#: Furuta Table 1: name → (height, leg length [m], mass [kg])
TABLE1_MK = {"mk1": (0.325, 0.281, 1.286), "mk2": (0.380, 0.229, 2.500), "mk3": (0.303, 0.211, 1.400),
             "mk4": (0.363, 0.209, 2.000), "mk5": (0.356, 0.202, 1.900)}


class Scenarios:
    """The walks the numbers are read from, planned on first use (``dt`` [s] their time step)."""

    def __init__(self, dt: float = 0.01):
        self.dt = dt

    @functools.cached_property
    def kurazume(self) -> dict[str, Any]:
        """HOAP-1 at Kurazume's settings: the two built-in presets (4 s cycle, 100 iterations, 500 rad/s², both
        patterns from the conventional low waist)."""
        from gait_designer.planners import plan
        from gait_designer.planners.common.presets import parse_preset

        out = {}
        for path in sorted(PRESETS.glob("*kurazume_hoap1*.json")):
            preset = parse_preset(path.read_bytes(), source=path.name)
            out[preset.planner] = plan(preset.robot, preset.planner, dict(preset.params, dt=self.dt, n_steps=6))
        return out

    def furuta(self, robot: str, planner: str, **params: Any) -> Any:
        """A Furuta walk of ``robot`` (its defaults, ``params`` on top)."""
        return _plan(robot, planner, tuple(sorted(dict(params, dt=self.dt).items())))


@functools.lru_cache(maxsize=32)
def _plan(robot: str, planner: str, params: tuple) -> Any:
    from gait_designer.planners import plan

    return plan(robot, planner, dict(params))


@dataclass(frozen=True)
class Reproduction:
    """One number of a paper and ours: ``read`` gives ours from the scenarios, ``holds`` says whether it is within
    the tolerance ``within`` (in words)."""

    source: str
    quantity: str
    paper: str
    read: Callable[[Scenarios], float]
    unit: str
    within: str
    holds: Callable[[float], bool]
    digits: int = 1


def _cycle(p: Any) -> np.ndarray:
    t0, t1 = p.info["cycle_s"]
    return (p.t >= t0 - 1e-9) & (p.t < t1 - 1e-9)


def _single_supports(p: Any, mask: np.ndarray) -> list[np.ndarray]:
    single = np.flatnonzero(mask & (p.support != "double"))
    return np.split(single, np.flatnonzero(np.diff(single) > 1) + 1)


def _table1_ratio(s: Scenarios) -> float:
    k = s.kurazume
    return k["straight"].metrics["electrical_energy_cycle_J"] / k["sway"].metrics["electrical_energy_cycle_J"]


def _knee_straight(s: Scenarios) -> float:
    p = s.kurazume["straight"]
    return min(float(p.series["knee_angle_deg"][i].max()) for i in _single_supports(p, _cycle(p)))


def _index_ratio(key: str) -> Callable[[Scenarios], float]:
    return lambda s: s.kurazume["straight"].metrics[key] / s.kurazume["sway"].metrics[key]


def _waist_swing(s: Scenarios) -> float:
    p = s.kurazume["straight"]
    return 1000.0 * float(np.ptp(p.com[_cycle(p), 2]))


def _zmp_after_before(s: Scenarios) -> float:
    p = s.kurazume["straight"]
    return p.metrics["zmp_error_max_m"] / p.info["zmp_error_without_rectification_m"]


def _table1_worst(s: Scenarios) -> float:
    """The largest relative deviation [%] of our models' height, leg length and mass from Furuta Table 1."""
    from gait_designer.robots import load_robot
    from gait_designer.robots.geometry import leg_length, standing_height

    worst = 0.0
    for name, figures in TABLE1_MK.items():
        r = load_robot(name)
        ours = (standing_height(r), leg_length(r), r.mass)
        worst = max(worst, max(abs(o / f - 1.0) for o, f in zip(ours, figures)))
    return 100.0 * worst


def _row_length(row: str) -> Callable[[Scenarios], float]:
    def read(s: Scenarios) -> float:
        p = s.furuta("mk3", "final-states", final_state=row, step_period=0.6, n_steps=6)
        return 1000.0 * p.info["steps"][1]["step_length_m"]
    return read


def _fig20(axis: int, end: str) -> Callable[[Scenarios], float]:
    """Fig. 20: the single-support ZMP of Mk.3's `vip` walk in the support sole's frame, forward (0) or inwards (1)
    [mm], its least (``min``) or largest (``max``) value."""
    def read(s: Scenarios) -> float:
        p = s.furuta("mk3", "vip", n_steps=8)
        vals = []
        for side in ("left", "right"):
            m = p.support == side
            d = p.zmp[m] - p.feet[side][m, :2]
            yaw = p.feet[side][m, 3]
            fwd = np.cos(yaw) * d[:, 0] + np.sin(yaw) * d[:, 1]
            lat = -np.sin(yaw) * d[:, 0] + np.cos(yaw) * d[:, 1]
            vals.append(fwd if axis == 0 else (-lat if side == "left" else lat))
        v = np.concatenate(vals)
        return 1000.0 * float(v.min() if end == "min" else v.max())
    return read


def _mk5_step(s: Scenarios) -> float:
    p = s.furuta("mk5", "vip", n_steps=8)
    steady = [st["step_length_m"] for st in p.info["steps"] if st["sigma"] == 1.0]
    return 1000.0 * steady[0]


def steady_lateral_excursion(p: Any) -> float:
    """The largest peak-to-peak lateral ZMP [m], from the support sole centre, over a walk's steady single
    supports (Fig. 25's quantity)."""
    worst = 0.0
    for t0, t1 in p.info["single_support_s"][1:-1]:
        m = (p.t > t0 + 0.5 * p.dt) & (p.t < t1 - 0.5 * p.dt) & (p.support != "double")
        side = p.support[m][0]
        worst = max(worst, float(np.ptp(p.zmp[m, 1] - p.feet[side][m, 1])))
    return worst


def _stamping_ratio(s: Scenarios) -> float:
    """Fig. 25: the largest steady peak-to-peak lateral ZMP of stamping with the double support over without."""
    return (steady_lateral_excursion(s.furuta("mk3", "double-support", final_state="stamp", n_steps=6))
            / steady_lateral_excursion(s.furuta("mk3", "final-states", final_state="stamp", n_steps=6)))


def _fig26_momentum(s: Scenarios) -> float:
    """Fig. 26: the least measured angular momentum at the sole→toe transitions over Eq. 36's lower bound."""
    p = s.furuta("mk4", "multiphase", n_steps=8)
    return min(p.info["angular_momentum_measured"]) / p.info["angular_momentum_bounds"][0]


K, F = "Kurazume", "Furuta"
ROWS: tuple[Reproduction, ...] = (
    Reproduction(f"{K} Table I", "actuator energy per cycle, straight-legged / conventional (HOAP-1)",
                 "0.49 (13.3 J → 6.5 J; the text: 11.9 → 7.6 J, 0.64)", _table1_ratio, "", "≤ 0.55",
                 lambda v: v <= 0.55, 2),
    Reproduction(f"{K} Fig. 8", "conventional pattern: largest support-knee angle", "about 120°",
                 lambda s: s.kurazume["sway"].metrics["knee_angle_max_deg"], "°", "110–130°",
                 lambda v: 110.0 <= v <= 130.0),
    Reproduction(f"{K} Fig. 11", "straight-legged: support knee, the smaller of the two single supports' largest",
                 "about 180°, twice per cycle", _knee_straight, "°", "≥ 179.5°", lambda v: v >= 179.5),
    Reproduction(f"{K} Sec. IV", "straight-legged: the support knee's largest angular acceleration",
                 "limited to 500 rad/s²", lambda s: s.kurazume["straight"].info["knee_bound"]["largest_rad_s2"],
                 "rad/s²", "≤ 500 rad/s²", lambda v: v <= 500.0, 0),
    Reproduction(f"{K} Sec. IV", "straight-legged: multi-body ZMP moved by ΔH's forced bend at the bound",
                 "\"huge angular velocity\" at the stretched knee",
                 lambda s: 1000 * s.kurazume["straight"].info["knee_bound"]["zmp_shift_at_bound_m"], "mm",
                 "> 3 e_th (6 mm)", lambda v: v > 6.0, 1),
    Reproduction(f"{K} Sec. V", "straight-legged: iterations until the ZMP error and the waist height settle",
                 "100 iterations run", lambda s: float(s.kurazume["straight"].metrics["iterations_run"]), "",
                 "< 100", lambda v: v < 100, 0),
    Reproduction(f"{K} Fig. 10", "straight-legged: the waist's up-and-down motion over a cycle",
                 "periodic up-and-down (conventional: level)", _waist_swing, "mm", "> 1 mm", lambda v: v > 1.0),
    Reproduction(f"{K} Fig. 12", "ZMP error after / without the convergent calculation",
                 "smaller after", _zmp_after_before, "", "< 1", lambda v: v < 1.0, 3),
    Reproduction(f"{K} Fig. 14", "Knee Stretch Index, straight-legged / conventional", "smaller",
                 _index_ratio("ksi_mean"), "", "< 0.7", lambda v: v < 0.7, 2),
    Reproduction(f"{K} Fig. 15", "Knee Torque Index, straight-legged / conventional", "smaller",
                 _index_ratio("kti_mean"), "", "< 0.7", lambda v: v < 0.7, 2),
    Reproduction(f"{K} Fig. 16", "knee torque (RMS), straight-legged / conventional", "smaller",
                 _index_ratio("knee_torque_rms_Nm"), "", "< 0.7", lambda v: v < 0.7, 2),
    Reproduction(f"{F} Table 1", "Mk.1–Mk.5 height, leg length and mass: the largest deviation",
                 "as printed", _table1_worst, "%", "≤ 2 %", lambda v: v <= 2.0, 2),
    Reproduction(f"{F} Table 3", "Mk.3, 0.6 s: steady step of the 11 mm row", "11 mm", _row_length("11mm"), "mm",
                 "11 ± 1.5 mm", lambda v: abs(v - 11.0) <= 1.5),
    Reproduction(f"{F} Table 3", "Mk.3, 0.6 s: steady step of the 34 mm row", "34 mm", _row_length("34mm"), "mm",
                 "34 ± 1.5 mm", lambda v: abs(v - 34.0) <= 1.5),
    Reproduction(f"{F} Table 3", "Mk.3, 0.6 s: steady step of the 54 mm row", "54 mm", _row_length("54mm"), "mm",
                 "54 ± 1.5 mm", lambda v: abs(v - 54.0) <= 1.5),
    Reproduction(f"{F} Fig. 20", "Mk.3 `vip`: single-support ZMP, sagittal, least", "−30 mm", _fig20(0, "min"),
                 "mm", "≥ −30 mm", lambda v: v >= -30.0),
    Reproduction(f"{F} Fig. 20", "Mk.3 `vip`: single-support ZMP, sagittal, largest", "30 mm", _fig20(0, "max"),
                 "mm", "≤ 30 mm", lambda v: v <= 30.0),
    Reproduction(f"{F} Fig. 20", "Mk.3 `vip`: single-support ZMP inwards of the sole centre, least", "0 mm",
                 _fig20(1, "min"), "mm", "≥ −3 mm", lambda v: v >= -3.0),
    Reproduction(f"{F} Fig. 20", "Mk.3 `vip`: single-support ZMP inwards of the sole centre, largest", "20 mm",
                 _fig20(1, "max"), "mm", "≤ 20 mm", lambda v: v <= 20.0),
    Reproduction(f"{F} Sec. 2, Fig. 22", "Mk.5 `vip` at its defaults (0.7 s): steady step", "50 mm at 0.7 s",
                 _mk5_step, "mm", "50 ± 2 mm", lambda v: abs(v - 50.0) <= 2.0),
    Reproduction(f"{F} Fig. 25", "stamping: lateral ZMP swing with the double support / without",
                 "smaller with", _stamping_ratio, "", "< 0.7", lambda v: v < 0.7, 2),
    Reproduction(f"{F} Fig. 26", "Mk.4 `multiphase`: momentum at the sole→toe transition / Eq. 36's bound",
                 "above the bound", _fig26_momentum, "", "> 1", lambda v: v > 1.0, 2),
)


def measure(scenarios: Scenarios) -> list[tuple[Reproduction, float]]:
    """Every row's value from ``scenarios``."""
    return [(row, float(row.read(scenarios))) for row in ROWS]


def fidelity_markdown(measured: list[tuple[Reproduction, float]], *, dt: float) -> str:
    """The table of ``measured`` rows as markdown, with the command that made it."""
    lines = ["# The papers' numbers and ours", "",
             f"Generated by `{COMMAND}` (time step {dt * 1000:g} ms; `scripts/figures.py` writes it too). Each row "
             "is held, with its tolerance, by `tests/test_fidelity.py`.", "",
             "| source | quantity | paper | ours | holds within | |", "|---|---|---|---:|---|---|"]
    for row, value in measured:
        number = f"{value:.{row.digits}f}".replace("-", "−")
        ours = number + (row.unit if row.unit == "°" else f" {row.unit}" if row.unit else "")
        lines.append(f"| {row.source} | {row.quantity} | {row.paper} | {ours} | {row.within} | "
                     f"{'✓' if row.holds(value) else '✗'} |")
    lines += ["", "Not reproduced as numbers:", "",
              "- Kurazume Table I's absolute joules: ours come from an estimated actuator model (HOAP-1's motors "
              "are not published); the Metrics panel and the summary show both.",
              "- Furuta Fig. 26's sole→toe transition at 0.45 s of Mk.4's single support: the paper does not give "
              "that walk's period; at Mk.4's default 0.5 s per step ours comes at 0.28 s.",
              "- Kurazume Sec. IV's knee acceleration bound at work: the converged knee stays under the 500 rad/s² "
              "bound, because ΔH's forced bend made at the bound moves the multi-body ZMP several times "
              "e_th (the two Sec. IV rows; planners/kurazume/knee_bound.py); bounds from about 90 rad/s² down act "
              "(tests/test_straight.py)."]
    return "\n".join(lines) + "\n"


def write_fidelity(path: Path, dt: float = 0.01) -> Path:
    """Measure every row and write the table to ``path`` (whole, or not at all)."""
    from gait_designer.app.fileio import write_atomic

    write_atomic(path, fidelity_markdown(measure(Scenarios(dt)), dt=dt))
    return path


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out", nargs="?", default="fidelity.md", type=Path)
    ap.add_argument("--dt", type=float, default=0.01)
    args = ap.parse_args(argv)
    print(write_fidelity(args.out, args.dt).read_text())
    return 0


if __name__ == "__main__":
    sys.path.insert(0, str(ROOT))
    sys.exit(main())
