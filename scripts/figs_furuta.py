"""Figures 20, 22, 24, 25 and 26 of Furuta et al. (the ESYS humanoids, control strategies I–IV), from our plans.

Plotting module for ``scripts/figures.py``: ``SCENARIOS["furuta"]`` runs the
planners once (the only place that plans), the drawing functions of
``FIGURES`` each write one PNG.  The paper's statements are printed under
each figure beside our numbers.

* Fig. 20 — strategy I (``vip``) on Mk.3: ZMP locus on the floor;
* Fig. 22 — strategy I on Mk.5, 0.7 s period, 50 mm steps: start, accelerate,
  steady, decelerate, stop (step lengths, σ, hip speed);
* Fig. 24 — strategy II (``final-states``) on Mk.3, 0.6 s: angular momentum and
  ZMP over one step for the three rows of Table 3;
* Fig. 25 — stamping: lateral ZMP without (strategy II) and with the double
  support (strategy III, ``double-support``);
* Fig. 26 — strategy IV (``multiphase``) on Mk.4: ZMP and angular momentum of a
  single support whose step length changes from 60 to 80 mm in the toe phase.
"""
from __future__ import annotations

import argparse
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from fidelity import steady_lateral_excursion  # noqa: E402
from figs_kurazume import save_figure  # noqa: E402

from gait_designer.robots import Robot


@dataclass(frozen=True)
class Figure:
    """A figure of the paper: the scenario it needs, the function that draws it, its caption."""

    scenario: str
    draw: Callable[[dict[str, Any], Path], Path]
    caption: str


def _notes(fig, lines: list[tuple[str, str]]) -> None:
    fig.__dict__["_notes"] = lines




def _claim(text: str) -> tuple[str, str]:
    return ("paper: " + text, "darkgoldenrod")


def _ours(text: str) -> tuple[str, str]:
    return ("ours: " + text, "black")


def angular_momentum(robot: Robot, plan: Any) -> np.ndarray:
    """Angular momentum (N,) [kg m²/s] of the whole robot about the support ankle (pitch axis),
    from the plan's motion."""
    import pinocchio as pin

    from gait_designer.planners.furuta.leg_geometry import leg_layout
    from gait_designer.robots.rotations import base_to_pinocchio

    model = robot.model
    data = model.createData()
    qs = base_to_pinocchio(plan.base, plan.q)
    out = np.zeros(plan.n)
    last = "left"
    for i in range(1, plan.n - 1):
        sup = plan.support[i] if plan.support[i] != "double" else last
        last = sup
        v = pin.difference(model, qs[i - 1], qs[i + 1]) / (2 * plan.dt)
        pin.computeCentroidalMomentum(model, data, qs[i], v)
        f = plan.feet[sup][i]
        ankle = np.array([f[0], f[1], f[2] + leg_layout(robot, sup).ankle_height])
        c = np.array(data.com[0])
        out[i] = data.hg.angular[1] + np.cross(c - ankle, data.hg.linear)[1]
    return out


