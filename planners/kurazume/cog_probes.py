"""ΔP_min of the straight-legged walk (Kurazume Sec. IV, Fig. 6): the COG move on a small circle that best
stretches the knee.

Where the knees are bent, the candidate COG moves are
``probe_radius (cos φ t̂, sin φ ẑ)``, φ = 2πj/PROBES, in the vertical plane
of the walking direction t̂ (Fig. 6), and the zero move (so that the search
stops at the optimum, docs/planner-math.md §A4).  The index minimised is KSI
(Eq. 17, with the reference ZMP) or KTI (Eq. 18) of the support leg solved
again for the moved waist; a candidate that leaves the leg short of its sole
is never chosen.  A leg solved by the numeric IK gets ``PROBE_MAX_ITER``
steps from a warm start: a reachable sole takes fewer, an unreachable one,
the knee held straight, would creep on for dozens.  Lengths in metres.
"""
from __future__ import annotations

import numpy as np

from gait_designer.planners.common.footsteps import SIDES
from gait_designer.planners.kurazume.convergent import WalkState
from gait_designer.robots import Robot
from gait_designer.robots.ik import leg_geometry, leg_ik
from gait_designer.robots.indices import knee_stretch_index, knee_torque_index
from gait_designer.robots.rotations import yaw_matrix

PROBES = 8                # [count] candidate directions on the circle of Fig. 6
PROBE_MAX_ITER = 16       # [count] solver steps for a moved leg (numeric IK); one still moving then is short
SHORT = 1e-9              # [m] a moved leg farther than this from its sole is short


def candidate_index(robot: Robot, state: WalkState, feet: dict[str, np.ndarray], zmp_ref: np.ndarray,
                    moves: list[np.ndarray], leg: np.ndarray, mask: np.ndarray, *, index: str,
                    dt: float, memo: dict | None = None, reach_limited: bool = True) -> np.ndarray:
    """The ``index`` ("ksi", Eq. 17, or "kti", Eq. 18) of the support leg with the COG and waist moved by each
    of ``moves``.

    ``moves``: M arrays (N,3) [m]; returns (M, N).  The support leg ``leg
    (N,)`` is solved again for the moved waist (``robots.ik.leg_ik``, started
    from the current joints, all moves in one batch); frames outside ``mask``
    and (with ``reach_limited``) frames where the leg then falls short of its sole target get +inf;
    without it a short leg is judged stretched, as Eq. 21 sets it.
    KSI is evaluated on the masked frames only; KTI needs each moved
    trajectory whole (it differentiates it).

    ``memo``: a dict kept by the caller over the iterations of one walk, with
    the same ``moves``.  A numerically solved leg then starts each moved
    frame from the current joints plus the joint change the same move needed
    last time (where the leg reached its sole then): the joints' response to
    a small move hardly changes from one iteration to the next, so the
    solver starts close to the answer.
    """
    n = state.base.shape[0]
    m = len(moves)
    out = np.full((m, n), np.inf)
    for side in SIDES:
        sel = mask & (leg == side)
        if not sel.any():
            continue
        rows = np.flatnonzero(sel) if index == "ksi" else np.arange(n)
        v = _moved_leg_index(robot, side, state, feet[side], zmp_ref, moves, rows, index=index, dt=dt, memo=memo,
                             reach_limited=reach_limited)
        k = rows.size
        keep = sel[rows]
        for j in range(m):
            out[j, rows[keep]] = v[j * k:(j + 1) * k][keep]
    return out


def _moved_leg_index(robot: Robot, side: str, state: WalkState, sole: np.ndarray, zmp_ref: np.ndarray,
                     moves: list[np.ndarray], rows: np.ndarray, *, index: str, dt: float,
                     memo: dict | None, reach_limited: bool = True) -> np.ndarray:
    """The index of leg ``side`` at frames ``rows`` (k,) for every move, candidate-major (M·k,); +inf where short
    (when ``reach_limited``)."""
    n, m = state.base.shape[0], len(moves)
    k = rows.size
    idx = np.tile(rows, m)                                   # candidate j: entries j k … (j+1) k − 1
    mv = np.concatenate([moves[j][rows] for j in range(m)])
    base = state.base[idx]                                  # (indexing with idx copies)
    base[:, :3] += mv
    q = state.q[idx]
    short = state.shortfall.get(side, np.zeros(n))[idx]
    moved = np.any(mv != 0.0, axis=1)
    if moved.any():
        _solve_moved_leg(robot, side, base, q, short, moved, sole, idx, n, m, index=index, memo=memo)
    if index == "kti":
        v = np.concatenate([knee_torque_index(robot, side, base[j * k:(j + 1) * k], q[j * k:(j + 1) * k], dt)
                            for j in range(m)])
    else:
        v = knee_stretch_index(robot, side, base, q, zmp_ref[idx], state.com[idx] + mv)
    return np.where(moved & (short > SHORT), np.inf, v) if reach_limited else v


