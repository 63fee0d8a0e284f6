"""Does it walk?  A plan's exported servo table played open-loop in the physics engine.

:func:`check_in_physics` is the one function behind ``gait-designer simulate``,
``gait-designer plan --simulate``, the designer's Export tab and its Simulate
button.  It simulates what would be *uploaded*, not the ideal plan:

1. the commanded table of ``gait-designer export`` — plan angles plus the
   servo-compliance feed-forward Δq (``compensation``), PCHIP-resampled at
   ``rate_hz`` (:func:`app.joint_table.commanded_table`);
2. quantised as the servos receive it: every column with a servo entry
   encoded to the servo's units (clipped to their range) and decoded back to
   angles; joints without a servo entry keep the resampled angle
   (:func:`app.export.uploaded_table`);
3. played by :func:`robots.simulation.simulate` at the table's own rate
   (zero-order hold, as a servo bus does), starting from the plan's first
   waist pose and joint angles, its COP compared with the plan's ZMP.
"""
from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from gait_designer.app.export import uploaded_table
from gait_designer.app.joint_table import JointTable, commanded_table, compensation_record, servo_columns
from gait_designer.planners import GaitPlan
from gait_designer.robots import Robot
from gait_designer.robots.simulation import SimResult, simulate

FULL_WALK_RATIO = 0.9      # distance walked / planned of a walk that does all its plan asks
FULL_WALK_COP_RMS = 0.035  # [m] ... with its contact COP this near the planned ZMP (rms)


def walks_fully(result: SimResult) -> bool:
    """Whether a simulated walk did what its plan asks: it did not fall, covered ``FULL_WALK_RATIO`` of the
    planned distance and kept its centre of pressure within ``FULL_WALK_COP_RMS`` rms of the planned ZMP — the
    bar of a default plan (tests/test_simulation.py) and of ``scripts/physics_defaults.py``, above ``walked``'s
    80 % of the distance."""
    return bool(result.walked and (result.distance_ratio or 0.0) >= FULL_WALK_RATIO
                and result.cop_zmp_rms is not None and result.cop_zmp_rms < FULL_WALK_COP_RMS)

_TIME_IN_PARENS = re.compile(r" \((-?\d+(?:\.\d+)?) s\)")


@dataclass(frozen=True)
class PhysicsCheck:
    """The outcome of :func:`check_in_physics`.

    ``table`` the commanded table that would be uploaded (quantised, [deg]);
    ``result`` the simulation; ``compensation`` whether the table carries the
    servo-compliance feed-forward; ``rate_hz`` the table's frame rate;
    ``compensation_record`` the plan file's ``compliance_compensation`` record
    (:func:`app.joint_table.compensation_record`).
    """

    table: JointTable
    result: SimResult
    compensation: bool
    rate_hz: float
    compensation_record: dict[str, Any] = field(default_factory=dict)

    @property
    def walked(self) -> bool:
        return bool(self.result.walked)

    @property
    def fell(self) -> bool:
        return bool(self.result.fell)

    def cause_text(self) -> str:
        """The first cause of the fall, times as "at 1.52 s" ('' when it did not fall)."""
        cause = self.result.fall_cause or ""
        return _TIME_IN_PARENS.sub(r" at \1 s", cause)

    def verdict_text(self) -> str:
        """``walks in simulation``, ``falls at 2.31 s (tips over the front edge of the left sole at 2.12 s)``,
        or ``stays up but covers only 42 % of the planned distance (0.051 m of 0.120 m)``."""
        r = self.result
        if r.fell:
            at = f"falls at {r.fell_at_s:.2f} s" if r.fell_at_s is not None else "falls"
            cause = self.cause_text()
            return f"{at} ({cause})" if cause else at
        if r.walked:
            return "walks in simulation"
        ratio = r.distance_ratio if r.distance_ratio is not None else 0.0
        return (f"stays up but covers only {100 * ratio:.0f} % of the planned distance "
                f"({r.distance:.3f} m of {r.planned_distance:.3f} m)")

    def to_json(self) -> dict:
        """The plan file's ``sim`` block: :meth:`SimResult.to_json` with this check's
        ``compliance_compensation`` and ``rate_hz``, plus ``verdict`` (the words of :meth:`verdict_text`)."""
        doc = dict(self.result.to_json())
        doc["compliance_compensation"] = bool(self.compensation)
        doc["rate_hz"] = float(self.rate_hz)
        doc["verdict"] = self.verdict_text()
        return doc


def check_in_physics(robot: Robot, plan: GaitPlan, *, rate_hz: float = 50.0, compensation: bool = True,
                     settle_s: float = 1.0) -> PhysicsCheck:
    """Simulate the servo table ``gait-designer export`` would write for ``plan`` (see the module docstring).

    ``rate_hz`` [Hz] the table's frame rate; ``compensation`` the
    servo-compliance feed-forward; ``settle_s`` [s] how long the first frame
    is held on the floor before the table plays.  Raises
    :class:`~app.errors.ExportError` for a bad rate or a plan the table
    cannot be made of.
    """
    commanded = commanded_table(robot, plan, rate_hz, compensation=compensation)
    table = uploaded_table(commanded, servo_columns(robot, commanded.joint_names))
    t_plan = np.asarray(plan.t, dtype=float)
    at = np.minimum(t_plan[0] + table.t, t_plan[-1])
    zmp_plan = np.asarray(plan.zmp, dtype=float)
    zmp = np.stack([np.interp(at, t_plan, zmp_plan[:, 0]), np.interp(at, t_plan, zmp_plan[:, 1])], axis=1)
    result = simulate(robot, table.t, np.radians(table.deg), np.asarray(plan.base[0], dtype=float),
                      settle_s=settle_s, q0=np.asarray(plan.q[0], dtype=float),
                      base_plan=np.asarray(plan.base, dtype=float), zmp=zmp,
                      compliance_compensation=compensation)
    record = compensation_record(robot, compensation)
    return PhysicsCheck(table=table, result=result, compensation=compensation, rate_hz=table.rate_hz,
                        compensation_record=record)
