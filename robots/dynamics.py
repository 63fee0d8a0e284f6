"""Inverse dynamics of a walk: joint torques, joint speeds, contact wrenches, energy.

The recursive Newton–Euler algorithm (:func:`rnea`, ``robots._kernels.newton_euler``,
batched over all frames) gives the generalised forces ``rnea(q, v, a) = M(q) a + h(q, v)``
of the free-floating robot.  Its first six rows (the free-flyer joint) are
the wrench the environment has to supply; with the feet as the only
contacts it is the total ground reaction, the sum over the bodies of
m_i (a_i − g) and of the rates of angular momentum.  It goes to the feet:

* single support: all of it on the support foot;
* double support: the total force F is shared by the position of the ZMP p
  between the two sole centres s_l, s_r: ``α = clip((p − s_r)·(s_l − s_r) /
  |s_l − s_r|², 0, 1)``, the left foot gets α F and the right (1 − α) F.
  Each foot's share acts at its own centre of pressure c_i = s_i + (p − p̄),
  p̄ = α s_l + (1 − α) s_r (so α c_l + (1 − α) c_r = p), together with the
  same share of the moment about p (only its vertical component when p is
  the wrench's own ZMP).  The two wrenches add up to the total exactly.

``p`` is the ``zmp`` argument (e.g. the plan's reference ZMP) or, when it is
None, the ZMP of the total wrench itself, on the plane through the support
soles.  The joint torques are then ``tau = rnea − Σ J_cᵀ f_c`` with the
contact Jacobians at the sole frames (world-aligned axes); the six base rows
of that difference vanish.  ``J_cᵀ f_c`` is not formed: the foot wrenches
are applied as external forces on the sole links in the backward pass of
the recursion, which gives the same torques.
:func:`inverse_dynamics_pinocchio` is the same computation frame by frame
with pinocchio's ``rnea`` and frame Jacobians (the reference the tests and
the benchmarks compare with).

Velocities and accelerations use the project's stencil (``robots._kernels.finite_differences``);
waist angular rates come from its quaternion.  Units: torques [N m], forces
[N], moments [N m] about the sole centre (world axes), speeds [rad/s].
"""
from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from gait_designer.robots._kernels import stacked as bt
from gait_designer.robots._kernels.finite_differences import check_step, first_derivative, second_derivative
from gait_designer.robots._kernels.forward import joint_poses, quat_matrix
from gait_designer.robots._kernels.link_terms import base_angular_rates
from gait_designer.robots._kernels.newton_euler import rnea_passes, waist_rates
from gait_designer.robots._kernels.tree import KinematicTree, check_inputs, kinematic_tree
from gait_designer.robots._kernels.walk_dynamics import (
    SIDES,
    check_walk_inputs,
    inverse_dynamics_of_walk,
    shared_at_cops,
    split_wrench,
)
from gait_designer.robots.errors import KinematicsError
from gait_designer.robots.model import Robot
from gait_designer.robots.rotations import base_to_pinocchio

__all__ = [
    "InverseDynamics", "electrical_energy", "electrical_power", "energy", "generalized_forces", "generalized_motion",
    "inverse_dynamics", "inverse_dynamics_pinocchio", "joint_velocities", "rnea", "split_wrench",
]


@dataclass(frozen=True)
class InverseDynamics:
    """Result of :func:`inverse_dynamics`.

    ``tau (N, J)`` joint torques [N m]; ``qdot (N, J)`` joint speeds [rad/s];
    ``wrenches[side] (N, 6)`` the ground's wrench on each foot, world axes:
    force [N] then moment [N m] about the sole centre (zero rows when the
    foot is in the air).
    """

    tau: np.ndarray
    qdot: np.ndarray
    wrenches: dict[str, np.ndarray]


def joint_velocities(q: np.ndarray, dt: float) -> np.ndarray:
    """Joint speeds ``(N, J)`` [rad/s] of ``q (N, J)`` sampled every ``dt`` [s] (central differences)."""
    qq = np.asarray(q, dtype=float)
    if qq.ndim != 2 or not np.all(np.isfinite(qq)):
        raise KinematicsError(f"q must be a finite (N, J) array, got shape {qq.shape}")
    return first_derivative(qq, dt)


