"""From a planner's motion to a finished plan: multi-body COM and ZMP, indices, torques, metrics, warnings.

Everything here is computed from the joint trajectory itself with the robots
package, so every planner is judged by the same code:

* COM: ``robots.kinematics.center_of_mass``; ZMP: ``robots.zmp.multibody_zmp``
  (Kurazume Eqs. 7–8 with the rotational terms); the single-mass ZMP of that
  COM (``robots.zmp.zmp_from_com``, Eq. 1) as a plot series — these, the
  knee indices, the sole positions and the torques below all come from one
  pass of kinematics (``robots.walk_quantities.walk_quantities``);
* the support polygon (the support sole, or the convex hull of both soles in
  double support, :mod:`planners.common.support_polygon`) and the signed margin of
  the ZMP in it;
* the *support leg* of a frame: the support foot in single support; in double
  support the foot whose sole centre is nearer the reference ZMP;
* KSI (Eq. 17) and KTI (Eq. 18) of the support leg (``robots.indices``),
  averaged over single support; the support-knee angle in the paper's
  convention (180° = stretched);
* joint torques by inverse dynamics (``robots.dynamics.inverse_dynamics``),
  the joint power Σ|τ q̇| [W], the energy over the walk and over one steady
  walking cycle (two steps in the middle, ``motion.info["cycle_s"]`` when the
  planner gives it), joint speeds;
* the electrical power of the servos Σ(|τ q̇| + τ²/k_m²) [W] with the motor
  constants of the servo map (``robots.servos``; joints without a servo
  count their mechanical power only) and its energy over the walk and the
  cycle: the holding torque's Joule heat that the mechanical energy misses
  (Kurazume Table I compares the actuators' energy consumption).

Warnings, in words: the ZMP outside the support polygon (when, by how much),
joints beyond their range or speed limit (which, when, value against limit),
servos asked more than 1.1 × their stall torque (which, when, torque against stall),
soles the joints do not bring to their planned place (unreachable targets,
stretched knees; also the metric ``sole_error_max_m``), and whatever the
planner reported.
"""
from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from gait_designer.planners.common.footsteps import SIDES
from gait_designer.planners.common.gait import GaitPlan, Motion
from gait_designer.planners.common.support_polygon import intervals, support_margin
from gait_designer.planners.common.walking_limits import limit_warnings
from gait_designer.planners.errors import PlannerError
from gait_designer.robots import Robot
from gait_designer.robots.dynamics import electrical_energy, electrical_power, energy
from gait_designer.robots.indices import knee_angle_deg
from gait_designer.robots.servos import motor_constants
from gait_designer.robots.walk_quantities import walk_quantities
from gait_designer.robots.zmp import zmp_from_com

ZMP_TOLERANCE = 1e-4      # [m] the ZMP may touch the polygon's edge by this much before a warning
SOLE_TOLERANCE = 1e-3     # [m] a sole farther than this from its planned place is reported
OVERLOAD = 1.1            # a joint torque above this multiple of its servo's stall torque is reported
MAX_REPORTS = 4           # intervals reported per kind of violation; the rest are counted


def support_leg(support: np.ndarray, feet: dict[str, np.ndarray], zmp_ref: np.ndarray) -> np.ndarray:
    """(N,) "left"/"right": the support foot, or in double support the one nearer the reference ZMP."""
    sup = np.asarray(support, dtype=object)
    dl = np.linalg.norm(feet["left"][:, :2] - zmp_ref, axis=1)
    dr = np.linalg.norm(feet["right"][:, :2] - zmp_ref, axis=1)
    near = np.where(dl <= dr, "left", "right").astype(object)
    return np.where(sup == "double", near, sup).astype(object)


def _pick(per_side: dict[str, np.ndarray], leg: np.ndarray) -> np.ndarray:
    """Per frame, the value of the leg named in ``leg (N,)``."""
    return np.where(leg == "left", per_side["left"], per_side["right"])


def cycle_window(motion: Motion, params: dict[str, Any]) -> tuple[float, float]:
    """(t0, t1) [s] of one steady walking cycle: the planner's, else two step periods in the middle."""
    cyc = motion.info.get("cycle_s")
    if cyc is not None:
        return float(cyc[0]), float(cyc[1])
    duration = (motion.n - 1) * motion.dt
    period = params.get("step_period")
    if period is None or 2 * float(period) >= duration:
        return 0.0, duration
    mid = 0.5 * duration
    return mid - float(period), mid + float(period)


