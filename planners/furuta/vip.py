"""Furuta strategy I: the virtual inverted pendulums, planner ``vip`` (Furuta Sec. 3.4, Eqs. 7–28).

Sagittal plane: the 5-link virtual inverted pendulum of :mod:`planners.furuta.five_link`
with the robot's own masses and lengths (lumped from the pinocchio model,
plus the flat swing foot's momentum — the same numbers as a direct
linearisation of the whole robot).  Constraints 1–3 (Eqs. 7–9): no ankle
torque, straight support knee, upright trunk; the swing leg follows Eqs.
10–11 with the design parameter θ5s.  Each step k solves Eq. 15 from its
initial state (θ1s = −θe,k−1, the mirror of the previous landing) with the
initial speed of Eq. 23 that ends the step at θ1(T) = θe,k = σ_k |θ1s|
(the reading of Eq. 23 explained in :mod:`planners.furuta.five_link`), so

* ``sigma`` (σ) = 1: every steady step repeats the previous one;
* σ > 1: each steady step is σ times longer than the one before (faster at
  a fixed period), σ < 1: shorter;
* starting and stopping ramp the lean over ``ramp_steps`` steps
  (Furuta Fig. 22: start, accelerate, steady, decelerate, stop): up from
  standing (the first step starts upright, θ1s = 0, where σ is undefined)
  and down to σ = 0 — the last step ends upright with the feet side by side,
  and a final double support brings the robot to rest.

The required initial speed θ̇1s of each step (Eq. 23) and the kicking force
``F = K_kick (θ̇1s − θ̇1(0))`` (Eq. 24) are reported per step in
``Motion.info["steps"]`` and as series; θ̇1(0) is the speed the touch-down
leaves: the angular momentum about the landing ankle is kept through the
exchange (``H_new = H_old + S M ż_G``, §B4.3 of docs/planner-math.md).  Eq. 24's gain
K_kick comes from the robot's own 5-link model (:func:`planners.furuta.five_link.kick_gain`):
Eq. 12 is linear, so the ankle push over ``kick_time`` that gives a step its missing speed is
u_k = γ (θ̇1s − θ̇1(0)), and K_kick = γ / L makes F the force at the hip (lever L)
whose moment is that push — F L = u_k, step by step (the paper gives no value for K_kick).
The push is applied as what it is, a moment of the support ankle during the
first ``kick_time`` of the step (longer when needed to keep its ZMP within
half the heel distance) (:func:`planners.furuta.five_link.kicked_step`):
the ZMP moves ``u_k / (M g)`` — a few millimetres — behind the ankle, then
Constraint 1 (no ankle torque) holds for the rest of the step.  An
impulsive kick would need a jump of angular momentum about the landing
foot that no floor force at the feet can give.

Lateral plane: the 1-link pendulum of Eqs. 25–28 (:mod:`planners.furuta.lateral_pendulum`)
on the same time frame 0 ≤ t ≤ T for every step (3-D walking by
synchronising the planes, end of Sec. 3.4), with ``α`` and ``q_m`` of the
robot; ``lateral_length_ratio`` lengthens the virtual pendulum (L = ratio ×
the robot's equivalent length), which moves the lateral ZMP inwards near
the support exchange.  Its default, 1.7, puts Mk.3's single-support ZMP at
0–19 mm inwards of the sole centre — Fig. 20's "0 to 20 mm in the lateral
plane" (with ratio 1 the ZMP stays within a few mm of the ankle).  Eq. 26's pelvis coupling (κ = 2/3) is applied with a
sin²(πt/T) fade, so that the pelvis is level — and both feet flat on the
floor — at the support exchange.

Two choices a kinematic plan needs (its ZMP is computed from the joint
trajectory, so an instantaneous change of a link's speed that the floor
cannot supply shows up as a ZMP far outside the feet):

* Eq. 10 (θ4 = θ1) gets the cubic term δ(t) with δ(0) = δ(T) = 0 and
  δ̇ = −2θ̇1 at both ends: the swing foot leaves and reaches the floor
  without horizontal speed (the legs are mirror images at both ends, as
  Eq. 10 wants; in between δ is a few degrees).
* The support exchange itself is an impact of the compass-gait kind (the
  hip's vertical speed reverses); its sample is labelled double support.

An addition, off by default (``swing_dwell`` = 0 is the paper's timing): with
straight legs at the exchange the swing sole rises only as the fourth power
of the time from lift-off, so it travels the last fifth of its way a
millimetre or two above the floor.  ``swing_dwell`` > 0 re-times its forward
travel so that it only rises and sinks at both ends of the single support
(the same height profile; :func:`planners.furuta.leg_geometry.hovering_swing`).
It changes the swing leg's motion, not Eqs. 15 and 23 or the model's ZMP
reference: the multi-body ZMP of the evaluation judges it.  In MuJoCo this
is what makes Mk.1 and Mk.4 walk their whole distance: their stance hip
roll gives way by a few degrees, the low sole scuffs and lands 70–110 ms
early and up to 27 mm short (their robot.toml sets 0.09 and 0.1; Mk.5 walks
at the paper's timing in its own setting, 0.7 s and 50 mm).

Walk: a double support of one period (the weight shift: both legs move as a
parallelogram from rest to the first step's initial state, a quintic so the
ZMP has no jump), the n steps (left foot first), and a final double support
of one period that brings the robot to rest.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from gait_designer.planners.common.context import PlanContext
from gait_designer.planners.common.default_search import searched, searched_defaults
from gait_designer.planners.common.gait import Footprint, Motion
from gait_designer.planners.common.params import Param, shared
from gait_designer.planners.common.planner import Planner
from gait_designer.planners.common.polynomials import hermite_rate_correction, quintic
from gait_designer.planners.errors import InfeasiblePlanError
from gait_designer.planners.furuta import five_link as fl
from gait_designer.planners.furuta import lateral_pendulum as la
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
    hovering_swing,
    leg_layout,
    other,
    require_hip_yaw,
    side_sign,
)
from gait_designer.planners.furuta.robot_defaults import vip_candidates
from gait_designer.planners.furuta.twin import on_twin
from gait_designer.planners.furuta.walk_assembly import PhaseMotion, assemble, feet_together, label_double
from gait_designer.planners.furuta.walk_timing import Phase, phase_samples, step_phases, turning_yaws

if TYPE_CHECKING:
    from gait_designer.robots import Robot

MAX_LEAN = math.radians(20.0)   # [rad] largest end-of-step lean of the support leg the linear model is used for

_DEFAULTS = searched_defaults("vip", vip_candidates, specs=lambda: PARAMS, run=lambda: PLANNER.run)
_SEARCHED = "the shortest period (from the size-scaled one up) with the longest lateral length that plans cleanly"

PARAMS: tuple[Param, ...] = (
    shared("n_steps", default=8, min=1),
    shared("step_length", default=0.04, max=0.1, help="steady step length: distance between successive footprints"),
    searched(shared("step_period", default=0.6, min=0.3, max=1.5,
                    help="duration T of one step, single plus double support: this strategy exchanges the "
                         "support at once, so one single support"),
             _DEFAULTS, _SEARCHED),
    Param("sigma", "σ", 1.0, 0.5, 1.5, 0.01, "",
          "Eqs. 21–23: end lean / start lean of each steady step; 1 steady, > 1 speeds up, < 1 slows down"),
    Param("ramp_steps", "Ramp steps", 2, 1, 8, 1, "",
          "steps to start (σ > 1 from standing) and to stop (σ down to 0)", integer=True),
    Param("theta5s", "θ5s", 30.0, 0.0, 70.0, 1.0, "deg", "swing-knee flexion amplitude θ5s of Eq. 11"),
    Param("swing_dwell", "Swing dwell", 0.0, 0.0, 0.2, 0.01, "",
          "share of the single support at each end in which the swing sole hovers without travelling forward (an "
          "addition to Eqs. 10-11; 0 = the paper's timing)"),
    searched(Param("lateral_length_ratio", "Lateral length", 1.7, 0.5, 3.0, 0.05, "",
                   "virtual lateral pendulum length / the robot's equivalent length (Eq. 28)"), _DEFAULTS, _SEARCHED),
    Param("kick_time", "Kick time", 0.05, 0.01, 0.5, 0.01, "s",
          "duration of the push of Eq. 24 (K_kick from the robot's 5-link model); lengthened when its ZMP "
          "would pass half the heel", scale="time"),
    shared("turn", min=-5.0, max=5.0,
           help="heading change per step [deg]; the pendulum planes turn with the support foot at each exchange"),
    shared("dt"),
)


def lean_schedule(n_steps: int, lean: float, sigma: float, ramp: int) -> np.ndarray:
    """End-of-step leans θe,k (k = 1 … n) [rad]: ramp up over ``ramp`` steps, steady steps scaled by σ (Eqs.
    21–23), ramp down to 0."""
    n, R = int(n_steps), max(1, int(ramp))
    env = np.array([min(1.0, k / R, (n - k) / R) for k in range(1, n + 1)])
    out = np.zeros(n)
    level, top = lean, None
    for i in range(n):
        if env[i] >= 1.0 - 1e-12:
            level = lean if top is None else level * sigma
            top = level
            out[i] = level
        elif top is None or i < R:
            out[i] = lean * env[i]
        else:
            out[i] = top * env[i]
    return out


def _step_sigma(leans: np.ndarray) -> list[float | None]:
    """Each step's σ = θe,k / θe,k−1 (Eqs. 21–23; None for the first step, which starts upright)."""
    prev = np.concatenate([[0.0], leans[:-1]])
    return [None if p <= 0 else float(e / p) for e, p in zip(leans, prev)]


