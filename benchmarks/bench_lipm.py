"""One walk two ways: ``sway`` against a LIPM-QP walk generator with one IK step per frame (PlaCo's approach).

The walk: Mk.3, 10 steps of 40 mm, 0.5 s per step, 20 % double support, COG
0.16 m, 10 ms frames.  Both use the same footsteps, soles and reference ZMP
(those of the ``sway`` plan).

* **LIPM-QP** — the linear inverted pendulum of height h, per horizontal
  axis: minimise Σ (p_k − p_ref,k)² + λ Σ (D³c)_k² over the COG samples c,
  with the ZMP p = c − (h/g) D²c (the cart-table model, D the difference
  operator over dt), a banded quadratic programme whose normal equations
  scipy solves at once; the ZMP-in-the-sole inequalities of the generator do
  not bind on this walk (the reference runs through the sole centres), so
  the unconstrained solution is the QP's.  Then, as PlaCo's kinematics
  solver, **one** damped least-squares step per frame on the stacked tasks
  (centre of mass, both soles' 6-D poses, the waist's orientation) with
  pinocchio's frame and centre-of-mass Jacobians, warm-started from the
  previous frame.
* **sway** — :func:`gait_designer.planners.plan` (its joint table is ``q``).

Each prints its median time and its multi-body ZMP error (the ZMP of the
joint motion, Kurazume Eqs. 7–8, against the reference; largest over the
walk).  Aim: sway ≤ 30 ms, at least twice as fast as LIPM-QP, error ≤ 0.2 mm.

    python -m benchmarks.bench_lipm [--repeat N]
"""
from __future__ import annotations

import argparse
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
import scipy.linalg

from benchmarks.harness import median_time, print_table
from gait_designer.planners import GaitPlan, plan
from gait_designer.robots import Robot, load_robot, multibody_zmp
from gait_designer.robots.rotations import base_to_pinocchio

WALK = {"n_steps": 10, "step_length": 0.04, "step_period": 0.5, "double_support_ratio": 0.2, "com_height": 0.16,
        "dt": 0.01}
JERK_WEIGHT = 1e-10        # [m² s⁶ / m²] λ: the ZMP tracks the reference to the millimetre
DAMPING = 1e-6             # [-] of the least-squares IK step
AIM_S, AIM_RATIO, AIM_ERROR_M = 0.030, 2.0, 0.2e-3


def sway_walk(robot: Robot) -> GaitPlan:
    """The walk planned by ``sway``."""
    return plan(robot, "sway", dict(WALK))


def lipm_qp_com(zmp_ref: np.ndarray, h: float, dt: float, g: float = 9.81, jerk: float = JERK_WEIGHT) -> np.ndarray:
    """COG ``(N, 2)`` [m] of the cart-table model tracking ``zmp_ref (N, 2)``: min |c − (h/g) D²c − p_ref|² + λ|D³c|²,
    the first and last samples held at rest (one banded solve per axis)."""
    n = zmp_ref.shape[0]
    k = h / (g * dt * dt)
    A = np.zeros((n, n))                       # p = A c: c_t − k (c_{t+1} − 2 c_t + c_{t−1}), ends at rest
    idx = np.arange(1, n - 1)
    A[idx, idx - 1] = -k
    A[idx, idx] = 1 + 2 * k
    A[idx, idx + 1] = -k
    A[0, 0] = A[-1, -1] = 1.0
    D3 = np.diff(np.eye(n), 3, axis=0) / dt ** 3
    H = A.T @ A + jerk * D3.T @ D3             # symmetric, bandwidth 3
    band = np.zeros((4, n))
    for d in range(4):
        band[3 - d, d:] = np.diagonal(H, d)
    return np.column_stack([scipy.linalg.solveh_banded(band, A.T @ zmp_ref[:, i]) for i in range(2)])


@dataclass(frozen=True)
class LipmWalk:
    base: np.ndarray
    q: np.ndarray


