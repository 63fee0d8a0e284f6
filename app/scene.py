"""The 3D scene of a plan: the robot walking, its footprints, the ZMP and COG traces, and the limits it breaks.

:class:`PlanScene` draws on a :class:`viser.ViserServer` (every browser) or a
:class:`viser.ClientHandle` (one browser tab).  Scene nodes (CONTRACT):

=========================  ====================================================================
``/robot``                 the URDF (``viser.extras.ViserUrdf``) under a frame holding the waist pose
``/footprints``            every sole on the floor (left and right in two colours), the loaded one(s) highlighted
``/traces/zmp_ref``        the planner's reference ZMP on the floor
``/traces/zmp``            the multi-body ZMP (Kurazume Eqs. 7–8) on the floor; red where it leaves the support polygon
``/traces/com``            the centre of gravity, in 3D; ``/traces/com_floor`` its floor projection
``/current/...``           at the playback time: support polygon, ZMP point, COG, the COG–ZMP line and the
                           support knee's axis (the two lines whose distance D1 is the Knee Stretch Index,
                           KSI = D1/L, Kurazume Sec. III), red markers at joints beyond their range or speed
``/pinned/...``            a pinned plan for comparison: its traces, footprints and a translucent robot
``/sim/...``               the physics check of the plan (``/sim/robot``, ``/sim/cop``): :class:`app.sim_view.SimScene`
=========================  ====================================================================

All names are prefixed with ``root`` (default ``""``).  Every update of a
frame goes inside ``target.atomic()`` so the browser applies it at once;
calls are serialised by an internal lock, so one object may be driven from
several threads.
"""
from __future__ import annotations

import threading
from dataclasses import dataclass
from typing import Any

import numpy as np
import viser
from viser.extras import ViserUrdf

from gait_designer.app import planview as pv
from gait_designer.app.per_plan import per_plan
from gait_designer.app.plots import margin_of
from gait_designer.app.urdf_view import Poses, UrdfPoser, robot_urdf
from gait_designer.planners import GaitPlan
from gait_designer.robots import Robot

# RGB colours of the scene (0-255).
LEFT = (40, 110, 220)
RIGHT = (30, 160, 90)
ZMP = (130, 50, 190)
ZMP_REF = (60, 60, 60)
COM = (235, 135, 20)
COM_FLOOR = (245, 190, 120)
VIOLATION = (225, 25, 25)
KNEE_AXIS = (0, 150, 170)
SUPPORT = (20, 20, 20)
PINNED = (120, 120, 135)
PINNED_ZMP = (190, 120, 220)

#: at most this many points in one floor trace (longer plans are thinned for drawing only)
MAX_TRACE_POINTS = 4000
#: at most this many frames checked for joint-limit marker positions along the path
MAX_VIOLATION_FRAMES = 300

_FLOOR_LIFT = {"footprints": 0.0004, "support": 0.0008, "com_floor": 0.0012, "zmp_ref": 0.0016, "zmp": 0.002,
               "polygon": 0.0024}


@dataclass
class _PlanData:
    """Everything about one plan that the per-frame update needs, computed once."""

    plan: GaitPlan
    q: np.ndarray                 # (N, J_urdf) joints in the URDF viewer's order
    poses: Poses                  # UrdfPoser.poses(q)
    base_wxyz: np.ndarray         # (N, 4) the waist orientation as unit quaternions
    margin: np.ndarray            # (N,) ZMP margin [m]
    knee_side: np.ndarray         # (N,) "left" | "right": the leg whose knee axis is drawn
    bad_joints: np.ndarray        # (N, J) joint beyond its range or speed
    footprints: list[pv.Footprint]


