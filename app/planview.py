"""What the designer draws for a plan, computed without any GUI: footprints, support polygons, limits.

Everything here is pure numpy (plus pinocchio forward kinematics for the
joint positions) so that the drawing code in :mod:`app.scene` only sends
arrays.  Lengths are in metres, angles in radians, times in seconds; a
plan's frames are indexed ``i = 0 .. N-1`` at ``t_i = i * dt``.

* Footprints: :class:`planners.common.gait.Footprint`, the planners' own type.
* Support polygon and ZMP margin: :mod:`planners.common.support_polygon`, the
  code the evaluation uses — the sole rectangle of the support foot, or in
  double support the convex hull of both soles (the ZMP criterion of
  Kurazume Sec. II), and the signed distance from the ZMP to its edge,
  positive inside (the ``zmp_margin_min_m`` metric, per frame).
* Knee axis: the support knee's rotation axis in the world frame, the line
  that the Knee Stretch Index measures against the COG–ZMP line
  (KSI = D1/L, Kurazume Sec. III).
"""
from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from gait_designer.planners.common.gait import Footprint, GaitPlan
from gait_designer.planners.common.support_polygon import (
    signed_distance,
    sole_corners,
    support_margin,
    support_polygon,
)
from gait_designer.robots import body_poses

if TYPE_CHECKING:
    from gait_designer.robots import Robot

__all__ = [
    "LIMIT_TOLERANCE_RAD", "SIDES", "SPEED_TOLERANCE", "Footprint", "JointKinematics", "column_map", "decimation",
    "footprints", "frame_index", "joint_speeds", "knee_axis_segment", "limit_violations", "polyline_segments",
    "reorder_columns", "signed_distance", "sole_corners", "speed_violations", "support_polygon", "zmp_margins",
]

SIDES = ("left", "right")
#: a joint within this many radians of its limit is not yet "beyond" it
LIMIT_TOLERANCE_RAD = 1e-6
#: a joint speed this many times the servo limit is still within it (rounding of the finite difference)
SPEED_TOLERANCE = 1.0 + 1e-6


def frame_index(n: int, dt: float, t: float) -> int:
    """The frame nearest time ``t`` [s] in a plan of ``n`` frames sampled every ``dt`` [s], clamped."""
    if n <= 0:
        return 0
    return int(min(max(round(float(t) / float(dt)), 0), n - 1))


def polyline_segments(points: np.ndarray) -> np.ndarray:
    """(M,3) points → (M-1,2,3) segments joining consecutive points (for ``add_line_segments``)."""
    points = np.asarray(points, dtype=float)
    if points.shape[0] < 2:
        return np.zeros((0, 2, 3))
    return np.stack([points[:-1], points[1:]], axis=1)


def decimation(n: int, max_points: int) -> np.ndarray:
    """Indices ``0 .. n-1`` thinned to at most ``max_points`` (first and last kept)."""
    if n <= max_points:
        return np.arange(n)
    idx = np.unique(np.linspace(0, n - 1, max_points).round().astype(int))
    return idx


def zmp_margins(plan: GaitPlan, length: float, width: float) -> np.ndarray:
    """Signed distance [m] from the multi-body ZMP to the support polygon, every frame (positive inside).

    Uses the plan's own ``zmp_margin_m`` series where it has one; otherwise
    computes it (:func:`planners.common.support_polygon.support_margin`).
    """
    n = int(plan.n)
    series = getattr(plan, "series", {}) or {}
    given = series.get("zmp_margin_m")
    if given is not None and np.shape(given) == (n,) and np.all(np.isfinite(given)):
        return np.asarray(given, dtype=float)
    return support_margin(np.asarray(plan.zmp, dtype=float), plan.feet, np.asarray(plan.support).astype(str), length,
                          width)


def footprints(plan: GaitPlan) -> list[Footprint]:
    """Every footprint of the plan: the planner's footsteps, or the soles' rest periods where it gave none."""
    steps = list(getattr(plan, "footsteps", []) or [])
    if steps:
        return [Footprint(f.side, float(f.x), float(f.y), float(f.yaw), float(f.t_on), float(f.t_off)) for f in steps]
    out: list[Footprint] = []
    t = np.asarray(plan.t, dtype=float)
    support = np.asarray(plan.support).astype(str)
    for side in SIDES:
        if side not in plan.feet:
            continue
        loaded = (support == side) | (support == "double")
        edges = np.flatnonzero(np.diff(np.concatenate([[0], loaded.astype(int), [0]])))
        for start, stop in zip(edges[::2], edges[1::2]):
            x, y, _, yaw = np.asarray(plan.feet[side][start], dtype=float)
            out.append(Footprint(side, float(x), float(y), float(yaw), float(t[start]), float(t[stop - 1])))
    out.sort(key=lambda f: f.t_on)
    return out


