"""Planner ``straight``: Kurazume Secs. III–IV, straight-legged walking by up-and-down waist motion.

It starts from the conventional walk (:mod:`planners.kurazume.sway`: the sway
compensation trajectory at constant height) and runs the convergent
calculation (:func:`planners.kurazume.convergent.converge`) with the paper's
modified step 4 (Sec. IV).  Per sample, with the *support leg* the support
foot in single support and the foot nearer the reference ZMP in double support:

* **knee bent** — both knees below 180° less the height control's
  ``straight_deg`` (0.5° with ``knee_control="stretch"``, 2.5° with
  ``"margin"``, :mod:`planners.kurazume.height_control`) and in single
  support: ``e_g ← e_g + ΔP_min``.  ΔP_min is the best of the candidate
  COG moves ``probe_radius (cos φ t̂, sin φ ẑ)``, φ = 2πj/8, in
  the vertical plane of the walking direction (Fig. 6), or no move (so the
  search stops at the optimum, docs/planner-math.md §A4;
  :mod:`planners.kurazume.cog_probes`).  The index minimised is KSI (Eq. 17,
  with the reference ZMP) or KTI (Eq. 18) of the support leg solved again for
  the moved waist; a candidate beyond the leg's reach counts as the stretched
  leg of Eq. 21 (with ``"margin"`` it is ruled out).  ``probe="circle"`` evaluates every candidate (the paper's
  search); ``probe="linear"`` (the default) takes the index's gradient from
  two probes and picks the same candidate while the index is smooth over the
  circle (a test shows both reach the same walk).
* **knee straight** and ``|e_zmp| > e_th``: the waist is lowered by ``ΔH``.

Where the moves go (our reading, docs/planner-math.md §A4).  ΔP_min's
horizontal part does not persist: the reference ZMP fixes the horizontal COG
through Eq. 13, so Eq. 15 takes any horizontal move back in the next
iteration, and the two only fight.  The vertical parts (ΔP_min's ``sin φ``
and −ΔH) set the height.  In single support the height coordinate is the
support knee's flexion (:mod:`planners.kurazume.stance_knee`): the knee is a
square-root function of the hip–ankle distance at the stretched pose, so a
waist height set directly would make the knee, and with its mass the
multi-body ZMP, jump at every micrometre; the waist height instead follows
from the knee by Eq. 20.  Eq. 19's smoothness (``k = (height_smoothing /
Δt)⁴``, so that it spans about ``height_smoothing`` seconds at any Δt) acts on
that knee trajectory, and the knee is bounded by ``knee_acc_max`` (the
paper's bound on the knee's angular acceleration, at step 2).  Double
supports join the single supports' heights by the smoothest curve (the limit
of Eq. 19 where no rule acts).  The horizontal ZMP error is rectified by Eq. 15.

Step 2 (IK).  The legs are solved by ``robots.ik``.  The support knee of a
single support may stretch fully (Eq. 21's ``θ4 = π`` where the hip is beyond
the leg); a knee in double support keeps ``STANCE_KNEE_MIN_DEG`` and a
swinging knee ``SWING_KNEE_MIN_DEG`` of flexion
(:func:`planners.kurazume.waist_height.reach_heights`, spread smoothly).
After the IK the standing knees' acceleration is bounded again where the
reach limits moved them (:func:`planners.kurazume.waist_height.knee_bound_heights`).

Convergence (``Motion.converged``): the rectification (e_g; with ``"margin"``
also its vertical part) and the change of the waist height from one
iteration to the next are both below ``tolerance``.  ``Motion.info["knee_bound"]`` and the series
``knee_acceleration_rad_s2`` show the support knee's angular acceleration
against the bound and where the bound acted; ``info["knee_bound"]["zmp_shift_at_bound_m"]`` how far ΔH's
forced bend at the bound would move the multi-body ZMP (:mod:`planners.kurazume.knee_bound`: why the
converged knee stays under it).
"""
from __future__ import annotations

from collections.abc import Iterator, Sequence
from typing import Any

import numpy as np

from gait_designer.planners.common.context import PlanContext
from gait_designer.planners.common.default_search import LateSearch, scaled_param, searched, searched_defaults
from gait_designer.planners.common.gait import Motion
from gait_designer.planners.common.params import Param
from gait_designer.planners.common.planner import Planner
from gait_designer.planners.kurazume.convergent import ConvergenceResult, WalkState, converge, solve_motion
from gait_designer.planners.kurazume.height_control import KNEE_CONTROLS, HeightControl, height_control
from gait_designer.planners.kurazume.knee_bound import forced_bend_zmp_shift, support_knee_acceleration
from gait_designer.planners.kurazume.sway import (
    CONVERGENCE_PARAMS,
    WALK_PARAMS,
    KurazumeStart,
    divergence_warnings,
    motion_of,
    reference_warnings,
    start_walk,
)
from gait_designer.robots import Robot
from gait_designer.robots.indices import knee_angle_deg

