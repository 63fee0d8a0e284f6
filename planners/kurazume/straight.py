"""Planner ``straight``: Kurazume Secs. III–IV, straight-legged walking by up-and-down waist motion.

It starts from the conventional walk (:mod:`planners.kurazume.sway`: the sway
compensation trajectory at constant height) and runs the convergent
calculation (:func:`planners.kurazume.convergent.converge`) with the paper's modified
step 4 (Sec. IV).  Per sample, with the *support leg* the support foot in
single support and the foot nearer the reference ZMP in double support:

* **knee bent** — both knees below 180° − ``KNEE_STRAIGHT_DEG`` and the legs
  reaching their soles, in single support: ``e_g ← e_g + ΔP_min``.  ΔP_min
  is the best of the candidate COG moves ``probe_radius (cos φ t̂, sin φ ẑ)``,
  φ = 2πj/8, in the vertical plane of the walking direction (Fig. 6), or no
  move (so the search stops at the optimum, docs/planner-math.md §A4;
  :mod:`planners.kurazume.cog_probes`).  The
  index minimised is KSI (Eq. 17, with the reference ZMP) or KTI (Eq. 18)
  of the support leg solved again for the moved waist; a candidate that
  leaves the leg short of its sole is never chosen (a leg solved by the
  numeric IK gets ``PROBE_MAX_ITER`` steps from a warm start: a reachable
  sole takes fewer, an unreachable one, the knee held straight, would creep
  on for dozens).  ``probe="circle"``
  evaluates every candidate (the paper's search); ``probe="linear"`` (the
  default) takes the index's gradient from two probes and picks the same
  candidate while the index is smooth over the circle.  Both legs are
  checked because a swing leg reaching out straight degenerates the ZMP
  control just as a straight support leg does.
* **knee straight** and ``|e_zmp| > e_th``: the waist is lowered by ``ΔH``
  (``e_z ← e_z − ΔH``).

The vertical targets (ΔP_min's z and −ΔH) go through Eq. 19 as printed,
``min Σ (e_t − target_t)² + k ((D (e + X))_t / 2)²``
(:func:`planners.kurazume.convergent.smooth_toward`), with ``k = (height_smoothing /
Δt)⁴`` so that the smoothing spans about ``height_smoothing`` seconds at any
Δt (Eq. 19's first term, unlike Eq. 15's, is not normalised, so Eq. 15's
``k`` would not smooth); ΔP_min's horizontal part is smoothed alike, on the
move alone.  The horizontal ZMP error is rectified by Eq. 15.

Step 2 (IK).  The legs are solved by ``robots.ik`` with the approximated IK of
Eq. 21 (a straight knee when the hip–ankle distance exceeds the leg).  Before
that the waist is kept low enough that a standing knee keeps
``STANCE_KNEE_MIN_DEG`` and a swinging knee ``SWING_KNEE_MIN_DEG`` of
flexion (:func:`planners.kurazume.waist_height.reach_heights`,
spread smoothly): the knee angle is a
square-root function of the hip–ankle distance at the stretched pose, so
touching the singular point itself makes the "huge angular velocity" the
paper warns of, and on the HOAP-1 model even 300 rad/s² of knee
acceleration at touch-down shifts the ZMP by centimetres.  The knee is
therefore "about 180°" (178°), as in the paper's Fig. 11.  The paper's bound
on the knee's angular acceleration (``knee_acc_max``) is applied after the
IK: where a standing knee's second difference exceeds it, the knee
trajectory is smoothed until it does not
(:func:`planners.kurazume.waist_height.bound_acceleration`) and the
waist height follows from the cosine rule of Eq. 20 with the leg's thigh and
shank; then the legs are solved again.  With the flexion margins above the
default bound of 500 rad/s² is rarely reached.
"""
from __future__ import annotations

from collections.abc import Iterator, Sequence
from typing import Any

import numpy as np

