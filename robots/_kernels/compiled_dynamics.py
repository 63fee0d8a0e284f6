"""The inverse dynamics of a walk (:mod:`.walk_dynamics` on :mod:`.newton_euler`), compiled: the forward pass
of the recursive Newton–Euler algorithm and its backward pass, each one pass over the frames.

Forward, per frame and body j (world axes, parent i, r = p_j − p_i, u_j the world joint axis):

    ω_j = ω_i + u_j q̇_j,   α_j = α_i + u_j q̈_j + ω_i × u_j q̇_j
    a_j = a_i + α_i × r + ω_i × (ω_i × r)     (the waist: a_1 = p̈, ω_1, α_1 from its quaternion)

then each body's centre-of-mass acceleration a_j + α_j × l + ω_j × (ω_j × l) (l = R_j lever_j), its
force F_j = m_j (a_c + g ẑ) and its moment about the waist origin M_j = (c_j − o_1) × F_j + L̇_j with
L̇_j = R_j (I_j ẇ_j + w_j × I_j w_j) in the body's own rates.  The ground's wrench is shared between the
feet by numpy as before (:func:`.walk_dynamics.split_wrench`) and taken off the sole links; backward, the
subtree sums give τ_j = u_j · (M_s − (p_j − o_1) × F_s) (u_j · F_s for a prismatic joint).  The same
numbers as the numpy kernels to rounding (tests hold both to 1e-9 N m).
"""
from __future__ import annotations

import numpy as np

from gait_designer.robots._kernels.compiled_zmp import _base_rotation, _joint_and_base_rates, _rates, tree_arrays
from gait_designer.robots._kernels.jit import njit
from gait_designer.robots._kernels.tree import KinematicTree


@njit(cache=True)
def _poses(parents, kinds, place_R, place_p, ident, axis, axis_index, axis_sign, columns, base, q, R, P, U):
    """Per frame and body: the pose ``R (N, B, 3, 3)``, ``P (N, B, 3)`` and the world joint axis ``U (N, B, 3)``
    (kinds: 1 free, 2 revolute, 3 prismatic)."""
    Rb, A = np.empty((3, 3)), np.empty((3, 3))
    for t in range(base.shape[0]):
        _base_rotation(base[t, 3], base[t, 4], base[t, 5], base[t, 6], Rb)
        for i in range(3):
            P[t, 0, i] = U[t, 0, i] = 0.0
            for m in range(3):
                R[t, 0, i, m] = 1.0 if i == m else 0.0
        for j in range(1, parents.shape[0]):
            par, col, k = parents[j], columns[j], axis_index[j]
            if kinds[j] == 1:
                for i in range(3):
                    for m in range(3):
                        A[i, m] = (place_R[j, i, 0] * Rb[0, m] + place_R[j, i, 1] * Rb[1, m]
                                   + place_R[j, i, 2] * Rb[2, m])
                    P[t, j, i] = (place_R[j, i, 0] * base[t, 0] + place_R[j, i, 1] * base[t, 1]
                                  + place_R[j, i, 2] * base[t, 2] + place_p[j, i])
                    U[t, j, i] = 0.0
            else:
                for i in range(3):
                    P[t, j, i] = (P[t, par, i] + R[t, par, i, 0] * place_p[j, 0] + R[t, par, i, 1] * place_p[j, 1]
                                  + R[t, par, i, 2] * place_p[j, 2])
                    if ident[j]:
                        A[i, 0], A[i, 1], A[i, 2] = R[t, par, i, 0], R[t, par, i, 1], R[t, par, i, 2]
                    else:
                        for m in range(3):
                            A[i, m] = (R[t, par, i, 0] * place_R[j, 0, m] + R[t, par, i, 1] * place_R[j, 1, m]
                                       + R[t, par, i, 2] * place_R[j, 2, m])
                    U[t, j, i] = A[i, 0] * axis[j, 0] + A[i, 1] * axis[j, 1] + A[i, 2] * axis[j, 2]
            if kinds[j] == 2:
                c, s = np.cos(q[t, col]), np.sin(q[t, col])
                x, y, z = axis[j, 0], axis[j, 1], axis[j, 2]
                v = 1.0 - c
                if k >= 0:     # about ±e_k: two columns turn (as forward.joint_poses)
                    sn = s * axis_sign[j]
                    k1, k2 = (k + 1) % 3, (k + 2) % 3
                    for i in range(3):
                        R[t, j, i, k] = A[i, k]
                        R[t, j, i, k1] = A[i, k1] * c + A[i, k2] * sn
                        R[t, j, i, k2] = A[i, k2] * c - A[i, k1] * sn
                    continue
                e = ((c + x * x * v, x * y * v - z * s, x * z * v + y * s),
                     (y * x * v + z * s, c + y * y * v, y * z * v - x * s),
                     (z * x * v - y * s, z * y * v + x * s, c + z * z * v))
                for i in range(3):
                    for m in range(3):
                        R[t, j, i, m] = A[i, 0] * e[0][m] + A[i, 1] * e[1][m] + A[i, 2] * e[2][m]
                continue
            for i in range(3):
                if kinds[j] == 3:
                    P[t, j, i] += U[t, j, i] * q[t, col]
                R[t, j, i, 0], R[t, j, i, 1], R[t, j, i, 2] = A[i, 0], A[i, 1], A[i, 2]