REACH_WARN = 1e-4         # [m] a start farther than this from the legs' reach is reported

STRAIGHT_PARAMS: tuple[Param, ...] = (
    Param("delta_h", "ΔH", 0.001, 0.0, 0.02, 0.0005, "m",
          "lowering of the waist per iteration where the knee is straight and the ZMP error exceeds e_th (Sec. IV)",
          scale="length"),
    Param("e_th", "ZMP error threshold", 0.002, 0.0, 0.05, 0.0005, "m",
          "ZMP error above which a straight knee makes the waist go down (Sec. IV)", scale="length"),
    Param("knee_acc_max", "Knee acceleration limit", 500.0, 10.0, 5000.0, 10.0, "rad/s²",
          "largest angular acceleration of the stance knee (Sec. IV; the paper uses 500)", scale="accel"),
    Param("index", "Index", "ksi", choices=("ksi", "kti"),
          help="index minimised by the COG moves ΔP_min: Knee Stretch Index (Eq. 17) or Knee Torque Index (Eq. 18)"),
    Param("probe", "ΔP_min search", "linear", choices=("linear", "circle"),
          help="how ΔP_min is found on the circle of Fig. 6: every candidate solved (circle, the paper's search) "
               "or the index gradient from two probes (linear: 3 evaluations instead of 9, the same choice "
               "for a smooth index)"),
    searched(Param("knee_control", "Knee control", "stretch", choices=KNEE_CONTROLS,
                   help="the coordinate the height control moves: stretch — the support knee of each single "
                        "support, which stretches fully (Eq. 21); planned again with margin, and said so, where it "
                        "diverges; margin — the COG height through Eq. 19 as printed, the knee kept 2° from the "
                        "stretched pose"),
             LateSearch(lambda: _DEFAULTS), "stretch with the first smoothing span that plans cleanly, else margin"),
    Param("probe_radius", "Probe radius", 0.001, 0.0001, 0.01, 0.0001, "m",
          "radius of the circle of candidate COG moves around the current COG (Fig. 6)", scale="length"),
    searched(Param("height_smoothing", "Height smoothing", 0.1, 0.0, 1.0, 0.01, "s",
                   "time span of the smoothness term of Eq. 19: of the support knee's trajectory (knee_control "
                   "stretch) or of the waist-height changes (margin)", scale="time"),
             LateSearch(lambda: _DEFAULTS),
             "the size-scaled span, else the shortest of 1.5, 2 and 3 times it whose plan keeps the ZMP inside, "
             "the stretched knee first (knee_control)"),
)

SMOOTHING_FACTORS = (1.0, 1.5, 2.0, 3.0)   # height_smoothing candidates, times the size-scaled default


def smoothing_candidates(robot: Robot, specs: Sequence[Param]) -> Iterator[dict[str, float | str]]:
    """``knee_control`` and ``height_smoothing`` settings to try (:mod:`planners.common.default_search`): the
    stretched knee with the size-scaled span first, then with 1.5, 2 and 3 times it, then the 2° margin alike.

    On a robot four times the size of the shipped ones the margin's scaled 0.17 s lets the convergent
    calculation diverge (ZMP error 456 mm after 14 iterations); 0.25 s converges to 3.7 mm.  A candidate whose
    stretched knee diverges is planned with the margin (``info["fallback"]``) and ranks below every plan of its
    own setting."""
    p = scaled_param(specs, "height_smoothing", robot)
    step = float(p.step or 0.01)
    for mode in KNEE_CONTROLS:
        for factor in SMOOTHING_FACTORS:
            span = min(float(p.max or 1.0), round(round(float(p.default) * factor / step) * step, 9))
            yield {"knee_control": mode, "height_smoothing": span}


def _params() -> tuple[Param, ...]:
    """The walk, the convergent calculation (100 iterations by default, as the paper) and the height control."""
    conv = tuple(p if p.name != "iterations" else Param(
        "iterations", "Iterations", 100, 0, 300, 1, "",
        "rounds of the convergent calculation with the height control (the paper runs 100)", integer=True)
        for p in CONVERGENCE_PARAMS)
    return WALK_PARAMS + conv + STRAIGHT_PARAMS


