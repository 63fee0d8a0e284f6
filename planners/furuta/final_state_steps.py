"""Strategy II's steps between final states (Furuta Sec. 3.5, Eq. 29, Table 3), shared with strategy III.

A Table 3 row gives the final state (θ_f, θ̇_f) of a single-leg support in
the paper's convention; :func:`table_to_b1` turns it into the link angles of
§B1 of docs/planner-math.md (:mod:`planners.furuta.joint_solving`) — the reading is explained in
:mod:`planners.furuta.final_states` — and :func:`landing_posture` puts the
swing foot on the floor at the row's stance (:func:`stance`).  At the support
exchange the swing leg becomes the support leg (:func:`relabel`, or
:func:`turned_exchange` when the new support foot is turned).

A step is the cubic of Eq. 29 per link between two states with the swing
knee's lift of Eq. 11 (:func:`sagittal_step`, :func:`clearance_amplitude`);
on the linearised 5-link model (:mod:`planners.furuta.five_link`) its ZMP
(:func:`model_zmp_sagittal`) must stay inside the sole, which
:func:`stability_range` turns into a range of final rates.

Angles [rad] (Table 3: deg), rates [rad/s], lengths [m], times [s].
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from gait_designer.planners.common.default_search import scaled_param
from gait_designer.planners.common.params import Param, robot_set_defaults
from gait_designer.planners.common.polynomials import cubic
from gait_designer.planners.errors import ParamError
from gait_designer.planners.furuta import five_link as fl
from gait_designer.planners.furuta.leg_geometry import LegLayout, other, side_sign, turn_leg
from gait_designer.robots import Robot

#: Table 3 (deg, deg/s): step length [mm] → (θ_f, θ̇_f), the paper's convention.
TABLE3: dict[str, tuple[tuple[float, ...], tuple[float, ...]]] = {
    "11mm": ((2.0, 1.0, 0.0, 177.0, 179.0), (20.0, 20.0, 0.0, 20.0, 20.0)),
    "34mm": ((10.0, 5.0, 0.0, 175.0, 178.0), (50.0, 50.0, 0.0, 50.0, 50.0)),
    "54mm": ((15.0, 8.0, 0.0, 173.0, 176.0), (70.0, 70.0, 0.0, 70.0, 70.0)),
    "stamp": ((0.0, 0.0, 0.0, 180.0, 180.0), (0.0, 0.0, 0.0, 0.0, 0.0)),
}
REST = ((0.0, 0.0, 0.0, 180.0, 180.0), (0.0, 0.0, 0.0, 0.0, 0.0))


def table_to_b1(theta_deg: tuple[float, ...], rate_deg: tuple[float, ...]) -> tuple[np.ndarray, np.ndarray]:
    """A Table 3 state (deg, deg/s) in the convention of §B1 of docs/planner-math.md (rad, rad/s)."""
    th = np.radians(np.asarray(theta_deg, dtype=float))
    w = np.radians(np.asarray(rate_deg, dtype=float))
    th[3:] = math.pi - th[3:]
    w[3:] = -w[3:]
    return th, w


def b1_to_table(theta: np.ndarray, rate: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The inverse of :func:`table_to_b1`."""
    th = np.array(theta, dtype=float)
    w = np.array(rate, dtype=float)
    th[3:] = math.pi - th[3:]
    w[3:] = -w[3:]
    return np.degrees(th), np.degrees(w)