@njit(cache=True)
def _motion(parents, kinds, place_R, columns, P, U, qd, qdd, bw, bwd, pdd, W, AL, ACC):
    """Per frame and body (world axes): ω ``W``, α ``AL`` and the acceleration of the joint origin ``ACC``:
    ω_j = ω_i + u q̇, α_j = α_i + u q̈ + ω_i × u q̇, a_j = a_i + α_i × r + ω_i × (ω_i × r) (+ a prismatic
    joint's u q̈ + 2 ω_i × u q̇); the waist's from its quaternion and p̈, turned by the free flyer's placement."""
    for t in range(P.shape[0]):
        for j in range(1, parents.shape[0]):
            par, col = parents[j], columns[j]
            if kinds[j] == 1:
                for i in range(3):
                    W[t, j, i] = place_R[j, i, 0] * bw[t, 0] + place_R[j, i, 1] * bw[t, 1] + place_R[j, i, 2] * bw[t, 2]
                    AL[t, j, i] = (place_R[j, i, 0] * bwd[t, 0] + place_R[j, i, 1] * bwd[t, 1]
                                   + place_R[j, i, 2] * bwd[t, 2])
                    ACC[t, j, i] = (place_R[j, i, 0] * pdd[t, 0] + place_R[j, i, 1] * pdd[t, 1]
                                    + place_R[j, i, 2] * pdd[t, 2])
                continue
            r0, r1, r2 = P[t, j, 0] - P[t, par, 0], P[t, j, 1] - P[t, par, 1], P[t, j, 2] - P[t, par, 2]
            p0, p1, p2 = W[t, par, 0], W[t, par, 1], W[t, par, 2]
            a0, a1, a2 = AL[t, par, 0], AL[t, par, 1], AL[t, par, 2]
            x0, x1, x2 = p1 * r2 - p2 * r1, p2 * r0 - p0 * r2, p0 * r1 - p1 * r0          # ω_i × r
            ACC[t, j, 0] = ACC[t, par, 0] + a1 * r2 - a2 * r1 + p1 * x2 - p2 * x1
            ACC[t, j, 1] = ACC[t, par, 1] + a2 * r0 - a0 * r2 + p2 * x0 - p0 * x2
            ACC[t, j, 2] = ACC[t, par, 2] + a0 * r1 - a1 * r0 + p0 * x1 - p1 * x0
            rate, ra = (qd[t, col], qdd[t, col]) if kinds[j] == 2 else (0.0, 0.0)
            u0, u1, u2 = U[t, j, 0] * rate, U[t, j, 1] * rate, U[t, j, 2] * rate
            W[t, j, 0], W[t, j, 1], W[t, j, 2] = p0 + u0, p1 + u1, p2 + u2
            AL[t, j, 0] = a0 + U[t, j, 0] * ra + p1 * u2 - p2 * u1
            AL[t, j, 1] = a1 + U[t, j, 1] * ra + p2 * u0 - p0 * u2
            AL[t, j, 2] = a2 + U[t, j, 2] * ra + p0 * u1 - p1 * u0
            if kinds[j] == 3:
                v0, v1, v2 = U[t, j, 0] * qd[t, col], U[t, j, 1] * qd[t, col], U[t, j, 2] * qd[t, col]
                ACC[t, j, 0] += U[t, j, 0] * qdd[t, col] + 2.0 * (p1 * v2 - p2 * v1)
                ACC[t, j, 1] += U[t, j, 1] * qdd[t, col] + 2.0 * (p2 * v0 - p0 * v2)
                ACC[t, j, 2] += U[t, j, 2] * qdd[t, col] + 2.0 * (p0 * v1 - p1 * v0)


