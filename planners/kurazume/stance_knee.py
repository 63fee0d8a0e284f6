"""The support knee as the height coordinate of single support (Kurazume Sec. IV, Eqs. 19–21).

Near the stretched knee the knee angle is a square-root function of the
hip–ankle distance l (Eq. 20): ``l = √(L1² + L2² + 2 L1 L2 cos f)`` (``f``
the flexion, 0 stretched) is flat in ``f`` at ``f = 0`` while ``f`` is
singular in ``l``.  Set from the waist height, a knee a micrometre from the
stretched pose moves by degrees when the waist moves by a micrometre; the
knee's mass moves with it, and the multi-body ZMP (Eqs. 7–8) jumps by
centimetres — the convergent calculation then never settles.  So in single
support the support knee's flexion ``f(t)`` is the coordinate the height
control moves, and the waist height follows from it (:meth:`StanceKnee.heights`):

    z_hip = z_ankle + √(l(f)² − |h_xy|²)                         (Eq. 20 solved for the height)

with ``h_xy`` the hip's horizontal offset from the ankle (set by the
horizontal rectification, Eq. 15): a horizontal move of the waist no longer
bends the knee.  The paper's rules act on ``f`` (:meth:`StanceKnee.request`):

* **bent**, ΔP_min raising the COG by ``δz``: ``f`` is asked to become the
  flexion of the distance the raised hip would have — beyond the leg a
  negative *virtual* flexion (:func:`flexion_of_distance`), which stays asked
  until a rule moves that frame again, so that a stretched knee no rule
  touches stays stretched;
* **straight** (Eq. 21's ``θ4 = π``) with ``|e_zmp| > e_th``, ΔH lowering the
  waist: the flexion of the distance ΔH shorter, from the stretched pose a
  jump of ``√(2 ΔH l / (L1 L2))`` (11° for HOAP-1 and 1 mm) — the "huge
  angular velocity" the paper warns of.

The knee asked for is Eq. 19's smoothing of the wanted knee trajectory
(:func:`smooth_free`, on ``f``, on which the height is smooth), taken half way
(``RELAXATION``: a full step alternates between two knees where the square
root is steep), kept ≥ 0 with its corner rounded over ``SOFT_WIDTH``
(:func:`soft_stretch`: a knee reaching the stretched pose with speed v stops
with acceleration v²/(2·width), not at once), and its angular acceleration
bounded by ``knee_acc_max`` (:func:`planners.kurazume.waist_height.bound_acceleration`).
A leg whose hip axes do not meet bends a little differently from the cosine
rule; the difference seen after each IK is added to the next heights
(:meth:`StanceKnee.observe`).  The double supports' heights are the
smoothest curve joining the single supports' (:func:`join_double_supports`).

At HOAP-1's paper setting (2 s per step, 100 iterations) the support knee
stretches to 180° in every single support and its angular acceleration
peaks near 90 rad/s², under the paper's 500 rad/s² bound: with Eq. 19's
smoothness on the knee the huge velocity does not arise.  Taken whole and
left to the 500 rad/s² bound alone, the ΔH jumps reach the bound (498
rad/s²) and the convergent calculation diverges after 53 iterations (the
multi-body ZMP 13.5 mm off its reference): ΔH's bend at the bound alone
moves the ZMP 12 mm (:mod:`planners.kurazume.knee_bound`).  Bounds that bind
(below 90 rad/s²) still give a stretched knee.

Lengths in metres, angles in radians.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from gait_designer.planners.common.footsteps import SIDES
from gait_designer.planners.kurazume.rectification import smoothing_band
from gait_designer.planners.kurazume.waist_height import bound_acceleration, leg_distance, leg_points
from gait_designer.robots import Robot
from gait_designer.robots.ik import leg_geometry
from gait_designer.robots.indices import knee_flexion
from gait_designer.robots.rotations import quat_to_matrix

SOFT_WIDTH = np.radians(2.0)                        # [rad] a knee comes to the stretched pose over this
RELAXATION = 0.5                                    # [-] each iteration moves the knee this share of the way
BIHARMONIC = np.array([1.0, -4.0, 6.0, -4.0, 1.0])  # [-] a row of DᵀD, D the second difference


@dataclass(frozen=True)
class Segment:
    """One single support: the leg ``side`` stands on frames ``frames`` (k,)."""

    side: str
    frames: np.ndarray


def single_supports(support: np.ndarray) -> list[Segment]:
    """The single supports of a walk, in time order (``support (N,)``: "left", "right" or "double")."""
    out = []
    for side in SIDES:
        idx = np.flatnonzero(np.asarray(support) == side)
        if idx.size:
            out += [Segment(side, s) for s in np.split(idx, np.flatnonzero(np.diff(idx) > 1) + 1)]
    return sorted(out, key=lambda s: int(s.frames[0]))


def flexion_of_distance(robot: Robot, side: str, distance: np.ndarray, *, signed: bool = False) -> np.ndarray:
    """Knee flexion [rad] ≥ 0 that gives the hip–ankle ``distance`` [m] (Eq. 20; 0 beyond the leg, Eq. 21).

    With ``signed`` a distance beyond the leg gets a negative *virtual*
    flexion, the mirror of the stretched pose's square root,
    ``−√(2 l_max (l − l_max) / (L1 L2))``: how far beyond straight the
    height control asks the knee to go (the knee itself stops at 0).
    """
    geo = leg_geometry(robot, side)
    axial2 = max(geo.reach_max ** 2 - (geo.thigh + geo.shank) ** 2, 0.0)
    L1, L2 = geo.thigh, geo.shank
    d = np.asarray(distance, dtype=float)
    planar2 = np.maximum(d ** 2 - axial2, 0.0)
    f = np.arccos(np.clip((planar2 - L1 * L1 - L2 * L2) / (2 * L1 * L2), -1.0, 1.0))
    if not signed:
        return f
    d_max = geo.reach_max
    return np.where(d > d_max, -np.sqrt(2 * d_max * np.maximum(d - d_max, 0.0) / (L1 * L2)), f)


def soft_stretch(x: np.ndarray, width: float = 0.0) -> np.ndarray:
    """``max(x, 0)`` with its corner rounded over ``±width`` [rad] (``SOFT_WIDTH`` when 0; a parabola, C¹).

    A knee trajectory that reaches the stretched pose with speed v then stops
    with acceleration v²/(2 width) instead of at once; it is exactly straight
    where ``x ≤ −width``."""
    w = float(width) or SOFT_WIDTH
    x = np.asarray(x, dtype=float)
    return np.where(x >= w, x, np.where(x <= -w, 0.0, (x + w) ** 2 / (4 * w)))


def smooth_free(target: np.ndarray, k: float, X: np.ndarray) -> np.ndarray:
    """Eq. 19 with free ends: ``argmin Σ (e − target)² + (k/4) Σ (D (e + X))²``, D the second difference
    over the samples' interior (one banded solve; ``target``, ``X`` (n,))."""
    n = target.size
    if n < 3 or k <= 0:
        return np.array(target, dtype=float)
    x = np.asarray(X, dtype=float)
    weights = np.zeros(n)
    weights[1:-1] = 0.25 * k
    dx = x[2:] - 2 * x[1:-1] + x[:-2]                  # D X on the interior
    dtd = np.zeros(n)                                  # Dᵀ (D X)
    dtd[:-2] += dx
    dtd[1:-1] -= 2 * dx
    dtd[2:] += dx
    rhs = np.asarray(target, dtype=float) - 0.25 * k * dtd
    return scipy.linalg.solveh_banded(smoothing_band(weights), rhs, lower=False, check_finite=False)


