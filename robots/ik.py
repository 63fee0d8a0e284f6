"""Inverse kinematics of the legs, of the whole body and of the centre of mass.

Leg IK (:func:`leg_ik`) puts a sole frame at a target pose, for all frames
at once.  Two solvers, chosen per leg automatically (:func:`leg_geometry`):

* **analytic**, for 6-joint legs whose first three axes meet in one point
  (the hip centre H) and whose last two axes meet in one point (the ankle
  centre A).  With the product-of-exponentials form of the leg,
  ``M_sole(q) = e^{ξ1 q1} ... e^{ξ6 q6} M_sole(0)`` (axes and points read
  from the pinocchio joint placements at the zero pose), the knee angle
  follows from the hip–ankle distance (the cosine rule, Kurazume Eq. 20, in
  its general form with the thigh and shank measured from the knee axis),
  the ankle pair from the direction of the hip seen from the foot, and the
  hip triple from the remaining rotation.  When the hip–ankle distance
  exceeds the stretched leg, the knee is set straight (Eq. 21, q_knee = 0)
  and the leg points at the target; the distance still missing is reported
  as the shortfall.  Angles are never NaN.
* **numeric**, for any other leg (5 joints, offset axes, other layouts):
  damped least squares (Levenberg–Marquardt with the error-dependent damping
  of Sugihara 2011) on the sole frame's Jacobian, all frames in one batch.
  The knee is kept on its flexion side, so an unreachable target gives the
  stretched knee too.

The analytic solver is checked against forward kinematics on random
configurations when a leg is first used; a leg that fails the check takes
the numeric path.

Units: positions [m], angles [rad].  ``base (N, 7)`` = x y z qw qx qy qz.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np

from . import _batch as bt
from .errors import KinematicsError
from .kinematics import (
    KinematicTree, check_inputs, com_last, fk_last, frames_from_joints_last, kinematic_tree, quat_matrix_last,
    world_axes_last,
)
from .rotations import matrix_to_quat, rotation_log, yaw_matrix

_TOL_INTERSECT = 1e-9      # [m] axes closer than this meet
_TOL_ROUNDTRIP = 1e-10     # [m] self-check of the analytic solver
_SHORTFALL_FLOOR = 1e-10   # [m] residuals below this count as reached


@dataclass(frozen=True)
class LegIK:
    """Result of :func:`leg_ik`.

    ``q (N, n)``: leg joint angles [rad] in ``leg.joints`` order (hip to ankle);
    ``shortfall (N,)``: how far [m] the target lies beyond the leg's reach,
    0 where it is reached.
    """

    q: np.ndarray
    shortfall: np.ndarray


@dataclass(frozen=True, eq=False)
class LegGeometry:
    """A leg read from the model at the zero pose, in the frame of the leg's root body.

    ``root_id`` is the pinocchio joint carrying the leg (the waist, usually);
    ``joint_ids`` the leg joints; ``axes``, ``points`` (n, 3) their axes and
    origins; ``sole_R0``, ``sole_p0`` the sole frame; ``hip`` the hip centre
    (the meeting point of the hip axes, or the point nearest to them);
    ``ankle`` the ankle centre; ``thigh`` / ``shank`` the distances [m] of
    hip and ankle centres from the knee axis; ``length`` the stretched leg
    length [m], hip centre to sole; ``knee_straight`` the knee angle [rad]
    of the stretched leg (0 for a leg that is straight at the zero pose);
    ``flexion_sign`` +1 when bending the knee increases its angle.
    """

    side: str
    root_id: int
    joint_ids: tuple[int, ...]
    columns: tuple[int, ...]
    sole_frame_id: int
    chain_ids: tuple[int, ...]
    knee_index: int
    axes: np.ndarray
    points: np.ndarray
    sole_R0: np.ndarray
    sole_p0: np.ndarray
    hip: np.ndarray
    ankle: np.ndarray
    thigh: float
    shank: float
    length: float
    reach_min: float
    reach_max: float
    knee_straight: float
    flexion_sign: float
    analytic: bool


# ============================================================================ geometry

def _leg_of(robot: Any, side: str):
    legs = getattr(robot, "legs", None)
    if not isinstance(legs, Mapping) or side not in legs:
        raise KinematicsError(f"unknown leg '{side}': use 'left' or 'right'")
    return legs[side]


_GEOMETRY: dict[tuple, LegGeometry] = {}


def leg_geometry(robot: Any, side: str) -> LegGeometry:
    """The :class:`LegGeometry` of one leg (cached per model and leg)."""
    leg = _leg_of(robot, side)
    key = (id(robot.model), side, tuple(leg.joints), int(leg.frame_id))
    geo = _GEOMETRY.get(key)
    if geo is None:
        tree = kinematic_tree(robot)
        geo = _build_geometry(tree, side, leg)
        if len(_GEOMETRY) > 256:
            _GEOMETRY.clear()
        _GEOMETRY[key] = geo
    return geo


def _chain_from_root(tree: KinematicTree, root: int, j: int) -> list[int]:
    out = []
    while j != root:
        if j <= 0:
            raise KinematicsError("the leg joints do not descend from one root body")
        out.append(j)
        j = tree.parents[j]
    return out[::-1]


def _nearest_point(points: np.ndarray, axes: np.ndarray) -> tuple[np.ndarray, float]:
    """Point nearest (least squares) to the lines ``points[i] + t axes[i]`` and its largest distance to them."""
    a = np.zeros((3, 3))
    b = np.zeros(3)
    for r, w in zip(points, axes):
        proj = np.eye(3) - np.outer(w, w)
        a += proj
        b += proj @ r
    x = np.linalg.lstsq(a, b, rcond=None)[0]
    dist = max(float(np.linalg.norm((np.eye(3) - np.outer(w, w)) @ (x - r))) for r, w in zip(points, axes))
    return x, dist


def _build_geometry(tree: KinematicTree, side: str, leg) -> LegGeometry:
    model = tree.model
    ids = [int(model.getJointId(name)) for name in leg.joints]
    for name, j in zip(leg.joints, ids):
        if tree.kinds[j] not in ("revolute", "prismatic"):
            raise KinematicsError(f"leg joint '{name}' is not a revolute or prismatic joint")
    root = tree.parents[ids[0]]
    sole_parent = int(tree.frame_parent[leg.frame_id])
    chain = _chain_from_root(tree, root, sole_parent)  # raises when the sole is not below the root
    if any(j not in chain for j in ids):
        raise KinematicsError(f"the {side} leg joints must lie on the chain from the hip to the sole frame "
                              f"'{leg.sole_frame}'; list them hip to ankle")
    # zero-pose transforms of the chain, in the root frame
    Rk, pk = np.eye(3), np.zeros(3)
    pose = {}
    for j in chain:
        pk = pk + Rk @ tree.place_p[j]
        Rk = Rk @ tree.place_R[j]
        pose[j] = (Rk.copy(), pk.copy())
    axes = np.array([pose[j][0] @ tree.axis[j] for j in ids])
    points = np.array([pose[j][1] for j in ids])
    Rs, ps = pose[sole_parent]
    sole_R0 = Rs @ tree.frame_R[leg.frame_id]
    sole_p0 = ps + Rs @ tree.frame_p[leg.frame_id]
    n = len(ids)
    ki = n - 3
    hip, hip_gap = _nearest_point(points[:ki], axes[:ki])
    ankle, ankle_gap = _nearest_point(points[ki + 1:], axes[ki + 1:])
    w4, r4 = axes[ki], points[ki]
    u = ankle - r4
    v = hip - r4
    up, vp = u - w4 * (w4 @ u), v - w4 * (w4 @ v)
    shank, thigh = float(np.linalg.norm(up)), float(np.linalg.norm(vp))
    axial = float(w4 @ (u - v))
    theta0 = float(np.arctan2(w4 @ np.cross(up, vp), up @ vp))
    straight = float(np.angle(np.exp(1j * (theta0 - np.pi))))
    if abs(straight) < 1e-9:
        straight = 0.0
    a_star = _rot_const(w4, straight, u) + r4
    back = float(np.cross(w4, a_star - r4)[0])
    jk = ids[ki]
    lo = float(model.lowerPositionLimit[7 + tree.columns[jk]])
    hi = float(model.upperPositionLimit[7 + tree.columns[jk]])
    if abs(back) > 1e-9:
        flex = 1.0 if back < 0 else -1.0
    else:
        flex = 1.0 if (hi - straight) >= (straight - lo) else -1.0
    length = float(np.linalg.norm(hip - sole_p0))
    reach_max = float(np.hypot(axial, thigh + shank))
    reach_min = float(np.hypot(axial, thigh - shank))
    analytic = (
        n == 6 and chain == ids and all(tree.kinds[j] == "revolute" for j in ids)
        and hip_gap < _TOL_INTERSECT and ankle_gap < _TOL_INTERSECT
        and np.linalg.norm(np.cross(axes[0], axes[1])) > 1e-6 and np.linalg.norm(np.cross(axes[4], axes[5])) > 1e-6
        and shank > 1e-6 and thigh > 1e-6
    )
    geo = LegGeometry(
        side=side, root_id=root, joint_ids=tuple(ids), columns=tuple(tree.columns[j] for j in ids),
        sole_frame_id=int(leg.frame_id), chain_ids=tree.closure([sole_parent]), knee_index=ki, axes=axes,
        points=points, sole_R0=sole_R0, sole_p0=sole_p0, hip=hip, ankle=ankle, thigh=thigh, shank=shank,
        length=length, reach_min=reach_min, reach_max=reach_max, knee_straight=straight, flexion_sign=flex,
        analytic=bool(analytic),
    )
    if geo.analytic and not _analytic_self_check(geo):
        geo = LegGeometry(**{**geo.__dict__, "analytic": False})
    return geo


def _analytic_self_check(geo: LegGeometry) -> bool:
    """Analytic IK of forward kinematics of random leg configurations returns the same sole pose."""
    rng = np.random.default_rng(12345)
    n = 24
    q = rng.uniform(-0.6, 0.6, size=(6, n))
    q[geo.knee_index] = geo.knee_straight + geo.flexion_sign * rng.uniform(0.1, 1.5, size=n)
    R, p = _poe_fk(geo, q)
    q2, short = _solve_analytic(geo, R, p)
    R2, p2 = _poe_fk(geo, q2)
    err = max(np.abs(p2 - p).max(), geo.length * np.abs(R2 - R).max())
    return bool(np.all(np.isfinite(q2)) and err < _TOL_ROUNDTRIP and short.max() < _TOL_ROUNDTRIP)


def _poe_fk(geo: LegGeometry, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Sole pose in the root frame ``(3, 3, N)``, ``(3, N)`` by the product of exponentials."""
    n = q.shape[1]
    R = np.broadcast_to(np.eye(3)[:, :, None], (3, 3, n)).copy()
    p = np.zeros((3, n))
    for k in range(q.shape[0]):
        Rk = bt.rodrigues(geo.axes[k], q[k])
        pk = geo.points[k][:, None] - bt.mv(Rk, np.broadcast_to(geo.points[k][:, None], (3, n)))
        p = p + bt.mv(R, pk)
        R = bt.mm(R, Rk)
    return bt.mconst(R, geo.sole_R0), p + bt.mv(R, np.broadcast_to(geo.sole_p0[:, None], (3, n)))


