"""The Furuta planners' defaults on any robot: candidate settings, the paper's first.

The search and its criterion: :mod:`planners.common.default_search`.

Strategies I–IV were designed on the ESYS robots (a 0.2 m COG, light legs,
soles as long as a third of the leg).  Their paper settings, size-scaled
(:func:`planners.common.params.size_factor`: lengths by k, periods by √k,
rates by 1/√k), plan cleanly on the shipped robots; on a full-size
humanoid the multi-body ZMP leaves the soles at some of them.  Each function
here lists, in order of preference, the settings tried until one plans
cleanly; the search itself and its criterion are in
:mod:`planners.common.default_search`.

* ``vip`` (strategy I): the step period from the scaled one up (a slower
  step needs less of the lateral swing the soles cannot carry), and at each
  period the virtual lateral length ratio 1.7 (Fig. 20's 0–20 mm inwards on
  Mk.3), then 1.35 and 1 (the ZMP nearer the ankle, for narrow soles).
* ``final-states`` (II): Table 2's lateral final states (12.5°, 109°/s,
  scaled) at the scaled period; then, period by period, the robot's own
  lateral pendulum's (Eq. 25 with its α and q_m: mid-step lean
  ``q_m (1 − 1/cosh(αT/2))`` at rest, exchange rate ``q_m α tanh(αT/2)``)
  — on Mk.3 at 0.6 s these are 15.1° and 134°/s, Table 2's 12.5° and
  109°/s times 1.2 — with the 34 mm row, then the 11 mm row, then the
  11 mm row with the lean 0.5° and 1° more (the rate scaled with it).  The walk starts and stops
  holding that lean at rest, where the ZMP lies under the centre of mass:
  ``b (q_m − lean) / (M g)`` inwards of the ankle, 27 mm of Unitree G1's
  28 mm half-sole at its natural 10° (1.3 s); 10.5° keeps it inside.
* ``double-support`` (III): the period from the scaled one up, and at each
  the 34 mm row, then the 11 mm row, each with the double-support ratio
  0.25, 0.16, 0.1 (on TALOS a long double support leaves the ZMP at the toe
  as the foot lifts: 11 mm row at 1.0 s −1.8 mm at 0.25, +16.9 mm at 0.16).
* ``multiphase`` (IV): the period from the scaled one up, the step length
  scaled, then ¾, ½ and ⅜ of it, at each period.
"""
from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from typing import TYPE_CHECKING

from gait_designer.planners.common.default_search import Candidate, period_candidates, scaled_param
from gait_designer.planners.common.params import Param
from gait_designer.planners.furuta import lateral_pendulum as la
from gait_designer.planners.furuta.twin import needs_twin, twin

if TYPE_CHECKING:
    from gait_designer.robots import Robot

LATERAL_RATIOS = (1.7, 1.35, 1.0)          # vip's virtual lateral length ratios, in order of preference
STEADY_ROWS = ("34mm", "11mm")             # Table 3's rows, in order of preference
HOLD_LEANS = (0.5, 1.0)                    # [deg] final-states: the natural lean raised by these (narrow soles)
DOUBLE_SUPPORT_RATIOS = (0.25, 0.16, 0.1)  # double-support's ratios, in order of preference
STEP_FRACTIONS = (1.0, 0.75, 0.5, 0.375)   # multiphase: fractions of the scaled step length tried


def _periods(robot: Robot, specs: Sequence[Param]) -> list[float]:
    return period_candidates(scaled_param(specs, "step_period", robot))


def vip_candidates(robot: Robot, specs: Sequence[Param]) -> Iterator[Candidate]:
    """Strategy I's settings to try on ``robot`` (module docstring)."""
    for period in _periods(robot, specs):
        for ratio in LATERAL_RATIOS:
            yield {"step_period": period, "lateral_length_ratio": ratio}


def natural_lateral_states(robot: Robot, period: float) -> tuple[float, float]:
    """The robot's own lateral pendulum's mid-step lean [deg] and exchange rate [deg/s] at step period ``period`` [s].

    Eq. 25 with the robot's α and q_m (:func:`planners.furuta.lateral_pendulum.lateral_model`, legs parallel as in
    Eqs. 31–32): lean ``q_m (1 − 1/cosh(αT/2))``, rate ``q_m α tanh(αT/2)``; rounded to the sliders' steps.
    """
    model = twin(robot).robot if needs_twin(robot) else robot
    lat = la.lateral_model(model, "left", la.KAPPA_EQ31)
    lean = lat.q_m * (1.0 - 1.0 / math.cosh(lat.alpha * period / 2))
    rate = la.exchange_rate(lat.q_m, lat.alpha, period)
    return round(math.degrees(lean) * 2) / 2, float(round(math.degrees(rate)))


def final_states_candidates(robot: Robot, specs: Sequence[Param]) -> Iterator[Candidate]:
    """Strategy II's settings to try on ``robot`` (module docstring)."""
    periods = _periods(robot, specs)
    yield {"step_period": periods[0], "final_state": STEADY_ROWS[0],
           "lateral_lean": float(scaled_param(specs, "lateral_lean", robot).default),
           "lateral_rate": float(scaled_param(specs, "lateral_rate", robot).default)}
    for period in periods:
        lean, rate = natural_lateral_states(robot, period)
        for row in STEADY_ROWS:
            yield {"step_period": period, "final_state": row, "lateral_lean": lean, "lateral_rate": rate}
        for more in HOLD_LEANS:     # the same roll, scaled: the exchange rate grows with the lean
            yield {"step_period": period, "final_state": STEADY_ROWS[-1], "lateral_lean": lean + more,
                   "lateral_rate": float(round(rate * (lean + more) / lean))}


def double_support_candidates(robot: Robot, specs: Sequence[Param]) -> Iterator[Candidate]:
    """Strategy III's settings to try on ``robot`` (module docstring)."""
    for period in _periods(robot, specs):
        for row in STEADY_ROWS:
            for ratio in DOUBLE_SUPPORT_RATIOS:
                yield {"step_period": period, "final_state": row, "double_support_ratio": ratio}


def multiphase_candidates(robot: Robot, specs: Sequence[Param]) -> Iterator[Candidate]:
    """Strategy IV's settings to try on ``robot`` (module docstring)."""
    length = scaled_param(specs, "step_length", robot)
    lo, step = float(length.min or 0.0), float(length.step or 0.001)
    for period in _periods(robot, specs):
        for fraction in STEP_FRACTIONS:
            value = max(lo, round(round(float(length.default) * fraction / step) * step, 9))
            yield {"step_period": period, "step_length": value}
