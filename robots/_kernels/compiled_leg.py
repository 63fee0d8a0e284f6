"""The analytic leg IK of :mod:`.leg_analytic`, compiled: one pass over the frames, no temporaries.

The same steps, frame by frame (see :func:`.leg_analytic.solve_analytic`):
the targets into the leg root's frame, the knee from the hip–ankle distance
(subproblem 3, Kurazume Eq. 20 with Eq. 21 beyond reach), the ankle pair by
subproblem 2, the hip triple by subproblems 2 and 1, each branch choice as
there (the smaller sum of squares; the first branch on a tie).  Rotations
use the general Rodrigues form for every axis, and the cosine and sine of
an angle from subproblem 1 are taken from the two numbers its ``arctan2``
was; the reference's shortcuts give the same numbers to rounding (tests hold
both to 1e-9).  The helpers return numbers, not arrays, so that the compiler
keeps everything in registers.
"""
from __future__ import annotations

import functools

import numpy as np

from gait_designer.robots._kernels.jit import njit
from gait_designer.robots._kernels.leg_chain import LegGeometry


@functools.lru_cache(maxsize=128)
def leg_constants(geo: LegGeometry) -> tuple:
    """The arguments of :func:`solve` that describe the leg ``geo`` (an analytic one; kept per leg)."""
    own = lambda a: np.array(a, dtype=float, order="C")   # noqa: E731  (writable copies: one signature)
    return (own(geo.axes), own(geo.points), own(geo.hip), own(geo.ankle), own(geo.sole_R0), own(geo.sole_p0),
            own(geo.hip_probe), own([geo.shank, geo.thigh, geo.knee_axial, geo.knee_straight, geo.flexion_sign,
                                     geo.reach_max, geo.reach_min, 1.0 if geo.sole_flat else 0.0]))


@njit
def _rot(w, c, s, x0, x1, x2):
    """x turned about the unit axis ``w`` by the angle of cosine ``c``, sine ``s`` (Rodrigues)."""
    d = (w[0] * x0 + w[1] * x1 + w[2] * x2) * (1.0 - c)
    return (x0 * c + (w[1] * x2 - w[2] * x1) * s + w[0] * d,
            x1 * c + (w[2] * x0 - w[0] * x2) * s + w[1] * d,
            x2 * c + (w[0] * x1 - w[1] * x0) * s + w[2] * d)


@njit
def _sp1(w, u0, u1, u2, v0, v1, v2):
    """Subproblem 1: the angle about ``w`` that turns u towards v, with its cosine and sine."""
    num = w[0] * (u1 * v2 - u2 * v1) + w[1] * (u2 * v0 - u0 * v2) + w[2] * (u0 * v1 - u1 * v0)
    den = u0 * v0 + u1 * v1 + u2 * v2 - (w[0] * u0 + w[1] * u1 + w[2] * u2) * (w[0] * v0 + w[1] * v1 + w[2] * v2)
    r = np.sqrt(num * num + den * den)
    if r > 0:
        return np.arctan2(num, den), den / r, num / r
    return 0.0, 1.0, 0.0


@njit
def _sp2_branch(w1, w2, u0, u1, u2, v0, v1, v2, g):
    """One branch of subproblem 2, ``Rot(w1, t1) Rot(w2, t2) u = v``, with the sign ``g`` = ±1 of γ:
    (t1, cos t1, sin t1, t2, cos t2, sin t2); where no exact solution exists both branches are the nearest."""
    c = w1[0] * w2[0] + w1[1] * w2[1] + w1[2] * w2[2]
    x0, x1, x2 = w1[1] * w2[2] - w1[2] * w2[1], w1[2] * w2[0] - w1[0] * w2[2], w1[0] * w2[1] - w1[1] * w2[0]
    w2u = w2[0] * u0 + w2[1] * u1 + w2[2] * u2
    w1v = w1[0] * v0 + w1[1] * v1 + w1[2] * v2
    den = c * c - 1.0
    alpha = (c * w2u - w1v) / den
    beta = (c * w1v - w2u) / den
    g2 = (u0 * u0 + u1 * u1 + u2 * u2 - alpha * alpha - beta * beta - 2.0 * alpha * beta * c) / (
        x0 * x0 + x1 * x1 + x2 * x2)
    gamma = g * np.sqrt(max(g2, 0.0))
    z0 = w1[0] * alpha + w2[0] * beta + x0 * gamma
    z1 = w1[1] * alpha + w2[1] * beta + x1 * gamma
    z2 = w1[2] * alpha + w2[2] * beta + x2 * gamma
    t1, c1, s1 = _sp1(w1, z0, z1, z2, v0, v1, v2)
    t2, c2, s2 = _sp1(w2, u0, u1, u2, z0, z1, z2)
    return t1, c1, s1, t2, c2, s2


