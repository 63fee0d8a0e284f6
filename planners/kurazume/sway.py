"""Planner ``sway``: Kurazume Sec. II, the "conventional" bent-knee walk at constant waist height.

1. Footsteps (:mod:`planners.common.footsteps`) and the sway compensation
   trajectory of the single-mass model (:mod:`planners.kurazume.sway_compensation`,
   Eqs. 1–6): the reference ZMP on the lines joining the sole centres and the
   COG at the constant height ``com_height``.
2. The convergent calculation on the multi-mass model
   (:mod:`planners.kurazume.convergent`, Eqs. 7–16) rectifies the COG until the
   multi-body ZMP follows the reference.

The default step period is the size-scaled one, or the shortest slower one at
which the default walk's reference ZMP stays inside the soles (a tall robot with
narrow soles: :func:`planners.kurazume.sway_compensation.sole_keeping_period`);
the default sway width is the one that keeps the steady-walking ZMP nearest
the sole centres for the robot's tread at the walk's own step period, COG
height and double-support ratio — it follows them wherever it is not set
(:func:`planners.kurazume.sway_compensation.natural_sway_width`,
``Param.follows``).
"""
from __future__ import annotations

import functools
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from gait_designer.planners.common import derived_cache
from gait_designer.planners.common.context import PlanContext
from gait_designer.planners.common.default_search import period_candidates
from gait_designer.planners.common.footsteps import Footsteps, footsteps_from_params
from gait_designer.planners.common.gait import Motion
from gait_designer.planners.common.params import SHARED, Param, scaled, shared, size_factor
from gait_designer.planners.common.planner import Planner
from gait_designer.planners.common.robot_cache import per_robot_model
from gait_designer.planners.common.support_polygon import support_margin
from gait_designer.planners.kurazume.convergent import (
    ConvergenceResult,
    WalkState,
    base_rotations,
    converge,
    solve_motion,
)
from gait_designer.planners.kurazume.sway_compensation import (
    SwayTrajectory,
    natural_sway_width,
    sole_keeping_period,
    sway_compensation,
)
from gait_designer.robots import Robot
from gait_designer.robots.stand import stand_com_height

REFERENCE_TOLERANCE = 1e-4   # [m] a reference ZMP farther than this outside the support polygon is reported


DEFAULT_MARGIN = 0.004   # [m] a default plan's reference ZMP stays this far inside the soles (3 mm + the legs')
PERIOD_SEARCH_SPAN = 2.5  # [ratio] the default step period is searched up to this times the size-scaled one


@per_robot_model
def _default_step_period(robot: Robot) -> float:
    """The shortest step period [s], from the size-scaled default up, whose default walk keeps the ZMP in the soles.

    The size-scaled default (:func:`~planners.common.params.scaled`) suits the
    shipped robots; a tall robot with narrow soles needs a slower step for its
    start and stop (:func:`~planners.kurazume.sway_compensation.sole_keeping_period`).
    Searched on every other slider step; the scaled default when none fits.
    """
    period = scaled(SHARED["step_period"], size_factor(robot))
    found = sole_keeping_period(np.array(period_candidates(period, span=PERIOD_SEARCH_SPAN)),
                                **_default_walk(robot), margin=DEFAULT_MARGIN)
    return float(period.default) if found is None else found


def _default_walk(robot: Robot) -> dict[str, Any]:
    """The default walk's settings :func:`~planners.kurazume.sway_compensation.sole_keeping_period` tries periods
    of: the robot's standing COG height, tread and soles, the size-scaled step length, the declared steps and
    double-support ratio."""
    return dict(com_height=stand_com_height(robot), step_length=float(scaled(SHARED["step_length"],
                                                                             size_factor(robot)).default),
                double_support_ratio=float(SHARED["double_support_ratio"].default), tread=robot.tread,
                sole=(robot.sole_length, robot.sole_width), n_steps=int(SHARED["n_steps"].default))


@per_robot_model
def _shortest_step_period(robot: Robot) -> float:
    """The shortest step period [s] on the slider's grid at which the robot's default walk keeps its reference ZMP
    inside the soles: from the default step period down, while it does.  Quicker steps need more lateral ZMP
    travel at the start and the stop than the soles give whatever the sway width (Eqs. 1–6 fix the COG's motion
    normal to each ZMP line): on Mk.3, 0.3 s per step leaves them by 33 mm.  The lower end of ``step_period``'s
    range; the scaled one where even the default does not keep them."""
    kept = derived_cache.load("range", "step_period", robot)      # found by an earlier process on this robot
    if kept is not None and isinstance(kept.get("min"), (int, float)):
        return float(kept["min"])
    p = scaled(SHARED["step_period"], size_factor(robot))
    step, low = float(p.step), float(p.min)
    walk = _default_walk(robot)
    keeps = lambda period: sole_keeping_period(np.array([period]), **walk, margin=0.0) is not None  # noqa: E731
    best = _default_step_period(robot)
    if keeps(best):
        while best - step >= low - 1e-9 and keeps(round(best - step, 9)):
            best = round(best - step, 9)
    else:
        best = low
    derived_cache.store("range", "step_period", robot, {"min": best})
    return best