def _com_velocity(p: fl.FiveLink, theta: np.ndarray, theta_dot: np.ndarray) -> np.ndarray:
    """(ẋ, ż) [m/s] of the lumped model's centre of mass (nonlinear kinematics, all masses)."""
    P = fl.levers(p)
    var = fl.W * theta
    rate = fl.W * theta_dot
    c, s = np.cos(var), np.sin(var)
    vx = np.einsum("i,ij,j->", p.mass, P[:, :, 0] * (-s) + P[:, :, 1] * c, rate)
    vz = np.einsum("i,ij,j->", p.mass, P[:, :, 0] * (-c) - P[:, :, 1] * s, rate)
    return np.array([vx, vz]) / p.total_mass


def _ankle_momentum(p: fl.FiveLink, theta_dot: np.ndarray) -> float:
    """Linearised angular momentum about the support ankle [kg m²/s] for link rates θ̇ (5,)."""
    return float(fl.W @ fl.mass_matrix(p) @ theta_dot + fl.foot_levers(p) @ (fl.W * theta_dot))


@dataclass
class _Design:
    """What every step of a walk shares: timing, Eq. 11's θ5s, the turn per step [rad], the leg length L, the
    end-of-step leans θe,k and their σ, the 5-link models and their coefficients (Eqs. 2, 18–20), the lateral
    models with the virtual pendulum's α (Eq. 28) and the kick's gain K_kick (Eq. 24)."""

    robot: Robot
    T: float
    n: int
    theta5s: float
    swing_dwell: float
    turn: float
    L: float
    lean: float
    leans: np.ndarray
    sigmas: list[float | None]
    models: dict[str, fl.FiveLink]
    coefs: dict[str, fl.Coefficients]
    lat: dict[str, la.LateralModel]
    alpha: dict[str, float]
    kick_time: float
    k_kick: float
    g: float
    sides: list[str]


