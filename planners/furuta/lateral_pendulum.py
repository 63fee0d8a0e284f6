"""Lateral plane: the 1-link virtual inverted pendulum (Furuta Eqs. 25–28) and its final states (Eqs. 30–32, Table 2).

Angles, in the support leg's own sense
--------------------------------------
``φ1`` is the support leg's roll from the vertical, **negative when the leg
leans towards the support side** (the centre of mass moving over the
support foot), as in Eq. 25 where φ1 = q0 cosh(·) − q_m ≤ 0.  In world
terms the leg's roll about +x is ``ρ = s φ1`` with s = +1 for the left leg
and −1 for the right one (the sign alternates with the support side,
docs/planner-math.md §C8).  Eqs. 26–27 give the other relative angles:

    φ2 = π/2 + κ φ1   (support leg to pelvis; κ = 2/3 in Eq. 26, κ = 1 in Eq. 31)
    φ3 = π + φ1       (pelvis to swing leg, Eqs. 27 and 32)

so the pelvis rolls by ``β = (1 − κ) ρ`` — with κ = 2/3 the swing side of
the pelvis rises, which lifts the swing foot — and the swing leg by
``(2 − κ) ρ``; with κ = 1 the legs stay parallel and the pelvis level
(Eqs. 31–32), a parallelogram in which the swing foot keeps its height.

The pendulum (Eqs. 25, 28)
--------------------------
With ψ = φ1 + q_m the lean of the ankle→centre-of-mass line (q_m the
"maximum incline", the lean when the leg is vertical), a zero ankle torque
gives ψ̈ = α² ψ, so over a step 0 ≤ t ≤ T

    φ1 = q0 cosh(α (t − T/2)) − q_m,   q0 = q_m / cosh(αT/2),       (Eq. 25)
    α = √(g / L)                                                   (Eq. 28)

— the leg is vertical at both ends of the step (the support exchange, with
the centre of mass midway between the feet) and leans most at mid-step.
:func:`lateral_model` computes ``α`` and ``q_m`` of the robot itself by a
numerical linearisation with pinocchio: the angular momentum about the
support ankle's roll axis per unit φ̇1 (``a``), the gravity moment ``g0 +
b φ1`` about it, ``α² = b/a``, ``q_m = g0/b``, and the equivalent length
``L = g a / b``.  A longer *virtual* length (a smaller α) makes the centre
of mass move more slowly than it would fall, so the ZMP moves inwards of
the ankle near the support exchange (Furuta Fig. 20: 0–20 mm inwards).

Final states (Eqs. 30–32, Table 2)
----------------------------------
Strategy II moves θl1 (= φ1) by cubics (Eq. 30, :mod:`planners.common.polynomials`) with
θl2 = π/2 + θl1, θl3 = π + θl1 (Eqs. 31–32).  Table 2's two rows are read
as the two states of a stamping step: the lean at mid-step
(−12.5°, at rest; 77.5 = 90 − 12.5, 167.5 = 180 − 12.5) and the support
exchange (0°, 109°/s, legs vertical).  One step is then two cubics:
exchange → mid-step and mid-step → exchange (:func:`stamping_roll`).

Between double supports (strategies III and IV)
-----------------------------------------------
With a double support after each step the single support follows Eq. 25's
law with no ankle torque on an orbit whose apex lean is chosen so that the
double support's virtual pendulum (:mod:`planners.furuta.double_support_pendulum`)
mirrors the state it receives (:func:`lateral_apex`); each step is joined to
the state the double support before it left (:func:`single_support_roll`,
:func:`lateral_orbit`, :func:`lateral_exit`).  When the walk turns, the
double support runs in the mean heading of its feet, and the step's lateral
end is shifted to match (:func:`frame_shift`, :func:`turned_single_support`).

Units: rad, rad/s, s, m.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin
from scipy.optimize import brentq

from gait_designer.planners.common.gait import Footprint
from gait_designer.planners.common.polynomials import cubic, quintic
from gait_designer.planners.errors import InfeasiblePlanError
from gait_designer.planners.furuta.footprints import print_frame
from gait_designer.planners.furuta.joint_solving import base_on_support, single_support_joints, waist_exit
from gait_designer.planners.furuta.leg_geometry import leg_layout, side_sign

if TYPE_CHECKING:
    from gait_designer.robots import Robot

REST_MARGIN = 0.006       # [m] the COG at rest on one sole stays this far inside its inner edge (rest_lean)
KAPPA_EQ26 = 2.0 / 3.0   # Eq. 26: φ2 = π/2 + (2/3) φ1
KAPPA_EQ31 = 1.0         # Eq. 31: θl2 = π/2 + θl1

#: Table 2 (deg, deg/s): (θ_f, θ̇_f) rows; θl2, θl3 follow Eqs. 31–32.
TABLE2 = (((-12.5, 77.5, 167.5), (0.0, 0.0, 0.0)), ((0.0, 90.0, 180.0), (109.0, 109.0, 109.0)))


@dataclass(frozen=True)
class LateralModel:
    """The robot's 1-link lateral pendulum on one support leg (module docstring).

    ``a`` [kg m²], ``b`` [N m/rad], ``g0`` [N m]: ``a φ̈1 = b φ1 + g0 + u``
    (u the floor's moment about the ankle roll axis, in φ1's sense);
    ``kappa`` the pelvis factor of Eq. 26; ``gravity`` [m/s²];
    ``total_mass`` [kg]; ``height`` [m] of the centre of mass over the ankle.
    """

    a: float
    b: float
    g0: float
    kappa: float
    gravity: float
    total_mass: float
    height: float

    @property
    def alpha(self) -> float:
        """α = √(b/a) [1/s] of the robot (Eq. 28 with L = :attr:`length`)."""
        return math.sqrt(self.b / self.a)

    @property
    def q_m(self) -> float:
        """The lean ψ [rad] of the centre of mass seen from the ankle when the leg is vertical."""
        return self.g0 / self.b

    @property
    def length(self) -> float:
        """The equivalent pendulum length L = g / α² [m]."""
        return self.gravity / self.alpha ** 2


def leg_rolls(phi1: np.ndarray, support: str, kappa: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """World rolls (support leg, swing leg, pelvis) [rad] for the support leg's φ1 (Eqs. 26–27)."""
    rho = side_sign(support) * np.asarray(phi1, dtype=float)
    beta = (1.0 - kappa) * rho
    return rho, beta + rho, beta


