"""Furuta strategy IV: the multi-phase gait with its inherently ZMP-stable toe phase, planner ``multiphase`` (Sec. 3.7).

Each step has four phases (Fig. 18); the robot is the single-link pendulum
of Fig. 19 about its sole centre and its toe edge, linearised on the robot
itself at the transition posture (:mod:`planners.furuta.toe_pendulum`; the walk's design,
shared by the passes below: :mod:`planners.furuta.multiphase_design`):

* **II, sole support** — the support sole flat, its ankle free: the support
  leg turns as one link (knee flexed by ``knee_bend``, trunk upright) from
  the state the double support produced to the transition state
  (θ_sf, θ̇_sf), the ZMP — the quantity controlled in this phase (Sec. 3.7,
  item 4) — moving along a smooth profile that arrives 2 mm behind the toe
  edge.  At the transition the centre of mass is ``transition_offset`` of
  the way from the ankle to the toe, the swing leg reaching ahead;
* **III, toe support** — the support ankle locks, over ``LOCK_TIME`` at
  constant deceleration: the inelastic collision of Eq. 35 spread so that
  the joint positions stay continuous and the accelerations bounded — the
  robot's angular momentum about the toe edge changes across the lock only
  by the gravity impulse, which as the lock shortens is Eq. 35 for the whole
  robot (``info["collision"]``).  The robot then falls forward about its toe
  edge, heel rising, with the multi-body ZMP on the edge (``TOE_INSET``
  behind it: a real edge is a narrow patch); so the swing foot may be
  re-aimed freely: a step length changed in the middle of this phase
  (``step_length_change`` at step ``change_step``, Fig. 26: 60 → 80 mm)
  re-plans the swing path from its current position and speed, and the
  following steps keep the new length;
* **IV, shock absorbing** and **I, accelerating** — one double support (the
  rear sole still on its toe, the front one flat), the waist moving as the
  single-link pendulum on the hull of the feet with its length varied to
  give the next sole support its state (:mod:`planners.furuta.double_support_pendulum`):
  along the walk it leaves the divergent component of motion that the next
  sole phase's pendulum needs for its ZMP profile.  The walk starts with an
  accelerating double support (feet side by side, the legs leaning forward)
  that gives the first sole phase its start, and the last step stops on its
  sole.

The models leave out the swing leg, the lateral sway and the geometry beyond
the linearisation; the walk is therefore planned in passes.  The multi-body
ZMP of each pass (:func:`robots.zmp.multibody_zmp`, the stencil the
evaluation uses) minus the design ZMP is, in the sole phases, a disturbance
that the next pass's pendulum compensates, and in the toe phases corrects
the sole pitch β sample by sample
(:func:`planners.furuta.multiphase_design.toe_correction`); the passes end when
the toe phases' multi-body ZMP is within ``ZMP_TOLERANCE`` of the design
(``Motion.history``: the largest deviation from the design ZMP per pass;
two passes for the defaults).  Phase durations are whole numbers of samples
(``info["phase_durations_s"]``).

Angular momentum (Eqs. 34–40, :mod:`planners.furuta.transition_momentum`)
------------------------------------------------------------------------
With the whole mass M_m at the centre of mass, z_g its height, d the toe
ahead of the ankle and h the ankle's height (Fig. 19): L_s the ankle→COM
and L_t the toe→COM distances, θ_sf and θ_ti their angles from the vertical
at the transition (Eq. 37: θ_sf = atan((z_g tan θ_ti + d)/(z_g − h))),

* lower bound (Eq. 36), to pass over the toe with the energy E_m left:
  θ̇_sf > √(2 {g L_t (1 − cos θ_ti) + E_m/M_m}) / (L_s cos(θ_ti − θ_sf));
* upper bound, no lift-off (Eq. 38, v²/L < g): θ̇_sf < √(g/L_s) if
  L_s cos²(θ_sf − θ_ti) ≤ L_t (Eq. 39), else θ̇_sf < √(g L_t)/(L_s cos(θ_sf −
  θ_ti)) (Eq. 40, printed with θ̇_t; it bounds the sole-phase rate θ̇_s).

The angular momentum about the ankle is H = M_m L_s² θ̇_s.  "The angular
velocity is determined in such a way that the desired motion is realised":
each step's θ̇_sf is the one with which a step of its stride repeats itself
at ``step_period`` (:func:`planners.furuta.toe_pendulum.periodic_transition_rate`);
it must lie between the bounds, at least ``momentum_ratio`` of the way up
from the lower one — else :class:`InfeasiblePlanError` says how to mend it.
``info["steps"]`` and the series ``angular_momentum`` /
``angular_momentum_low`` / ``angular_momentum_high`` give the single-link
model's momentum of the planned centre of mass (about the ankle, about the
toe in the toe phase) and the bounds, and ``angular_momentum_measured`` the
whole robot's angular momentum about the support ankle (pinocchio's
centroidal momentum of the planned motion) at each transition.  The sole
pitch of the toe phase is in the series ``<side>_sole_pitch`` (positive:
heel up); the feet rows stay the sole centre x y z and yaw.  ``zmp_ref`` is
the design ZMP in single support (along the foot; across it the planned
centre of mass's) and the single-mass ZMP in double support.

``turn`` turns the walk by the coordinate transformation of the footsteps
(Kurazume Sec. II-A, :func:`planners.furuta.footprints.next_print`): each
footprint but the closing one turns by ``turn``; the double supports run in
the mean heading of their feet (:func:`planners.furuta.lateral_pendulum.frame_shift`).
"""
from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from gait_designer.planners.common.context import PlanContext
from gait_designer.planners.common.default_search import EDGE_SERIES, searched, searched_defaults
from gait_designer.planners.common.gait import Footprint, Motion
from gait_designer.planners.common.params import Param, shared
from gait_designer.planners.common.planner import Planner
from gait_designer.planners.errors import InfeasiblePlanError
from gait_designer.planners.furuta import lateral_pendulum as la
from gait_designer.planners.furuta import toe_pendulum as pp
from gait_designer.planners.furuta.double_support_pendulum import DoubleSupport, WarmStart
from gait_designer.planners.furuta.footprints import (
    FootLog,
    next_print,
    print_frame,
    re_aim_swing,
    stride_along,
    swing_path,
)
from gait_designer.planners.furuta.joint_solving import sole_pose
from gait_designer.planners.furuta.leg_geometry import SIDES, other
from gait_designer.planners.furuta.multiphase_design import (
    TOE_INSET,
    WalkDesign,
    line_state,
    sagittal_motion,
    toe_correction,
)
from gait_designer.planners.furuta.robot_defaults import multiphase_candidates
from gait_designer.planners.furuta.transition_momentum import measure_momentum, point_mass_momentum
from gait_designer.planners.furuta.twin import on_twin, robot_zmp
from gait_designer.planners.furuta.walk_assembly import PhaseMotion, WalkJoints, assemble, label_double, reach_warnings
from gait_designer.planners.furuta.walk_timing import smoothstep, turning_yaws