class PlanScene:
    """A plan drawn in a viser scene; see the module docstring for the node names.

    ``target`` is a ``viser.ViserServer`` or a ``viser.ClientHandle``;
    ``robot`` a :class:`robots.Robot`.
    """

    def __init__(self, target: viser.ViserServer | viser.ClientHandle, robot: Robot, *, root: str = ""):
        self.target = target
        self.robot = robot
        self.root = root.rstrip("/")
        self._lock = threading.RLock()
        self._scene = target.scene
        self._kin = pv.JointKinematics(robot)
        self._current: _PlanData | None = None
        self._pinned: _PlanData | None = None
        self._ghost: ViserUrdf | None = None
        self._support_key: tuple | None = None
        self._time = 0.0
        self._knee_cols = {side: robot.column(leg.knee) for side, leg in robot.legs.items()}
        s = self._scene
        s.add_grid(self._n("/floor"), width=4.0, height=4.0, plane="xy", cell_size=0.05, section_size=0.25,
                   cell_color=(215, 215, 215), section_color=(170, 170, 170), plane_color=(250, 250, 250),
                   plane_opacity=0.6, shadow_opacity=0.15, position=(0.0, 0.0, -0.0002))
        self._base = s.add_frame(self._n("/robot"), show_axes=False)
        self._urdf = robot_urdf(target, robot, self._n("/robot"))
        self._urdf_joints = tuple(self._urdf.get_actuated_joint_names())
        self._poser = UrdfPoser(self._urdf)
        s.add_frame(self._n("/footprints"), show_axes=False)
        s.add_frame(self._n("/traces"), show_axes=False)
        self._current_frame = s.add_frame(self._n("/current"), show_axes=False)
        self._nodes: dict[str, Any] = {}
        height = max(float(robot.stand_com_height or 0.2), 0.05)
        self._marker_radius = 0.02 * height / 0.2 * 0.35
        self._place_initial_pose()

    # -- names -----------------------------------------------------------
    def _n(self, path: str) -> str:
        return f"{self.root}{path}"

    @property
    def urdf_joint_names(self) -> tuple[str, ...]:
        """The joints of the URDF viewer, in the order ``ViserUrdf.update_cfg`` takes them."""
        return self._urdf_joints

    @property
    def plan(self) -> GaitPlan | None:
        """The plan on screen (or None)."""
        return None if self._current is None else self._current.plan

    @property
    def time(self) -> float:
        return self._time

    # -- public API ------------------------------------------------------
    def show_plan(self, plan: GaitPlan, *, pinned: GaitPlan | None = None) -> None:
        """Draw ``plan`` (a :class:`planners.GaitPlan`), and ``pinned`` (another plan) overlaid, at the current time."""
        data = self._prepare(plan)
        pdata = self._prepare(pinned) if pinned is not None else None
        with self._lock:
            with self.target.atomic():
                self._current = data
                self._support_key = None
                self._draw_plan(data)
                self._draw_pinned(pdata)
                self._update_frame(self._time)

    def set_pinned(self, pinned: GaitPlan | None) -> None:
        """Overlay ``pinned`` (or remove the overlay with None), keeping the current plan."""
        pdata = self._prepare(pinned) if pinned is not None else None
        with self._lock:
            with self.target.atomic():
                self._draw_pinned(pdata)
                self._update_frame(self._time)

    def set_time(self, t: float) -> None:
        """Pose the robot and the current-time markers at ``t`` [s] into the plan (clamped to it)."""
        with self._lock:
            with self.target.atomic():
                self._update_frame(t)

    def set_visible(self, *, robot: bool | None = None, markers: bool | None = None) -> None:
        """Show or hide the robot (to see the markers inside it) and the current-time markers."""
        with self._lock:
            if robot is not None:
                self._base.visible = bool(robot)
            if markers is not None:
                self._current_frame.visible = bool(markers)

    def remove(self) -> None:
        """Remove every node this scene added."""
        with self._lock:
            for name in ("/pinned", "/current", "/traces", "/footprints", "/robot", "/floor"):
                self._scene.remove_by_name(self._n(name))
            self._nodes.clear()
            self._ghost = None

    # -- preparation (no scene calls) --------------------------------------
    def _prepare(self, plan: GaitPlan) -> _PlanData:
        """The plan's :class:`_PlanData` on this robot's URDF (computed once per plan, :mod:`app.per_plan`)."""
        return per_plan(plan, ("scene", id(self.robot), self._urdf_joints), lambda: self._compute(plan))

    def _compute(self, plan: GaitPlan) -> _PlanData:
        robot = self.robot
        q_plan = np.asarray(plan.q, dtype=float)
        q_urdf = pv.reorder_columns(q_plan, pv.column_map(tuple(plan.joint_names), self._urdf_joints))
        q_robot = pv.reorder_columns(q_plan, pv.column_map(tuple(plan.joint_names), robot.joint_names))
        bad = pv.limit_violations(q_robot, robot.lower_limits, robot.upper_limits)
        bad |= pv.speed_violations(q_robot, plan.dt, robot.velocity_limits)
        margin = margin_of(plan, robot)
        support = np.asarray(plan.support).astype(str)
        knee_side = _knee_sides(support)
        return _PlanData(plan=plan, q=q_urdf, poses=self._poser.poses(q_urdf),
                         base_wxyz=_unit_rows(np.asarray(plan.base, dtype=float)[:, 3:7]), margin=margin,
                         knee_side=knee_side, bad_joints=bad, footprints=pv.footprints(plan))

    # -- drawing -----------------------------------------------------------
    def _put(self, key: str, handle: Any) -> Any:
        self._nodes[key] = handle
        return handle

    def _lines(self, key: str, name: str, segments: np.ndarray, colors: Any, *, thickness: float) -> Any:
        """Line segments under ``name``: created once, then updated in place (points, colours, visibility)."""
        segments = np.asarray(segments, dtype=np.float32)
        visible = len(segments) > 0
        if not visible:
            segments = np.zeros((1, 2, 3), np.float32)
        col = np.asarray(colors, dtype=np.uint8)
        if col.ndim == 3 and col.shape[0] != segments.shape[0]:
            col = np.broadcast_to(col[:1], segments.shape).copy()
        if col.ndim == 1:
            col = np.broadcast_to(col, segments.shape).copy()
        h = self._nodes.get(key)
        if h is None:
            return self._put(key, self._scene.add_line_segments(self._n(name), segments, col, thickness=thickness,
                                                                thickness_units="screen", visible=visible))
        h.points = segments
        h.colors = col
        if h.visible != visible:
            h.visible = visible
        return h

    def _mesh(self, key: str, name: str, verts: np.ndarray, faces: np.ndarray, color: tuple[int, int, int], *,
              opacity: float, visible: bool = True) -> Any:
        """A flat mesh under ``name``: created once, then updated in place."""
        h = self._nodes.get(key)
        if h is None:
            return self._put(key, self._scene.add_mesh_simple(self._n(name), verts, faces, color=color, opacity=opacity,
                                                              side="double", cast_shadow=False, receive_shadow=False,
                                                              visible=visible))
        h.vertices = verts
        h.faces = faces
        if tuple(h.color) != tuple(color):
            h.color = color
        if h.visible != visible:
            h.visible = visible
        return h

    def _points(self, key: str, name: str, points: np.ndarray, color: tuple[int, int, int], *, size: float,
                visible: bool) -> Any:
        points = np.asarray(points, dtype=np.float32).reshape(-1, 3)
        if len(points) == 0:
            points, visible = np.zeros((1, 3), np.float32), False
        colors = np.tile(np.array(color, dtype=np.uint8), (len(points), 1))
        h = self._nodes.get(key)
        if h is None:
            return self._put(key, self._scene.add_point_cloud(self._n(name), points, colors, point_size=size,
                                                              point_shape="circle", precision="float32",
                                                              visible=visible))
        h.points = points
        h.colors = colors
        if h.visible != visible:
            h.visible = visible
        return h

    def _make_markers(self) -> None:
        """The current-time markers, created once per scene."""
        s = self._scene
        r = self._marker_radius
        self._put("cur_zmp", s.add_icosphere(self._n("/current/zmp"), radius=r, color=ZMP, cast_shadow=False))
        self._put("cur_com", s.add_icosphere(self._n("/current/com"), radius=r * 1.2, color=COM, cast_shadow=False))
        self._put("cur_com_floor", s.add_icosphere(self._n("/current/com_floor"), radius=r * 0.6, color=COM_FLOOR,
                                                   cast_shadow=False))
        self._lines("cur_line", "/current/cog_zmp", np.zeros((1, 2, 3)), COM, thickness=2.0)
        self._lines("cur_knee", "/current/knee_axis", np.zeros((1, 2, 3)), KNEE_AXIS, thickness=4.0)
        self._lines("cur_polygon", "/current/support_polygon", np.zeros((1, 2, 3)), SUPPORT, thickness=2.5)
        self._points("cur_bad", "/current/joint_limits", np.zeros((0, 3)), VIOLATION, size=r * 2.2, visible=False)

    def _draw_plan(self, d: _PlanData) -> None:
        if "cur_zmp" not in self._nodes:
            self._make_markers()
        g = per_plan(d.plan, ("traces", id(self.robot)), lambda: self._trace_geometry(d))
        for side, color in (("left", LEFT), ("right", RIGHT)):
            verts, faces, count = g[f"fp_{side}"]
            self._mesh(f"fp_{side}", f"/footprints/{side}", verts, faces, color, opacity=0.45, visible=count > 0)
        for key, name, colors, thickness in (("fp_outline", "/footprints/outline", None, 1.5),
                                             ("zmp_ref", "/traces/zmp_ref", ZMP_REF, 2.0),
                                             ("zmp", "/traces/zmp", None, 3.0), ("com", "/traces/com", COM, 2.5),
                                             ("com_floor", "/traces/com_floor", COM_FLOOR, 1.5)):
            segs, seg_colors = g[key]
            self._lines(key, name, segs, np.array(colors, np.uint8) if seg_colors is None else seg_colors,
                        thickness=thickness)
        pts = g["violations"]
        self._points("violations", "/traces/violations", pts, VIOLATION, size=self._marker_radius * 0.8,
                     visible=len(pts) > 0)

    def _trace_geometry(self, d: _PlanData) -> dict[str, Any]:
        """The footprints, traces and limit markers of ``d`` on this robot, as they are sent (once per plan)."""
        plan, robot = d.plan, self.robot
        g: dict[str, Any] = {}
        for side in ("left", "right"):
            feet = [f for f in d.footprints if f.side == side]
            g[f"fp_{side}"] = (*_sole_mesh(feet, robot.sole_length, robot.sole_width, _FLOOR_LIFT["footprints"]),
                               len(feet))
        outline = _sole_outlines(d.footprints, robot.sole_length, robot.sole_width, _FLOOR_LIFT["footprints"] + 1e-4)
        colors = np.array([LEFT if f.side == "left" else RIGHT for f in d.footprints for _ in range(4)], dtype=np.uint8)
        g["fp_outline"] = (outline, np.repeat(colors[:, None, :], 2, axis=1) if len(outline) else
                           np.array(LEFT, np.uint8))
        idx = pv.decimation(plan.n, MAX_TRACE_POINTS)
        g["zmp_ref"] = (pv.polyline_segments(_lift(np.asarray(plan.zmp_ref)[idx], _FLOOR_LIFT["zmp_ref"])), None)
        segs = pv.polyline_segments(_lift(np.asarray(plan.zmp)[idx], _FLOOR_LIFT["zmp"]))
        outside = d.margin[idx] < 0
        seg_bad = outside[:-1] | outside[1:]
        seg_colors = np.where(seg_bad[:, None, None], np.array(VIOLATION, dtype=np.uint8),
                              np.array(ZMP, dtype=np.uint8)).astype(np.uint8)
        g["zmp"] = (segs, np.broadcast_to(seg_colors, segs.shape).copy())
        com = np.asarray(plan.com)[idx]
        g["com"] = (pv.polyline_segments(com), None)
        g["com_floor"] = (pv.polyline_segments(_lift(com[:, :2], _FLOOR_LIFT["com_floor"])), None)
        bad_frames = np.flatnonzero(d.bad_joints.any(axis=1))
        g["violations"] = np.zeros((0, 3))
        if len(bad_frames):
            bad_frames = bad_frames[pv.decimation(len(bad_frames), MAX_VIOLATION_FRAMES)]
            pos = self._kin.positions(np.asarray(plan.base), _plan_q_robot(plan, self.robot), bad_frames)
            g["violations"] = pos[d.bad_joints[bad_frames]]
        return g

    def _draw_pinned(self, d: _PlanData | None) -> None:
        s = self._scene
        self._pinned = d
        self._pinned_poses = None if d is None else d.poses
        if d is None:
            if "pin_zmp" in self._nodes or self._ghost is not None:
                s.remove_by_name(self._n("/pinned"))
            for key in [k for k in self._nodes if k.startswith("pin_")]:
                del self._nodes[key]
            self._ghost = None
            return
        plan = d.plan
        idx = pv.decimation(plan.n, MAX_TRACE_POINTS)
        outline = _sole_outlines(d.footprints, self.robot.sole_length, self.robot.sole_width,
                                 _FLOOR_LIFT["footprints"] + 2e-4)
        grey = np.array(PINNED, np.uint8)
        self._lines("pin_fp", "/pinned/footprints", outline, grey, thickness=1.5)
        self._lines("pin_zmp_ref", "/pinned/traces/zmp_ref",
                    pv.polyline_segments(_lift(np.asarray(plan.zmp_ref)[idx], _FLOOR_LIFT["zmp_ref"])), grey,
                    thickness=1.5)
        self._lines("pin_zmp", "/pinned/traces/zmp",
                    pv.polyline_segments(_lift(np.asarray(plan.zmp)[idx], _FLOOR_LIFT["zmp"])),
                    np.array(PINNED_ZMP, np.uint8), thickness=2.5)
        self._lines("pin_com", "/pinned/traces/com", pv.polyline_segments(np.asarray(plan.com)[idx]), grey,
                    thickness=2.0)
        same_robot = tuple(plan.joint_names) == tuple(self.robot.joint_names)
        if same_robot and self._ghost is None:
            self._ghost_base = s.add_frame(self._n("/pinned/robot"), show_axes=False)
            self._ghost = robot_urdf(self.target, self.robot, self._n("/pinned/robot"),
                                     mesh_color_override=(150, 150, 170, 0.35))
            self._ghost_poser = UrdfPoser(self._ghost)
        elif not same_robot and self._ghost is not None:
            s.remove_by_name(self._n("/pinned/robot"))
            self._ghost = None

    def _place_initial_pose(self) -> None:
        """Stand the robot on the floor at the zero pose before any plan arrives."""
        soles = self.robot.zero_pose_soles
        z = -min(float(p[2]) for p in soles.values())
        with self.target.atomic():
            self._base.position = (0.0, 0.0, z)
            self._urdf.update_cfg(np.zeros(len(self._urdf_joints)))

    def _update_frame(self, t: float) -> None:
        d = self._current
        if d is None:
            return
        plan = d.plan
        i = pv.frame_index(plan.n, plan.dt, t)
        self._time = float(min(max(t, 0.0), plan.duration))
        base = np.asarray(plan.base[i], dtype=float)
        self._base.position = base[:3]
        self._base.wxyz = d.base_wxyz[i]
        self._poser.apply(d.poses, i)
        nodes = self._nodes
        zmp = np.asarray(plan.zmp[i], dtype=float)
        com = np.asarray(plan.com[i], dtype=float)
        outside = bool(d.margin[i] < 0)
        nodes["cur_zmp"].position = (zmp[0], zmp[1], _FLOOR_LIFT["zmp"] + 0.001)
        nodes["cur_zmp"].color = VIOLATION if outside else ZMP
        nodes["cur_com"].position = com
        nodes["cur_com_floor"].position = (com[0], com[1], _FLOOR_LIFT["com_floor"])
        nodes["cur_line"].points = np.array([[com, [zmp[0], zmp[1], 0.0]]], dtype=np.float32)
        q_robot = _plan_q_robot_row(plan, self.robot, i)
        positions, axes = self._kin.joints(base, q_robot)
        side = str(d.knee_side[i])
        k = self._knee_cols[side]
        half = 0.6 * max(self.robot.sole_width, 0.03)
        nodes["cur_knee"].points = pv.knee_axis_segment(positions[k], axes[k], half)[None].astype(np.float32)
        bad = d.bad_joints[i]
        if bad.any():
            nodes["cur_bad"].points = positions[bad].astype(np.float32)
            nodes["cur_bad"].colors = np.tile(np.array(VIOLATION, dtype=np.uint8), (int(bad.sum()), 1))
            nodes["cur_bad"].visible = True
        elif nodes["cur_bad"].visible:
            nodes["cur_bad"].visible = False
        support = str(plan.support[i])
        feet = {s: np.asarray(plan.feet[s][i], dtype=float) for s in pv.SIDES if s in plan.feet}
        key = (support,) + tuple(np.round(np.concatenate(list(feet.values())), 4))
        if key != self._support_key:
            self._support_key = key
            poly = pv.support_polygon(feet, support, self.robot.sole_length, self.robot.sole_width)
            closed = _lift(poly, _FLOOR_LIFT["polygon"])
            self._lines("cur_polygon", "/current/support_polygon",
                        np.stack([closed, np.roll(closed, -1, axis=0)], axis=1), np.array(SUPPORT, np.uint8),
                        thickness=2.5)
            loaded = [s for s in pv.SIDES if s in feet and support in (s, "double")]
            verts, faces = _sole_mesh([pv.Footprint(s, feet[s][0], feet[s][1], feet[s][3], 0, 0) for s in loaded],
                                      self.robot.sole_length, self.robot.sole_width, _FLOOR_LIFT["support"])
            color = LEFT if loaded == ["left"] else RIGHT if loaded == ["right"] else (90, 90, 200)
            self._mesh("fp_support", "/footprints/support", verts, faces, tuple(int(0.75 * c) for c in color),
                       opacity=0.9, visible=bool(loaded))
        if self._ghost is not None and self._pinned is not None:
            p = self._pinned.plan
            j = pv.frame_index(p.n, p.dt, t)
            gb = np.asarray(p.base[j], dtype=float)
            self._ghost_base.position = gb[:3]
            self._ghost_base.wxyz = self._pinned.base_wxyz[j]
            self._ghost_poser.apply(self._pinned_poses, j)