def _solve_moved_leg(robot: Robot, side: str, base: np.ndarray, q: np.ndarray, short: np.ndarray, moved: np.ndarray,
                     sole: np.ndarray, idx: np.ndarray, n: int, m: int, *, index: str, memo: dict | None) -> None:
    """Solve leg ``side`` again where the waist ``base`` moved: its joints into ``q``, its shortfall into ``short``.

    The batch holds ``m`` candidates of ``idx.size // m`` frames each (frame
    numbers ``idx`` of a walk of ``n``); ``sole`` (n,4) the leg's sole
    target.  With ``memo`` a numerically solved leg starts from the joint
    change of the last call (see :func:`candidate_index`) and leaves this one's.
    """
    geo = leg_geometry(robot, side)
    cols = list(geo.columns)
    k = idx.size // m
    # started from the current joints: the move is small, so the numeric solver needs a few steps only
    start = q[np.ix_(moved, cols)]
    key = (side, index, m)
    kept = memo is not None and not geo.analytic
    change = memo.get(key) if kept else None
    if change is not None and change.shape == (m, n, len(cols)):
        flat = change.reshape(m * n, len(cols))[(np.repeat(np.arange(m), k) * n + idx)[moved]]
        start = np.where(np.isfinite(flat), start + np.nan_to_num(flat), start)
    sol = leg_ik(robot, side, base[moved], sole[idx[moved], :3], yaw_matrix(sole[idx[moved], 3]),
                 q_init=start, max_iter=PROBE_MAX_ITER)
    if kept:
        change = np.full((m, n, len(cols)), np.nan)
        reached = sol.shortfall <= 0.0
        entry = np.flatnonzero(moved)[reached]
        change[entry // k, idx[entry]] = (sol.q - q[np.ix_(moved, cols)])[reached]
        memo[key] = change
    q[np.ix_(moved, cols)] = sol.q
    short[moved] = sol.shortfall


def probe_moves(robot: Robot, state: WalkState, feet: dict[str, np.ndarray], zmp_ref: np.ndarray, heading: np.ndarray,
                leg: np.ndarray, mask: np.ndarray, *, radius: float, index: str, dt: float,
                method: str = "circle", memo: dict | None = None, reach_limited: bool = True) -> np.ndarray:
    """ΔP_min (N,3) [m]: the best move of the COG on the circle of Fig. 6, or none, where ``mask``.

    Candidates ``radius (cos φ t̂, sin φ ẑ)`` with t̂ the walking direction
    ``heading (N,)`` [rad] and φ = 2πj/PROBES, and the zero move.  ``method``:

    * ``"circle"`` (the paper's search): the support leg is solved again for
      every candidate and the index compared (:func:`candidate_index`);
    * ``"linear"``: the index is evaluated at the current COG and two probes
      (``+radius t̂``, ``+radius ẑ``); its gradient picks the candidate — the
      same choice as the circle while the index is smooth over the circle,
      at a third of the cost.  A probe that leaves the leg short rules out
      the candidates in its half-plane.

    Unreachable candidates are never chosen while ``reach_limited``; without it they count as the stretched
    leg of Eq. 21.  ``memo``: see :func:`candidate_index`.
    """
    n = state.base.shape[0]
    out = np.zeros((n, 3))
    if not mask.any():
        return out
    tdir = np.column_stack([np.cos(heading), np.sin(heading), np.zeros(n)])
    zdir = np.broadcast_to(np.array([0.0, 0.0, 1.0]), (n, 3))
    phis = 2 * np.pi * np.arange(PROBES) / PROBES
    cos = np.array([np.cos(p) for p in phis])     # one by one, as the candidates' own scalars
    sin = np.array([np.sin(p) for p in phis])
    evaluate = lambda moves: candidate_index(robot, state, feet, zmp_ref, [np.zeros((n, 3))] + moves, leg, mask,  # noqa: E731
                                             index=index, dt=dt, memo=memo, reach_limited=reach_limited)
    if method == "circle":
        values = evaluate([radius * (c * tdir + sn * zdir) for c, sn in zip(cos, sin)])
    elif method == "linear":
        values = _linear_values(evaluate([radius * tdir, radius * np.asarray(zdir)]), cos, sin)
    else:
        raise ValueError("method must be 'circle' or 'linear'")
    values = np.where(np.isfinite(values), values, np.inf)
    choice = np.argmin(values, axis=0)            # ties keep "stay" (row 0)
    sel = mask & (choice > 0) & np.isfinite(values[choice, np.arange(n)])
    j = choice[sel] - 1
    out[sel] = radius * (cos[j, None] * tdir[sel] + sin[j, None] * zdir[sel])
    return out


def _linear_values(probed: np.ndarray, cos: np.ndarray, sin: np.ndarray) -> np.ndarray:
    """The index (1 + PROBES, N) of staying and of every candidate, linear in the two probes ``probed`` (3, N).

    ``probed`` holds the index of staying and of the moves along t̂ and ẑ; a
    probe that is +inf (the leg short) rules out the candidates on its side.
    """
    stay, vt, vz = probed
    live = np.isfinite(stay)
    ok_t, ok_z = np.isfinite(vt), np.isfinite(vz)
    base_v = np.where(live, stay, 0.0)
    gt = np.where(ok_t & live, np.where(ok_t, vt, 0.0) - base_v, 0.0)
    gz = np.where(ok_z & live, np.where(ok_z, vz, 0.0) - base_v, 0.0)
    c, sn = cos[:, None], sin[:, None]                       # all candidates × frames at once
    v = stay + c * gt + sn * gz
    v = np.where((sn > 1e-9) & ~ok_z, np.inf, v)
    v = np.where((c > 1e-9) & ~ok_t, np.inf, v)
    return np.concatenate([stay[None], v])