if TYPE_CHECKING:
    from gait_designer.robots import Robot

_DEFAULTS = searched_defaults("multiphase", multiphase_candidates, specs=lambda: PARAMS, run=lambda: PLANNER.run)
_SEARCHED = "the shortest period (from the size-scaled one up) with the longest step (from the size-scaled one down) " \
            "that plans cleanly"

PARAMS: tuple[Param, ...] = (
    shared("n_steps", default=8, min=2),
    searched(shared("step_length", default=0.06, min=0.02, max=0.1), _DEFAULTS, _SEARCHED),
    searched(shared("step_period", default=0.5, min=0.4, max=1.5,
                    help="duration T of one step: single plus double support"), _DEFAULTS, _SEARCHED),
    shared("double_support_ratio", default=0.2, min=0.1, max=0.5),
    Param("transition", "Sole → toe", 0.7, 0.4, 0.9, 0.01, "",
          "fraction of the single support spent on the sole before the ankle locks (Fig. 26: 0.45 s)"),
    Param("transition_offset", "Transition point", 0.9, 0.3, 0.98, 0.01, "",
          "centre of mass ahead of the support ankle at the transition, as a fraction of the ankle–toe distance"),
    Param("momentum_ratio", "Momentum", 0.0, 0.0, 0.95, 0.01, "",
          "least angular momentum at the transition, as a fraction from the lower (Eq. 36) to the upper bound "
          "(Eqs. 39–40); the walk's own momentum (the one that repeats the step) is taken when it is larger"),
    Param("apex_energy", "E_m", 0.0, 0.0, 0.2, 0.005, "J", "energy left at the top of the toe pendulum (Eq. 34)"),
    Param("step_length_change", "New step length", 0.08, 0.02, 0.1, 0.002, "m",
          "step length taken from the middle of the toe phase of step change_step on (Fig. 26)", scale="length"),
    Param("change_step", "Change at step", 0, 0, 40, 1, "", "step whose toe phase changes the step length (0: never)",
          integer=True),
    Param("knee_bend", "Knee bend", 20.0, 5.0, 45.0, 1.0, "deg",
          "support-knee flexion in the sole phase and at touch-down"),
    shared("swing_height", default=0.012, max=0.04),
    shared("turn", min=-5.0, max=5.0,
           help="heading change per step [deg] (coordinate transformation of the footsteps)"),
    shared("dt"),
)