def join_double_supports(z: np.ndarray, fixed: np.ndarray) -> np.ndarray:
    """``z (N,)`` with its free samples (``~fixed``) replaced by the smoothest curve through the fixed ones.

    ``min Σ (D² z)²`` over every second difference touching a free sample
    (the limit of Eq. 19's smoothing where no rule acts; a C¹ join).  The
    normal equations are ``DᵀD``'s rows ``(1, −4, 6, −4, 1)`` restricted to the
    free samples, the fixed ones on the right-hand side: free samples up to
    two apart are coupled, so all of them are one banded solve.  The first
    and last two samples stay (the robot at rest).
    """
    out = np.array(z, dtype=float)
    n = out.size
    if n < 5:
        return out
    free = ~np.asarray(fixed, dtype=bool)
    free[[0, 1, n - 2, n - 1]] = False
    idx = np.flatnonzero(free)
    if idx.size == 0:
        return out
    rhs = -np.convolve(np.where(free, 0.0, out), BIHARMONIC, mode="same")   # −(DᵀD z_fixed) at the free samples
    gap1 = np.diff(idx)                                  # distance to the previous free sample
    gap2 = idx[2:] - idx[:-2]                            # ... to the one before it
    ab = np.zeros((3, idx.size))
    ab[2] = BIHARMONIC[2]
    ab[1, 1:] = np.select([gap1 == 1, gap1 == 2], [BIHARMONIC[1], BIHARMONIC[0]], 0.0)
    ab[0, 2:] = np.where(gap2 == 2, BIHARMONIC[0], 0.0)
    out[idx] = scipy.linalg.solveh_banded(ab, rhs[idx], lower=False, check_finite=False)
    return out


