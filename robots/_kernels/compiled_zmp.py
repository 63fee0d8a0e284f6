"""The multi-body ZMP and centre of mass (Kurazume Eqs. 7–8) as one compiled pass over the frames.

The same equations as :func:`.link_terms.link_terms` + :func:`.link_terms.plane_zmp`
(``robots.zmp`` states them), fused frame by frame so that nothing of size
bodies × frames is allocated: per frame the poses of the tree
(``oMi[j] = oMi[parent] · placement[j] · exp(axis_j q_j)``), the bodies'
angular rates in their own frames

    w_j  = Xᵀ w_i + s_j q̇_j,    ẇ_j = Xᵀ ẇ_i + s_j q̈_j + w_j × s_j q̇_j

(X = placement[j] · exp(axis_j q_j)), each massive body's centre of mass and
world angular-momentum rate ``R_j (I_j ẇ_j + w_j × I_j w_j)``; then the
centres' second differences (the project's stencil) and Eqs. 7–8.  The joint
rates and the waist's angular rates come from the numpy stencil, as in the
reference.  Compiled by numba with its on-disk cache; the numpy kernels stay
the reference (tests hold both to 1e-9).
"""
from __future__ import annotations

import functools

import numpy as np

from gait_designer.robots._kernels.jit import njit
from gait_designer.robots._kernels.tree import FREE, PRISMATIC, REVOLUTE, KinematicTree

KIND_CODES = {"universe": 0, FREE: 1, REVOLUTE: 2, PRISMATIC: 3}


@functools.lru_cache(maxsize=64)
def tree_arrays(tree: KinematicTree) -> tuple[np.ndarray, ...]:
    """The tree as the compiled kernel's arguments (kept per tree)."""
    kinds = np.array([KIND_CODES[k] for k in tree.kinds], dtype=np.int64)
    own = lambda a, dtype=float: np.array(a, dtype=dtype, order="C")   # noqa: E731  (writable copies: one signature)
    return (own(tree.parents, np.int64), kinds, own(tree.place_R), own(tree.place_p),
            own(tree.place_identity, np.bool_), own(tree.axis), own(tree.axis_index, np.int64), own(tree.axis_sign),
            own(tree.columns, np.int64), own(tree.mass), own(tree.lever), own(tree.inertia))


@njit
def _root_body(j, t, place_R, place_p, base, Rb, bw, bwd, R, p, w, wd):
    """The free-flyer body ``j`` at frame ``t``: its pose from the waist's and its rates in its own frame."""
    for i in range(3):
        for k in range(3):
            R[j, i, k] = place_R[j, i, 0] * Rb[0, k] + place_R[j, i, 1] * Rb[1, k] + place_R[j, i, 2] * Rb[2, k]
        p[j, i] = (place_R[j, i, 0] * base[t, 0] + place_R[j, i, 1] * base[t, 1] + place_R[j, i, 2] * base[t, 2]
                   + place_p[j, i])
    for i in range(3):   # w = R_jᵀ base_w
        w[j, i] = R[j, 0, i] * bw[t, 0] + R[j, 1, i] * bw[t, 1] + R[j, 2, i] * bw[t, 2]
        wd[j, i] = R[j, 0, i] * bwd[t, 0] + R[j, 1, i] * bwd[t, 1] + R[j, 2, i] * bwd[t, 2]


@njit
def _link_momentum(I, w0, w1, w2, d0, d1, d2):
    """I ẇ + w × I w of a body in its own frame (``I (3, 3)``, w, ẇ its angular velocity and acceleration)."""
    iw0 = I[0, 0] * w0 + I[0, 1] * w1 + I[0, 2] * w2
    iw1 = I[1, 0] * w0 + I[1, 1] * w1 + I[1, 2] * w2
    iw2 = I[2, 0] * w0 + I[2, 1] * w1 + I[2, 2] * w2
    return (I[0, 0] * d0 + I[0, 1] * d1 + I[0, 2] * d2 + w1 * iw2 - w2 * iw1,
            I[1, 0] * d0 + I[1, 1] * d1 + I[1, 2] * d2 + w2 * iw0 - w0 * iw2,
            I[2, 0] * d0 + I[2, 1] * d1 + I[2, 2] * d2 + w0 * iw1 - w1 * iw0)


