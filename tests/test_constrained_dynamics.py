"""Furuta Eqs. 3–5 (the double support's constrained dynamics, the touch-down impact) against the planned walks."""
import numpy as np
import pinocchio as pin
import pytest

from gait_designer.planners import plan
from gait_designer.robots import load_robot
from gait_designer.robots.constrained_dynamics import (
    constrained_acceleration,
    contact_terms,
    impact,
    integrate_constrained,
)
from gait_designer.robots.dynamics import generalized_motion, inverse_dynamics
from gait_designer.robots.rotations import base_to_pinocchio

BOTH = ("left", "right")


@pytest.fixture(scope="module")
def mk3_double():
    robot = load_robot("mk3")
    p = plan(robot, "double-support")
    qp, v, a = generalized_motion(robot, p.base, p.q, p.dt)
    tau = inverse_dynamics(robot, p.base, p.q, p.dt, p.support, p.feet, p.zmp_ref).tau
    u = np.hstack([np.zeros((p.n, 6)), tau])
    ds = np.flatnonzero(p.support == "double")
    runs = [r for r in np.split(ds, np.flatnonzero(np.diff(ds) > 1) + 1) if r[0] > 0 and r[-1] < p.n - 1]
    return robot, p, qp, v, a, u, runs


def test_eq4_holds_the_soles_and_eq5_stops_them_losing_energy():
    """Γ of Eq. 4 makes the soles' acceleration vanish for any actuator force; Eq. 5 leaves them at rest and
    takes kinetic energy, never gives it (an inelastic contact)."""
    robot = load_robot("mk3")
    rng = np.random.default_rng(7)
    q = pin.neutral(robot.model)
    q[7:] = rng.uniform(-0.3, 0.3, robot.model.nq - 7)
    v = rng.normal(size=robot.model.nv)
    terms = contact_terms(robot, q, v, BOTH)
    u = np.concatenate([np.zeros(6), rng.normal(size=robot.model.nv - 6)])
    acc, gamma = constrained_acceleration(terms, u)
    assert np.abs(terms.E @ acc + terms.drift).max() < 1e-8                         # the soles held (Eq. 4)
    # the same acceleration and forces from the KKT system [A −Eᵀ; E 0] solved at once (Eq. 4 eliminates Γ)
    kkt = np.block([[terms.A, -terms.E.T], [terms.E, np.zeros((12, 12))]])
    ref = np.linalg.solve(kkt, np.concatenate([u - terms.b, -terms.drift]))
    assert np.abs(ref[:robot.model.nv] - acc).max() < 1e-8 and np.abs(ref[robot.model.nv:] - gamma).max() < 1e-6
    after = impact(terms, v)
    assert np.abs(terms.E @ after).max() < 1e-9
    assert 0.5 * after @ terms.A @ after < 0.5 * v @ terms.A @ v


def test_double_support_follows_the_constrained_dynamics(mk3_double):
    """Strategy III's double supports (closed-chain IK with both soles fixed) are the motion Eqs. 3–4 give:
    with the plan's joint torques the constrained accelerations equal the planned ones (within 1 %), and the
    dynamics integrated from the plan's state follow the planned waist within 0.2 mm and the joints within
    0.01 rad over each double support; both soles press on the floor throughout (each sole's normal force of Γ
    carries more than 5 % of the weight)."""
    robot, p, qp, v, a, u, runs = mk3_double
    assert len(runs) >= 3
    for run in runs[:3]:
        i0, i1 = int(run[0]) + 2, int(run[-1]) - 2          # the stencil's frames across a touch-down left out
        for t in range(i0, i1 + 1):
            acc, _ = constrained_acceleration(contact_terms(robot, qp[t], v[t], BOTH), u[t])
            assert np.abs(acc - a[t]).max() < 0.01 * np.abs(a[t]).max()

        def torque(tt, i0=i0, i1=i1):
            k = min(int(tt / p.dt), i1 - i0 - 1)
            f = tt / p.dt - k
            return (1 - f) * u[i0 + k] + f * u[i0 + k + 1]

        ts, qs, normals = integrate_constrained(robot, qp[i0], v[i0], torque, (i1 - i0) * p.dt, BOTH,
                                                step=p.dt / 5)
        frames = qs[::5]
        assert np.abs(frames[:, :3] - qp[i0:i1 + 1, :3]).max() < 2e-4
        assert np.abs(frames[:, 7:] - qp[i0:i1 + 1, 7:]).max() < 0.01
        weight = 9.81 * sum(i.mass for i in robot.model.inertias)
        assert normals.min() > 0.05 * weight and normals.sum(axis=1).max() < 1.5 * weight


def _touchdowns(robot, p):
    """(frame, v⁻, v⁺ of the plan) at every touch-down, by one-sided second-order differences on the manifold."""
    model = robot.model
    qp = base_to_pinocchio(p.base, p.q)
    qp[:, 3:7] /= np.linalg.norm(qp[:, 3:7], axis=1, keepdims=True)
    d = lambda i, j: pin.difference(model, qp[i], qp[j])  # noqa: E731
    out = []
    for t in range(3, p.n - 3):
        if p.support[t] != p.support[t - 1] and p.support[t - 1] != "double":
            v_minus = (3 * d(t - 1, t) - d(t - 2, t - 1)) / (2 * p.dt)
            v_plus = (4 * d(t, t + 1) - d(t, t + 2)) / (2 * p.dt)
            out.append((t, qp[t], v_minus, v_plus))
    return out


def test_strategy_iii_lands_softly_so_the_impact_model_changes_nothing(mk3_double):
    """Eq. 5 at each touch-down of strategy III: the swing sole arrives at rest (progress 6s² − 8s³ + 3s⁴), so
    the impulse that stops it is nil — the velocity Eq. 5 gives is the plan's own after the touch-down, within
    1 mm/s at the COG and 0.05 rad/s at the joints."""
    robot, p, *_ = mk3_double
    model, data = robot.model, robot.model.createData()
    downs = _touchdowns(robot, p)
    assert len(downs) >= 6
    for _, q, v_minus, v_plus in downs:
        terms = contact_terms(robot, q, v_minus, BOTH, data)
        assert np.abs(terms.E @ v_minus).max() < 2e-3                     # the landing sole's speed [m/s]
        v_eq5 = impact(terms, v_minus)
        com_speed = []
        for w in (v_eq5, v_plus):
            pin.centerOfMass(model, data, q, w)
            com_speed.append(data.vcom[0].copy())
        assert np.linalg.norm(com_speed[0] - com_speed[1]) < 1e-3
        assert np.abs(v_eq5[6:] - v_plus[6:]).max() < 0.05
