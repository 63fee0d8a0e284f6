"""The sway compensation trajectory (Kurazume Sec. II-A, Eqs. 1–6).

Single-mass model at constant height ``z_g``: ZMP = COG − A · COG'' with
``A = z_g / g`` (Eq. 1).  Within a segment the ZMP lies on a line joining the
centres of two soles, ``x cos θ + y sin θ = d`` (Eq. 2), and the COG is

    x_g = C1x e^{t/√A} + C2x e^{−t/√A} + a2 t² + a1 t + a0        (Eq. 4)
    y_g = C1y e^{t/√A} + C2y e^{−t/√A} + b2 t² + b1 t + b0        (Eq. 5)

so that the ZMP ``(a2 t² + a1 t + a0 − 2A a2, b2 t² + b1 t + b0 − 2A b2)``
is a quadratic in time (the exponentials cancel).  Eq. 6 — the ZMP stays on
the line — is built in by writing the line through the sole centres ``P_a``,
``P_b`` as ``ZMP = P_a + s(t) (P_b − P_a)`` with ``s = s0 + s1 t + s2 t²``:
then ``a2 = Δx s2``, ``a1 = Δx s1``, ``a0 = x_a + Δx (s0 + 2A s2)`` and likewise
for ``b`` with ``Δy`` (docs/planner-math.md §A1).  Each segment has seven
unknowns ``(C1x, C2x, C1y, C2y, s0, s1, s2)``; for conditioning the growing
exponential is written ``e^{(t − T)/√A}`` (paper's ``C1 = C1x e^{−T/√A}``,
see :meth:`~planners.kurazume.sway_segment.SwaySegment.paper_coefficients`).

The modules
-----------
* :mod:`planners.kurazume.sway_segment` — one segment (:class:`SwaySegment`),
  Eqs. 1–6 evaluated, and the sampling of a chain of segments;
* :mod:`planners.kurazume.segment_conditions` — the conditions on a chain
  of segments (continuity, ZMP tracking, ZMP limits) as rows of a
  least-squares problem, solved by :mod:`planners.kurazume.active_set`;
* :mod:`planners.kurazume.sway_blocks` — the windows, the start, steady
  and stop blocks and their boundary states, solved once and cached;
* this module — the sampled trajectory in the world, and the natural sway width.

Which reading is implemented
----------------------------
* **Sway width** ``W`` is the peak-to-peak lateral sway of the COG: in steady
  walking the COG passes ``y = ±W/2`` with zero lateral speed at the middle of
  each single support (docs/planner-math.md §A1, item C1).
* **Walking speed**: the COG advances one ``step_length`` per ``step_period``
  and is above the sole centre (in x) at mid single support.
* **Lines**: the time between two mid single supports is a *window* whose ZMP
  line joins the two sole centres (the support line moves step by step,
  docs/planner-math.md §A1).  Start and stop use the lateral line between the standing feet.
* The normal component of the COG to a window's line obeys ``η = A η̈``
  whatever the ZMP does (docs/planner-math.md §A1's lemma), so in steady walking the forward
  COG speed at mid single support is forced:  ``V_b = ω coth(ωT/2) · S (w − W) / (2w)``
  (ω = 1/√A, T the step period, S the step length, w the tread) — the same
  value as the periodic closed form of docs/planner-math.md §A1
  (:func:`~planners.kurazume.sway_blocks.periodic_speed`).
* **Improvement on the single-window reading of docs/planner-math.md §A1** (whose start
  block lets the ZMP leave the first sole by 14 mm): each window is split at the single/double support
  boundaries (and double supports in two or three pieces), so the ZMP is
  piecewise quadratic — still Eqs. 4–5 per piece — and continuous
  everywhere.  The free coefficients are chosen by least squares: the ZMP
  stays at the support-sole centre in single support and travels between
  the soles in double support, with small penalties on its acceleration and
  on jumps of its velocity; only the conditions the dynamics impose are
  hard.  With the soles given, the ZMP is also *kept inside* them (single
  support) or between their far edges along the line (double support),
  ``EDGE_MARGIN`` from the edges: linear inequalities at six times per
  segment, solved by a small primal active-set method.  The start is an
  initial double support (the weight shift) from rest with the ZMP under
  the COG and still, the stop a final double support to rest, so the ZMP
  never has to leave the support polygon to start or stop the robot.
  Where the sway width does not suit the other parameters the inequalities
  cannot hold; the equality solution is kept and ``zmp_in_soles`` is False.

Steady walking windows are solved once and repeated (mirror symmetry); the
start (windows 0–2) and the stop (the last three) are each solved as one
problem from rest to the periodic state and back to rest; walks of fewer
than five steps are solved in one piece.  A solved block is kept, keyed by
all its inputs (:class:`~planners.kurazume.sway_blocks.BlockCache`), so
re-planning with parameters that leave it unchanged reuses it.

Turning is the coordinate transformation of Sec. II-A, applied afterwards
(:class:`planners.common.footsteps.PathMap`): the trajectories are computed in
straight coordinates ``(u, y)`` with the progress ``u`` in steps (x = S u;
the sole limits and the ZMP-velocity penalty are taken in metres, so turning
on the spot, S = 0, still has a progress) and mapped to the world.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gait_designer.planners.common.footsteps import Footsteps, plan_footsteps
from gait_designer.planners.common.support_polygon import support_margin
from gait_designer.planners.kurazume.segment_conditions import GAUSS_X
from gait_designer.planners.kurazume.sway_blocks import (
    START_WINDOWS,
    STOP_WINDOWS,
    periodic_speed,
    periodic_state,
    solve_block,
    sway_segments,
)
from gait_designer.planners.kurazume.sway_segment import SwaySegment, sample_segments, single_mass_constant


@dataclass
class SwayTrajectory:
    """The sampled sway compensation trajectory.

    ``segments`` in straight coordinates (u in steps); ``t`` (N,) [s];
    straight-coordinate samples ``cog_uy``, ``cog_uy_vel``, ``cog_uy_acc``,
    ``zmp_uy`` (N,2) (first column in steps); world samples ``cog`` (N,3) [m]
    (z = the constant COG height), ``zmp`` (N,2) [m], ``heading`` (N,) [rad]
    the path heading at the COG's progress; ``A`` = z_g/g [s²];
    ``periodic_speed`` V_b/S [1/s]; ``zmp_in_soles`` False when the ZMP could
    not be kept inside the support polygon (the sway width does not suit the
    other parameters).
    """

    t: np.ndarray
    segments: list[SwaySegment]
    A: float
    com_height: float
    step_length: float
    sway_width: float
    cog_uy: np.ndarray
    cog_uy_vel: np.ndarray
    cog_uy_acc: np.ndarray
    zmp_uy: np.ndarray
    cog: np.ndarray
    zmp: np.ndarray
    heading: np.ndarray
    periodic_speed: float
    zmp_in_soles: bool = True

    def segments_m(self) -> list[SwaySegment]:
        """The segments in metres (x = step_length · u); needs step_length > 0."""
        return [s.scaled(self.step_length) for s in self.segments]


def sway_compensation(fs: Footsteps, *, com_height: float, sway_width: float,
                      sole: tuple[float, float] | None = None) -> SwayTrajectory:
    """The sway compensation trajectory of the walk ``fs`` (Eqs. 1–6), sampled on ``fs.t``.

    ``com_height`` [m] the constant COG height z_g; ``sway_width`` [m] the
    peak-to-peak lateral COG sway; ``sole`` (length, width) [m] keeps the
    ZMP inside the support polygon where the dynamics allow.  Returns the COG
    (world, (N,3)) and the ZMP (world, (N,2)) with the straight-coordinate
    samples and the segments.
    """
    segments, vb, inside = sway_segments(fs, com_height, sway_width, sole=sole)
    pos, vel, acc, zmp = sample_segments(segments, fs.t)
    cog_xy, heading = fs.path.to_world(pos[:, 0], pos[:, 1])
    zmp_xy, _ = fs.path.to_world(zmp[:, 0], zmp[:, 1])
    cog = np.column_stack([cog_xy, np.full(fs.n, com_height)])
    return SwayTrajectory(
        t=fs.t, segments=segments, A=single_mass_constant(com_height), com_height=float(com_height),
        step_length=fs.step_length, sway_width=float(sway_width), cog_uy=pos, cog_uy_vel=vel,
        cog_uy_acc=acc, zmp_uy=zmp, cog=cog, zmp=zmp_xy, heading=heading, periodic_speed=vb,
        zmp_in_soles=inside,
    )


def natural_sway_width(*, com_height: float, step_period: float, double_support_ratio: float, tread: float) -> float:
    """The sway width [m] for which steady walking keeps the ZMP nearest the sole centres in single support.

    The steady window's solution (Eqs. 4–6) is affine in the sway width W, so the
    single-support ZMP offsets (sampled at the Gauss points) are
    ``d(W) = d0 + W d1``; the least-squares W is returned (clipped to
    [0, tread]).  ``com_height`` [m], ``step_period`` [s], ``tread`` [m].
    """
    A = single_mass_constant(com_height)
    t_ss = (1.0 - double_support_ratio) * step_period
    fs = plan_footsteps(n_steps=START_WINDOWS + STOP_WINDOWS + 1, step_length=1.0, step_period=step_period,
                        double_support_ratio=double_support_ratio, tread=tread, dt=t_ss / 8)
    k = START_WINDOWS

    def offsets(W: float) -> np.ndarray:
        """The single-support ZMP offsets from the sole centres (in units of s) of the steady window for width W."""
        vb = periodic_speed(A, step_period, tread, W)
        segs, _ = solve_block(fs, [k], A, W, vb, start=periodic_state(fs, k, W, vb),
                              end=periodic_state(fs, k + 1, W, vb), end_tangential=True)
        out = []
        for s in segs:
            if s.phase != "single":
                continue
            taus = 0.5 * s.duration * (GAUSS_X + 1.0)
            centre = 0.0 if s.t0 + 1e-12 < 0.5 * (segs[0].t0 + segs[-1].t0 + segs[-1].duration) else 1.0
            out.append(s.s(taus) - centre)
        return np.concatenate(out)

    d0 = offsets(0.0)
    d1 = (offsets(tread) - d0) / tread
    W = -float(d0 @ d1) / float(d1 @ d1)
    return float(np.clip(W, 0.0, tread))


def sole_keeping_period(periods: np.ndarray, *, com_height: float, step_length: float, double_support_ratio: float,
                        tread: float, sole: tuple[float, float], n_steps: int, margin: float,
                        dt: float = 0.01) -> float | None:
    """The first of ``periods`` [s] whose walk keeps the reference ZMP ``margin`` [m] inside the soles.

    Each candidate walk (``n_steps`` of ``step_length`` [m], the robot's ``tread``
    and ``sole`` (length, width) [m], COG at ``com_height`` [m]) is swayed by its
    :func:`natural_sway_width`; the first whose sway compensation trajectory
    keeps the ZMP inside the support polygon with ``margin`` to spare is returned,
    ``None`` if none does.  Short periods ask a tall robot with narrow soles for
    more lateral ZMP travel at the start and the stop than its soles give
    (Eqs. 1–6 fix the normal COG motion to each ZMP line).
    """
    for period in np.asarray(periods, float):
        width = natural_sway_width(com_height=com_height, step_period=float(period),
                                   double_support_ratio=double_support_ratio, tread=tread)
        fs = plan_footsteps(n_steps=n_steps, step_length=step_length, step_period=float(period),
                            double_support_ratio=double_support_ratio, tread=tread, dt=dt)
        tr = sway_compensation(fs, com_height=com_height, sway_width=width, sole=sole)
        if tr.zmp_in_soles and support_margin(tr.zmp, fs.feet, fs.support, *sole).min() >= margin:
            return float(period)
    return None