# ============================================================================ analytic solver

def _rot_const(w: np.ndarray, angle: float, x: np.ndarray) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return x * c + np.cross(w, x) * s + w * (w @ x) * (1 - c)


def _rot(w: np.ndarray, angle: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Rotate vectors ``x (..., 3, N)`` about constant unit axis ``w (3,)`` by ``angle (N,)``."""
    c, s = np.cos(angle), np.sin(angle)
    wc = w[:, None]
    wx = np.stack([w[1] * x[..., 2, :] - w[2] * x[..., 1, :],
                   w[2] * x[..., 0, :] - w[0] * x[..., 2, :],
                   w[0] * x[..., 1, :] - w[1] * x[..., 0, :]], axis=-2)
    wdx = w[0] * x[..., 0, :] + w[1] * x[..., 1, :] + w[2] * x[..., 2, :]
    return x * c + wx * s + wc * (wdx * (1 - c))[..., None, :]


def _sp1(w: np.ndarray, u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Paden–Kahan subproblem 1: the angle about ``w`` that turns ``u`` towards ``v`` (both ``(3, N)``)."""
    wu = w @ u
    wv = w @ v
    num = w[0] * (u[1] * v[2] - u[2] * v[1]) + w[1] * (u[2] * v[0] - u[0] * v[2]) + w[2] * (u[0] * v[1] - u[1] * v[0])
    den = bt.dot(u, v) - wu * wv
    return np.arctan2(num, den)


def _sp2(w1: np.ndarray, w2: np.ndarray, u: np.ndarray, v: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
    """Paden–Kahan subproblem 2 for unit vectors: ``Rot(w1, t1) Rot(w2, t2) u = v``; both branches.

    When no exact solution exists (the vectors cannot be matched), the
    branches coincide at the nearest one.
    """
    c = float(w1 @ w2)
    w12 = np.cross(w1, w2)
    n2 = float(w12 @ w12)
    w2u = w2 @ u
    w1v = w1 @ v
    den = c * c - 1.0
    alpha = (c * w2u - w1v) / den
    beta = (c * w1v - w2u) / den
    g2 = (bt.dot(u, u) - alpha * alpha - beta * beta - 2.0 * alpha * beta * c) / n2
    gamma = np.sqrt(np.maximum(g2, 0.0))
    base = w1[:, None] * alpha + w2[:, None] * beta
    out = []
    for sgn in (1.0, -1.0):
        z = base + w12[:, None] * (sgn * gamma)
        out.append((_sp1(w1, z, v), _sp1(w2, u, z)))
    return out


def _wrap(a: np.ndarray) -> np.ndarray:
    return np.mod(a + np.pi, 2.0 * np.pi) - np.pi


def _perpendicular(w: np.ndarray) -> np.ndarray:
    e = np.eye(3)[int(np.argmin(np.abs(w)))]
    x = np.cross(w, e)
    return x / np.linalg.norm(x)


def _solve_analytic(geo: LegGeometry, R_t: np.ndarray, p_t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Analytic leg IK for sole targets in the root frame (``(3, 3, N)``, ``(3, N)``) -> ``q (6, N)``, shortfall."""
    w, r = geo.axes, geo.points
    H, A = geo.hip, geo.ankle
    # g = M_target * M_sole(0)^-1 = e^{ξ1 q1} ... e^{ξ6 q6}
    R_g = bt.mconst(R_t, geo.sole_R0.T)
    p_g = p_t - bt.mv(R_g, np.broadcast_to(geo.sole_p0[:, None], p_t.shape))
    # knee (subproblem 3): |e^{ξ4 q4} A - H| = |g A - H|
    w4, r4 = w[3], r[3]
    gA = bt.mv(R_g, np.broadcast_to(A[:, None], p_t.shape)) + p_g
    delta = bt.norm(gA - H[:, None])
    u, v = A - r4, H - r4
    axial = float(w4 @ (u - v))
    up, vp = u - w4 * (w4 @ u), v - w4 * (w4 @ v)
    lu, lv = float(np.linalg.norm(up)), float(np.linalg.norm(vp))
    cos_b = (lu * lu + lv * lv - (delta * delta - axial * axial)) / (2.0 * lu * lv)
    beta = np.arccos(np.clip(cos_b, -1.0, 1.0))
    q4 = geo.knee_straight + geo.flexion_sign * (np.pi - beta)
    shortfall = np.maximum(np.maximum(delta - geo.reach_max, geo.reach_min - delta), 0.0)
    # ankle pair (subproblem 2): e^{ξ5 q5} e^{ξ6 q6} (g^-1 H) = e^{-ξ4 q4} H, about the ankle centre
    ph = bt.mtv(R_g, H[:, None] - p_g)
    qh = _rot(w4, -q4, np.broadcast_to((H - r4)[:, None], p_t.shape)) + r4[:, None]
    uu, vv = ph - A[:, None], qh - A[:, None]
    uu = uu / np.maximum(bt.norm(uu), 1e-300)
    vv = vv / np.maximum(bt.norm(vv), 1e-300)
    (a5, a6), (b5, b6) = _sp2(w[4], w[5], uu, vv)
    pick = _wrap(a5) ** 2 + _wrap(a6) ** 2 <= _wrap(b5) ** 2 + _wrap(b6) ** 2
    q5, q6 = np.where(pick, a5, b5), np.where(pick, a6, b6)
    # hip triple: Rot1 Rot2 Rot3 = R_g Rot6^T Rot5^T Rot4^T
    perp = _perpendicular(w[2])
    probe = np.broadcast_to(np.stack([w[2], perp])[:, :, None], (2, 3, p_t.shape[1]))
    x = _rot(w[5], -q6, _rot(w[4], -q5, _rot(w[3], -q4, probe)))
    x = np.einsum("ijn,kjn->kin", R_g, x)  # R_G applied to (w3, perp)
    best = None
    for q1, q2 in _sp2(w[0], w[1], np.broadcast_to(w[2][:, None], p_t.shape), x[0]):
        m = _rot(w[1], -q2, _rot(w[0], -q1, x[1]))
        q3 = _sp1(w[2], np.broadcast_to(perp[:, None], p_t.shape), m)
        cost = _wrap(q1) ** 2 + _wrap(q2) ** 2 + _wrap(q3) ** 2
        if best is None:
            best = (cost, q1, q2, q3)
        else:
            take = cost < best[0]
            best = (np.where(take, cost, best[0]), np.where(take, q1, best[1]),
                    np.where(take, q2, best[2]), np.where(take, q3, best[3]))
    _, q1, q2, q3 = best
    q = np.stack([q1, q2, q3, q4, q5, q6])
    q = _wrap(q)
    q[3] = q4  # the knee keeps its straight value exactly (no wrapping round-off)
    return q, shortfall


# ============================================================================ numeric solver

def _solve_numeric(geo: LegGeometry, tree: KinematicTree, base_R: np.ndarray, base_p: np.ndarray,
                   qT: np.ndarray, R_t: np.ndarray, p_t: np.ndarray, q0: np.ndarray,
                   max_iter: int = 80) -> tuple[np.ndarray, np.ndarray]:
    """Damped least squares on the world-frame sole Jacobian; ``q0 (n, N)`` start; returns ``q (n, N)``, shortfall."""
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
    for _ in range(max_iter):
        if active.size == 0:
            break
        qa = qT[:, active].copy()
        qa[cols] = q[:, active]
        R, p = fk_last(tree, base_R[:, :, active], base_p[:, active], qa, geo.chain_ids)
        Rs, ps = frames_from_joints_last(tree, R, p, fid)
        Rs, ps = Rs[0], ps[0]
        ep = p_t[:, active] - ps
        Rerr = np.einsum("ikn,jkn->nij", R_t[:, :, active], Rs)
        er = rotation_log(Rerr).T
        err_p[:, active] = ep
        e = np.concatenate([ep, er * wgt])                           # (6, n)
        jac = np.empty((6, nj, active.size))
        for k, j in enumerate(geo.joint_ids):
            z = world_axes_last(tree, R, j)
            if tree.kinds[j] == "prismatic":
                jac[:3, k] = z
                jac[3:, k] = 0.0
            else:
                jac[:3, k] = bt.cross(z, ps - p[j])
                jac[3:, k] = z * wgt
        J = np.moveaxis(jac, -1, 0)                                   # (n, 6, nj)
        E = 0.5 * np.einsum("in,in->n", e, e)
        Hm = np.einsum("nik,nil->nkl", J, J) + (E + lam)[:, None, None] * np.eye(nj)
        g = np.einsum("nik,in->nk", J, e)
        step = np.linalg.solve(Hm, g[..., None])[..., 0].T              # (nj, n)
        new = q[:, active] + step
        flex = geo.flexion_sign * (new[ki] - geo.knee_straight)
        new[ki] = np.where(flex < 0, geo.knee_straight, new[ki])
        moved = np.abs(new - q[:, active]).max(axis=0)
        q[:, active] = new
        done = (moved < 1e-13) | (np.sqrt(2 * E) < 1e-14 * wgt)
        active = active[~done]
    if active.size:  # final residual of the frames still moving
        qa = qT[:, active].copy()
        qa[cols] = q[:, active]
        R, p = fk_last(tree, base_R[:, :, active], base_p[:, active], qa, geo.chain_ids)
        _, ps = frames_from_joints_last(tree, R, p, fid)
        err_p[:, active] = p_t[:, active] - ps[0]
    res = bt.norm(err_p)
    short = np.where(res > _SHORTFALL_FLOOR, res, 0.0)
    # out of reach the knee creeps towards straight; at the stretched singularity a knee change of
    # 1e-6 rad moves the sole by less than 1e-7 m, so report the straight knee exactly (Eq. 21)
    near = (short > 0) & (geo.flexion_sign * (q[ki] - geo.knee_straight) < 1e-6)
    q[ki] = np.where(near, geo.knee_straight, q[ki])
    return _wrap(q), short


# ============================================================================ public API

def _frames(base: np.ndarray) -> int:
    b = np.asarray(base)
    if b.ndim != 2 or b.shape[1] != 7:
        raise KinematicsError(f"base must have shape (N, 7) = x y z qw qx qy qz, got {b.shape}")
    return b.shape[0]


def _rest(tree: KinematicTree, q_rest: np.ndarray | None) -> np.ndarray:
    if q_rest is None:
        return np.zeros(tree.nq_joints)
    r = np.asarray(q_rest, dtype=float)
    if r.shape != (tree.nq_joints,) or not np.all(np.isfinite(r)):
        raise KinematicsError(f"q_rest must be {tree.nq_joints} finite joint angles in robot.joint_names order, got shape {r.shape}")
    return r


def _target(name: str, n: int, pos: np.ndarray, rot: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
    p = np.asarray(pos, dtype=float)
    if p.shape != (n, 3) or not np.all(np.isfinite(p)):
        raise KinematicsError(f"{name} position must be finite with shape ({n}, 3), got {p.shape}")
    if rot is None:
        R = np.broadcast_to(np.eye(3)[:, :, None], (3, 3, n))
    else:
        r = np.asarray(rot, dtype=float)
        if r.shape != (n, 3, 3) or not np.all(np.isfinite(r)):
            raise KinematicsError(f"{name} rotation must be finite with shape ({n}, 3, 3), got {r.shape}")
        R = np.moveaxis(r, 0, -1)
    return np.ascontiguousarray(R), np.ascontiguousarray(p.T)


def _leg_ik_last(robot: Any, geo: LegGeometry, tree: KinematicTree, base_R: np.ndarray, base_p: np.ndarray,
                 qT: np.ndarray, R_t: np.ndarray, p_t: np.ndarray, q_init: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
    """Leg IK with frames last; ``qT (J, N)`` holds the other joints; returns ``q (n, N)``, shortfall ``(N,)``."""
    if geo.analytic:
        if geo.root_id == 1 and tree.place_identity[1] and not tree.place_p[1].any():
            Rr, pr = base_R, base_p
        else:
            R, p = fk_last(tree, base_R, base_p, qT, tree.closure([geo.root_id]))
            Rr, pr = R[geo.root_id], p[geo.root_id]
        R_loc = bt.mtm(Rr, R_t)
        p_loc = bt.mtv(Rr, p_t - pr)
        return _solve_analytic(geo, R_loc, p_loc)
    if q_init is None:
        q0 = np.zeros((len(geo.columns), p_t.shape[1]))
        q0[geo.knee_index] = geo.knee_straight + geo.flexion_sign * 0.5
    else:
        q0 = q_init
    return _solve_numeric(geo, tree, base_R, base_p, qT, R_t, p_t, q0)


def leg_ik(robot: Any, side: str, base: np.ndarray, sole_pos: np.ndarray, sole_rot: np.ndarray | None = None,
           *, q_rest: np.ndarray | None = None, q_init: np.ndarray | None = None) -> LegIK:
    """Joint angles that put the ``side`` sole frame at ``sole_pos (N, 3)`` [m], ``sole_rot (N, 3, 3)``.

    ``sole_rot`` None means a flat sole with yaw 0.  ``base (N, 7)`` is the
    waist pose.  Joints between the waist and the hip (if any) are held at
    ``q_rest (J,)`` (default zeros).  ``q_init (N, n)`` is an optional start
    for the numeric solver (ignored by the analytic one).  Analytic or numeric
    path: see the module docstring; Kurazume Eqs. 20–21 for the knee.
    """
    tree = kinematic_tree(robot)
    geo = leg_geometry(robot, side)
    n = _frames(base)
    rest = _rest(tree, q_rest)
    b, _ = check_inputs(tree, base, np.broadcast_to(rest, (n, rest.size)))
    R_t, p_t = _target(f"{side} sole", n, sole_pos, sole_rot)
    base_R, base_p = quat_matrix_last(b[:, 3:7]), np.ascontiguousarray(b[:, :3].T)
    qT = np.ascontiguousarray(np.broadcast_to(rest[:, None], (rest.size, n)))
    q0 = None
    if q_init is not None:
        q0 = np.asarray(q_init, dtype=float)
        if q0.shape != (n, len(geo.columns)) or not np.all(np.isfinite(q0)):
            raise KinematicsError(f"q_init must be finite with shape ({n}, {len(geo.columns)}), got {q0.shape}")
        q0 = np.ascontiguousarray(q0.T)
    q, short = _leg_ik_last(robot, geo, tree, base_R, base_p, qT, R_t, p_t, q0)
    return LegIK(q=np.ascontiguousarray(q.T), shortfall=short)


def _feet_targets(robot: Any, n: int, feet: Mapping[str, np.ndarray],
                  sole_rot: Mapping[str, np.ndarray] | None) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    if not isinstance(feet, Mapping) or not feet:
        raise KinematicsError("feet must map 'left' and/or 'right' to (N, 4) arrays of x y z yaw")
    out = {}
    for side, arr in feet.items():
        _leg_of(robot, side)
        f = np.asarray(arr, dtype=float)
        if f.shape != (n, 4) or not np.all(np.isfinite(f)):
            raise KinematicsError(f"feet['{side}'] must be finite with shape ({n}, 4) = x y z yaw, got {f.shape}")
        rot = None if sole_rot is None else sole_rot.get(side)
        out[side] = _target(f"{side} sole", n, f[:, :3], yaw_matrix(f[:, 3]) if rot is None else rot)
    return out


def _whole_body_last(robot: Any, tree: KinematicTree, base_R: np.ndarray, base_p: np.ndarray, rest: np.ndarray,
                     targets: dict[str, tuple[np.ndarray, np.ndarray]],
                     q_init: np.ndarray | None = None) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    n = base_p.shape[1]
    qT = np.array(np.broadcast_to(rest[:, None], (rest.size, n)))
    short = {}
    for side, (R_t, p_t) in targets.items():
        geo = leg_geometry(robot, side)
        q0 = None if q_init is None else q_init[list(geo.columns)]
        q, s = _leg_ik_last(robot, geo, tree, base_R, base_p, qT, R_t, p_t, q0)
        qT[list(geo.columns)] = q
        short[side] = s
    return qT, short


def whole_body_ik(robot: Any, base: np.ndarray, feet: Mapping[str, np.ndarray], q_rest: np.ndarray | None = None,
                  sole_rot: Mapping[str, np.ndarray] | None = None) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Joint angles ``q (N, J)`` for a waist trajectory ``base (N, 7)`` and sole targets.

    ``feet[side] (N, 4)`` = sole-centre x y z [m] and yaw [rad]; the sole is
    flat with that yaw unless ``sole_rot[side] (N, 3, 3)`` is given.  Joints
    outside the legs in ``feet`` are held at ``q_rest (J,)`` (default zeros).
    Returns ``q`` and the shortfall ``(N,)`` [m] of each leg.
    """
    tree = kinematic_tree(robot)
    n = _frames(base)
    rest = _rest(tree, q_rest)
    b, _ = check_inputs(tree, base, np.broadcast_to(rest, (n, rest.size)))
    targets = _feet_targets(robot, n, feet, sole_rot)
    qT, short = _whole_body_last(robot, tree, quat_matrix_last(b[:, 3:7]), np.ascontiguousarray(b[:, :3].T), rest, targets)
    return np.ascontiguousarray(qT.T), short


def _mean_yaw(feet: Mapping[str, np.ndarray], n: int) -> np.ndarray:
    s = np.zeros(n)
    c = np.zeros(n)
    for f in feet.values():
        yaw = np.asarray(f, dtype=float)[:, 3]
        s += np.sin(yaw)
        c += np.cos(yaw)
    return np.arctan2(s, c)


def com_ik(robot: Any, com: np.ndarray, feet: Mapping[str, np.ndarray], *, base_rot: np.ndarray | None = None,
           q_rest: np.ndarray | None = None, tol: float = 1e-7, max_iter: int = 20,
           sole_rot: Mapping[str, np.ndarray] | None = None) -> tuple[np.ndarray, np.ndarray, dict[str, np.ndarray]]:
    """Waist pose and joint angles whose multi-body centre of mass is ``com (N, 3)`` [m].

    Kurazume's step 2: from a COG trajectory to joints.  The waist keeps the
    orientation ``base_rot (N, 3, 3)`` (default: upright, facing the mean
    yaw of the feet) and moves; the legs follow by :func:`whole_body_ik`.
    Fixed-point iteration on the waist position,

        base <- base + (com_target - com(base)) / s,

    where ``s`` is the per-frame, per-axis secant estimate of d com / d base
    (s = 1 gives the plain iteration; the estimate is kept in [0.2, 2]),
    until ``max |com - com_target| < tol`` [m] or ``max_iter`` rounds.  A
    target beyond reach gives the stretched-knee pose and the legs' shortfall.
    Returns ``base (N, 7)``, ``q (N, J)``, ``shortfall`` per leg.
    """
    tree = kinematic_tree(robot)
    c_t = np.asarray(com, dtype=float)
    if c_t.ndim != 2 or c_t.shape[1] != 3 or not np.all(np.isfinite(c_t)):
        raise KinematicsError(f"com must be finite with shape (N, 3), got {c_t.shape}")
    n = c_t.shape[0]
    rest = _rest(tree, q_rest)
    targets = _feet_targets(robot, n, feet, sole_rot)
    if base_rot is None:
        rot = yaw_matrix(_mean_yaw(feet, n))
    else:
        rot = np.asarray(base_rot, dtype=float)
        if rot.shape != (n, 3, 3) or not np.all(np.isfinite(rot)):
            raise KinematicsError(f"base_rot must be finite with shape ({n}, 3, 3), got {rot.shape}")
    base_R = np.ascontiguousarray(np.moveaxis(rot, 0, -1))
    cT = np.ascontiguousarray(c_t.T)
    # start: the waist where it sits relative to the COM in the zero pose
    offset = _zero_pose_com_offset(tree, rest)
    bp = cT - bt.mv(base_R, np.broadcast_to(offset[:, None], cT.shape))
    slope = np.ones_like(cT)
    prev_b = prev_c = None
    q_prev = None
    qT, short = None, {}
    for _ in range(max(1, int(max_iter))):
        qT, short = _whole_body_last(robot, tree, base_R, bp, rest, targets, q_prev)
        q_prev = qT
        R, p = fk_last(tree, base_R, bp, qT)
        c = com_last(tree, R, p)
        err = cT - c
        if np.abs(err).max() < tol:
            break
        if prev_b is not None:
            db = bp - prev_b
            dc = c - prev_c
            ok = np.abs(db) > 1e-12
            est = np.where(ok, dc / np.where(ok, db, 1.0), slope)
            slope = np.clip(est, 0.2, 2.0)
        prev_b, prev_c = bp, c
        bp = bp + err / slope
    base = np.empty((n, 7))
    base[:, :3] = bp.T
    base[:, 3:] = matrix_to_quat(rot)
    return base, np.ascontiguousarray(qT.T), short


def _zero_pose_com_offset(tree: KinematicTree, rest: np.ndarray) -> np.ndarray:
    """COM minus waist position (waist frame) with the joints at ``rest``."""
    R, p = fk_last(tree, np.eye(3)[:, :, None].copy(), np.zeros((3, 1)), rest[:, None].copy())
    return com_last(tree, R, p)[:, 0]
