"""Furuta strategy III: a double-support phase after each single support, planner ``double-support`` (Sec. 3.6).

Each step is a single support of ``(1 − r) T`` followed by a double support of
``r T`` (``r`` = ``double_support_ratio``), in which both soles are fixed: the
legs form a closed chain and only a few coordinates can be chosen.

Double support (Figs. 17–18)
----------------------------
The waist moves as the paper's single-link virtual pendulum supported on
the convex hull of both feet: horizontally ``p̈ = ω² (p − c)`` with
``ω² = g / L_v``, ``c`` a pivot in the hull, in the walking direction and
across it.  The *length is varied* to produce the desired initial state of
the next single support:

* across the walk the pivot is the centre between the feet and ``L_v`` is
  solved so that the waist, entering at distance d from the centre with the
  speed v the single support left, leaves mirrored (``tanh(ωT_d/2)/ω =
  d/v``; a negative length — a hanging pendulum — when d/v > T_d/2);
* along the walk, with that ω, the pivot is placed so that the waist leaves
  with the speed the next single support requires (the start speed of the
  steady step of strategy II for the chosen ``final_state``);

the waist height follows the cubic of Eq. 29 between the two states, and
both legs come from inverse kinematics with the soles fixed (the closed-chain
constraint: the waist is the independent coordinate, every leg joint is
derived from it; :mod:`planners.furuta.double_support_pendulum`).
``Motion.info["double_supports"]`` lists each phase's length, pivot and the
states it produced.

Single support
--------------
The support leg's shank and thigh follow Eq. 29 from the state the double
support produced to the landing posture of the chosen Table 3 row (see
:mod:`planners.furuta.final_states`), with the support knee flexed by ``knee_bend``
at touch-down; the lateral lean is the robot's own lateral pendulum with no
ankle torque (Eq. 25's law, linearised at the crouched stance), free from
the state the double support produced — since every double support
mirrors the state it receives, the steps repeat.  The first step leaves the
mid-step lean of the weight shift by a quintic ending on Eq. 25's orbit
(apex chosen so that the double support's pendulum has the length
``lateral_height_ratio`` × the centre-of-mass height; its older name
``pendulum_length_ratio`` is still read), the last one returns
to it.  The swing sole
travels flat from its footprint to the next one with zero speed at lift-off
and touch-down (progress 6s² − 8s³ + 3s⁴, no acceleration at touch-down; lift ``swing_height`` · (1 − cos 2πs)/2:
it leaves the floor at once, which the hip moving away needs), its leg by
inverse kinematics — there is no impulsive landing: joint speeds are
continuous at every touch-down (Fig. 25's shock absorption).  Both knees
stay flexed (``knee_bend`` at touch-down and lift-off): a stretched leg
could not let the hip move on while its foot rests.

Start and stop: a double support shifts the weight onto the first support
foot (the mid-step lean, at rest), the first step leaves it, the last step
returns to it with the feet side by side, and a final double support brings
the weight back to the middle.

``turn`` turns the walk by the coordinate transformation of the footsteps
(Kurazume Sec. II-A, :func:`planners.furuta.footprints.next_print`): each
footprint but the closing one turns by ``turn`` from the last, the swing
sole turns on the way, the pelvis keeps the mean heading of the feet and
the pendulum planes turn with the support foot.  The joints of the whole
walk come from one batched call per kind (:class:`planners.furuta.walk_assembly.WalkJoints`).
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
from gait_designer.planners.common.polynomials import cubic
from gait_designer.planners.errors import InfeasiblePlanError
from gait_designer.planners.furuta import lateral_pendulum as la
from gait_designer.planners.furuta.double_support_pendulum import DoubleSupport, DoubleSupportPlan, WarmStart
from gait_designer.planners.furuta.final_state_steps import (
    STEP_CHOICE,
    default_step_length,
    relabel,
    stance,
    steady_landing,
)
from gait_designer.planners.furuta.footprints import (
    FootLog,
    next_print,
    standing_prints,
    stride_along,
    swing_path,
)
from gait_designer.planners.furuta.joint_solving import sole_pose
from gait_designer.planners.furuta.leg_geometry import (
    SIDES,
    LegLayout,
    crouch_angles,
    hip_distance,
    leg_layout,
    other,
    require_hip_yaw,
    support_angles,
)
from gait_designer.planners.furuta.robot_defaults import double_support_candidates
from gait_designer.planners.furuta.twin import on_twin
from gait_designer.planners.furuta.walk_assembly import WalkJoints, assemble, label_double, reach_warnings, side_by_side
from gait_designer.planners.furuta.walk_timing import phase_samples, step_phases, turning_yaws

if TYPE_CHECKING:
    from gait_designer.robots import Robot

_DEFAULTS = searched_defaults("double-support", double_support_candidates, specs=lambda: PARAMS,
                              run=lambda: PLANNER.run)
_SEARCHED = ("the shortest period (from the size-scaled one up) at which the 34 mm row, else the 11 mm row, plans "
             "cleanly, with the longest double support")

PARAMS: tuple[Param, ...] = (
    shared("n_steps", default=8, min=1),
    searched(shared("step_period", default=0.6, min=0.3, max=1.5,
                    help="duration T of one step: single plus double support"), _DEFAULTS, _SEARCHED),
    searched(shared("double_support_ratio", default=0.25, min=0.1, max=0.5), _DEFAULTS, _SEARCHED),
    shared("step_length", default=0.034, max=0.1,
           help="steady step length when final_state is step_length: the landing posture is solved for it from "
                "Table 3's rows (a row walks its own step)"),
    searched(Param("final_state", "Final state", "34mm", choices=("11mm", "34mm", "54mm", "stamp", STEP_CHOICE),
                   help="landing posture of the single supports (a row of Table 3, stepping on the spot, or "
                        "step_length: solved from the rows for the step length)"),
             _DEFAULTS, _SEARCHED),
    Param("knee_bend", "Knee bend", 20.0, 5.0, 45.0, 1.0, "deg",
          "support-knee flexion at touch-down and lift-off (shock absorption, Sec. 3.6)"),
    Param("lateral_height_ratio", "Lateral length / COG height", 1.0, 0.3, 5.0, 0.05, "",
          "design length of the virtual lateral pendulum the double supports are planned for / the centre-of-mass "
          "height (formerly pendulum_length_ratio; vip's lateral_length_ratio is over the robot's own pendulum "
          "length instead)", aliases=("pendulum_length_ratio",)),
    shared("swing_height", default=0.012, max=0.04),
    shared("turn", min=-5.0, max=5.0,
           help="heading change per step [deg] (coordinate transformation of the footsteps)"),
    shared("dt"),
)

STATE_TOLERANCE = 1e-7    # [rad, rad/s] the double supports' lateral exit state


def crouched_landing(sup: LegLayout, sw: LegLayout, theta_row: np.ndarray, knee: float) -> tuple[np.ndarray, float]:
    """The landing posture of strategy III: the row's stance and hip position, the support knee flexed by ``knee``.

    Returns θ (5,) and the stance [m]; θ4, θ5 by 2-link inverse kinematics of the swing leg.
    """
    S, _ = stance(sup, sw, theta_row)
    hip_x = sup.shank * math.sin(theta_row[0]) + sup.thigh * math.sin(theta_row[1])
    th1, th2 = support_angles(sup, hip_x, knee)
    hz = sup.shank * math.cos(th1) + sup.thigh * math.cos(th2)
    dx, dz = S - hip_x, hz
    d = math.hypot(dx, dz)
    if d > sw.length:
        raise InfeasiblePlanError("the crouched landing posture is out of the swing leg's reach; lower the step")
    ksw = math.pi - math.acos(max(-1.0, min(1.0, (sw.thigh ** 2 + sw.shank ** 2 - d * d) / (2 * sw.thigh * sw.shank))))
    th4 = math.atan2(dx, dz) + math.atan2(sw.shank * math.sin(ksw), sw.thigh + sw.shank * math.cos(ksw))
    return np.array([th1, th2, 0.0, th4, th4 - ksw]), S


@dataclass
class _Design:
    """What every step of a walk shares: the timing (single support T_s, double support T_d), the landing posture
    of the chosen Table 3 row with the knee bent (``theta_f``, stride ``S_row``), the crouched stance, the speed
    the double supports must leave, and the lateral pendulum (Eq. 25's law with apex ψ_mid)."""

    robot: Robot
    T: float
    T_s: float
    T_d: float
    n: int
    turn: float
    bend: float
    theta_f: np.ndarray
    rate_row: np.ndarray
    S_row: float
    crouch: list[float]
    v_required: float
    g: float
    com_h: float
    L_design: float
    psi_mid: float
    a_lat: float
    qm: float
    swing_h: float
    tread: float
    half_width: float
    lever: float
    sides: list[str]
    landing_note: str | None = None
    step_note: str | None = None

    @property
    def apex(self) -> float:
        """The lateral lean at mid-step [rad]."""
        return self.psi_mid - self.qm


def _design(robot: Robot, params: dict[str, Any]) -> _Design:
    """The walk's :class:`_Design` from the parameters (module docstring)."""
    T = float(params["step_period"])
    r = float(params["double_support_ratio"])
    n = int(params["n_steps"])
    T_s, T_d = (1.0 - r) * T, r * T
    turn = math.radians(float(params["turn"]))
    require_hip_yaw(robot, turn)
    legs = {s: leg_layout(robot, s) for s in SIDES}
    steady = steady_landing(legs["left"], legs["right"], str(params["final_state"]),
                            step_length=float(params["step_length"]), rate_scale=size_scale("rate", size_factor(robot)),
                            step_default=default_step_length(robot, PARAMS, "double-support"))
    rate_row = steady.rate_row
    bend = math.radians(float(params["knee_bend"]))
    theta_f, S_row = crouched_landing(legs["left"], legs["right"], steady.theta_f, bend)
    crouch = [float(v) for v in crouch_angles(legs["left"], bend)]
    th_req, w_req = relabel(theta_f, rate_row)            # what strategy II would start the next step with
    lay = legs["left"]
    v_required = lay.shank * w_req[0] * math.cos(th_req[0]) + lay.thigh * w_req[1] * math.cos(th_req[1])
    stance_pose = np.array([crouch[0], crouch[1], 0.0, -crouch[1], -crouch[0]])
    lat = la.lateral_model(robot, "left", la.KAPPA_EQ31, theta=stance_pose)
    g = lat.gravity
    com_h = lat.height + lay.ankle_height
    L_design = float(params["lateral_height_ratio"]) * com_h
    psi_mid = la.lateral_apex(lat, lay.length, T_s, T_d, math.sqrt(g / L_design))
    tread = abs(legs["left"].sole[1] - legs["right"].sole[1])
    return _Design(robot=robot, T=T, T_s=T_s, T_d=T_d, n=n, turn=turn, bend=bend, theta_f=theta_f, rate_row=rate_row,
                   S_row=S_row, crouch=crouch, v_required=v_required, g=g, com_h=com_h, L_design=L_design,
                   psi_mid=psi_mid, a_lat=lat.alpha, qm=lat.q_m, swing_h=float(params["swing_height"]), tread=tread,
                   half_width=0.5 * (tread + robot.sole_width), lever=float(hip_distance(lay, bend)),
                   sides=["left" if k % 2 == 0 else "right" for k in range(n)],
                   landing_note=steady.note, step_note=steady.step_note)


def _single_support(d: _Design, k: int, ii: np.ndarray, tau: np.ndarray, state: tuple[float, ...] | None,
                    log: FootLog, joints: WalkJoints) -> tuple[Footprint, tuple[np.ndarray, np.ndarray]]:
    """Step ``k``'s single support at the samples ``ii`` (times ``tau`` [s]), handed to ``joints``.

    The support leg's shank and thigh follow Eq. 29 from ``state`` (the one
    the double support before left, θ1, θ2, θ̇1, θ̇2, φ1, φ̇1) to the crouched
    landing posture (the last step: the crouched stance at rest); the lateral
    lean is the robot's own pendulum (Eq. 25's law) joined to that state; the
    swing sole travels flat to the next print (Kurazume Sec. II-A's
    transformation when the walk turns).  Returns the support print and the
    waist's exit (position, velocity) for the double support after it.
    """
    robot, T_s, crouch = d.robot, d.T_s, d.crouch
    sup, sw = d.sides[k], other(d.sides[k])
    last = k == d.n - 1
    tt = np.concatenate([tau, [T_s - 1e-4, T_s]])
    pr = log.prints[sup]
    s0 = (crouch[0], crouch[1], 0.0, 0.0) if state is None else state[:4]
    if last:
        target = (crouch[0], crouch[1], 0.0, 0.0)
        land = next_print(pr, 0.0, d.tread, 0.0)
    else:
        target = (d.theta_f[0], d.theta_f[1], d.rate_row[0], d.rate_row[0])
        land = next_print(pr, d.S_row, d.tread, d.turn)
    th12, _, _ = cubic(np.array(s0[:2]), np.array(s0[2:]), np.array(target[:2]), np.array(target[2:]), T_s, tt)
    theta = np.zeros((tt.size, 5))
    theta[:, 0], theta[:, 1] = th12[:, 0], th12[:, 1]
    src = log.prints[sw]
    yaw_sw, yaw_pel = turning_yaws(pr.yaw, src.yaw, land.yaw, tt / T_s)
    R_s, p_s = sole_pose(np.full(tt.size, pr.x), np.full(tt.size, pr.y), np.full(tt.size, pr.yaw))
    phi1, q, entry = la.turned_single_support(robot, pr, 0.5 * (pr.yaw + land.yaw), d.lever,
                                              (d.psi_mid, d.qm, d.a_lat, T_s), None if state is None else state[4:6],
                                              last, tt, theta, (yaw_pel, yaw_sw), (R_s, p_s))
    path = swing_path(np.array([src.x, src.y, 0.0]), np.array([land.x, land.y, 0.0]), d.swing_h, tt / T_s)
    R_w, _ = sole_pose(np.full(tt.size, src.x), np.full(tt.size, src.y), yaw_sw)
    joints.single(ii, sup, q[:-2], (R_s[:-2], p_s[:-2]), (path[:-2], R_w[:-2]), np.tile([pr.x, pr.y], (tau.size, 1)),
                  {"phi1_deg": np.degrees(phi1[:-2]), "theta1_deg": np.degrees(th12[:-2, 0])}, f"step {k + 1}")
    return land, entry


def _double_support(d: _Design, k: int, jj: np.ndarray, te: np.ndarray, rear: Footprint, front: Footprint,
                    entry: tuple[np.ndarray, np.ndarray], prior: WarmStart | None,
                    joints: WalkJoints) -> tuple[DoubleSupportPlan, DoubleSupport]:
    """The double support after step ``k`` at the samples ``jj`` (times ``te`` [s]), handed to ``joints``: the waist
    as the single-link virtual pendulum on the hull of both feet (Figs. 17–18), its length and pivot solved so that
    the next single support starts on its lateral orbit with the speed the next step needs."""
    ds = DoubleSupport(d.robot, rear, front, entry, d.T_d, d.bend, exit_speed=d.v_required)
    plan = ds.plan(la.lateral_exit(d.psi_mid, d.qm, d.a_lat, d.T_s), d.half_width, prior, STATE_TOLERANCE, te)
    joints.double(jj, plan.trajectory["base"], ds.soles(jj.size), ds.cart_zmp(plan.trajectory, d.com_h, d.g), {},
                  f"double support {k + 1}")
    return plan, ds


def run(robot: Robot, params: dict[str, Any], ctx: PlanContext) -> Motion:
    """Plan the walk (module docstring)."""
    dt = float(params["dt"])
    d = _design(robot, params)
    T, n = d.T, d.n
    ctx.check()
    phases = step_phases(n, T, d.T_s, d.T_d, T)
    t, idx, boundary = phase_samples(phases, dt)
    log = FootLog(robot)
    joints = WalkJoints(robot)
    ds_info: list[dict[str, Any]] = []
    warnings: list[str] = [n for n in (d.landing_note, d.step_note) if n]
    steps_info: list[dict[str, Any]] = []
    state = None          # (θ1, θ2, θ̇1, θ̇2, φ1, φ̇1) of the support leg at the start of a single support
    priors: list[WarmStart] = []   # each double support's (ω², pivot) and Jacobian, to start the next of its kind from
    for k in range(n):
        ctx.check()
        sup, sw = d.sides[k], other(d.sides[k])
        ph = phases[2 * k + 1]
        pr = log.prints[sup]
        land, entry = _single_support(d, k, idx[2 * k + 1], t[idx[2 * k + 1]] - ph.t0, state, log, joints)
        steps_info.append({"step": k + 1, "support": sup, "apex_lean_deg": math.degrees(d.apex),
                           "step_length_m": stride_along(pr, land), "heading_deg": math.degrees(land.yaw)})
        log.step(sw, land, ph.t0, ph.t1)
        if k == n - 1:
            break
        ph, jj = phases[2 * k + 2], idx[2 * k + 2]
        prior = priors[-2] if len(priors) >= 2 else (priors[-1] if priors else None)    # the same support side
        plan, ds = _double_support(d, k, jj, t[jj] - ph.t0, pr, log.prints[sw], entry, prior, joints)
        priors.append(((plan.w2, plan.c_y), plan.jacobian))
        if plan.miss > 1e-3:
            warnings.append(f"double support {k + 1}: the next single support starts {plan.miss:.3g} rad (rad/s) off "
                            "its lateral state; change double_support_ratio or lateral_height_ratio")
        ds_info.append(plan.info(k + 1, d.g) | {
            "speed_in_m_s": ds.v0, "speed_out_m_s": float(plan.trajectory["vx"][-1]),
            "speed_required_m_s": d.v_required, "lateral_in_m": ds.d_lat, "lateral_speed_m_s": ds.v_lat})
        state = ds.exit_state(plan.w2, plan.c_y)
    joints.ready(side_by_side(robot, standing_prints(robot)[d.sides[0]], t[idx[0]], T, (0.0, 0.0), (d.apex, d.bend)),
                 idx[0], "start")
    joints.ready(side_by_side(robot, log.prints[d.sides[-1]], t[idx[-1]] - phases[-1].t0, T, (d.apex, d.bend),
                              (0.0, 0.0)), idx[-1], "stop")
    motions, short = joints.build()
    warnings += reach_warnings(short, "raise knee_bend, lower swing_height or choose a shorter final_state",
                               "lower double_support_ratio or choose a shorter final_state")
    info = {
        "strategy": "III (double-support phase)", "final_state": str(params["final_state"]),
        "double_supports": ds_info, "steps": steps_info, "lateral_apex_deg": math.degrees(d.apex),
        "design_pendulum_length_m": d.L_design, "required_speed_m_s": d.v_required, "stride_m": d.S_row,
        "single_support_s": [[p.t0, p.t1] for p in phases if p.kind == "single"],
    }
    if n >= 5:
        info["cycle_s"] = [phases[5].t0, phases[5].t0 + 2 * T]
    motion = assemble(robot, dt, motions, log.close(phases[-1].t1), info, warnings)
    start_stop = np.zeros(motion.n, dtype=bool)     # their reference: the single-mass ZMP (the others: the pendulums')
    start_stop[idx[0]] = True
    start_stop[idx[-1]] = True
    label_double(robot, motion, boundary, fill=start_stop)     # lift-off and touch-down instants: double support
    return motion


PLANNER = Planner(
    name="double-support",
    summary="Furuta strategy III: strategy II plus a double-support phase, pendulum-length variation",
    params=PARAMS,
    run=on_twin(run),
)
