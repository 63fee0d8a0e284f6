"""The standing pose the planners start from, and its COG height: the robot.toml's ``[stand]``, else derived.

A robot folder may give ``[stand] com_height``; when it does not, the same
quantity is derived from the model, whatever its joint axes and names:

* the zero pose with the waist at the origin fixes each sole's pose (flat,
  as the URDF's zero pose stands) and each leg's hip centre H and ankle
  centre A (``robots.ik.leg_geometry``: where the hip axes and the ankle
  axes meet);
* the waist is lowered straight down by Δ, the soles staying put, until the
  hip–ankle distance is ``STAND_RATIO`` of the stretched one:

      √(h² + (v − Δ)²) = r · d0,   Δ = v − √((r d0)² − h²)                  (S1)

  (d0 = |H − A|, v and h its vertical and horizontal parts at the zero pose,
  r = ``STAND_RATIO``; the mean Δ of the two legs);
* both legs are solved for their soles by ``robots.ik.leg_ik`` (any axis
  signs and orders), every other joint held at zero;
* the COG height is the centre of mass's height over the lower sole.

``scripts/build_models.py`` computes the shipped robots' ``[stand]
com_height`` with the same ratio from their own crouch
(``robots.geometry.crouch_com_height``), so both readings agree within a
fraction of a millimetre there (a test checks it).
"""
from __future__ import annotations

import math

import numpy as np

from gait_designer.robots.errors import RobotError
from gait_designer.robots.ik import leg_geometry, leg_ik
from gait_designer.robots.kinematics import center_of_mass, frame_poses
from gait_designer.robots.model import SIDES, Robot

__all__ = ["STAND_RATIO", "stand_com_height", "stand_configuration"]

STAND_RATIO = 0.93   # [-] hip-to-ankle distance of the standing pose over the stretched leg's
_CACHE: dict[tuple[int, float], tuple[object, float]] = {}   # (model id, ratio) → (model, height)


def _lowering(robot: Robot, ratio: float) -> float:
    """Δ [m] of Eq. S1, the mean over both legs."""
    drops = []
    for side in SIDES:
        geo = leg_geometry(robot, side)
        d = np.asarray(geo.hip, dtype=float) - np.asarray(geo.ankle, dtype=float)
        v, h = float(d[2]), float(np.hypot(d[0], d[1]))
        reach = ratio * float(np.linalg.norm(d))
        if v <= 0 or reach <= h:
            raise RobotError(f"the {side} leg does not stand below its hip at the zero pose (hip–ankle "
                             f"{1000 * v:.1f} mm vertical, {1000 * h:.1f} mm horizontal); give [stand] com_height "
                             "in robot.toml", path=robot.toml_path, key="stand.com_height")
        drops.append(v - math.sqrt(reach * reach - h * h))
    return float(np.mean(drops))


def stand_configuration(robot: Robot, ratio: float = STAND_RATIO) -> tuple[np.ndarray, np.ndarray]:
    """Waist pose ``(7,)`` (x y z qw qx qy qz, soles on the floor z = 0) and joint angles ``(J,)`` [rad]
    of the standing pose of Eq. S1 (module docstring)."""
    if not 0.0 < ratio <= 1.0:
        raise ValueError(f"ratio {ratio!r}: expected 0 < ratio <= 1 (hip-to-ankle distance over the stretched leg)")
    zero_base = np.array([[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0]])
    q = np.zeros((1, robot.dof))
    ids = [robot.legs[side].frame_id for side in SIDES]
    R, p = frame_poses(robot, ids, zero_base, q)
    base = zero_base.copy()
    base[0, 2] = -_lowering(robot, ratio)
    for k, side in enumerate(SIDES):
        sol = leg_ik(robot, side, base, p[:, k], R[:, k])
        if float(np.max(sol.shortfall)) > 1e-6:
            raise RobotError(f"the {side} leg cannot reach its sole in the standing pose; give [stand] com_height "
                             "in robot.toml", path=robot.toml_path, key="stand.com_height")
        q[:, list(robot.legs[side].columns)] = sol.q
    base[0, 2] -= float(p[0, :, 2].min())
    return base[0], q[0]


def stand_com_height(robot: Robot) -> float:
    """The standing COG height [m]: the robot.toml's ``[stand] com_height``, else :func:`stand_configuration`'s."""
    if robot.stand_com_height is not None:
        return float(robot.stand_com_height)
    key = (id(robot.model), STAND_RATIO)
    entry = _CACHE.get(key)
    if entry is None or entry[0] is not robot.model:      # an id is reused only once its model is gone
        base, q = stand_configuration(robot)
        if len(_CACHE) > 64:
            _CACHE.clear()
        entry = _CACHE[key] = (robot.model, float(center_of_mass(robot, base[None], q[None])[0, 2]))
    return entry[1]
