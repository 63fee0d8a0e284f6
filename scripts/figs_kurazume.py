"""Figures 10–16 and Table I of Kurazume et al., "Straight Legged Walking of a Biped Robot", from our plans.

Plotting only: every function takes the scenario data built by
``scripts/figures.py`` (plans with the ``gait-plan/1`` fields and plot
series) and writes one PNG; nothing here plans.  The paper's own statements
are drawn beside our numbers.

Scenario ``"kurazume"`` (a dict):

* ``sway``, ``straight`` — the conventional and the straight-legged plan of
  HOAP-1 (objects with ``t``, ``base``, ``com``, ``zmp``, ``zmp_ref``,
  ``support``, ``series``, ``metrics``, ``info``, ``history``, ``params``);
* ``waist_by_iteration`` — {iteration: waist height (N,)} of the straight
  planner's convergent calculation (iteration 0: the conventional start);
* ``motor_constants`` (optional) — (J,) motor constants k_m [N m/√W] of the
  servo map, for the electrical energy's caption.
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from gait_designer.planners.kurazume.table1 import TABLE1_ENERGY_CYCLE_J, TEXT_ENERGY_CYCLE_J  # noqa: E402

PAPER = {
    "period_s": 4.0, "iterations": 100, "knee_acc_max": 500.0,
    "energy_conventional_J": TABLE1_ENERGY_CYCLE_J["sway"], "energy_proposed_J": TABLE1_ENERGY_CYCLE_J["straight"],
    "energy_conventional_text_J": TEXT_ENERGY_CYCLE_J["sway"],
    "energy_proposed_text_J": TEXT_ENERGY_CYCLE_J["straight"],
}
SWAY_STYLE = dict(color="tab:blue", lw=1.2, label="conventional (sway)")
STRAIGHT_STYLE = dict(color="tab:red", lw=1.2, label="proposed (straight)")


@dataclass(frozen=True)
class Figure:
    """A figure of a paper: the scenario it needs, the function that draws it, its caption."""

    scenario: str
    draw: Callable[[dict[str, Any], Path], Path]
    caption: str


def _note(ax, text: str, colour: str) -> None:
    """A line of text under the figure (the paper's statement, or our number)."""
    fig = ax.figure
    notes = fig.__dict__.setdefault("_notes", [])
    notes.append((text, colour))


def _claim(ax, text: str) -> None:
    _note(ax, "paper: " + text, "darkgoldenrod")


def _ours(ax, text: str, y: float = 0.0) -> None:
    _note(ax, "ours: " + text, "black")


def _cycle(plan) -> np.ndarray:
    t0, t1 = plan.info["cycle_s"]
    return (plan.t >= t0 - 1e-9) & (plan.t < t1 - 1e-9)


def save_figure(fig, out: Path, name: str) -> Path:
    """Save ``fig`` as ``out/name`` with its notes (``fig._notes``: (text, colour) lines) printed below the axes."""
    path = Path(out) / name
    notes = fig.__dict__.get("_notes", [])
    h = fig.get_figheight()
    bottom = min(0.4, (0.25 + 0.2 * len(notes)) / h)
    fig.tight_layout(rect=(0, bottom, 1, 1))
    for k, (text, colour) in enumerate(notes):
        fig.text(0.01, bottom - (0.05 + 0.2 * k) / h, text, fontsize=8, color=colour, va="top", ha="left")
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def _shade_double(ax, plan) -> None:
    dbl = plan.support == "double"
    edges = np.flatnonzero(np.diff(np.concatenate([[0], dbl.astype(int), [0]])))
    for a, b in zip(edges[::2], edges[1::2]):
        ax.axvspan(plan.t[a], plan.t[min(b, plan.n - 1)], color="0.92", lw=0)


def fig10(data: dict[str, Any], out: Path) -> Path:
    """Fig. 10: waist height before and after the convergent calculation."""
    st = data["straight"]
    hist = data["waist_by_iteration"]
    fig, ax = plt.subplots(figsize=(8, 4))
    _shade_double(ax, st)
    its = sorted(hist)
    cmap = plt.get_cmap("viridis")
    for k, it in enumerate(its):
        ax.plot(st.t, 1000 * hist[it], color=cmap(k / max(len(its) - 1, 1)), lw=1.0, label=f"iteration {it}")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("waist height [mm]")
    ax.legend(fontsize=7, loc="lower right", ncol=2)
    c = _cycle(st)
    _claim(ax, "periodic up-and-down waist motion obtained gradually by the convergent calculation")
    first, last = 1000 * hist[its[0]][c].mean(), 1000 * st.base[c, 2].mean()
    _ours(ax, f"mean waist height in a cycle {first:.1f} → {last:.1f} mm, "
              f"oscillation {1000 * np.ptp(st.base[c, 2]):.1f} mm", y=0.12)
    ax.set_title("Fig. 10 — height regulation by convergent calculation (HOAP-1)")
    return save_figure(fig, out, "fig10_waist_height.png")


def _supports(plan, c):
    single = c & (plan.support != "double")
    idx = np.flatnonzero(single)
    return np.split(idx, np.flatnonzero(np.diff(idx) > 1) + 1) if idx.size else []


def fig11(data: dict[str, Any], out: Path) -> Path:
    """Fig. 11: support-knee angle (paper's convention, 180° = stretched); lower panel one support phase."""
    sw, st = data["sway"], data["straight"]
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 6))
    for p, style in ((sw, SWAY_STYLE), (st, STRAIGHT_STYLE)):
        a1.plot(p.t, p.series["knee_angle_deg"], **style)
    _shade_double(a1, st)
    a1.axhline(180, color="0.4", ls=":", lw=0.8)
    a1.set_ylabel("support knee angle [deg]")
    a1.legend(fontsize=8, loc="lower right")
    c = _cycle(st)
    phases = _supports(st, c)
    n180 = sum(1 for idx in phases if st.series["knee_angle_deg"][idx].max() >= 177.0)
    _claim(a1, "the knee becomes about 180° twice in one walking cycle")
    _ours(a1, f"≥177° in {n180} of the {len(phases)} single supports of a cycle; "
              f"max {st.metrics['knee_angle_max_deg']:.1f}° "
              f"(conventional {sw.metrics['knee_angle_max_deg']:.1f}°)", y=0.15)
    if phases:
        idx = phases[0]
        t = st.t[idx] - st.t[idx[0]]
        a2.plot(t, st.series["knee_angle_deg"][idx], **STRAIGHT_STYLE)
        a2.plot(t, sw.series["knee_angle_deg"][idx], **SWAY_STYLE)
        a2.axhline(180, color="0.4", ls=":", lw=0.8)
    a2.set_xlabel("time in one single support [s]")
    a2.set_ylabel("knee angle [deg]")
    a1.set_title("Fig. 11 — knee joint angle")
    return save_figure(fig, out, "fig11_knee_angle.png")


