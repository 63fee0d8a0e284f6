"""Plan metrics and warnings in words, as the markdown the panel shows (no GUI here).

The metric keys are the ``gait-plan/1`` file's (CONTRACT); a plan without a
metric simply leaves its row out.
"""
from __future__ import annotations

import math
from typing import Any

from gait_designer.planners import GaitPlan
from gait_designer.planners.kurazume.table1 import actuator_model_note, paper_energy_cycle
from gait_designer.robots import Robot

#: (metric key, label, unit shown, factor from the stored SI value, digits)
METRICS: tuple[tuple[str, str, str, float, int], ...] = (
    ("electrical_energy_cycle_J", "Actuator energy per cycle (Kurazume Table I's quantity)", "J", 1.0, 1),
    ("electrical_energy_J", "Actuator energy (electrical, with Joule heat), whole walk", "J", 1.0, 1),
    ("energy_cycle_J", "Mechanical work per cycle (2 steps)", "J", 1.0, 2),
    ("energy_J", "Mechanical work (∫ abs(τ·q̇) dt), whole walk", "J", 1.0, 2),
    ("zmp_error_rms_m", "ZMP error, RMS", "mm", 1000.0, 2),
    ("zmp_error_max_m", "ZMP error, max", "mm", 1000.0, 2),
    ("zmp_margin_min_m", "Support margin, min", "mm", 1000.0, 1),
    ("knee_angle_max_deg", "Support knee, max angle", "°", 1.0, 1),
    ("ksi_mean", "KSI, mean", "", 1.0, 3),
    ("kti_mean", "KTI, mean", "", 1.0, 3),
    ("knee_torque_rms_Nm", "Knee torque, RMS", "N·m", 1.0, 3),
    ("waist_height_range_m", "Waist height range", "mm", 1000.0, 1),
    ("joint_speed_max_rad_s", "Fastest joint", "rad/s", 1.0, 2),
    ("iterations_run", "Iterations run", "", 1.0, 0),
    ("converged", "Converged", "", 1.0, 0),
    ("plan_time_s", "Plan time", "ms", 1000.0, 0),
)


def format_value(value: Any, factor: float = 1.0, digits: int = 2) -> str:
    """A metric value for a table cell: numbers rounded, booleans as yes/no, missing as —."""
    if value is None:
        return "—"
    if isinstance(value, bool):
        return "yes" if value else "no"
    try:
        v = float(value) * factor
    except (TypeError, ValueError):
        return str(value)
    if not math.isfinite(v):
        return "—"
    return f"{v:.{digits}f}"


def metrics_markdown(plan: GaitPlan, robot: Robot | None = None) -> str:
    """A markdown table of the plan's metrics."""
    m = plan.metrics
    rows = ["| metric | value |", "|---|---:|"]
    for key, label, unit, factor, digits in METRICS:
        if key in m:
            unit_txt = f" {unit}" if unit else ""
            rows.append(f"| {label} | {format_value(m[key], factor, digits)}{unit_txt} |")
    paper = paper_energy_cycle(plan.robot, plan.planner)
    if paper is not None:                # beside ours, at the paper's settings (4 s cycle, 100 iterations)
        at = next((i + 1 for i, r in enumerate(rows) if r.startswith(f"| {METRICS[0][1]} |")), len(rows))
        rows.insert(at, "| … Kurazume Table I at the paper's settings (HOAP-1's own motors) | "
                        f"{paper:.1f} J |")
    head = f"**{plan.planner}** on **{plan.robot}** · {plan.n} frames · {plan.duration:.2f} s"
    if robot is not None:
        limits = [v for v in robot.velocity_limits if math.isfinite(v)]
        if limits:
            head += f" · servo speed limit {min(limits):.1f} rad/s"
    foot = f"\n\nActuator energy from {actuator_model_note(robot)}." if robot is not None and paper is not None else ""
    return head + "\n\n" + "\n".join(rows) + foot


def warnings_markdown(plan: GaitPlan) -> str:
    """The plan's warnings as a list (every limit it breaks, in words), or a line saying there are none."""
    warnings = list(plan.warnings)
    if not warnings:
        return ("**No limit is broken**: the ZMP stays in the support polygon and every joint within its range "
                "and speed.")
    lines = [f"**This plan breaks {len(warnings)} limit{'s' if len(warnings) > 1 else ''}** "
             "(red in the 3D view):"]
    lines += [f"- {w}" for w in warnings[:12]]
    if len(warnings) > 12:
        lines.append(f"- … and {len(warnings) - 12} more")
    return "\n".join(lines)


def status_markdown(plan: GaitPlan, *, final: bool) -> str:
    """One short status line for the Gait tab."""
    m = plan.metrics
    bits = []
    if "zmp_error_max_m" in m:
        bits.append(f"ZMP error ≤ {format_value(m['zmp_error_max_m'], 1000.0, 1)} mm")
    if "zmp_margin_min_m" in m:
        bits.append(f"margin {format_value(m['zmp_margin_min_m'], 1000.0, 1)} mm")
    if "plan_time_s" in m:
        bits.append(f"planned in {format_value(m['plan_time_s'], 1000.0, 0)} ms")
    state = "**Plan ready**" if final else "**First result**, refining…"
    n_warn = len(plan.warnings)
    warn = f" · **{n_warn} limit warning{'s' if n_warn != 1 else ''}** (Metrics tab)" if n_warn else ""
    return f"{state}: " + ", ".join(bits) + warn if bits else state + warn


def compare_markdown(plan: GaitPlan | None, pinned: GaitPlan | None) -> str:
    """Side-by-side metrics of the current and the pinned plan, with the difference."""
    if pinned is None:
        return "*Nothing pinned.*"
    if plan is None:
        return "*No current plan.*"
    a, b = plan.metrics, pinned.metrics
    rows = [f"Pinned: **{pinned.planner}** on **{pinned.robot}** · current: **{plan.planner}** on **{plan.robot}**", "",
            "| metric | current | pinned | Δ |", "|---|---:|---:|---:|"]
    for key, label, unit, factor, digits in METRICS:
        if key == "plan_time_s" or (key not in a and key not in b):
            continue
        va, vb = a.get(key), b.get(key)
        diff = "—"
        if isinstance(va, (int, float)) and isinstance(vb, (int, float)) and not isinstance(va, bool) \
                and not isinstance(vb, bool):
            diff = format_value(float(va) - float(vb), factor, digits)
        unit_txt = f" [{unit}]" if unit else ""
        rows.append(f"| {label}{unit_txt} | {format_value(va, factor, digits)} | {format_value(vb, factor, digits)} "
                    f"| {diff} |")
        if key == "electrical_energy_cycle_J":
            rows += _paper_row(plan, pinned)
    return "\n".join(rows)


def _paper_row(plan: GaitPlan, pinned: GaitPlan) -> list[str]:
    """Table I's figures for the two plans (none when the paper gives neither), with their ratio as Table I's."""
    pa, pb = paper_energy_cycle(plan.robot, plan.planner), paper_energy_cycle(pinned.robot, pinned.planner)
    if pa is None and pb is None:
        return []
    ratio = f"× {pa / pb:.2f}" if pa is not None and pb is not None else "—"
    return [f"| … the paper's (Kurazume Table I, HOAP-1) [J] | {format_value(pa, 1.0, 1)} | "
            f"{format_value(pb, 1.0, 1)} | {ratio} |"]