from gait_designer.planners.common.context import PlanContext
from gait_designer.planners.common.default_search import LateSearch, scaled_param, searched, searched_defaults
from gait_designer.planners.common.evaluate import support_leg
from gait_designer.planners.common.footsteps import SIDES
from gait_designer.planners.common.gait import Motion
from gait_designer.planners.common.params import Param
from gait_designer.planners.common.planner import Planner
from gait_designer.planners.kurazume.cog_probes import probe_moves
from gait_designer.planners.kurazume.convergent import ConvergenceResult, WalkState, converge, solve_motion
from gait_designer.planners.kurazume.rectification import smooth_toward, smooth_toward_factor
from gait_designer.planners.kurazume.sway import (
    CONVERGENCE_PARAMS,
    WALK_PARAMS,
    KurazumeStart,
    divergence_warnings,
    motion_of,
    reference_warnings,
    start_walk,
)
from gait_designer.planners.kurazume.waist_height import ReachLimits, knee_bound_heights
from gait_designer.robots import Robot
from gait_designer.robots.ik import whole_body_ik
from gait_designer.robots.indices import knee_angle_deg
from gait_designer.robots.zmp import zmp_and_com

KNEE_STRAIGHT_DEG = 2.5   # [deg] a knee within this of 180° counts as straight (no reach to spare)
REACH_WARN = 1e-4         # [m] a start farther than this from the legs' reach is reported

STRAIGHT_PARAMS: tuple[Param, ...] = (
    Param("delta_h", "ΔH", 0.001, 0.0, 0.02, 0.0005, "m",
          "lowering of the waist per iteration where the knee is straight and the ZMP error exceeds e_th (Sec. IV)",
          scale="length"),
    Param("e_th", "ZMP error threshold", 0.002, 0.0, 0.05, 0.0005, "m",
          "ZMP error above which a straight knee makes the waist go down (Sec. IV)", scale="length"),
    Param("knee_acc_max", "Knee acceleration limit", 500.0, 10.0, 5000.0, 10.0, "rad/s²",
          "largest angular acceleration of the stance knee (Sec. IV; the paper uses 500)", scale="accel"),
    Param("index", "Index", "ksi", choices=("ksi", "kti"),
          help="index minimised by the COG moves ΔP_min: Knee Stretch Index (Eq. 17) or Knee Torque Index (Eq. 18)"),
    Param("probe", "ΔP_min search", "linear", choices=("linear", "circle"),
          help="how ΔP_min is found on the circle of Fig. 6: every candidate solved (circle, the paper's search) "
               "or the index gradient from two probes (linear: 3 evaluations instead of 9, the same choice "
               "for a smooth index)"),
    Param("probe_radius", "Probe radius", 0.001, 0.0001, 0.01, 0.0001, "m",
          "radius of the circle of candidate COG moves around the current COG (Fig. 6)", scale="length"),
    searched(Param("height_smoothing", "Height smoothing", 0.1, 0.0, 1.0, 0.01, "s",
                   "time span of the smoothness term of Eq. 19 for the waist-height changes", scale="time"),
             LateSearch(lambda: _DEFAULTS),
             "the size-scaled span, else the shortest of 1.5, 2 and 3 times it whose plan keeps the ZMP inside"),
)

SMOOTHING_FACTORS = (1.0, 1.5, 2.0, 3.0)   # height_smoothing candidates, times the size-scaled default


def smoothing_candidates(robot: Robot, specs: Sequence[Param]) -> Iterator[dict[str, float]]:
    """``height_smoothing`` settings to try (:mod:`planners.common.default_search`): the size-scaled span first.

    On a robot four times the size of the shipped ones, the scaled 0.17 s lets the convergent calculation
    diverge (ZMP error 456 mm after 14 iterations); 0.25 s converges to 3.7 mm."""
    p = scaled_param(specs, "height_smoothing", robot)
    step = float(p.step or 0.01)
    for factor in SMOOTHING_FACTORS:
        yield {"height_smoothing": min(float(p.max or 1.0), round(round(float(p.default) * factor / step) * step, 9))}


def _params() -> tuple[Param, ...]:
    """The walk, the convergent calculation (100 iterations by default, as the paper) and the height control."""
    conv = tuple(p if p.name != "iterations" else Param(
        "iterations", "Iterations", 100, 0, 300, 1, "",
        "rounds of the convergent calculation with the height control (the paper runs 100)", integer=True)
        for p in CONVERGENCE_PARAMS)
    return WALK_PARAMS + conv + STRAIGHT_PARAMS