def run(robot: Robot, params: dict[str, Any], ctx: PlanContext) -> Motion:
    """Plan the straight-legged walk (see the module docstring).  Where ``knee_control="stretch"`` diverges, the
    walk is planned again with ``"margin"`` and the plan says so."""
    start = start_walk(robot, params)
    mode = str(params["knee_control"])
    control, res = _height_converge(robot, start, params, ctx, mode)
    fallback: list[str] = []
    if res.diverged and mode == "stretch":
        fallback = [f"the stretched-knee height control diverged after {res.iterations_run} iterations (max ZMP "
                    f"error of the last good iterate {res.history[-1] * 1000:.1f} mm); planned with "
                    f"knee_control=margin instead (the "
                    f"support knee kept 2° from the stretched pose) — lengthen step_period or lower step_length "
                    f"for a stretched knee"]
        control, res = _height_converge(robot, start, params, ctx, "margin")
    warnings = (reference_warnings(robot, start, params) + fallback + divergence_warnings(res)
                + _reach_warnings(start, res, params))
    info, series = _comparison(robot, start, res.state, control)
    info["knee_control"] = "margin" if fallback else mode
    if fallback:
        info["fallback"] = True
    return motion_of(start, res.state, result=res, warnings=warnings, info=info, series=series)


def _height_converge(robot: Robot, start: KurazumeStart, params: dict[str, Any], ctx: PlanContext,
                     mode: str) -> tuple[HeightControl, ConvergenceResult]:
    """The convergent calculation with the height control of ``knee_control`` = ``mode``."""
    fs, tr = start.footsteps, start.sway
    control = height_control(robot, start, params, mode)
    res = converge(robot, start.state, tr.zmp, fs.feet, start.base_rot, fs.dt,
                   iterations=int(params["iterations"]), smoothness=float(params["smoothness"]),
                   tolerance=float(params["tolerance"]), ctx=ctx, modify=control.modify, post=control.settle,
                   adjust=control.adjust, settled=control.settled, make_motion=lambda st: motion_of(start, st),
                   label="straight-legged convergent calculation")
    return control, res


def _reach_warnings(start: KurazumeStart, res: ConvergenceResult, params: dict[str, Any]) -> list[str]:
    """A note when the single-mass start asked for a COG beyond the legs' reach (the waist was lowered)."""
    start_short = max(float(np.max(v)) for v in start.state.shortfall.values())
    if start_short > REACH_WARN:
        return [f"com_height={float(params['com_height']):.3f} m is beyond the legs' reach (up to "
                f"{start_short * 1000:.1f} mm short with straight knees, Eq. 21); the waist was lowered to where "
                f"the legs reach (COG up to {float(res.state.com[:, 2].max()):.3f} m)"]
    return []


def _comparison(robot: Robot, start: KurazumeStart, state: WalkState, control: HeightControl
                ) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """The height control's counts, the straight-knee fraction, and Fig. 12's comparison.

    Fig. 12 compares the same up-and-down motion without the horizontal
    rectification, i.e. the single-mass COG of Eqs. 1–6 at the final heights
    (Eq. 1 no longer holds there).
    """
    fs, tr = start.footsteps, start.sway
    leg_of = control.leg_of
    knee = np.where(leg_of == "left", knee_angle_deg(robot, "left", state.q), knee_angle_deg(robot, "right", state.q))
    plain = solve_motion(robot, np.column_stack([tr.cog[:, :2], state.com[:, 2]]), fs.feet, start.base_rot, fs.dt)
    acc = support_knee_acceleration(robot, state.q, leg_of, fs.dt)
    info = {"height_control": dict(control.counters),
            "knee_straight_fraction": float(np.mean(knee[control.single] >= 180 - control.straight_deg)),
            "knee_bound": {"bound_rad_s2": control.bound / fs.dt ** 2,
                           "largest_rad_s2": float(np.abs(acc).max()),
                           "at_s": float(fs.t[int(np.argmax(np.abs(acc)))]),
                           "frames_bounded_last_iteration": int(control.bounded.sum()),
                           "zmp_shift_at_bound_m": forced_bend_zmp_shift(
                               robot, state.base, state.q, fs.feet, fs.support, fs.dt, delta_h=control.delta_h,
                               acc_max=control.bound / fs.dt ** 2)},
            "zmp_error_without_rectification_m": float(np.linalg.norm(plain.zmp - tr.zmp, axis=1).max())}
    series = {"zmp_unrectified_x": plain.zmp[:, 0], "zmp_unrectified_y": plain.zmp[:, 1],
              "knee_acceleration_rad_s2": acc, "knee_bound_active": control.bounded.astype(float)}
    return info, series


_DEFAULTS = searched_defaults("straight", smoothing_candidates, specs=lambda: PLANNER.params, run=lambda: PLANNER.run)

PLANNER = Planner(
    name="straight",
    summary="Kurazume: sway compensation plus straight-legged height control — the waist rises where the knee "
            "is bent (ΔP_min minimising KSI or KTI) and drops by ΔH where a straight knee leaves a ZMP error",
    params=_params(),
    run=run,
)