def _sole_frame(plan, side: str, mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    d = plan.zmp[mask] - plan.feet[side][mask, :2]
    yaw = plan.feet[side][mask, 3]
    return np.cos(yaw) * d[:, 0] + np.sin(yaw) * d[:, 1], -np.sin(yaw) * d[:, 0] + np.cos(yaw) * d[:, 1]


def furuta_scenario(args: argparse.Namespace) -> dict[str, Any]:
    """Every plan the five figures need."""
    from gait_designer.planners import plan
    from gait_designer.robots import load_robot

    mk3, mk4, mk5 = (load_robot(n) for n in ("mk3", "mk4", "mk5"))
    n = max(6, int(args.steps))
    out: dict[str, Any] = {"robots": {"mk3": mk3, "mk4": mk4, "mk5": mk5}}
    out["vip_mk3"] = plan(mk3, "vip", {"n_steps": n, "dt": args.dt})
    out["vip_mk5"] = plan(mk5, "vip", {"n_steps": max(n, 10), "step_period": 0.7, "step_length": 0.05,
                                       "ramp_steps": 3, "dt": args.dt})
    out["rows"] = {row: plan(mk3, "final-states", {"final_state": row, "step_period": 0.6, "n_steps": n, "dt": args.dt})
                   for row in ("11mm", "34mm", "54mm")}
    out["rows_H"] = {row: angular_momentum(mk3, p) for row, p in out["rows"].items()}
    out["stamp_ii"] = plan(mk3, "final-states", {"final_state": "stamp", "n_steps": n, "dt": args.dt})
    out["stamp_iii"] = plan(mk3, "double-support", {"final_state": "stamp", "n_steps": n, "dt": args.dt})
    out["multiphase"] = plan(mk4, "multiphase", {"n_steps": n, "step_length": 0.06, "step_length_change": 0.08,
                                                 "change_step": 3, "dt": args.dt})
    out["multiphase_H"] = angular_momentum(mk4, out["multiphase"])
    return out


def fig20(data: dict[str, Any], out: Path) -> Path:
    """Fig. 20: ZMP locus of straight walking (strategy I, Mk.3)."""
    p = data["vip_mk3"]
    robot = data["robots"]["mk3"]
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4.2), gridspec_kw={"width_ratios": [2, 1]})
    for f in p.footsteps:
        a1.add_patch(plt.Rectangle((1000 * (f.x - robot.sole_length / 2), 1000 * (f.y - robot.sole_width / 2)),
                                   1000 * robot.sole_length, 1000 * robot.sole_width, fill=False, ec="0.5", lw=0.8))
    single = p.support != "double"
    a1.plot(1000 * p.zmp[:, 0], 1000 * p.zmp[:, 1], color="0.75", lw=0.7, label="ZMP (whole walk)")
    a1.plot(1000 * np.where(single, p.zmp[:, 0], np.nan), 1000 * np.where(single, p.zmp[:, 1], np.nan), color="tab:red",
            lw=1.2, label="ZMP, single support")
    a1.set_aspect("equal")
    a1.set_xlabel("x [mm]")
    a1.set_ylabel("y [mm]")
    a1.legend(fontsize=7, loc="upper left")
    lo = {"fwd": [], "in": []}
    for side in ("left", "right"):
        m = p.support == side
        fwd, lat = _sole_frame(p, side, m)
        inward = -lat if side == "left" else lat
        a2.plot(1000 * fwd, 1000 * inward, ".", ms=2, label=side)
        lo["fwd"] += list(fwd)
        lo["in"] += list(inward)
    a2.add_patch(plt.Rectangle((-30, 0), 60, 20, fill=False, ec="darkgoldenrod", ls="--", lw=1.0))
    a2.set_xlabel("sagittal, from the sole centre [mm]")
    a2.set_ylabel("lateral, inwards [mm]")
    a2.set_title("single support, sole frame", fontsize=9)
    a2.legend(fontsize=7)
    _notes(fig, [_claim("single-support ZMP within −30…30 mm sagittally and 0…20 mm laterally (dashed box); "
                        "sole 60×75 mm"),
                 _ours(f"sagittal {1000 * min(lo['fwd']):.1f}…{1000 * max(lo['fwd']):.1f} mm, lateral "
                       f"{1000 * min(lo['in']):.1f}…{1000 * max(lo['in']):.1f} mm inwards; "
                       f"smallest margin in single support {1000 * p.series['zmp_margin_m'][single].min():.1f} mm")])
    a1.set_title("Fig. 20 — ZMP locus of straight walking (strategy I, Mk.3)")
    return save_figure(fig, out, "fig20_zmp_locus.png")


