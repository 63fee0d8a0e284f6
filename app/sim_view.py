"""The physics check in the 3D scene: the simulated robot beside the planned one, and its centre of pressure.

:class:`SimScene` draws a ``PhysicsCheck`` (:mod:`app.physics_check`) on a
:class:`viser.ViserServer` or a :class:`viser.ClientHandle`.  Scene nodes
(CONTRACT, an addition to the plan's nodes of :mod:`app.scene`):

=========================  ====================================================================
``/sim/robot``             a second URDF, translucent pink, driven by the simulation's measured waist
                           pose and joint angles at the playback time (it stays where it fell)
``/sim/cop``               the measured centre of pressure on the floor (a polyline, broken where no
                           sole touches the floor), over the played table up to its end or fall
=========================  ====================================================================

Nothing is added before the first check (a tab that never simulates pays
nothing); :meth:`SimScene.clear` removes both nodes (a new plan: the check
belonged to the plan it simulated).  The simulated walk overlays the planned
one in the same world frame (it starts from the plan's first waist pose), so
their difference is the servos' and the floor's doing.  Calls are serialised
by an internal lock.
"""
from __future__ import annotations

import threading
from typing import Any

import numpy as np
import viser
from viser.extras import ViserUrdf

from gait_designer.app import planview as pv
from gait_designer.app.urdf_view import Poses, UrdfPoser, robot_urdf
from gait_designer.robots import Robot

#: the simulated robot's colour and opacity, and the COP trace's colour (RGB 0-255)
SIM_ROBOT = (225, 70, 150, 0.4)
SIM_COP = (200, 30, 120)
#: the COP trace's height above the floor [m] (above the plan's traces of app.scene)
COP_LIFT = 0.0028
#: at most this many points in the COP trace
MAX_COP_POINTS = 4000


class SimScene:
    """The simulated walk of one ``PhysicsCheck`` in ``target``'s scene; see the module docstring."""

    def __init__(self, target: viser.ViserServer | viser.ClientHandle, robot: Robot, *, root: str = ""):
        self.target = target
        self.robot = robot
        self.root = root.rstrip("/")
        self._scene = target.scene
        self._lock = threading.RLock()
        self._frame: Any = None
        self._urdf: ViserUrdf | None = None
        self._poser: UrdfPoser | None = None
        self._cop: Any = None
        self.check: Any = None
        self._t: np.ndarray = np.zeros(0)
        self._first = 0
        self._poses: Poses | None = None
        self._base: np.ndarray = np.zeros((0, 7))
        self._wxyz: np.ndarray = np.zeros((0, 4))

    def _n(self, path: str) -> str:
        return f"{self.root}{path}"

    @property
    def shown(self) -> bool:
        """Whether a simulated walk is in the scene."""
        return self.check is not None

    def show(self, check: Any, t: float) -> None:
        """Draw ``check`` (a ``PhysicsCheck``): the simulated robot at playback time ``t`` [s], and the COP trace."""
        result = check.result
        with self._lock:
            with self.target.atomic():
                if self._urdf is None:
                    self._frame = self._scene.add_frame(self._n("/sim/robot"), show_axes=False)
                    self._urdf = robot_urdf(self.target, self.robot, self._n("/sim/robot"),
                                            mesh_color_override=SIM_ROBOT)
                    self._poser = UrdfPoser(self._urdf)
                names = tuple(self._urdf.get_actuated_joint_names())
                q = pv.reorder_columns(np.asarray(result.q, dtype=float),
                                       pv.column_map(tuple(result.joint_names), names))
                self._poses = self._poser.poses(q)
                self._base = np.asarray(result.base, dtype=float)
                self._wxyz = _unit_rows(self._base[:, 3:7])
                self._t = np.asarray(result.t, dtype=float)
                self._first = min(int(result.n_settle), max(len(self._t) - 1, 0))
                self.check = check
                self._draw_cop(result)
                self._pose(t)

    def _draw_cop(self, result: Any) -> None:
        segments = cop_segments(result)
        visible = len(segments) > 0
        if not visible:
            segments = np.zeros((1, 2, 3), np.float32)
        colors = np.broadcast_to(np.array(SIM_COP, np.uint8), segments.shape).copy()
        if self._cop is None:
            self._cop = self._scene.add_line_segments(self._n("/sim/cop"), segments, colors, thickness=3.0,
                                                      thickness_units="screen", visible=visible)
        else:
            self._cop.points = segments
            self._cop.colors = colors
            self._cop.visible = visible

    def set_time(self, t: float) -> None:
        """Pose the simulated robot at playback time ``t`` [s] (before the table: its settled pose; after: its last)."""
        with self._lock:
            if self.check is None:
                return
            with self.target.atomic():
                self._pose(t)

    def _pose(self, t: float) -> None:
        if not len(self._t) or self._poses is None:
            return
        i = int(np.clip(np.searchsorted(self._t, float(t) - 1e-9), self._first, len(self._t) - 1))
        self._frame.position = self._base[i, :3]
        self._frame.wxyz = self._wxyz[i]
        self._poser.apply(self._poses, i)

    def clear(self) -> None:
        """Remove the simulated robot and the COP trace."""
        with self._lock:
            if self._urdf is not None or self._cop is not None:
                self._scene.remove_by_name(self._n("/sim"))
            self._frame = self._urdf = self._poser = self._cop = None
            self.check = None
            self._poses = None


def cop_segments(result: Any) -> np.ndarray:
    """(S, 2, 3) floor segments of the measured COP over the played records up to the fall (NaN: a gap)."""
    end = len(result.t) if result.end_index is None else int(result.end_index) + 1
    cop = np.asarray(result.cop, dtype=float)[result.n_settle:end]
    if len(cop) < 2:
        return np.zeros((0, 2, 3), np.float32)
    cop = cop[pv.decimation(len(cop), MAX_COP_POINTS)]
    pts = np.concatenate([cop, np.full((len(cop), 1), COP_LIFT)], axis=1)
    ok = np.isfinite(cop).all(axis=1)
    keep = ok[:-1] & ok[1:]
    return np.stack([pts[:-1], pts[1:]], axis=1)[keep].astype(np.float32)


def cop_on(result: Any, t: np.ndarray) -> np.ndarray | None:
    """(len(t), 2) the measured COP [m] at times ``t`` of the plan: gaps bridged, held after the run's end or fall.

    None when the run never had its soles loaded.
    """
    end = len(result.t) if result.end_index is None else int(result.end_index) + 1
    ts = np.asarray(result.t, dtype=float)[result.n_settle:end]
    cop = np.asarray(result.cop, dtype=float)[result.n_settle:end]
    ok = np.isfinite(cop).all(axis=1) if len(cop) else np.zeros(0, bool)
    if not ok.any():
        return None
    return np.stack([np.interp(t, ts[ok], cop[ok, k]) for k in (0, 1)], axis=1)


def _unit_rows(q: np.ndarray) -> np.ndarray:
    norm = np.linalg.norm(q, axis=1, keepdims=True)
    return np.where(norm > 0, q / np.where(norm > 0, norm, 1.0), np.array([1.0, 0.0, 0.0, 0.0]))
