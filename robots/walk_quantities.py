"""The quantities of one sampled walk that the evaluation needs, all from one pass of kinematics.

The forward kinematics, the link rates and the per-link terms of the ZMP
(``robots._kernels.link_terms``) are computed once and shared by

* the centre of mass Σ m_i c_i / M (``robots.kinematics.center_of_mass``);
* the multi-body ZMP, Kurazume Eqs. 7–8 (``robots.zmp.multibody_zmp``);
* KSI (Eq. 17) and KTI (Eq. 18) of each leg (``robots.indices``), the KSI
  with that ZMP and that centre of mass;
* the model's sole positions (``robots.kinematics.frame_poses``);
* the inverse dynamics (``robots.dynamics.inverse_dynamics``).

Each result equals the one of the function named, to rounding.  Units:
positions [m], ``dt`` [s], torques [N m].
"""
from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from gait_designer.robots._kernels.knee import knee_stretch, knee_torque
from gait_designer.robots._kernels.link_terms import link_terms, plane_zmp
from gait_designer.robots._kernels.walk_dynamics import SIDES, check_walk_inputs, inverse_dynamics_of_walk, sole_points
from gait_designer.robots.dynamics import InverseDynamics
from gait_designer.robots.model import Robot

__all__ = ["WalkQuantities", "walk_quantities"]


@dataclass(frozen=True)
class WalkQuantities:
    """Result of :func:`walk_quantities`.

    ``com (N, 3)`` [m]; ``zmp (N, 2)`` the multi-body ZMP on the floor z = 0
    [m]; ``ksi[side]``, ``kti[side] (N,)`` the (unsigned) knee indices of
    each leg; ``soles[side] (N, 3)`` the sole frame origins of the model [m];
    ``dynamics`` the :class:`robots.dynamics.InverseDynamics` of the walk.
    """

    com: np.ndarray
    zmp: np.ndarray
    ksi: dict[str, np.ndarray]
    kti: dict[str, np.ndarray]
    soles: dict[str, np.ndarray]
    dynamics: InverseDynamics


def walk_quantities(robot: Robot, base: np.ndarray, q: np.ndarray, dt: float, support: Sequence[str],
                    feet: Mapping[str, np.ndarray], zmp: np.ndarray | None = None) -> WalkQuantities:
    """The :class:`WalkQuantities` of ``base (N, 7)``, ``q (N, J)`` sampled every ``dt`` [s].

    ``support``, ``feet`` and ``zmp`` (the point of the double-support split)
    as for :func:`robots.dynamics.inverse_dynamics`.
    """
    tree, b, qq, dt, sup, zz = check_walk_inputs(robot, base, q, dt, support, feet, zmp)
    terms = link_terms(tree, b, qq, dt, scratch=True)
    ids = terms["ids"]
    m = tree.mass[ids]
    c = terms["com"]
    com = np.einsum("b,bin->in", m, c) / tree.total_mass
    z = plane_zmp(m, c, terms["com_acc"], terms["momentum_rate"], tree.gravity)
    R, p = terms["R"], terms["p"]
    ksi = {s: np.abs(knee_stretch(robot, s, R, p, z, com)) for s in SIDES}
    kti = {s: np.abs(knee_torque(robot, s, terms)) for s in SIDES}
    soles = {s: np.ascontiguousarray(x.T) for s, x in sole_points(robot, tree, R, p).items()}
    dyn = InverseDynamics(*inverse_dynamics_of_walk(robot, tree, b, qq, dt, sup, zz, terms))
    return WalkQuantities(com=np.ascontiguousarray(com.T), zmp=np.ascontiguousarray(z.T), ksi=ksi, kti=kti,
                          soles=soles, dynamics=dyn)