def _knee_sides(support: np.ndarray) -> np.ndarray:
    """The leg whose knee is drawn each frame: the support leg; in double support the last (else next) support leg."""
    out = np.array(["left"] * len(support), dtype=object)
    single = np.isin(support, ("left", "right"))
    if not single.any():
        return out
    idx = np.where(single, np.arange(len(support)), -1)
    last = np.maximum.accumulate(idx)
    first = np.flatnonzero(single)[0]
    last = np.where(last < 0, first, last)
    return support[last].astype(object)


def _plan_q_robot(plan: GaitPlan, robot: Robot) -> np.ndarray:
    return pv.reorder_columns(np.asarray(plan.q), pv.column_map(tuple(plan.joint_names), robot.joint_names))


def _plan_q_robot_row(plan: GaitPlan, robot: Robot, i: int) -> np.ndarray:
    if tuple(plan.joint_names) == tuple(robot.joint_names):
        return np.asarray(plan.q[i], dtype=float)
    return _plan_q_robot(plan, robot)[i]


def _unit_rows(q: np.ndarray) -> np.ndarray:
    """(N, 4) quaternions scaled to unit length (a zero row becomes the identity, as a viewer needs)."""
    norm = np.linalg.norm(q, axis=1, keepdims=True)
    return np.where(norm > 0, q / np.where(norm > 0, norm, 1.0), np.array([1.0, 0.0, 0.0, 0.0]))


