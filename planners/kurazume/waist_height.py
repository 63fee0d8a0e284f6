"""Waist-height limits of the straight-legged walk (Kurazume Sec. IV, step 2): the legs' reach and the knee's
acceleration.

* **Reach** (Eq. 21 sets the knee straight when the hip–ankle distance
  exceeds the stretched leg): the waist is kept low enough that a knee in
  double support keeps ``STANCE_KNEE_MIN_DEG``, a swinging knee
  ``SWING_KNEE_MIN_DEG`` and the support knee of a single support
  ``SINGLE_KNEE_MIN_DEG`` (0: it may stretch, its height control keeping it
  smooth, :mod:`planners.kurazume.stance_knee`) of flexion
  (:func:`reach_heights`, spread smoothly by :func:`smooth_cover`).  The knee
  angle is a square-root function of the hip–ankle distance at the stretched
  pose, so a knee set from the waist height near it makes the "huge angular
  velocity" the paper warns of.
* **Knee acceleration** (the paper's bound ``knee_acc_max``): where a
  standing knee's second difference exceeds it, the knee trajectory is
  smoothed until it does not (:func:`bound_acceleration`), and the waist
  height follows from the cosine rule of Eq. 20 with the leg's thigh and
  shank (:func:`knee_bound_heights`).

Lengths in metres, angles in radians unless a name says degrees.
"""
from __future__ import annotations

import numpy as np
import scipy.linalg

from gait_designer.planners.common.footsteps import SIDES
from gait_designer.planners.common.value_memo import ValueMemo
from gait_designer.planners.kurazume.rectification import smoothing_band
from gait_designer.robots import LegGeometry, Robot
from gait_designer.robots.ik import leg_geometry
from gait_designer.robots.indices import knee_flexion
from gait_designer.robots.rotations import quat_to_matrix, yaw_matrix

STANCE_KNEE_MIN_DEG = 2.0   # [deg] the waist stays low enough that a knee in double support keeps this flexion
SWING_KNEE_MIN_DEG = 10.0   # [deg] ... and a swinging knee this much (a swing leg is never stretched)
SINGLE_KNEE_MIN_DEG = 0.0   # [deg] ... and the support knee of a single support this much: it may stretch (Eq. 21)
ACC_SLACK = 1.001           # [-] a smoothed knee meets the bound within this factor
WAIST_ROOT = 1              # [body id] the waist: the legs hanging from it are limited


# ---------------------------------------------------------------------------
# The legs' geometry.

def _waist_legs(robot: Robot) -> list[tuple[str, LegGeometry]]:
    """(side, geometry) of the legs hanging from the waist."""
    out = []
    for side in SIDES:
        geo = leg_geometry(robot, side)
        if geo.root_id == WAIST_ROOT:
            out.append((side, geo))
    return out


def _ankle_centres(geo: LegGeometry, sole: np.ndarray) -> np.ndarray:
    """World ankle centres (N,3) [m] of a leg whose sole is at ``sole`` (N,4: x y z yaw)."""
    ankle_in_sole = geo.sole_R0.T @ (geo.ankle - geo.sole_p0)
    return sole[:, :3] + yaw_matrix(sole[:, 3]) @ ankle_in_sole


# the height control asks for these many times per iteration, from a waist orientation and soles that stay
_ANKLES = ValueMemo(_ankle_centres, size=8)
_HIP_OFFSETS = ValueMemo(lambda geo, quats: quat_to_matrix(quats) @ geo.hip, size=8)