def _design(robot: Robot, params: dict[str, Any]) -> _Design:
    """The walk's :class:`_Design`; raises :class:`InfeasiblePlanError` for leans beyond the linear model's range."""
    T = float(params["step_period"])
    n = int(params["n_steps"])
    sigma = float(params["sigma"])
    turn = math.radians(float(params["turn"]))
    require_hip_yaw(robot, turn)
    legs = {s: leg_layout(robot, s) for s in SIDES}
    L = min(legs[s].length for s in SIDES)
    S = float(params["step_length"])
    lean = math.asin(min(1.0, S / (2.0 * L)))
    leans = lean_schedule(n, lean, sigma, int(params["ramp_steps"]))
    if leans.max() > MAX_LEAN:
        k = int(np.argmax(leans > MAX_LEAN)) + 1
        raise InfeasiblePlanError(
            f"step {k} would need a lean of {math.degrees(leans.max()):.1f}° "
            f"(step {2 * L * math.sin(leans.max()) * 1000:.0f} mm); "
            f"the 5-link model is kept below {math.degrees(MAX_LEAN):.0f}°: lower step_length, σ or n_steps")
    models = {s: fl.five_link_from_robot(robot, s) for s in SIDES}
    coefs = {s: fl.coefficients(models[s]) for s in SIDES}
    lat = {s: la.lateral_model(robot, s, la.KAPPA_EQ31) for s in SIDES}
    ratio = float(params["lateral_length_ratio"])
    kick_time = float(params["kick_time"])
    first = "left"
    theta5s = math.radians(float(params["theta5s"]))
    return _Design(robot=robot, T=T, n=n, theta5s=theta5s, swing_dwell=float(params["swing_dwell"]), turn=turn,
                   L=L, lean=lean,
                   leans=leans, sigmas=_step_sigma(leans), models=models, coefs=coefs, lat=lat,
                   alpha={s: lat[s].alpha / math.sqrt(ratio) for s in SIDES}, kick_time=kick_time,
                   k_kick=fl.kick_gain(coefs[first], theta5s, T, kick_time) / L,
                   g=models["left"].gravity,
                   sides=[first if k % 2 == 0 else other(first) for k in range(n)])


