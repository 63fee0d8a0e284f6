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
derived from it).  ``Motion.info["double_supports"]`` lists each phase's
length, pivot and the states it produced.

Single support
--------------
The support leg's shank and thigh follow Eq. 29 from the state the double
support produced to the landing posture of the chosen Table 3 row (see
:mod:`planners.final_states`), with the support knee flexed by ``knee_bend``
at touch-down; the lateral lean is the robot's own lateral pendulum with no
ankle torque (Eq. 25's law, linearised at the crouched stance), free from
the state the double support produced — since every double support
mirrors the state it receives, the steps repeat.  The first step leaves the
mid-step lean of the weight shift by a quintic ending on Eq. 25's orbit
(apex chosen so that the double support's pendulum has the length
``pendulum_length_ratio`` × the centre-of-mass height), the last one returns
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
"""
from __future__ import annotations

import math
from typing import Any

import numpy as np
from scipy.optimize import brentq

from robots.ik import leg_ik
from robots.kinematics import center_of_mass
from robots.rotations import base_pose
from robots.zmp import zmp_from_com

from . import five_link as fl
from . import lateral as la
from .context import PlanContext
from .cubic import cubic, quintic
from .errors import InfeasiblePlanError
from .final_states import TABLE3, landing_posture, relabel, stance, table_to_b1
from .gait import Footstep, Motion
from .params import Param, shared
from .pendulum_gait import (
    SIDES, Footprint, Phase, Segment, assemble, base_on_support, double_support_joints, leg_layout, other,
    phase_samples, side_sign, single_support_joints, sole_pose, standing_prints,
)
from .registry import Planner

PARAMS: tuple[Param, ...] = (
    shared("n_steps", default=8, min=1),
    shared("step_period", default=0.6, min=0.3, max=1.5, help="duration T of one step: single plus double support"),
    shared("double_support_ratio", default=0.25, min=0.1, max=0.5),
    Param("final_state", "Final state", "34mm", choices=("11mm", "34mm", "54mm", "stamp"),
          help="landing posture of the single supports (a row of Table 3, or stepping on the spot)"),
    Param("knee_bend", "Knee bend", 20.0, 5.0, 45.0, 1.0, "deg",
          "support-knee flexion at touch-down and lift-off (shock absorption, Sec. 3.6)"),
    Param("pendulum_length_ratio", "Pendulum length", 1.0, 0.3, 5.0, 0.05, "",
          "design length of the double support's virtual pendulum / the centre-of-mass height"),
    shared("swing_height", default=0.012, max=0.04),
    shared("dt"),
)


def swing_path(p0: np.ndarray, p1: np.ndarray, height: float, s: np.ndarray) -> np.ndarray:
    """Swing sole centre ``(M, 3)`` from ``p0`` to ``p1`` (floor points) at phases ``s`` ∈ [0, 1]."""
    s = np.clip(np.asarray(s, dtype=float), 0.0, 1.0)
    prog = s * s * (6.0 - 8.0 * s + 3.0 * s * s)
    out = p0[None, :] + (p1 - p0)[None, :] * prog[:, None]
    out[:, 2] = height * 0.5 * (1.0 - np.cos(2.0 * math.pi * s))
    return out


def lateral_apex(lat: la.LateralModel, leg: float, T_s: float, T_d: float, omega_v: float) -> float:
    """Apex lean ψ_mid [rad] of the single support's lateral pendulum for a double support of length g/ω_v².

    The waist enters the double support at d = L sin|φ1_b| from the centre with
    v = L cos φ1_b φ̇1_b (legs as a parallelogram of length ``leg``); the
    symmetric hull pendulum needs ``tanh(ω T_d / 2) / ω = d / v``.
    """
    a, qm = lat.alpha, lat.q_m
    C, S = math.cosh(a * T_s / 2), math.sinh(a * T_s / 2)
    tau_v = math.tanh(omega_v * T_d / 2) / omega_v

    def f(psi: float) -> float:
        phib = psi * C - qm
        return math.tan(-phib) / (psi * a * S) - tau_v

    hi = qm / C * (1 - 1e-9)
    lo = 1e-6 * hi
    if f(lo) * f(hi) > 0:
        raise InfeasiblePlanError("no lateral motion joins single and double supports for these timings; "
                                  "change double_support_ratio or pendulum_length_ratio")
    return brentq(f, lo, hi, xtol=1e-12)


def hull_pendulum(x0: float, v0: float, omega2: float, pivot: float, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """x, ẋ, ẍ of ``ẍ = ω² (x − pivot)`` from (x0, v0) at t = 0 (ω² may be negative)."""
    t = np.asarray(t, dtype=float)
    e = x0 - pivot
    if omega2 > 1e-12:
        w = math.sqrt(omega2)
        x = pivot + e * np.cosh(w * t) + v0 / w * np.sinh(w * t)
        v = e * w * np.sinh(w * t) + v0 * np.cosh(w * t)
    elif omega2 < -1e-12:
        w = math.sqrt(-omega2)
        x = pivot + e * np.cos(w * t) + v0 / w * np.sin(w * t)
        v = -e * w * np.sin(w * t) + v0 * np.cos(w * t)
    else:
        x, v = x0 + v0 * t, np.full_like(t, v0)
    return x, v, omega2 * (x - pivot)


def solve_lateral_length(d: float, v: float, T_d: float) -> float:
    """ω² [1/s²] of the symmetric hull pendulum that takes the waist from −d to +d at speed v in T_d."""
    ratio = d / v
    if abs(ratio - T_d / 2) < 1e-9:
        return 0.0
    if ratio < T_d / 2:
        return brentq(lambda w: math.tanh(w * T_d / 2) / w - ratio, 1e-6, 200.0) ** 2
    hi = math.pi / T_d * (1 - 1e-9)
    return -brentq(lambda w: math.tan(w * T_d / 2) / w - ratio, 1e-6, hi) ** 2


def pivot_for_speed(x0: float, v0: float, omega2: float, v_target: float, T_d: float) -> float:
    """Pivot c of ``ẍ = ω²(x − c)`` with ẋ(T_d) = ``v_target`` from (x0, v0)."""
    if abs(omega2) < 1e-12:
        return math.inf if v_target > v0 else -math.inf
    if omega2 > 0:
        w = math.sqrt(omega2)
        return x0 - (v_target - v0 * math.cosh(w * T_d)) / (w * math.sinh(w * T_d))
    w = math.sqrt(-omega2)
    return x0 + (v_target - v0 * math.cos(w * T_d)) / (w * math.sin(w * T_d))


def knee_distance(layout, knee: float) -> float:
    """Hip–ankle distance [m] of a leg with the knee flexed by ``knee`` [rad]."""
    return math.sqrt(layout.thigh ** 2 + layout.shank ** 2 + 2 * layout.thigh * layout.shank * math.cos(knee))


def support_angles(layout, hip_x: float, knee: float) -> tuple[float, float]:
    """(θ1, θ2) [rad] of a support leg whose hip is ``hip_x`` ahead of the ankle with the knee flexed by ``knee``."""
    d = knee_distance(layout, knee)
    if abs(hip_x) >= d:
        raise InfeasiblePlanError("the crouched landing posture is out of reach; lower knee_bend or the step")
    line = math.atan2(hip_x, math.sqrt(d * d - hip_x * hip_x))
    inner = math.atan2(layout.thigh * math.sin(knee), layout.shank + layout.thigh * math.cos(knee))
    th1 = line + inner
    return th1, th1 - knee


def crouched_landing(sup, sw, theta_row: np.ndarray, knee: float) -> tuple[np.ndarray, float]:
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


def crouch_angles(layout, knee: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(θ1, θ2) of a leg flexed by ``knee`` [rad] with the ankle right below the hip."""
    knee = np.asarray(knee, dtype=float)
    th1 = np.arctan2(layout.thigh * np.sin(knee), layout.shank + layout.thigh * np.cos(knee))
    return th1, th1 - knee


def _frame(print_: Footprint) -> tuple[np.ndarray, np.ndarray]:
    c, s = math.cos(print_.yaw), math.sin(print_.yaw)
    return np.array([c, s, 0.0]), np.array([-s, c, 0.0])


def run(robot: Any, params: dict[str, Any], ctx: PlanContext) -> Motion:
    """Plan the walk (module docstring)."""
    dt = float(params["dt"])
    T = float(params["step_period"])
    r = float(params["double_support_ratio"])
    n = int(params["n_steps"])
    T_s, T_d = (1.0 - r) * T, r * T
    legs = {s: leg_layout(robot, s) for s in SIDES}
    theta_row, rate_row = table_to_b1(*TABLE3[str(params["final_state"])])
    bend = math.radians(float(params["knee_bend"]))
    theta_f, S_row = crouched_landing(legs["left"], legs["right"], landing_posture(legs["left"], legs["right"], theta_row),
                                      bend)
    crouch = [float(v) for v in crouch_angles(legs["left"], bend)]
    th_req, w_req = relabel(theta_f, rate_row)            # what strategy II would start the next step with
    sup_l = legs["left"]
    v_required = sup_l.shank * w_req[0] * math.cos(th_req[0]) + sup_l.thigh * w_req[1] * math.cos(th_req[1])
    crouch0 = [float(v) for v in crouch_angles(legs["left"], math.radians(float(params["knee_bend"])))]
    stance_pose = np.array([crouch0[0], crouch0[1], 0.0, -crouch0[1], -crouch0[0]])
    lat = {s: la.lateral_model(robot, s, la.KAPPA_EQ31, theta=stance_pose) for s in SIDES}
    g = lat["left"].gravity
    com_h = lat["left"].height + legs["left"].ankle_height
    L_design = float(params["pendulum_length_ratio"]) * com_h
    psi_mid = lateral_apex(lat["left"], legs["left"].length, T_s, T_d, math.sqrt(g / L_design))
    a_lat, qm = lat["left"].alpha, lat["left"].q_m
    swing_h = float(params["swing_height"])
    tread = abs(legs["left"].sole[1] - legs["right"].sole[1])
    models = {s: fl.five_link_from_robot(robot, s) for s in SIDES}
    ctx.check()

    first = "left"
    sides = [first if k % 2 == 0 else other(first) for k in range(n)]
    phases = [Phase("double", 0.0, T, 0)]
    t0 = T
    for k in range(n):
        phases.append(Phase("single", t0, T_s, k + 1))
        t0 += T_s
        if k < n - 1:
            phases.append(Phase("double", t0, T_d, k + 1))
            t0 += T_d
    phases.append(Phase("double", t0, T, n + 1))
    t, idx, boundary = phase_samples(phases, dt)

    prints = standing_prints(robot)
    apex = psi_mid - qm
    on_time = {s: 0.0 for s in SIDES}
    footsteps: list[Footstep] = []
    segments: list[Segment] = []
    ds_info: list[dict[str, Any]] = []
    warnings: list[str] = []
    steps_info: list[dict[str, Any]] = []
    state = None          # (θ1, θ2, θ̇1, θ̇2, φ1, φ̇1) of the support leg at the start of a single support
    pi = 1
    for k in range(n):
        ctx.check()
        sup, sw = sides[k], other(sides[k])
        ph = phases[pi]
        tau = t[idx[pi]] - ph.t0
        tt = np.concatenate([tau, [T_s - 1e-4, T_s]])
        pr = prints[sup]
        fwd, lft = _frame(pr)
        last = k == n - 1
        # support leg, sagittal: Eq. 29 to the landing posture (or upright at rest for the last step)
        if state is None:
            s0 = (crouch[0], crouch[1], 0.0, 0.0)
        else:
            s0 = state[:4]
        if last:
            target = (crouch[0], crouch[1], 0.0, 0.0)
            land_xy = np.array([pr.x, pr.y]) - side_sign(sup) * tread * lft[:2]
        else:
            target = (theta_f[0], theta_f[1], rate_row[0], rate_row[0])
            land_xy = np.array([pr.x, pr.y]) + S_row * fwd[:2] - side_sign(sup) * tread * lft[:2]
        th12, w12, _ = cubic(np.array(s0[:2]), np.array(s0[2:]), np.array(target[:2]), np.array(target[2:]), T_s, tt)
        # lateral: the robot's pendulum (Eq. 25 form) with apex ψ_mid, joined to the measured start
        phib_state = [float(v[0]) for v in _cosh(psi_mid, qm, a_lat, T_s, np.array([0.0]))]
        phie_state = [float(v[0]) for v in _cosh(psi_mid, qm, a_lat, T_s, np.array([T_s]))]
        if state is None:
            start_lat = (apex, 0.0, 0.0)
        else:
            start_lat = (state[4], state[5], phib_state[2])
        end_lat = (apex, 0.0, 0.0) if last else tuple(phie_state)
        if state is None or last:
            phi1, dphi1, ddphi1 = (v.ravel() for v in quintic(start_lat, end_lat, T_s, tt))
        else:
            phi1, dphi1, ddphi1 = _cosh(psi_mid, qm, a_lat, T_s, tt)
            corr, dcorr, ddcorr = (v.ravel() for v in quintic((start_lat[0] - phib_state[0], start_lat[1] - phib_state[1], 0.0),
                                                               (0.0, 0.0, 0.0), T_s / 2, np.minimum(tt, T_s / 2)))
            phi1, dphi1, ddphi1 = phi1 + corr, dphi1 + dcorr * (tt < T_s / 2), ddphi1 + ddcorr * (tt < T_s / 2)
        theta = np.zeros((tt.size, 5))
        theta[:, 0], theta[:, 1] = th12[:, 0], th12[:, 1]
        rho = side_sign(sup) * phi1
        q = single_support_joints(robot, sup, theta, roll_support=rho, roll_swing=rho)
        R_s, p_s = sole_pose(np.full(tt.size, pr.x), np.full(tt.size, pr.y), np.full(tt.size, pr.yaw))
        base = base_on_support(robot, q, sup, R_s, p_s)
        src = prints[sw]
        path = swing_path(np.array([src.x, src.y, 0.0]), np.array([land_xy[0], land_xy[1], 0.0]), swing_h, tt / T_s)
        R_w, _ = sole_pose(np.full(tt.size, src.x), np.full(tt.size, src.y), np.full(tt.size, pr.yaw))
        ik = leg_ik(robot, sw, base, path, R_w)
        q[:, list(legs[sw].columns.values())] = _reorder(ik.q, legs[sw], robot)
        if float(ik.shortfall.max()) > 5e-4:
            raise InfeasiblePlanError(f"step {k + 1}: the swing foot is {ik.shortfall.max() * 1000:.1f} mm out of reach; "
                                      "raise knee_bend, lower swing_height or choose a shorter final_state")
        if float(ik.shortfall.max()) > 1e-5:
            warnings.append(f"step {k + 1}: the swing leg is stretched, its foot {ik.shortfall.max() * 1000:.2f} mm "
                            "short of its path; raise knee_bend to avoid it")
        base = base_on_support(robot, q, sup, R_s, p_s)
        zref = _zmp_ankle(pr, tau.size)
        segments.append(Segment(sup, base[:-2], q[:-2], zref, {"phi1_deg": np.degrees(phi1[:-2]),
                                                               "theta1_deg": np.degrees(th12[:-2, 0])}))
        steps_info.append({"step": k + 1, "support": sup, "apex_lean_deg": math.degrees(apex),
                           "step_length_m": float((land_xy - np.array([pr.x, pr.y])) @ fwd[:2])})
        footsteps.append(Footstep(sw, src.x, src.y, src.yaw, on_time[sw], ph.t0))
        on_time[sw] = ph.t1
        prints[sw] = Footprint(sw, float(land_xy[0]), float(land_xy[1]), pr.yaw)
        pi += 1
        if last:
            break
        # double support: the waist as a single-link pendulum on the hull of both feet
        ph = phases[pi]
        tau = t[idx[pi]] - ph.t0
        end_b, vel_b = _waist_state(base, dt_fd=1e-4)
        mid = 0.5 * (np.array([pr.x, pr.y]) + land_xy)
        rel = end_b[:2] - mid
        d_lat = float(rel @ lft[:2]) * side_sign(sup)          # towards the old support: positive
        v_lat = -float(vel_b[:2] @ lft[:2]) * side_sign(sup)    # towards the new support: positive
        x0, v0 = float(rel @ fwd[:2]), float(vel_b[:2] @ fwd[:2])
        ctxds = DSContext(robot, legs, sup, sw, pr, land_xy, mid, fwd, lft, end_b, vel_b, x0, v0, d_lat, v_lat,
                           T_d, v_required, bend, S_row)
        target = np.array(phib_state[:2])                    # the designed start of the next single support
        w2, c_y, miss = solve_double_support(ctxds, target, 0.5 * (tread + robot.sole_width))
        if miss > 1e-3:
            warnings.append(f"double support {k + 1}: the next single support starts {miss:.3g} rad (rad/s) off its "
                            "lateral state; change double_support_ratio or pendulum_length_ratio")
        te = np.concatenate([tau, [T_d - 1e-4, T_d]])
        tr = ctxds.trajectory(w2, c_y, te)
        xs, vxs, axs, ys, ays, c_x, clamped = tr["x"], tr["vx"], tr["ax"], tr["y"], tr["ay"], tr["c_x"], tr["clamped"]
        b, q_ds, short = tr["base"], tr["q"], tr["short"]
        if short > 1e-4:
            raise InfeasiblePlanError(f"double support {k + 1}: a leg is {short * 1000:.1f} mm short; "
                                      "lower double_support_ratio or choose a shorter final_state")
        L_v = math.inf if abs(w2) < 1e-12 else g / w2
        ds_info.append({"after_step": k + 1, "pendulum_length_m": L_v, "pivot_forward_m": c_x, "pivot_clamped": clamped,
                        "pivot_lateral_m": c_y, "state_miss": miss,
                        "speed_in_m_s": v0, "speed_out_m_s": float(vxs[-1]), "speed_required_m_s": v_required,
                        "lateral_in_m": d_lat, "lateral_speed_m_s": v_lat})
        zref = _hull_zmp(mid, fwd, lft, sup, xs[:-2], ys[:-2], axs[:-2], ays[:-2], com_h, g)
        if not math.isfinite(L_v):
            L_v = None
        segments.append(Segment("double", b[:-2], q_ds[:-2], zref, {}))
        state = _support_state(robot, legs[sw], sw, q_ds[-2:], 1e-4)
        pi += 1
    for s in SIDES:
        footsteps.append(Footstep(s, prints[s].x, prints[s].y, prints[s].yaw, on_time[s], phases[-1].t1))
    start = crouch_shift(robot, legs, standing_prints(robot)[sides[0]], sides[0], t[idx[0]], T, (0.0, 0.0), (apex, bend))
    stop = crouch_shift(robot, legs, prints[sides[-1]], sides[-1], t[idx[-1]] - phases[-1].t0, T, (apex, bend), (0.0, 0.0))
    info = {
        "strategy": "III (double-support phase)", "final_state": str(params["final_state"]),
        "double_supports": ds_info, "steps": steps_info, "lateral_apex_deg": math.degrees(apex),
        "design_pendulum_length_m": L_design, "required_speed_m_s": v_required,
        "single_support_s": [[p.t0, p.t1] for p in phases if p.kind == "single"],
    }
    if n >= 5:
        k0 = 2 * 2 + 1
        info["cycle_s"] = [phases[k0].t0, phases[k0].t0 + 2 * T]
    motion = assemble(robot, dt, [start] + segments + [stop], footsteps, info, warnings)
    motion.support[boundary] = "double"            # lift-off and touch-down instants
    zsm = zmp_from_com(center_of_mass(robot, motion.base, motion.q), motion.dt)
    start_stop = np.zeros(motion.n, dtype=bool)
    start_stop[idx[0]] = True
    start_stop[idx[-1]] = True
    motion.zmp_ref[start_stop] = zsm[start_stop]
    return motion


class DSContext:
    """One double support: the waist trajectory for a pendulum (ω², lateral pivot) and the state it leaves."""

    def __init__(self, robot, legs, sup, sw, pr, land_xy, mid, fwd, lft, end_b, vel_b, x0, v0, d_lat, v_lat, T_d,
                 v_required, bend, stance_, rear_pitch: float = 0.0):
        self.__dict__.update(locals())
        del self.__dict__["self"]

    def trajectory(self, w2: float, c_y: float, te: np.ndarray, solve: bool = True) -> dict[str, Any]:
        robot, legs, sup, sw, pr = self.robot, self.legs, self.sup, self.sw, self.pr
        T_d = self.T_d
        c_x = pivot_for_speed(self.x0, self.v0, w2, self.v_required, T_d)
        heel, toe = -0.5 * robot.sole_length - 0.5 * self.stance_, 0.5 * robot.sole_length + 0.5 * self.stance_
        clamped = not heel <= c_x <= toe
        c_x = min(max(c_x, heel), toe)
        xs, vxs, axs = hull_pendulum(self.x0, self.v0, w2, c_x, te)
        ys, vys, ays = hull_pendulum(-self.d_lat, self.v_lat, w2, c_y, te)
        # height: Eq. 29 to the height at which the front leg has the knee of the next single support
        tx = np.linspace(0.0, T_d, 31)          # a fixed grid, so that every call finds the same end height
        xe, vxe, _ = hull_pendulum(self.x0, self.v0, w2, c_x, tx)
        z1, vz1 = _ds_end_height(legs[sw], legs[sup], self.land_xy, np.array([pr.x, pr.y]), self.mid, self.fwd,
                                 float(xe[-1]), float(vxe[-1]), self.bend)
        # keep the whole cubic inside both legs' reach (with margin): lower the end height if needed
        hip_off = legs[sw].ankle_height - float(legs[sw].hip[2])
        dxf = xe - float((self.land_xy - self.mid) @ self.fwd[:2])
        # a rear sole on its toe (strategy IV) lifts and advances the rear ankle
        half, b_ = 0.5 * self.robot.sole_length, self.rear_pitch
        ha = legs[sup].ankle_height
        rear_dx = half * (1 - math.cos(b_)) + ha * math.sin(b_)
        rear_dz = half * math.sin(b_) + ha * (math.cos(b_) - 1)
        rear_ankle = np.array([pr.x, pr.y]) + self.fwd[:2] * rear_dx
        dxr = xe - float((rear_ankle - self.mid) @ self.fwd[:2])
        env = np.minimum(np.sqrt(np.maximum(knee_distance(legs[sw], 0.5 * self.bend) ** 2 - dxf ** 2, 1e-12)),
                         np.sqrt(np.maximum(knee_distance(legs[sup], self.bend) ** 2 - dxr ** 2, 1e-12)) + rear_dz) + hip_off
        z1 = min(z1, float(env[-1]))
        later = tx >= 0.3 * T_d            # the start is the single support's end, reachable by construction
        for _ in range(30):
            ze = cubic(self.end_b[2], self.vel_b[2], z1, vz1, T_d, tx)[0].ravel()
            excess = float(np.max((ze - env)[later]))
            if excess <= 0:
                break
            z1 -= excess + 2e-4
        zs = cubic(self.end_b[2], self.vel_b[2], z1, vz1, T_d, te)[0].ravel()
        pos = self.mid[None, :] + xs[:, None] * self.fwd[None, :2] - side_sign(sup) * ys[:, None] * self.lft[None, :2]
        b = base_pose(np.column_stack([pos, zs]), yaw=np.full(te.size, pr.yaw))
        if not solve:
            return {"base": b}
        q, short = self._ik(b)
        return {"x": xs, "vx": vxs, "ax": axs, "y": ys, "ay": ays, "c_x": c_x, "clamped": clamped, "base": b, "q": q,
                "short": short}

    def _ik(self, b: np.ndarray) -> tuple[np.ndarray, float]:
        n, pr = b.shape[0], self.pr
        soles = {self.sup: sole_pose(np.full(n, pr.x), np.full(n, pr.y), np.full(n, pr.yaw), np.full(n, self.rear_pitch),
                                     0.5 * self.robot.sole_length),
                 self.sw: sole_pose(np.full(n, self.land_xy[0]), np.full(n, self.land_xy[1]), np.full(n, pr.yaw))}
        return double_support_joints(self.robot, b, soles)

    def end_states(self, unknowns: np.ndarray) -> np.ndarray:
        """(φ1, φ̇1) of the next support leg at the end of the double support, for each row (ω², pivot) — one IK."""
        te = np.array([self.T_d - 1e-4, self.T_d])
        b = np.concatenate([self.trajectory(float(w2), float(cy), te, solve=False)["base"] for w2, cy in unknowns])
        q, _ = self._ik(b)
        out = []
        for k in range(len(unknowns)):
            st = _support_state(self.robot, self.legs[self.sw], self.sw, q[2 * k:2 * k + 2], 1e-4)
            out.append([st[4], st[5]])
        return np.array(out)


def solve_double_support(ds: "DSContext", target: np.ndarray, half_width: float) -> tuple[float, float, float]:
    """(ω², lateral pivot, residual) so that the double support ends at ``target`` = (φ1, φ̇1) of the next support.

    Damped Newton from the symmetric solution, the pivot kept within ``half_width`` [m] of the centre and ω²
    below the first zero of the hanging pendulum; the best iterate is returned with its residual [rad, rad/s].
    """
    w2_max_neg = -(0.9 * math.pi / ds.T_d) ** 2
    try:
        w2_0 = solve_lateral_length(ds.d_lat, ds.v_lat, ds.T_d)
    except ValueError:
        w2_0 = 0.0
    u = np.array([min(max(w2_0, w2_max_neg), 400.0), 0.0])
    best, best_res = u.copy(), math.inf
    for _ in range(10):
        h = np.array([1e-3 * max(1.0, abs(u[0])), 1e-6])
        ends = ds.end_states(np.stack([u, u + [h[0], 0.0], u + [0.0, h[1]]])) - target
        res = ends[0]
        size = float(np.max(np.abs(res)))
        if size < best_res:
            best, best_res = u.copy(), size
        if size < 1e-7:
            break
        step = np.linalg.lstsq((ends[1:] - res).T / h, -res, rcond=None)[0]
        step[0] = float(np.clip(step[0], -0.5 * max(10.0, abs(u[0])), 0.5 * max(10.0, abs(u[0]))))
        step[1] = float(np.clip(step[1], -0.01, 0.01))
        u = u + step
        u[0] = min(max(u[0], w2_max_neg), 400.0)
        u[1] = min(max(u[1], -half_width), half_width)
    return float(best[0]), float(best[1]), best_res


def crouch_shift(robot: Any, legs, print_: Footprint, sup: str, tau: np.ndarray, duration: float,
                 state0: tuple[float, float], state1: tuple[float, float]) -> Segment:
    """Double support, feet side by side: the parallel legs roll (lean φ1) and bend (knee) between two rest states."""
    ph = quintic((state0[0], 0.0, 0.0), (state1[0], 0.0, 0.0), duration, tau)[0].ravel()
    kn = quintic((state0[1], 0.0, 0.0), (state1[1], 0.0, 0.0), duration, tau)[0].ravel()
    th1, th2 = crouch_angles(legs[sup], kn)
    theta = np.column_stack([th1, th2, np.zeros_like(th1), -th2, -th1])
    rho = side_sign(sup) * ph
    q = single_support_joints(robot, sup, theta, roll_support=rho, roll_swing=rho)
    R_s, p_s = sole_pose(np.full(tau.size, print_.x), np.full(tau.size, print_.y), np.full(tau.size, print_.yaw))
    base = base_on_support(robot, q, sup, R_s, p_s)
    return Segment("double", base, q, np.zeros((tau.size, 2)), {"phi1_deg": np.degrees(ph)})


def _cosh(psi_mid: float, qm: float, alpha: float, T_s: float, t: np.ndarray):
    x = alpha * (np.asarray(t, dtype=float) - T_s / 2)
    return psi_mid * np.cosh(x) - qm, psi_mid * alpha * np.sinh(x), psi_mid * alpha ** 2 * np.cosh(x)


def _reorder(q_leg: np.ndarray, layout, robot) -> np.ndarray:
    """Leg IK columns (hip to ankle, ``robot.legs`` order) in the order of ``layout.columns``."""
    leg_cols = [robot.joint_names.index(j) for j in robot.legs[layout.side].joints]
    pos = {c: i for i, c in enumerate(leg_cols)}
    return q_leg[:, [pos[c] for c in layout.columns.values()]]


def _waist_state(base: np.ndarray, dt_fd: float) -> tuple[np.ndarray, np.ndarray]:
    """Waist position and velocity at the last frame (one-sided difference over ``dt_fd``)."""
    p = base[-1, :3]
    return p.copy(), (base[-1, :3] - base[-2, :3]) / dt_fd


def _ds_end_height(front, rear, front_xy, rear_xy, mid, fwd, x1: float, v1: float, bend: float) -> tuple[float, float]:
    """Waist height and vertical speed at the end of a double support.

    The front leg (the next support) has its knee flexed by ``bend`` and turns
    as a rigid link (the waist moves at right angles to its ankle–hip line);
    the rear leg keeps at least that flexion too, away from the stretched
    singularity.
    """
    dx_front = x1 - float((np.asarray(front_xy) - mid) @ fwd[:2])
    dx_rear = x1 - float((np.asarray(rear_xy) - mid) @ fwd[:2])
    zf = math.sqrt(max(knee_distance(front, bend) ** 2 - dx_front ** 2, 1e-12))
    zr = math.sqrt(max(knee_distance(rear, bend) ** 2 - dx_rear ** 2, 1e-12))
    h = min(zf, zr)
    z1 = h + front.ankle_height - float(front.hip[2])
    return z1, -v1 * dx_front / h


def _support_state(robot: Any, layout, side: str, q2: np.ndarray, dt_fd: float) -> tuple[float, ...]:
    """(θ1, θ2, θ̇1, θ̇2, φ1, φ̇1) of ``side``'s leg (its sole flat) from two close frames of joints."""
    c = layout.columns
    th1 = -q2[:, c["ankle_pitch"]]
    th2 = q2[:, c["hip_pitch"]]
    rho = -q2[:, c["ankle_roll"]]
    phi = side_sign(side) * rho
    d = lambda a: float((a[1] - a[0]) / dt_fd)  # noqa: E731
    return float(th1[1]), float(th2[1]), d(th1), d(th2), float(phi[1]), d(phi)


def _zmp_ankle(print_: Footprint, n: int) -> np.ndarray:
    return np.tile([print_.x, print_.y], (n, 1))


def _hull_zmp(mid, fwd, lft, sup, xs, ys, axs, ays, com_h, g) -> np.ndarray:
    """Cart-table ZMP of the waist pendulum, world (N, 2)."""
    zx = xs - com_h * axs / g
    zy = ys - com_h * ays / g
    return mid[None, :] + zx[:, None] * fwd[None, :2] - side_sign(sup) * zy[:, None] * lft[None, :2]


PLANNER = Planner(
    name="double-support",
    summary="Furuta strategy III: strategy II plus a double-support phase, pendulum-length variation",
    params=PARAMS,
    run=run,
)