def fig22(data: dict[str, Any], out: Path) -> Path:
    """Fig. 22: start, acceleration, steady walk, deceleration and stop (strategy I, Mk.5, 0.7 s)."""
    p = data["vip_mk5"]
    steps = p.info["steps"]
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 5.5))
    k = [s["step"] for s in steps]
    a1.bar(k, [1000 * s["step_length_m"] for s in steps], color="tab:blue", alpha=0.7, label="step length")
    a1.set_ylabel("step length [mm]")
    a1.set_xlabel("step")
    ax = a1.twinx()
    ax.plot(k, [np.nan if s["sigma"] is None else s["sigma"] for s in steps], "o-", color="tab:red", label="σ")
    ax.set_ylabel("σ", color="tab:red")
    v = np.gradient(p.com[:, 0], p.dt)
    a2.plot(p.t, v, color="tab:green", lw=1.0)
    a2.set_xlabel("time [s]")
    a2.set_ylabel("forward COM speed [m/s]")
    peak = max(s["step_length_m"] for s in steps)
    _notes(fig, [_claim("Mk.5 starts, accelerates, walks steadily, decelerates and stops with a 0.7 s period; "
                        "maximum step 50 mm"),
                 _ours(f"longest step {1000 * peak:.1f} mm; σ > 1 while accelerating, 1 steady, < 1 down to 0; "
                       f"{len(p.warnings)} warnings")])
    a1.set_title("Fig. 22 — start, accelerate, steady, decelerate, stop (strategy I, Mk.5)")
    return save_figure(fig, out, "fig22_start_stop.png")


def _one_step(p, k: int) -> np.ndarray:
    t0, t1 = p.info["single_support_s"][k]
    return (p.t >= t0) & (p.t < t1)