@njit
def _hip_vector(axes, c4, s4, c5, s5, c6, s6, Rg, x0, x1, x2):
    """R_g Rot6ᵀ Rot5ᵀ Rot4ᵀ x."""
    y0, y1, y2 = _rot(axes[3], c4, s4, x0, x1, x2)
    y0, y1, y2 = _rot(axes[4], c5, -s5, y0, y1, y2)
    y0, y1, y2 = _rot(axes[5], c6, -s6, y0, y1, y2)
    return (Rg[0, 0] * y0 + Rg[0, 1] * y1 + Rg[0, 2] * y2, Rg[1, 0] * y0 + Rg[1, 1] * y1 + Rg[1, 2] * y2,
            Rg[2, 0] * y0 + Rg[2, 1] * y1 + Rg[2, 2] * y2)


@njit
def _goal(Rr, pr, R_t, p_t, t, sole_R0, sole_p0, flat, Rg):
    """g = M_target M_sole(0)⁻¹ in the root's frame at frame ``t``: ``Rg`` filled, the translation returned."""
    for i in range(3):
        for k in range(3):
            Rg[i, k] = Rr[0, i, t] * R_t[0, k, t] + Rr[1, i, t] * R_t[1, k, t] + Rr[2, i, t] * R_t[2, k, t]
    if flat <= 0:
        for i in range(3):
            r0, r1, r2 = Rg[i, 0], Rg[i, 1], Rg[i, 2]
            for k in range(3):
                Rg[i, k] = r0 * sole_R0[k, 0] + r1 * sole_R0[k, 1] + r2 * sole_R0[k, 2]
    d0, d1, d2 = p_t[0, t] - pr[0, t], p_t[1, t] - pr[1, t], p_t[2, t] - pr[2, t]
    return (Rr[0, 0, t] * d0 + Rr[1, 0, t] * d1 + Rr[2, 0, t] * d2
            - (Rg[0, 0] * sole_p0[0] + Rg[0, 1] * sole_p0[1] + Rg[0, 2] * sole_p0[2]),
            Rr[0, 1, t] * d0 + Rr[1, 1, t] * d1 + Rr[2, 1, t] * d2
            - (Rg[1, 0] * sole_p0[0] + Rg[1, 1] * sole_p0[1] + Rg[1, 2] * sole_p0[2]),
            Rr[0, 2, t] * d0 + Rr[1, 2, t] * d1 + Rr[2, 2, t] * d2
            - (Rg[2, 0] * sole_p0[0] + Rg[2, 1] * sole_p0[1] + Rg[2, 2] * sole_p0[2]))


