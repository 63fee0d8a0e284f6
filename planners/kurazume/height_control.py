"""The straight-legged height control (Kurazume Sec. IV): the hooks of the convergent calculation, two readings.

Both apply the paper's modified step 4 — ΔP_min (Fig. 6, :mod:`planners.kurazume.cog_probes`) where the
knees are bent, −ΔH where a straight knee leaves a ZMP error above e_th — and
the knee acceleration bound ``knee_acc_max`` at step 2.  They differ in the
coordinate the height is moved in:

* :class:`StretchControl` (``knee_control="stretch"``, the default): in
  single support the support knee's flexion (:mod:`planners.kurazume.stance_knee`),
  so the knee stretches fully (Eq. 21's θ4 = π) and the multi-body ZMP stays
  smooth; double supports join the single supports' heights.
* :class:`MarginControl` (``knee_control="margin"``): the COG height itself,
  through Eq. 19 as printed, ``min Σ (e_t − target_t)² + k ((D (e + X))_t / 2)²``
  (:func:`planners.kurazume.rectification.smooth_toward`), with the waist
  kept low enough that a standing knee keeps ``STANCE_KNEE_MIN_DEG`` (2°) of
  flexion in single support too (``ReachLimits(single_margin_deg=2)``): a
  knee at 178°, as a fixed margin from the singular point.  Its ΔP_min keeps its
  horizontal part, smoothed on the move alone.

``counters`` counts the frames lifted and lowered, and the iterations and
frames in which the acceleration bound acted; ``bounded`` marks the frames of
the last iteration where it acted.  Lengths in metres.
"""
from __future__ import annotations

from typing import Any

import numpy as np

from gait_designer.planners.common.evaluate import support_leg
from gait_designer.planners.common.footsteps import SIDES
from gait_designer.planners.kurazume.cog_probes import probe_moves
from gait_designer.planners.kurazume.convergent import WalkState
from gait_designer.planners.kurazume.rectification import smooth_toward, smooth_toward_factor
from gait_designer.planners.kurazume.stance_knee import StanceKnee
from gait_designer.planners.kurazume.sway import KurazumeStart
from gait_designer.planners.kurazume.waist_height import STANCE_KNEE_MIN_DEG, ReachLimits, knee_bound_heights
from gait_designer.robots import Robot
from gait_designer.robots.ik import whole_body_ik
from gait_designer.robots.indices import knee_angle_deg
from gait_designer.robots.zmp import zmp_and_com

KNEE_CONTROLS = ("stretch", "margin")


class HeightControl:
    """What both readings share: the rules' masks, ΔP_min, the knee bound after the IK, the convergence test."""

    straight_deg = 0.5          # [deg] a knee within this of 180° counts as straight (no reach to spare)
    single_margin_deg = 0.0     # [deg] the flexion a single support's standing knee keeps
    reach_limited = False       # whether a ΔP_min candidate beyond the leg's reach is ruled out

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
        self.tolerance = float(params["tolerance"])
        self.probe = dict(radius=float(params["probe_radius"]), index=str(params["index"]), dt=dt,
                          method=str(params["probe"]), reach_limited=self.reach_limited)
        self.counters = {"lift": 0, "lower": 0, "bounded": 0, "bounded_frames": 0}
        self.probe_memo: dict = {}   # the joint changes of the probes, for the next iteration's start
        self.reach = ReachLimits(robot, fs.feet, fs.support, single_margin_deg=self.single_margin_deg)
        self.bounded = np.zeros(fs.n, dtype=bool)

    def straight_legs(self, state: WalkState) -> np.ndarray:
        """(N,) True where a leg (support or swing) has no reach to spare: a straight knee or a short leg."""
        straight = np.zeros(self.fs.n, dtype=bool)
        for side in SIDES:
            straight |= knee_angle_deg(self.robot, side, state.q) >= 180.0 - self.straight_deg
            straight |= state.shortfall.get(side, np.zeros(self.fs.n)) > 1e-9
        return straight

    def rules(self, state: WalkState, e_zmp: np.ndarray) -> np.ndarray:
        """ΔP_min (N,3) [m] with −ΔH added to its height where a straight knee leaves ``|e_zmp| > e_th``."""
        fs, tr = self.fs, self.tr
        straight = self.straight_legs(state)
        dp = probe_moves(self.robot, state, fs.feet, tr.zmp, tr.heading, self.leg_of, ~straight & self.single,
                         memo=self.probe_memo, **self.probe)
        lower = straight & (np.linalg.norm(e_zmp, axis=1) > self.e_th)
        self.counters["lift"] += int((dp[:, 2] > 0).sum())
        self.counters["lower"] += int(lower.sum())
        dp[:, 2] -= np.where(lower, self.delta_h, 0.0)
        return dp

    def bound_knees(self, state: WalkState) -> WalkState:
        """The motion with the standing knees' acceleration within ``knee_acc_max`` (Eq. 20), legs solved again."""
        if self.bound <= 0:
            return state
        fs = self.fs
        dk = knee_bound_heights(self.robot, state.base, state.q, fs.feet, fs.support, self.bound)
        self.bounded |= np.abs(dk) > 1e-9
        if self.bounded.any():
            self.counters["bounded"] += 1
            self.counters["bounded_frames"] += int(self.bounded.sum())
        if not np.any(np.abs(dk) > 1e-9):
            return state
        base = state.base.copy()
        base[:, 2] += dk
        base = self.after_bound(base)
        q, short = whole_body_ik(self.robot, base, fs.feet, q_init=state.q)
        zmp, com = zmp_and_com(self.robot, base, q, fs.dt)
        return WalkState(target=state.target, base=base, q=q, com=com, zmp=zmp, shortfall=short, slope=state.slope)

    def after_bound(self, base: np.ndarray) -> np.ndarray:
        """The bounded waist ``base (N,7)``, lowered where a hip would be out of reach."""
        out = base.copy()
        out[:, 2] += self.reach.heights(out)
        return out

    def settled(self, previous: WalkState, new: WalkState) -> bool:
        """Whether the waist height moved by less than the tolerance [m] from ``previous`` to ``new``."""
        return float(np.abs(new.base[:, 2] - previous.base[:, 2]).max()) < self.tolerance


