"""Furuta strategy II: final states of the single-leg support as design parameters, planner ``final-states`` (Sec. 3.5).

Every joint angle of a step follows the cubic of Eq. 29 (Eqs. 30, 33) from
the step's initial state — the end of the previous step after the touch-down
of Eq. 5 (:func:`planners.furuta.touchdown.touchdown_rates`, on the 5-link
model: the landing foot's impulse changes the link rates, not the angles),
relabelled — to a chosen final state.  Double support is neglected (the
support passes from one foot to the other at the end of each step), as in
the paper.  ``Motion.info["steps"][k]`` holds ``touchdown_rad_s`` (the rates
before and after the step's touch-down, B1, seen from that step's support
leg), ``landing_theta_deg`` (the posture it lands in) and ``start_rate_rad_s``
(the rates the step started with).

Table 3, and the reading chosen
-------------------------------
Table 3's θ_f are the absolute orientations of the five links measured from
the upward vertical, forward positive, the downward swing-leg links near
180° (177° = 3° off the downward vertical, distal end forward): in the
convention of §B1 of docs/planner-math.md (:mod:`planners.furuta.joint_solving`)

    θ1 = θf1,  θ2 = θf2,  θ3 = θf3,  θ4 = 180° − θf4,  θ5 = 180° − θf5,

and the rates likewise (θ̇4 = −θ̇f4, θ̇5 = −θ̇f5: all links of a Table 3
row turn at the same rate, the whole robot rotating forward about the
support ankle at touch-down).  The row is the *landing posture*: its stance
is the step length.  On Mk.3's legs (thigh = shank = 90.5 mm) the rows'
stances are 11.1, 34.6 and 53.4 mm — the paper's 11, 34 and 53–54 mm — which
confirms the reading.  The table's swing-leg angles leave the swing ankle
up to 4.1 mm below the support ankle on the shipped robots (Mk.1's 54 mm
row; 3.1 mm on Mk.3), so the row is
changed as little as possible (least squares over θ1, θ2, θ4, θ5) to put
the foot on the floor at the row's stance; the corrections (a few degrees)
are reported in ``info`` and, with the angles as printed and as used, in
the plan's warnings (:func:`planners.furuta.final_state_steps.landing_note`).

At the support exchange the swing leg becomes the support leg: the new
state is ``θ1' = −θ5, θ2' = −θ4, θ3' = θ3, θ4' = −θ2, θ5' = −θ1`` (and the
same for the rates), so repeating a row repeats the step.  The paper's
Table 3 leaves the swing foot dragging (the swing leg mirrors the support
leg all along); the foot is lifted by the swing-knee term of Eq. 11,
``θ5 −= φs sin²(πt/T)``, sized so the foot rises ``swing_height`` at mid-step
(zero rate at both ends: the boundary states are untouched).

``final_state`` chooses the steady row: "11mm", "34mm", "54mm", "stamp"
(stepping on the spot: upright landing posture at rest), "step_length" (the
final state solved for the ``step_length`` parameter: each angle and rate
linear in the step between the rows at their stances on the robot's legs,
:func:`planners.furuta.final_state_steps.row_for_step`, then landed at exactly
that step — a row's own stance gives the row) or "custom", which
uses ``theta_f_1 … theta_f_5`` [deg] and ``dtheta_f_1 … dtheta_f_5``
[deg/s] (Table 3's convention; their defaults are the 34 mm row and they are
ignored for the other choices).  Starting and stopping (Fig. 16) are also
choices of final states: the first step goes from standing to the steady
row, the last one to the upright posture at rest, with the feet side by side.

Lateral plane (Table 2, Eqs. 30–32)
-----------------------------------
The legs stay parallel and the pelvis level (Eqs. 31–32).  Each step is
exchange (0°, ±``lateral_rate``) → mid-step lean (−``lateral_lean``, at
rest) → exchange (:func:`planners.furuta.lateral_pendulum.stamping_roll`; defaults Table 2:
12.5°, 109°/s).  The walk starts with a double support that shifts the
weight onto the first support foot (to the mid-step lean, at rest), the
first step holds that lean for its first half, and the last step mirrors it.

Turning
-------
``turn`` turns the walk by the coordinate transformation of the footsteps
(Kurazume Sec. II-A), as strategy I does: each new footprint but the
closing one turns by ``turn`` from the support foot, the swing sole turning
on the way (its hip yaw), the pelvis keeping the mean heading of the feet
(:func:`planners.furuta.walk_timing.turning_yaws`); the pendulum planes turn with
the support foot at each exchange, and the swing foot lands where its
joints put it.  After ``n_steps`` steps the walk heads ``(n_steps − 1) ·
turn`` — the closing step lands beside the last footprint.

Stability ranges
----------------
Before sampling, the steady step is checked on the linearised models (the
5-link model of :mod:`planners.furuta.five_link` sagittally, the lateral pendulum
of :mod:`planners.furuta.lateral_pendulum`): their ZMP must stay inside the sole.  If not,
:class:`InfeasiblePlanError` says so and gives the range of final rates (all
links alike, Table 3's pattern) for which the step would stay inside.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from gait_designer.planners.common.context import PlanContext
from gait_designer.planners.common.default_search import searched, searched_defaults
from gait_designer.planners.common.gait import Footprint, Motion
from gait_designer.planners.common.params import Param, shared, size_factor, size_scale
from gait_designer.planners.common.planner import Planner
from gait_designer.planners.common.polynomials import quintic
from gait_designer.planners.errors import InfeasiblePlanError, ParamError
from gait_designer.planners.furuta import five_link as fl
from gait_designer.planners.furuta import lateral_pendulum as la
from gait_designer.planners.furuta.final_state_steps import (
    REST,
    STEP_CHOICE,
    TABLE3,
    StepPlan,
    b1_to_table,
    clearance_amplitude,
    default_step_length,
    landing_posture,
    model_zmp_sagittal,
    relabel,
    sagittal_step,
    stability_range,
    steady_landing,
    table_to_b1,
    turned_exchange,
)
from gait_designer.planners.furuta.footprints import (
    FootLog,
    landing_print,
    standing_prints,
    stride_along,
    zmp_in_world,
)
from gait_designer.planners.furuta.joint_solving import base_on_support, single_support_joints, sole_pose
from gait_designer.planners.furuta.leg_geometry import (
    SIDES,
    LegLayout,
    leg_layout,
    other,
    require_hip_yaw,
    side_sign,
    swing_in_own_frame,
)
from gait_designer.planners.furuta.robot_defaults import final_states_candidates
from gait_designer.planners.furuta.touchdown import touchdown_rates
from gait_designer.planners.furuta.twin import on_twin
from gait_designer.planners.furuta.walk_assembly import PhaseMotion, assemble, feet_together, label_double
from gait_designer.planners.furuta.walk_timing import phase_samples, step_phases, turning_yaws

if TYPE_CHECKING:
    from gait_designer.robots import Robot

ZMP_SOLE_FRACTION = 0.9   # the linear models' ZMP must stay within this fraction of the half sole


def _final_params() -> tuple[Param, ...]:
    """The custom final state's parameters θf1…θf5, θ̇f1…θ̇f5 (Table 3's convention, defaults: the 34 mm row)."""
    out = []
    theta, rate = TABLE3["34mm"]
    ranges = ((-5.0, 30.0), (-10.0, 30.0), (-10.0, 10.0), (150.0, 190.0), (150.0, 190.0))
    for i in range(5):
        out.append(Param(f"theta_f_{i + 1}", f"θf{i + 1}", theta[i], ranges[i][0], ranges[i][1], 0.5, "deg",
                         f"custom final angle of link {i + 1} (Table 3 convention; used with final_state=custom)"))
    for i in range(5):
        out.append(Param(f"dtheta_f_{i + 1}", f"θ̇f{i + 1}", rate[i], -50.0, 200.0, 1.0, "deg/s",
                         f"custom final rate of link {i + 1} (Table 3 convention; used with final_state=custom)",
                         scale="rate"))
    return tuple(out)


_DEFAULTS = searched_defaults("final-states", final_states_candidates, specs=lambda: PARAMS, run=lambda: PLANNER.run)
_SEARCHED = ("Table 2's lateral states and the 34 mm row, else the shortest period (from the size-scaled one up) at "
             "which the robot's own lateral pendulum and a row plan cleanly")

PARAMS: tuple[Param, ...] = (
    shared("n_steps", default=8, min=1),
    searched(shared("step_period", default=0.6, min=0.3, max=1.5,
                    help="duration T of one step, single plus double support: this strategy exchanges the "
                         "support at once, so one single support"),
             _DEFAULTS, _SEARCHED),
    shared("step_length", default=0.034, max=0.1,
           help="steady step length when final_state is step_length: the final state is solved for it from "
                "Table 3's rows (a row walks its own step)"),
    searched(Param("final_state", "Final state", "34mm",
                   choices=("11mm", "34mm", "54mm", "stamp", "custom", STEP_CHOICE),
                   help="the final state of the steady steps: a row of Table 3, stepping on the spot, the custom "
                        "values, or step_length (solved from the rows for the step length)"), _DEFAULTS, _SEARCHED),
    *_final_params(),
    searched(Param("lateral_lean", "Lateral lean", 12.5, 0.0, 25.0, 0.5, "deg",
                   "mid-step lean of the legs (Table 2: 12.5°)"), _DEFAULTS, _SEARCHED),
    searched(Param("lateral_rate", "Lateral rate", 109.0, 0.0, 300.0, 1.0, "deg/s",
                   "roll rate of the legs at the support exchange (Table 2: 109°/s)", scale="rate"),
             _DEFAULTS, _SEARCHED),
    shared("swing_height", default=0.012, max=0.04, help="lift of the swing foot at mid-step (Eq. 11's knee term)"),
    shared("turn", min=-5.0, max=5.0,
           help="heading change per step [deg] (coordinate transformation of the footsteps)"),
    shared("dt"),
)


# ============================================================================ the planner

def _check_custom(theta: np.ndarray, rate: np.ndarray) -> None:
    """:class:`ParamError` for a custom final state that would bend a knee backwards."""
    if theta[0] < theta[1] - 1e-9:
        raise ParamError("theta_f_1 < theta_f_2 would bend the support knee backwards; use theta_f_1 ≥ theta_f_2")
    if theta[3] > theta[4] + 1e-9:
        raise ParamError("theta_f_4 > theta_f_5 would bend the swing knee backwards; use theta_f_4 ≤ theta_f_5")


@dataclass
class _Design:
    """What every step of a walk shares: timing, the robot's legs and models, the lateral motion (Table 2), the
    landing postures of the steady row and of the stop (Table 3, B1 convention), the turn per step [rad]."""

    robot: Robot
    T: float
    n: int
    legs: dict[str, LegLayout]
    models: dict[str, fl.FiveLink]
    lat: dict[str, la.LateralModel]
    g: float
    lean: float
    lrate: float
    swing_h: float
    turn: float
    sides: list[str]
    theta_row: np.ndarray
    rate_row: np.ndarray
    theta_f: np.ndarray
    theta_rest: np.ndarray
    landing_note: str | None = None
    step_note: str | None = None


def _design(robot: Robot, params: dict[str, Any]) -> _Design:
    """The walk's :class:`_Design` from the parameters; the steady row's landing posture by :func:`landing_posture`."""
    T = float(params["step_period"])
    n = int(params["n_steps"])
    legs = {s: leg_layout(robot, s) for s in SIDES}
    custom = (tuple(float(params[f"theta_f_{i}"]) for i in range(1, 6)),
              tuple(float(params[f"dtheta_f_{i}"]) for i in range(1, 6)))
    if params["final_state"] == "custom":
        _check_custom(np.asarray(custom[0]), np.asarray(custom[1]))
    steady = steady_landing(legs["left"], legs["right"], str(params["final_state"]),
                            step_length=float(params["step_length"]),
                            rate_scale=size_scale("rate", size_factor(robot)), custom=custom,
                            step_default=default_step_length(robot, PARAMS, "final-states"))
    models = {s: fl.five_link_from_robot(robot, s) for s in SIDES}
    lat = {s: la.lateral_model(robot, s, la.KAPPA_EQ31) for s in SIDES}
    turn = math.radians(float(params["turn"]))
    require_hip_yaw(robot, turn)
    first = "left"
    return _Design(robot=robot, T=T, n=n, legs=legs, models=models, lat=lat, g=models["left"].gravity,
                   lean=-math.radians(float(params["lateral_lean"])), lrate=math.radians(float(params["lateral_rate"])),
                   swing_h=float(params["swing_height"]), turn=turn,
                   sides=[first if k % 2 == 0 else other(first) for k in range(n)], theta_row=steady.theta_row,
                   rate_row=steady.rate_row, theta_f=steady.theta_f,
                   theta_rest=landing_posture(legs["left"], legs["right"], table_to_b1(*REST)[0]),
                   landing_note=steady.note, step_note=steady.step_note)


def check_steady_step(d: _Design, params: dict[str, Any]) -> tuple[np.ndarray, np.ndarray]:
    """The stability ranges (module docstring): the steady step's ZMP on the linear models — the 5-link model
    sagittally (Eq. 29's cubics plus Eq. 11's knee term), the lateral pendulum of Table 2 (Eqs. 30–32) — must stay
    inside the sole, else :class:`InfeasiblePlanError` says how to mend the final state.

    Returns the two model ZMPs over the step [m]."""
    robot, T, legs = d.robot, d.T, d.legs
    half_sole = ZMP_SOLE_FRACTION * 0.5 * robot.sole_length
    half_width = ZMP_SOLE_FRACTION * 0.5 * robot.sole_width
    th0, w0 = relabel(d.theta_f, touchdown_rates(d.models["left"], d.theta_f, d.rate_row))
    mid = sagittal_step(StepPlan(th0, w0, d.theta_f, d.rate_row, 0.0), T, np.array([T / 2]))[0][0]
    phi_s = clearance_amplitude(legs["left"], legs["right"], mid, d.swing_h)
    t_chk = np.linspace(0.0, T, 61)
    th, _, acc = sagittal_step(StepPlan(th0, w0, d.theta_f, d.rate_row, phi_s), T, t_chk)
    zs = model_zmp_sagittal(d.models["left"], th, acc)
    if d.n >= 3 and np.max(np.abs(zs)) > half_sole:
        rng = stability_range(d.models["left"], legs["left"], legs["right"], d.theta_f, phi_s, T, half_sole)
        hint = ("no final rate keeps it inside: change the final angles" if rng is None else
                f"with these final angles keep the final rates between {math.degrees(rng[0]):.0f} and "
                f"{math.degrees(rng[1]):.0f} deg/s (dtheta_f_1, 2, 4, 5 alike)")
        raise InfeasiblePlanError(f"final state {params['final_state']}: the steady step's ZMP reaches "
                                  f"{np.max(np.abs(zs)) * 1000:.0f} mm from the ankle, beyond the sole's "
                                  f"{half_sole * 1000:.0f} mm; {hint}")
    phi1_chk, _, acc1_chk = la.stamping_roll(d.lean, d.lrate, T, t_chk)
    zl = -la.model_moment(d.lat["left"], phi1_chk, acc1_chk) / (robot.mass * d.g)
    if np.max(np.abs(zl)) > half_width:
        lat = d.lat["left"]
        raise InfeasiblePlanError(
            f"lateral_lean={params['lateral_lean']:g}° with lateral_rate={params['lateral_rate']:g}°/s puts the "
            f"lateral ZMP {np.max(np.abs(zl)) * 1000:.0f} mm from the ankle, beyond the sole's "
            f"{half_width * 1000:.0f} mm; use a rate near "
            f"{math.degrees(la.exchange_rate(lat.q_m, lat.alpha, T)):.0f}°/s "
            "(the robot's own lateral pendulum) or a smaller lean")
    return zs, zl


@dataclass
class _StepStart:
    """Where a step starts: the sagittal state (θ, θ̇) (B1), and after a turned exchange the lateral state (φ1, φ̇1)
    and the swing leg's roll offset (ρ, ρ̇) from the support leg's (:func:`turned_exchange`)."""

    theta: np.ndarray
    rate: np.ndarray
    lateral: tuple[float, float] | None = None
    roll_offset: tuple[float, float] | None = None


def _step_roll(d: _Design, k: int, tt: np.ndarray,
               start: tuple[float, float] | None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """φ1, φ̇1, φ̈1 of step ``k`` (Table 2, Eqs. 30–32): the first step holds the weight shift's lean for its first
    half, the last one returns to it for its second half."""
    n, lean, T = d.n, d.lean, d.T
    if n == 1:
        return np.full(tt.size, lean), np.zeros(tt.size), np.zeros(tt.size)
    phi1, dphi1, ddphi1 = la.stamping_roll(lean, d.lrate, T, tt, start=(lean, 0.0) if k == 0 else start,
                                           end=(lean, 0.0) if k == n - 1 else None)
    if k == 0:
        hold = tt < T / 2
        phi1[hold], dphi1[hold], ddphi1[hold] = lean, 0.0, 0.0
    if k == n - 1:
        hold = tt >= T / 2
        phi1[hold], dphi1[hold], ddphi1[hold] = lean, 0.0, 0.0
    return phi1, dphi1, ddphi1


def _step_joints(d: _Design, k: int, log: FootLog, theta: np.ndarray, rho: np.ndarray, tt: np.ndarray,
                 roll_offset: tuple[float, float] | None) -> np.ndarray:
    """The joints of step ``k`` from its link angles ``theta`` and support-leg roll ``rho`` (world terms).

    Turning: each new footprint but the closing one turns by ``turn``; the
    pelvis keeps the mean heading of the feet and the swing leg the models'
    posture in the world — its link angles re-expressed in its own foot's
    turned frame (:func:`planners.furuta.leg_geometry.swing_in_own_frame`),
    its roll joining the support leg's over the first half step.
    """
    sup, T = d.sides[k], d.T
    sw = other(sup)
    pr = log.prints[sup]
    turn_k = d.turn if k < d.n - 1 else 0.0
    yaw_sw, yaw_pel = turning_yaws(pr.yaw, log.prints[sw].yaw, pr.yaw + turn_k, tt / T)
    joint_theta, roll_sw = theta, rho
    if d.turn:
        roll_sw = rho
        if roll_offset is not None:
            roll_sw = rho + quintic((roll_offset[0], roll_offset[1], 0.0), (0.0, 0.0, 0.0), T / 2,
                                    np.minimum(tt, T / 2))[0].ravel()
        joint_theta = theta.copy()
        joint_theta[:, 3], joint_theta[:, 4], roll_sw = swing_in_own_frame(d.legs[sw], theta, roll_sw, yaw_sw - pr.yaw)
    return single_support_joints(d.robot, sup, joint_theta, roll_support=rho, roll_swing=roll_sw, pelvis_yaw=yaw_pel,
                                 support_yaw=pr.yaw, swing_yaw=yaw_sw)


def _plan_step(d: _Design, k: int, tau: np.ndarray, start: _StepStart,
               log: FootLog) -> tuple[PhaseMotion, dict[str, Any], Footprint, _StepStart]:
    """Step ``k`` at times ``tau`` [s]: every link by the cubic of Eq. 29 (Eqs. 30, 33) from ``start`` to the steady
    row's landing posture (the last step: upright at rest), the swing knee lifting the foot (Eq. 11's term).

    Returns its motion, its ``info`` entry, the landing print and the next step's start (:func:`relabel`, or
    :func:`turned_exchange` when the next support foot is turned).
    """
    robot, T, legs = d.robot, d.T, d.legs
    sup, sw = d.sides[k], other(d.sides[k])
    tt = np.concatenate([tau, [T]])
    if k == d.n - 1:
        thf, wf = d.theta_rest, np.zeros(5)
    else:
        thf, wf = d.theta_f, d.rate_row
    mid = sagittal_step(StepPlan(start.theta, start.rate, thf, wf, 0.0), T, np.array([T / 2]))[0][0]
    step = StepPlan(start.theta, start.rate, thf, wf, clearance_amplitude(legs[sup], legs[sw], mid, d.swing_h))
    theta, rate, acc = sagittal_step(step, T, tt)
    phi1, dphi1, ddphi1 = _step_roll(d, k, tt, start.lateral)
    rho = side_sign(sup) * phi1
    pr = log.prints[sup]
    q = _step_joints(d, k, log, theta, rho, tt, start.roll_offset)
    R_s, p_s = sole_pose(np.full(tt.size, pr.x), np.full(tt.size, pr.y), np.full(tt.size, pr.yaw))
    base = base_on_support(robot, q, sup, R_s, p_s)
    land = landing_print(robot, base, q, sw)
    fwd = model_zmp_sagittal(d.models[sup], theta[:-1], acc[:-1])
    inward = -la.model_moment(d.lat[sup], phi1[:-1], ddphi1[:-1]) / (robot.mass * d.g)
    th_t, w_t = b1_to_table(thf, wf)
    info = {"step": k + 1, "support": sup, "final_state_deg": th_t.tolist(), "final_rate_deg_s": w_t.tolist(),
            "phi_s_deg": math.degrees(step.phi_s), "step_length_m": stride_along(pr, land),
            "heading_deg": math.degrees(land.yaw)}
    motion = PhaseMotion(sup, base[:-1], q[:-1], zmp_in_world(pr, fwd, inward),
                         {"theta1_deg": np.degrees(theta[:-1, 0]), "phi1_deg": np.degrees(phi1[:-1])})
    landed = touchdown_rates(d.models[sup], theta[-1], rate[-1])            # Eq. 5: the touch-down's impulse
    info["touchdown_rad_s"] = {"before": rate[-1].tolist(), "after": landed.tolist()}
    info["landing_theta_deg"] = np.degrees(theta[-1]).tolist()
    info["start_rate_rad_s"] = np.asarray(start.rate, dtype=float).tolist()
    nxt = _StepStart(*relabel(theta[-1], landed))
    turn_k = d.turn if k < d.n - 1 else 0.0
    if turn_k:                  # the next step's models live in the new support foot's frame
        h = 1e-4
        state, lateral, offset = turned_exchange(legs, sup, turn_k, np.array([theta[-1] - h * landed, theta[-1]]),
                                                 la.stamping_roll(d.lean, d.lrate, T, np.array([T - h, T]))[0], h)
        nxt = _StepStart(state[0], state[1], lateral, offset)
    return motion, info, land, nxt


def run(robot: Robot, params: dict[str, Any], ctx: PlanContext) -> Motion:
    """Plan the walk (module docstring)."""
    dt = float(params["dt"])
    d = _design(robot, params)
    T, n = d.T, d.n
    zs, zl = check_steady_step(d, params)
    ctx.check()
    phases = step_phases(n, T, T, 0.0, T)
    t, idx, boundary = phase_samples(phases, dt)
    log = FootLog(robot)
    motions: list[PhaseMotion] = []
    steps_info = []
    start = _StepStart(np.zeros(5), np.zeros(5))
    for k in range(n):
        ctx.check()
        ph = phases[k + 1]
        motion, info, land, start = _plan_step(d, k, t[idx[k + 1]] - ph.t0, start, log)
        motions.append(motion)
        steps_info.append(info)
        log.step(other(d.sides[k]), land, ph.t0, ph.t1)
        ctx.report((k + 1) / (n + 2), f"step {k + 1} of {n}")
    footsteps = log.close(phases[-1].t1)
    start_ds = weight_shift(robot, standing_prints(robot)[d.sides[0]], t[idx[0]], T, 0.0, d.lean)
    stop_ds = weight_shift(robot, log.prints[d.sides[-1]], t[idx[-1]] - phases[-1].t0, T, d.lean, 0.0)
    info = {
        "strategy": "II (final states of the single-leg support)",
        "final_state": str(params["final_state"]),
        "final_state_deg": b1_to_table(d.theta_f, d.rate_row)[0].tolist(),
        "final_rate_deg_s": b1_to_table(d.theta_f, d.rate_row)[1].tolist(),
        "landing_correction_deg": np.degrees(d.theta_f - d.theta_row).tolist(),
        "steady_model_zmp_m": [float(zs.min()), float(zs.max())],
        "steady_model_lateral_zmp_m": [float(zl.min()), float(zl.max())],
        "steps": steps_info,
        "single_support_s": [[ph.t0, ph.t1] for ph in phases if ph.kind == "single"],
    }
    if n >= 5:
        info["cycle_s"] = [phases[3].t0, phases[3].t0 + 2 * T]
    motion = assemble(robot, dt, [start_ds] + motions + [stop_ds], footsteps, info,
                      [n for n in (d.landing_note, d.step_note) if n])
    label_double(robot, motion, boundary)
    return motion


def weight_shift(robot: Robot, print_: Footprint, tau: np.ndarray, duration: float, phi_from: float,
                 phi_to: float) -> PhaseMotion:
    """Double support with the feet side by side on the support print ``print_``: the straight, parallel legs roll
    from ``phi_from`` to ``phi_to`` (quintic, at rest)."""
    ph, _, _ = quintic((phi_from, 0.0, 0.0), (phi_to, 0.0, 0.0), duration, tau)
    ph = ph.ravel()
    return feet_together(robot, print_, np.zeros((tau.size, 5)), ph, {"phi1_deg": np.degrees(ph)})


PLANNER = Planner(
    name="final-states",
    summary="Furuta strategy II: cubic polynomials between final states of single-leg support (Tables 2, 3)",
    params=PARAMS,
    run=on_twin(run),
)
