"""Furuta strategy IV: the multi-phase gait with its inherently ZMP-stable toe phase, planner ``multiphase`` (Sec. 3.7).

Each step has four phases (Fig. 18):

* **II, sole support** — the support sole flat, its ankle free: the support
  leg's shank and thigh follow Eq. 29 from the state the double support
  produced to the transition state (θ_sf, θ̇_sf) (the leg turning as one link,
  its knee flexed by ``knee_bend``), during the first ``transition`` of the
  single support;
* **III, toe support** — the support ankle is locked: the sole turns about
  its toe edge and the robot falls forward as the single-link pendulum of
  Fig. 19 about the toe (ankle and knee keep their angles, the hip keeps the
  trunk upright), linearised on the robot itself (:func:`toe_mode`: the
  robot's inertia about the toe, larger than M L_t², sets its speed).  The transition is the
  inelastic collision of Eq. 35,
  ``θ̇_ti = (L_s/L_t) cos(θ_ti − θ_sf) θ̇_sf``; the ZMP sits on the toe edge, so
  the swing foot may be re-aimed freely: a step length changed in the middle
  of this phase (``step_length_change`` at step ``change_step``, Fig. 26:
  60 → 80 mm) re-plans the swing path from its current position and speed,
  and the following steps keep the new length;
* **IV, shock absorbing** and **I, accelerating** — one double support (the
  rear sole still on its toe, the front one flat), the waist moving as the
  single-link pendulum on the hull of the feet with its length varied to
  give the next sole support its state (:mod:`planners.double_support`):
  its exit speed is the one that brings the waist to the transition point
  at the transition speed over the double and the sole phases (constant
  acceleration), which keeps the walk's speed at step length / period.

Angular momentum (Eqs. 34–40)
-----------------------------
With the whole mass M_m at the centre of mass, z_g its height, d the toe
ahead of the ankle and h the ankle's height (Fig. 19): L_s the ankle→COM
and L_t the toe→COM distances, θ_sf and θ_ti their angles from the vertical
at the transition (Eq. 37: θ_sf = atan((z_g tan θ_ti + d)/(z_g − h))),

* lower bound (Eq. 36), to pass over the toe with the energy E_m left:
  θ̇_sf > √(2 {g L_t (1 − cos θ_ti) + E_m/M_m}) / (L_s cos(θ_ti − θ_sf));
* upper bound, no lift-off (Eq. 38, v²/L < g): θ̇_sf < √(g/L_s) if
  L_s cos²(θ_sf − θ_ti) ≤ L_t (Eq. 39), else θ̇_sf < √(g L_t)/(L_s cos(θ_sf −
  θ_ti)) (Eq. 40, printed with θ̇_t; it bounds the sole-phase rate θ̇_s).

The angular momentum about the ankle is H = M_m L_s² θ̇_s.  Each step's
θ̇_sf is placed at ``momentum_ratio`` between the bounds; ``info["steps"]``
and the series ``angular_momentum`` / ``angular_momentum_low`` /
``angular_momentum_high`` give the single-link model's momentum of the
planned centre of mass (about the ankle, about the toe in the toe phase)
and the bounds, and
``angular_momentum_measured`` the whole robot's angular momentum about the
support ankle (pinocchio's centroidal momentum of the planned motion) at
each transition.  The sole pitch of the toe phase is in the series
``<side>_sole_pitch`` (positive: heel up); the feet rows stay the sole
centre x y z and yaw.
"""
from __future__ import annotations

import math
from typing import Any

import numpy as np
import pinocchio as pin

from robots.ik import leg_ik
from robots.kinematics import center_of_mass
from robots.rotations import base_to_pinocchio
from robots.zmp import zmp_from_com

from . import lateral as la
from .context import PlanContext
from .cubic import cubic, quintic
from .double_support import (
    DSContext, _cosh, _reorder, _support_state, _waist_state, crouch_angles, crouch_shift, lateral_apex,
    solve_double_support, support_angles,
)
from .errors import InfeasiblePlanError, ParamError
from .gait import Footstep, Motion
from .params import Param, shared
from .pendulum_gait import (
    SIDES, Footprint, Phase, Segment, assemble, base_on_support, leg_layout, other, phase_samples, side_sign,
    single_support_joints, sole_pose, standing_prints,
)
from .registry import Planner

PARAMS: tuple[Param, ...] = (
    shared("n_steps", default=8, min=2),
    shared("step_length", default=0.06, min=0.02, max=0.1),
    shared("step_period", default=0.5, min=0.4, max=1.5, help="duration T of one step: single plus double support"),
    shared("double_support_ratio", default=0.2, min=0.1, max=0.5),
    Param("transition", "Sole → toe", 0.7, 0.4, 0.9, 0.01, "",
          "fraction of the single support spent on the sole before the ankle locks (Fig. 26: 0.45 s)"),
    Param("transition_offset", "Transition point", 0.9, 0.3, 0.98, 0.01, "",
          "hip ahead of the support ankle at the transition, as a fraction of the ankle–toe distance"),
    Param("momentum_ratio", "Momentum", 0.02, 0.0, 0.95, 0.01, "",
          "angular momentum at the transition, as a fraction from the lower (Eq. 36) to the upper bound (Eqs. 39–40)"),
    Param("apex_energy", "E_m", 0.0, 0.0, 0.2, 0.005, "J", "energy left at the top of the toe pendulum (Eq. 34)"),
    Param("step_length_change", "New step length", 0.08, 0.02, 0.1, 0.002, "m",
          "step length taken from the middle of the toe phase of step change_step on (Fig. 26)"),
    Param("change_step", "Change at step", 0, 0, 40, 1, "", "step whose toe phase changes the step length (0: never)",
          integer=True),
    Param("knee_bend", "Knee bend", 20.0, 5.0, 45.0, 1.0, "deg", "support-knee flexion in the sole phase and at touch-down"),
    shared("swing_height", default=0.012, max=0.04),
    shared("dt"),
)


