"""Finite-difference derivatives of sampled trajectories (uniform step ``dt``).

One stencil everywhere in the project, so that a ZMP computed from a
reference and one computed from the robot's motion differ only where the
motions differ:

* first derivative: central ``(x[t+1] - x[t-1]) / (2 dt)`` inside; one-sided
  ``(x[1] - x[0]) / dt`` and ``(x[-1] - x[-2]) / dt`` at the ends
  (``np.gradient`` with ``edge_order=1``);
* second derivative: ``(x[t+1] - 2 x[t] + x[t-1]) / dt**2`` inside; at each
  end the one-sided three-point value ``(x[0] - 2 x[1] + x[2]) / dt**2``,
  which equals the neighbouring interior value.

Walks start and end at rest, where these end values are those of a
stationary robot.  Fewer samples than a stencil needs give zeros.
"""
from __future__ import annotations

import numpy as np

from .errors import KinematicsError


def _step(dt: float) -> float:
    if not (isinstance(dt, (int, float, np.floating)) and np.isfinite(dt) and dt > 0):
        raise KinematicsError(f"dt must be a positive number of seconds, got {dt!r}")
    return float(dt)


def first_derivative(x: np.ndarray, dt: float, axis: int = 0) -> np.ndarray:
    """d/dt of samples ``x`` along ``axis`` [units of x per second]."""
    h = _step(dt)
    a = np.moveaxis(np.asarray(x, dtype=float), axis, 0)
    out = np.zeros_like(a)
    n = a.shape[0]
    if n >= 2:
        out[1:-1] = (a[2:] - a[:-2]) * (0.5 / h)
        out[0] = (a[1] - a[0]) / h
        out[-1] = (a[-1] - a[-2]) / h
    return np.moveaxis(out, 0, axis)


def second_derivative(x: np.ndarray, dt: float, axis: int = 0) -> np.ndarray:
    """d²/dt² of samples ``x`` along ``axis`` [units of x per second squared]."""
    h = _step(dt)
    a = np.moveaxis(np.asarray(x, dtype=float), axis, 0)
    out = np.zeros_like(a)
    n = a.shape[0]
    if n >= 3:
        out[1:-1] = (a[2:] - 2.0 * a[1:-1] + a[:-2]) * (1.0 / (h * h))
        out[0] = out[1]
        out[-1] = out[-2]
    return np.moveaxis(out, 0, axis)