def fig12(data: dict[str, Any], out: Path) -> Path:
    """Fig. 12: ZMP before and after the convergent calculation."""
    st = data["straight"]
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4))
    ref = st.zmp_ref
    before = np.column_stack([st.series["zmp_unrectified_x"], st.series["zmp_unrectified_y"]])
    a1.plot(1000 * ref[:, 0], 1000 * ref[:, 1], "k-", lw=1.0, label="reference ZMP")
    a1.plot(1000 * before[:, 0], 1000 * before[:, 1], color="tab:orange", lw=0.8, label="before (no rectification)")
    a1.plot(1000 * st.zmp[:, 0], 1000 * st.zmp[:, 1], color="tab:red", lw=0.8, label="after 100 iterations")
    a1.set_xlabel("x [mm]")
    a1.set_ylabel("y [mm]")
    a1.axis("equal")
    a1.legend(fontsize=7)
    eb = np.linalg.norm(before - ref, axis=1)
    ea = np.linalg.norm(st.zmp - ref, axis=1)
    a2.plot(st.t, 1000 * eb, color="tab:orange", lw=0.8, label="before")
    a2.plot(st.t, 1000 * ea, color="tab:red", lw=0.8, label="after")
    a2.set_xlabel("time [s]")
    a2.set_ylabel("|ZMP − reference| [mm]")
    a2.legend(fontsize=7)
    _claim(a2, "the ZMP error after the convergent calculation is smaller, even with the waist moving up and down")
    _ours(a2, f"max {1000 * eb.max():.1f} → {1000 * ea.max():.1f} mm, rms {1000 * np.sqrt(np.mean(eb ** 2)):.2f} → "
              f"{1000 * np.sqrt(np.mean(ea ** 2)):.2f} mm", y=0.75)
    a1.set_title("Fig. 12 — ZMP trajectory before and after")
    return save_figure(fig, out, "fig12_zmp.png")