def momentum_bounds(M: float, g: float, z_g: float, d: float, h: float, theta_ti: float,
                    energy: float = 0.0) -> dict[str, float]:
    """Eqs. 36–40 for the transition geometry: the bounds on θ̇_sf [rad/s] and on H = M L_s² θ̇ [kg m²/s]."""
    theta_sf = math.atan((z_g * math.tan(theta_ti) + d) / (z_g - h))          # Eq. 37
    L_s = math.hypot(z_g * math.tan(theta_ti) + d, z_g - h)
    L_t = z_g / math.cos(theta_ti)
    c = math.cos(theta_ti - theta_sf)
    low = math.sqrt(2.0 * (g * L_t * (1.0 - math.cos(theta_ti)) + energy / M)) / (L_s * c)   # Eq. 36
    if L_s * c * c <= L_t:
        high, which = math.sqrt(g / L_s), "Eq. 39"
    else:
        high, which = math.sqrt(g * L_t) / (L_s * c), "Eq. 40"
    scale = M * L_s ** 2
    return {"theta_sf": theta_sf, "theta_ti": theta_ti, "L_s": L_s, "L_t": L_t, "rate_low": low, "rate_high": high,
            "H_low": scale * low, "H_high": scale * high, "upper": which}


def collision_rate(L_s: float, L_t: float, theta_ti: float, theta_sf: float, rate_sf: float) -> float:
    """Eq. 35: θ̇_ti after the ankle locks."""
    return L_s / L_t * math.cos(theta_ti - theta_sf) * rate_sf


def _com_relative(robot: Any, q: np.ndarray, base: np.ndarray, point: np.ndarray) -> np.ndarray:
    return center_of_mass(robot, base, q) - point[None, :]


def toe_mode(robot: Any, support: str, theta: np.ndarray, toe: float, eps: float = 1e-5) -> tuple[float, float, float]:
    """The robot's toe pendulum at posture ``theta`` (5,): ``(ω_t² [1/s²], β_eq [rad], k = dθ_t/dβ)``.

    The support sole pitches by β about its toe edge with the ankle and knee
    locked and the hip keeping the trunk upright (the swing leg rides along);
    pinocchio gives the angular momentum about the toe per unit β̇ (a_t) and the
    gravity moment ``b_t (β − β_eq)``, so that β̈ = ω_t² (β − β_eq), ω_t² = b_t / a_t.
    ``k`` relates β to the toe→COM angle θ_t of Eq. 34.
    """
    model = robot.model
    data = model.createData()
    sole = leg_layout(robot, support).sole
    toe_pt = sole + np.array([toe, 0.0, 0.0])

    def config(beta: float) -> np.ndarray:
        th = np.array(theta, dtype=float)[None, :].copy()
        th[0, 0] += beta
        th[0, 1] += beta
        q = single_support_joints(robot, support, th, support_pitch=np.array([beta]))
        R, p = sole_pose(np.array([sole[0]]), np.array([sole[1]]), np.array([0.0]), np.array([beta]), toe)
        p[:, 2] = sole[2]
        b = base_on_support(robot, q, support, R, p)
        return base_to_pinocchio(b, q)[0]

    q0 = config(0.0)
    v = pin.difference(model, config(-eps), config(eps)) / (2 * eps)
    pin.computeCentroidalMomentum(model, data, q0, v)
    c = np.array(data.com[0])
    a_t = float(data.hg.angular[1] + np.cross(c - toe_pt, data.hg.linear)[1])
    cx = lambda b: float(pin.centerOfMass(model, data, config(b))[0] - toe_pt[0])  # noqa: E731
    cz = lambda b: float(pin.centerOfMass(model, data, config(b))[2] - toe_pt[2])  # noqa: E731
    dcx = (cx(eps) - cx(-eps)) / (2 * eps)
    b_t = robot.mass * float(-model.gravity.linear[2]) * dcx
    beta_eq = -cx(0.0) / dcx
    ang = lambda b: math.atan2(cx(b), cz(b))  # noqa: E731
    k = (ang(eps) - ang(-eps)) / (2 * eps)
    return b_t / a_t, beta_eq, k


LOCK_TIME = 0.03      # [s] the ankle comes to its lock over this time (the collision of Eq. 35, spread)
SOLE_END_INSET = 0.002  # [m] the sole phase's ZMP arrives this far behind the toe edge
TOE_INSET = 0.0002  # [m] the toe phase's ZMP this far behind the toe edge