@dataclass
class _Carry:
    """What a step hands to the next: the lean θe it ended with, and its last state (θ, θ̇) (B1)."""

    theta_end: float = 0.0
    state: dict[str, np.ndarray] | None = None


def _support_leg(d: _Design, k: int, tt: np.ndarray, carry: _Carry,
                 log: FootLog) -> tuple[tuple[np.ndarray, np.ndarray, np.ndarray], dict[str, float]]:
    """θ1, θ̇1, θ̈1 of step ``k``'s support leg (Eq. 15) and its kick.

    The step starts at θ1s = −θe,k−1 and must end at θe,k: Eq. 23 gives the
    initial speed that does it.  The first step gets it from the start double
    support; every other one starts with the speed the touch-down leaves
    (:func:`_natural_speed`) and is pushed by the support ankle for
    ``kick_time`` (Eq. 24, :func:`planners.furuta.five_link.kicked_step`),
    lengthened until the push's ZMP stays within half the heel distance.
    """
    robot, T, theta5s = d.robot, d.T, d.theta5s
    sup = d.sides[k]
    c = d.coefs[sup]
    th1s = -carry.theta_end
    th_end = float(d.leans[k])
    w0 = fl.initial_speed(c, theta5s, T, th1s, th_end)            # Eq. 23
    tk = d.kick_time
    if k == 0:
        w_natural, u_kick = w0, 0.0           # the start double support gives the first step its speed
        angles = fl.theta1(c, theta5s, T, th1s, w0, tt)
    else:
        w_natural = _natural_speed(d.models, d.sides[k - 1], carry.state, log.prints, sup)
        while True:   # lengthen the push until its ZMP stays within half the heel distance
            u_kick, traj = fl.kicked_step(c, theta5s, T, th1s, w_natural, th_end, tk)
            if abs(u_kick) <= 0.25 * robot.sole_length * robot.mass * d.g or tk >= 0.5 * T:
                break
            tk = min(0.5 * T, 1.25 * tk)
        angles = traj(tt)
    kick = {"th1s": th1s, "th_end": th_end, "w0": w0, "w_natural": float(w_natural), "u_kick": float(u_kick),
            "tk": tk, "force": u_kick / d.L}    # Eq. 24: K_kick (θ̇1s − θ̇1(0)) = u_k / L (five_link.kick_gain)
    return angles, kick


def _swing_leg(d: _Design, sup: str, th1: np.ndarray, dth1: np.ndarray,
               tt: np.ndarray) -> tuple[np.ndarray, tuple[np.ndarray, np.ndarray]]:
    """The link angles θ (N, 5) of a step from the support leg's θ1 (Constraints 2–3: θ2 = θ1, θ3 = 0): the swing
    leg by Eq. 10 (θ4 = θ1, plus :func:`planners.common.polynomials.hermite_rate_correction`) and Eq. 11
    (θ5 = θ4 − φ), hovering at both ends for ``swing_dwell`` (:func:`planners.furuta.leg_geometry.hovering_swing`);
    also the rates (δ̇, φ̇) of Eqs. 10–11, whose last values give the landing state — the same with the hover (the
    ankle lands at the same place with the same speed relative to the hip: none forward, Eq. 11's downward)."""
    T = d.T
    phi, dphi, _ = fl.swing_flexion(d.theta5s, T, tt)
    dl, ddl, _ = hermite_rate_correction(-2.0 * float(dth1[0]), -2.0 * float(dth1[-1]), T, tt)
    theta = np.column_stack([th1, th1, np.zeros_like(th1), th1 + dl, th1 + dl - phi])
    if d.swing_dwell > 0.0:
        theta = hovering_swing(leg_layout(d.robot, sup), leg_layout(d.robot, other(sup)), theta, tt / T,
                               d.swing_dwell)
    return theta, (ddl, dphi)


