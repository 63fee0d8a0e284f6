"""A robot uploaded from a browser tab: a URDF, or a zip of a robot folder, unpacked safely and loaded.

Everything uploaded is hostile input:

* the upload is at most ``MAX_UPLOAD_BYTES``; a zip unpacks to at most
  ``MAX_UNPACKED_BYTES`` in at most ``MAX_FILES`` files (the sizes its
  directory declares are checked first, the bytes actually written too);
* zip members with an absolute path, a drive, ``..``, a symlink or a device
  file are refused (nothing is extracted by ``extractall``: each regular
  file is written under the tab's scratch folder by name);
* the URDF's XML is checked (``robots.urdf_model.check_urdf_xml``: no DTD or
  entities, one tree); every mesh it names must resolve, by the resolver
  the 3D view uses (``robots.geometry.resolve_mesh``), to a file inside the
  upload, and no mesh name may hold ``..`` or be absolute;
* a robot.toml in the zip must name a URDF inside the folder.

Without a robot.toml the robot is inferred (``robots.robot_init``, what
``gait-designer robot init`` does) and its robot.toml written beside the URDF.
A refused upload raises :class:`UploadError` with the reason in words and
leaves nothing on disk; the folders of a tab are removed when it closes
(:class:`app.tab_robots.TabRobots`).
"""
from __future__ import annotations

import io
import shutil
import stat
import tempfile
import zipfile
from dataclasses import dataclass
from pathlib import Path, PurePosixPath

from gait_designer.app.errors import AppError
from gait_designer.robots import Robot, load_robot
from gait_designer.robots.errors import RobotError

__all__ = ["MAX_FILES", "MAX_TOML_BYTES", "MAX_UNPACKED_BYTES", "MAX_UPLOAD_BYTES", "UploadError", "UploadedRobot",
           "replace_toml", "unpack_robot"]

MAX_UPLOAD_BYTES = 20_000_000       # [bytes] a .urdf or .zip upload
MAX_UNPACKED_BYTES = 100_000_000    # [bytes] the files of a zip, unpacked
MAX_FILES = 400                     # files in a zip
MAX_TOML_BYTES = 64_000             # [bytes] an edited robot.toml


class UploadError(AppError):
    """An uploaded robot refused: the message says why and how to mend it."""


@dataclass(frozen=True)
class UploadedRobot:
    """A robot folder made from an upload: its folder (inside the tab's scratch folder), the loaded robot,
    the robot.toml text, and whether that text was inferred from the URDF."""

    folder: Path
    robot: Robot
    toml_text: str
    inferred: bool


def _member_path(info: zipfile.ZipInfo) -> PurePosixPath | None:
    """The relative path of a zip member, None for a directory; UploadError for a dangerous one."""
    name = info.filename.replace("\\", "/")
    path = PurePosixPath(name)
    mode = info.external_attr >> 16
    if path.is_absolute() or (path.parts and ":" in path.parts[0]):
        raise UploadError(f"the zip holds an absolute path ('{info.filename}'); zip the robot folder itself")
    if ".." in path.parts:
        raise UploadError(f"the zip holds a path with '..' ('{info.filename}'); zip the robot folder itself")
    if stat.S_ISLNK(mode) or stat.S_ISCHR(mode) or stat.S_ISBLK(mode) or stat.S_ISFIFO(mode) or stat.S_ISSOCK(mode):
        raise UploadError(f"the zip holds a link or a device ('{info.filename}'); zip regular files only")
    return None if info.is_dir() else path


def _extract(content: bytes, folder: Path) -> None:
    try:
        archive = zipfile.ZipFile(io.BytesIO(content))
    except zipfile.BadZipFile:
        raise UploadError("the file is not a readable zip; zip the robot folder again") from None
    with archive:
        infos = archive.infolist()
        files = [(info, _member_path(info)) for info in infos]
        files = [(info, path) for info, path in files if path is not None]
        if len(files) > MAX_FILES:
            raise UploadError(f"the zip holds {len(files)} files, more than {MAX_FILES}; leave out what the robot "
                              "does not need")
        if sum(info.file_size for info, _ in files) > MAX_UNPACKED_BYTES:
            raise UploadError(f"the zip unpacks to more than {MAX_UNPACKED_BYTES // 1_000_000} MB; use lighter meshes")
        written = 0
        for info, path in files:
            target = folder.joinpath(*path.parts)
            target.parent.mkdir(parents=True, exist_ok=True)
            with archive.open(info) as src, open(target, "wb") as dst:
                while chunk := src.read(1 << 16):
                    written += len(chunk)
                    if written > MAX_UNPACKED_BYTES:
                        raise UploadError(f"the zip unpacks to more than {MAX_UNPACKED_BYTES // 1_000_000} MB")
                    dst.write(chunk)


