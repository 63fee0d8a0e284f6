"""Kurazume Sec. IV's knee acceleration bound, measured on a plan: the support knee's angular acceleration, and
how far the forced bend the bound is there for moves the multi-body ZMP.

The paper: "At the singular point where the knee joint is stretched, huge
angular velocity is produced in case that the waist position is forced to be
lowered.  In our implementation, we defined the maximum and minimum values of
the angular acceleration at the knee joint" (500 rad/s², Sec. V).  ΔH lowering
the waist of a stretched leg asks its knee for the flexion

    δ = √(2 ΔH l / (L1 L2))          (Eq. 20 about the stretched pose, l = L1 + L2)

at once (11.5° for HOAP-1 and ΔH = 1 mm).  The quickest bend to δ that the
bound ``a_max`` allows is what a binding bound leaves; taken as the Gaussian

    f(t) = δ exp(−t² / 2σ²),   σ = √(δ / a_max)      (peak |f̈| = δ / σ² = a_max)

:func:`forced_bend_zmp_shift` bends a plan's stretched support knee so, the
waist following by Eq. 20 (:class:`planners.kurazume.stance_knee.StanceKnee`),
and returns how far the multi-body ZMP (Eqs. 7–8) moves.  On HOAP-1 at the
paper's settings: 12 mm, six times ``e_th`` (2 mm) — a plan in which the bound
acts leaves a ZMP error that ΔH answers with more lowering, so the converged
plan's knee stays under the bound (about 90 rad/s²), limited by the ZMP
error rather than by the bound (docs/planner-math.md §A4).

Angles in radians, lengths in metres, times in seconds.
"""
from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from gait_designer.planners.common.footsteps import SIDES
from gait_designer.planners.kurazume.stance_knee import StanceKnee
from gait_designer.robots import Robot
from gait_designer.robots.ik import leg_geometry, whole_body_ik
from gait_designer.robots.indices import knee_flexion
from gait_designer.robots.zmp import zmp_and_com

STRETCHED = np.radians(0.5)   # [rad] a support knee within this of 180° is the stretched one ΔH would bend
SPAN = 4.0                    # [σ] the bend is taken as zero beyond this many σ from its centre


def support_knee_acceleration(robot: Robot, q: np.ndarray, leg_of: np.ndarray, dt: float) -> np.ndarray:
    """(N,) the support knee's angular acceleration [rad/s²]: each knee's second difference over ``dt`` [s]²,
    taken from the leg ``leg_of (N,)`` names (the bound ``knee_acc_max`` applies to it)."""
    out = np.zeros(q.shape[0])
    for side in SIDES:
        f = knee_flexion(robot, side, q)
        acc = np.zeros_like(f)
        acc[1:-1] = (f[2:] - 2 * f[1:-1] + f[:-2]) / (dt * dt)
        out = np.where(leg_of == side, acc, out)
    return out


def forced_bend(robot: Robot, side: str, delta_h: float, acc_max: float) -> tuple[float, float]:
    """ΔH's forced bend of a stretched knee: its flexion δ [rad] (``delta_h`` [m], Eq. 20) and the σ [s] of the
    quickest Gaussian bend to δ within ``acc_max`` [rad/s²]."""
    geo = leg_geometry(robot, side)
    delta = float(np.sqrt(2.0 * delta_h * (geo.thigh + geo.shank) / (geo.thigh * geo.shank)))
    return delta, float(np.sqrt(delta / acc_max))


def forced_bend_zmp_shift(robot: Robot, base: np.ndarray, q: np.ndarray, feet: Mapping[str, np.ndarray],
                          support: np.ndarray, dt: float, *, delta_h: float, acc_max: float) -> float | None:
    """How far [m] the multi-body ZMP moves when ΔH's forced bend at the bound (:func:`forced_bend`) is applied
    to the plan (``base (N,7)``, ``q (N,J)``, sole targets ``feet``, phases ``support``, frame ``dt`` [s]) at the
    middle of its longest stretched single support; None where no support knee is stretched long enough.

    Only that single support is solved again: the IK and the ZMP of its frames, for the plan's waist and for the
    bent one, so that the window's ends cancel in the difference."""
    knee = StanceKnee(robot, feet, support)
    now = knee.current(q)
    best = None
    for seg in knee.segments:
        run = seg.frames[now[seg.frames] <= STRETCHED]
        if run.size and (best is None or run.size > best[1].size):
            best = (seg, run)
    if best is None or delta_h <= 0 or acc_max <= 0:
        return None
    seg, run = best
    delta, sigma = forced_bend(robot, seg.side, delta_h, acc_max)
    centre = int(run[run.size // 2])
    reach = int(np.ceil(SPAN * sigma / dt))
    if centre - reach < seg.frames[0] or centre + reach > seg.frames[-1]:
        return None
    win = seg.frames
    part = StanceKnee(robot, {s: np.asarray(v)[win] for s, v in feet.items()}, np.asarray(support)[win])
    b, qw = base[win], q[win]
    part.observe(b, qw)
    part.requested = part.current(qw)
    plain = part.heights(b)
    t = (win - centre) * dt
    part.requested = part.requested + delta * np.exp(-0.5 * (t / sigma) ** 2)
    bent_base = b.copy()
    bent_base[:, 2] += part.heights(b) - plain
    shifts = []
    for bb in (b, bent_base):
        qq, _ = whole_body_ik(robot, bb, part.feet, q_init=qw)
        shifts.append(zmp_and_com(robot, bb, qq, dt)[0])
    return float(np.linalg.norm(shifts[1] - shifts[0], axis=1).max())