@njit
def _prismatic(j, t, col, axis, q, A, u, ud, R, p, w, wd):
    """Body ``j`` on a prismatic joint: R_j = A, p_j += A s q, the rates those of the parent (placed)."""
    for i in range(3):
        p[j, i] += (A[i, 0] * axis[j, 0] + A[i, 1] * axis[j, 1] + A[i, 2] * axis[j, 2]) * q[t, col]
        for m in range(3):
            R[j, i, m] = A[i, m]
        w[j, i] = u[i]
        wd[j, i] = ud[i]


@njit
def _general_axis(j, c, s, axis, A, u, ud, R, w, wd, E):
    """Body ``j`` turned about a joint axis that is no coordinate axis (Rodrigues, cosine ``c``, sine ``s``)."""
    _axis_rotation(axis[j, 0], axis[j, 1], axis[j, 2], c, s, E)
    for i in range(3):
        for m in range(3):
            R[j, i, m] = A[i, 0] * E[0, m] + A[i, 1] * E[1, m] + A[i, 2] * E[2, m]
    for i in range(3):
        w[j, i] = E[0, i] * u[0] + E[1, i] * u[1] + E[2, i] * u[2]
        wd[j, i] = E[0, i] * ud[0] + E[1, i] * ud[1] + E[2, i] * ud[2]