def fig13(data: dict[str, Any], out: Path) -> Path:
    """Fig. 13: total power over one walking cycle, electrical Σ(|τ q̇| + τ²/k_m²) and mechanical Σ|τ q̇|."""
    sw, st = data["sway"], data["straight"]
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for p, style in ((sw, SWAY_STYLE), (st, STRAIGHT_STYLE)):
        c = _cycle(p)
        a1.plot(p.t[c] - p.t[c][0], p.series["electrical_power_W"][c], **style)
        a2.plot(p.t[c] - p.t[c][0], p.series["power_W"][c], **style)
    a1.set_ylabel("electrical Σ(|τ q̇| + τ²/k_m²) [W]")
    a2.set_ylabel("mechanical Σ|τ q̇| [W]")
    a2.set_xlabel("time in one walking cycle [s]")
    a1.legend(fontsize=8, loc="upper right")
    _claim(a1, f"energy per cycle {PAPER['energy_conventional_J']} J → {PAPER['energy_proposed_J']} J (Table I; "
               f"{PAPER['energy_conventional_text_J']} → {PAPER['energy_proposed_text_J']} J in the text)")
    _ours(a1, f"electrical {sw.metrics['electrical_energy_cycle_J']:.1f} J → "
              f"{st.metrics['electrical_energy_cycle_J']:.1f} J, mechanical {sw.metrics['energy_cycle_J']:.2f} J → "
              f"{st.metrics['energy_cycle_J']:.2f} J")
    a1.set_title("Fig. 13 — total power consumption")
    return save_figure(fig, out, "fig13_power.png")


def _index_figure(data, out, key, label, number, name, claim):
    sw, st = data["sway"], data["straight"]
    fig, ax = plt.subplots(figsize=(8, 4))
    for p, style in ((sw, SWAY_STYLE), (st, STRAIGHT_STYLE)):
        y = np.where(p.support != "double", p.series[key], np.nan)
        ax.plot(p.t, y, **style)
    ax.set_xlabel("time [s] (single support)")
    ax.set_ylabel(label)
    ax.legend(fontsize=8, loc="upper right")
    _claim(ax, claim)
    mk = {"ksi": "ksi_mean", "kti": "kti_mean", "knee_torque_right_Nm": "knee_torque_rms_Nm"}[key]
    unit = " N m (support knee, rms)" if "torque" in key else " (mean over single support)"
    _ours(ax, f"{sw.metrics[mk]:.3f} → {st.metrics[mk]:.3f}{unit}", y=0.75)
    ax.set_title(f"Fig. {number} — {name}")
    return save_figure(fig, out, f"fig{number}_{key}.png")


def fig14(data, out):
    """Fig. 14: Knee Stretch Index (Eq. 17)."""
    return _index_figure(data, out, "ksi", "KSI = D1 / L", 14, "comparison of Knee Stretch Index",
                         "the KSI of the straight-legged pattern is smaller")


def fig15(data, out):
    """Fig. 15: Knee Torque Index (Eq. 18)."""
    return _index_figure(data, out, "kti", "KTI = D2 / L", 15, "comparison of Knee Torque Index",
                         "the KTI of the straight-legged pattern is smaller")