ZMP_TOLERANCE = 2e-4      # [m] passes end when the toe phases' multi-body ZMP is this close to the design
MAX_PASSES = 5
TOE_LEAD = 0.2            # [s] of sole phase before a toe phase in which the ZMP travels to the toe edge
DS_TOLERANCE = 1e-5       # [rad, rad/s] the double support's lateral exit state (the next step joins it anyway)


def run(robot: Robot, params: dict[str, Any], ctx: PlanContext) -> Motion:
    """Plan the walk (module docstring): passes of :class:`_WalkPass` until the toe phases' multi-body ZMP is
    within ``ZMP_TOLERANCE`` of the design."""
    d = WalkDesign(robot, params)
    ctx.check()
    sole_d = np.zeros(d.t.size)            # the sole phases' disturbance [m] (multi-body ZMP − model's)
    toe_c = np.zeros(d.t.size + 1)         # the toe phases' correction of the sole pitch β [rad]
    history: list[float] = []
    warm: dict[int, WarmStart] = {}
    converged = False
    for _ in range(MAX_PASSES):
        walk = _WalkPass(d, sole_d, toe_c, warm).plan(ctx)
        worst, edge = _correct(d, walk, sole_d, toe_c)
        history.append(worst)
        warm = walk.new_warm
        if edge < ZMP_TOLERANCE:
            converged = True
            break
        ctx.check()
    return _finish(d, walk, history, converged)


def _correct(d: WalkDesign, walk: _WalkPass, sole_d: np.ndarray, toe_c: np.ndarray) -> tuple[float, float]:
    """Compare a pass's multi-body ZMP (:func:`robots.zmp.multibody_zmp`; on a twin the robot's own,
    :func:`planners.furuta.twin.robot_zmp`) with its design: add the sole phases'
    deviation to their disturbance ``sole_d`` and the toe phases' sole-pitch change to ``toe_c`` (in place).

    Returns the largest deviation [m], and the largest in the toe phases."""
    base = np.concatenate([s.base for s in walk.motions])
    q = np.concatenate([s.q for s in walk.motions])
    z = robot_zmp(d.robot, base, q, d.dt)
    worst, edge = 0.0, 0.0
    for ii, target, centre, fwd in walk.targets:
        err = (z[ii] - centre) @ fwd - target
        sole_d[ii] += err
        worst = max(worst, float(np.abs(err).max()))
    for jj, target, centre, fwd in walk.toe_targets:
        err = (z[jj[:-1]] - centre) @ fwd - target
        err[0] = max(err[0], 0.0)           # the lock's first sample, its foot still flat: inside will do
        toe_c[jj] += toe_correction(d, err)
        worst = max(worst, float(np.abs(err).max()))
        edge = max(edge, float(np.abs(err).max()))
    return worst, edge