@njit(cache=True)
def _frames(parents, kinds, place_R, place_p, ident, axis, axis_index, axis_sign, columns, mass, lever, inertia,
            base, q, cq, sq, qd, qdd, bw, bwd, com, ld, total):
    """Per frame: the massive bodies' centres ``com (N, M, 3)``, their summed world momentum rate ``ld (N, 3)``
    and the centre of mass ``total (N, 3)`` (kinds: 1 free, 2 revolute, 3 prismatic; one function, written
    out: helpers that write arrays cost a quarter more here)."""
    n, nb, M = base.shape[0], parents.shape[0], mass.sum()
    R, p, w, wd = np.zeros((nb, 3, 3)), np.zeros((nb, 3)), np.zeros((nb, 3)), np.zeros((nb, 3))
    A, E, Rb, u, ud = np.empty((3, 3)), np.empty((3, 3)), np.empty((3, 3)), np.empty(3), np.empty(3)
    R[0, 0, 0] = R[0, 1, 1] = R[0, 2, 2] = 1.0
    for t in range(n):
        _base_rotation(base[t, 3], base[t, 4], base[t, 5], base[t, 6], Rb)
        m_i = 0
        lx = ly = lz = 0.0
        cx = cy = cz = 0.0
        for j in range(1, nb):
            if kinds[j] == 1:
                _root_body(j, t, place_R, place_p, base, Rb, bw, bwd, R, p, w, wd)
            else:
                par = parents[j]
                for i in range(3):
                    p[j, i] = (p[par, i] + R[par, i, 0] * place_p[j, 0] + R[par, i, 1] * place_p[j, 1]
                               + R[par, i, 2] * place_p[j, 2])
                if ident[j]:
                    for i in range(3):
                        u[i] = w[par, i]
                        ud[i] = wd[par, i]
                        for k in range(3):
                            A[i, k] = R[par, i, k]
                else:
                    for i in range(3):
                        u[i] = (place_R[j, 0, i] * w[par, 0] + place_R[j, 1, i] * w[par, 1]
                                + place_R[j, 2, i] * w[par, 2])
                        ud[i] = (place_R[j, 0, i] * wd[par, 0] + place_R[j, 1, i] * wd[par, 1]
                                 + place_R[j, 2, i] * wd[par, 2])
                        for k in range(3):
                            A[i, k] = (R[par, i, 0] * place_R[j, 0, k] + R[par, i, 1] * place_R[j, 1, k]
                                       + R[par, i, 2] * place_R[j, 2, k])
                col = columns[j]
                k = axis_index[j]
                if kinds[j] == 3:
                    _prismatic(j, t, col, axis, q, A, u, ud, R, p, w, wd)
                elif k >= 0:
                    c, sn = cq[t, col], sq[t, col] * axis_sign[j]
                    k1, k2 = (k + 1) % 3, (k + 2) % 3
                    for i in range(3):
                        R[j, i, k] = A[i, k]
                        R[j, i, k1] = A[i, k1] * c + A[i, k2] * sn
                        R[j, i, k2] = A[i, k2] * c - A[i, k1] * sn
                    w[j, k] = u[k]
                    w[j, k1] = c * u[k1] + sn * u[k2]
                    w[j, k2] = c * u[k2] - sn * u[k1]
                    wd[j, k] = ud[k]
                    wd[j, k1] = c * ud[k1] + sn * ud[k2]
                    wd[j, k2] = c * ud[k2] - sn * ud[k1]
                else:
                    _general_axis(j, cq[t, col], sq[t, col], axis, A, u, ud, R, w, wd, E)
                if kinds[j] == 2:
                    rate, acc = qd[t, col], qdd[t, col]
                    sx, sy, sz = axis[j, 0] * rate, axis[j, 1] * rate, axis[j, 2] * rate
                    w[j, 0] += sx
                    w[j, 1] += sy
                    w[j, 2] += sz
                    wd[j, 0] += axis[j, 0] * acc + w[j, 1] * sz - w[j, 2] * sy
                    wd[j, 1] += axis[j, 1] * acc + w[j, 2] * sx - w[j, 0] * sz
                    wd[j, 2] += axis[j, 2] * acc + w[j, 0] * sy - w[j, 1] * sx
            if mass[j] > 0:
                c0 = p[j, 0] + R[j, 0, 0] * lever[j, 0] + R[j, 0, 1] * lever[j, 1] + R[j, 0, 2] * lever[j, 2]
                c1 = p[j, 1] + R[j, 1, 0] * lever[j, 0] + R[j, 1, 1] * lever[j, 1] + R[j, 1, 2] * lever[j, 2]
                c2 = p[j, 2] + R[j, 2, 0] * lever[j, 0] + R[j, 2, 1] * lever[j, 1] + R[j, 2, 2] * lever[j, 2]
                com[t, m_i, 0], com[t, m_i, 1], com[t, m_i, 2] = c0, c1, c2
                cx += mass[j] * c0
                cy += mass[j] * c1
                cz += mass[j] * c2
                t0, t1, t2 = _link_momentum(inertia[j], w[j, 0], w[j, 1], w[j, 2], wd[j, 0], wd[j, 1], wd[j, 2])
                lx += R[j, 0, 0] * t0 + R[j, 0, 1] * t1 + R[j, 0, 2] * t2
                ly += R[j, 1, 0] * t0 + R[j, 1, 1] * t1 + R[j, 1, 2] * t2
                lz += R[j, 2, 0] * t0 + R[j, 2, 1] * t1 + R[j, 2, 2] * t2
                m_i += 1
        ld[t, 0], ld[t, 1], ld[t, 2] = lx, ly, lz
        total[t, 0], total[t, 1], total[t, 2] = cx / M, cy / M, cz / M


@njit
def _base_rotation(qw, qx, qy, qz, Rb):
    """``Rb (3,3)`` of the quaternion w x y z (normalised here)."""
    nq = np.sqrt(qw * qw + qx * qx + qy * qy + qz * qz)
    qw, qx, qy, qz = qw / nq, qx / nq, qy / nq, qz / nq
    Rb[0, 0] = 1 - 2 * (qy * qy + qz * qz)
    Rb[0, 1] = 2 * (qx * qy - qw * qz)
    Rb[0, 2] = 2 * (qx * qz + qw * qy)
    Rb[1, 0] = 2 * (qx * qy + qw * qz)
    Rb[1, 1] = 1 - 2 * (qx * qx + qz * qz)
    Rb[1, 2] = 2 * (qy * qz - qw * qx)
    Rb[2, 0] = 2 * (qx * qz - qw * qy)
    Rb[2, 1] = 2 * (qy * qz + qw * qx)
    Rb[2, 2] = 1 - 2 * (qx * qx + qy * qy)