def _step_info(d: _Design, k: int, kick: dict[str, float], th1: np.ndarray, pr: Footprint,
               land: Footprint) -> dict[str, Any]:
    """Step ``k``'s entry of ``info["steps"]``: σ, the leans, the speeds of Eq. 23, the kick of Eq. 24, the step
    length, the constants of Eqs. 12–14 and 18–20."""
    robot, c = d.robot, d.coefs[d.sides[k]]
    K1, K2, K3 = fl.k_constants(c, d.theta5s, d.T)
    return {
        "step": k + 1, "support": d.sides[k], "sigma": d.sigmas[k], "theta1s_deg": math.degrees(kick["th1s"]),
        "theta1_end_deg": math.degrees(kick["th_end"]), "theta1_T_model_deg": math.degrees(float(th1[-1])),
        "dtheta1s_rad_s": kick["w0"], "dtheta1_0_rad_s": kick["w_natural"], "kick_force_N": kick["force"],
        "kick_moment_Nm": kick["u_kick"], "kick_time_s": kick["tk"],
        "kick_zmp_offset_m": float(-kick["u_kick"] / (robot.mass * d.g)), "step_length_m": stride_along(pr, land),
        "K1": K1, "K2": K2, "K3": K3, "eq13": fl.eq13(c, d.theta5s, d.T),
    }


def _plan_step(d: _Design, k: int, tau: np.ndarray, carry: _Carry,
               log: FootLog) -> tuple[PhaseMotion, dict[str, Any], Footprint, _Carry, dict[str, Any]]:
    """Step ``k`` at times ``tau`` [s]: the sagittal 5-link pendulum (:func:`_support_leg`, :func:`_swing_leg`), the
    lateral pendulum of Eqs. 25–28 (:func:`_lateral_step`) with Eq. 26's pelvis coupling faded
    (:func:`planners.furuta.lateral_pendulum.pelvis_fade`), the
    feet turning by ``turn`` (the pelvis keeping their mean heading).

    Returns its motion, its ``info`` entry, the landing print, what the next step needs and the end rates
    (``first``/``last``: the states the start and stop double supports join).
    """
    robot, T, n = d.robot, d.T, d.n
    sup = d.sides[k]
    sw = other(sup)
    tt = np.concatenate([tau, [T]])
    (th1, dth1, ddth1), kick = _support_leg(d, k, tt, carry, log)
    theta, (ddl, dphi) = _swing_leg(d, sup, th1, dth1, tt)
    phi1, dphi1, ddphi1 = _lateral_step(d.lat[sup].q_m, d.alpha[sup], T, tt, first=k == 0, last=k == n - 1,
                                        rest=la.rest_lean(robot, d.lat[sup]))
    rho = side_sign(sup) * phi1
    beta = (1.0 - la.KAPPA_EQ26) * rho * la.pelvis_fade(tt / T, rest=k == 0 or k == n - 1)
    pr = log.prints[sup]
    yaw_sw, yaw_pel = turning_yaws(pr.yaw, log.prints[sw].yaw, pr.yaw + (d.turn if k < n - 1 else 0.0), tt / T)
    q = single_support_joints(robot, sup, theta, roll_support=rho, roll_swing=beta + rho, pelvis_roll=beta,
                              pelvis_yaw=yaw_pel, support_yaw=pr.yaw, swing_yaw=yaw_sw)
    R_s, p_s = sole_pose(np.full(tt.size, pr.x), np.full(tt.size, pr.y), np.full(tt.size, pr.yaw))
    base = base_on_support(robot, q, sup, R_s, p_s)
    land = landing_print(robot, base, q, sw)
    state = {"theta": theta[-1], "theta_dot": np.array([dth1[-1], dth1[-1], 0.0, dth1[-1] + ddl[-1],
                                                          dth1[-1] + ddl[-1] - dphi[-1]])}
    sigma = d.sigmas[k]
    series = {
        "theta1_deg": np.degrees(th1[:-1]), "phi1_deg": np.degrees(phi1[:-1]),
        "sigma": np.full(tau.size, np.nan if sigma is None else sigma),
        "dtheta1s_required": np.full(tau.size, kick["w0"]),
    }
    u_lat = la.model_moment(d.lat[sup], phi1[:-1], ddphi1[:-1])
    u_sag = np.where(tau < kick["tk"], kick["u_kick"], 0.0) if k > 0 else np.zeros(tau.size)
    zref = zmp_in_world(pr, -u_sag / (robot.mass * d.g), -u_lat / (robot.mass * d.g))
    ends = {"first": ((0.0, kick["w0"], float(ddth1[0])), (float(phi1[0]), 0.0, 0.0)),
            "last": (float(dth1[-1]), float(ddth1[-1]), float(phi1[-1]))}
    return (PhaseMotion(sup, base[:-1], q[:-1], zref, series), _step_info(d, k, kick, th1, pr, land), land,
            _Carry(kick["th_end"], state), ends)