def limit_violations(q: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """(N,J) mask of joint angles outside their range; ``q`` (N,J) [rad], limits (J,) [rad]."""
    q = np.asarray(q, dtype=float)
    return (q < np.asarray(lower)[None] - LIMIT_TOLERANCE_RAD) | (q > np.asarray(upper)[None] + LIMIT_TOLERANCE_RAD)


def joint_speeds(q: np.ndarray, dt: float) -> np.ndarray:
    """|dq/dt| (N,J) [rad/s] by central differences of ``q`` (N,J) [rad] sampled every ``dt`` [s]."""
    q = np.asarray(q, dtype=float)
    if q.shape[0] < 2:
        return np.zeros_like(q)
    return np.abs(np.gradient(q, float(dt), axis=0))


def speed_violations(q: np.ndarray, dt: float, limits: np.ndarray) -> np.ndarray:
    """(N,J) mask of joint speeds above ``limits`` (J,) [rad/s]."""
    return joint_speeds(q, dt) > np.asarray(limits)[None] * SPEED_TOLERANCE


def column_map(plan_joints: tuple[str, ...] | list[str], target: tuple[str, ...] | list[str]) -> np.ndarray:
    """Index array: column ``k`` of the output is plan column ``map[k]`` (−1 where the plan lacks the joint)."""
    where = {name: j for j, name in enumerate(plan_joints)}
    return np.array([where.get(name, -1) for name in target], dtype=int)


def reorder_columns(q: np.ndarray, mapping: np.ndarray) -> np.ndarray:
    """``q`` (N,J) reordered with :func:`column_map`'s ``mapping`` (missing joints at 0 rad)."""
    q = np.asarray(q, dtype=float)
    out = np.zeros((q.shape[0], len(mapping)))
    ok = mapping >= 0
    out[:, ok] = q[:, mapping[ok]]
    return out


class JointKinematics:
    """World positions [m] and rotation axes of a robot's actuated joints, by pinocchio forward kinematics.

    ``base`` is the waist pose x y z qw qx qy qz (the plan's convention);
    ``q`` the joint angles [rad] in ``robot.joint_names`` order.
    """

    def __init__(self, robot: Robot):
        import pinocchio as pin

        self._pin = pin
        self.robot = robot
        self.model = robot.model
        self.data = self.model.createData()
        self.joint_names = tuple(robot.joint_names)
        self.joint_ids = [int(self.model.getJointId(name)) for name in self.joint_names]
        self.local_axes = np.array([_joint_axis(self.model.joints[jid]) for jid in self.joint_ids])

    def configuration(self, base: np.ndarray, q: np.ndarray) -> np.ndarray:
        """pinocchio's free-flyer configuration [x y z qx qy qz qw q...] from the plan's base and joints."""
        base = np.asarray(base, dtype=float)
        quat = base[3:7]
        norm = np.linalg.norm(quat)
        quat = quat / norm if norm > 0 else np.array([1.0, 0.0, 0.0, 0.0])
        return np.concatenate([base[:3], quat[1:4], quat[:1], np.asarray(q, dtype=float)])

    def joints(self, base: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(J,3) joint origins and (J,3) unit rotation axes in the world frame, for one frame."""
        self._pin.forwardKinematics(self.model, self.data, self.configuration(base, q))
        pos = np.empty((len(self.joint_ids), 3))
        axes = np.empty((len(self.joint_ids), 3))
        for k, jid in enumerate(self.joint_ids):
            placement = self.data.oMi[jid]
            pos[k] = placement.translation
            axes[k] = placement.rotation @ self.local_axes[k]
        return pos, axes

    def positions(self, base: np.ndarray, q: np.ndarray, frames: np.ndarray) -> np.ndarray:
        """(len(frames),J,3) joint origins for the selected frames of ``base`` (N,7), ``q`` (N,J) (the batched
        forward kinematics of :func:`gait_designer.robots.body_poses`, all frames at once)."""
        frames = np.asarray(frames, dtype=int)
        if frames.size == 0:
            return np.zeros((0, len(self.joint_ids), 3))
        _, p = body_poses(self.robot, np.asarray(base, dtype=float)[frames], np.asarray(q, dtype=float)[frames])
        return p[:, self.joint_ids]


def _joint_axis(joint_model: Any) -> np.ndarray:
    """Unit rotation axis, in the joint's own frame, of a 1-DOF pinocchio joint model."""
    name = joint_model.shortname()
    axis = getattr(joint_model, "axis", None)
    if axis is not None:
        a = np.asarray(axis, dtype=float).reshape(3)
    elif name[-1:] in ("X", "Y", "Z") and name.startswith("JointModelR"):
        a = np.eye(3)["XYZ".index(name[-1])]
    else:
        a = np.array([0.0, 1.0, 0.0])
    n = np.linalg.norm(a)
    return a / n if n > 0 else np.array([0.0, 1.0, 0.0])


def knee_axis_segment(knee_position: np.ndarray, knee_axis: np.ndarray, half_length: float) -> np.ndarray:
    """(2,3) segment along the knee axis centred on the knee, ``half_length`` [m] each side."""
    return np.stack([knee_position - half_length * knee_axis, knee_position + half_length * knee_axis])