@njit
def _axis_rotation(x, y, z, c, s, out):
    """Rodrigues: ``out (3,3)`` = exp([a]× q) for the unit axis a = (x, y, z), c = cos q, s = sin q."""
    v = 1.0 - c
    out[0, 0] = c + x * x * v
    out[0, 1] = x * y * v - z * s
    out[0, 2] = x * z * v + y * s
    out[1, 0] = y * x * v + z * s
    out[1, 1] = c + y * y * v
    out[1, 2] = y * z * v - x * s
    out[2, 0] = z * x * v - y * s
    out[2, 1] = z * y * v + x * s
    out[2, 2] = c + z * z * v


@njit(cache=True)
def _plane(masses, com, ld, dt, g, plane_z, zmp):
    """Eqs. 7–8 from the centres ``com (N, M, 3)`` (second differences here) and ``ld (N, 3)``."""
    n, nm = com.shape[0], com.shape[1]
    h2 = 1.0 / (dt * dt)
    floor = 1e-6 * g * masses.sum()
    for t in range(n):
        s = t
        if n >= 3:
            s = min(max(t, 1), n - 2)
        fz = 0.0
        nx = 0.0
        ny = 0.0
        for b in range(nm):
            if n >= 3:
                ax = (com[s + 1, b, 0] - com[s, b, 0] - com[s, b, 0] + com[s - 1, b, 0]) * h2
                ay = (com[s + 1, b, 1] - com[s, b, 1] - com[s, b, 1] + com[s - 1, b, 1]) * h2
                az = (com[s + 1, b, 2] - com[s, b, 2] - com[s, b, 2] + com[s - 1, b, 2]) * h2 + g
            else:
                ax = ay = 0.0
                az = g
            m = masses[b]
            zr = com[t, b, 2] - plane_z
            fz += m * az
            nx += m * (com[t, b, 1] * az - zr * ay)
            ny += m * (zr * ax - com[t, b, 0] * az)
        nx += ld[t, 0]
        ny += ld[t, 1]
        if not fz > floor:
            fz = floor
        zmp[t, 0] = -ny / fz
        zmp[t, 1] = nx / fz


@njit
def _rates(x, dt, d1, d2):
    """The project's stencil along the frames of ``x (N, K)``: ``d1`` first, ``d2`` second derivative
    (``robots._kernels.finite_differences``)."""
    n, kk = x.shape
    h2 = 1.0 / (dt * dt)
    for k in range(kk):
        if n < 2:
            d1[:, k] = 0.0
        else:
            d1[0, k] = (x[1, k] - x[0, k]) / dt
            d1[n - 1, k] = (x[n - 1, k] - x[n - 2, k]) / dt
            for t in range(1, n - 1):
                d1[t, k] = (x[t + 1, k] - x[t - 1, k]) * (0.5 / dt)
        if n < 3:
            d2[:, k] = 0.0
        else:
            for t in range(1, n - 1):
                d2[t, k] = (x[t + 1, k] - x[t, k] - x[t, k] + x[t - 1, k]) * h2
            d2[0, k] = d2[1, k]
            d2[n - 1, k] = d2[n - 2, k]


@njit(cache=True)
def _joint_and_base_rates(base, q, dt, qd, qdd, bw, bwd):
    """Joint rates ``qd``, ``qdd (N, J)`` and the waist's world angular velocity and acceleration ``bw``,
    ``bwd (N, 3)``: ω = 2 vec(q̇ ⊗ q̄), ω̇ = 2 vec(q̈ ⊗ q̄) on the normalised, sign-continuous quaternion
    (as :func:`.link_terms.base_angular_rates`)."""
    _rates(q, dt, qd, qdd)
    n = base.shape[0]
    quat = np.empty((n, 4))
    sign = 1.0
    for t in range(n):
        nq = np.sqrt(base[t, 3] ** 2 + base[t, 4] ** 2 + base[t, 5] ** 2 + base[t, 6] ** 2)
        for i in range(4):
            quat[t, i] = base[t, 3 + i] / nq
        if t > 0:
            dot = 0.0
            for i in range(4):
                dot += quat[t, i] * quat[t - 1, i] * sign
            if dot < 0:
                sign = -sign
        for i in range(4):
            quat[t, i] *= sign
    d1 = np.empty((n, 4))
    d2 = np.empty((n, 4))
    _rates(quat, dt, d1, d2)
    for out, d in ((bw, d1), (bwd, d2)):
        for t in range(n):
            w, v0, v1, v2 = quat[t, 0], quat[t, 1], quat[t, 2], quat[t, 3]
            dw, e0, e1, e2 = d[t, 0], d[t, 1], d[t, 2], d[t, 3]
            out[t, 0] = 2.0 * (w * e0 - dw * v0 - (e1 * v2 - e2 * v1))
            out[t, 1] = 2.0 * (w * e1 - dw * v1 - (e2 * v0 - e0 * v2))
            out[t, 2] = 2.0 * (w * e2 - dw * v2 - (e0 * v1 - e1 * v0))