def relative_angles(phi1: np.ndarray, kappa: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(φ1, φ2, φ3) of Eqs. 25–27 [rad]."""
    p = np.asarray(phi1, dtype=float)
    return p, math.pi / 2 + kappa * p, math.pi + p


def lateral_configuration(robot: Robot, support: str, phi1: float, kappa: float,
                          theta: np.ndarray | None = None) -> np.ndarray:
    """Pinocchio configuration: sagittal link angles ``theta`` (5,) (default: legs straight), support leg
    at φ1, its sole flat at its zero-pose place."""
    rs, rw, beta = leg_rolls(np.array([phi1]), support, kappa)
    th = np.zeros((1, 5)) if theta is None else np.asarray(theta, dtype=float).reshape(1, 5)
    q = single_support_joints(robot, support, th, roll_support=rs, roll_swing=rw, pelvis_roll=beta)
    sole = leg_layout(robot, support).sole
    base = base_on_support(robot, q, support, np.eye(3)[None], sole[None])
    return np.concatenate([base[0, :3], base[0, [4, 5, 6, 3]], q[0]])


def lateral_model(robot: Robot, support: str = "left", kappa: float = KAPPA_EQ26, eps: float = 1e-6,
                  theta: np.ndarray | None = None) -> LateralModel:
    """Linearise the robot's lateral motion about φ1 = 0 with pinocchio (module docstring).

    ``theta`` (5,): the sagittal posture to linearise at (default: standing straight).
    """
    model = robot.model
    data = model.createData()
    s = side_sign(support)
    ankle = leg_layout(robot, support).ankle
    M = robot.mass
    g = float(-model.gravity.linear[2])
    q0 = lateral_configuration(robot, support, 0.0, kappa, theta)
    v = pin.difference(model, lateral_configuration(robot, support, -eps, kappa, theta),
                       lateral_configuration(robot, support, eps, kappa, theta)) / (2 * eps)
    pin.computeCentroidalMomentum(model, data, q0, v)
    c0 = np.array(data.com[0])
    H_x = float(data.hg.angular[0] + np.cross(c0 - ankle, data.hg.linear)[0])

    def com_y(phi: float) -> float:
        return float(pin.centerOfMass(model, data, lateral_configuration(robot, support, phi, kappa, theta))[1])

    a = s * H_x
    b = -s * M * g * (com_y(eps) - com_y(-eps)) / (2 * eps)
    g0 = -s * M * g * (com_y(0.0) - ankle[1])
    if a <= 0 or b <= 0:
        raise InfeasiblePlanError(f"robot '{robot.name}': the lateral model is not an inverted pendulum "
                                  f"(a={a:g}, b={b:g})")
    return LateralModel(a=float(a), b=float(b), g0=float(g0), kappa=float(kappa), gravity=g, total_mass=M,
                        height=float(c0[2] - ankle[2]))


def pendulum_roll(q_m: float, alpha: float, period: float, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """φ1, φ̇1, φ̈1 of Eq. 25 over one step of ``period`` [s] (vertical leg at t = 0 and T)."""
    t = np.asarray(t, dtype=float)
    q0 = q_m / math.cosh(alpha * period / 2)
    x = alpha * (t - period / 2)
    return q0 * np.cosh(x) - q_m, q0 * alpha * np.sinh(x), q0 * alpha ** 2 * np.cosh(x)


def pelvis_fade(s: np.ndarray, *, rest: bool) -> np.ndarray:
    """The fade of Eq. 26's pelvis coupling over a step's phase ``s`` = t/T: sin²(πs), 0 at both support exchanges
    (pelvis level, both feet flat).  The first and last steps begin or end at rest with the leg leaning (ρ ≠ 0,
    where the start and stop double supports have no pelvis roll), so there it is |sin(πs)|³: no pelvis roll
    acceleration at lift-off or touch-down — sin²'s jerks a heavy trunk sideways as the foot lifts.  A trade, not
    a free gain: at the lift-off frame the multi-body ZMP is then within 0.2–1.4 mm of the lateral model on the
    shipped robots (0.2–8.4 mm with sin²; 16 mm on Unitree G1), while over the rest of that single support,
    where the model has no pelvis roll, it strays up to 1.7–4.2 mm further from it than with sin²; the robots'
    support margins change by −0.6 to +1.0 mm.  The power 3 rather than 4 keeps the first step's ZMP within
    Fig. 20's 20 mm inwards on Mk.3 (sin⁴: 20.1 mm)."""
    f = np.abs(np.sin(math.pi * np.asarray(s, dtype=float)))
    return f ** 3 if rest else f * f


def rest_lean(robot: Robot, lat: LateralModel) -> float:
    """The largest lean ψ [rad] of the ankle→COG line inwards at which the robot can stand on one sole: its
    centre of mass (and so its ZMP, at rest) ``REST_MARGIN`` inside the sole's inner edge."""
    return math.atan(max(0.0, 0.5 * robot.sole_width - REST_MARGIN) / lat.height)


def exchange_rate(q_m: float, alpha: float, period: float) -> float:
    """|φ̇1| [rad/s] of Eq. 25 at the support exchange."""
    return q_m * alpha * math.tanh(alpha * period / 2)


def stamping_roll(lean_mid: float, rate_exchange: float, period: float, t: np.ndarray,
                  start: tuple[float, float] | None = None,
                  end: tuple[float, float] | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """φ1 of a Table-2 step (Eqs. 30–32): exchange → mid-step lean → exchange, two cubics of T/2.

    ``lean_mid`` [rad] (negative: towards the support foot, Table 2: −12.5°),
    ``rate_exchange`` [rad/s] (Table 2: 109°/s) the rate at the support
    exchange, where the leg is vertical.  ``start``/``end`` replace the
    exchange states (φ1, φ̇1) of the first or second half (starting from or
    stopping at rest).
    """
    t = np.asarray(t, dtype=float)
    h = period / 2
    s0 = (0.0, -rate_exchange) if start is None else start
    s1 = (0.0, rate_exchange) if end is None else end
    first = t < h
    out = [np.zeros_like(t) for _ in range(3)]
    a = cubic(s0[0], s0[1], lean_mid, 0.0, h, t[first])
    b = cubic(lean_mid, 0.0, s1[0], s1[1], h, t[~first] - h)
    for k in range(3):
        out[k][first] = a[k]
        out[k][~first] = b[k]
    return out[0], out[1], out[2]


def model_moment(model: LateralModel, phi1: np.ndarray, phi1_dd: np.ndarray) -> np.ndarray:
    """The floor's moment about the ankle roll axis ``(N,)`` [N m] in φ1's sense: ``a φ̈1 − b φ1 − g0``.

    The model's ZMP lies ``−u / (M g)`` inwards of the ankle (towards the
    swing side).
    """
    return model.a * np.asarray(phi1_dd) - model.b * np.asarray(phi1) - model.g0


# ============================================================================ between double supports

def lateral_apex(lat: LateralModel, leg: float, T_s: float, T_d: float, omega_v: float) -> float:
    """Apex lean ψ_mid [rad] of the single support's lateral pendulum for a double support of length g/ω_v².

    The waist enters the double support at d = L sin|φ1_b| from the centre with
    v = L cos φ1_b φ̇1_b (legs as a parallelogram of length ``leg``); the
    symmetric virtual pendulum of the double support needs ``tanh(ω T_d / 2) / ω = d / v``.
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
                                  "change double_support_ratio or lateral_height_ratio")
    return brentq(f, lo, hi, xtol=1e-12)


def lateral_orbit(psi_mid: float, q_m: float, alpha: float, T_s: float, t: np.ndarray):
    """φ1, φ̇1, φ̈1 of Eq. 25's law with apex lean ``psi_mid − q_m`` at mid-step: ψ_mid cosh(α(t − T_s/2)) − q_m."""
    x = alpha * (np.asarray(t, dtype=float) - T_s / 2)
    return psi_mid * np.cosh(x) - q_m, psi_mid * alpha * np.sinh(x), psi_mid * alpha ** 2 * np.cosh(x)


def single_support_roll(psi_mid: float, q_m: float, alpha: float, T_s: float, t: np.ndarray,
                        start: tuple[float, float] | None, last: bool,
                        end_shift: tuple[float, float] = (0.0, 0.0)) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """φ1 (and rates) of a single support of strategies III and IV: the robot's lateral pendulum with no ankle torque.

    A steady step follows Eq. 25's orbit (:func:`lateral_orbit`), joined over
    its first half by a quintic to the state ``start`` = (φ1, φ̇1) that the
    double support left, and over its second half to the orbit's end moved by
    ``end_shift`` (:func:`frame_shift`).  The first step (``start`` None) leaves
    the mid-step lean at rest and the last one returns to it, by quintics
    ending on / leaving the orbit.
    """
    b = [float(v[0]) for v in lateral_orbit(psi_mid, q_m, alpha, T_s, np.array([0.0]))]
    e = [float(v[0]) for v in lateral_orbit(psi_mid, q_m, alpha, T_s, np.array([T_s]))]
    apex = psi_mid - q_m
    s0 = (apex, 0.0, 0.0) if start is None else (start[0], start[1], b[2])
    s1 = (apex, 0.0, 0.0) if last else (e[0] + end_shift[0], e[1] + end_shift[1], e[2])
    tt = np.asarray(t, dtype=float)
    if start is None or last:
        return tuple(v.ravel() for v in quintic(s0, s1, T_s, tt))
    phi, dphi, ddphi = lateral_orbit(psi_mid, q_m, alpha, T_s, tt)
    half = T_s / 2
    c, dc, ddc = (v.ravel() for v in quintic((s0[0] - b[0], s0[1] - b[1], 0.0), (0.0, 0.0, 0.0), half,
                                             np.minimum(tt, half)))
    first_half = tt < half
    phi, dphi, ddphi = phi + c, dphi + dc * first_half, ddphi + ddc * first_half
    if end_shift != (0.0, 0.0):
        c, dc, ddc = (v.ravel() for v in quintic((0.0, 0.0, 0.0), (end_shift[0], end_shift[1], 0.0), half,
                                                 np.maximum(tt - half, 0.0)))
        phi, dphi, ddphi = phi + c, dphi + dc * ~first_half, ddphi + ddc * ~first_half
    return phi, dphi, ddphi


def frame_shift(side: str, along: float, rate: float, turn: float, lever: float) -> tuple[float, float]:
    """(Δφ1, Δφ̇1): how ``side``'s lateral lean and lean rate change when the same motion is seen in a frame turned
    by ``turn`` [rad] about the vertical.

    A hip ``along`` [m] ahead of the ankle (moving forward at ``rate`` [m/s])
    lies ``turn · along`` further to the right in the turned frame; the leg,
    ``lever`` [m] from ankle to hip, rolls by φ1 = −s Y / lever for a lateral
    offset Y (s = +1 left, −1 right).  A double support between footprints of
    different headings runs in their mean heading: with the single supports'
    lateral ends shifted by this much it starts and ends as in a straight walk.
    """
    s = side_sign(side)
    return s * turn * along / lever, s * turn * rate / lever


def turned_single_support(robot: Robot, support: Footprint, next_yaw: float, lever: float,
                          orbit: tuple[float, float, float, float], start: tuple[float, float] | None, last: bool,
                          tt: np.ndarray, theta: np.ndarray, yaws: tuple[np.ndarray, np.ndarray],
                          sole: tuple[np.ndarray, np.ndarray], pitch: np.ndarray | None = None
                          ) -> tuple[np.ndarray, np.ndarray, tuple[np.ndarray, np.ndarray]]:
    """A single support of strategies III and IV on the ``support`` print whose double support after it runs in the
    heading ``next_yaw`` [rad] (the mean of the prints): its lateral end is shifted by :func:`frame_shift` for the
    waist's forward state at the end.

    The lean φ1 is :func:`single_support_roll` on ``orbit`` = (ψ_mid, q_m,
    α, T_s) from ``start`` (``last``: the closing step) over the step's times
    ``tt`` (the last two 1e-4 s apart, at its end); both legs roll together,
    the support leg at the link angles ``theta (M, 5)`` (its sole pitched by
    ``pitch``), the pelvis and the swing sole at ``yaws`` = (pelvis, swing
    sole); ``sole`` is the support sole (R, p) at those times.  Returns φ1, the
    joints and the waist's exit (position, velocity) for the double support.
    """
    psi_mid, q_m, alpha, T_s = orbit
    pelvis_yaw, swing_yaw = yaws

    def roll(end_shift: tuple[float, float]) -> np.ndarray:
        return single_support_roll(psi_mid, q_m, alpha, T_s, tt, start, last, end_shift)[0]

    def joints(phi1: np.ndarray) -> np.ndarray:
        rho = side_sign(support.side) * phi1
        return single_support_joints(robot, support.side, theta, roll_support=rho, roll_swing=rho, support_pitch=pitch,
                                     pelvis_yaw=pelvis_yaw, support_yaw=support.yaw, swing_yaw=swing_yaw)

    phi1 = roll((0.0, 0.0))
    q = joints(phi1)
    entry = waist_exit(robot, q[-2:], support.side, (sole[0][-2:], sole[1][-2:]), 1e-4)
    turn = next_yaw - support.yaw
    if abs(turn) < 1e-12:
        return phi1, q, entry
    fwd, _ = print_frame(support)
    d = frame_shift(support.side, float((entry[0][:2] - [support.x, support.y]) @ fwd[:2]),
                    float(entry[1][:2] @ fwd[:2]), turn, lever)
    phi1 = roll((-d[0], -d[1]))
    q = joints(phi1)
    return phi1, q, waist_exit(robot, q[-2:], support.side, (sole[0][-2:], sole[1][-2:]), 1e-4)


def lateral_exit(psi_mid: float, q_m: float, alpha: float, T_s: float) -> np.ndarray:
    """(φ1, φ̇1) on Eq. 25's orbit at the start of a single support: what a double support must leave."""
    return np.array([float(v[0]) for v in lateral_orbit(psi_mid, q_m, alpha, T_s, np.array([0.0]))[:2]])