@njit(cache=True)
def solve(axes, points, H, A, sole_R0, sole_p0, probe, scalars, Rr, pr, R_t, p_t, q, short):
    """Leg IK for world sole targets ``R_t (3, 3, N)``, ``p_t (3, N)`` from the leg root's pose ``Rr (3, 3, N)``,
    ``pr (3, N)``: fills ``q (6, N)`` and the shortfall ``short (N,)`` [m]."""
    lu, lv, axial, straight, sign, reach_max, reach_min, flat = scalars
    cos_st, sin_st = np.cos(straight), np.sin(straight)
    Rg = np.empty((3, 3))
    r4 = points[3]
    for t in range(p_t.shape[1]):
        g0, g1, g2 = _goal(Rr, pr, R_t, p_t, t, sole_R0, sole_p0, flat, Rg)
        d0 = Rg[0, 0] * A[0] + Rg[0, 1] * A[1] + Rg[0, 2] * A[2] + g0 - H[0]
        d1 = Rg[1, 0] * A[0] + Rg[1, 1] * A[1] + Rg[1, 2] * A[2] + g1 - H[1]
        d2 = Rg[2, 0] * A[0] + Rg[2, 1] * A[1] + Rg[2, 2] * A[2] + g2 - H[2]
        delta2 = d0 * d0 + d1 * d1 + d2 * d2
        cos_b = min(max((lu * lu + lv * lv + axial * axial - delta2) * (1.0 / (2.0 * lu * lv)), -1.0), 1.0)
        q4 = straight + sign * (np.pi - np.arccos(cos_b))
        delta = np.sqrt(delta2)
        short[t] = max(max(delta - reach_max, reach_min - delta), 0.0)
        sin_b = np.sqrt((1.0 - cos_b) * (1.0 + cos_b))   # q4 = straight + sign (π − β): its cosine and −sine
        c4 = -cos_st * cos_b - sin_st * sign * sin_b
        s4 = sin_st * cos_b - cos_st * sign * sin_b
        # the ankle pair: e^{ξ5 q5} e^{ξ6 q6} (g⁻¹ H) = e^{−ξ4 q4} H, about the ankle centre
        h0, h1, h2 = H[0] - g0, H[1] - g1, H[2] - g2
        u0 = Rg[0, 0] * h0 + Rg[1, 0] * h1 + Rg[2, 0] * h2 - A[0]
        u1 = Rg[0, 1] * h0 + Rg[1, 1] * h1 + Rg[2, 1] * h2 - A[1]
        u2 = Rg[0, 2] * h0 + Rg[1, 2] * h1 + Rg[2, 2] * h2 - A[2]
        v0, v1, v2 = _rot(axes[3], c4, s4, H[0] - r4[0], H[1] - r4[1], H[2] - r4[2])
        v0, v1, v2 = v0 + r4[0] - A[0], v1 + r4[1] - A[1], v2 + r4[2] - A[2]
        nu = max(np.sqrt(u0 * u0 + u1 * u1 + u2 * u2), 1e-300)
        nv = max(np.sqrt(v0 * v0 + v1 * v1 + v2 * v2), 1e-300)
        u0, u1, u2, v0, v1, v2 = u0 / nu, u1 / nu, u2 / nu, v0 / nv, v1 / nv, v2 / nv
        a5, c5, s5, a6, c6, s6 = _sp2_branch(axes[4], axes[5], u0, u1, u2, v0, v1, v2, 1.0)
        b5, bc5, bs5, b6, bc6, bs6 = _sp2_branch(axes[4], axes[5], u0, u1, u2, v0, v1, v2, -1.0)
        if not a5 * a5 + a6 * a6 <= b5 * b5 + b6 * b6:
            a5, c5, s5, a6, c6, s6 = b5, bc5, bs5, b6, bc6, bs6
        # the hip triple: Rot1 Rot2 Rot3 = R_g Rot6ᵀ Rot5ᵀ Rot4ᵀ, on w3 and the probe
        x0, x1, x2 = _hip_vector(axes, c4, s4, c5, s5, c6, s6, Rg, axes[2, 0], axes[2, 1], axes[2, 2])
        y0, y1, y2 = _hip_vector(axes, c4, s4, c5, s5, c6, s6, Rg, probe[0], probe[1], probe[2])
        best = 0.0
        for b in range(2):
            q1, c1, s1, q2, c2, s2 = _sp2_branch(axes[0], axes[1], axes[2, 0], axes[2, 1], axes[2, 2], x0, x1, x2,
                                                 1.0 - 2.0 * b)
            m0, m1, m2 = _rot(axes[0], c1, -s1, y0, y1, y2)
            m0, m1, m2 = _rot(axes[1], c2, -s2, m0, m1, m2)
            q3 = _sp1(axes[2], probe[0], probe[1], probe[2], m0, m1, m2)[0]
            cost = q1 * q1 + q2 * q2 + q3 * q3
            if b == 0 or cost < best:
                best = cost
                q[0, t], q[1, t], q[2, t] = q1, q2, q3
        if straight != 0.0:
            q4 = np.mod(q4 + np.pi, 2.0 * np.pi) - np.pi
        q[3, t], q[4, t], q[5, t] = q4, a5, a6


def warm_up() -> None:
    """Load (or compile) the kernel on a tiny input."""
    axes = np.array([[0.0, 0, 1], [1.0, 0, 0], [0.0, 1, 0], [0.0, 1, 0], [0.0, 1, 0], [1.0, 0, 0]])
    points = np.array([[0.0, 0, 0]] * 3 + [[0.0, 0, -0.1], [0.0, 0, -0.2], [0.0, 0, -0.2]])
    consts = (axes, points, np.zeros(3), np.array([0.0, 0, -0.2]), np.eye(3), np.array([0.0, 0, -0.23]),
              np.array([1.0, 0, 0]), np.array([0.1, 0.1, 0.0, 0.0, 1.0, 0.2, 0.0, 1.0]))
    n = 2
    eye = np.ascontiguousarray(np.repeat(np.eye(3)[:, :, None], n, axis=2))
    p_t = np.zeros((3, n))
    p_t[2] = -0.2
    solve(*consts, eye, np.zeros((3, n)), eye, p_t, np.empty((6, n)), np.empty(n))