def one_step_ik(robot: Robot, com: np.ndarray, feet: dict[str, np.ndarray], base0: np.ndarray,
                q0: np.ndarray) -> LipmWalk:
    """One damped least-squares step per frame toward the COG ``com (N, 3)``, the soles' poses (``feet[side]
    (N, 4)`` x y z yaw, flat) and an upright waist facing the soles' mean yaw, from the previous frame's answer."""
    model = robot.model
    data = model.createData()
    fids = [robot.legs[s].frame_id for s in ("left", "right")]
    waist = 1
    x = base_to_pinocchio(base0[:1], q0[:1])[0]
    n = com.shape[0]
    qs = np.empty((n, model.nq))
    for t in range(n):
        pin.forwardKinematics(model, data, x)
        pin.updateFramePlacements(model, data)
        c = pin.centerOfMass(model, data, x, False)
        rows = [pin.jacobianCenterOfMass(model, data, x, False)]
        errs = [com[t] - c]
        yaw = np.arctan2(sum(np.sin(feet[s][t, 3]) for s in feet), sum(np.cos(feet[s][t, 3]) for s in feet))
        for fid, side in zip(fids, ("left", "right")):
            target = pin.SE3(pin.rpy.rpyToMatrix(0.0, 0.0, feet[side][t, 3]), feet[side][t, :3])
            err = pin.log6(data.oMf[fid].actInv(target)).vector
            rows.append(pin.computeFrameJacobian(model, data, x, fid, pin.LOCAL))
            errs.append(err)
        Rw = data.oMi[waist].rotation
        rows.append(pin.computeJointJacobian(model, data, x, waist)[3:])
        errs.append(pin.log3(Rw.T @ pin.rpy.rpyToMatrix(0.0, 0.0, yaw)))          # local, as the Jacobian
        J = np.vstack(rows)
        e = np.concatenate(errs)
        dv = J.T @ np.linalg.solve(J @ J.T + DAMPING * np.eye(J.shape[0]), e)
        x = pin.integrate(model, x, dv)
        qs[t] = x
    base = np.column_stack([qs[:, :3], qs[:, 6:7], qs[:, 3:6]])      # x y z, then w x y z
    return LipmWalk(base=base, q=qs[:, 7:])


def lipm_qp_walk(robot: Robot, ref: GaitPlan) -> LipmWalk:
    """The LIPM-QP walk on ``ref``'s footsteps (its reference ZMP, soles, COG height and first pose)."""
    h = float(ref.params["com_height"])
    xy = lipm_qp_com(np.asarray(ref.zmp_ref), h, ref.dt)
    com = np.column_stack([xy, np.full(xy.shape[0], h)])
    feet = {s: np.asarray(v) for s, v in ref.feet.items()}
    return one_step_ik(robot, com, feet, np.asarray(ref.base), np.asarray(ref.q))


def zmp_error(robot: Robot, base: np.ndarray, q: np.ndarray, zmp_ref: np.ndarray, dt: float) -> float:
    """Largest distance [m] between the multi-body ZMP of (base, q) and the reference."""
    return float(np.linalg.norm(multibody_zmp(robot, base, q, dt) - zmp_ref, axis=1).max())


def measure(repeat: int = 15) -> dict[str, float]:
    """Median and p95 [s] of both, and their ZMP errors [m]."""
    robot = load_robot("mk3")
    ref = sway_walk(robot)
    sway_t = median_time(lambda: sway_walk(robot), repeat=repeat)
    lipm_t = median_time(lambda: lipm_qp_walk(robot, ref), repeat=max(3, repeat // 3))
    walk = lipm_qp_walk(robot, ref)
    return {"sway": sway_t[0], "sway_p95": sway_t[1], "lipm": lipm_t[0], "lipm_p95": lipm_t[1],
            "sway_error": zmp_error(robot, ref.base, ref.q, ref.zmp_ref, ref.dt),
            "lipm_error": zmp_error(robot, walk.base, walk.q, ref.zmp_ref, ref.dt), "frames": float(ref.n)}


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=15)
    args = ap.parse_args(argv)
    m = measure(args.repeat)
    rows = [["sway (plan + joint table)", f"{m['sway'] * 1e3:.1f}", f"{m['sway_p95'] * 1e3:.1f}",
             f"{m['sway_error'] * 1e3:.2f}"],
            ["LIPM-QP + one IK step per frame", f"{m['lipm'] * 1e3:.1f}", f"{m['lipm_p95'] * 1e3:.1f}",
             f"{m['lipm_error'] * 1e3:.2f}"]]
    print_table(f"one walk two ways (mk3, {int(m['frames'])} frames)", ["generator", "median ms", "p95 ms",
                                                                       "ZMP error mm"], rows)
    print(f"LIPM-QP / sway = {m['lipm'] / m['sway']:.2f} (aim ≥ {AIM_RATIO:g}); sway aim {AIM_S * 1e3:.0f} ms, "
          f"error aim {AIM_ERROR_M * 1e3:.1f} mm")


if __name__ == "__main__":
    main()
