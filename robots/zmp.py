"""Zero Moment Point of the multi-body model (Kurazume Eqs. 7–8) and of a single mass.

For links i with mass m_i, centre of mass r_i and angular momentum L_i about
their own centre of mass (world frame), the ZMP on the floor z = h is

    x_zmp = Σ m_i [(z̈_i + g) x_i − (z_i − h) ẍ_i] − Σ L̇_y,i
            ---------------------------------------------------        (Eq. 7)
                         Σ m_i (z̈_i + g)

    y_zmp = Σ m_i [(z̈_i + g) y_i − (z_i − h) ÿ_i] + Σ L̇_x,i
            ---------------------------------------------------        (Eq. 8)
                         Σ m_i (z̈_i + g)

with the paper's I_i ω̇_i written in full as the rate of change of each
link's angular momentum, L̇_i = I_w ω̇_i + ω_i × I_w ω_i (I_w = R I_i Rᵀ, the
link's rotational inertia in world axes).  Every link of the model counts.

Derivatives use the project's stencil (``robots._kernels.finite_differences``): link
accelerations are second differences of the link positions; angular
velocities and accelerations come from the joint rates (first and second
differences of q, and of the waist quaternion) through the kinematic tree.
At the two end samples the second derivative repeats its neighbour's value
(the one-sided three-point formula), the first derivative is one-sided.

A denominator Σ m_i (z̈_i + g) below 1e-6 of the weight (a robot falling
faster than gravity, which no plan should contain) is clamped there, so the
result stays finite.  Units: positions [m], ``dt`` [s].
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from gait_designer.robots._kernels import compiled
from gait_designer.robots._kernels.finite_differences import check_step, second_derivative
from gait_designer.robots._kernels.forward import coms
from gait_designer.robots._kernels.link_terms import link_terms, plane_zmp
from gait_designer.robots._kernels.tree import check_inputs, kinematic_tree
from gait_designer.robots.constants import GRAVITY
from gait_designer.robots.errors import KinematicsError
from gait_designer.robots.model import Robot

__all__ = ["LinkMotion", "link_motion", "multibody_zmp", "zmp_and_com", "zmp_from_com", "zmp_of_links"]


@dataclass(frozen=True)
class LinkMotion:
    """Per-link terms of the ZMP and of the centroidal dynamics, for every pinocchio body.

    ``mass (B,)`` [kg]; ``com (N, B, 3)`` link centres of mass [m];
    ``com_acc (N, B, 3)`` their accelerations [m/s²]; ``momentum_rate
    (N, B, 3)`` the rate of change of each link's angular momentum about its
    own centre of mass, world axes [N m].  ``gravity`` [m/s²].
    """

    mass: np.ndarray
    com: np.ndarray
    com_acc: np.ndarray
    momentum_rate: np.ndarray
    gravity: float


def multibody_zmp(robot: Robot, base: np.ndarray, q: np.ndarray, dt: float, *, plane_z: float = 0.0) -> np.ndarray:
    """ZMP ``(N, 2)`` [m] of the multi-body model moving along ``base (N, 7)``, ``q (N, J)`` sampled every ``dt`` [s].

    Kurazume Eqs. 7–8 with the full rotational terms of every link (see the
    module docstring); the floor is the plane z = ``plane_z`` [m].
    """
    return zmp_and_com(robot, base, q, dt, plane_z=plane_z)[0]


def zmp_and_com(robot: Robot, base: np.ndarray, q: np.ndarray, dt: float, *,
                plane_z: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """:func:`multibody_zmp` ``(N, 2)`` and the centre of mass ``(N, 3)`` [m] from one pass of kinematics."""
    tree = kinematic_tree(robot)
    if compiled.enabled():
        from gait_designer.robots._kernels import compiled_zmp

        b, qq = check_inputs(tree, base, q)
        return compiled_zmp.zmp_com(compiled_zmp.tree_arrays(tree), tree.gravity, b, qq, check_step(dt),
                                    float(plane_z))
    t = link_terms(tree, base, q, dt, per_link=False, scratch=True)
    m = tree.mass[t["ids"]]
    zmp = plane_zmp(m, t["com"], t["com_acc"], t["momentum_rate_sum"], tree.gravity, plane_z)
    com = np.einsum("b,bin->ni", m, t["com"]) / tree.total_mass
    return np.ascontiguousarray(zmp.T), com


def link_motion(robot: Robot, base: np.ndarray, q: np.ndarray, dt: float) -> LinkMotion:
    """The per-link terms of Eqs. 7–8 for every body (zero rows for bodies without mass)."""
    tree = kinematic_tree(robot)
    t = link_terms(tree, base, q, dt)
    n = np.asarray(base).shape[0]
    nb = tree.n_bodies
    out = {k: np.zeros((n, nb, 3)) for k in ("com", "com_acc", "momentum_rate")}
    for k in out:
        out[k][:, t["ids"]] = np.moveaxis(t[k], -1, 0)
    # bodies without mass still have a position: their joint origin plus lever
    c_all = coms(tree, t["R"], t["p"])
    out["com"] = np.moveaxis(c_all, -1, 0).copy()
    return LinkMotion(mass=tree.mass.copy(), gravity=tree.gravity, **out)


def zmp_of_links(motion: LinkMotion, bodies: Sequence[int] | None = None,
                 plane_z: np.ndarray | float = 0.0) -> np.ndarray:
    """ZMP ``(N, 2)`` of a subset of links (all when None) on the plane z = ``plane_z`` [m] (scalar or ``(N,)``)."""
    ids = np.arange(motion.mass.size) if bodies is None else np.asarray(list(bodies), dtype=int)
    c = np.moveaxis(motion.com[:, ids], 0, -1)
    cdd = np.moveaxis(motion.com_acc[:, ids], 0, -1)
    Ld = np.moveaxis(motion.momentum_rate[:, ids], 0, -1)
    return np.ascontiguousarray(plane_zmp(motion.mass[ids], c, cdd, Ld, motion.gravity, plane_z).T)


def zmp_from_com(com: np.ndarray, dt: float, *, plane_z: float = 0.0, gravity: float = GRAVITY) -> np.ndarray:
    """Single-mass (cart-table) ZMP ``(N, 2)`` [m] of a COM trajectory ``com (N, 3)`` [m]:

        x_zmp = x − (z − h) ẍ / (z̈ + g),   likewise for y,

    with the same stencil and the same clamp of z̈ + g as :func:`multibody_zmp`.
    """
    c = np.asarray(com, dtype=float)
    if c.ndim != 2 or c.shape[1] != 3 or not np.all(np.isfinite(c)):
        raise KinematicsError(f"com must be finite with shape (N, 3), got {c.shape}")
    a = second_derivative(c, dt)
    az = a[:, 2] + gravity
    az = np.where(az > 1e-6 * gravity, az, 1e-6 * gravity)
    return c[:, :2] - (c[:, 2:3] - plane_z) * a[:, :2] / az[:, None]
