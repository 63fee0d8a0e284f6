"""Numeric leg IK (damped least squares) and the per-leg solve: analytic where the leg has the form.

Any leg (5 joints, offset axes, other layouts) is solved by damped least
squares (Levenberg–Marquardt with the error-dependent damping of Sugihara
2011) on the sole frame's Jacobian, all frames in one batch; the knee is
kept on its flexion side, so an unreachable target gives the stretched knee
(Kurazume Eq. 21).  :func:`solve_leg` picks the analytic solver
(``.leg_analytic``) for the legs :func:`.leg_geometry.leg_geometry` marks
analytic.  Frames on the last axis.
"""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from gait_designer.robots._kernels import compiled
from gait_designer.robots._kernels import stacked as bt
from gait_designer.robots._kernels.forward import frames_from_joints, joint_poses, world_axis
from gait_designer.robots._kernels.leg_analytic import solve_analytic, wrap_angle
from gait_designer.robots._kernels.leg_geometry import LegGeometry, leg_geometry
from gait_designer.robots._kernels.tree import PRISMATIC, KinematicTree
from gait_designer.robots.rotations import rotation_log

if TYPE_CHECKING:
    from gait_designer.robots.model import Robot

_SHORTFALL_FLOOR = 1e-10   # [m] residuals below this count as reached


def orientation_error(R_t: np.ndarray, R_s: np.ndarray) -> np.ndarray:
    """Rotation vectors ``(3, n)`` of ``R_t R_sᵀ`` (world axes) for stacks ``(3, 3, n)``."""
    E = np.einsum("ikn,jkn->ijn", R_t, R_s)
    vee = 0.5 * np.stack([E[2, 1] - E[1, 2], E[0, 2] - E[2, 0], E[1, 0] - E[0, 1]])
    s = bt.norm(vee)
    c = 0.5 * (E[0, 0] + E[1, 1] + E[2, 2] - 1.0)
    angle = np.arctan2(s, c)
    out = vee * np.where(s > 1e-12, angle / np.where(s > 1e-12, s, 1.0), 1.0)
    far = c < -0.9                       # near a half turn the axis is better read from the quaternion
    if np.any(far):
        out[:, far] = rotation_log(np.moveaxis(E[:, :, far], -1, 0)).T
    return out


