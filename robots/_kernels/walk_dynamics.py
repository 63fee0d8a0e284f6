"""Inverse dynamics of a sampled walk, frames on the last axis: the ground's wrench on the soles.

The total wrench the ground supplies (the Newton–Euler forward pass of
``robots._kernels.newton_euler``) goes to the support foot, or in double
support is shared between the feet by :func:`split_wrench`; each foot's
wrench is then taken off its sole link in the backward pass.
``robots.dynamics`` states the rule and holds the public functions.
"""
from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from gait_designer.robots._kernels import compiled
from gait_designer.robots._kernels import stacked as bt
from gait_designer.robots._kernels.finite_differences import check_step
from gait_designer.robots._kernels.link_terms import link_terms
from gait_designer.robots._kernels.newton_euler import backward_pass, forward_pass, subtract_wrench, waist_rates
from gait_designer.robots._kernels.tree import KinematicTree, check_inputs, kinematic_tree
from gait_designer.robots.errors import KinematicsError
from gait_designer.robots.model import SIDES, Robot

SUPPORTS = ("left", "right", "double")


def check_support(support: Sequence[str], n: int) -> list[str]:
    """``support`` as a list, one of :data:`SUPPORTS` per frame (KinematicsError else)."""
    s = list(support)
    if len(s) != n:
        raise KinematicsError(f"support must have one entry per frame ({n}), got {len(s)}")
    bad = sorted({x for x in s if x not in SUPPORTS})
    if bad:
        raise KinematicsError(f"support entries must be 'left', 'right' or 'double', got {bad}")
    return s


