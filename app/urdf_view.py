"""A robot's URDF in a viser scene: loading it with its meshes, and posing it cheaply every frame."""
from __future__ import annotations

import functools
from pathlib import Path
from typing import Any

import numpy as np
import yourdfpy
from viser.extras import ViserUrdf

from gait_designer.app.viser_internals import urdf_joint_frames
from gait_designer.robots.geometry import collada_up, resolve_mesh
from gait_designer.robots.rotations import axis_angle_quat, matrix_to_quat, quat_multiply

#: per-frame poses of the moving joints: (N, K, 4) wxyz and (N, K, 3) positions
Poses = tuple[np.ndarray, np.ndarray]


def load_urdf(urdf_path: Path) -> yourdfpy.URDF:
    """A yourdfpy URDF with its visual meshes, ``package://`` and relative mesh paths resolved beside the file."""
    urdf_path = Path(urdf_path)
    urdf = yourdfpy.URDF.load(str(urdf_path), build_scene_graph=True, load_meshes=True,
                              build_collision_scene_graph=False, load_collision_meshes=False,
                              filename_handler=functools.partial(resolve_mesh_path, folder=urdf_path.parent))
    _upright_collada(urdf)
    return urdf


def _upright_collada(urdf: yourdfpy.URDF) -> None:
    """Turn the meshes of ``.dae`` files that declare another up axis (Y_UP) onto z, as the robot model reads them
    (``robots.geometry.collada_up``).  The turn is applied to each mesh as loaded: the same as the model's for a
    uniform mesh scale and a file without node transforms of its own (iCub's); otherwise the view may differ
    from the model (the soles and masses are read from the model)."""
    scene = getattr(urdf, "scene", None)
    for geom in (scene.geometry.values() if scene is not None else ()):
        path = getattr(geom, "metadata", {}).get("file_path")
        up = collada_up(Path(path)) if path else None
        if up is not None:
            T = np.eye(4)
            T[:3, :3] = up
            geom.apply_transform(T)


def robot_urdf(target: Any, robot: Any, root_node_name: str, **options: Any) -> ViserUrdf:
    """A ``ViserUrdf`` of ``robot`` under ``root_node_name`` (the frame that holds the plan's ``base``): through a
    fixed frame turned by the robot's ``[root] rpy`` when its root link does not face forward
    (``robots.urdf_model``), so the root link lies at base · root_rotation."""
    R = np.asarray(getattr(robot, "root_rotation", np.eye(3)), dtype=float)
    if not np.allclose(R, np.eye(3), atol=1e-12):
        root_node_name = f"{root_node_name}/root_link"
        target.scene.add_frame(root_node_name, wxyz=tuple(matrix_to_quat(R)), position=(0.0, 0.0, 0.0),
                               show_axes=False)
    return ViserUrdf(target, load_urdf(robot.urdf_path), root_node_name=root_node_name, **options)


def resolve_mesh_path(fname: str, folder: Path) -> str:
    """A mesh file name of a URDF → a file, by the resolver the robot model uses
    (:func:`gait_designer.robots.geometry.resolve_mesh`: ``package://`` names in the URDF's folder and a few
    ancestors, other names relative to it).  Unresolved names are returned unchanged (yourdfpy then skips
    that mesh with a warning)."""
    found = resolve_mesh(str(fname), Path(folder))
    return str(found) if found is not None else str(fname)


class UrdfPoser:
    """Poses a ``ViserUrdf`` from precomputed joint transforms (a cheap per-frame update).

    ``ViserUrdf.update_cfg`` walks the URDF's scene graph every frame; here
    each moving joint's parent→child transform ``T = T_origin · T_motion(q)``
    (a rotation by ``q`` [rad] about the joint axis, or a translation by ``q``
    [m] along it; mimic joints follow ``multiplier·q + offset``) is computed
    for every frame of a plan at once, and a frame only assigns the stored
    poses to the viewer's joint frames (:func:`app.viser_internals.urdf_joint_frames`).
    """

    def __init__(self, viewer: ViserUrdf):
        self.viewer = viewer
        self.names = tuple(viewer.get_actuated_joint_names())
        self._moving = [(j, f) for j, f in urdf_joint_frames(viewer) if j.type != "fixed"]
        joints = [j for j, _ in self._moving]
        origins = np.array([np.eye(4) if j.origin is None else np.asarray(j.origin, dtype=float) for j in joints])
        origins = origins.reshape(-1, 4, 4)
        axes = np.array([(1.0, 0.0, 0.0) if j.axis is None else j.axis for j in joints], dtype=float).reshape(-1, 3)
        norm = np.linalg.norm(axes, axis=1, keepdims=True)
        self._axis = axes / np.where(norm > 0, norm, 1.0)                # (K, 3) unit joint axes
        self._origin_wxyz = matrix_to_quat(origins[:, :3, :3])         # (K, 4) each joint origin's rotation
        self._offset = origins[:, :3, 3]                               # (K, 3) and its translation
        self._slide = np.einsum("kij,kj->ki", origins[:, :3, :3], self._axis)   # (K, 3) a prismatic joint's motion
        self._revolute = np.array([j.type in ("revolute", "continuous") for j in joints], dtype=bool)
        self._prismatic = np.array([j.type == "prismatic" for j in joints], dtype=bool)

    def poses(self, q: np.ndarray) -> Poses:
        """Per-frame poses for ``q`` (N, len(names)) [rad or m]: (N,K,4) wxyz and (N,K,3) positions.

        Floating and planar joints are not driven by a plan: they keep their origin.
        """
        q = np.atleast_2d(np.asarray(q, dtype=float))
        col = {name: k for k, name in enumerate(self.names)}
        n, count = q.shape[0], len(self._moving)
        values = np.stack([_joint_value(j, q, col) for j, _ in self._moving], axis=1) if count else np.zeros((n, 0))
        wxyz = np.broadcast_to(self._origin_wxyz, (n, count, 4)).copy()
        pos = np.broadcast_to(self._offset, (n, count, 3)).copy()
        rev, pri = self._revolute, self._prismatic
        wxyz[:, rev] = quat_multiply(self._origin_wxyz[rev], axis_angle_quat(self._axis[rev], values[:, rev]))
        pos[:, pri] += self._slide[pri] * values[:, pri, None]
        return wxyz, pos

    def apply(self, poses: Poses, i: int) -> None:
        """Pose the viewer at frame ``i`` of :meth:`poses`' result."""
        wxyz, pos = poses
        for k, (_, frame) in enumerate(self._moving):
            frame.wxyz = wxyz[i, k]
            frame.position = pos[i, k]


def _joint_value(joint: Any, q: np.ndarray, col: dict[str, int]) -> np.ndarray:
    mimic = joint.mimic
    if mimic is not None and mimic.joint in col:
        mult = 1.0 if mimic.multiplier is None else float(mimic.multiplier)
        off = 0.0 if mimic.offset is None else float(mimic.offset)
        return mult * q[:, col[mimic.joint]] + off
    if joint.name in col:
        return q[:, col[joint.name]]
    return np.zeros(q.shape[0])