def _inner(layout, kappa):
    """Angle [rad] between the shank and the ankle→hip line of a leg with the knee flexed by ``kappa``."""
    return np.arctan2(layout.thigh * np.sin(kappa), layout.shank + layout.thigh * np.cos(kappa))


def pivot_model(robot: Any, support: str, theta: np.ndarray, toe: float, eps: float = 1e-5) -> dict[str, float]:
    """The robot about floor points at posture ``theta`` (5,): angular momenta per unit rate and COM levers."""
    model = robot.model
    data = model.createData()
    sole = leg_layout(robot, support).sole
    S, Tp = sole.copy(), sole + np.array([toe, 0.0, 0.0])

    def config(dpsi: float, beta: float) -> np.ndarray:
        th = np.array(theta, dtype=float)[None, :].copy()
        th[0, 0] += dpsi + beta
        th[0, 1] += dpsi + beta
        q = single_support_joints(robot, support, th, support_pitch=np.array([beta]))
        R, p = sole_pose(np.array([sole[0]]), np.array([sole[1]]), np.array([0.0]), np.array([beta]), toe)
        p[:, 2] = sole[2]
        return base_to_pinocchio(base_on_support(robot, q, support, R, p), q)[0]

    q0 = config(0.0, 0.0)

    def H(v, P):
        pin.computeCentroidalMomentum(model, data, q0, v)
        c = np.array(data.com[0])
        return float(data.hg.angular[1] + np.cross(c - P, data.hg.linear)[1])

    v_psi = pin.difference(model, config(-eps, 0.0), config(eps, 0.0)) / (2 * eps)
    v_beta = pin.difference(model, config(0.0, -eps), config(0.0, eps)) / (2 * eps)
    cx = lambda a, b: float(pin.centerOfMass(model, data, config(a, b))[0])  # noqa: E731
    return {"a_sole": H(v_psi, S), "a_lock": H(v_psi, Tp), "a_toe": H(v_beta, Tp),
            "x_psi": (cx(eps, 0.0) - cx(-eps, 0.0)) / (2 * eps), "x_beta": (cx(0.0, eps) - cx(0.0, -eps)) / (2 * eps),
            "u0": cx(0.0, 0.0) - S[0], "mass": robot.mass, "g": float(-model.gravity.linear[2])}


def _sagittal_single(pv, layout, s0, toe_phase, T_s, T_toe, psi_sf, rate_sf, bend, toe, tt, M, g, lock, d_tau=None, d_val=None):
    th1_0, th2_0, w1_0, w2_0 = s0
    kap0, dkap0 = th1_0 - th2_0, w1_0 - w2_0
    inner0 = float(_inner(layout, kap0))
    eps = 1e-6
    dinner = float((_inner(layout, kap0 + eps) - _inner(layout, kap0 - eps)) / (2 * eps))
    psi0, dpsi0 = th1_0 - inner0, w1_0 - dinner * dkap0
    w2s = M * g * pv["x_psi"] / pv["a_sole"]
    X = pv["x_psi"]
    u_of = lambda psi: pv["u0"] + X * (psi - psi_sf)  # noqa: E731
    sole = tt < T_s - 1e-9 if toe_phase else np.ones(tt.size, dtype=bool)
    th1 = np.zeros(tt.size); th2 = np.zeros(tt.size); pitch = np.zeros(tt.size); H = np.zeros(tt.size)
    if toe_phase:
        end = (pv["u0"], X * rate_sf)
        z_end = toe - SOLE_END_INSET
    else:
        end = (u_of(0.0), 0.0)
        z_end = end[0]
    ts = tt[sole]
    dist = None if d_tau is None else (d_tau, d_val)
    u, du, _, zp = sole_bvp(w2s, T_s, (u_of(psi0), X * dpsi0), end, z_end, ts, dist)
    target = np.zeros(tt.size)
    target[sole] = zp
    kap = cubic(kap0, dkap0, bend, 0.0, T_s, ts)[0].ravel()
    psi = psi_sf + (u - pv["u0"]) / X
    th1[sole] = psi + _inner(layout, kap)
    th2[sole] = th1[sole] - kap
    H[sole] = pv["a_sole"] * du / X
    if toe_phase:
        tl = tt[~sole] - T_s
        inb = tl < lock
        psi_a = np.where(inb, psi_sf + rate_sf * (tl - tl ** 2 / (2 * lock)), psi_sf + rate_sf * lock / 2)
        a_t = pv["a_toe"]
        w2t = M * g * pv["x_beta"] / a_t
        g0 = pv["u0"] - toe
        f = np.array([M * g * g0 + pv["a_lock"] * rate_sf / lock, M * g * X * rate_sf, -M * g * X * rate_sf / (2 * lock)]) / a_t
        b1, v1, _ = poly_pendulum(w2t, 0.0, 0.0, f, np.minimum(tl, lock))
        F = M * g * (g0 + X * rate_sf * lock / 2) / a_t
        b2, v2, _ = poly_pendulum(w2t, float(b1[-1]) if False else 0.0, 0.0, [F], np.maximum(tl - lock, 0.0))
        # continuity at the end of the blend
        bl, vl, _ = poly_pendulum(w2t, 0.0, 0.0, f, np.array([lock]))
        b2, v2, _ = poly_pendulum(w2t, float(bl[0]), float(vl[0]), [F], np.maximum(tl - lock, 0.0))
        beta = np.where(inb, b1, b2)
        rate = np.where(inb, v1, v2)
        gain = M * g / a_t
        if d_tau is None:
            dd = np.zeros(2)
            dt_, dv_ = np.array([0.0, 1.0]), dd
        else:
            dt_, dv_ = d_tau - T_s, d_val
        bi, vi = forced_response(w2t, gain, dt_, dv_ + TOE_INSET, tl)
        beta, rate = beta + bi, rate + vi
        target[~sole] = toe - TOE_INSET
        th1[~sole] = psi_a + beta + float(_inner(layout, bend))
        th2[~sole] = th1[~sole] - bend
        pitch[~sole] = beta
        H[~sole] = a_t * rate
    return th1, th2, pitch, H, target