def _tau_qdot(tau: np.ndarray, qdot: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    t = np.asarray(tau, dtype=float)
    w = np.asarray(qdot, dtype=float)
    if t.shape != w.shape or t.ndim != 2:
        raise KinematicsError(f"tau and qdot must have the same (N, J) shape, got {t.shape} and {w.shape}")
    return t, w


def _integral(power: np.ndarray, dt: float) -> float:
    """Trapezoidal integral [J] over the frames (axis 0) of ``power`` [W], summed over any other axes."""
    dt = check_step(dt)
    if power.shape[0] < 2:
        return 0.0
    return float((power[1:] + power[:-1]).sum() * 0.5 * dt)


def energy(tau: np.ndarray, qdot: np.ndarray, dt: float) -> float:
    """Σ over joints of ∫ |τ q̇| dt [J] (trapezoidal rule) for ``tau``, ``qdot (N, J)``."""
    t, w = _tau_qdot(tau, qdot)
    return _integral(np.abs(t * w), dt)


def _motor_constants(motor_constant: np.ndarray, joints: int) -> np.ndarray:
    k = np.asarray(motor_constant, dtype=float)
    if k.shape != (joints,) or np.any(np.isnan(k)) or np.any(k <= 0):
        raise KinematicsError(f"motor_constant must hold one positive value (or inf) per joint, shape ({joints},), "
                              f"got shape {k.shape}")
    return k


def electrical_power(tau: np.ndarray, qdot: np.ndarray, motor_constant: np.ndarray) -> np.ndarray:
    """(N,) electrical power [W] of DC-motor servos: Σ_joints |τ q̇| + τ² / k_m².

    ``tau (N, J)`` [N m], ``qdot (N, J)`` [rad/s], ``motor_constant (J,)``
    [N m/√W] referred to the output (``robots.servos.motor_constants``;
    +inf for a joint counted as mechanical power only).
    """
    t, w = _tau_qdot(tau, qdot)
    k = _motor_constants(motor_constant, t.shape[1])
    return (np.abs(t * w) + t * t / (k * k)).sum(axis=1)


def electrical_energy(tau: np.ndarray, qdot: np.ndarray, dt: float, motor_constant: np.ndarray) -> float:
    """Σ over joints of ∫ (|τ q̇| + τ²/k_m²) dt [J] (trapezoidal rule, as :func:`energy`).

    The mechanical energy plus the Joule heat of holding torque (see
    ``robots.servos``); ``motor_constant (J,)`` [N m/√W], +inf where a
    joint has no servo.
    """
    return _integral(electrical_power(tau, qdot, motor_constant), dt)


def generalized_motion(robot: Robot, base: np.ndarray, q: np.ndarray,
                       dt: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Pinocchio configurations ``(N, nq)``, velocities and accelerations ``(N, nv)`` of a sampled motion.

    Free flyer: v = (Rᵀ ṗ, Rᵀ ω), a = (Rᵀ p̈ − ω_b × Rᵀ ṗ, Rᵀ ω̇) with the
    waist position p, rotation R and world angular velocity ω; joints: q̇, q̈.
    """
    tree = kinematic_tree(robot)
    b, qq = check_inputs(tree, base, q)
    R = np.moveaxis(quat_matrix(b[:, 3:7]), -1, 0)                # (N, 3, 3)
    pd, pdd = first_derivative(b[:, :3], dt), second_derivative(b[:, :3], dt)
    w, wd = (x.T for x in base_angular_rates(b[:, 3:7], dt))
    vb = np.einsum("nji,nj->ni", R, pd)
    wb = np.einsum("nji,nj->ni", R, w)
    ab = np.einsum("nji,nj->ni", R, pdd) - np.cross(wb, vb)
    awb = np.einsum("nji,nj->ni", R, wd)
    v = np.concatenate([vb, wb, first_derivative(qq, dt)], axis=1)
    a = np.concatenate([ab, awb, second_derivative(qq, dt)], axis=1)
    qp = base_to_pinocchio(b, qq)
    qp[:, 3:7] /= np.linalg.norm(qp[:, 3:7], axis=1, keepdims=True)
    return qp, v, a


def inverse_dynamics(robot: Robot, base: np.ndarray, q: np.ndarray, dt: float, support: Sequence[str],
                     feet: Mapping[str, np.ndarray], zmp: np.ndarray | None = None) -> InverseDynamics:
    """Joint torques and foot wrenches of a walk (batched recursive Newton–Euler, ``robots._kernels.newton_euler``).

    ``base (N, 7)``, ``q (N, J)`` sampled every ``dt`` [s]; ``support[t]`` is
    ``"left"``, ``"right"`` or ``"double"``; ``feet[side] (N, 4)`` the planned
    sole centres (x y z yaw) — the wrenches are taken at the sole frames of
    the model, which coincide with them wherever the IK reached;
    ``zmp (N, 2)`` [m] the point the double-support split uses (see the
    module docstring; default: the ZMP of the ground wrench itself).
    """
    tree, b, qq, dt, sup, zz = check_walk_inputs(robot, base, q, dt, support, feet, zmp)
    return InverseDynamics(*inverse_dynamics_of_walk(robot, tree, b, qq, dt, sup, zz))


def _poses(tree: KinematicTree, base: np.ndarray,
           q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    b, qq = check_inputs(tree, base, q)
    base_R = quat_matrix(b[:, 3:7])
    qT = np.ascontiguousarray(qq.T)
    R, p = joint_poses(tree, base_R, np.ascontiguousarray(b[:, :3].T), qT)
    return b, qT, base_R, R, p


def rnea(robot: Robot, base: np.ndarray, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
    """Generalised forces ``(N, 6 + J)`` of the configurations ``base (N, 7)``, ``q (N, J)`` moving with
    pinocchio's velocities ``v`` and accelerations ``a (N, 6 + J)``; row t equals
    ``pin.rnea(model, data, qpin[t], v[t], a[t])``.

    The free flyer's velocity is (linear, angular) in the waist frame, its
    acceleration pinocchio's spatial one: the classical acceleration of the
    waist origin is R (a_lin + ω_b × v_lin).
    """
    tree = kinematic_tree(robot)
    b, qT, _, R, p = _poses(tree, base, q)
    nv = 6 + tree.nq_joints
    vv = np.asarray(v, dtype=float)
    aa = np.asarray(a, dtype=float)
    for name, x in (("v", vv), ("a", aa)):
        if x.shape != (b.shape[0], nv) or not np.all(np.isfinite(x)):
            raise KinematicsError(f"{name} must be finite with shape ({b.shape[0]}, {nv}) (free flyer then joints), "
                                  f"got {x.shape}")
    vT, aT = np.ascontiguousarray(vv.T), np.ascontiguousarray(aa.T)
    R1 = R[1]
    w1 = bt.mv(R1, vT[3:6])
    wd1 = bt.mv(R1, aT[3:6])
    a1 = bt.mv(R1, aT[0:3] + bt.cross(vT[3:6], vT[0:3]))
    fb, tau = rnea_passes(tree, R, p, vT[6:], aT[6:], w1, wd1, a1)
    return np.concatenate([fb, tau]).T


def generalized_forces(robot: Robot, base: np.ndarray, q: np.ndarray, dt: float) -> np.ndarray:
    """Generalised forces ``(N, 6 + J)`` of a motion sampled every ``dt`` [s]: :func:`rnea` with the
    velocities and accelerations of the project's stencil (``robots.dynamics.generalized_motion``)."""
    tree = kinematic_tree(robot)
    dt = check_step(dt)
    b, qT, _, R, p = _poses(tree, base, q)
    w1, wd1, a1 = waist_rates(tree, b, dt)
    fb, tau = rnea_passes(tree, R, p, first_derivative(qT, dt, axis=-1), second_derivative(qT, dt, axis=-1),
                          w1, wd1, a1)
    return np.concatenate([fb, tau]).T


def inverse_dynamics_pinocchio(robot: Robot, base: np.ndarray, q: np.ndarray, dt: float, support: Sequence[str],
                               feet: Mapping[str, np.ndarray], zmp: np.ndarray | None = None) -> InverseDynamics:
    """:func:`inverse_dynamics` frame by frame with pinocchio's RNEA and contact Jacobians (the reference)."""
    tree, b, qq, dt, sup, zz = check_walk_inputs(robot, base, q, dt, support, feet, zmp)
    model = robot.model
    qp, v, a = generalized_motion(robot, b, qq, dt)
    n = qp.shape[0]
    data = model.createData()
    fids = {side: robot.legs[side].frame_id for side in SIDES}
    nj = model.nv - 6
    tau = np.zeros((n, nj))
    wrenches = {side: np.zeros((n, 6)) for side in SIDES}
    for t in range(n):
        full = pin.rnea(model, data, qp[t], v[t], a[t])
        pin.computeJointJacobians(model, data, qp[t])
        pin.updateFramePlacements(model, data)
        Rb = data.oMi[1].rotation
        pb = data.oMi[1].translation
        force = Rb @ full[:3]
        moment_o = np.cross(pb, force) + Rb @ full[3:6]
        soles = {side: data.oMf[fid].translation.copy() for side, fid in fids.items()}
        if sup[t] == "double":
            fl, nl, fr, nr = _split_wrench_one(force, moment_o, soles["left"], soles["right"],
                                               None if zz is None else zz[t])
            shares = {"left": (fl, nl), "right": (fr, nr)}
        else:
            s = soles[sup[t]]
            shares = {sup[t]: (force, moment_o - np.cross(s, force))}
        out = full.copy()
        for side, (f, m) in shares.items():
            J = pin.getFrameJacobian(model, data, fids[side], pin.LOCAL_WORLD_ALIGNED)
            w6 = np.concatenate([f, m])
            out -= J.T @ w6
            wrenches[side][t] = w6
        tau[t] = out[6:]
    return InverseDynamics(tau=tau, qdot=v[:, 6:].copy(), wrenches=wrenches)


def _split_wrench_one(force: np.ndarray, moment_o: np.ndarray, sole_l: np.ndarray, sole_r: np.ndarray,
                      zmp: np.ndarray | None) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """:func:`split_wrench` for one frame at a time (the reference of the per-frame implementation)."""
    h = 0.5 * (sole_l[2] + sole_r[2])
    fz = force[2]
    if zmp is None:
        if fz > 1e-9:
            p = np.array([(h * force[0] - moment_o[1]) / fz, (moment_o[0] + h * force[1]) / fz, h])
        else:
            p = 0.5 * (sole_l + sole_r)
    else:
        p = np.array([zmp[0], zmp[1], h])
    d = sole_l - sole_r
    dd = float(d[:2] @ d[:2])
    alpha = 0.5 if dd < 1e-18 else float(np.clip((p[:2] - sole_r[:2]) @ d[:2] / dd, 0.0, 1.0))
    return shared_at_cops(alpha, p, force, moment_o, sole_l, sole_r)