def numeric_start(geo: LegGeometry, tree: KinematicTree, base_R: np.ndarray, base_p: np.ndarray, qT: np.ndarray,
                  R_t: np.ndarray, p_t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Start for the numeric solver ``(n, N)``: the knee from the cosine rule (Eq. 20) on the hip–ankle
    distance (at least 0.5 rad of bend), the other leg joints at zero; and that distance ``(N,)`` [m]."""
    n = p_t.shape[1]
    R, p = joint_poses(tree, base_R, base_p, qT, tree.closure([geo.root_id]))
    Rr, pr = R[geo.root_id], p[geo.root_id]
    hip = np.einsum("ikn,k->in", Rr, geo.hip) + pr
    ankle = p_t + np.einsum("ikn,k->in", R_t, geo.sole_R0.T @ (geo.ankle - geo.sole_p0))
    delta2 = bt.dot(ankle - hip, ankle - hip)
    lu, lv, ax = geo.shank, geo.thigh, geo.knee_axial
    cos_b = np.clip((lu * lu + lv * lv + ax * ax - delta2) / (2 * lu * lv), -1.0, 1.0)
    bend = np.clip(np.pi - np.arccos(cos_b), 0.5, 2.5)  # never start near the stretched singularity
    q0 = np.zeros((len(geo.columns), n))
    q0[geo.knee_index] = geo.knee_straight + geo.flexion_sign * bend
    return q0, np.sqrt(delta2)


def solve_numeric(geo: LegGeometry, tree: KinematicTree, base_R: np.ndarray, base_p: np.ndarray,
                  qT: np.ndarray, R_t: np.ndarray, p_t: np.ndarray, q0: np.ndarray,
                  max_iter: int = 80) -> tuple[np.ndarray, np.ndarray]:
    """Damped least squares on the world-frame sole Jacobian; ``q0 (n, N)`` start; returns ``q (n, N)``, shortfall.

    Levenberg–Marquardt with the damping E + λ (E = half the squared weighted
    error, Sugihara 2011), which converges quadratically near a solution and
    stays stable at the stretched singularity.  Frames stop iterating once
    their step falls below 1e-13 rad.
    """
    n_frames = p_t.shape[1]
    cols = list(geo.columns)
    nj = len(cols)
    q = q0.copy()
    ki = geo.knee_index
    wgt = max(geo.length, 1e-3)                     # 1 rad of orientation error weighs like this many metres
    lam = 1e-9 * wgt * wgt
    fid = np.array([geo.sole_frame_id])
    active = np.arange(n_frames)
    err_p = np.zeros((3, n_frames))
    eye = np.eye(nj)
    sub = (base_R, base_p, qT.copy(), R_t, p_t)
    for _ in range(max_iter):
        if active.size == 0:
            break
        bR, bp, qa, Rt, pt = sub
        qa[cols] = q if active.size == n_frames else q[:, active]
        R, p = joint_poses(tree, bR, bp, qa, geo.chain_ids)
        Rs, ps = frames_from_joints(tree, R, p, fid)
        Rs, ps = Rs[0], ps[0]
        ep = pt - ps
        er = orientation_error(Rt, Rs)
        err_p[:, active] = ep
        e = np.concatenate([ep, er * wgt])                           # (6, n)
        jac = np.empty((active.size, 6, nj))
        for k, j in enumerate(geo.joint_ids):
            z = world_axis(tree, R, j)
            if tree.kinds[j] == PRISMATIC:
                jac[:, :3, k] = z.T
                jac[:, 3:, k] = 0.0
            else:
                jac[:, :3, k] = bt.cross(z, ps - p[j]).T
                jac[:, 3:, k] = z.T * wgt
        E = 0.5 * bt.dot(e[:3], e[:3]) + 0.5 * bt.dot(e[3:], e[3:])
        Hm = np.matmul(jac.transpose(0, 2, 1), jac)
        Hm += (E + lam)[:, None, None] * eye
        g = np.matmul(jac.transpose(0, 2, 1), e.T[:, :, None])
        step = np.linalg.solve(Hm, g)[..., 0].T                         # (nj, n)
        old = q[:, active]
        new = old + step
        flex = geo.flexion_sign * (new[ki] - geo.knee_straight)
        new[ki] = np.where(flex < 0, geo.knee_straight, new[ki])
        moved = np.abs(new - old).max(axis=0)
        q[:, active] = new
        done = (moved < 1e-13) | (np.sqrt(2 * E) < 1e-14 * wgt)
        if np.any(done):
            keep = ~done
            active = active[keep]
            sub = (bR[:, :, keep], bp[:, keep], qa[:, keep], Rt[:, :, keep], pt[:, keep])
    if active.size:  # final residual of the frames still moving
        qa = qT[:, active].copy()
        qa[cols] = q[:, active]
        R, p = joint_poses(tree, base_R[:, :, active], base_p[:, active], qa, geo.chain_ids)
        _, ps = frames_from_joints(tree, R, p, fid)
        err_p[:, active] = p_t[:, active] - ps[0]
    res = bt.norm(err_p)
    short = np.where(res > _SHORTFALL_FLOOR, res, 0.0)
    # out of reach the knee creeps towards straight; at the stretched singularity a knee change of
    # 1e-6 rad moves the sole by less than 1e-7 m, so report the straight knee exactly (Eq. 21)
    near = (short > 0) & (geo.flexion_sign * (q[ki] - geo.knee_straight) < 1e-6)
    q[ki] = np.where(near, geo.knee_straight, q[ki])
    return wrap_angle(q), short


def _solve_compiled(geo: LegGeometry, Rr: np.ndarray, pr: np.ndarray, R_t: np.ndarray,
                    p_t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`.leg_analytic.solve_analytic` of the targets in the root's frame, compiled (:mod:`.compiled_leg`)."""
    from gait_designer.robots._kernels import compiled_leg

    n = p_t.shape[1]
    q, short = np.empty((6, n)), np.empty(n)
    compiled_leg.solve(*compiled_leg.leg_constants(geo), *(np.ascontiguousarray(a, dtype=float)
                                                          for a in (Rr, pr, R_t, p_t)), q, short)
    return q, short


def solve_leg(geo: LegGeometry, tree: KinematicTree, base_R: np.ndarray, base_p: np.ndarray,
              qT: np.ndarray, R_t: np.ndarray, p_t: np.ndarray, q_init: np.ndarray | None,
              max_iter: int = 80) -> tuple[np.ndarray, np.ndarray]:
    """IK of one leg: sole targets ``R_t (3, 3, N)``, ``p_t (3, N)`` (world); ``qT (J, N)`` holds the other joints.

    Returns ``q (n, N)`` in the leg's joint order and the shortfall ``(N,)``
    [m].  ``q_init (n, N)`` starts the numeric solver (default: the cosine-rule
    knee), ``max_iter`` bounds its steps.
    """
    if geo.analytic:
        if geo.root_id == 1 and tree.place_identity[1] and not tree.place_p[1].any():
            Rr, pr = base_R, base_p
        else:
            R, p = joint_poses(tree, base_R, base_p, qT, tree.closure([geo.root_id]))
            Rr, pr = R[geo.root_id], p[geo.root_id]
        if compiled.enabled():
            return _solve_compiled(geo, Rr, pr, R_t, p_t)
        R_loc = bt.mtm(Rr, R_t)
        p_loc = bt.mtv(Rr, p_t - pr)
        return solve_analytic(geo, R_loc, p_loc)
    q0, delta = numeric_start(geo, tree, base_R, base_p, qT, R_t, p_t)
    q, short = solve_numeric(geo, tree, base_R, base_p, qT, R_t, p_t, q0 if q_init is None else q_init, max_iter)
    # a frame left short although its hip-ankle distance is within reach may have stalled on the way:
    # solve it again from a deeply bent knee and keep the better answer
    retry = np.flatnonzero((short > 0) & (delta < geo.reach_max) & (delta > geo.reach_min))
    if retry.size:
        start = np.zeros((len(geo.columns), retry.size))
        start[geo.knee_index] = geo.knee_straight + geo.flexion_sign * 1.5
        q2, s2 = solve_numeric(geo, tree, base_R[:, :, retry], base_p[:, retry], qT[:, retry],
                               R_t[:, :, retry], p_t[:, retry], start, max_iter)
        better = s2 < short[retry] - 1e-12
        q[:, retry[better]] = q2[:, better]
        short[retry[better]] = s2[better]
    return q, short


def solve_legs(robot: Robot, tree: KinematicTree, base_R: np.ndarray, base_p: np.ndarray, rest: np.ndarray,
               targets: dict[str, tuple[np.ndarray, np.ndarray]],
               q_init: np.ndarray | None = None) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Joint values ``(J, N)`` with each leg of ``targets`` (side: ``(R_t, p_t)``) solved by :func:`solve_leg`
    and the other joints at ``rest (J,)``; and the shortfall ``(N,)`` of each leg.  ``q_init (J, N)`` starts
    the numeric solver."""
    n = base_p.shape[1]
    qT = np.array(np.broadcast_to(rest[:, None], (rest.size, n)))
    short = {}
    for side, (R_t, p_t) in targets.items():
        geo = leg_geometry(robot, side)
        q0 = None if q_init is None else q_init[list(geo.columns)]
        q, s = solve_leg(geo, tree, base_R, base_p, qT, R_t, p_t, q0)
        qT[list(geo.columns)] = q
        short[side] = s
    return qT, short