@njit(cache=True)
def _wrenches(mass, lever, inertia, g, R, P, W, AL, ACC, F, M, total):
    """Per frame and body: F_j = m (a_c + g ẑ), M_j = (c − o_1) × F_j + R (I ẇ + w × I w) (body rates
    w = Rᵀ ω), with a_c = a_j + α × l + ω × (ω × l) and l = R lever the centre of mass seen from the origin;
    ``total (N, 6)`` their sums (force, moment about o_1)."""
    for t in range(P.shape[0]):
        for i in range(3):
            F[t, 0, i] = M[t, 0, i] = 0.0
        for i in range(6):
            total[t, i] = 0.0
        for j in range(1, mass.shape[0]):
            m = mass[j]
            l0 = R[t, j, 0, 0] * lever[j, 0] + R[t, j, 0, 1] * lever[j, 1] + R[t, j, 0, 2] * lever[j, 2]
            l1 = R[t, j, 1, 0] * lever[j, 0] + R[t, j, 1, 1] * lever[j, 1] + R[t, j, 1, 2] * lever[j, 2]
            l2 = R[t, j, 2, 0] * lever[j, 0] + R[t, j, 2, 1] * lever[j, 1] + R[t, j, 2, 2] * lever[j, 2]
            o0, o1, o2 = W[t, j, 0], W[t, j, 1], W[t, j, 2]
            a0, a1, a2 = AL[t, j, 0], AL[t, j, 1], AL[t, j, 2]
            y0, y1, y2 = o1 * l2 - o2 * l1, o2 * l0 - o0 * l2, o0 * l1 - o1 * l0
            f0 = m * (ACC[t, j, 0] + a1 * l2 - a2 * l1 + o1 * y2 - o2 * y1)
            f1 = m * (ACC[t, j, 1] + a2 * l0 - a0 * l2 + o2 * y0 - o0 * y2)
            f2 = m * (ACC[t, j, 2] + a0 * l1 - a1 * l0 + o0 * y1 - o1 * y0 + g)
            c0, c1, c2 = P[t, j, 0] + l0 - P[t, 1, 0], P[t, j, 1] + l1 - P[t, 1, 1], P[t, j, 2] + l2 - P[t, 1, 2]
            b0 = R[t, j, 0, 0] * o0 + R[t, j, 1, 0] * o1 + R[t, j, 2, 0] * o2
            b1 = R[t, j, 0, 1] * o0 + R[t, j, 1, 1] * o1 + R[t, j, 2, 1] * o2
            b2 = R[t, j, 0, 2] * o0 + R[t, j, 1, 2] * o1 + R[t, j, 2, 2] * o2
            d0 = R[t, j, 0, 0] * a0 + R[t, j, 1, 0] * a1 + R[t, j, 2, 0] * a2
            d1 = R[t, j, 0, 1] * a0 + R[t, j, 1, 1] * a1 + R[t, j, 2, 1] * a2
            d2 = R[t, j, 0, 2] * a0 + R[t, j, 1, 2] * a1 + R[t, j, 2, 2] * a2
            i0 = inertia[j, 0, 0] * b0 + inertia[j, 0, 1] * b1 + inertia[j, 0, 2] * b2
            i1 = inertia[j, 1, 0] * b0 + inertia[j, 1, 1] * b1 + inertia[j, 1, 2] * b2
            i2 = inertia[j, 2, 0] * b0 + inertia[j, 2, 1] * b1 + inertia[j, 2, 2] * b2
            t0 = inertia[j, 0, 0] * d0 + inertia[j, 0, 1] * d1 + inertia[j, 0, 2] * d2 + b1 * i2 - b2 * i1
            t1 = inertia[j, 1, 0] * d0 + inertia[j, 1, 1] * d1 + inertia[j, 1, 2] * d2 + b2 * i0 - b0 * i2
            t2 = inertia[j, 2, 0] * d0 + inertia[j, 2, 1] * d1 + inertia[j, 2, 2] * d2 + b0 * i1 - b1 * i0
            F[t, j, 0], F[t, j, 1], F[t, j, 2] = f0, f1, f2
            M[t, j, 0] = c1 * f2 - c2 * f1 + R[t, j, 0, 0] * t0 + R[t, j, 0, 1] * t1 + R[t, j, 0, 2] * t2
            M[t, j, 1] = c2 * f0 - c0 * f2 + R[t, j, 1, 0] * t0 + R[t, j, 1, 1] * t1 + R[t, j, 1, 2] * t2
            M[t, j, 2] = c0 * f1 - c1 * f0 + R[t, j, 2, 0] * t0 + R[t, j, 2, 1] * t1 + R[t, j, 2, 2] * t2
            for i in range(3):
                total[t, i] += F[t, j, i]
                total[t, 3 + i] += M[t, j, i]