def _fmt_interval(t: np.ndarray, i0: int, i1: int) -> str:
    """"at t=…" or "from t=… to t=…" for the samples i0 … i1 of ``t`` [s]."""
    return f"at t={t[i0]:.2f} s" if i0 == i1 else f"from t={t[i0]:.2f} s to t={t[i1]:.2f} s"


def _interval_warnings(bad: np.ndarray, what: str, describe: Callable[[int, int], str]) -> list[str]:
    """One line per stretch of ``bad`` (N,) samples, at most ``MAX_REPORTS``, then how many more there are.

    Each line is ``what`` (the violation, e.g. "ZMP outside the support
    polygon") and ``describe(i0, i1)`` for the stretch of samples i0 … i1.
    """
    runs = intervals(bad)
    out = [f"{what} {describe(i0, i1)}" for i0, i1 in runs[:MAX_REPORTS]]
    if len(runs) > MAX_REPORTS:
        out.append(f"{what} in {len(runs) - MAX_REPORTS} more intervals")
    return out


def zmp_warnings(t: np.ndarray, margin: np.ndarray, support: np.ndarray) -> list[str]:
    """Words for every stretch of time with the ZMP outside the support polygon (``margin`` (N,) [m])."""
    def describe(i0: int, i1: int) -> str:
        j = i0 + int(np.argmin(margin[i0:i1 + 1]))
        phase = "double support" if support[j] == "double" else f"{support[j]} single support"
        return f"{_fmt_interval(t, i0, i1)} ({phase}), by up to {-margin[j] * 1000:.1f} mm at t={t[j]:.2f} s"

    return _interval_warnings(margin < -ZMP_TOLERANCE, "ZMP outside the support polygon", describe)


def joint_warnings(robot: Robot, t: np.ndarray, q: np.ndarray, qdot: np.ndarray) -> list[str]:
    """Words for joints beyond their range [rad] or their speed limit [rad/s]."""
    out = []
    lo, hi = robot.lower_limits, robot.upper_limits
    vmax = robot.velocity_limits
    for j, name in enumerate(robot.joint_names):
        for bad, kind, lim in ((q[:, j] < lo[j] - 1e-6, "below", lo[j]), (q[:, j] > hi[j] + 1e-6, "above", hi[j])):
            def beyond(i0: int, i1: int) -> str:
                seg = q[i0:i1 + 1, j]
                k = i0 + int(np.argmin(seg) if kind == "below" else np.argmax(seg))
                return (f"{_fmt_interval(t, i0, i1)}: {q[k, j]:.3f} rad ({np.degrees(q[k, j]):.1f}°) "
                        f"vs limit {lim:.3f} rad ({np.degrees(lim):.1f}°)")

            out += _interval_warnings(bad, f"{name} {kind} its range", beyond)
        if np.isfinite(vmax[j]):
            def faster(i0: int, i1: int) -> str:
                k = i0 + int(np.argmax(np.abs(qdot[i0:i1 + 1, j])))
                return f"{_fmt_interval(t, i0, i1)}: {abs(qdot[k, j]):.2f} rad/s vs {vmax[j]:.2f} rad/s"

            out += _interval_warnings(np.abs(qdot[:, j]) > vmax[j] + 1e-9, f"{name} faster than its limit", faster)
    return out


def _stall_columns(robot: Robot) -> list[tuple[str, int, float]]:
    """(joint, column, stall torque [N m]) of every joint whose servo has a stall torque."""
    return [(j, robot.column(j), s.stall_torque_Nm) for j, s in robot.servos.items()
            if j in robot.joint_names and s.stall_torque_Nm > 0]


def overload_warnings(robot: Robot, t: np.ndarray, tau: np.ndarray) -> list[str]:
    """Words for servos the walk asks more than ``OVERLOAD`` × their stall torque (``tau`` (N, J) [N m]).

    A position servo cannot give more than its stall torque: beyond it the
    joint gives way and the robot does not follow the plan (a stall figure is
    nominal, so 10 % over it is reported, not the first newton-millimetre).
    """
    out = []
    for joint, col, stall in _stall_columns(robot):
        load = np.abs(tau[:, col])

        def beyond(i0: int, i1: int, load: np.ndarray = load, stall: float = stall) -> str:
            k = i0 + int(np.argmax(load[i0:i1 + 1]))
            return (f"{_fmt_interval(t, i0, i1)}: {load[k]:.2f} N m vs {stall:.2f} N m ({load[k] / stall:.2f}×); "
                    "use a stronger servo or a gentler gait")

        out += _interval_warnings(load > OVERLOAD * stall, f"{joint} beyond its servo's stall torque", beyond)
    return out