def _lift(xy: np.ndarray, z: float) -> np.ndarray:
    xy = np.asarray(xy, dtype=float)
    return np.concatenate([xy[:, :2], np.full((len(xy), 1), z)], axis=1)


def _sole_mesh(feet: list[pv.Footprint], length: float, width: float, z: float) -> tuple[np.ndarray, np.ndarray]:
    """Flat rectangles (2 triangles each) for footprints: vertices (4F,3), faces (2F,3)."""
    if not feet:
        return np.zeros((3, 3), np.float32), np.array([[0, 1, 2]], np.uint32)
    arr = np.array([[f.x, f.y, 0.0, f.yaw] for f in feet])
    corners = pv.sole_corners(arr, length, width)                       # (F,4,2)
    verts = np.concatenate([corners, np.full(corners.shape[:2] + (1,), z)], axis=2).reshape(-1, 3)
    base = 4 * np.arange(len(feet))[:, None]
    faces = np.concatenate([base + [0, 1, 2], base + [0, 2, 3]]).astype(np.uint32)
    return verts.astype(np.float32), faces


def _sole_outlines(feet: list[pv.Footprint], length: float, width: float, z: float) -> np.ndarray:
    """(4F,2,3) outline segments of footprints."""
    if not feet:
        return np.zeros((0, 2, 3))
    arr = np.array([[f.x, f.y, 0.0, f.yaw] for f in feet])
    corners = pv.sole_corners(arr, length, width)
    pts = np.concatenate([corners, np.full(corners.shape[:2] + (1,), z)], axis=2)     # (F,4,3)
    return np.stack([pts, np.roll(pts, -1, axis=1)], axis=2).reshape(-1, 2, 3)