@njit(cache=True)
def _backward(parents, kinds, columns, F, M, P, U, tau):
    """Subtree sums of ``F``, ``M`` (in place) and the joint forces ``tau (N, J)``."""
    nb = parents.shape[0]
    for t in range(F.shape[0]):
        for j in range(nb - 1, 1, -1):
            par = parents[j]
            r0, r1, r2 = P[t, j, 0] - P[t, 1, 0], P[t, j, 1] - P[t, 1, 1], P[t, j, 2] - P[t, 1, 2]
            f0, f1, f2 = F[t, j, 0], F[t, j, 1], F[t, j, 2]
            n0 = M[t, j, 0] - (r1 * f2 - r2 * f1)
            n1 = M[t, j, 1] - (r2 * f0 - r0 * f2)
            n2 = M[t, j, 2] - (r0 * f1 - r1 * f0)
            if columns[j] >= 0:
                if kinds[j] == 3:
                    tau[t, columns[j]] = U[t, j, 0] * f0 + U[t, j, 1] * f1 + U[t, j, 2] * f2
                else:
                    tau[t, columns[j]] = U[t, j, 0] * n0 + U[t, j, 1] * n1 + U[t, j, 2] * n2
            for i in range(3):
                F[t, par, i] += F[t, j, i]
                M[t, par, i] += M[t, j, i]


def body_wrenches(tree: KinematicTree, base: np.ndarray, q: np.ndarray, dt: float,
                  soles: tuple[tuple[int, np.ndarray], ...]) -> tuple[np.ndarray, ...]:
    """The forward pass: the bodies' ``F``, ``M`` (about the waist origin), origins ``P`` and world joint axes
    ``U (N, B, 3)``; ``qd (N, J)``; the origins ``(N, 2, 3)`` of the frames ``soles`` = ((body, offset (3,)), ...);
    the sums ``(N, 6)`` of F and M."""
    a = tree_arrays(tree)
    n, nb = base.shape[0], tree.n_bodies
    qd, qdd = np.empty_like(q), np.empty_like(q)
    bw, bwd = np.empty((n, 3)), np.empty((n, 3))
    _joint_and_base_rates(base, q, dt, qd, qdd, bw, bwd)
    pd, pdd = np.empty((n, 3)), np.empty((n, 3))
    _rates(np.ascontiguousarray(base[:, :3]), dt, pd, pdd)
    R = np.empty((n, nb, 3, 3))
    P, U, W, AL, ACC, F, M = (np.empty((n, nb, 3)) for _ in range(7))
    total = np.empty((n, 6))
    _poses(*a[:9], base, q, R, P, U)
    _motion(a[0], a[1], a[2], a[8], P, U, qd, qdd, bw, bwd, pdd, W, AL, ACC)
    _wrenches(a[9], a[10], a[11], float(tree.gravity), R, P, W, AL, ACC, F, M, total)
    S = np.stack([P[:, b] + np.einsum("nik,k->ni", R[:, b], off) for b, off in soles], axis=1)
    return F, M, P, U, qd, S, total


def body_poses(tree: KinematicTree, base: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Every body's world pose ``R (N, B, 3, 3)``, ``p (N, B, 3)`` (``forward.joint_poses``, frames first)."""
    a = tree_arrays(tree)
    n, nb = base.shape[0], tree.n_bodies
    R, P, U = np.empty((n, nb, 3, 3)), np.empty((n, nb, 3)), np.empty((n, nb, 3))
    _poses(*a[:9], base, q, R, P, U)
    return R, P


def joint_forces(tree: KinematicTree, F: np.ndarray, M: np.ndarray, P: np.ndarray, U: np.ndarray) -> np.ndarray:
    """The backward pass: ``tau (N, J)`` from the body wrenches less the feet's (``F``, ``M`` are summed in place)."""
    arrays = tree_arrays(tree)
    tau = np.zeros((F.shape[0], tree.nq_joints))
    _backward(arrays[0], arrays[1], arrays[8], F, M, P, U, tau)
    return tau


def warm_up() -> None:
    """Load (or compile) the kernels on a tiny input."""
    from gait_designer.robots._kernels.compiled_zmp import warm_up_arrays

    a = warm_up_arrays()
    n, nb = 4, 3
    base = np.tile([0.0, 0, 0, 1, 0, 0, 0], (n, 1))
    q = np.zeros((n, 1))
    R = np.zeros((n, nb, 3, 3))
    P, U, W, AL, ACC, F, M = (np.zeros((n, nb, 3)) for _ in range(7))
    z = np.zeros((n, 3))
    _poses(*a[:9], base, q, R, P, U)
    _motion(a[0], a[1], a[2], a[8], P, U, q, q.copy(), z, z.copy(), z.copy(), W, AL, ACC)
    _wrenches(a[9], a[10], a[11], 9.81, R, P, W, AL, ACC, F, M, np.zeros((n, 6)))
    _backward(a[0], a[1], a[8], F, M, P, U, np.zeros((n, 1)))