def relabel(theta: np.ndarray, rate: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The state seen from the new support leg after the support exchange (module docstring)."""
    perm = [4, 3, 2, 1, 0]
    sign = np.array([-1.0, -1.0, 1.0, -1.0, -1.0])
    return sign * np.asarray(theta)[perm], sign * np.asarray(rate)[perm]


def stance(sup: LegLayout, sw: LegLayout, theta: np.ndarray) -> tuple[float, float]:
    """(forward distance, height) [m] of the swing ankle from the support ankle for link angles θ (5,)."""
    t1, t2, _, t4, t5 = theta
    x = sup.shank * math.sin(t1) + sup.thigh * math.sin(t2) + sw.thigh * math.sin(t4) + sw.shank * math.sin(t5)
    z = sup.shank * math.cos(t1) + sup.thigh * math.cos(t2) - sw.thigh * math.cos(t4) - sw.shank * math.cos(t5)
    return x, z


#: Table 3's rows in the order of their steps (stepping on the spot: no step)
ROWS_BY_STEP = ("stamp", "11mm", "34mm", "54mm")
STEP_CHOICE = "step_length"      # the final_state choice that solves the final state for ``step_length``
STEP_REACH = 1.25                # a step up to this times the 54 mm row's is extrapolated from the last two rows


def row_for_step(sup: LegLayout, sw: LegLayout, length: float) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """Table 3's final state (θ_f [deg], θ̇_f [deg/s], its convention) for a steady step of ``length`` [m] on these
    legs: each angle and rate linear in the step between the rows at their own stances on these legs (stepping on
    the spot at 0; beyond the 54 mm row, the line of the last two, up to ``STEP_REACH`` times its stance).
    :func:`landing_posture` then lands the foot at exactly ``length``.  At a row's own stance it is that row.
    """
    stances = np.array([stance(sup, sw, table_to_b1(*TABLE3[r])[0])[0] for r in ROWS_BY_STEP])
    top = STEP_REACH * stances[-1]
    if not 0.0 <= length <= top:
        raise ParamError(f"step_length={length * 1000:.1f} mm is beyond the steps Table 3's rows solve for on "
                         f"this robot: give 0 to {top * 1000:.0f} mm, or a row of final_state")
    k = min(int(np.searchsorted(stances, length, side="right")) - 1, len(stances) - 2)
    u = (length - stances[k]) / (stances[k + 1] - stances[k])
    a, b = TABLE3[ROWS_BY_STEP[k]], TABLE3[ROWS_BY_STEP[k + 1]]
    mix = lambda x, y: tuple(float(p + u * (q - p)) for p, q in zip(x, y))  # noqa: E731
    return mix(a[0], b[0]), mix(a[1], b[1])


def landing_posture(sup: LegLayout, sw: LegLayout, theta: np.ndarray, iterations: int = 8, *,
                    step: float | None = None) -> np.ndarray:
    """θ changed as little as possible (least squares over θ1, θ2, θ4, θ5) so that the swing ankle is level
    with the support ankle at the same stance as ``theta``'s (at ``step`` [m] when given).

    Gauss–Newton on the two conditions with the minimum-norm step
    ``Δθ = Jᵀ (J Jᵀ)⁻¹ r``; the table's legs are nearly straight, so moving one
    joint alone would need a large angle.
    """
    target_x = stance(sup, sw, theta)[0] if step is None else float(step)
    out = np.array(theta, dtype=float)
    free = [0, 1, 3, 4]
    for _ in range(iterations):
        x, z = stance(sup, sw, out)
        r = np.array([target_x - x, -z])
        if np.max(np.abs(r)) < 1e-12:
            break
        t1, t2, _, t4, t5 = out
        J = np.array([[sup.shank * math.cos(t1), sup.thigh * math.cos(t2), sw.thigh * math.cos(t4),
                       sw.shank * math.cos(t5)],
                      [-sup.shank * math.sin(t1), -sup.thigh * math.sin(t2), sw.thigh * math.sin(t4),
                       sw.shank * math.sin(t5)]])
        JJ = J @ J.T
        if abs(np.linalg.det(JJ)) < 1e-18:
            break
        out[free] += J.T @ np.linalg.solve(JJ, r)
    x, z = stance(sup, sw, out)
    if abs(z) > 1e-7 or abs(x - target_x) > 1e-7:
        raise ParamError(f"no landing posture near this final state (stance {target_x * 1000:.1f} mm); "
                         "use θf1, θf2 and θf4, θf5 of a landing pose (Table 3)")
    if out[0] < out[1] - 1e-9 or out[3] < out[4] - 1e-9:
        raise ParamError("the final state's landing posture would bend a knee backwards; "
                         "use θf1 ≥ θf2 and θf4 ≤ θf5")
    return out


LANDING_NOTE_DEG = 0.05     # [deg] a landing correction smaller than this goes unreported


def landing_note(label: str, sup: LegLayout, sw: LegLayout, theta_row: np.ndarray,
                 theta_f: np.ndarray) -> str | None:
    """The plan's warning when the final state ``label`` as given (``theta_row``, §B1) does not put the swing foot
    on the floor and :func:`landing_posture` changed it to ``theta_f``: how far the ankle was off and both sets of
    angles in Table 3's convention [deg]; None when nothing was changed (more than ``LANDING_NOTE_DEG``).

    Table 3's angles are printed to the degree: on Mk.3's legs the 34 mm and 54 mm rows leave the swing ankle 1.3
    and 3.1 mm below the support ankle (corrected by up to 2.8° and 4.3°), the 11 mm row 0.07 mm above it (0.5°);
    on the other shipped robots the 54 mm row misses by 2.9 (Mk.5) to 4.1 mm (Mk.1).
    """
    change = np.degrees(np.asarray(theta_f) - np.asarray(theta_row))
    if np.max(np.abs(change)) <= LANDING_NOTE_DEG:
        return None
    _, z = stance(sup, sw, theta_row)
    zero = np.zeros(5)
    given, used = b1_to_table(theta_row, zero)[0], b1_to_table(theta_f, zero)[0]
    where = "above" if z > 0 else "below"
    return (f"final state {label}: as given its angles leave the swing ankle {abs(z) * 1000:.1f} mm {where} the "
            f"support ankle, so the foot lands with them changed by up to {np.max(np.abs(change)):.1f}° (the least "
            f"change that puts it on the floor at the same stance): θf = ({_degrees(given)}) → ({_degrees(used)})°")


def _degrees(values: np.ndarray) -> str:
    return ", ".join(f"{v:.1f}" for v in values)


@dataclass(frozen=True)
class SteadyLanding:
    """The steady steps' final state: as chosen (``theta_row``, ``rate_row``, §B1, rad and rad/s), its landing
    posture ``theta_f`` (:func:`landing_posture`), and the warning when the two differ (:func:`landing_note`)."""

    theta_row: np.ndarray
    rate_row: np.ndarray
    theta_f: np.ndarray
    note: str | None
    step_note: str | None = None


def steady_landing(sup: LegLayout, sw: LegLayout, choice: str, *, step_length: float, rate_scale: float,
                   custom: tuple[tuple[float, ...], tuple[float, ...]] | None = None,
                   step_default: float | None = None) -> SteadyLanding:
    """The :class:`SteadyLanding` of ``final_state`` = ``choice``: a Table 3 row, the row solved for
    ``step_length`` [m] (:data:`STEP_CHOICE`, :func:`row_for_step`, landed at exactly that step, no note), or the
    ``custom`` (θ_f [deg], θ̇_f [deg/s]) of strategy II.  A row's rates are Mk.3's, times ``rate_scale``
    (``size_scale("rate", …)`` on a robot of another size: the same angles at the same fraction of a longer step);
    custom rates are taken as given.  With ``step_default`` (the parameter's default [m]), a ``step_length`` moved
    from it while a row or custom state sets the step gets ``step_note`` (:func:`unused_step_note`)."""
    solved = choice == STEP_CHOICE
    if choice == "custom" and custom is not None:
        theta_deg, rate_deg = custom
    else:
        theta_deg, rate = row_for_step(sup, sw, step_length) if solved else TABLE3[choice]
        rate_deg = tuple(r * rate_scale for r in rate)
    theta_row, rate_row = table_to_b1(theta_deg, rate_deg)
    theta_f = landing_posture(sup, sw, theta_row, step=step_length if solved else None)
    step_note = None if solved or step_default is None else unused_step_note(choice, step_length, step_default,
                                                                             stance(sup, sw, theta_f)[0])
    return SteadyLanding(theta_row, rate_row, theta_f,
                         None if solved else landing_note(choice, sup, sw, theta_row, theta_f), step_note)


STEP_NOTE = 1e-3     # [m] a step_length this near the step the chosen state walks goes unremarked


def default_step_length(robot: Robot, specs: Sequence[Param], planner: str) -> float:
    """``step_length``'s default [m] for ``planner`` on ``robot``: its robot.toml's, else the size-scaled one."""
    own = robot_set_defaults(robot, planner, specs)
    return float(own["step_length"]) if "step_length" in own else float(scaled_param(specs, "step_length",
                                                                                        robot).default)


def unused_step_note(choice: str, step_length: float, step_default: float, walked: float) -> str | None:
    """The warning when ``step_length`` [m] was moved from its default ``step_default`` but ``final_state`` =
    ``choice`` (a Table 3 row or custom) sets the step: it walks ``walked`` [m] instead."""
    if abs(step_length - step_default) <= 1e-9 or abs(step_length - walked) <= STEP_NOTE:
        return None
    return (f"step_length={step_length * 1000:.1f} mm is not used: final_state={choice} sets the steady step "
            f"({walked * 1000:.1f} mm); choose final_state={STEP_CHOICE} to walk {step_length * 1000:.1f} mm steps")


def clearance_amplitude(sup: LegLayout, sw: LegLayout, theta_mid: np.ndarray, height: float) -> float:
    """φs [rad] of the swing-knee term that lifts the swing ankle by ``height`` [m] above its level at mid-step."""
    if height <= 0:
        return 0.0
    t1, t2, _, t4, t5 = theta_mid
    hip = sup.shank * math.cos(t1) + sup.thigh * math.cos(t2)
    z0 = hip - sw.thigh * math.cos(t4) - sw.shank * math.cos(t5)
    c = (hip - sw.thigh * math.cos(t4) - (z0 + height)) / sw.shank
    if c < -1.0:
        raise ParamError(f"swing_height={height:g} m is more than the swing leg can lift; lower it")
    c = min(1.0, c)
    return t5 + math.acos(c)


@dataclass
class StepPlan:
    """One sagittal step: initial and final states (B1, rad, rad/s), the clearance φs [rad]."""

    theta0: np.ndarray
    rate0: np.ndarray
    theta_f: np.ndarray
    rate_f: np.ndarray
    phi_s: float


def sagittal_step(step: StepPlan, period: float, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Link angles, rates, accelerations ``(M, 5)`` of one step: Eq. 29 per link plus the Eq. 11 knee term."""
    th, w, a = cubic(step.theta0, step.rate0, step.theta_f, step.rate_f, period, t)
    e = math.pi / period
    tt = np.asarray(t, dtype=float)
    th[:, 4] -= step.phi_s * np.sin(e * tt) ** 2
    w[:, 4] -= step.phi_s * e * np.sin(2 * e * tt)
    a[:, 4] -= 2 * step.phi_s * e * e * np.cos(2 * e * tt)
    return th, w, a


def model_zmp_sagittal(p: fl.FiveLink, theta: np.ndarray, acc: np.ndarray) -> np.ndarray:
    """ZMP of the linearised 5-link model ahead of the support ankle (N,) [m]."""
    return -fl.ankle_moment(p, theta, acc) / (p.total_mass * p.gravity)


def stability_range(p: fl.FiveLink, sup: LegLayout, sw: LegLayout, theta_f: np.ndarray, phi_s: float, period: float,
                    half_sole: float) -> tuple[float, float] | None:
    """Final rates ω [rad/s] (all links alike, Table 3's pattern) keeping the steady step's model ZMP in the sole."""
    t = np.linspace(0.0, period, 61)
    ok = []
    grid = np.radians(np.arange(0.0, 200.5, 2.0))
    for w in grid:
        rate = w * np.array([1.0, 1.0, 0.0, -1.0, -1.0])
        th0, w0 = relabel(theta_f, rate)
        th, _, acc = sagittal_step(StepPlan(th0, w0, theta_f, rate, phi_s), period, t)
        ok.append(np.max(np.abs(model_zmp_sagittal(p, th, acc))) <= half_sole)
    ok = np.array(ok)
    if not ok.any():
        return None
    i = np.nonzero(ok)[0]
    return float(grid[i[0]]), float(grid[i[-1]])


def turned_exchange(legs: dict[str, LegLayout], sup: str, turn: float, theta2: np.ndarray, phi2: np.ndarray,
                    dt_fd: float) -> tuple[tuple[np.ndarray, np.ndarray], tuple[float, float], tuple[float, float]]:
    """The next step's start when the new support foot is turned by ``turn`` [rad]: the sagittal state (θ, θ̇), the
    lateral (φ1, φ̇1) of the models in the new foot's frame and the swing leg's roll offset (ρ, ρ̇) from the support
    leg's, from the last two frames ``dt_fd`` [s] apart of this step's θ ``(2, 5)`` and φ1 ``(2,)`` —
    :func:`relabel` with both legs' lines turned (they stand parallel in the world,
    :func:`planners.furuta.leg_geometry.swing_in_own_frame`)."""
    sw = other(sup)
    rho = side_sign(sup) * np.asarray(phi2, dtype=float)
    th = np.array([relabel(v, np.zeros(5))[0] for v in theta2])
    a1, a2, r = turn_leg(legs[sw], th[:, 0], th[:, 1], rho, turn)            # the new support leg
    b1, b2, r2 = turn_leg(legs[sup], -th[:, 4], -th[:, 3], rho, turn)         # the new swing leg
    new = np.column_stack([a1, a2, th[:, 2], -b2, -b1])
    phi = side_sign(sw) * r
    off = r2 - r                   # parallel in the world, the legs' rolls differ a little in the turned frame
    return ((new[1], (new[1] - new[0]) / dt_fd), (float(phi[1]), float((phi[1] - phi[0]) / dt_fd)),
            (float(off[1]), float((off[1] - off[0]) / dt_fd)))