def sole_warnings(t: np.ndarray, feet: dict[str, np.ndarray], soles: dict[str, np.ndarray]) -> tuple[list[str], float]:
    """Words for soles that the joint trajectory does not bring to their planned place (unreachable
    targets: a stretched knee, Eq. 21), and the largest such distance [m].

    ``feet[side] (N, 4)`` the planned soles, ``soles[side] (N, 3)`` the model's
    sole positions (:func:`robots.walk_quantities.walk_quantities`) [m]."""
    out = []
    worst = 0.0
    for side in SIDES:
        miss = np.linalg.norm(soles[side] - feet[side][:, :3], axis=1)
        worst = max(worst, float(miss.max()))

        def off(i0: int, i1: int) -> str:
            k = i0 + int(np.argmax(miss[i0:i1 + 1]))
            return (f"{_fmt_interval(t, i0, i1)}, by up to {miss[k] * 1000:.1f} mm at t={t[k]:.2f} s: the target is "
                    f"out of the leg's reach (stretched knee, Eq. 21) or asks for a pose its joints cannot take; "
                    f"lower com_height, shorten step_length or turn less")

        out += _interval_warnings(miss > SOLE_TOLERANCE, f"{side} sole off its planned place", off)
    return out, worst


def check_motion(robot: Robot, motion: Motion) -> None:
    """Raise :class:`PlannerError` for a motion whose arrays have the wrong shapes or non-finite values."""
    n = motion.n
    shapes = {"base": (n, 7), "q": (n, robot.dof), "zmp_ref": (n, 2)}
    for name, shape in shapes.items():
        a = np.asarray(getattr(motion, name))
        if a.shape != shape:
            raise PlannerError(f"the planner produced {name} of shape {a.shape}, expected {shape}")
        if not np.all(np.isfinite(a)):
            raise PlannerError(f"the planner produced non-finite values in {name}; change the parameters")
    for side in SIDES:
        if side not in motion.feet or np.asarray(motion.feet[side]).shape != (n, 4):
            raise PlannerError(f"the planner produced no (N, 4) {side} foot trajectory")
    if n < 3:
        raise PlannerError("a plan needs at least three samples; lower dt or lengthen the walk")


def _energies(tau: np.ndarray, qdot: np.ndarray, dt: float, k_m: np.ndarray, cycle: np.ndarray) -> dict[str, float]:
    """Mechanical and electrical energy [J] over the walk and over the samples ``cycle`` (N,) of one steady cycle.

    ``tau``, ``qdot`` (N, J) joint torques [N m] and speeds [rad/s], ``dt`` [s],
    ``k_m`` (J,) the motor constants (``robots.servos``).
    """
    long_enough = cycle.sum() >= 2
    return {
        "energy_J": energy(tau, qdot, dt),
        "energy_cycle_J": float(energy(tau[cycle], qdot[cycle], dt) if long_enough else 0.0),
        "electrical_energy_J": electrical_energy(tau, qdot, dt, k_m),
        "electrical_energy_cycle_J": float(electrical_energy(tau[cycle], qdot[cycle], dt, k_m) if long_enough else 0.0),
    }


def stall_torque_ratio_max(robot: Robot, tau: np.ndarray) -> float | None:
    """max over frames and servos of |τ_j| / τ_stall,j: the largest share of a servo's stall torque the walk asks
    (``tau`` (N, J) [N m]); None when no joint has a servo with a stall torque."""
    cols = _stall_columns(robot)
    if not cols or not len(tau):
        return None
    idx, stall = np.array([c for _, c, _ in cols]), np.array([s for _, _, s in cols], dtype=float)
    return float((np.abs(tau[:, idx]) / stall).max())


