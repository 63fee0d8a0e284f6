"""The touch-down of the swing foot on the lumped 5-link model (Furuta Eq. 5).

    θ̇⁺ = [I − A⁻¹(θ) R(θ) S(θ)] θ̇⁻                                        (Eq. 5)

The model is :func:`planners.furuta.five_link.planar_model` (the five links
as a planar tree of revolute joints) with ``floating``: on a free planar root
at the support ankle (x and z translations), so that the support foot can leave the floor:
``A`` is its mass matrix (``pin.crba``), and the contact without bouncing
stops the swing ankle: ``R S = Eᵀ (E A⁻¹ Eᵀ)⁻¹ E`` with ``E`` the swing
ankle's (x, z) Jacobian.  If that impulse would drive the old support ankle
into the floor, it is held as well (both ankles constrained).  The angles do
not change.  Angles and rates in the B1 convention of
:mod:`planners.furuta.five_link` (rad, rad/s), seen from the support leg
before the touch-down; :func:`planners.furuta.final_state_steps.relabel`
turns them to the new support leg.
"""
from __future__ import annotations

import numpy as np
import pinocchio as pin

from gait_designer.planners.furuta.five_link import PLANAR_PARENT, FiveLink, W, planar_model
from gait_designer.robots.constrained_dynamics import inelastic_velocity, mass_matrix


def _floating_model(p: FiveLink) -> tuple[pin.Model, int]:
    """The 5-link tree on a free planar root at the support ankle, and its swing-ankle frame id."""
    model = planar_model(p, floating=True)
    ankle = pin.SE3(np.eye(3), np.array([p.link[4][0], 0.0, p.link[4][1]]))
    return model, model.addFrame(pin.Frame("swing_ankle", model.getJointId("j5"), 0, ankle, pin.FrameType.OP_FRAME))


def _joint_coordinates(theta: np.ndarray) -> np.ndarray:
    """The tree's relative joint angles (5,) for B1 link angles ``theta (5,)`` (rates alike)."""
    phi = W * np.asarray(theta, dtype=float)          # each link's rotation about y
    return np.array([phi[k] - (0.0 if PLANAR_PARENT[k] is None else phi[PLANAR_PARENT[k]]) for k in range(5)])


def _link_coordinates(q: np.ndarray) -> np.ndarray:
    """B1 link angles (5,) from the tree's relative joint angles ``q (5,)`` (rates alike)."""
    phi = np.zeros(5)
    for k in range(5):
        phi[k] = q[k] + (0.0 if PLANAR_PARENT[k] is None else phi[PLANAR_PARENT[k]])
    return W * phi


def touchdown_rates(p: FiveLink, theta: np.ndarray, rate: np.ndarray) -> np.ndarray:
    """θ̇⁺ (5,) [rad/s] of Eq. 5 at the touch-down posture ``theta (5,)`` [rad] with the rates ``rate (5,)``
    [rad/s] before it (B1, seen from the support leg before the touch-down)."""
    model, fid = _floating_model(p)
    data = model.createData()
    q = np.concatenate([[0.0, 0.0], _joint_coordinates(theta)])
    v = np.concatenate([[0.0, 0.0], _joint_coordinates(rate)])
    A = mass_matrix(model, data, q)
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    E = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)[[0, 2]]
    after = inelastic_velocity(A, E, v)
    if after[1] < 0.0:                      # the old support ankle would go into the floor: it is held as well
        after = inelastic_velocity(A, np.vstack([E, np.eye(model.nv)[:2]]), v)
    return _link_coordinates(after[2:])