def split_wrench(force: np.ndarray, moment_o: np.ndarray, sole_l: np.ndarray, sole_r: np.ndarray,
                 zmp: np.ndarray | None) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Share total wrenches (force ``(..., 3)``, moment about the world origin ``(..., 3)``) between two feet.

    Returns (force, moment about its sole centre) ``(..., 3)`` for the left
    and the right foot; ``robots.dynamics`` states the rule.  ``sole_l``,
    ``sole_r (..., 3)`` the sole centres [m]; ``zmp`` is ``(..., 2)`` or None.
    Every leading index is one frame.
    """
    force = np.asarray(force, dtype=float)
    moment_o = np.asarray(moment_o, dtype=float)
    sole_l = np.asarray(sole_l, dtype=float)
    sole_r = np.asarray(sole_r, dtype=float)
    h = 0.5 * (sole_l[..., 2] + sole_r[..., 2])
    if zmp is None:
        fz = force[..., 2]
        up = fz > 1e-9
        safe = np.where(up, fz, 1.0)
        px = np.where(up, (h * force[..., 0] - moment_o[..., 1]) / safe, 0.5 * (sole_l[..., 0] + sole_r[..., 0]))
        py = np.where(up, (moment_o[..., 0] + h * force[..., 1]) / safe, 0.5 * (sole_l[..., 1] + sole_r[..., 1]))
    else:
        z = np.asarray(zmp, dtype=float)
        px, py = z[..., 0], z[..., 1]
    p = np.stack(np.broadcast_arrays(px, py, h), axis=-1)
    d = sole_l - sole_r
    dd = d[..., 0] * d[..., 0] + d[..., 1] * d[..., 1]
    t = (p[..., 0] - sole_r[..., 0]) * d[..., 0] + (p[..., 1] - sole_r[..., 1]) * d[..., 1]
    t = t / np.where(dd < 1e-18, 1.0, dd)
    alpha = np.where(dd < 1e-18, 0.5, np.clip(t, 0.0, 1.0))[..., None]
    return shared_at_cops(alpha, p, force, moment_o, sole_l, sole_r)


def shared_at_cops(alpha, p, force, moment_o, sole_l, sole_r):
    """Left and right wrenches (force, moment about the origin) for the left share ``alpha``.

    Each foot carries its share of the force and of the moment about the ZMP
    ``p``, applied at its own centre of pressure: its sole centre shifted by
    the ZMP's offset from the share-weighted point between the soles.
    Broadcasts over leading frame axes (``alpha`` (..., 1)) or one frame.
    """
    pbar = alpha * sole_l + (1 - alpha) * sole_r
    shift = p - pbar
    n_p = moment_o - np.cross(p, force)
    out = []
    for share in (alpha, 1.0 - alpha):
        f = share * force
        out.append((f, share * n_p + np.cross(shift, f)))
    return out[0][0], out[0][1], out[1][0], out[1][1]


def check_walk_inputs(robot: Robot, base: np.ndarray, q: np.ndarray, dt: float, support: Sequence[str],
                      feet: Mapping[str, np.ndarray], zmp: np.ndarray | None
                      ) -> tuple[KinematicTree, np.ndarray, np.ndarray, float, list[str], np.ndarray | None]:
    """Validated (tree, base, q, dt, support, zmp) of ``robots.dynamics.inverse_dynamics``'s arguments
    (KinematicsError else)."""
    if getattr(robot, "model", None) is None or not hasattr(robot, "legs"):
        raise KinematicsError("inverse_dynamics needs a Robot from load_robot")
    tree = kinematic_tree(robot)
    b, qq = check_inputs(tree, base, q)
    dt = check_step(dt)
    n = b.shape[0]
    sup = check_support(support, n)
    for side in SIDES:
        if side not in feet:
            raise KinematicsError(f"feet must hold '{side}': an (N, 4) array of sole x y z yaw")
        f = np.asarray(feet[side], dtype=float)
        if f.shape != (n, 4) or not np.all(np.isfinite(f)):
            raise KinematicsError(f"feet['{side}'] must be finite with shape ({n}, 4), got {f.shape}")
    zz = None
    if zmp is not None:
        zz = np.asarray(zmp, dtype=float)
        if zz.shape != (n, 2) or not np.all(np.isfinite(zz)):
            raise KinematicsError(f"zmp must be finite with shape ({n}, 2), got {zz.shape}")
    return tree, b, qq, dt, sup, zz


def sole_points(robot: Robot, tree: KinematicTree, R: np.ndarray, p: np.ndarray) -> dict[str, np.ndarray]:
    """World origins ``(3, N)`` of the two sole frames from the joint poses ``R``, ``p`` of
    :func:`robots._kernels.forward.joint_poses`."""
    out = {}
    for side in SIDES:
        fid = robot.legs[side].frame_id
        j = int(tree.frame_parent[fid])
        out[side] = p[j] + bt.mv(R[j], tree.frame_p[fid][:, None])
    return out


def walk_inverse_dynamics(robot: Robot, tree: KinematicTree, terms: Mapping[str, Any], dt: float,
                          support: Sequence[str], zmp: np.ndarray | None
                          ) -> tuple[np.ndarray, np.ndarray, dict[str, np.ndarray]]:
    """``robots.dynamics.inverse_dynamics`` from the per-link terms of :func:`robots._kernels.link_terms.link_terms`.

    ``support`` and ``zmp`` as validated by :func:`check_walk_inputs`.  The
    ground's wrench is taken off the sole links in the backward pass of the
    Newton–Euler recursion, which is ``rnea − Σ J_cᵀ f_c``.  Returns the
    fields of ``InverseDynamics``, frames first: ``tau (N, J)``, ``qdot (N, J)``
    and ``wrenches[side] (N, 6)``.
    """
    R, p = terms["R"], terms["p"]
    n = p.shape[-1]
    w1, wd1, a1 = waist_rates(tree, terms["base"], dt, (terms["base_w"], terms["base_wd"]))
    bw = forward_pass(tree, R, p, terms["q_dot"], terms["q_ddot"], w1, wd1, a1,
                      momentum=(terms["ids"], terms["momentum_rate"]))
    force, moment_o = bw.total()
    sup = np.asarray(support, dtype=object)
    soles = sole_points(robot, tree, R, p)
    wr = {side: np.zeros((6, n)) for side in SIDES}
    for side in SIDES:
        m = sup == side
        if m.any():
            wr[side][:3, m] = force[:, m]
            wr[side][3:, m] = moment_o[:, m] - bt.cross(soles[side][:, m], force[:, m])
    dbl = sup == "double"
    if dbl.any():
        fl, nl, fr, nr = split_wrench(force[:, dbl].T, moment_o[:, dbl].T, soles["left"][:, dbl].T,
                                      soles["right"][:, dbl].T, None if zmp is None else zmp[dbl])
        wr["left"][:3, dbl], wr["left"][3:, dbl] = fl.T, nl.T
        wr["right"][:3, dbl], wr["right"][3:, dbl] = fr.T, nr.T
    for side in SIDES:
        subtract_wrench(bw, int(tree.frame_parent[robot.legs[side].frame_id]), soles[side], wr[side][:3], wr[side][3:])
    _, tau = backward_pass(bw)
    return (np.ascontiguousarray(tau.T), np.ascontiguousarray(terms["q_dot"].T),
            {side: np.ascontiguousarray(w.T) for side, w in wr.items()})



def inverse_dynamics_of_walk(robot: Robot, tree: KinematicTree, base: np.ndarray, q: np.ndarray, dt: float,
                             support: Sequence[str], zmp: np.ndarray | None,
                             terms: Mapping[str, Any] | None = None
                             ) -> tuple[np.ndarray, np.ndarray, dict[str, np.ndarray]]:
    """The fields of ``InverseDynamics`` of the validated walk: by the compiled passes once they are loaded
    (:func:`walk_inverse_dynamics_compiled`), else from the link terms (``terms``, computed when not given)."""
    if compiled.enabled():
        return walk_inverse_dynamics_compiled(robot, tree, base, q, dt, support, zmp)
    if terms is None:
        terms = link_terms(tree, base, q, dt, scratch=True)
    return walk_inverse_dynamics(robot, tree, terms, dt, support, zmp)


def walk_inverse_dynamics_compiled(robot: Robot, tree: KinematicTree, base: np.ndarray, q: np.ndarray, dt: float,
                                   support: Sequence[str], zmp: np.ndarray | None
                                   ) -> tuple[np.ndarray, np.ndarray, dict[str, np.ndarray]]:
    """:func:`walk_inverse_dynamics` with the compiled passes (:mod:`.compiled_dynamics`); the validated
    ``base (N, 7)``, ``q (N, J)`` instead of the link terms.  The same rule for the feet's wrenches."""
    from gait_designer.robots._kernels import compiled_dynamics

    fids = [robot.legs[side].frame_id for side in SIDES]
    soles = tuple((int(tree.frame_parent[f]), np.asarray(tree.frame_p[f], dtype=float)) for f in fids)
    F, M, P, U, qd, S, total = compiled_dynamics.body_wrenches(tree, np.ascontiguousarray(base),
                                                               np.ascontiguousarray(q), dt, soles)
    force = total[:, :3]
    moment_o = total[:, 3:] + np.cross(P[:, 1], force)
    sup = np.asarray(support, dtype=object)
    n = base.shape[0]
    wr = {side: np.zeros((n, 6)) for side in SIDES}
    for k, side in enumerate(SIDES):
        m = sup == side
        wr[side][m, :3] = force[m]
        wr[side][m, 3:] = moment_o[m] - np.cross(S[m, k], force[m])
    dbl = sup == "double"
    if dbl.any():
        at = None if zmp is None else zmp[dbl]
        fl, nl, fr, nr = split_wrench(force[dbl], moment_o[dbl], S[dbl, 0], S[dbl, 1], at)
        wr["left"][dbl, :3], wr["left"][dbl, 3:] = fl, nl
        wr["right"][dbl, :3], wr["right"][dbl, 3:] = fr, nr
    for k, side in enumerate(SIDES):
        body = soles[k][0]
        F[:, body] -= wr[side][:, :3]
        M[:, body] -= wr[side][:, 3:] + np.cross(S[:, k] - P[:, 1], wr[side][:, :3])
    tau = compiled_dynamics.joint_forces(tree, F, M, P, U)
    return tau, qd, wr