def evaluate(robot: Robot, motion: Motion, *, planner: str, params: dict[str, Any]) -> GaitPlan:
    """The :class:`GaitPlan` of ``motion`` with every metric of the CONTRACT (``plan_time_s`` is left to the caller).

    The COM, the multi-body ZMP (Eqs. 7–8), KSI and KTI (Eqs. 17–18), the sole
    positions and the torques come from one pass of kinematics; see the
    module docstring for the metrics and the warnings.
    """
    check_motion(robot, motion)
    dt, t = motion.dt, motion.t
    base, q = np.asarray(motion.base, float), np.asarray(motion.q, float)
    feet = {s: np.asarray(motion.feet[s], float) for s in SIDES}
    support = np.asarray(motion.support, dtype=object)
    zmp_ref = np.asarray(motion.zmp_ref, float)

    walk = walk_quantities(robot, base, q, dt, list(support), feet)
    com, zmp = walk.com, walk.zmp
    err = np.linalg.norm(zmp - zmp_ref, axis=1)
    margin = support_margin(zmp, feet, support, robot.sole_length, robot.sole_width)
    leg = support_leg(support, feet, zmp_ref)
    single = support != "double"

    knee = {s: knee_angle_deg(robot, s, q) for s in SIDES}
    ksi, kti, dyn = walk.ksi, walk.kti, walk.dynamics
    tau, qdot = dyn.tau, dyn.qdot
    knee_col = {s: robot.column(robot.legs[s].knee) for s in SIDES}
    knee_tau = {s: tau[:, knee_col[s]] for s in SIDES}
    power = np.abs(tau * qdot).sum(axis=1)
    k_m = motor_constants(robot)
    power_el = electrical_power(tau, qdot, k_m)

    t0, t1 = cycle_window(motion, params)
    cyc = (t >= t0 - 1e-9) & (t <= t1 + 1e-9)

    knee_sup = _pick(knee, leg)
    ksi_sup = _pick(ksi, leg)
    kti_sup = _pick(kti, leg)
    tau_sup = _pick(knee_tau, leg)
    speed = np.abs(qdot).max(axis=1) if qdot.shape[1] else np.zeros(motion.n)
    mean = lambda a: float(a[single].mean()) if single.any() else float(a.mean())  # noqa: E731

    metrics: dict[str, Any] = {
        "zmp_error_rms_m": float(np.sqrt(np.mean(err ** 2))),
        "zmp_error_max_m": float(err.max()),
        "zmp_margin_min_m": float(margin.min()),
        "ksi_mean": mean(ksi_sup),
        "kti_mean": mean(kti_sup),
        "knee_angle_max_deg": float(knee_sup.max()),
        "knee_torque_rms_Nm": float(np.sqrt(np.mean(tau_sup ** 2))),
        **_energies(tau, qdot, dt, k_m, cyc),
        "stall_torque_ratio_max": stall_torque_ratio_max(robot, tau),
        "waist_height_range_m": float(base[:, 2].max() - base[:, 2].min()),
        "joint_speed_max_rad_s": float(speed.max()),
        "iterations_run": motion.iterations_run,
        "converged": motion.converged,
        "plan_time_s": None,
    }
    zsm = zmp_from_com(com, dt)
    series: dict[str, np.ndarray] = {
        "zmp_single_mass_x": zsm[:, 0], "zmp_single_mass_y": zsm[:, 1],
        "zmp_error_m": err, "zmp_margin_m": margin,
        "waist_height": base[:, 2], "com_height": com[:, 2],
        "knee_angle_deg": knee_sup, "knee_angle_left_deg": knee["left"], "knee_angle_right_deg": knee["right"],
        "ksi": ksi_sup, "kti": kti_sup,
        "knee_torque_Nm": np.abs(tau_sup), "knee_torque_left_Nm": np.abs(knee_tau["left"]),
        "knee_torque_right_Nm": np.abs(knee_tau["right"]),
        "power_W": power, "electrical_power_W": power_el, "joint_speed_max_rad_s": speed,
    }
    for name, values in motion.series.items():
        series.setdefault(name, np.asarray(values, dtype=float))
    info = dict(motion.info)
    info.setdefault("cycle_s", [t0, t1])
    soles, sole_miss = sole_warnings(t, feet, walk.soles)
    metrics["sole_error_max_m"] = sole_miss
    warnings = list(motion.warnings) + zmp_warnings(t, margin, support) + joint_warnings(robot, t, q, qdot) + soles
    warnings += overload_warnings(robot, t, tau) + limit_warnings(robot, motion.footsteps)
    return GaitPlan(
        robot=robot.name, planner=planner, params=dict(params), dt=dt, t=t, com=com, zmp_ref=zmp_ref, zmp=zmp,
        base=base, feet=feet, support=support, joint_names=tuple(robot.joint_names), q=q, warnings=warnings,
        metrics=metrics, footsteps=list(motion.footsteps), series=series, info=info, history=list(motion.history),
    )
