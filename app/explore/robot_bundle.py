"""A robot as a worker finds it: a shipped robot's name, a local folder, or a bundle shipped to other machines.

A worker on another machine has the package (so the shipped robots) but not
the user's robot folder.  :func:`pack_robot` packs what loading and
simulating the robot reads — its ``robot.toml``, its URDF and the meshes the
URDF names — into one zip, with the paths relative to the files' common
folder, so that the robot.toml's relative ``urdf`` path and the URDF's
``package://`` and relative mesh paths resolve in the copy as in the
original.  An absolute ``urdf`` path is rewritten relative.  A worker unpacks
a bundle once per content hash (:func:`unpacked_source`).
"""
from __future__ import annotations

import hashlib
import io
import os
import re
import shutil
import tempfile
import threading
import zipfile
from dataclasses import dataclass
from pathlib import Path, PurePosixPath

from gait_designer.app.errors import ExploreError

MAX_BUNDLE_BYTES = 200_000_000     # [bytes] a robot shipped to cluster workers
_EPOCH = (1980, 1, 1, 0, 0, 0)     # fixed zip timestamps: the same robot gives the same bytes and hash


@dataclass(frozen=True)
class RobotSource:
    """Where a worker gets the robot: ``ref`` is a shipped robot's name or a folder on the worker's machine;
    with ``digest``, the robot comes as a bundle (the bytes travel beside the task) and ``ref`` is its folder
    inside the bundle."""

    ref: str
    digest: str | None = None


def local_source(robot) -> RobotSource:
    """The robot as a worker on this machine finds it: a shipped robot by name, else its folder."""
    from gait_designer.robots import SHIPPED_ROBOTS
    from gait_designer.robots.model import robot_folder

    if robot.name in SHIPPED_ROBOTS and robot_folder(robot.name) == robot.folder:
        return RobotSource(ref=robot.name)
    return RobotSource(ref=str(robot.folder))


def pack_robot(robot) -> tuple[RobotSource, bytes | None]:
    """The robot for workers elsewhere: a shipped robot by name (no bundle), else a bundle and its source."""
    source = local_source(robot)
    if source.ref == robot.name and not os.path.isabs(source.ref):
        return source, None
    files = _robot_files(robot)
    root = Path(os.path.commonpath([str(p.parent) for p in files]))
    toml_text = _relative_urdf(robot.toml_path, robot.urdf_path)
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as zf:
        for path in sorted(files):
            info = zipfile.ZipInfo(path.relative_to(root).as_posix(), date_time=_EPOCH)
            info.compress_type = zipfile.ZIP_DEFLATED
            zf.writestr(info, toml_text if path == robot.toml_path else path.read_bytes())
    data = buf.getvalue()
    folder = robot.folder.resolve().relative_to(root).as_posix()
    return RobotSource(ref=folder, digest=hashlib.sha256(data).hexdigest()), data


def _robot_files(robot) -> list[Path]:
    files = {robot.toml_path.resolve(), robot.urdf_path.resolve(), *_mesh_files(robot.urdf_path)}
    size = sum(p.stat().st_size for p in files)
    if size > MAX_BUNDLE_BYTES:
        raise ExploreError(f"robot '{robot.name}': its URDF and meshes are {size / 1e6:.0f} MB, more than the "
                           f"{MAX_BUNDLE_BYTES // 1_000_000} MB shipped to cluster workers; use lighter meshes")
    return sorted(files)


def _mesh_files(urdf: Path) -> set[Path]:
    """The mesh files the URDF names that exist (as loading and the 3D view resolve them)."""
    import defusedxml.ElementTree as SafeET

    from gait_designer.robots.geometry import resolve_mesh

    found = (resolve_mesh(m.get("filename", ""), urdf.parent) for m in SafeET.parse(str(urdf)).getroot().iter("mesh"))
    return {p.resolve() for p in found if p is not None}


def _relative_urdf(toml_path: Path, urdf_path: Path) -> str:
    """The robot.toml's text with its ``urdf`` key relative to the toml (it may have been absolute)."""
    text = toml_path.read_text()
    rel = os.path.relpath(urdf_path.resolve(), toml_path.resolve().parent)
    line = f'urdf = "{PurePosixPath(Path(rel).as_posix())}"'
    new, count = re.subn(r'(?m)^urdf\s*=.*$', lambda m: line, text, count=1)
    return new if count else text


def robot_of(source: RobotSource):
    """The :class:`~gait_designer.robots.Robot` of a local ``source`` (a shipped name or a folder)."""
    from gait_designer.robots import load_robot

    if source.digest is not None:
        raise ExploreError(f"robot bundle {source.digest[:12]} was not unpacked on this worker")
    return load_robot(source.ref)


def unpacked_source(source: RobotSource, bundle: bytes | None) -> RobotSource:
    """``source`` as a folder on this machine: a bundle is unpacked (once per digest) into :func:`bundle_root`."""
    if source.digest is None:
        return source
    if bundle is None:
        raise ExploreError(f"robot bundle {source.digest[:12]} did not reach the worker")
    return RobotSource(ref=str(_unpacked(source.digest, bundle) / source.ref))


_UNPACK_LOCK = threading.Lock()


def bundle_root() -> Path:
    """This user's folder of unpacked bundles (created private, mode 0700), in the system's temporary folder."""
    root = Path(tempfile.gettempdir()) / f"gait-designer-robots-{os.getuid() if hasattr(os, 'getuid') else 0}"
    root.mkdir(mode=0o700, exist_ok=True)
    if hasattr(os, "getuid") and (root.stat().st_uid != os.getuid() or root.stat().st_mode & 0o077):
        raise ExploreError(f"{root} belongs to another user or is open to others; remove it")
    return root


def _unpacked(digest: str, bundle: bytes) -> Path:
    """The folder of ``bundle`` (checked against ``digest``), unpacked once: into a fresh folder beside it, then
    renamed into place, so that concurrent tasks (threads or processes of one machine) never see half a robot."""
    folder = bundle_root() / digest
    with _UNPACK_LOCK:
        if folder.is_dir():
            return folder
        if hashlib.sha256(bundle).hexdigest() != digest:
            raise ExploreError(f"robot bundle {digest[:12]} arrived damaged; run the sweep again")
        scratch = Path(tempfile.mkdtemp(prefix=f".{digest[:12]}.", dir=folder.parent))
        try:
            _extract(bundle, scratch, digest)
            os.rename(scratch, folder)              # atomic; fails when another process was first
        except OSError:
            if not folder.is_dir():
                raise
        finally:
            if scratch.exists():
                shutil.rmtree(scratch, ignore_errors=True)
    return folder


def _extract(bundle: bytes, folder: Path, digest: str) -> None:
    with zipfile.ZipFile(io.BytesIO(bundle)) as zf:
        for info in zf.infolist():
            parts = PurePosixPath(info.filename).parts
            if PurePosixPath(info.filename).is_absolute() or ".." in parts:
                raise ExploreError(f"robot bundle {digest[:12]}: unsafe path '{info.filename}'")
            target = folder.joinpath(*parts)
            target.parent.mkdir(parents=True, exist_ok=True)
            target.write_bytes(zf.read(info))
