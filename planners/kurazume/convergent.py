"""The convergent calculation on the multi-mass model (Kurazume Sec. II-B, Eqs. 7–16).

The single-mass trajectory of :mod:`planners.kurazume.sway_compensation` gives the
reference ZMP ``X_zmp^ref`` and a first COG trajectory ``X_g^0`` (step 1 of
the paper's summary).  Then, repeatedly (the *second loop*):

2. the waist and the joints are computed from the current COG trajectory
   (``robots.ik.com_ik`` the first time; later the waist found last time is
   moved by the change of the COG target plus the remaining COM error, and
   the legs follow by ``robots.ik.whole_body_ik`` — one IK per iteration);
3. the multi-body ZMP ``X_zmp`` is computed from the joint trajectory
   (Eqs. 7–8, ``robots.zmp.multibody_zmp``);
4. the error ``e_zmp = X_zmp^ref − X_zmp`` is taken at every sample;
5. the rectification ``e_g`` of the COG trajectory minimising Eq. 15 over
   *all* samples at once (the paper's *first loop*, here one banded linear
   system, :func:`planners.kurazume.rectification.rectification`, where
   Eq. 15's reading is written out);
6. ``X_g ← X_g + e_g`` (Eq. 16);
7. stop when ``max |e_g|`` is below the tolerance (an iterate whose ZMP
   error exceeds ``DIVERGED`` times the first one and ``DIVERGED_FLOOR`` is
   dropped and the loop stops: the result says so).

Lengths in metres, times in seconds.
"""
from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from gait_designer.planners.common.context import PlanContext
from gait_designer.planners.common.gait import Motion
from gait_designer.planners.kurazume.rectification import BandedFactor, rectification, rectification_matrix
from gait_designer.planners.kurazume.sway_segment import single_mass_constant
from gait_designer.robots import Robot
from gait_designer.robots.ik import com_ik, whole_body_ik
from gait_designer.robots.rotations import yaw_matrix
from gait_designer.robots.zmp import zmp_and_com

DIVERGED = 10.0         # [-] an iterate whose max ZMP error exceeds this many times the first one …
DIVERGED_FLOOR = 0.05   # [m] … and this is dropped, and the loop stops
MIN_HEIGHT = 1e-3       # [m] COG heights below this count as this in Eq. 15's A = z_g/g
SLOPE_RANGE = (0.3, 1.5)  # [-] bounds of the secant estimate d com / d waist


@dataclass
class WalkState:
    """The current iterate of the convergent calculation.

    ``target (N,3)`` the COG trajectory X_g^n [m]; ``base (N,7)``, ``q (N,J)``
    the motion computed from it; ``com (N,3)`` its multi-body COM; ``zmp
    (N,2)`` its multi-body ZMP; ``shortfall`` per leg (N,) [m]; ``slope`` (3,)
    the secant estimate of d com / d waist per axis (1 before the first move).
    """

    target: np.ndarray
    base: np.ndarray
    q: np.ndarray
    com: np.ndarray
    zmp: np.ndarray
    shortfall: dict[str, np.ndarray]
    slope: np.ndarray | float = 1.0


@dataclass(frozen=True)
class ConvergenceResult:
    """The last iterate, the max ZMP error after each iteration (entry 0: before the first),
    the iterations run, whether the rectification fell below the tolerance, the max |e_g| of each,
    and whether the loop stopped because an iterate diverged (it is then dropped)."""

    state: WalkState
    history: list[float]
    iterations_run: int
    converged: bool
    rectifications: list[float] = field(default_factory=list)
    diverged: bool = False


