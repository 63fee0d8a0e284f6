"""The sagittal 5-link virtual inverted pendulum (Furuta Sec. 3.3–3.4, Eqs. 2, 7–24).

Links (Fig. 8): 1 support shank, 2 support thigh, 3 trunk, 4 swing thigh,
5 swing shank; angles θ in the convention of docs/planner-math.md §B1 (see
:mod:`planners.furuta.joint_solving`): θ1–θ3 leans of the upward vectors, θ4–θ5
angles of the downward swing-leg vectors, all positive forward.

Lumping the robot into five links
---------------------------------
:func:`five_link_from_robot` sums the pinocchio model's bodies, at the zero
pose, into the five links: link 1 = the support knee's body (shank), link 2
= the support hip-pitch body (thigh), link 4 / 5 = the same of the swing
leg, link 3 = everything that keeps the trunk's orientation (waist, hip yaw
and roll bodies, arms, head).  The swing ankle and foot bodies stay flat,
so they translate with the swing ankle: they are point masses at that
ankle, part of link 5.  The support foot and ankle bodies do not move.
Each link gets its mass ``m_i``, its centre of mass ``c_i`` (x, z) from its
lower joint, its joint-to-joint vector ``L_i`` and its inertia ``I_i`` about
the y axis through its centre of mass.  For the shipped robots the links
are vertical at the zero pose and the centres of mass lie on them, so
``c_i = (0, ±l_i)``, ``L_i = (0, ±L_i)`` and the paper's scalars follow.

Linearised Lagrangian model (Eq. 2)
-----------------------------------
In absolute rotations ϑ about +y (ϑ = Wθ, W = diag(1, 1, 1, −1, −1)) the
kinetic energy gives ``M_ϑ[j, k] = Σ_i m_i p_ij · p_ik + δ_jk I_j`` where
``p_ij`` is link j's lever for the centre of mass of link i (``L_j`` when j
lies below i in the chain 1 → 2 → {3, 4 → 5}, ``c_i`` when j = i, else 0).
In θ the paper's matrix is ``M = W M_ϑ W``, whose entries are named (Eq. 2)

    α1..α5 = M11..M55,  β1 = M12, β2 = M13, β3 = M14, β4 = M15,
    β5 = M23, β6 = M24, β7 = M25, β8 = M45,  M34 = M35 = 0,

and gravity gives ``G = diag(−γ_i)`` with ``γ_j = g Σ_i m_i p_ij,z`` (γ4,
γ5 < 0: the hanging swing leg is stable).  The damping D (Eq. 2) is not
modelled (zero), as the paper's Eqs. 12–13 do not use it.

Constraints 1–3 (Eqs. 7–9: τ1 = 0, θ2 = θ1, θ3 = 0) and the swing-leg
assumptions (Eqs. 10–11: θ4 = θ1, θ5 = θ4 − φ, φ = θ5s sin²(et), e = π/T)
reduce the weighted sum of the rows with w = (1, 1, 1, −1, −1) — the
angular-momentum balance about the support ankle, where the internal joint
torques cancel — to

    a θ̈1 − b θ1 = c_m φ̈ − d_g φ + u,                       (docs/planner-math.md §B1)

    a   = α1 + α2 − α4 − α5 + 2β1 + β2 + β5 − 2β8              (Eq. 13, a)
    b   = γ1 + γ2 − γ4 − γ5                                   (Eq. 13, b)
    c_m = −α5 + β4 + β7 − β8,   d_g = −γ5 = g m5 l5,

``u`` the moment about the ankle of the floor (0 by Constraint 1) plus the
static gravity moment ``g0`` of centres of mass off the link lines (0 for
the paper's model).  With φ̈ = 2e²θ5s cos 2et this is the paper's Eq. 12,

    a θ̈1 − b θ1 = c − d sin²(et),   c = 2 c_m θ5s e²,  d = 2c + d_g θ5s   (Eq. 13, c, d)

— the paper's ``d = 2c − γ5 θ5s`` term by term.  **Checked:** Eq. 13 as
printed agrees with the derivation of docs/planner-math.md §B1; so do Eqs. 16–20.

Closed form (Eqs. 15–20)
------------------------
``θ1 = K1 − K2 cos 2et + C1 e^{K3 t} + C2 e^{−K3 t}`` with
``K1 = (d − 2c − 2u)/(2b)`` (Eq. 18, plus the ``u`` term), ``K2 = d / (2(b +
4e²a))`` (Eq. 19), ``K3 = √(b/a)`` (Eq. 20), C1, C2 of Eqs. 16–17.

Continuous walking (Eqs. 21–23): the reading chosen
---------------------------------------------------
θ1 runs from behind the ankle (θ1s < 0) to ahead of it within a step, so
Eq. 21 as printed (θ1s = σ θ1(T), σ > 0) cannot hold literally.  Eq. 23,
the formula the controller evaluates, encodes ``θ1(T) = −σ θ1s``: the end
lean is σ times the start lean, mirrored.  This is what the text says of σ
(σ = 1 steady, σ > 1 longer steps — faster at a fixed T —, σ < 1 shorter,
σ → 0 ends upright), and it is the reading implemented.  Since ``cos 2eT =
1`` (e = π/T), θ1(T) = K1 − K2 + ..., so the constant in Eq. 23 is
``−2(K1 − K2)``, not the printed ``−2(K1 + K2)`` (docs/planner-math.md §C5):

    θ̇1s = K3 [(−2σ − K4) θ1s − 2 (K1 − K2) + (K1 − K2) K4] / K5,   (Eq. 23, corrected)
    K4 = e^{K3T} + e^{−K3T},  K5 = e^{K3T} − e^{−K3T}.

The kicking force that brings the speed after touch-down θ̇1(0) to θ̇1s is
``F = K_kick (θ̇1s − θ̇1(0))`` (Eq. 24), with the gain from the robot's own
model (:func:`kick_gain`: K_kick = γ / L, γ the ankle pulse per unit of
missing speed).

Numerical cross-checks with pinocchio
-------------------------------------
:func:`planar_coefficients`: the lumped model as a planar ``JointModelRY``
tree (ankle → knee → trunk, trunk → swing hip → swing knee), ``crba`` and the
derivative of ``computeGeneralizedGravity`` at q = 0, read off along
E = (1, 0, −1, −1, 0), F = (0, 0, 0, 0, 1) (docs/planner-math.md §B1).
:func:`robot_coefficients`: the whole robot (every body, 3-D inertias) with
the support sole fixed, moving along the constraint directions: ``a`` and
``c_m`` from the angular momentum about the support ankle
(``computeCentroidalMomentum`` plus the moment of the linear momentum),
``b``, ``d_g`` and ``g0`` from the centre of mass.

Units: kg, m, s, rad; moments N m.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from gait_designer.planners.errors import InfeasiblePlanError
from gait_designer.planners.furuta.joint_solving import base_on_support, single_support_joints
from gait_designer.planners.furuta.leg_geometry import LegLayout, leg_layout, other

if TYPE_CHECKING:
    from gait_designer.robots import Robot

GRAVITY = 9.81  # [m/s²], used when no robot model is given
W = np.array([1.0, 1.0, 1.0, -1.0, -1.0])
_BELOW = ((), (0,), (0, 1), (0, 1), (0, 1, 3))   # links strictly below link i


@dataclass(frozen=True)
class FiveLink:
    """The lumped 5-link model.

    ``mass (5,)`` [kg]; ``com (5, 2)`` centre of mass (x, z) from the link's
    lower joint (the hip for links 3, 4; the swing knee for link 5) at θ = 0
    [m]; ``link (5, 2)`` joint-to-joint vectors (zero for the trunk) [m];
    ``inertia (5,)`` about y through each link's centre of mass [kg m²];
    ``total_mass`` the whole robot [kg]; ``static_moment`` g0 [N m], the
    gravity moment about the support ankle at θ = 0 (positive forward);
    ``gravity`` [m/s²]; ``foot_moment`` Σ m d (x, z) [kg m] of the flat
    swing-foot bodies, d their centre of mass from the swing ankle.
    """

    mass: np.ndarray
    com: np.ndarray
    link: np.ndarray
    inertia: np.ndarray
    total_mass: float
    static_moment: float = 0.0
    gravity: float = GRAVITY
    foot_moment: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(2))

    @property
    def lengths(self) -> np.ndarray:
        """|L_i| [m] (0 for the trunk)."""
        return np.linalg.norm(self.link, axis=1)


@dataclass(frozen=True)
class Coefficients:
    """``a θ̈1 − b θ1 = c_m φ̈ − d_g φ + u`` (module docstring); ``g0`` the static moment [N m].

    ``a`` [kg m²], ``b`` and ``d_g`` [N m/rad], ``c_m`` [kg m²].
    """

    a: float
    b: float
    c_m: float
    d_g: float
    g0: float = 0.0

    @property
    def K3(self) -> float:
        """√(b/a) [1/s] (Eq. 20)."""
        if self.a <= 0 or self.b <= 0:
            raise InfeasiblePlanError(f"the 5-link model is not an inverted pendulum (a={self.a:g}, b={self.b:g})")
        return math.sqrt(self.b / self.a)


# ============================================================================ the linear model

def levers(p: FiveLink) -> np.ndarray:
    """``P (5, 5, 2)``: ``P[i, j]`` = link j's lever for link i's centre of mass (module docstring)."""
    P = np.zeros((5, 5, 2))
    for i in range(5):
        for j in _BELOW[i]:
            P[i, j] = p.link[j]
        P[i, i] = p.com[i]
    return P


def mass_matrix(p: FiveLink) -> np.ndarray:
    """The paper's M (Eq. 2) linearised at θ = 0, in θ coordinates (5, 5) [kg m²]."""
    P = levers(p)
    M_abs = np.einsum("i,ijx,ikx->jk", p.mass, P, P) + np.diag(p.inertia)
    return W[:, None] * M_abs * W[None, :]