def leg_points(robot: Robot, side: str, base: np.ndarray, sole: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """World hip centre and ankle centre (N,3) [m] of a leg: the hip from the waist ``base`` (N,7),
    the ankle from the sole target ``sole`` (N,4) (both kept for the next call with the same orientation
    and soles, :class:`planners.common.value_memo.ValueMemo`)."""
    geo = leg_geometry(robot, side)
    hip = base[:, :3] + _HIP_OFFSETS(id(geo), np.asarray(base[:, 3:]), context=geo)
    return hip, _ANKLES(id(geo), np.asarray(sole), context=geo)


def _cosine_rule_sq(geo: LegGeometry, flexion: np.ndarray) -> np.ndarray:
    """``L1² + L2² + 2 L1 L2 cos f`` [m²]: the squared thigh–shank span of a knee flexed by ``flexion`` [rad]
    (the cosine rule of Eq. 20)."""
    L1, L2 = geo.thigh, geo.shank
    return L1 * L1 + L2 * L2 + 2 * L1 * L2 * np.cos(flexion)


def leg_distance(robot: Robot, side: str, flexion: np.ndarray) -> np.ndarray:
    """Hip–ankle distance [m] of a leg whose knee is flexed by ``flexion`` [rad] (the cosine rule, Eq. 20)."""
    geo = leg_geometry(robot, side)
    axial2 = max(geo.reach_max ** 2 - (geo.thigh + geo.shank) ** 2, 0.0)
    planar2 = _cosine_rule_sq(geo, np.asarray(flexion, dtype=float))
    return np.sqrt(np.maximum(planar2, 0.0) + axial2)


# ---------------------------------------------------------------------------
# The knee acceleration bound (Eq. 20).

def bound_acceleration(x: np.ndarray, bound: float, *, lower: float | None = None, reach: int = 10) -> np.ndarray:
    """A smooth trajectory near ``x (N,)`` whose second differences stay within ``±bound``.

    Where ``|x_{t+1} − 2x_t + x_{t−1}|`` exceeds the bound, the samples
    within ``reach`` of it are smoothed: ``y = argmin Σ (y − x)² + λ Σ_region
    (D y)²`` (one banded solve), with the smallest λ (bisection on log λ)
    that meets the bound — a smoothing rather than a clipping, so that the
    knee acceleration, which the ZMP follows, does not jump.  ``lower`` keeps
    the result ≥ it (a knee cannot pass the stretched pose).
    """
    y0 = np.asarray(x, dtype=float)
    n = y0.size
    if n < 3 or bound <= 0:
        return y0.copy()
    d2 = lambda y: y[2:] - 2.0 * y[1:-1] + y[:-2]  # noqa: E731
    viol = np.abs(d2(y0)) > bound
    if not viol.any():
        return y0.copy()

    def smooth(lam: float, region: np.ndarray) -> np.ndarray:
        """``argmin Σ (y − x)² + λ Σ_region (D y)²`` in one banded solve."""
        weights = np.zeros(n)
        weights[1:-1] = lam * region      # D on all n samples: row t has (1, −2, 1) at t−1, t, t+1
        return scipy.linalg.solveh_banded(smoothing_band(weights), y0, lower=False, check_finite=False)

    ok = lambda y: np.abs(d2(y)).max() <= bound * ACC_SLACK  # noqa: E731
    width = max(int(reach), 1)
    while True:   # widen the smoothed region until the strongest smoothing meets the bound
        region = np.convolve(viol.astype(float), np.ones(2 * width + 1))[width:width + viol.size] > 0
        y = smooth(1e9, region)
        if ok(y) or region.all():
            break
        width *= 2
    lo, hi = -2.0, 9.0
    for _ in range(30):
        mid = 0.5 * (lo + hi)
        cand = smooth(10.0 ** mid, region)
        if ok(cand):
            hi, y = mid, cand
        else:
            lo = mid
        if hi - lo < 0.05:
            break
    if lower is not None:
        y = np.maximum(y, lower)
    return y


def knee_bound_heights(robot: Robot, base: np.ndarray, q: np.ndarray, feet: dict[str, np.ndarray],
                       support: np.ndarray, bound: float) -> np.ndarray:
    """Waist-height changes (N,) [m] that give the standing knees accelerations within ``bound`` [rad/Δt²].

    For each leg the knee flexion is projected (:func:`bound_acceleration`);
    the hip–ankle distance of the bounded knee follows from the cosine rule
    (Eq. 20) with the leg's thigh and shank, and the waist height from that
    distance over the ankle at its planned place.  A leg counts where it
    stands (single support on it, or double support); where both legs ask
    for a change the larger one wins.  (Swinging knees keep
    ``SWING_KNEE_MIN_DEG`` of flexion and so stay away from the singular
    stretched pose.)
    """
    n = base.shape[0]
    dz = np.zeros(n)
    for side, geo in _waist_legs(robot):
        flex = knee_flexion(robot, side, q)
        acc = np.zeros(n)
        acc[1:-1] = flex[2:] - 2 * flex[1:-1] + flex[:-2]
        stand = (support == side) | (support == "double")
        if not (np.abs(acc) > bound * 1.01)[stand].any():
            continue
        bounded = bound_acceleration(flex, bound, lower=0.0)
        span = lambda f: np.sqrt(np.maximum(_cosine_rule_sq(geo, f), 0.0))  # noqa: E731
        hip, ankle = leg_points(robot, side, base, feet[side])
        h = hip - ankle
        # the actual distance, corrected by the change the bounded knee makes
        target = np.linalg.norm(h, axis=1) + span(bounded) - span(flex)
        hxy2 = (h[:, :2] ** 2).sum(axis=1)
        new_z = np.sqrt(np.maximum(target ** 2 - hxy2, 0.0))
        change = np.where(stand, new_z - h[:, 2], 0.0)
        dz = np.where(np.abs(change) > np.abs(dz), change, dz)
    return dz


# ---------------------------------------------------------------------------
# The legs' reach (Eq. 21).

def smooth_cover(h: np.ndarray, half_width: int) -> np.ndarray:
    """A smooth curve ≥ ``h (N,)``: the moving maximum over ±half_width samples, then a raised-cosine
    average of the same half-width (docs/planner-math.md §A4's smoothness rule; C¹, never below h)."""
    h = np.asarray(h, dtype=float)
    w = int(half_width)
    if w < 1 or not np.any(h > 0):
        return h.copy()
    pad = np.pad(h, w, mode="edge")
    win = np.lib.stride_tricks.sliding_window_view(pad, 2 * w + 1)
    dil = win.max(axis=1)
    kern = 0.5 * (1.0 + np.cos(np.pi * np.arange(-w, w + 1) / (w + 1)))
    kern /= kern.sum()
    return np.convolve(np.pad(dil, w, mode="edge"), kern, mode="valid")


def reach_heights(robot: Robot, base: np.ndarray, feet: dict[str, np.ndarray], support: np.ndarray,
                  half_width: int = 0) -> np.ndarray:
    """Waist-height changes (N,) [m], ≤ 0, that keep every hip centre within reach of its ankle.

    Eq. 21 sets the knee straight when the hip–ankle distance exceeds the
    stretched leg.  Here the waist is lowered instead, so that a leg standing
    in double support keeps ``STANCE_KNEE_MIN_DEG`` of flexion, the support leg
    of a single support ``SINGLE_KNEE_MIN_DEG`` (0: it may stretch; its
    height control keeps the knee smooth, :mod:`planners.kurazume.stance_knee`)
    and a swinging one ``SWING_KNEE_MIN_DEG``.  With ``half_width`` > 0 the
    lowering is spread smoothly (:func:`smooth_cover`) so that it makes no kink.
    """
    return ReachLimits(robot, feet, support).heights(base, half_width)


class ReachLimits:
    """What :func:`reach_heights` (Eq. 21) needs from the feet and the support phases, computed once per walk.

    Per leg carried by the waist: the hip centre in the waist frame, the
    world ankle centre (N,3) [m] from the sole target, and the largest
    hip–ankle distance (N,) [m] that keeps the knee's flexion margin
    (``single_margin_deg`` for the support knee of a single support).
    """

    def __init__(self, robot: Robot, feet: dict[str, np.ndarray], support: np.ndarray, *,
                 single_margin_deg: float = SINGLE_KNEE_MIN_DEG):
        self.legs = []
        for side, geo in _waist_legs(robot):
            swing = (support != side) & (support != "double")
            margin = np.where(support == "double", STANCE_KNEE_MIN_DEG, single_margin_deg)
            flex = np.radians(np.where(swing, SWING_KNEE_MIN_DEG, margin))
            self.legs.append((geo.hip, _ankle_centres(geo, feet[side]), leg_distance(robot, side, flex)))

    def headroom(self, base: np.ndarray) -> np.ndarray:
        """(N,) [m] how far the waist ``base (N,7)`` could rise (negative: must fall) with every leg in reach."""
        room = np.full(base.shape[0], np.inf)
        R = quat_to_matrix(base[:, 3:]) if self.legs else None
        for hip_in_waist, ankle, reach in self.legs:
            h = base[:, :3] + R @ hip_in_waist - ankle
            zmax = np.sqrt(np.maximum(reach ** 2 - (h[:, :2] ** 2).sum(axis=1), 0.0))
            room = np.minimum(room, zmax - h[:, 2])
        return room

    def heights(self, base: np.ndarray, half_width: int = 0) -> np.ndarray:
        """:func:`reach_heights` for the waist trajectory ``base (N,7)``."""
        dz = np.minimum(self.headroom(base), 0.0)
        return -smooth_cover(-dz, half_width) if half_width > 0 else dz