def solve_motion(robot: Robot, target: np.ndarray, feet: dict[str, np.ndarray], base_rot: np.ndarray, dt: float,
                 *, q_rest: np.ndarray | None = None, previous: WalkState | None = None,
                 adjust: Callable[[np.ndarray], np.ndarray] | None = None) -> WalkState:
    """Step 2–3: waist and joints for the COG trajectory ``target (N,3)`` [m], then the multi-body ZMP (Eqs. 7–8).

    Without ``previous`` the waist comes from ``robots.ik.com_ik``; with it,
    the previous waist moves by ``target − previous.com`` (the change of the
    target plus the COM error left last time) and the legs follow by
    ``robots.ik.whole_body_ik``, started from the previous joints (the numeric
    leg solver then needs a few steps only).  The COM and the multi-body ZMP
    come from one pass of kinematics.  ``base_rot (N,3,3)`` the waist orientation;
    ``adjust(base) -> base`` may move the waist before the legs are solved
    (the straight-legged planner keeps the hips within reach).
    """
    if previous is None:
        base, q, short = com_ik(robot, target, feet, base_rot=base_rot, q_rest=q_rest)
    else:
        base = previous.base.copy()
        base[:, :3] += (target - previous.com) / previous.slope
        if adjust is not None:
            base = adjust(base)
        q, short = whole_body_ik(robot, base, feet, q_rest=q_rest, q_init=previous.q)
    zmp, com = zmp_and_com(robot, base, q, dt)
    slope = np.ones(3) if previous is None else _com_slope(previous, base, com)
    return WalkState(target=np.array(target, dtype=float), base=base, q=q, com=com, zmp=zmp, shortfall=short,
                     slope=slope)


def _com_slope(previous: WalkState, base: np.ndarray, com: np.ndarray) -> np.ndarray:
    """Per-axis secant estimate (3,) of d com / d waist over the whole walk, from ``previous`` to (base, com).

    A per-frame estimate is noisy, and the ZMP amplifies noise by A/Δt²; an
    axis along which the waist moved by less than a micrometre (RMS) keeps
    the previous estimate.
    """
    db = base[:, :3] - previous.base[:, :3]
    dc = com - previous.com
    den = (db * db).sum(axis=0)
    ok = den > 1e-12 * db.shape[0]
    slope = np.where(ok, (dc * db).sum(axis=0) / np.where(ok, den, 1.0), previous.slope)
    return np.clip(slope, *SLOPE_RANGE)


class _Eq15:
    """Eq. 15's rectification with its matrix factorised once and kept while A = z_g/g stays the same.

    ``dt`` [s], ``smoothness`` k of Eq. 15.
    """

    def __init__(self, dt: float, smoothness: float):
        self.dt = dt
        self.k = smoothness
        self._factor: BandedFactor | None = None
        self._A: np.ndarray | None = None

    def __call__(self, e_zmp: np.ndarray, target: np.ndarray) -> np.ndarray:
        """``e_g (N,2)`` [m] for the ZMP error ``e_zmp (N,2)`` and the COG trajectory ``target (N,3)``."""
        A = single_mass_constant(np.maximum(target[:, 2], MIN_HEIGHT))
        if self._factor is None or not np.array_equal(A, self._A):
            self._factor, self._A = BandedFactor(rectification_matrix(A, self.dt, self.k, A.size)), A
        return rectification(e_zmp, A, self.dt, self.k, target[:, :2], factor=self._factor)