class StanceKnee:
    """The support knee's flexion as the height coordinate of each single support of one walk.

    ``feet`` the sole targets, ``support (N,)`` the phases.  ``requested
    (N,)`` holds the flexion the height control last asked for (NaN outside
    single support); ``bounded (N,)`` marks the frames where the acceleration
    bound changed it in the last iteration; ``asked (N,)`` the last flexion a
    rule asked for at each frame (a negative one is kept until a rule moves
    the frame again); ``residual (N,)`` the leg's hip–ankle distance minus the
    cosine rule's at the last IK [m] (:meth:`observe`).
    """

    def __init__(self, robot: Robot, feet: dict[str, np.ndarray], support: np.ndarray):
        self.robot, self.feet = robot, feet
        self.n = int(np.asarray(support).size)
        self.segments = single_supports(support)
        self.requested = np.full(self.n, np.nan)
        self.bounded = np.zeros(self.n, dtype=bool)
        self.asked = np.zeros(self.n)
        self.residual = np.zeros(self.n)

    def current(self, q: np.ndarray) -> np.ndarray:
        """(N,) the support knee's flexion in ``q`` in single support, NaN in double support."""
        out = np.full(self.n, np.nan)
        for seg in self.segments:
            out[seg.frames] = knee_flexion(self.robot, seg.side, q[seg.frames])
        return out

    def raised(self, base: np.ndarray, dz: np.ndarray) -> np.ndarray:
        """(N,) the support knee's flexion once the waist ``base`` is raised by ``dz (N,)`` [m] (Eqs. 20–21),
        negative (virtual) beyond the leg's reach (:func:`flexion_of_distance`)."""
        out = np.full(self.n, np.nan)
        for seg in self.segments:
            fr = seg.frames
            hip, ankle = leg_points(self.robot, seg.side, base[fr], self.feet[seg.side][fr])
            h = hip - ankle
            h[:, 2] += dz[fr]
            out[fr] = flexion_of_distance(self.robot, seg.side, np.linalg.norm(h, axis=1), signed=True)
        return out

    def request(self, now: np.ndarray, wanted: np.ndarray, ruled: np.ndarray, k: float, bound: float) -> None:
        """Set :attr:`requested` from the flexion ``now`` toward ``wanted`` (both (N,)), per single support.

        ``ruled (N,)`` marks the frames a rule (ΔP_min or ΔH) moved.  A frame
        asked beyond straight (a negative ``wanted``) stays asked so until a
        rule moves it again, so its knee stays stretched.  (The rounding is
        applied to the knee each iteration: a knee inside the rounded corner
        that no rule holds drifts toward ``SOFT_WIDTH``, and past 0.5° ΔP_min
        takes it up again.)
        The change is smoothed by Eq. 19 with weight ``k`` (the smoothness of
        the knee trajectory, :func:`smooth_free`), kept ≥ 0 with a rounded
        corner (:func:`soft_stretch`), then the acceleration bounded by
        ``bound`` [rad/Δt²] (:func:`bound_acceleration`)."""
        self.bounded[:] = False
        self.asked = np.where(ruled, wanted, self.asked)
        wanted = np.where(~ruled & (self.asked < 0), self.asked, wanted)
        for seg in self.segments:
            fr = seg.frames
            f = soft_stretch(now[fr] + RELAXATION * smooth_free(wanted[fr] - now[fr], k, now[fr]))
            if bound > 0:
                g = bound_acceleration(f, bound, lower=0.0)
                self.bounded[fr] = np.abs(g - f) > 1e-9
                f = g
            self.requested[fr] = f

    def observe(self, base: np.ndarray, q: np.ndarray) -> None:
        """Keep, per single-support frame, how far the leg's hip–ankle distance in the motion (``base``, ``q``)
        is from the cosine rule's for its knee (zero for a leg whose hip axes meet; a numerically solved leg
        bends a little differently), so that :meth:`heights` gives the requested knee on the next IK."""
        for seg in self.segments:
            fr = seg.frames
            hip, ankle = leg_points(self.robot, seg.side, base[fr], self.feet[seg.side][fr])
            f = knee_flexion(self.robot, seg.side, q[fr])
            self.residual[fr] = np.linalg.norm(hip - ankle, axis=1) - leg_distance(self.robot, seg.side, f)

    def heights(self, base: np.ndarray) -> np.ndarray:
        """(N,) the waist heights [m] at which each support knee has its requested flexion (Eq. 20 for z);
        NaN outside single support and before the first request."""
        z = np.full(self.n, np.nan)
        R = quat_to_matrix(base[:, 3:])
        for seg in self.segments:
            fr = seg.frames
            if np.isnan(self.requested[fr]).any():
                continue
            geo = leg_geometry(self.robot, seg.side)
            hip, ankle = leg_points(self.robot, seg.side, base[fr], self.feet[seg.side][fr])
            h = hip - ankle
            d = leg_distance(self.robot, seg.side, self.requested[fr]) + self.residual[fr]
            hz = np.sqrt(np.maximum(d * d - (h[:, :2] ** 2).sum(axis=1), 0.0))
            z[fr] = ankle[:, 2] + hz - (R[fr] @ geo.hip)[:, 2]
        return z

    def apply(self, base: np.ndarray) -> np.ndarray:
        """The waist ``base (N,7)`` at :meth:`heights` in single support, the double supports joined to them
        (:func:`join_double_supports`)."""
        z = self.heights(base)
        ok = np.isfinite(z)
        out = base.copy()
        if ok.any():
            out[:, 2] = join_double_supports(np.where(ok, z, base[:, 2]), ok)
        return out