def run(robot: Robot, params: dict[str, Any], ctx: PlanContext) -> Motion:
    """Plan the walk (module docstring)."""
    dt = float(params["dt"])
    d = _design(robot, params)
    T, n = d.T, d.n
    ctx.check()
    phases = step_phases(n, T, T, 0.0, T)
    t, idx, boundary = phase_samples(phases, dt)
    log = FootLog(robot)
    motions: list[PhaseMotion] = []
    steps_info: list[dict[str, Any]] = []
    carry = _Carry()
    for k in range(n):
        ctx.check()
        ph = phases[k + 1]
        motion, info, land, carry, ends = _plan_step(d, k, t[idx[k + 1]] - ph.t0, carry, log)
        motions.append(motion)
        steps_info.append(info)
        log.step(other(d.sides[k]), land, ph.t0, ph.t1)
        if k == 0:
            first_ends = ends["first"]
        ctx.report((k + 1) / (n + 2), f"step {k + 1} of {n}")
    footsteps = log.close(phases[-1].t1)
    # start and stop: both legs move as a parallelogram (feet side by side)
    sag0, lat0 = first_ends
    last = ends["last"]
    start = _parallel_phase(robot, standing_prints(robot)[d.sides[0]], t[idx[0]], T, ((0.0, 0.0, 0.0), sag0),
                            ((0.0, 0.0, 0.0), lat0))
    stop = _parallel_phase(robot, log.prints[d.sides[-1]], t[idx[-1]] - phases[-1].t0, T,
                           ((0.0, last[0], last[1]), (0.0, 0.0, 0.0)), ((last[2], 0.0, 0.0), (0.0, 0.0, 0.0)))
    motion = assemble(robot, dt, [start] + motions + [stop], footsteps, _walk_info(d, phases, steps_info))
    _finish(robot, motion, boundary, steps_info, phases)
    return motion


def _walk_info(d: _Design, phases: list[Phase], steps_info: list[dict[str, Any]]) -> dict[str, Any]:
    """``Motion.info``: the steps, K_kick, the lean and leg length, the models' constants (5-link: Eqs. 2, 18–20;
    lateral: Eq. 28's α and length), a steady cycle and the single supports."""
    n, T, g, coefs, lat, alpha = d.n, d.T, d.g, d.coefs, d.lat, d.alpha
    info = {
        "strategy": "I (virtual inverted pendulums)", "steps": steps_info, "k_kick_N_s_per_rad": d.k_kick,
        "lean_deg": math.degrees(d.lean), "leg_length_m": d.L,
        "five_link": {s: {"a": coefs[s].a, "b": coefs[s].b, "c_m": coefs[s].c_m, "d_g": coefs[s].d_g,
                          "g0": coefs[s].g0, "K3": coefs[s].K3} for s in SIDES},
        "lateral": {s: {"alpha": alpha[s], "q_m_deg": math.degrees(lat[s].q_m), "length_m": g / alpha[s] ** 2,
                        "robot_length_m": lat[s].length} for s in SIDES},
        "cycle_s": [phases[min(3, n)].t0, phases[min(3, n)].t0 + 2 * T] if n >= 5 else None,
        "single_support_s": [[ph.t0, ph.t1] for ph in phases if ph.kind == "single"],
    }
    if info["cycle_s"] is None:
        del info["cycle_s"]
    return info


