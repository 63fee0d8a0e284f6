"""The 5-link virtual inverted pendulum (Furuta Eqs. 2, 12–24), the cubic of Eq. 29 and the lateral pendulum
(Eqs. 25–28)."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from gait_designer.planners.common import polynomials as cu
from gait_designer.planners.furuta import five_link as fl
from gait_designer.planners.furuta import lateral_pendulum as la
from gait_designer.robots import load_robot


def _rel(a: float, b: float) -> float:
    return abs(a - b) / max(abs(a), abs(b), 1e-12)


@pytest.mark.parametrize("name", ["mk1", "mk3", "mk5"])
def test_eq13_matches_planar_pinocchio_model(name):
    """Eq. 13's a, b, c, d from the named entries of M and G equal crba + gravity derivative of a JointModelRY tree."""
    p = fl.five_link_from_robot(load_robot(name), "left")
    analytic = fl.coefficients(p, flat_foot=False)
    numeric = fl.planar_coefficients(p)
    for key in ("a", "b", "c_m", "d_g"):
        assert _rel(getattr(analytic, key), getattr(numeric, key)) < 1e-6, key


@pytest.mark.parametrize("name,side", [("mk3", "left"), ("mk5", "right"), ("hoap1", "left")])
def test_lumped_model_matches_whole_robot_linearisation(name, side):
    """The lumped model (with the flat swing foot's momentum) equals pinocchio's linearisation of every body."""
    robot = load_robot(name)
    lumped = fl.coefficients(fl.five_link_from_robot(robot, side))
    whole = fl.robot_coefficients(robot, side)
    for key in ("a", "b", "d_g"):
        assert _rel(getattr(lumped, key), getattr(whole, key)) < 1e-5, key
    assert abs(lumped.c_m - whole.c_m) < 1e-6 * lumped.a
    assert abs(lumped.g0 - whole.g0) < 1e-6


def test_paper_entries_structure(mk3):
    """M is symmetric with M34 = M35 = 0 (Eq. 2); γ4, γ5 < 0 (a hanging swing leg is stable); b > 0."""
    p = fl.five_link_from_robot(mk3)
    M = fl.mass_matrix(p)
    assert np.allclose(M, M.T)
    assert M[2, 3] == 0.0 and M[2, 4] == 0.0
    gamma = fl.paper_entries(p)["gamma"]
    assert gamma[0] > 0 and gamma[1] > 0 and gamma[3] < 0 and gamma[4] < 0
    assert np.all(np.linalg.eigvalsh(M) > 0)


def test_printed_eq12_forcing_equals_note_form(mk3):
    """c − d sin²(et) of Eq. 12 (c, d of Eq. 13) equals c_m φ̈ − d_g φ with φ = θ5s sin²(et)."""
    coef = fl.coefficients(fl.five_link_from_robot(mk3))
    T, t5 = 0.6, 0.5
    q = fl.eq13(coef, t5, T)
    t = np.linspace(0, T, 31)
    phi, _, ddphi = fl.swing_flexion(t5, T, t)
    assert np.allclose(q["c"] - q["d"] * np.sin(q["e"] * t) ** 2, coef.c_m * ddphi - coef.d_g * phi, atol=1e-12)


def test_closed_form_solves_the_ode(mk3):
    """Eq. 15 (with Eqs. 16–20) agrees with a numerical integration of Eq. 12."""
    coef = fl.coefficients(fl.five_link_from_robot(mk3))
    T, t5, th0, w0 = 0.6, 0.45, -0.08, 0.9

    def rhs(t, y):
        phi, _, ddphi = fl.swing_flexion(t5, T, t)
        return [y[1], (coef.b * y[0] + coef.c_m * ddphi - coef.d_g * phi + coef.g0) / coef.a]

    sol = solve_ivp(rhs, (0, T), [th0, w0], rtol=1e-11, atol=1e-13, dense_output=True)
    t = np.linspace(0, T, 13)
    th, dth, _ = fl.theta1(coef, t5, T, th0, w0, t)
    assert np.allclose(th, sol.sol(t)[0], atol=1e-8)
    assert np.allclose(dth, sol.sol(t)[1], atol=1e-7)


@pytest.mark.parametrize("sigma", [0.0, 0.5, 1.0, 1.3])
def test_eq23_initial_speed_gives_sigma(mk3, sigma):
    """With the speed of Eq. 23 (constant −2(K1 − K2)), θ1(T) = −σ θ1s: the reading of Eq. 21 implemented."""
    coef = fl.coefficients(fl.five_link_from_robot(mk3))
    T, t5, th1s = 0.6, 0.5, -0.1
    w = fl.required_initial_speed(coef, t5, T, th1s, sigma)
    th, _, _ = fl.theta1(coef, t5, T, th1s, w, np.array([T]))
    assert th[0] == pytest.approx(-sigma * th1s, abs=1e-10)