def _robot_root(folder: Path) -> Path:
    """The folder itself, or the one folder a zip put everything in."""
    entries = [p for p in folder.iterdir() if not p.name.startswith((".", "__MACOSX"))]
    if len(entries) == 1 and entries[0].is_dir():
        return entries[0]
    return folder


def _inside(path: Path, root: Path) -> bool:
    try:
        path.resolve().relative_to(root.resolve())
        return True
    except ValueError:
        return False


def _check_meshes(urdf: Path, root: Path) -> None:
    """Every mesh of the URDF is a file inside ``root`` (as the 3D view will resolve it)."""
    import defusedxml.ElementTree as SafeET

    from gait_designer.robots.geometry import resolve_mesh

    for mesh in SafeET.parse(str(urdf)).getroot().iter("mesh"):
        name = mesh.get("filename", "")
        bare = name.split("://", 1)[-1]
        if name.startswith("file://") or PurePosixPath(bare).is_absolute() or ".." in PurePosixPath(bare).parts:
            raise UploadError(f"mesh '{name}' points outside the upload; use a path relative to the URDF")
        found = resolve_mesh(name, urdf.parent)
        if found is None or not _inside(found, root):
            raise UploadError(f"mesh '{name}' is not in the upload; add it (relative to the URDF, or "
                              "package://<name>/<path inside the folder>)")


def _robot_in(root: Path) -> tuple[Robot, str, bool]:
    """Load the robot folder ``root`` (inferring its robot.toml when it has none): robot, toml text, inferred."""
    from gait_designer.robots.robot_init import folder_urdf, infer_robot
    from gait_designer.robots.robot_toml import robot_toml_text
    from gait_designer.robots.urdf_model import check_urdf_xml

    toml = root / "robot.toml"
    if toml.is_file():
        if toml.stat().st_size > MAX_TOML_BYTES:
            raise UploadError(f"robot.toml is over {MAX_TOML_BYTES // 1000} kB")
        robot = load_robot(root)
        if not _inside(robot.urdf_path, root):
            raise UploadError("the robot.toml's urdf must name a file inside the uploaded folder")
        check_urdf_xml(robot.urdf_path)
        _check_meshes(robot.urdf_path, root)
        return robot, toml.read_text(), False
    urdf = folder_urdf(root, hint="or add a robot.toml")
    check_urdf_xml(urdf)
    _check_meshes(urdf, root)
    text = robot_toml_text(infer_robot(urdf), urdf=urdf.name)
    toml.write_text(text)
    return load_robot(root), text, True


def unpack_robot(filename: str, content: bytes, scratch: Path) -> UploadedRobot:
    """The :class:`UploadedRobot` of an upload, in a new folder under ``scratch`` (module docstring)."""
    if len(content) > MAX_UPLOAD_BYTES:
        raise UploadError(f"{filename}: {len(content) / 1e6:.1f} MB is over the {MAX_UPLOAD_BYTES // 1_000_000} MB "
                          "cap for a robot upload; use lighter meshes")
    folder = Path(tempfile.mkdtemp(prefix="robot-", dir=scratch))
    try:
        lower = filename.lower()
        if lower.endswith(".urdf"):
            (folder / "robot.urdf").write_bytes(content)
        elif lower.endswith(".zip"):
            _extract(content, folder)
        else:
            raise UploadError(f"{filename}: expected a .urdf file or a .zip of a robot folder")
        root = _robot_root(folder)
        robot, text, inferred = _robot_in(root)
        return UploadedRobot(folder=root, robot=robot, toml_text=text, inferred=inferred)
    except (RobotError, OSError) as exc:
        shutil.rmtree(folder, ignore_errors=True)
        raise UploadError(f"{filename}: {exc}") from None
    except BaseException:
        shutil.rmtree(folder, ignore_errors=True)
        raise


def replace_toml(uploaded: UploadedRobot, text: str) -> UploadedRobot:
    """The robot with its robot.toml replaced by ``text`` (an edit in the browser); the old text stays on error."""
    data = text.encode("utf-8")
    if len(data) > MAX_TOML_BYTES:
        raise UploadError(f"the robot.toml is over {MAX_TOML_BYTES // 1000} kB")
    toml = uploaded.folder / "robot.toml"
    old = toml.read_bytes()
    toml.write_bytes(data)
    try:
        robot = load_robot(uploaded.folder)
        if not _inside(robot.urdf_path, uploaded.folder):
            raise UploadError("urdf must name a file inside the uploaded folder")
        _check_meshes(robot.urdf_path, uploaded.folder)
    except (RobotError, UploadError) as exc:
        toml.write_bytes(old)
        raise UploadError(f"robot.toml not applied: {exc}") from None
    return UploadedRobot(folder=uploaded.folder, robot=robot, toml_text=text, inferred=False)