def gravity_matrix(p: FiveLink) -> np.ndarray:
    """The paper's G = diag(−γ1 … −γ5) (Eq. 2) [N m/rad]."""
    P = levers(p)
    gamma = p.gravity * np.einsum("i,ij->j", p.mass, P[:, :, 1])
    return np.diag(-gamma)


def paper_entries(p: FiveLink) -> dict[str, np.ndarray]:
    """The named entries of Eq. 2: ``alpha (5,)``, ``beta (8,)``, ``gamma (5,)``."""
    M = mass_matrix(p)
    pairs = ((0, 1), (0, 2), (0, 3), (0, 4), (1, 2), (1, 3), (1, 4), (3, 4))
    return {"alpha": np.diag(M).copy(), "beta": np.array([M[i, j] for i, j in pairs]),
            "gamma": -np.diag(gravity_matrix(p)).copy()}


def coefficients(p: FiveLink, flat_foot: bool = True) -> Coefficients:
    """a, b, c_m, d_g of Eq. 13 from the paper's named entries (module docstring).

    With ``flat_foot`` the momentum of the flat swing foot's off-ankle mass
    is added: the foot only translates, with the swing ankle's velocity v, so
    its angular momentum about the support ankle has the extra term
    ``Σ m d × v`` that a link rotating with the shank would not have; in
    the plane ``(d × v)_y = ω (d · L)`` for each joint rate ω carrying the
    ankle.  Without it the result is the paper's Eq. 13 exactly.
    """
    e = paper_entries(p)
    al, be, ga = e["alpha"], e["beta"], e["gamma"]
    a = al[0] + al[1] - al[3] - al[4] + 2 * be[0] + be[1] + be[4] - 2 * be[7]
    b = ga[0] + ga[1] - ga[3] - ga[4]
    c_m = -al[4] + be[3] + be[6] - be[7]
    d_g = -ga[4]
    if flat_foot:
        rate_theta1 = W * np.array([1.0, 1.0, 0.0, 1.0, 1.0])       # ϑ̇ per unit θ̇1 (θ2 = θ4 = θ5 = θ1)
        a += float(foot_levers(p) @ rate_theta1)
        c_m -= float(foot_levers(p)[4])                              # ϑ̇5 = φ̇
    return Coefficients(float(a), float(b), float(c_m), float(d_g), float(p.static_moment))