def test_state_at_later_time_continues_the_same_solution(mk3):
    coef = fl.coefficients(fl.five_link_from_robot(mk3))
    T, t5 = 0.6, 0.4
    a = fl.theta1(coef, t5, T, -0.1, 1.0, np.array([0.2, 0.5]))
    b = fl.theta1(coef, t5, T, float(a[0][0]), float(a[1][0]), np.array([0.5]), t0=0.2)
    assert a[0][1] == pytest.approx(b[0][0], abs=1e-12)


def test_kicked_step_reaches_its_end_and_moves_the_zmp_back(mk3):
    """The push of Eq. 24 as an ankle moment pulse: the step still ends at θe, the speed is continuous."""
    coef = fl.coefficients(fl.five_link_from_robot(mk3))
    T, t5, tk = 0.6, 0.5, 0.08
    uk, traj = fl.kicked_step(coef, t5, T, -0.11, 0.8, 0.11, tk)
    th, dth, _ = traj(np.array([0.0, tk - 1e-7, tk + 1e-7, T]))
    assert th[0] == pytest.approx(-0.11) and dth[0] == pytest.approx(0.8)
    assert th[-1] == pytest.approx(0.11, abs=1e-10)
    assert dth[1] == pytest.approx(dth[2], abs=1e-5)
    assert uk > 0      # speeding up: the floor pushes behind the ankle
    # Eq. 24: the push is linear in the missing speed, u_k = γ (θ̇1s − θ̇1(0)), γ the same for any step
    gamma = fl.kick_gain(coef, t5, T, tk)
    for th1s, w_nat, th_end in ((-0.11, 0.8, 0.11), (-0.05, 0.3, 0.07), (-0.02, 1.1, 0.0)):
        w_req = fl.initial_speed(coef, t5, T, th1s, th_end)
        u, _ = fl.kicked_step(coef, t5, T, th1s, w_nat, th_end, tk)
        assert u == pytest.approx(gamma * (w_req - w_nat), rel=1e-7, abs=1e-12)


def test_cubic_and_quintic_boundaries():
    t = np.array([0.0, 0.7])
    th, w, _ = cu.cubic(np.array([0.1, -0.2]), np.array([1.0, 0.0]), np.array([0.3, 0.4]), np.array([-0.5, 2.0]),
                        0.7, t)
    assert np.allclose(th[0], [0.1, -0.2]) and np.allclose(th[1], [0.3, 0.4])
    assert np.allclose(w[0], [1.0, 0.0]) and np.allclose(w[1], [-0.5, 2.0])
    x, v, a = cu.quintic((0.0, 1.0, -2.0), (0.5, 0.0, 3.0), 0.5, np.array([0.0, 0.5]))
    assert np.allclose(x.ravel(), [0.0, 0.5]) and np.allclose(v.ravel(), [1.0, 0.0])
    assert np.allclose(a.ravel(), [-2.0, 3.0])


def test_lateral_pendulum_eq25(mk3):
    """Eq. 25: the leg is vertical at both ends of the step, and ψ = φ1 + q_m obeys ψ̈ = α² ψ."""
    lat = la.lateral_model(mk3, "left", la.KAPPA_EQ31)
    T = 0.6
    t = np.linspace(0, T, 25)
    phi, dphi, ddphi = la.pendulum_roll(lat.q_m, lat.alpha, T, t)
    assert abs(phi[0]) < 1e-12 and abs(phi[-1]) < 1e-12
    assert np.allclose(ddphi, lat.alpha ** 2 * (phi + lat.q_m))
    assert dphi[0] == pytest.approx(-la.exchange_rate(lat.q_m, lat.alpha, T))
    # the centre of mass seen from the ankle leans inwards by q_m when the leg is vertical
    assert 0.0 < lat.q_m < math.atan2(mk3.tread, lat.height)


def test_lateral_model_sides_mirror(mk3):
    left, right = la.lateral_model(mk3, "left"), la.lateral_model(mk3, "right")
    assert left.alpha == pytest.approx(right.alpha, rel=1e-6) and left.q_m == pytest.approx(right.q_m, rel=1e-6)


def test_stamping_roll_hits_table2_states():
    """Table 2: exchange (0°, 109°/s) → mid-step (−12.5°, at rest) → exchange."""
    T = 0.6
    lean, rate = math.radians(-12.5), math.radians(109.0)
    phi, dphi, _ = la.stamping_roll(lean, rate, T, np.array([0.0, T / 2, T - 1e-12]))
    assert phi[0] == pytest.approx(0.0) and dphi[0] == pytest.approx(-rate)
    assert phi[1] == pytest.approx(lean) and dphi[1] == pytest.approx(0.0, abs=1e-9)
    assert phi[2] == pytest.approx(0.0, abs=1e-9) and dphi[2] == pytest.approx(rate, rel=1e-6)
    rel = la.relative_angles(np.array([lean]), la.KAPPA_EQ31)
    assert math.degrees(rel[1][0]) == pytest.approx(77.5) and math.degrees(rel[2][0]) == pytest.approx(167.5)
