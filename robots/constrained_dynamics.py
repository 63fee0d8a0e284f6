"""The double support's constrained dynamics and the touch-down impact (Furuta Eqs. 3–5), with pinocchio.

With both soles fixed to the floor, Furuta et al. (Sec. 3.3) write the robot's
dynamics with the constraint forces Γ as Lagrange multipliers:

    A(θ) θ̈ + b(θ, θ̇) = u + E(θ)ᵀ Γ                                        (Eq. 3)
    Γ = −[E A⁻¹ Eᵀ]⁻¹ [Ė θ̇ + E A⁻¹ (u − b)]                                 (Eq. 4)

and the touch-down of a swing foot, without bouncing, as

    θ̇⁺ = [I − A⁻¹ R S] θ̇⁻                                                  (Eq. 5)

Here θ is pinocchio's configuration of the free-floating robot (the paper's
planar chain is the same with the support foot as its root): ``A`` is
``pin.crba`` (the mass matrix), ``b`` is ``pin.nonLinearEffects``, ``E``
stacks the 6-D Jacobians of the constrained sole frames (``pin.LOCAL``) and
``Ė θ̇`` their spatial acceleration at θ̈ = 0 (``pin.getFrameAcceleration``).
For a perfectly inelastic contact ``R S = Eᵀ [E A⁻¹ Eᵀ]⁻¹ E``: the impulse
that stops the landing sole.  ``u`` is the generalised force of the
actuators, zero on the free flyer's six rows.  Γ's rows per sole are
(force, moment) in the sole frame [N, N m]; its normal force (row 2) must
stay positive for the sole to stay on the floor, which is how the paper
tells a double support from the next single support.

Units: SI; velocities and accelerations are pinocchio's (free flyer in the
waist frame).
"""
from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from gait_designer.robots.model import Robot

__all__ = ["ContactTerms", "constrained_acceleration", "constraint_force", "contact_terms", "impact",
           "inelastic_velocity", "integrate_constrained", "mass_matrix"]


@dataclass(frozen=True)
class ContactTerms:
    """``A (nv, nv)``, ``b (nv,)``, ``E (6k, nv)`` and the drift ``Ė θ̇ (6k,)`` of one state with k soles fixed."""

    A: np.ndarray
    b: np.ndarray
    E: np.ndarray
    drift: np.ndarray


def contact_terms(robot: Robot, q: np.ndarray, v: np.ndarray, sides: Sequence[str],
                  data: pin.Data | None = None) -> ContactTerms:
    """The terms of Eqs. 3–5 at configuration ``q (nq,)`` and velocity ``v (nv,)`` with the soles ``sides`` fixed."""
    model = robot.model
    data = data or model.createData()
    A = mass_matrix(model, data, q)
    b = pin.nonLinearEffects(model, data, q, v)
    pin.forwardKinematics(model, data, q, v, np.zeros(model.nv))
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    fids = [robot.legs[s].frame_id for s in sides]
    E = np.vstack([pin.getFrameJacobian(model, data, f, pin.LOCAL) for f in fids])
    drift = np.concatenate([pin.getFrameAcceleration(model, data, f, pin.LOCAL).vector for f in fids])
    return ContactTerms(A=A, b=b, E=E, drift=drift)


def constraint_force(terms: ContactTerms, u: np.ndarray) -> np.ndarray:
    """Γ (6k,) of Eq. 4 for the generalised actuator force ``u (nv,)``."""
    Ainv_Et = np.linalg.solve(terms.A, terms.E.T)
    Ainv_f = np.linalg.solve(terms.A, u - terms.b)
    return -np.linalg.solve(terms.E @ Ainv_Et, terms.drift + terms.E @ Ainv_f)


def constrained_acceleration(terms: ContactTerms, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(θ̈ (nv,), Γ (6k,)) of Eqs. 3–4 for the generalised actuator force ``u (nv,)``."""
    gamma = constraint_force(terms, u)
    return np.linalg.solve(terms.A, u - terms.b + terms.E.T @ gamma), gamma


def impact(terms: ContactTerms, v_minus: np.ndarray) -> np.ndarray:
    """θ̇⁺ (nv,) of Eq. 5: the velocity after a touch-down that stops every sole of ``terms`` (no bounce)."""
    return inelastic_velocity(terms.A, terms.E, v_minus)


def inelastic_velocity(A: np.ndarray, E: np.ndarray, v_minus: np.ndarray) -> np.ndarray:
    """``[I − A⁻¹ Eᵀ (E A⁻¹ Eᵀ)⁻¹ E] v⁻``: Eq. 5 for the mass matrix ``A (nv, nv)`` and the constraint
    Jacobian ``E (m, nv)`` (rows that repeat one another, as two contacts at one point, are allowed)."""
    Ainv_Et = np.linalg.solve(A, E.T)
    return v_minus - Ainv_Et @ np.linalg.lstsq(E @ Ainv_Et, E @ v_minus, rcond=1e-10)[0]


def mass_matrix(model: pin.Model, data: pin.Data, q: np.ndarray) -> np.ndarray:
    """The symmetric mass matrix A(q) (``pin.crba`` fills its upper triangle)."""
    A = pin.crba(model, data, q)
    return np.triu(A) + np.triu(A, 1).T


def integrate_constrained(robot: Robot, q0: np.ndarray, v0: np.ndarray, u: Callable[[float], np.ndarray],
                          duration: float, sides: Sequence[str], *, step: float = 1e-3
                          ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Integrate Eqs. 3–4 from ``(q0, v0)`` for ``duration`` [s] under the actuator force ``u(t) (nv,)``
    (classical fourth-order Runge–Kutta on the configuration manifold, ``pin.integrate``; no constraint
    stabilisation, so any drift of the soles is the integration's).

    Returns the times (M,), configurations (M, nq) and the normal forces of the soles (M, k) [N], one row per
    step, the first at t = 0.
    """
    model = robot.model
    data = model.createData()
    n = max(int(round(duration / step)), 1)
    h = duration / n

    def f(q: np.ndarray, v: np.ndarray, t: float) -> tuple[np.ndarray, np.ndarray]:
        acc, gamma = constrained_acceleration(contact_terms(robot, q, v, sides, data), u(t))
        return acc, gamma[2::6]

    ts, qs, normals = [0.0], [q0.copy()], []
    q, v = q0.copy(), v0.copy()
    for i in range(n):
        t = i * h
        a1, n1 = f(q, v, t)
        v2 = v + 0.5 * h * a1
        a2, _ = f(pin.integrate(model, q, 0.5 * h * v), v2, t + 0.5 * h)
        v3 = v + 0.5 * h * a2
        a3, _ = f(pin.integrate(model, q, 0.5 * h * v2), v3, t + 0.5 * h)
        v4 = v + h * a3
        a4, _ = f(pin.integrate(model, q, h * v3), v4, t + h)
        q = pin.integrate(model, q, h / 6.0 * (v + 2 * v2 + 2 * v3 + v4))
        v = v + h / 6.0 * (a1 + 2 * a2 + 2 * a3 + a4)
        normals.append(n1)
        ts.append(t + h)
        qs.append(q.copy())
    normals.append(f(q, v, duration)[1])
    return np.array(ts), np.array(qs), np.array(normals)