def _lateral_step(q_m: float, alpha: float, T: float, t: np.ndarray, first: bool, last: bool,
                  rest: float = math.inf) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """φ1 of one step: Eq. 25, except that the first step starts and the last one ends at the mid-step lean at rest.

    From rest the robot cannot reach the exchange speed of Eq. 25 within its
    feet, so the start double support shifts the weight to the mid-step lean
    ``q0 − q_m`` and the first step leaves it by a quintic that joins Eq. 25's
    exchange state at t = T (and the last step mirrors it).  At rest the ZMP
    is under the centre of mass, so that lean is kept within the sole:
    ψ ≤ ``rest`` (:func:`planners.furuta.lateral_pendulum.rest_lean`).  On Mk.1,
    Mk.2, Mk.3 and Mk.5 Eq. 25's apex lies there; Mk.4 and HOAP-1 at 0.6 s
    stand 0.3° and 1.1° further over the foot, and a robot whose hips are far
    apart for its soles (Unitree G1: the apex of a 1 s step puts the COG 43 mm
    inwards of an ankle with 30 mm of sole) much further, before it lifts the
    other foot.
    """
    phi, dphi, ddphi = la.pendulum_roll(q_m, alpha, T, t)
    if not (first or last):
        return phi, dphi, ddphi
    apex = min(float(la.pendulum_roll(q_m, alpha, T, np.array([T / 2]))[0][0]), min(rest, q_m) - q_m)
    e0 = [float(v[0]) for v in la.pendulum_roll(q_m, alpha, T, np.array([0.0]))]
    e1 = [float(v[0]) for v in la.pendulum_roll(q_m, alpha, T, np.array([T]))]
    s0 = (apex, 0.0, 0.0) if first else tuple(e0)
    s1 = (apex, 0.0, 0.0) if last else tuple(e1)
    x, v, a = quintic(s0, s1, T, t)
    return x.ravel(), v.ravel(), a.ravel()


def _natural_speed(models: dict[str, fl.FiveLink], prev_sup: str, state: dict[str, np.ndarray],
                   prints: dict[str, Footprint], sup: str) -> float:
    """θ̇1(0) after touch-down: the angular momentum about the landing ankle is kept (docs/planner-math.md §B4.3)."""
    p_old = models[prev_sup]
    H_old = _ankle_momentum(p_old, state["theta_dot"])
    v = _com_velocity(p_old, state["theta"], state["theta_dot"])
    stance = math.hypot(prints[sup].x - prints[prev_sup].x, prints[sup].y - prints[prev_sup].y)
    H_new = H_old + stance * p_old.total_mass * v[1]
    p_new = models[sup]
    # just after touch-down the new swing leg moves parallel to the support leg (θ̇4 = θ̇5 = −θ̇1)
    unit = np.array([1.0, 1.0, 0.0, -1.0, -1.0])
    return H_new / _ankle_momentum(p_new, unit)


def _parallel_phase(robot: Robot, print_: Footprint, tau: np.ndarray, duration: float, sag: tuple,
                    lat: tuple) -> PhaseMotion:
    """A double support with the feet side by side on the support print ``print_``: both legs straight and
    parallel, quintic in θ1 (``sag`` = its start and end states) and φ1 (``lat``)."""
    th1, dth1, ddth1 = quintic(sag[0], sag[1], duration, tau)
    ph1, dph1, ddph1 = quintic(lat[0], lat[1], duration, tau)
    th1, ph1 = th1.ravel(), ph1.ravel()
    theta = np.column_stack([th1, th1, np.zeros_like(th1), -th1, -th1])
    return feet_together(robot, print_, theta, ph1, {"theta1_deg": np.degrees(th1), "phi1_deg": np.degrees(ph1)})


def _finish(robot: Robot, motion: Motion, boundary: np.ndarray, steps_info: list, phases: list[Phase]) -> None:
    """Label the exchange instants double support, fill the double-support ZMP reference, add the kick series."""
    label_double(robot, motion, boundary)
    kick = np.zeros(motion.n)
    for info, ph in zip(steps_info, [p for p in phases if p.kind == "single"]):
        i = int(round(ph.t0 / motion.dt))
        if 0 <= i < motion.n:
            kick[i] = info["kick_force_N"]
    motion.series["kick_force_N"] = kick


PLANNER = Planner(
    name="vip",
    summary="Furuta strategy I: 5-link virtual inverted pendulum (sagittal) + 1-link lateral pendulum, σ",
    params=PARAMS,
    run=on_twin(run),
)