def poly_pendulum(w2: float, x0: float, v0: float, poly: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """x, ẋ, ẍ of ``ẍ = ω² x + f(t)``, ``f = Σ poly[k] tᵏ``, from ``(x0, v0)`` at t = 0 (ω² > 0)."""
    P = np.polynomial.Polynomial(np.asarray(poly, dtype=float))
    part = P * 0.0
    term, scale = P, 1.0 / w2
    while term.degree() > 0 or abs(term.coef[0]) > 0:
        part = part - term * scale
        term, scale = term.deriv(2), scale / w2
        if term.degree() == 0 and abs(term.coef[0]) == 0:
            break
    w = math.sqrt(w2)
    t = np.asarray(t, dtype=float)
    c = x0 - part(0.0)
    d = (v0 - part.deriv(1)(0.0)) / w
    ch, sh = np.cosh(w * t), np.sinh(w * t)
    x = part(t) + c * ch + d * sh
    v = part.deriv(1)(t) + w * (c * sh + d * ch)
    a = part.deriv(2)(t) + w2 * (c * ch + d * sh)
    return x, v, a


def forced_response(w2: float, gain: float, t_d: np.ndarray, d: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """x, ẋ of ``ẍ = ω² x + gain · d(t)`` from rest at t = 0, ``d`` sampled at ``t_d`` (linear in between)."""
    w = math.sqrt(w2)
    t = np.asarray(t, dtype=float)
    top = max(float(t.max()), 1e-9)
    s = np.linspace(0.0, top, 8 * max(len(t_d), 8) + 1)
    ds = np.interp(s, t_d, d)
    fc, fs = np.cosh(w * s) * ds, np.sinh(w * s) * ds
    h = s[1] - s[0]
    Ic = np.concatenate([[0.0], np.cumsum(0.5 * h * (fc[1:] + fc[:-1]))])
    Is = np.concatenate([[0.0], np.cumsum(0.5 * h * (fs[1:] + fs[:-1]))])
    ic, is_ = np.interp(t, s, Ic), np.interp(t, s, Is)
    ch, sh = np.cosh(w * t), np.sinh(w * t)
    return gain / w * (sh * ic - ch * is_), gain * (ch * ic - sh * is_)


def sole_bvp(w2: float, T: float, start: tuple[float, float], end: tuple[float, float], z_end: float,
             t: np.ndarray, dist: tuple[np.ndarray, np.ndarray] | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The sole phase as ``ü = ω² (u − z)`` from ``start`` = (u, u̇) to ``end`` in ``T``, ZMP ``z(s) = z_end + c2 s² + c3 s³``
    with s = 1 − t/T (the ZMP arrives at ``z_end`` at rest); returns u, u̇, ü, z at ``t``."""
    w = math.sqrt(w2)
    def basis(k):
        # z = s^k and its particular solution u = z + z''/ω², as polynomials in t
        s = np.polynomial.Polynomial([1.0, -1.0 / T])
        z = s ** k
        return z, z + z.deriv(2) / w2
    b2, b3 = basis(2), basis(3)
    ch, sh = math.cosh(w * T), math.sinh(w * T)
    A = np.array([[b2[1](0.0), b3[1](0.0), 1.0, 0.0],
                  [b2[1].deriv(1)(0.0), b3[1].deriv(1)(0.0), 0.0, w],
                  [b2[1](T), b3[1](T), ch, sh],
                  [b2[1].deriv(1)(T), b3[1].deriv(1)(T), w * sh, w * ch]])
    t = np.asarray(t, dtype=float)
    if dist is None:
        ud = dud = np.zeros(t.size)
        udT, dudT = 0.0, 0.0
    else:
        ud, dud = forced_response(w2, w2, dist[0], dist[1], t)
        e1, e2 = forced_response(w2, w2, dist[0], dist[1], np.array([T]))
        udT, dudT = float(e1[0]), float(e2[0])
    rhs = np.array([start[0] - z_end, start[1], end[0] - z_end - udT, end[1] - dudT])
    c2, c3, C, D = np.linalg.solve(A, rhs)
    zp = z_end + c2 * b2[0] + c3 * b3[0]
    up = z_end + c2 * b2[1] + c3 * b3[1]
    ech, esh = np.cosh(w * t), np.sinh(w * t)
    u = up(t) + C * ech + D * esh + ud
    du = up.deriv(1)(t) + w * (C * esh + D * ech) + dud
    ddu = w2 * (u - zp(t) + (0.0 if dist is None else np.interp(t, dist[0], dist[1])))
    return u, du, ddu, zp(t)


def run(robot: Any, params: dict[str, Any], ctx: PlanContext) -> Motion:
    """Plan the walk (module docstring)."""
    from robots.zmp import multibody_zmp
    dist = None
    hist = []
    for it in range(int(PASSES)):
        motion, targets = _plan_once(robot, params, ctx, dist)
        z = multibody_zmp(robot, motion.base, motion.q, motion.dt)
        if dist is None:
            dist = np.zeros(motion.n)
        worst = 0.0
        for ii, tg, c0, f in targets:
            s = (z[ii] - c0) @ f
            dist[ii] += s - tg
            worst = max(worst, float(np.abs(s - tg).max()))
        hist.append(worst)
    motion.history = hist
    return motion


PASSES = 4


def _plan_once(robot: Any, params: dict[str, Any], ctx: PlanContext, dist) -> Motion:
    dt = float(params["dt"])
    T = float(params["step_period"])
    r = float(params["double_support_ratio"])
    n = int(params["n_steps"])
    T_ss, T_d = (1.0 - r) * T, r * T
    T_sole = float(params["transition"]) * T_ss
    T_toe = T_ss - T_sole
    bend = math.radians(float(params["knee_bend"]))
    S0 = float(params["step_length"])
    change_step = int(params["change_step"])
    S_new = float(params["step_length_change"])
    if change_step > n - 1:
        raise ParamError(f"change_step={change_step} is beyond the walk's steps 1–{n - 1} (the last one closes the feet); "
                         "lower it or raise n_steps")
    legs = {s: leg_layout(robot, s) for s in SIDES}
    g = float(-robot.model.gravity.linear[2])
    M = robot.mass
    toe = 0.5 * robot.sole_length
    h_ankle = legs["left"].ankle_height
    tread = abs(legs["left"].sole[1] - legs["right"].sole[1])
    crouch = [float(v) for v in crouch_angles(legs["left"], bend)]
    stance_pose = np.array([crouch[0], crouch[1], 0.0, -crouch[1], -crouch[0]])
    lat = la.lateral_model(robot, "left", la.KAPPA_EQ31, theta=stance_pose)
    a_lat, qm = lat.alpha, lat.q_m
    com_h = lat.height + h_ankle
    psi_mid = lateral_apex(lat, legs["left"].length, T_ss, T_d, math.sqrt(g / com_h))
    apex = psi_mid - qm
    swing_h = float(params["swing_height"])
    ctx.check()

    # the transition state: the centre of mass a fixed share of the way to the toe, rate between the bounds
    hip_x_sf = float(params["transition_offset"]) * toe
    th1_sf, th2_sf = support_angles(legs["left"], hip_x_sf, bend)
    probe = np.array([[th1_sf, th2_sf, 0.0, -th2_sf, -th1_sf]])
    q_probe = single_support_joints(robot, "left", probe)
    sole_l = legs["left"].sole
    b_probe = base_on_support(robot, q_probe, "left", np.eye(3)[None], sole_l[None])
    c_rel = _com_relative(robot, q_probe, b_probe, sole_l + np.array([toe, 0.0, 0.0]))[0]
    z_g = float(c_rel[2])
    theta_ti = math.atan2(float(c_rel[0]), z_g)
    bounds = momentum_bounds(M, g, z_g, toe, h_ankle, theta_ti, float(params["apex_energy"]))
    lam = float(params["momentum_ratio"])
    rate_sf = bounds["rate_low"] + lam * (bounds["rate_high"] - bounds["rate_low"])
    rate_ti = collision_rate(bounds["L_s"], bounds["L_t"], bounds["theta_ti"], bounds["theta_sf"], rate_sf)
    ahead = np.array([th1_sf, th2_sf, 0.0, th2_sf, th1_sf])      # the swing leg reaching ahead, as in the toe phase
    w2_t, beta_eq, k_t = toe_mode(robot, "left", ahead, toe)
    pv = pivot_model(robot, "left", ahead, toe)
    psi_sf = th1_sf - _inner(legs["left"], bend)
    lock = min(LOCK_TIME, 0.5 * T_toe)
    w_t = math.sqrt(w2_t)
    beta_rate0 = rate_ti / k_t                      # Eq. 35's rate, as the sole's pitch rate
    L_hip = math.hypot(hip_x_sf, legs["left"].shank * math.cos(th1_sf) + legs["left"].thigh * math.cos(th2_sf))
    v_sf = rate_sf * L_hip * math.cos(th1_sf)                  # forward speed of the hip at the transition

    first = "left"
    sides = [first if k % 2 == 0 else other(first) for k in range(n)]
    phases = [Phase("double", 0.0, T, 0)]
    t0 = T
    for k in range(n):
        phases.append(Phase("single", t0, T_ss, k + 1))
        t0 += T_ss
        if k < n - 1:
            phases.append(Phase("double", t0, T_d, k + 1))
            t0 += T_d
    phases.append(Phase("double", t0, T, n + 1))
    t, idx, boundary = phase_samples(phases, dt)

    prints = standing_prints(robot)
    pitch_of = {s: 0.0 for s in SIDES}
    on_time = {s: 0.0 for s in SIDES}
    footsteps: list[Footstep] = []
    segments: list[Segment] = []
    steps_info: list[dict[str, Any]] = []
    ds_info: list[dict[str, Any]] = []
    warnings: list[str] = []
    transitions: list[tuple[int, str, np.ndarray]] = []
    targets = []
    state = None
    S = S0
    pi = 1
    for k in range(n):
        ctx.check()
        sup, sw = sides[k], other(sides[k])
        ph = phases[pi]
        tau = t[idx[pi]] - ph.t0
        tt = np.concatenate([tau, [T_ss - 1e-4, T_ss]])
        pr = prints[sup]
        c, s_ = math.cos(pr.yaw), math.sin(pr.yaw)
        fwd, lft = np.array([c, s_, 0.0]), np.array([-s_, c, 0.0])
        last = k == n - 1
        toe_phase = not last
        s0 = (crouch[0], crouch[1], 0.0, 0.0) if state is None else state[:4]
        sole_t = tt < T_sole - 1e-9 if toe_phase else np.ones(tt.size, dtype=bool)
        if dist is None:
            dtau = dval = None
        else:
            dtau, dval = tau[1:], dist[idx[pi][1:]]
        th1, th2, pitch, H_model, tgt = _sagittal_single(pv, legs["left"], s0, toe_phase, T_sole if toe_phase else T_ss,
                                                    T_toe, psi_sf, rate_sf, bend, toe, tt, M, g, lock, dtau, dval)
        targets.append((idx[pi][1:], tgt[1:tau.size], np.array([pr.x, pr.y]), fwd[:2].copy()))
        # lateral: as strategy III (the robot's pendulum, Eq. 25 orbit; start and end at the mid-step lean)
        phib = [float(v[0]) for v in _cosh(psi_mid, qm, a_lat, T_ss, np.array([0.0]))]
        phie = [float(v[0]) for v in _cosh(psi_mid, qm, a_lat, T_ss, np.array([T_ss]))]
        start_lat = (apex, 0.0, 0.0) if state is None else (state[4], state[5], phib[2])
        end_lat = (apex, 0.0, 0.0) if last else tuple(phie)
        if state is None or last:
            phi1 = quintic(start_lat, end_lat, T_ss, tt)[0].ravel()
        else:
            phi1 = _cosh(psi_mid, qm, a_lat, T_ss, tt)[0]
            corr = quintic((start_lat[0] - phib[0], start_lat[1] - phib[1], 0.0), (0.0, 0.0, 0.0), T_ss / 2,
                           np.minimum(tt, T_ss / 2))[0].ravel()
            phi1 = phi1 + corr
        theta = np.zeros((tt.size, 5))
        theta[:, 0], theta[:, 1] = th1, th2
        rho = side_sign(sup) * phi1
        q = single_support_joints(robot, sup, theta, roll_support=rho, roll_swing=rho, support_pitch=pitch)
        R_s, p_s = sole_pose(np.full(tt.size, pr.x), np.full(tt.size, pr.y), np.full(tt.size, pr.yaw), pitch, toe)
        base = base_on_support(robot, q, sup, R_s, p_s)
        # swing foot: from its (possibly pitched) sole to the landing print; re-aimed when the step changes
        src = prints[sw]
        R0, P0 = sole_pose(np.array([src.x]), np.array([src.y]), np.array([src.yaw]), np.array([pitch_of[sw]]), toe)
        S_step = 0.0 if last else S
        changed_at = None
        if not last and change_step == k + 1:
            changed_at = T_sole + 0.5 * T_toe
        land = np.array([pr.x, pr.y]) + S_step * fwd[:2] - side_sign(sup) * tread * lft[:2]
        path = _swing(P0[0], np.array([land[0], land[1], 0.0]), swing_h, T_ss, tt)
        if changed_at is not None:
            land_new = np.array([pr.x, pr.y]) + S_new * fwd[:2] - side_sign(sup) * tread * lft[:2]
            path = _re_aim(path, tt, changed_at, T_ss, np.array([land_new[0], land_new[1], 0.0]))
            land, S = land_new, S_new
        s_pitch = np.clip(tt / (0.5 * T_ss), 0.0, 1.0)
        w_pitch = pitch_of[sw] * (1.0 - s_pitch * s_pitch * (3.0 - 2.0 * s_pitch))
        R_w, _ = sole_pose(np.full(tt.size, src.x), np.full(tt.size, src.y), np.full(tt.size, pr.yaw), w_pitch, 0.0)
        ik = leg_ik(robot, sw, base, path, R_w)
        q[:, list(legs[sw].columns.values())] = _reorder(ik.q, legs[sw], robot)
        if float(ik.shortfall.max()) > 5e-4:
            raise InfeasiblePlanError(f"step {k + 1}: the swing foot is {ik.shortfall.max() * 1000:.1f} mm out of reach; "
                                      "shorten the step, raise knee_bend or lower swing_height")
        if float(ik.shortfall.max()) > 1e-5:
            warnings.append(f"step {k + 1}: the swing leg is stretched, its foot {ik.shortfall.max() * 1000:.2f} mm "
                            "short of its path")
        base = base_on_support(robot, q, sup, R_s, p_s)
        zref = np.tile([pr.x, pr.y], (tau.size, 1))
        toe_pt = np.array([pr.x, pr.y]) + toe * fwd[:2]
        zref[~sole_t[:-2]] = toe_pt
        series = {"phi1_deg": np.degrees(phi1[:-2]), "theta1_deg": np.degrees(th1[:-2]),
                  "toe_phase": (~sole_t[:-2]).astype(float), "angular_momentum": H_model[:-2]}
        if toe_phase:
            series.update(angular_momentum_low=np.full(tau.size, bounds["H_low"]),
                          angular_momentum_high=np.full(tau.size, bounds["H_high"]))
            transitions.append((int(round((ph.t0 + T_sole) / dt)), sup, np.array([pr.x, pr.y, 0.0])))
        segments.append(Segment(sup, base[:-2], q[:-2], zref, series))
        steps_info.append({"step": k + 1, "support": sup, "step_length_m": float((land - np.array([pr.x, pr.y])) @ fwd[:2]),
                           "changed_mid_toe_phase": changed_at is not None,
                           "rate_sf_rad_s": rate_sf if toe_phase else None,
                           "H_planned": M * bounds["L_s"] ** 2 * rate_sf if toe_phase else None,
                           "H_low": bounds["H_low"] if toe_phase else None,
                           "H_high": bounds["H_high"] if toe_phase else None,
                           "toe_angle_at_landing_deg": math.degrees(float(pitch[-1]))})
        footsteps.append(Footstep(sw, src.x, src.y, src.yaw, on_time[sw], ph.t0))
        on_time[sw] = ph.t1
        prints[sw] = Footprint(sw, float(land[0]), float(land[1]), pr.yaw)
        pitch_of[sw] = 0.0
        pitch_of[sup] = float(pitch[-1])
        pi += 1
        if last:
            break
        # phases IV and I: the double support, the rear sole on its toe
        ph = phases[pi]
        tau = t[idx[pi]] - ph.t0
        end_b, vel_b = _waist_state(base, dt_fd=1e-4)
        mid = 0.5 * (np.array([pr.x, pr.y]) + toe * fwd[:2] + land)
        rel = end_b[:2] - mid
        d_lat = float(rel @ lft[:2]) * side_sign(sup)
        v_lat = -float(vel_b[:2] @ lft[:2]) * side_sign(sup)
        x0, v0 = float(rel @ fwd[:2]), float(vel_b[:2] @ fwd[:2])
        # the exit speed that brings the waist to the transition point at the transition speed (constant
        # acceleration over the double and the sole phases)
        x_rel = float((end_b[:2] - land) @ fwd[:2])
        v_required = (2.0 * (hip_x_sf - x_rel - 0.5 * v0 * T_d) / T_sole - v_sf) / (1.0 + T_d / T_sole)
        if v_required < 0:
            warnings.append(f"double support {k + 1}: the step is too short for the speed the toe phase needs "
                            "(the waist would have to stop); lengthen the step or the period")
            v_required = 0.0
        ds = DSContext(robot, legs, sup, sw, pr, land, mid, fwd, lft, end_b, vel_b, x0, v0, d_lat, v_lat, T_d,
                       v_required, bend, S, rear_pitch=pitch_of[sup])
        w2, c_y, miss = solve_double_support(ds, np.array(phib[:2]), 0.5 * (tread + robot.sole_width))
        if miss > 1e-3:
            warnings.append(f"double support {k + 1}: the next sole support starts {miss:.3g} rad (rad/s) off its "
                            "lateral state; change double_support_ratio or the step period")
        te = np.concatenate([tau, [T_d - 1e-4, T_d]])
        tr = ds.trajectory(w2, c_y, te)
        if tr["short"] > 1e-4:
            raise InfeasiblePlanError(f"double support {k + 1}: a leg is {tr['short'] * 1000:.1f} mm short; "
                                      "shorten the step or lower double_support_ratio")
        ds_info.append({"after_step": k + 1, "pendulum_length_m": (g / w2) if abs(w2) > 1e-12 else None,
                        "pivot_forward_m": tr["c_x"], "pivot_lateral_m": c_y, "speed_out_m_s": float(tr["vx"][-1]),
                        "speed_required_m_s": v_required})
        segments.append(Segment("double", tr["base"][:-2], tr["q"][:-2], np.tile(mid, (tau.size, 1)), {}))
        state = _support_state(robot, legs[sw], sw, tr["q"][-2:], 1e-4)
        pi += 1
    for s in SIDES:
        footsteps.append(Footstep(s, prints[s].x, prints[s].y, prints[s].yaw, on_time[s], phases[-1].t1))
    start = crouch_shift(robot, legs, standing_prints(robot)[sides[0]], sides[0], t[idx[0]], T, (0.0, 0.0), (apex, bend))
    stop = crouch_shift(robot, legs, prints[sides[-1]], sides[-1], t[idx[-1]] - phases[-1].t0, T, (apex, bend), (0.0, 0.0))
    info = {
        "strategy": "IV (multi-phase gait)", "bounds": bounds, "rate_sf_rad_s": rate_sf, "rate_ti_rad_s": rate_ti,
        "toe_pendulum": {"omega_1_s": w_t, "beta_eq_deg": math.degrees(beta_eq), "k": k_t},
        "steps": steps_info, "double_supports": ds_info, "transition_speed_m_s": v_sf,
        "single_support_s": [[p.t0, p.t1] for p in phases if p.kind == "single"],
        "toe_phase_s": [[p.t0 + T_sole, p.t1] for p in phases if p.kind == "single"][:-1],
    }
    if n >= 5:
        info["cycle_s"] = [phases[5].t0, phases[5].t0 + 2 * T]
    motion = assemble(robot, dt, [start] + segments + [stop], footsteps, info, warnings)
    motion.support[boundary] = "double"
    com = center_of_mass(robot, motion.base, motion.q)
    zsm = zmp_from_com(com, motion.dt)
    toe_mask = motion.series["toe_phase"] > 0.5
    motion.zmp_ref[~toe_mask] = zsm[~toe_mask]          # outside the toe phase: the single-mass ZMP of the plan
    _point_mass_momentum(robot, motion, com, toe, toe_mask)
    _measure_momentum(robot, motion, transitions, bounds)
    return motion, targets


def _point_mass_momentum(robot: Any, motion: Motion, com: np.ndarray, toe: float, toe_mask: np.ndarray) -> None:
    """Series ``angular_momentum``: the single-link model's M (r × ṙ)_y of the planned centre of mass about the
    support ankle (sole phase) or the support toe (toe phase) [kg m²/s]."""
    v = np.gradient(com, motion.dt, axis=0)
    H = np.zeros(motion.n)
    last = "left"
    for i in range(motion.n):
        sup = motion.support[i] if motion.support[i] != "double" else last
        last = sup
        f = motion.feet[sup][i]
        if toe_mask[i]:
            pitch = motion.series[f"{sup}_sole_pitch"][i]
            c, s_ = math.cos(f[3]), math.sin(f[3])
            point = np.array([f[0] + toe * math.cos(pitch) * c, f[1] + toe * math.cos(pitch) * s_, 0.0])
        else:
            point = np.array([f[0], f[1], f[2] + leg_layout(robot, sup).ankle_height])
        r = com[i] - point
        H[i] = robot.mass * (r[2] * v[i, 0] - r[0] * v[i, 2])
    motion.series["angular_momentum"] = H


def _swing(p0: np.ndarray, p1: np.ndarray, height: float, duration: float, t: np.ndarray) -> np.ndarray:
    s = np.clip(np.asarray(t, dtype=float) / duration, 0.0, 1.0)
    prog = s * s * (6.0 - 8.0 * s + 3.0 * s * s)
    out = p0[None, :] + (p1 - p0)[None, :] * prog[:, None]
    out[:, 2] = p0[2] * (1.0 - prog) + height * 0.5 * (1.0 - np.cos(2.0 * math.pi * s))
    return out


def _re_aim(path: np.ndarray, t: np.ndarray, t_change: float, duration: float, new_end: np.ndarray) -> np.ndarray:
    """From ``t_change`` on, a cubic from the path's current position and speed to ``new_end`` at rest (x and y)."""
    out = path.copy()
    after = t >= t_change
    if not after.any():
        return out
    i = int(np.argmax(after))
    j = max(i - 1, 0)
    h = max(t[i] - t[j], 1e-9)
    pos = np.array([np.interp(t_change, t, path[:, a]) for a in range(2)])
    vel = (path[i, :2] - path[j, :2]) / h
    rest = duration - t_change
    x, _, _ = cubic(pos, vel, new_end[:2], np.zeros(2), rest, t[after] - t_change)
    out[after, :2] = x
    return out


def _measure_momentum(robot: Any, motion: Motion, transitions: list, bounds: dict) -> None:
    """The whole robot's angular momentum about the support ankle at each transition (centroidal momentum)."""
    model = robot.model
    data = model.createData()
    H = np.zeros(motion.n)
    measured = []
    qs = base_to_pinocchio(motion.base, motion.q)
    for i, sup, _ in transitions:
        i = min(max(i - 1, 1), motion.n - 2)           # just before the ankle locks
        v = pin.difference(model, qs[i - 1], qs[i + 1]) / (2 * motion.dt)
        pin.computeCentroidalMomentum(model, data, qs[i], v)
        ankle = leg_layout(robot, sup).ankle
        sole = motion.feet[sup][i]
        ankle_w = np.array([sole[0], sole[1], ankle[2] - leg_layout(robot, sup).sole[2]])
        c = np.array(data.com[0])
        h = float(data.hg.angular[1] + np.cross(c - ankle_w, data.hg.linear)[1])
        measured.append(h)
        H[i] = h
    motion.series["angular_momentum_measured"] = H
    motion.info["angular_momentum_measured"] = measured
    motion.info["angular_momentum_bounds"] = [bounds["H_low"], bounds["H_high"]]


PLANNER = Planner(
    name="multiphase",
    summary="Furuta strategy IV: accelerating, sole, toe and shock-absorbing phases, angular-momentum bounds",
    params=PARAMS,
    run=run,
)
