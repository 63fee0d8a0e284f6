"""Cubic trajectories between an initial and a final state (Furuta Eq. 29).

An angle that starts at ``θ0`` with rate ``θ̇0`` and must reach ``θf`` with
rate ``θ̇f`` after ``T`` seconds follows

    θ(t) = α0 + α1 t + α2 t² + α3 t³                               (Eq. 29)

with (docs/planner-math.md §B3)

    α0 = θ0,   α1 = θ̇0,
    α2 = [3 (θf − θ0) − (2 θ̇0 + θ̇f) T] / T²,
    α3 = [−2 (θf − θ0) + (θ̇0 + θ̇f) T] / T³.

Third order is necessary and sufficient for angles and rates at both ends
(paper Sec. 3.5).  Every function here is vectorised: boundary values may
be arrays of any common shape ``S`` (one cubic per element, e.g. one per
joint), times an array of shape ``(M,)``; results have shape ``(M, *S)``.
Units: whatever the angles are in (rad or m), per second for the rates.
"""
from __future__ import annotations

import numpy as np

from gait_designer.planners.errors import ParamError


def cubic_coefficients(theta0: np.ndarray, dtheta0: np.ndarray, theta_f: np.ndarray, dtheta_f: np.ndarray,
                       duration: float) -> np.ndarray:
    """The coefficients ``(4, *S)`` = α0 … α3 of Eq. 29 for boundary states of common shape ``S``.

    ``duration`` T [s] must be positive.
    """
    T = float(duration)
    if not np.isfinite(T) or T <= 0:
        raise ParamError(f"a cubic needs a positive duration, got {duration!r} s")
    th0, w0, thf, wf = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (theta0, dtheta0, theta_f, dtheta_f)))
    delta = thf - th0
    a2 = (3.0 * delta - (2.0 * w0 + wf) * T) / T ** 2
    a3 = (-2.0 * delta + (w0 + wf) * T) / T ** 3
    return np.stack([th0, w0, a2, a3])


def cubic_eval(coefficients: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Angle, rate and acceleration ``(M, *S)`` of cubics ``(4, *S)`` at times ``t (M,)`` [s].

    Times outside ``[0, T]`` extrapolate the polynomial.
    """
    c = np.asarray(coefficients, dtype=float)
    tt = np.asarray(t, dtype=float).reshape((-1,) + (1,) * (c.ndim - 1))
    a0, a1, a2, a3 = c[0], c[1], c[2], c[3]
    theta = a0 + tt * (a1 + tt * (a2 + tt * a3))
    rate = a1 + tt * (2.0 * a2 + 3.0 * tt * a3)
    acc = 2.0 * a2 + 6.0 * a3 * tt
    return theta, rate, acc


def cubic(theta0: np.ndarray, dtheta0: np.ndarray, theta_f: np.ndarray, dtheta_f: np.ndarray, duration: float,
          t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Eq. 29 between ``(θ0, θ̇0)`` and ``(θf, θ̇f)`` over ``duration`` [s], sampled at ``t (M,)``.

    Returns angle, rate and acceleration, each ``(M, *S)``.
    """
    return cubic_eval(cubic_coefficients(theta0, dtheta0, theta_f, dtheta_f, duration), t)


def quintic(state0: tuple[np.ndarray, np.ndarray, np.ndarray], state_f: tuple[np.ndarray, np.ndarray, np.ndarray],
            duration: float, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The fifth-order polynomial matching position, rate and acceleration at both ends.

    Used where a phase must join another without a jump of acceleration
    (the start and stop double supports, so that the ZMP stays continuous);
    ``state = (x, ẋ, ẍ)``, arrays of a common shape ``S``; returns
    ``(M, *S)`` position, rate and acceleration at ``t (M,)`` [s].
    """
    T = float(duration)
    if not np.isfinite(T) or T <= 0:
        raise ParamError(f"a quintic needs a positive duration, got {duration!r} s")
    x0, v0, a0, x1, v1, a1 = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (*state0, *state_f)))
    # Coefficients of x0 + v0 t + a0 t²/2 + c3 t³ + c4 t⁴ + c5 t⁵.
    d = x1 - x0 - v0 * T - 0.5 * a0 * T ** 2
    e = v1 - v0 - a0 * T
    f = a1 - a0
    c3 = (10.0 * d - 4.0 * e * T + 0.5 * f * T ** 2) / T ** 3
    c4 = (-15.0 * d + 7.0 * e * T - f * T ** 2) / T ** 4
    c5 = (6.0 * d - 3.0 * e * T + 0.5 * f * T ** 2) / T ** 5
    tt = np.asarray(t, dtype=float).reshape((-1,) + (1,) * x0.ndim)
    x = x0 + tt * (v0 + tt * (0.5 * a0 + tt * (c3 + tt * (c4 + tt * c5))))
    v = v0 + tt * (a0 + tt * (3.0 * c3 + tt * (4.0 * c4 + tt * 5.0 * c5)))
    a = a0 + tt * (6.0 * c3 + tt * (12.0 * c4 + tt * 20.0 * c5))
    return x, v, a


def hermite_rate_correction(rate0: float, rate1: float, period: float,
                            t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """δ(t) with δ(0) = δ(T) = 0, δ̇(0) = ``rate0``, δ̇(T) = ``rate1`` (cubic Hermite), with δ̇, δ̈: the term added
    to Eq. 10's θ4 = θ1 so that the swing foot leaves and reaches the floor without horizontal speed."""
    th, w, a = cubic(0.0, rate0, 0.0, rate1, period, t)
    return th.ravel(), w.ravel(), a.ravel()