def foot_levers(p: FiveLink) -> np.ndarray:
    """(5,): the flat swing foot's momentum about the support ankle per unit ϑ̇_j, ``(Σ m d) · L_j`` on its chain."""
    out = np.zeros(5)
    for j in (0, 1, 3, 4):
        out[j] = float(np.asarray(p.foot_moment) @ p.link[j])
    return out


def eq13(coef: Coefficients, theta5s: float, period: float) -> dict[str, float]:
    """The paper's a, b, c, d, e of Eqs. 12–14 for a swing-knee amplitude ``theta5s`` [rad] and step time
    ``period`` [s]."""
    e = math.pi / period
    c = 2.0 * coef.c_m * theta5s * e ** 2
    return {"a": coef.a, "b": coef.b, "c": c, "d": 2.0 * c + coef.d_g * theta5s, "e": e}


def k_constants(coef: Coefficients, theta5s: float, period: float,
                u: float | None = None) -> tuple[float, float, float]:
    """K1, K2, K3 of Eqs. 18–20; ``u`` [N m] defaults to the static moment (Constraint 1: no ankle torque)."""
    q = eq13(coef, theta5s, period)
    uu = coef.g0 if u is None else float(u)
    K1 = (q["d"] - 2.0 * q["c"] - 2.0 * uu) / (2.0 * coef.b)
    K2 = q["d"] / (2.0 * (coef.b + 4.0 * q["e"] ** 2 * coef.a))
    return K1, K2, coef.K3