def fig24(data: dict[str, Any], out: Path) -> Path:
    """Fig. 24: angular momentum and ZMP over one step for the three rows of Table 3 (strategy II, Mk.3, 0.6 s)."""
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    text = []
    for (row, p), colour in zip(data["rows"].items(), ("tab:blue", "tab:orange", "tab:green")):
        m = _one_step(p, 2)
        side = p.support[m][len(p.support[m]) // 2]
        t = p.t[m] - p.t[m][0]
        fwd, _ = _sole_frame(p, side, m)
        length = p.info["steps"][2]["step_length_m"]
        a1.plot(t, data["rows_H"][row][m], color=colour, label=f"{row} row: step {1000 * length:.1f} mm")
        a2.plot(t, 1000 * fwd, color=colour)
        text.append(f"{row}: {1000 * length:.1f} mm, ZMP {1000 * fwd.min():.0f}…{1000 * fwd.max():.0f} mm")
    a1.set_ylabel("H about the ankle [kg m²/s]")
    a1.legend(fontsize=8)
    a2.set_ylabel("ZMP from the sole centre [mm]")
    a2.set_xlabel("time in one step [s]")
    _notes(fig, [_claim("0.6 s period, step lengths (a) 11, (b) 34, (c) 53 mm by changing the final states"),
                 _ours("; ".join(text))])
    a1.set_title("Fig. 24 — angular momentum and ZMP (strategy II, Table 3 rows, Mk.3)")
    return save_figure(fig, out, "fig24_final_states.png")


def fig25(data: dict[str, Any], out: Path) -> Path:
    """Fig. 25: lateral ZMP of stamping without (a, strategy II) and with (b, strategy III) double support."""
    fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    notes = [_claim("with the double-leg supporting phase the lateral ZMP is smoother and the landing shock absorbed")]
    for ax, key, title in zip(axes, ("stamp_ii", "stamp_iii"), ("(a) no double support (strategy II)",
                                                              "(b) double support (strategy III)")):
        p = data[key]
        ax.plot(p.t, 1000 * p.zmp[:, 1], color="tab:red", lw=1.0, label="ZMP y")
        ax.plot(p.t, 1000 * p.feet["left"][:, 1], color="0.6", lw=0.7, ls="--", label="soles")
        ax.plot(p.t, 1000 * p.feet["right"][:, 1], color="0.6", lw=0.7, ls="--")
        ax.set_ylabel("lateral [mm]")
        ax.set_title(title, fontsize=9)
        excursion = 1000 * steady_lateral_excursion(p)
        notes.append(_ours(f"{title[:3]} steady single-support lateral ZMP excursion {excursion:.1f} mm"))
    axes[0].legend(fontsize=7, loc="upper right")
    axes[1].set_xlabel("time [s]")
    _notes(fig, notes)
    axes[0].figure.suptitle("Fig. 25 — ZMP trajectories in the lateral plane (stamping, Mk.3)", fontsize=10)
    return save_figure(fig, out, "fig25_lateral_zmp.png")


def fig26(data: dict[str, Any], out: Path) -> Path:
    """Fig. 26: ZMP and angular momentum of one single support of strategy IV; step 60 → 80 mm in the toe phase."""
    p = data["multiphase"]
    k = 2                               # step 3, the one whose toe phase changes the step length
    m = _one_step(p, k)
    side = p.support[m][1]
    t = p.t[m] - p.t[m][0]
    fwd, _ = _sole_frame(p, side, m)
    toe = p.series["toe_phase"][m] > 0.5
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    a1.plot(t, 1000 * fwd, color="tab:red", lw=1.0, label="ZMP (whole robot)")
    a1.plot(t, 1000 * (p.zmp_ref[m, 0] - p.feet[side][m, 0]), color="0.4", ls="--", lw=0.8,
            label="single-mass ZMP; the toe edge when shaded")
    a1.set_ylabel("ZMP from the sole centre [mm]")
    a1.legend(fontsize=7)
    a2.plot(t, data["multiphase_H"][m], color="tab:red", lw=1.0, label="whole robot, about the support ankle")
    a2.plot(t, p.series["angular_momentum"][m], color="0.4", ls="--", lw=0.8,
            label="single-link model (about the ankle; the toe when shaded)")
    low, high = p.info["angular_momentum_bounds"]
    a2.axhline(low, color="tab:blue", ls=":", lw=1.0, label="lower bound (Eq. 36)")
    for ax in (a1, a2):
        if toe.any():
            ax.axvspan(t[toe][0], t[toe][-1], color="0.93", lw=0)
    a2.set_ylabel("angular momentum [kg m²/s]")
    a2.set_xlabel("time in one single support [s]")
    a2.legend(fontsize=7)
    h = p.info["angular_momentum_measured"]
    lengths = [1000 * s["step_length_m"] for s in p.info["steps"][:-1]]
    _notes(fig, [_claim("transition to the toe phase at 0.45 s; "
                        "the step length changed from 60 to 80 mm mid toe phase; "
                        "the momentum stays above the lower limit"),
                 _ours(f"bounds {low:.3f}…{high:.3f} kg m²/s, momentum at the transitions {min(h):.3f}…{max(h):.3f}; "
                       f"step lengths {', '.join(f'{x:.0f}' for x in lengths)} mm")])
    a1.set_title("Fig. 26 — ZMP and angular momentum (strategy IV, Mk.4; toe phase shaded)")
    return save_figure(fig, out, "fig26_multiphase.png")


SCENARIOS: dict[str, Callable[[argparse.Namespace], dict[str, Any]]] = {"furuta": furuta_scenario}

FIGURES: dict[str, Figure] = {
    "fig20": Figure("furuta", fig20, "ZMP locus of straight walking (strategy I)"),
    "fig22": Figure("furuta", fig22, "Start, accelerate, steady, decelerate, stop (strategy I, Mk.5)"),
    "fig24": Figure("furuta", fig24, "Angular momentum and ZMP for Table 3's final states (strategy II)"),
    "fig25": Figure("furuta", fig25, "Lateral ZMP of stamping without and with double support (strategies II, III)"),
    "fig26": Figure("furuta", fig26, "ZMP and angular momentum with a step change in the toe phase (strategy IV)"),
}