def zmp_com(arrays: tuple[np.ndarray, ...], gravity: float, base: np.ndarray, q: np.ndarray, dt: float,
            plane_z: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """ZMP ``(N, 2)`` and centre of mass ``(N, 3)`` [m] of ``base (N, 7)``, ``q (N, J)`` sampled every ``dt``
    [s], the ZMP on the plane z = ``plane_z``; ``arrays`` from :func:`tree_arrays`."""
    base = np.ascontiguousarray(base, dtype=float)
    q = np.ascontiguousarray(q, dtype=float)
    mass = arrays[9]
    masses = np.ascontiguousarray(mass[mass > 0])
    n = base.shape[0]
    qd, qdd = np.empty_like(q), np.empty_like(q)
    bw, bwd = np.empty((n, 3)), np.empty((n, 3))
    _joint_and_base_rates(base, q, float(dt), qd, qdd, bw, bwd)
    com = np.empty((n, masses.size, 3))
    ld = np.empty((n, 3))
    total = np.empty((n, 3))
    _frames(*arrays, base, q, np.cos(q), np.sin(q), qd, qdd, bw, bwd, com, ld, total)
    zmp = np.empty((n, 2))
    _plane(masses, com, ld, float(dt), float(gravity), float(plane_z), zmp)
    return zmp, total


@njit(cache=True)
def _com_frames(parents, kinds, place_R, place_p, ident, axis, axis_index, axis_sign, columns, mass, lever,
                base_R, base_p, q, cq, sq, total):
    """The centre of mass ``total (3, N)`` of the poses of waist ``base_R (3, 3, N)``, ``base_p (3, N)`` and
    joints ``q (J, N)`` (frames last, as ``forward.joint_poses`` takes them)."""
    nb, M = parents.shape[0], mass.sum()
    R, p, A = np.zeros((nb, 3, 3)), np.zeros((nb, 3)), np.empty((3, 3))
    R[0, 0, 0] = R[0, 1, 1] = R[0, 2, 2] = 1.0
    for t in range(base_p.shape[1]):
        c0 = c1 = c2 = 0.0
        for j in range(1, nb):
            col = columns[j]
            par = 0 if kinds[j] == 1 else parents[j]
            for i in range(3):
                for k in range(3):
                    if kinds[j] == 1:
                        A[i, k] = (place_R[j, i, 0] * base_R[0, k, t] + place_R[j, i, 1] * base_R[1, k, t]
                                   + place_R[j, i, 2] * base_R[2, k, t])
                    elif ident[j]:
                        A[i, k] = R[par, i, k]
                    else:
                        A[i, k] = (R[par, i, 0] * place_R[j, 0, k] + R[par, i, 1] * place_R[j, 1, k]
                                   + R[par, i, 2] * place_R[j, 2, k])
                if kinds[j] == 1:
                    p[j, i] = (place_R[j, i, 0] * base_p[0, t] + place_R[j, i, 1] * base_p[1, t]
                               + place_R[j, i, 2] * base_p[2, t] + place_p[j, i])
                else:
                    p[j, i] = (p[par, i] + R[par, i, 0] * place_p[j, 0] + R[par, i, 1] * place_p[j, 1]
                               + R[par, i, 2] * place_p[j, 2])
            k = axis_index[j]
            if kinds[j] == 2 and k >= 0:
                c, sn = cq[col, t], sq[col, t] * axis_sign[j]
                k1, k2 = (k + 1) % 3, (k + 2) % 3
                for i in range(3):
                    R[j, i, k] = A[i, k]
                    R[j, i, k1] = A[i, k1] * c + A[i, k2] * sn
                    R[j, i, k2] = A[i, k2] * c - A[i, k1] * sn
            elif kinds[j] == 2:
                _general_pose(j, cq[col, t], sq[col, t], axis, A, R)
            else:
                for i in range(3):
                    if kinds[j] == 3:
                        p[j, i] += (A[i, 0] * axis[j, 0] + A[i, 1] * axis[j, 1] + A[i, 2] * axis[j, 2]) * q[col, t]
                    R[j, i, 0], R[j, i, 1], R[j, i, 2] = A[i, 0], A[i, 1], A[i, 2]
            if mass[j] > 0:
                m = mass[j]
                c0 += m * (p[j, 0] + R[j, 0, 0] * lever[j, 0] + R[j, 0, 1] * lever[j, 1] + R[j, 0, 2] * lever[j, 2])
                c1 += m * (p[j, 1] + R[j, 1, 0] * lever[j, 0] + R[j, 1, 1] * lever[j, 1] + R[j, 1, 2] * lever[j, 2])
                c2 += m * (p[j, 2] + R[j, 2, 0] * lever[j, 0] + R[j, 2, 1] * lever[j, 1] + R[j, 2, 2] * lever[j, 2])
        total[0, t], total[1, t], total[2, t] = c0 / M, c1 / M, c2 / M


@njit
def _general_pose(j, c, s, axis, A, R):
    """R_j = A Rot(axis_j) for a joint axis that is no coordinate axis (Rodrigues)."""
    x, y, z = axis[j, 0], axis[j, 1], axis[j, 2]
    v = 1.0 - c
    E = ((c + x * x * v, x * y * v - z * s, x * z * v + y * s),
         (y * x * v + z * s, c + y * y * v, y * z * v - x * s),
         (z * x * v - y * s, z * y * v + x * s, c + z * z * v))
    for i in range(3):
        for m in range(3):
            R[j, i, m] = A[i, 0] * E[0][m] + A[i, 1] * E[1][m] + A[i, 2] * E[2][m]


def total_com(arrays: tuple[np.ndarray, ...], base_R: np.ndarray, base_p: np.ndarray, qT: np.ndarray) -> np.ndarray:
    """Centre of mass ``(3, N)`` [m] of waist poses ``base_R (3, 3, N)``, ``base_p (3, N)`` and joints
    ``qT (J, N)`` (``forward.total_com`` of ``forward.joint_poses``); ``arrays`` from :func:`tree_arrays`."""
    q = np.ascontiguousarray(qT, dtype=float)
    out = np.empty((3, q.shape[1]))
    _com_frames(*arrays[:11], np.ascontiguousarray(base_R, dtype=float), np.ascontiguousarray(base_p, dtype=float),
                q, np.cos(q), np.sin(q), out)
    return out


def warm_up_arrays() -> tuple[np.ndarray, ...]:
    """A three-body tree (universe, waist, one revolute joint) in :func:`tree_arrays`' layout, for warming up."""
    eye = np.tile(np.eye(3), (3, 1, 1))
    z3 = np.zeros((3, 3))
    return (np.array([0, 0, 1], dtype=np.int64), np.array([0, 1, 2], dtype=np.int64), eye, z3,
            np.ones(3, dtype=np.bool_), np.array([[0.0, 0, 1]] * 3), np.array([-1, -1, 2], dtype=np.int64),
            np.ones(3), np.array([-1, -1, 0], dtype=np.int64), np.array([0.0, 1.0, 1.0]), z3, eye * 0.01)


def warm_up() -> None:
    """Load (or compile) the kernels on a tiny input."""
    arrays = warm_up_arrays()
    base = np.tile([0.0, 0, 0, 1, 0, 0, 0], (4, 1))
    zmp_com(arrays, 9.81, base, np.zeros((4, 1)), 0.01)
    total_com(arrays, np.repeat(np.eye(3)[:, :, None], 4, axis=2), np.zeros((3, 4)), np.zeros((1, 4)))
