"""What the designer draws for a plan, computed without any GUI: footprints, support polygons, limits.

Everything here is pure numpy (plus pinocchio forward kinematics for the
joint positions) so that the drawing code in :mod:`app.scene` only sends
arrays.  Lengths are in metres, angles in radians, times in seconds; a
plan's frames are indexed ``i = 0 .. N-1`` at ``t_i = i * dt``.

* Support polygon: the sole rectangle of the support foot, or in double
  support the convex hull of both soles (the ZMP criterion of Kurazume
  Sec. II: the ZMP must stay inside the support polygon).
* ZMP margin: the signed distance from the ZMP to the polygon's edge,
  positive inside — the ``zmp_margin_min_m`` metric, per frame.
* Knee axis: the support knee's rotation axis in the world frame, the line
  that the Knee Stretch Index measures against the COG–ZMP line
  (KSI = D1/L, Kurazume Sec. III).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

SIDES = ("left", "right")
#: a joint within this many radians of its limit is not yet "beyond" it
LIMIT_TOLERANCE_RAD = 1e-6
#: a joint speed this many times the servo limit is still within it (rounding of the finite difference)
SPEED_TOLERANCE = 1.0 + 1e-6


@dataclass(frozen=True)
class Footprint:
    """One sole on the floor: ``side``, centre ``x, y`` [m], ``yaw`` [rad], loaded from ``t_on`` to ``t_off`` [s]."""

    side: str
    x: float
    y: float
    yaw: float
    t_on: float
    t_off: float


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


def sole_corners(feet: np.ndarray, length: float, width: float) -> np.ndarray:
    """Corners of the sole rectangles, counter-clockwise seen from above.

    ``feet`` (...,4) sole centre x y z [m] and yaw [rad]; ``length`` along the
    sole's x, ``width`` along its y [m].  Returns (...,4,2) floor points [m].
    """
    feet = np.asarray(feet, dtype=float)
    local = 0.5 * np.array([[length, -width], [length, width], [-length, width], [-length, -width]])
    c, s = np.cos(feet[..., 3]), np.sin(feet[..., 3])
    x = feet[..., None, 0] + c[..., None] * local[:, 0] - s[..., None] * local[:, 1]
    y = feet[..., None, 1] + s[..., None] * local[:, 0] + c[..., None] * local[:, 1]
    return np.stack([x, y], axis=-1)


def convex_hull(points: np.ndarray) -> np.ndarray:
    """Convex hull (K,2) of floor points (M,2), counter-clockwise (Andrew's monotone chain)."""
    pts = np.unique(np.round(np.asarray(points, dtype=float), 12), axis=0)
    if len(pts) <= 2:
        return pts

    def cross(o: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
        return float((a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]))

    lower: list[np.ndarray] = []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    upper: list[np.ndarray] = []
    for p in pts[::-1]:
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return np.array(lower[:-1] + upper[:-1])


def signed_distance(points: np.ndarray, polygon: np.ndarray) -> np.ndarray:
    """Signed distance [m] from floor points (P,2) to a convex CCW polygon (K,2): positive inside."""
    points = np.atleast_2d(np.asarray(points, dtype=float))
    poly = np.asarray(polygon, dtype=float)
    a = poly
    b = np.roll(poly, -1, axis=0)
    edge = b - a                                       # (K,2)
    length = np.linalg.norm(edge, axis=1)
    length = np.where(length > 0, length, 1.0)
    rel = points[:, None, :] - a[None, :, :]           # (P,K,2)
    # inward distance to each edge line (CCW: inside is to the left)
    line = (edge[None, :, 0] * rel[..., 1] - edge[None, :, 1] * rel[..., 0]) / length[None, :]
    inside = np.all(line >= 0, axis=1)
    u = np.clip(np.einsum("pkd,kd->pk", rel, edge) / (length ** 2)[None, :], 0.0, 1.0)
    nearest = a[None] + u[..., None] * edge[None]
    boundary = np.min(np.linalg.norm(points[:, None, :] - nearest, axis=2), axis=1)
    return np.where(inside, boundary, -boundary)


def support_polygon(feet: dict[str, np.ndarray], support: str, length: float, width: float) -> np.ndarray:
    """The support polygon (K,2) for one frame: the support sole, or the hull of both soles.

    ``feet`` side → (4,) sole x y z yaw of that frame; ``support`` is
    ``"left"``, ``"right"`` or ``"double"``.
    """
    if support in feet:
        return sole_corners(feet[support], length, width)
    corners = np.concatenate([sole_corners(feet[s], length, width) for s in SIDES if s in feet])
    return convex_hull(corners)


def zmp_margins(plan: Any, length: float, width: float) -> np.ndarray:
    """Signed distance [m] from the multi-body ZMP to the support polygon, every frame (positive inside).

    Uses the plan's own ``zmp_margin_m`` series where it has one; otherwise
    computes it (polygons are cached: the feet only move between supports).
    """
    n = int(plan.n)
    series = getattr(plan, "series", {}) or {}
    given = series.get("zmp_margin_m")
    if given is not None and np.shape(given) == (n,) and np.all(np.isfinite(given)):
        return np.asarray(given, dtype=float)
    out = np.empty(n)
    zmp = np.asarray(plan.zmp, dtype=float)
    sides = [s for s in SIDES if s in plan.feet]
    support = np.asarray(plan.support).astype(str)
    code = np.select([support == "left", support == "right"], [0.0, 1.0], 2.0)
    keys = np.concatenate([code[:, None]] + [np.round(np.asarray(plan.feet[s], dtype=float), 5) for s in sides], axis=1)
    unique, inverse = np.unique(keys, axis=0, return_inverse=True)
    inverse = np.asarray(inverse).reshape(-1)
    for g, key in enumerate(unique):
        members = np.flatnonzero(inverse == g)
        i = members[0]
        frame = {s: np.asarray(plan.feet[s][i], dtype=float) for s in sides}
        poly = support_polygon(frame, str(support[i]), length, width)
        out[members] = signed_distance(zmp[members], poly)
    return out


def footprints(plan: Any) -> list[Footprint]:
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

    def __init__(self, robot: Any):
        import pinocchio as pin

        self._pin = pin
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
        """(len(frames),J,3) joint origins for the selected frames of ``base`` (N,7), ``q`` (N,J)."""
        return np.array([self.joints(base[i], q[i])[0] for i in frames]).reshape(len(frames), len(self.joint_ids), 3)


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