class HeightControl:
    """The straight-legged height control of one walk: the hooks that :func:`converge` calls.

    * :meth:`modify` — the paper's modified step 4 (Sec. IV): ΔP_min where the
      knees are bent, −ΔH where a straight knee leaves a ZMP error above
      e_th, both smoothed by Eq. 19; the horizontal rectification e_g of Eq. 15;
    * :meth:`adjust` — the waist no higher than the legs reach (Eq. 21);
    * :meth:`settle` — after step 2, the knee acceleration bound (Eq. 20) and a
      COG target no higher than the legs allow.

    ``counters`` counts the frames lifted and lowered and the bounded iterations.
    """

    def __init__(self, robot: Robot, start: KurazumeStart, params: dict[str, Any]):
        fs, tr = start.footsteps, start.sway
        self.robot, self.fs, self.tr = robot, fs, tr
        dt = fs.dt
        self.leg_of = support_leg(fs.support, fs.feet, tr.zmp)
        self.single = fs.support != "double"
        self.k_z = (float(params["height_smoothing"]) / dt) ** 4          # Eq. 19's k: about height_smoothing [s]
        self.cover = int(round(0.5 * float(params["height_smoothing"]) / dt))
        self.bound = float(params["knee_acc_max"]) * dt * dt              # [rad/Δt²]
        self.delta_h, self.e_th = float(params["delta_h"]), float(params["e_th"])
        self.probe = dict(radius=float(params["probe_radius"]), index=str(params["index"]), dt=dt,
                          method=str(params["probe"]))
        self.counters = {"lift": 0, "lower": 0, "bounded": 0}
        self.smoother = smooth_toward_factor(self.k_z, fs.n) if fs.n >= 3 else None   # Eq. 19's matrix: k and N only
        self.probe_memo: dict = {}   # the joint changes of the probes, for the next iteration's start
        self.reach = ReachLimits(robot, fs.feet, fs.support)

    def straight_legs(self, state: WalkState) -> np.ndarray:
        """(N,) True where a leg (support or swing) has no reach to spare: a straight knee or a short leg."""
        straight = np.zeros(self.fs.n, dtype=bool)
        for side in SIDES:
            straight |= knee_angle_deg(self.robot, side, state.q) >= 180.0 - KNEE_STRAIGHT_DEG
            straight |= state.shortfall.get(side, np.zeros(self.fs.n)) > 1e-9
        return straight

    def modify(self, i: int, state: WalkState, e_zmp: np.ndarray, e_g: np.ndarray) -> np.ndarray:
        """The rectification (N,3) [m] of iteration ``i``: ΔP_min and −ΔH through Eq. 19, plus e_g (Eq. 15)."""
        fs, tr = self.fs, self.tr
        straight = self.straight_legs(state)
        bent = ~straight & self.single
        dp = probe_moves(self.robot, state, fs.feet, tr.zmp, tr.heading, self.leg_of, bent, memo=self.probe_memo,
                         **self.probe)
        lower = straight & (np.linalg.norm(e_zmp, axis=1) > self.e_th)
        self.counters["lift"] += int((dp[:, 2] > 0).sum())
        self.counters["lower"] += int(lower.sum())
        target = dp.copy()
        target[:, 2] -= np.where(lower, self.delta_h, 0.0)
        current = np.zeros((fs.n, 3))   # the horizontal moves are smoothed alone, not the sway of the COG
        current[:, 2] = state.target[:, 2]
        e = smooth_toward(target, self.k_z, current, factor=self.smoother)
        e[:, :2] += e_g
        return e

    def adjust(self, base: np.ndarray) -> np.ndarray:
        """The waist ``base (N,7)`` lowered where a hip would be out of its leg's reach (Eq. 21), smoothly."""
        out = base.copy()
        out[:, 2] += self.reach.heights(out, self.cover)
        return out

    def bound_knees(self, state: WalkState) -> WalkState:
        """The motion with the standing knees' acceleration within ``knee_acc_max`` (Eq. 20), legs solved again."""
        if self.bound <= 0:
            return state
        fs = self.fs
        dk = knee_bound_heights(self.robot, state.base, state.q, fs.feet, fs.support, self.bound)
        if not np.any(np.abs(dk) > 1e-9):
            return state
        self.counters["bounded"] += 1
        base = state.base.copy()
        base[:, 2] += dk
        base = self.adjust(base)
        q, short = whole_body_ik(self.robot, base, fs.feet, q_init=state.q)
        zmp, com = zmp_and_com(self.robot, base, q, fs.dt)
        return WalkState(target=state.target, base=base, q=q, com=com, zmp=zmp, shortfall=short, slope=state.slope)

    def settle(self, state: WalkState) -> WalkState:
        """After step 2: the bounded knee, and a COG target no higher than the legs allow."""
        state = self.bound_knees(state)
        state.target = state.target.copy()
        state.target[:, 2] = np.minimum(state.target[:, 2], state.com[:, 2])
        return state


