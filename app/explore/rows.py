"""One design of a sweep or a search, planned (and on request simulated) into one table row.

A row holds, in this order: ``index`` (the point's place in the sweep),
every parameter of the plan (defaults filled in, so a row is a whole
design), every metric of the plan file (``gait-plan/1`` ``metrics``),
``warnings`` (how many the plan has) and ``error`` (null, or the planner's
message when the design cannot be planned: the row is kept, with no
metrics); with ``simulate``, the physics check's verdict as ``sim_*``
columns (:data:`SIM_COLUMNS`).  Values are plain numbers, strings, booleans
or None, so a row pickles to a worker and back and writes to CSV or Parquet.
"""
from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from gait_designer.app.errors import describe_error
from gait_designer.app.explore.robot_bundle import RobotSource, robot_of

#: the plan file's metrics, in the CONTRACT's order; a plan's further numeric metrics follow, sorted
METRIC_COLUMNS = (
    "zmp_error_rms_m", "zmp_error_max_m", "zmp_margin_min_m", "ksi_mean", "kti_mean", "knee_angle_max_deg",
    "knee_torque_rms_Nm", "energy_J", "energy_cycle_J", "electrical_energy_J", "electrical_energy_cycle_J",
    "stall_torque_ratio_max", "waist_height_range_m", "joint_speed_max_rad_s", "sole_error_max_m",
    "iterations_run", "converged", "plan_time_s",
)
#: the physics check's verdict (the plan file's ``sim`` block), as row columns
SIM_COLUMNS = ("sim_walked", "sim_fell_at_s", "sim_fall_cause", "sim_distance_ratio", "sim_torso_tilt_max_deg",
               "sim_cop_zmp_rms_m", "sim_cop_zmp_max_m", "sim_foot_slip_max_m", "sim_peak_torque_ratio_max")
#: metrics that are larger-is-better (the rest: smaller is better), for the GUI's colour scale
HIGHER_IS_BETTER = frozenset({"zmp_margin_min_m", "ksi_mean", "knee_angle_max_deg", "sim_distance_ratio"})


@dataclass(frozen=True)
class Design:
    """What one row plans: ``robot`` (:class:`RobotSource`), ``planner``, ``values`` (the parameters set),
    ``index`` (its place in the sweep) and, with ``simulate``, the physics check at ``rate_hz`` [Hz]."""

    index: int
    robot: RobotSource
    planner: str
    values: Mapping[str, Any] = field(default_factory=dict)
    simulate: bool = False
    rate_hz: float = 50.0
    compensation: bool = True


def design_row(design: Design) -> dict[str, Any]:
    """Plan ``design`` (and simulate it when asked) and return its row; a failure is a row with ``error``."""
    from gait_designer.planners import plan

    values: dict[str, Any] = dict(design.values)
    try:
        robot = robot_of(design.robot)
        values = _with_defaults(robot, design.planner, values)
        result = plan(robot, design.planner, dict(design.values))
    except Exception as exc:  # a design that cannot be planned is a finding of the sweep, not a crash
        return error_row(design.index, values, exc)
    row = plan_row(design.index, result)
    if design.simulate:
        row.update(_sim_values(robot, result, design))
    return row


def _with_defaults(robot: Any, planner: str, values: dict[str, Any]) -> dict[str, Any]:
    """Every parameter of the design (defaults filled in), or ``values`` as given when they do not resolve."""
    from gait_designer.planners import get_planner
    from gait_designer.planners.common.params import resolve
    from gait_designer.planners.errors import PlannerError

    try:
        return dict(resolve(get_planner(planner).params, values, robot=robot, planner=planner))
    except PlannerError:
        return values


def plan_row(index: int, result: Any) -> dict[str, Any]:
    """The row of a finished plan (a :class:`~gait_designer.planners.GaitPlan`) at ``index``."""
    return {"index": index, **result.params, **metric_values(result.metrics), "warnings": len(result.warnings),
            "error": None}


def error_row(index: int, values: Mapping[str, Any], exc: BaseException | str) -> dict[str, Any]:
    """The row of a design that could not be planned: its values and the planner's message."""
    return {"index": index, **dict(values), "warnings": None,
            "error": exc if isinstance(exc, str) else describe_error(exc)}


def metric_values(metrics: Mapping[str, Any]) -> dict[str, Any]:
    """The plan's metrics as row values: the CONTRACT's first, then any other plain number, sorted by name."""
    out = {k: _plain(metrics.get(k)) for k in METRIC_COLUMNS}
    for key in sorted(set(metrics) - set(METRIC_COLUMNS)):
        value = _plain(metrics[key])
        if value is None or isinstance(value, (bool, int, float)):
            out[key] = value
    return out


def _sim_values(robot: Any, result: Any, design: Design) -> dict[str, Any]:
    from gait_designer.app.physics_check import check_in_physics

    try:
        check = check_in_physics(robot, result, rate_hz=design.rate_hz, compensation=design.compensation)
    except Exception as exc:  # the plan stands; its physics check could not run
        return {**dict.fromkeys(SIM_COLUMNS), "sim_fall_cause": f"not simulated: {describe_error(exc)}"}
    sim = check.to_json()
    peaks = [v for v in (sim.get("peak_torque_ratio") or {}).values() if v is not None]
    return {
        "sim_walked": bool(sim["walked"]), "sim_fell_at_s": sim["fell_at_s"], "sim_fall_cause": sim["fall_cause"],
        "sim_distance_ratio": sim["distance_ratio"], "sim_torso_tilt_max_deg": sim["torso_tilt_max_deg"],
        "sim_cop_zmp_rms_m": sim["cop_zmp_rms_m"], "sim_cop_zmp_max_m": sim["cop_zmp_max_m"],
        "sim_foot_slip_max_m": sim["foot_slip_max_m"], "sim_peak_torque_ratio_max": max(peaks) if peaks else None,
    }


def columns_of(rows: Sequence[Mapping[str, Any]], axes: Sequence[str] = ()) -> list[str]:
    """The table's columns: ``index``, the varied keys, then every other key in the order the rows give it
    (parameters, then metrics; every metric of :data:`METRIC_COLUMNS` even when no design could be planned), then
    ``warnings``, ``error`` and the simulation's; each once."""
    tail = ("warnings", "error", *SIM_COLUMNS)
    seen: dict[str, None] = {"index": None, **dict.fromkeys(axes)}
    for row in rows:
        for key in row:
            if key not in tail:
                seen.setdefault(key)
    for key in METRIC_COLUMNS:
        seen.setdefault(key)
    return [*seen, "warnings", "error", *(k for k in SIM_COLUMNS if any(k in r for r in rows))]


def _plain(value: Any) -> Any:
    """A JSON/CSV-safe scalar: numpy numbers to Python, NaN and infinities to None."""
    if value is None or isinstance(value, (bool, str)):
        return value
    if hasattr(value, "item"):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value if isinstance(value, (int, float, bool, str)) else None