def swing_flexion(theta5s: float, period: float, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """φ = θ5s sin²(πt/T) of Eq. 11 (so θ5 = θ4 − φ), with φ̇ and φ̈."""
    e = math.pi / period
    t = np.asarray(t, dtype=float)
    return (theta5s * np.sin(e * t) ** 2, theta5s * e * np.sin(2 * e * t), 2 * theta5s * e ** 2 * np.cos(2 * e * t))


def theta1(coef: Coefficients, theta5s: float, period: float, theta1s: float, dtheta1s: float, t: np.ndarray,
           u: float | None = None, t0: float = 0.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """θ1, θ̇1, θ̈1 of Eq. 15 from the initial state (θ1s [rad], θ̇1s [rad/s]) at times ``t`` [s].

    The state may be given at a later time ``t0`` of the step (the swing
    knee's phase still counts from the step's start); ``t0 = 0`` is Eqs. 16–17.
    """
    K1, K2, K3 = k_constants(coef, theta5s, period, u)
    e = math.pi / period
    h0 = theta1s - K1 + K2 * math.cos(2 * e * t0)
    r0 = (dtheta1s - 2 * e * K2 * math.sin(2 * e * t0)) / K3
    C1 = 0.5 * (h0 + r0) * math.exp(-K3 * t0)             # Eq. 16 (t0 = 0)
    C2 = 0.5 * (h0 - r0) * math.exp(K3 * t0)              # Eq. 17 (t0 = 0)
    t = np.asarray(t, dtype=float)
    ep, em = np.exp(K3 * t), np.exp(-K3 * t)
    th = K1 - K2 * np.cos(2 * e * t) + C1 * ep + C2 * em
    dth = 2 * e * K2 * np.sin(2 * e * t) + K3 * (C1 * ep - C2 * em)
    ddth = 4 * e ** 2 * K2 * np.cos(2 * e * t) + K3 ** 2 * (C1 * ep + C2 * em)
    return th, dth, ddth


def initial_speed(coef: Coefficients, theta5s: float, period: float, theta1s: float, theta1_end: float,
                  u: float | None = None) -> float:
    """θ̇1s [rad/s] that takes θ1 from ``theta1s`` to ``theta1_end`` in one step (Eq. 15 at t = T)."""
    K1, K2, K3 = k_constants(coef, theta5s, period, u)
    K4 = math.exp(K3 * period) + math.exp(-K3 * period)
    K5 = math.exp(K3 * period) - math.exp(-K3 * period)
    return K3 * (2.0 * theta1_end - K4 * theta1s - 2.0 * (K1 - K2) + (K1 - K2) * K4) / K5


def required_initial_speed(coef: Coefficients, theta5s: float, period: float, theta1s: float, sigma: float,
                           u: float | None = None) -> float:
    """Eq. 23 (corrected, module docstring): θ̇1s for θ1(T) = −σ θ1s."""
    return initial_speed(coef, theta5s, period, theta1s, -sigma * theta1s, u)


def kicked_step(coef: Coefficients, theta5s: float, period: float, theta1s: float, dtheta1_0: float,
                theta1_end: float, kick_time: float) -> tuple[float, callable]:
    """The ankle moment pulse ``u_k`` [N m] over ``[0, kick_time]`` that, from the speed ``dtheta1_0`` the
    touch-down leaves, ends the step at ``theta1_end``; and θ1(t) → (θ1, θ̇1, θ̈1) of the kicked step.

    The kick of Eq. 24 is a push, not an impulse: during the pulse the ZMP
    moves ``u_k / (M g)`` behind the ankle, after it Constraint 1 holds
    again.  θ1(T) is affine in u_k, so one linear solve gives it.
    """
    tk = float(min(max(kick_time, 0.0), period))

    def trajectory(uk: float):
        u1 = coef.g0 + uk
        th_k, w_k, _ = theta1(coef, theta5s, period, theta1s, dtheta1_0, np.array([tk]), u=u1)

        def at(t: np.ndarray):
            t = np.asarray(t, dtype=float)
            a = theta1(coef, theta5s, period, theta1s, dtheta1_0, t, u=u1)
            b = theta1(coef, theta5s, period, float(th_k[0]), float(w_k[0]), t, t0=tk)
            first = t < tk
            return tuple(np.where(first, x, y) for x, y in zip(a, b))
        return at

    end0 = float(trajectory(0.0)(np.array([period]))[0][0])
    end1 = float(trajectory(1.0)(np.array([period]))[0][0])
    if abs(end1 - end0) < 1e-15:
        raise InfeasiblePlanError("the kick cannot change this step; lengthen kick_time")
    uk = (theta1_end - end0) / (end1 - end0)
    return uk, trajectory(uk)


def kick_gain(coef: Coefficients, theta5s: float, period: float, kick_time: float) -> float:
    """γ [N m s/rad]: the ankle moment pulse over ``kick_time`` (:func:`kicked_step`) per unit of missing initial
    speed θ̇1s − θ̇1(0).  Eq. 12 is linear, so the pulse that ends a step where the speed θ̇1s would have is
    u_k = γ (θ̇1s − θ̇1(0)) whatever the angles; γ follows from the robot's own 5-link model and the timing.
    Eq. 24's gain is then K_kick = γ / L: F = K_kick (θ̇1s − θ̇1(0)) is the force at the hip (lever L, the
    leg) whose moment about the ankle is the pulse."""
    return kicked_step(coef, theta5s, period, 0.0, 0.0, 0.0, kick_time)[0] - \
        kicked_step(coef, theta5s, period, 0.0, 1.0, 0.0, kick_time)[0]


def ankle_moment(p: FiveLink, theta: np.ndarray, theta_dd: np.ndarray) -> np.ndarray:
    """The floor's moment about the support ankle ``(N,)`` [N m] for link motions ``theta``, ``theta_dd (N, 5)``.

    The weighted row sum of the linearised Eq. 2 (``wᵀ(M θ̈ + G θ) − g0``);
    the model's ZMP lies ``−u/(M g)`` ahead of the ankle.
    """
    M, G = mass_matrix(p), gravity_matrix(p)
    th, dd = np.asarray(theta, dtype=float), np.asarray(theta_dd, dtype=float)
    foot = (dd * W) @ foot_levers(p)
    return (dd @ M.T + th @ G.T) @ W + foot - p.static_moment


# ============================================================================ from a robot

def _body_role(layout_sup: LegLayout, layout_sw: LegLayout, jid: int) -> tuple[int | None, bool]:
    """Link index (0..4, None = fixed support foot) and whether the body only translates."""
    s, w = layout_sup.ids, layout_sw.ids
    if jid == s["knee"]:
        return 0, False
    if jid == s["hip_pitch"]:
        return 1, False
    if jid in (s["ankle_pitch"], s["ankle_roll"]):
        return None, False
    if jid == w["hip_pitch"]:
        return 3, False
    if jid == w["knee"]:
        return 4, False
    if jid in (w["ankle_pitch"], w["ankle_roll"]):
        return 4, True
    return 2, False


def five_link_from_robot(robot: Robot, support: str = "left") -> FiveLink:
    """Lump ``robot`` into the 5-link model standing on its ``support`` leg (module docstring)."""
    model = robot.model
    data = model.createData()
    q = pin.neutral(model)
    q[7:] = robot.hold_q                 # legs straight, the other joints as the planners hold them
    pin.forwardKinematics(model, data, q)
    sup, sw = leg_layout(robot, support), leg_layout(robot, other(support))
    g = float(-model.gravity.linear[2])
    A = sup.ankle[[0, 2]]
    proximal = [A, sup.knee[[0, 2]], sup.hip[[0, 2]], sw.hip[[0, 2]], sw.knee[[0, 2]]]
    link = np.array([sup.knee[[0, 2]] - A, sup.hip[[0, 2]] - sup.knee[[0, 2]], [0.0, 0.0],
                     sw.knee[[0, 2]] - sw.hip[[0, 2]], sw.ankle[[0, 2]] - sw.knee[[0, 2]]])
    mass = np.zeros(5)
    first = np.zeros((5, 2))
    second = np.zeros(5)   # Σ m r² about the origin (x, z) plus own inertia of rotating bodies
    foot = np.zeros(2)
    moment = 0.0
    for jid in range(1, model.njoints):
        inertia = model.inertias[jid]
        m = float(inertia.mass)
        if m <= 0:
            continue
        M_ = data.oMi[jid]
        r = (M_.rotation @ inertia.lever + M_.translation)[[0, 2]]
        moment += m * g * (r[0] - A[0])
        role, translating = _body_role(sup, sw, jid)
        if role is None:
            continue
        if translating:
            foot += m * (r - sw.ankle[[0, 2]])
            r = sw.ankle[[0, 2]]          # flat swing foot: a point mass riding on the ankle
            I_yy = 0.0
        else:
            I_yy = float((M_.rotation @ inertia.inertia @ M_.rotation.T)[1, 1])
        mass[role] += m
        first[role] += m * r
        second[role] += m * (r @ r) + I_yy
    com_abs = first / mass[:, None]
    inertia_c = second - mass * np.einsum("ix,ix->i", com_abs, com_abs)
    com = com_abs - np.array(proximal)
    return FiveLink(mass=mass, com=com, link=link, inertia=inertia_c, total_mass=robot.mass,
                    static_moment=float(moment), gravity=g, foot_moment=foot)


# ============================================================================ pinocchio cross-checks

PLANAR_PARENT = (None, 0, 1, 2, 3)   # link k's joint hangs from link PLANAR_PARENT[k]'s (the swing thigh: the trunk)


def planar_model(p: FiveLink, *, floating: bool = False) -> pin.Model:
    """The lumped model as a planar pinocchio tree of ``JointModelRY`` joints (docs/planner-math.md §B1), on the
    support ankle fixed — or, with ``floating``, on a free planar root there (x and z translations first)."""
    model = pin.Model()
    model.gravity.linear = np.array([0.0, 0.0, -p.gravity])
    root = 0
    for axis, joint in (("x", pin.JointModelPX()), ("z", pin.JointModelPZ())) if floating else ():
        root = model.addJoint(root, joint, pin.SE3.Identity(), axis)
    # joint k sits at the lower end of link k; its placement is relative to the parent joint
    offsets = [np.zeros(2), p.link[0], p.link[1], np.zeros(2), p.link[3]]
    ids: list[int] = []
    for k in range(5):
        parent = root if PLANAR_PARENT[k] is None else ids[PLANAR_PARENT[k]]
        placement = pin.SE3(np.eye(3), np.array([offsets[k][0], 0.0, offsets[k][1]]))
        jid = model.addJoint(parent, pin.JointModelRY(), placement, f"j{k + 1}")
        lever = np.array([p.com[k][0], 0.0, p.com[k][1]])
        model.appendBodyToJoint(jid, pin.Inertia(float(p.mass[k]), lever, np.eye(3) * p.inertia[k]), pin.SE3.Identity())
        ids.append(jid)
    return model


def planar_coefficients(p: FiveLink, eps: float = 1e-6) -> Coefficients:
    """a, b, c_m, d_g from ``crba`` and the gravity derivative of :func:`planar_model` (docs/planner-math.md §B1)."""
    model = planar_model(p)
    data = model.createData()
    q0 = np.zeros(5)
    M0 = pin.crba(model, data, q0).copy()
    M0 = np.triu(M0) + np.triu(M0, 1).T
    Gq = np.zeros((5, 5))
    for k in range(5):
        dq = np.zeros(5)
        dq[k] = eps
        gp = pin.computeGeneralizedGravity(model, data, q0 + dq).copy()
        gm = pin.computeGeneralizedGravity(model, data, q0 - dq).copy()
        Gq[:, k] = (gp - gm) / (2 * eps)
    E = np.array([1.0, 0.0, -1.0, -1.0, 0.0])
    F = np.array([0.0, 0.0, 0.0, 0.0, 1.0])
    g_static = -float(pin.computeGeneralizedGravity(model, data, q0)[0])
    return Coefficients(a=float(M0[0] @ E), b=float(-Gq[0] @ E), c_m=float(-M0[0] @ F), d_g=float(Gq[0] @ F),
                        g0=g_static)


def constrained_configuration(robot: Robot, support: str, theta1_: float, phi: float) -> np.ndarray:
    """Pinocchio configuration of ``robot`` on its ``support`` sole (kept at its zero-pose place, flat),
    with θ = (θ1, θ1, 0, θ1, θ1 − φ) (Constraints 2–3, Eqs. 10–11)."""
    theta = np.array([[theta1_, theta1_, 0.0, theta1_, theta1_ - phi]])
    q = single_support_joints(robot, support, theta)
    sole = leg_layout(robot, support).sole
    base = base_on_support(robot, q, support, np.eye(3)[None], sole[None])
    return np.concatenate([base[0, :3], base[0, [4, 5, 6, 3]], q[0]])


def robot_coefficients(robot: Robot, support: str = "left", eps: float = 1e-6) -> Coefficients:
    """a, b, c_m, d_g, g0 of the whole robot model, linearised along the constraints (module docstring)."""
    model = robot.model
    data = model.createData()
    M = robot.mass
    g = float(-model.gravity.linear[2])
    q0 = constrained_configuration(robot, support, 0.0, 0.0)
    ankle = leg_layout(robot, support).ankle

    def tangent(d1: float, dphi: float) -> np.ndarray:
        qp = constrained_configuration(robot, support, eps * d1, eps * dphi)
        qm = constrained_configuration(robot, support, -eps * d1, -eps * dphi)
        return pin.difference(model, qm, qp) / (2 * eps)

    def ankle_momentum(v: np.ndarray) -> float:
        pin.computeCentroidalMomentum(model, data, q0, v)
        h = data.hg
        c = data.com[0]
        return float(h.angular[1] + np.cross(c - ankle, h.linear)[1])

    def com_x(d1: float, dphi: float) -> float:
        return float(pin.centerOfMass(model, data, constrained_configuration(robot, support, d1, dphi))[0])

    v1, vphi = tangent(1.0, 0.0), tangent(0.0, 1.0)
    a = ankle_momentum(v1)
    c_m = -ankle_momentum(vphi)
    b = M * g * (com_x(eps, 0.0) - com_x(-eps, 0.0)) / (2 * eps)
    d_g = -M * g * (com_x(0.0, eps) - com_x(0.0, -eps)) / (2 * eps)
    g0 = M * g * (com_x(0.0, 0.0) - ankle[0])
    return Coefficients(a=a, b=float(b), c_m=c_m, d_g=float(d_g), g0=float(g0))