def run(robot: Robot, params: dict[str, Any], ctx: PlanContext) -> Motion:
    """Plan the straight-legged walk (see the module docstring)."""
    start = start_walk(robot, params)
    fs, tr = start.footsteps, start.sway
    control = HeightControl(robot, start, params)
    res = converge(robot, start.state, tr.zmp, fs.feet, start.base_rot, fs.dt,
                   iterations=int(params["iterations"]), smoothness=float(params["smoothness"]),
                   tolerance=float(params["tolerance"]), ctx=ctx, modify=control.modify, post=control.settle,
                   adjust=control.adjust, make_motion=lambda st: motion_of(start, st),
                   label="straight-legged convergent calculation")
    warnings = reference_warnings(robot, start, params) + divergence_warnings(res) + _reach_warnings(start, res, params)
    info, series = _comparison(robot, start, res.state, control)
    return motion_of(start, res.state, result=res, warnings=warnings, info=info, series=series)


def _reach_warnings(start: KurazumeStart, res: ConvergenceResult, params: dict[str, Any]) -> list[str]:
    """A note when the single-mass start asked for a COG beyond the legs' reach (the waist was lowered)."""
    start_short = max(float(np.max(v)) for v in start.state.shortfall.values())
    if start_short > REACH_WARN:
        return [f"com_height={float(params['com_height']):.3f} m is beyond the legs' reach (up to "
                f"{start_short * 1000:.1f} mm short with straight knees, Eq. 21); the waist was lowered to where "
                f"the legs reach (COG up to {float(res.state.com[:, 2].max()):.3f} m)"]
    return []


def _comparison(robot: Robot, start: KurazumeStart, state: WalkState, control: HeightControl
                ) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """The height control's counts, the straight-knee fraction, and Fig. 12's comparison.

    Fig. 12 compares the same up-and-down motion without the horizontal
    rectification, i.e. the single-mass COG of Eqs. 1–6 at the final heights
    (Eq. 1 no longer holds there).
    """
    fs, tr = start.footsteps, start.sway
    leg_of = control.leg_of
    knee = np.where(leg_of == "left", knee_angle_deg(robot, "left", state.q), knee_angle_deg(robot, "right", state.q))
    plain = solve_motion(robot, np.column_stack([tr.cog[:, :2], state.com[:, 2]]), fs.feet, start.base_rot, fs.dt)
    info = {"height_control": dict(control.counters),
            "knee_straight_fraction": float(np.mean(knee[control.single] >= 180 - KNEE_STRAIGHT_DEG)),
            "zmp_error_without_rectification_m": float(np.linalg.norm(plain.zmp - tr.zmp, axis=1).max())}
    series = {"zmp_unrectified_x": plain.zmp[:, 0], "zmp_unrectified_y": plain.zmp[:, 1]}
    return info, series


_DEFAULTS = searched_defaults("straight", smoothing_candidates, specs=lambda: PLANNER.params, run=lambda: PLANNER.run)

PLANNER = Planner(
    name="straight",
    summary="Kurazume: sway compensation plus straight-legged height control — the waist rises where the knee "
            "is bent (ΔP_min minimising KSI or KTI) and drops by ΔH where a straight knee leaves a ZMP error",
    params=_params(),
    run=run,
)