@per_robot_model
def _default_sway_width(robot: Robot) -> float:
    """The natural sway width [m] at the declared defaults: the robot's tread, its standing COG height (as the
    slider shows it) and its default step period — what a plan with nothing set takes unless its robot.toml
    sets one of those (then :func:`_following_sway_width` of the values it sets)."""
    return _following_sway_width(robot, {"com_height": SHARED["com_height"].default_for(robot),
                                         "step_period": _default_step_period(robot),
                                         "double_support_ratio": SHARED["double_support_ratio"].default})


@functools.lru_cache(maxsize=256)
def _natural_width(com_height: float, step_period: float, double_support_ratio: float, tread: float) -> float:
    return natural_sway_width(com_height=com_height, step_period=step_period,
                              double_support_ratio=double_support_ratio, tread=tread)


def _following_sway_width(robot: Robot, values: Mapping[str, Any]) -> float:
    """The natural sway width [m] for the robot's tread at the walk's own step period, COG height and
    double-support ratio: the default moves with those sliders."""
    return _natural_width(float(values["com_height"]), float(values["step_period"]),
                          float(values["double_support_ratio"]), float(robot.tread))


STEP_PERIOD = shared("step_period", robot_default=_default_step_period, robot_min=_shortest_step_period,
                     help="duration of one step (half a walking cycle); default: the shortest (from the size-scaled "
                          "one up) at which the default walk keeps the reference ZMP inside the soles; range: from "
                          "the shortest at which it still keeps it inside them")
SWAY_WIDTH = shared("sway_width", robot_default=_default_sway_width,
                    follows=("com_height", "step_period", "double_support_ratio"),
                    follow_default=_following_sway_width,
                    help="peak-to-peak lateral sway of the centre of gravity (Kurazume Sec. II); default: the width "
                         "that keeps the ZMP nearest the sole centres at the walk's step period, COG height and "
                         "double-support ratio (it follows them until set)")

CONVERGENCE_PARAMS: tuple[Param, ...] = (
    Param("iterations", "Iterations", 20, 0, 300, 1, "",
          "rounds of the convergent calculation on the multi-mass model (Kurazume Sec. II-B); 0 = single-mass only",
          integer=True),
    Param("smoothness", "Smoothness", 1e-3, 0.0, 1.0, 1e-4, "",
          "k of Eq. 15: weight of the refined COG's second difference against the ZMP error"),
    Param("tolerance", "Tolerance", 1e-5, 1e-7, 1e-2, 1e-6, "m",
          "stop when the largest COG rectification is below this"),
)

WALK_PARAMS: tuple[Param, ...] = (
    shared("n_steps"), shared("step_length"), STEP_PERIOD, SWAY_WIDTH, shared("com_height"),
    shared("double_support_ratio"), shared("swing_height"), shared("turn"), shared("dt"),
)


@dataclass
class KurazumeStart:
    """Steps 1–3 of the summary: footsteps, the sway compensation trajectory, the first multi-body motion."""

    footsteps: Footsteps
    sway: SwayTrajectory
    base_rot: np.ndarray
    state: WalkState


def start_walk(robot: Robot, params: dict[str, Any]) -> KurazumeStart:
    """Footsteps, the single-mass trajectory (Eqs. 1–6) and its first IK and multi-body ZMP."""
    fs = footsteps_from_params(params, robot.tread)
    tr = sway_compensation(fs, com_height=float(params["com_height"]), sway_width=float(params["sway_width"]),
                           sole=(robot.sole_length, robot.sole_width))
    rot = base_rotations(tr.heading)
    state = solve_motion(robot, tr.cog, fs.feet, rot, fs.dt)
    return KurazumeStart(fs, tr, rot, state)