def converge(robot: Robot, state: WalkState, zmp_ref: np.ndarray, feet: dict[str, np.ndarray], base_rot: np.ndarray,
             dt: float, *, iterations: int, smoothness: float, tolerance: float,
             ctx: PlanContext | None = None, q_rest: np.ndarray | None = None,
             modify: Callable[[int, WalkState, np.ndarray, np.ndarray], np.ndarray] | None = None,
             make_motion: Callable[[WalkState], Motion] | None = None,
             post: Callable[[WalkState], WalkState] | None = None,
             adjust: Callable[[np.ndarray], np.ndarray] | None = None,
             settled: Callable[[WalkState, WalkState], bool] | None = None,
             label: str = "convergent calculation") -> ConvergenceResult:
    """Run the second loop from ``state`` (steps 2–8, Eqs. 9–16) for at most ``iterations`` rounds.

    ``zmp_ref (N,2)`` [m]; ``smoothness`` k of Eq. 15; ``tolerance`` [m] on
    max |e_g|.  ``modify(i, state, e_zmp, e_g) -> rectification (N,3)`` lets
    a planner change step 4–5 (the straight-legged planner adds ΔP_min and
    ΔH); by default the rectification is ``(e_g, 0)``.  ``post(state) -> state``
    may change the motion after step 2 (the knee acceleration bound), ``adjust``
    the waist before the IK (see :func:`solve_motion`).  The loop has
    converged when ``max |rectification|`` is below the tolerance and, when
    given, ``settled(previous, new)`` holds (the straight-legged planner asks
    the waist height to have settled too).  After each round
    ``ctx.report`` gets the iteration, the max ZMP error and (when
    ``make_motion`` is given) the motion so far.
    """
    err = lambda s: float(np.abs(zmp_ref - s.zmp).max())  # noqa: E731
    history = [err(state)]
    rects: list[float] = []
    converged = diverged = False
    done = 0
    eq15 = _Eq15(dt, smoothness)
    for i in range(1, int(iterations) + 1):
        if ctx is not None:
            ctx.check()
        e_zmp = zmp_ref - state.zmp
        e_g = eq15(e_zmp, state.target)
        if modify is not None:
            rect = modify(i, state, e_zmp, e_g)
        else:
            rect = np.column_stack([e_g, np.zeros(len(e_g))])
        new = solve_motion(robot, state.target + rect, feet, base_rot, dt, q_rest=q_rest, previous=state, adjust=adjust)
        if post is not None:
            new = post(new)
        e_new = err(new) if _finite(new) else math.inf
        if not e_new <= max(DIVERGED * history[0], DIVERGED_FLOOR):
            diverged = True
            break
        still = settled is None or settled(state, new)
        state, done = new, i
        history.append(e_new)
        rects.append(float(np.abs(rect).max()))
        if ctx is not None:
            _report(ctx, i, int(iterations), history[-1], state, label, make_motion)
        if rects[-1] < tolerance and still:
            converged = True
            break
    return ConvergenceResult(state=state, history=history, iterations_run=done, converged=converged,
                             rectifications=rects, diverged=diverged)


def _report(ctx: PlanContext, i: int, iterations: int, zmp_error: float, state: WalkState, label: str,
            make_motion: Callable[[WalkState], Motion] | None) -> None:
    """Progress after iteration ``i`` with the max ZMP error ``zmp_error`` [m]; the motion so far is built only
    when someone listens."""
    shown = make_motion is not None and ctx.on_progress is not None
    ctx.report(i / max(iterations, 1), f"{label}: iteration {i}, max ZMP error {zmp_error * 1000:.2f} mm",
               iteration=i, zmp_error=zmp_error, motion=make_motion(state) if shown else None)


def _finite(state: WalkState) -> bool:
    """Whether the waist, the joints and the ZMP of ``state`` are all finite."""
    return bool(np.all(np.isfinite(state.base)) and np.all(np.isfinite(state.q)) and np.all(np.isfinite(state.zmp)))


def base_rotations(heading: np.ndarray) -> np.ndarray:
    """Upright waist orientations (N,3,3) facing ``heading (N,)`` [rad]."""
    return yaw_matrix(np.asarray(heading, dtype=float))


def shortfall_warnings(shortfall: dict[str, np.ndarray], t: np.ndarray, *, floor: float = 1e-4) -> list[str]:
    """Words for frames where the IK left a leg short of its sole target (``shortfall`` per leg (N,) [m])."""
    out = []
    for side, s in shortfall.items():
        s = np.asarray(s, dtype=float)
        bad = s > floor
        if not bad.any():
            continue
        i = int(np.argmax(s))
        out.append(f"{side} leg cannot reach its sole target (stretched knee, Eq. 21, or a pose its joints cannot "
                   f"take) for {bad.sum()} frames "
                   f"between t={t[bad][0]:.2f} s and t={t[bad][-1]:.2f} s; worst {s[i] * 1000:.1f} mm short "
                   f"at t={t[i]:.2f} s — lower com_height or shorten step_length")
    return out