class StretchControl(HeightControl):
    """``knee_control="stretch"``: the support knee as the height coordinate of single support."""

    def __init__(self, robot: Robot, start: KurazumeStart, params: dict[str, Any]):
        super().__init__(robot, start, params)
        self.knee = StanceKnee(robot, self.fs.feet, self.fs.support)

    def modify(self, i: int, state: WalkState, e_zmp: np.ndarray, e_g: np.ndarray) -> np.ndarray:
        """The rectification (N,3) [m] of iteration ``i``: e_g (Eq. 15); ΔP_min's and ΔH's heights go to the knees
        (ΔP_min's horizontal part would only be taken back by Eq. 15: the reference ZMP fixes the horizontal COG)."""
        dz = self.rules(state, e_zmp)[:, 2]
        self.knee.request(self.knee.current(state.q), self.knee.raised(state.base, dz), dz != 0, self.k_z,
                          self.bound)
        self.bounded = self.knee.bounded.copy()
        return np.column_stack([e_g, np.zeros(self.fs.n)])

    def adjust(self, base: np.ndarray) -> np.ndarray:
        """The waist ``base (N,7)`` at the support knees' heights (:meth:`StanceKnee.apply`), lowered where a
        hip would be out of its leg's reach (Eq. 21), smoothly."""
        out = self.knee.apply(base)
        out[:, 2] += self.reach.heights(out, self.cover)
        return out

    def settle(self, state: WalkState) -> WalkState:
        """After step 2: the bounded knee, the legs' bend for the next heights, and the COG target reached."""
        state = self.bound_knees(state)
        self.knee.observe(state.base, state.q)
        state.target = state.target.copy()
        state.target[:, 2] = state.com[:, 2]
        return state


class MarginControl(HeightControl):
    """``knee_control="margin"``: the COG height as the coordinate, the knee kept 2° from the stretched pose."""

    straight_deg = 2.5
    single_margin_deg = STANCE_KNEE_MIN_DEG
    reach_limited = True

    def __init__(self, robot: Robot, start: KurazumeStart, params: dict[str, Any]):
        super().__init__(robot, start, params)
        n = self.fs.n
        self.smoother = smooth_toward_factor(self.k_z, n) if n >= 3 else None   # Eq. 19's matrix: k and N only

    def modify(self, i: int, state: WalkState, e_zmp: np.ndarray, e_g: np.ndarray) -> np.ndarray:
        """The rectification (N,3) [m] of iteration ``i``: ΔP_min and −ΔH through Eq. 19, plus e_g (Eq. 15)."""
        target = self.rules(state, e_zmp)
        current = np.zeros((self.fs.n, 3))   # the horizontal moves are smoothed alone, not the sway of the COG
        current[:, 2] = state.target[:, 2]
        e = smooth_toward(target, self.k_z, current, factor=self.smoother)
        e[:, :2] += e_g
        return e

    def adjust(self, base: np.ndarray) -> np.ndarray:
        """The waist ``base (N,7)`` lowered where a hip would be out of its leg's reach (Eq. 21), smoothly."""
        out = base.copy()
        out[:, 2] += self.reach.heights(out, self.cover)
        return out

    def after_bound(self, base: np.ndarray) -> np.ndarray:
        """The bounded waist ``base (N,7)`` through :meth:`adjust` again."""
        return self.adjust(base)

    def settle(self, state: WalkState) -> WalkState:
        """After step 2: the bounded knee, and a COG target no higher than the legs allow."""
        self.bounded = np.zeros(self.fs.n, dtype=bool)
        state = self.bound_knees(state)
        state.target = state.target.copy()
        state.target[:, 2] = np.minimum(state.target[:, 2], state.com[:, 2])
        return state


def height_control(robot: Robot, start: KurazumeStart, params: dict[str, Any], mode: str) -> HeightControl:
    """The height control of ``knee_control`` = ``mode`` (one of :data:`KNEE_CONTROLS`)."""
    return {"stretch": StretchControl, "margin": MarginControl}[mode](robot, start, params)