def reference_excursion(robot: Robot, fs: Footsteps, zmp_ref: np.ndarray, com_height: float
                        ) -> tuple[float, float, float] | None:
    """Where a reference ZMP ``zmp_ref (N,2)`` leaves the support polygon farthest, if by more than
    ``REFERENCE_TOLERANCE``: (distance outside [m], time [s], the natural sway width for ``com_height`` [m])."""
    margin = support_margin(zmp_ref, fs.feet, fs.support, robot.sole_length, robot.sole_width)
    if margin.min() >= -REFERENCE_TOLERANCE:
        return None
    i = int(np.argmin(margin))
    hint = natural_sway_width(com_height=float(com_height), step_period=fs.step_period,
                              double_support_ratio=fs.double_support_ratio, tread=fs.tread)
    return float(-margin[i]), float(fs.t[i]), hint


def reference_warnings(robot: Robot, start: KurazumeStart, params: dict[str, Any]) -> list[str]:
    """A hint when the single-mass reference ZMP itself leaves the support polygon."""
    out = reference_excursion(robot, start.footsteps, start.sway.zmp, float(params["com_height"]))
    if out is None:
        return []
    depth, t, hint = out
    return [f"the reference ZMP of the sway compensation trajectory leaves the support polygon by "
            f"{depth * 1000:.1f} mm at t={t:.2f} s: sway_width={float(params['sway_width']):.3f} m does not "
            f"suit this step period and COG height; sway_width≈{hint:.3f} m keeps the ZMP nearest the sole centres"]


def divergence_warnings(res: ConvergenceResult) -> list[str]:
    """Words for a convergent calculation that had to stop because an iterate diverged."""
    if not res.diverged:
        return []
    return [f"the convergent calculation diverged after {res.iterations_run} iterations and kept the last good "
            f"iterate (max ZMP error {res.history[-1] * 1000:.1f} mm); lower step_length or com_height, or "
            f"lengthen step_period"]


def motion_of(start: KurazumeStart, state: WalkState, *, result: ConvergenceResult | None = None,
              warnings: list[str] | None = None, series: dict[str, np.ndarray] | None = None,
              info: dict[str, Any] | None = None) -> Motion:
    """The :class:`Motion` of a walk state (with the single-mass start kept as plot series)."""
    fs, tr = start.footsteps, start.sway
    s = {
        "zmp_initial_x": start.state.zmp[:, 0], "zmp_initial_y": start.state.zmp[:, 1],
        "waist_height_initial": start.state.base[:, 2], "cog_target_height": state.target[:, 2],
    }
    if series:
        s.update(series)
    inf: dict[str, Any] = {
        "cycle_s": list(fs.cycle()), "periodic_speed_m_s": tr.periodic_speed * fs.step_length,
        "single_support_s": fs.single_time, "double_support_s": fs.double_time,
        "start_s": fs.start_duration, "stop_s": fs.stop_duration,
    }
    if result is not None:
        inf["rectification_max_m"] = result.rectifications
    if info:
        inf.update(info)
    return Motion(
        dt=fs.dt, base=state.base.copy(), q=state.q.copy(), feet={k: v.copy() for k, v in fs.feet.items()},
        support=fs.support.copy(), zmp_ref=tr.zmp.copy(), footsteps=list(fs.footsteps), series=s, info=inf,
        warnings=list(warnings or []), history=list(result.history) if result else [],
        iterations_run=result.iterations_run if result else 0, converged=result.converged if result else None,
    )


def run(robot: Robot, params: dict[str, Any], ctx: PlanContext) -> Motion:
    """Plan the bent-knee walk: sway compensation trajectory plus the convergent calculation."""
    start = start_walk(robot, params)
    ctx.report(0.0, "sway compensation trajectory", iteration=0,
               zmp_error=float(np.abs(start.sway.zmp - start.state.zmp).max()), motion=motion_of(start, start.state))
    res = converge(robot, start.state, start.sway.zmp, start.footsteps.feet, start.base_rot, start.footsteps.dt,
                   iterations=int(params["iterations"]), smoothness=float(params["smoothness"]),
                   tolerance=float(params["tolerance"]), ctx=ctx,
                   make_motion=lambda st: motion_of(start, st))
    warnings = reference_warnings(robot, start, params)
    warnings += divergence_warnings(res)
    if int(params["iterations"]) > 0 and not res.converged and not res.diverged:
        warnings.append(f"the convergent calculation stopped after {res.iterations_run} iterations with a COG "
                        f"rectification of {res.rectifications[-1] * 1000:.3f} mm, above the tolerance "
                        f"{float(params['tolerance']) * 1000:.3f} mm; raise iterations")
    return motion_of(start, res.state, result=res, warnings=warnings)


PLANNER = Planner(
    name="sway",
    summary="Kurazume: sway compensation trajectory (single mass, constant waist height) refined by the "
            "convergent calculation on the multi-mass model — the conventional bent-knee walk",
    params=WALK_PARAMS + CONVERGENCE_PARAMS,
    run=run,
)