class _WalkPass:
    """One plan of the whole walk: the sole phases compensate the disturbance ``sole_d`` (N,) [m] along the
    support foot, the toe phases add ``toe_c`` (N + 1,) [rad] to the sole pitch; ``warm`` are the double supports'
    answers of the pass before, to start their solvers from."""

    def __init__(self, d: WalkDesign, sole_d: np.ndarray, toe_c: np.ndarray, warm: dict[int, WarmStart]):
        self.d, self.sole_d, self.toe_c, self.warm = d, sole_d, toe_c, warm
        self.joints = WalkJoints(d.robot)
        self.log = FootLog(d.robot)
        self.pitch_of = {s: 0.0 for s in SIDES}
        self.targets: list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]] = []
        self.toe_targets: list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]] = []
        self.steps_info: list[dict[str, Any]] = []
        self.ds_info: list[dict[str, Any]] = []
        self.warnings: list[str] = []
        self.transitions: list[tuple[int, str]] = []
        self.toe_parts: list[tuple[np.ndarray, float | None]] = []
        self.new_warm: dict[int, WarmStart] = {}
        self.state: tuple[float, ...] | None = None   # (θ1, θ2, θ̇1, θ̇2, φ1, φ̇1) of the support leg as a step starts
        self.S = d.S0
        self.motions: list[PhaseMotion] = []
        self.footsteps: list[Footprint] = []

    def plan(self, ctx: PlanContext) -> _WalkPass:
        """Every step's single support and the double support after it, then the start and the stop."""
        d = self.d
        for k in range(d.n):
            ctx.check()
            pr, entry = self._single_support(k)
            if k == d.n - 1:
                break
            self._double_support(k, pr, entry)
        self.joints.ready(d.start_motion(), d.idx[0], "start")
        self.joints.ready(d.stop_motion(self.log.prints[d.sides[-1]]), d.idx[-1], "stop")
        self.motions, short = self.joints.build()
        self.warnings += reach_warnings(short, "shorten the step, raise knee_bend or lower swing_height",
                                        "shorten the step or lower double_support_ratio")
        self.footsteps = self.log.close(d.phases[-1].t1)
        return self

    def _single_support(self, k: int) -> tuple[Footprint, tuple[np.ndarray, np.ndarray]]:
        """Phases II (sole) and III (toe) of step ``k``; returns its support print and the waist's exit state."""
        d = self.d
        sup, sw = d.sides[k], other(d.sides[k])
        last = k == d.n - 1
        ph, ii = d.phases[2 * k + 1], d.idx[2 * k + 1]
        tau = d.t[ii] - ph.t0
        tt = np.concatenate([tau, [d.T_ss - 1e-4, d.T_ss]])
        pr, src = self.log.prints[sup], self.log.prints[sw]
        # the landing print: Kurazume's coordinate transformation of the footsteps (no turn on the closing step)
        land = next_print(pr, 0.0 if last else self.S, d.tread, 0.0 if last else d.turn)
        change = None               # (when, where) the swing foot is re-aimed (Fig. 26)
        if not last and d.change_step == k + 1:
            change = (d.T_sole + 0.5 * d.T_toe, next_print(pr, d.S_new, d.tread, d.turn))
        rate = None if last else d.rate_for(self.S)
        sag, toe_i = self._sagittal(k, ii, tau, tt, last, rate)
        final = change[1] if change else land
        yaw_sw, yaw_pel = turning_yaws(pr.yaw, src.yaw, final.yaw, tt / d.T_ss)
        phi1, q, entry, sole = self._support_leg(k, pr, final, sag, (yaw_pel, yaw_sw), tt)
        swing = self._swing_foot(sw, src, land, change, yaw_sw, tt)
        if change is not None:
            land, self.S = change[1], d.S_new
        self._record(k, ii, tau, toe_i, pr, land, change is not None, rate, sag, (phi1, q, sole, swing))
        self.log.step(sw, land, ph.t0, ph.t1)
        self.pitch_of[sw], self.pitch_of[sup] = 0.0, float(sag["pitch"][-1])
        return pr, entry

    def _sagittal(self, k: int, ii: np.ndarray, tau: np.ndarray, tt: np.ndarray, last: bool,
                  rate: float | None) -> tuple[dict[str, np.ndarray], np.ndarray]:
        """The support leg of step ``k`` (:func:`planners.furuta.multiphase_design.sagittal_motion`), its momentum
        the walk's own for its stride, from the state the double support before left (or the start's)."""
        d = self.d
        if self.state is None:
            u_a, v_a = d.sole_start(last, first=True, rate=rate)
            start = (float(d.pendulum.psi(u_a)), v_a / d.pendulum.x_psi, d.bend, 0.0)
        else:
            start = line_state(d.legs[d.sides[k]], self.state)
        toe_i = np.append(ii, ii[-1] + 1)            # the toe phase's correction up to the touch-down sample
        sag = sagittal_motion(d, start, last, tt, (tau[1:], self.sole_d[ii[1:]]), (np.append(tau, d.T_ss),
                              self.toe_c[toe_i]), rate)
        if np.abs(sag["zmp"]).max() > 1.5 * d.toe:
            raise InfeasiblePlanError(f"step {k + 1}: its sole phase would need the ZMP "
                                      f"{np.abs(sag['zmp']).max() * 1000:.0f} mm from the sole centre, far beyond "
                                      f"the sole ({d.toe * 1000:.0f} mm); shorten the step or lengthen the period")
        return sag, toe_i

    def _support_leg(self, k: int, pr: Footprint, final: Footprint, sag: dict[str, np.ndarray],
                     yaws: tuple[np.ndarray, np.ndarray], tt: np.ndarray
                     ) -> tuple[np.ndarray, np.ndarray, tuple[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]:
        """The joints of step ``k`` with the lateral lean of the robot's pendulum (Eq. 25's law) joined to the state
        the double support left; returns φ1, the joints, the waist's exit and the (pitched) support sole."""
        d, robot = self.d, self.d.robot
        theta = np.zeros((tt.size, 5))
        theta[:, 0], theta[:, 1] = sag["th1"], sag["th2"]
        pitch = sag["pitch"]
        R_s, p_s = sole_pose(np.full(tt.size, pr.x), np.full(tt.size, pr.y), np.full(tt.size, pr.yaw), pitch, d.toe)
        phi1, q, entry = la.turned_single_support(robot, pr, 0.5 * (pr.yaw + final.yaw), d.lever,
                                                  (d.psi_mid, d.qm, d.a_lat, d.T_ss),
                                                  None if self.state is None else self.state[4:6], k == d.n - 1, tt,
                                                  theta, yaws, (R_s, p_s), pitch)
        return phi1, q, entry, (R_s, p_s)

    def _swing_foot(self, sw: str, src: Footprint, land: Footprint, change: tuple[float, Footprint] | None,
                    yaw_sw: np.ndarray, tt: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The swing sole's path from its (possibly pitched) sole to the landing print, re-aimed when the step
        changes, and its rotations (the pitch it lifts off with fading over the first half)."""
        d = self.d
        _, P0 = sole_pose(np.array([src.x]), np.array([src.y]), np.array([src.yaw]), np.array([self.pitch_of[sw]]),
                          d.toe)
        path = swing_path(P0[0], np.array([land.x, land.y, 0.0]), d.swing_h, tt / d.T_ss)
        if change is not None:
            path = re_aim_swing(path, tt, change[0], d.T_ss, np.array([change[1].x, change[1].y, 0.0]))
        w_pitch = self.pitch_of[sw] * (1.0 - smoothstep(tt / (0.5 * d.T_ss)))
        R_w, _ = sole_pose(np.full(tt.size, src.x), np.full(tt.size, src.y), yaw_sw, w_pitch, 0.0)
        return path, R_w

    def _record(self, k: int, ii: np.ndarray, tau: np.ndarray, toe_i: np.ndarray, pr: Footprint, land: Footprint,
                changed: bool, rate: float | None, sag: dict[str, np.ndarray], legs: tuple) -> None:
        """Hand step ``k`` to the joint solver, with its design ZMP (ahead of the sole centre), its series, the
        samples whose multi-body ZMP the next pass compares with the design, and its ``info`` entry."""
        d = self.d
        sup, last = d.sides[k], k == d.n - 1
        phi1, q, (R_s, p_s), (path, R_w) = legs
        fwd, _ = print_frame(pr)
        centre = np.array([pr.x, pr.y])
        zref = np.tile(centre, (tau.size, 1)) + sag["zmp"][:-2, None] * fwd[None, :2]
        series = {"phi1_deg": np.degrees(phi1[:-2]), "theta1_deg": np.degrees(sag["th1"][:-2]),
                  "toe_phase": (~sag["sole"][:-2]).astype(float), "angular_momentum": sag["H"][:-2]}
        b = d.bounds
        if not last:
            series.update(angular_momentum_low=np.full(tau.size, b["H_low"]),
                          angular_momentum_high=np.full(tau.size, b["H_high"]))
            self.transitions.append((int(ii[0]) + int(round(d.T_sole / d.dt)), sup))
            self.toe_parts.append((ii[~sag["sole"][:-2]], sag["beta_rate_after_lock"]))
        self.joints.single(ii, sup, q[:-2], (R_s[:-2], p_s[:-2]), (path[:-2], R_w[:-2]), zref, series, f"step {k + 1}")
        sole_part = sag["sole"][1:tau.size]
        self.targets.append((ii[1:][sole_part], sag["zmp"][1:tau.size][sole_part], centre, fwd[:2].copy()))
        if not last:
            jj = toe_i[np.flatnonzero(~sag["sole"][:tau.size])[0]:]
            self.toe_targets.append((jj, np.full(jj.size - 1, d.toe - TOE_INSET), centre, fwd[:2].copy()))
        self.steps_info.append({
            "step": k + 1, "support": sup, "step_length_m": stride_along(pr, land),
            "changed_mid_toe_phase": changed, "rate_sf_rad_s": rate,
            "H_planned": None if last else d.M * b["L_s"] ** 2 * rate, "H_low": None if last else b["H_low"],
            "H_high": None if last else b["H_high"], "toe_angle_at_landing_deg": math.degrees(float(sag["pitch"][-1])),
            "heading_deg": math.degrees(land.yaw)})

    def _double_support(self, k: int, pr: Footprint, entry: tuple[np.ndarray, np.ndarray]) -> None:
        """Phases IV and I after step ``k``: the double support, the rear sole on its toe, the waist as the virtual
        pendulum on the hull of the feet leaving the divergent component x + ẋ/Ω that the next sole phase needs."""
        d = self.d
        sup, sw = d.sides[k], other(d.sides[k])
        nxt_last = k + 1 == d.n - 1
        u_a, v_a = d.sole_start(nxt_last, rate=None if nxt_last else d.rate_for(self.S))
        xi_u = u_a + v_a / d.omega
        pend = d.pendulum
        ds = DoubleSupport(d.robot, pr, self.log.prints[sw], entry, d.T_d, d.bend, rear_pitch=self.pitch_of[sup])
        # the waist's x + ẋ/Ω over the front ankle that gives the next sole phase the divergent component it needs
        xi_w = (float((ds.front_xy - ds.mid) @ ds.fwd[:2])
                + (xi_u - pend.u0 + pend.x_psi * pend.psi_ref) * d.lever / pend.x_psi)
        ds.exit_xi = (xi_w, d.omega)
        ph, jj = d.phases[2 * k + 2], d.idx[2 * k + 2]
        target = la.lateral_exit(d.psi_mid, d.qm, d.a_lat, d.T_ss)
        prior = self.warm.get(k, self.new_warm.get(k - 2, self.new_warm.get(k - 1)))     # this one, else its kind
        plan = ds.plan(target, d.half_width, prior, DS_TOLERANCE, d.t[jj] - ph.t0)
        self.new_warm[k] = ((plan.w2, plan.c_y), plan.jacobian)
        if plan.miss > 1e-3:
            self.warnings.append(f"double support {k + 1}: the next sole support starts {plan.miss:.3g} rad (rad/s) "
                                 "off its lateral state; change double_support_ratio or the step period")
        self.ds_info.append(plan.info(k + 1, d.g))
        self.joints.double(jj, plan.trajectory["base"], ds.soles(jj.size), ds.cart_zmp(plan.trajectory, d.com_h, d.g),
                           {}, f"double support {k + 1}")
        self.state = ds.exit_state(plan.w2, plan.c_y)


def _finish(d: WalkDesign, walk: _WalkPass, history: list[float], converged: bool) -> Motion:
    """The :class:`Motion` of the last pass, with ``info``, the design ZMP reference and the momentum series."""
    robot, dt = d.robot, d.dt
    b, pend = d.bounds, d.pendulum
    info = {
        "strategy": "IV (multi-phase gait)", "bounds": b, "rate_sf_rad_s": d.rate_sf, "rate_ti_rad_s": d.rate_ti,
        "toe_pendulum": {"omega_1_s": math.sqrt(pend.omega_toe2), "a_toe_kg_m2": pend.a_toe,
                         "a_lock_kg_m2": pend.a_lock},
        "sole_pendulum": {"omega_1_s": d.omega, "a_sole_kg_m2": pend.a_sole},
        "collision": {"lock_s": d.lock, "toe_rate_whole_robot_rad_s": pp.collision_toe_rate(pend, d.rate_sf),
                      "toe_rate_eq35_rad_s": d.rate_ti,
                      "toe_rate_after_lock_rad_s": [r for _, r in walk.toe_parts]},
        "steps": walk.steps_info, "double_supports": walk.ds_info, "passes": len(history), "stride_m": d.S0,
        "phase_durations_s": {"sole": d.T_sole, "toe": d.T_toe, "double": d.T_d, "start_stop": d.T_end},
        "single_support_s": [[p.t0, p.t1] for p in d.phases if p.kind == "single"],
        "toe_phase_s": [[p.t0 + d.T_sole, p.t1] for p in d.phases if p.kind == "single"][:-1],
    }
    if d.n >= 5:
        info["cycle_s"] = [d.phases[5].t0, d.phases[5].t0 + 2 * (d.T_ss + d.T_d)]
    motion = assemble(robot, dt, walk.motions, walk.footsteps, info, walk.warnings)
    com, zsm = label_double(robot, motion, d.boundary)
    for side in SIDES:                   # single support: the design ZMP along the foot, the planned COM's across it
        m = motion.support == side
        yaw = motion.feet[side][m, 3]
        lft = np.column_stack([-np.sin(yaw), np.cos(yaw)])
        off = np.einsum("ni,ni->n", zsm[m] - motion.zmp_ref[m], lft)
        motion.zmp_ref[m] += off[:, None] * lft
    toe_mask = motion.series["toe_phase"] > 0.5
    motion.series[EDGE_SERIES] = edge_by_design(toe_mask, dt).astype(float)
    point_mass_momentum(robot, motion, com, d.toe, toe_mask)
    measure_momentum(robot, motion, walk.transitions, b)
    motion.history = history
    motion.iterations_run = len(history)
    motion.converged = converged
    return motion


def edge_by_design(toe: np.ndarray, dt: float) -> np.ndarray:
    """Where the design puts the ZMP at the sole's edge: the toe phases (on the toe edge) and the ``TOE_LEAD``
    seconds of sole phase before each, in which it travels there (``SOLE_END_INSET`` behind the edge)."""
    lead = int(round(TOE_LEAD / dt))
    out = toe.copy()
    for start in np.flatnonzero(toe[1:] & ~toe[:-1]) + 1:
        out[max(0, start - lead):start] = True
    return out


PLANNER = Planner(
    name="multiphase",
    summary="Furuta strategy IV: accelerating, sole, toe and shock-absorbing phases, angular-momentum bounds",
    params=PARAMS,
    run=on_twin(run, toe=True),
)