def fig16(data, out):
    """Fig. 16: torque at the knee of the right leg (absolute value)."""
    sw, st = data["sway"], data["straight"]
    fig, ax = plt.subplots(figsize=(8, 4))
    for p, style in ((sw, SWAY_STYLE), (st, STRAIGHT_STYLE)):
        ax.plot(p.t, p.series["knee_torque_right_Nm"], **style)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("|τ| right knee [N m]")
    ax.legend(fontsize=8, loc="upper right")
    _claim(ax, "the absolute knee torque becomes small with the straight-legged pattern")
    r = lambda p: float(np.sqrt(np.mean(p.series["knee_torque_right_Nm"] ** 2)))  # noqa: E731
    _ours(ax, f"rms {r(sw):.2f} → {r(st):.2f} N m, peak {sw.series['knee_torque_right_Nm'].max():.2f} → "
              f"{st.series['knee_torque_right_Nm'].max():.2f} N m", y=0.75)
    ax.set_title("Fig. 16 — torque at the knee joint of the right leg")
    return save_figure(fig, out, "fig16_knee_torque.png")


def table1(data, out):
    """Table I: energy in one walking cycle, the paper's beside ours (electrical and mechanical)."""
    sw, st = data["sway"], data["straight"]
    el = lambda p: p.metrics["electrical_energy_cycle_J"]  # noqa: E731
    mech = lambda p: p.metrics["energy_cycle_J"]  # noqa: E731
    rows = [[f"conventional (bent knees, support knee ≤ {sw.metrics['knee_angle_max_deg']:.0f}°)",
             f"{PAPER['energy_conventional_J']} J ({PAPER['energy_conventional_text_J']} J in text)",
             f"{el(sw):.1f} J", f"{mech(sw):.2f} J"],
            [f"proposed (straight legs, knee up to {st.metrics['knee_angle_max_deg']:.0f}°)",
             f"{PAPER['energy_proposed_J']} J ({PAPER['energy_proposed_text_J']} J in text)",
             f"{el(st):.1f} J", f"{mech(st):.2f} J"],
            ["ratio proposed / conventional",
             f"{PAPER['energy_proposed_J'] / PAPER['energy_conventional_J']:.2f} "
             f"({PAPER['energy_proposed_text_J'] / PAPER['energy_conventional_text_J']:.2f} in text)",
             f"{el(st) / el(sw):.2f}", f"{mech(st) / mech(sw):.2f}"]]
    fig, ax = plt.subplots(figsize=(10, 2.4))
    ax.axis("off")
    labels = ["walking pattern (model HOAP-1)", "paper (HOAP-1)", "ours: electrical Σ∫(|τ q̇| + τ²/k_m²) dt",
              "ours: mechanical Σ∫|τ q̇| dt"]
    tab = ax.table(cellText=rows, colLabels=labels, loc="center", cellLoc="left", colWidths=[0.34, 0.22, 0.25, 0.19])
    tab.auto_set_font_size(False)
    tab.set_fontsize(8)
    tab.scale(1, 1.4)
    ax.set_title("Table I — energy consumption in one walking cycle", fontsize=10)
    h0 = float(sw.params["com_height"])
    k = np.asarray(data.get("motor_constants", []), dtype=float)
    k = k[np.isfinite(k)]
    km = (f"{k.min():.3f} N m/√W" if k.size and np.ptp(k) < 1e-9 else
          f"{k.min():.3f}–{k.max():.3f} N m/√W" if k.size else "of the servo map")
    _ours(ax, f"both patterns from the conventional low waist (COG {h0:.3f} m), 4 s cycle, 100 iterations; "
              f"Joule heat with k_m = τ_stall/√(V·I_stall) = {km}")
    return save_figure(fig, out, "table1_energy.png")


FIGURES: dict[str, Figure] = {
    "fig10": Figure("kurazume", fig10, "Height regulation by convergent calculation"),
    "fig11": Figure("kurazume", fig11, "Knee joint angle"),
    "fig12": Figure("kurazume", fig12, "ZMP trajectory before and after convergent calculation"),
    "fig13": Figure("kurazume", fig13, "Total power consumption"),
    "fig14": Figure("kurazume", fig14, "Comparison of Knee Stretch Index"),
    "fig15": Figure("kurazume", fig15, "Comparison of Knee Torque Index"),
    "fig16": Figure("kurazume", fig16, "Torque at knee joint of right leg"),
    "table1": Figure("kurazume", table1, "Energy consumption in one walking cycle"),
}
