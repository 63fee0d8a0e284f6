"""Derived data kept on disk between processes, keyed by everything it is derived from.

A robot's searched defaults (:mod:`.default_search`) cost one plan per
candidate — seconds on a full-size humanoid — and are a pure function of the
robot's files and of this package's code.  They are stored as small JSON
files under the user's cache folder, named by the SHA-256 of

* the kind of value and its name (e.g. ``defaults``, the planner),
* the robot's ``robot.toml`` and URDF bytes,
* this package's version and the bytes of every module of ``planners/`` and
  ``robots/`` (a changed planner never reads an old result),

so a later process — a restarted server, the next command, a sweep's
workers — finds them at once.  The folder is ``$GAIT_DESIGNER_CACHE``, else
``$XDG_CACHE_HOME/gait-designer``, else ``~/.cache/gait-designer``;
``GAIT_DESIGNER_CACHE=off`` keeps nothing on disk.  A folder that cannot be
written, or a damaged entry, is the same as no entry: the value is computed.
"""
from __future__ import annotations

import functools
import hashlib
import json
import os
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING, Any

from gait_designer.planners.common.robot_cache import per_robot_model

if TYPE_CHECKING:
    from gait_designer.robots import Robot

CACHE_ENV = "GAIT_DESIGNER_CACHE"


def cache_dir() -> Path | None:
    """The cache folder (module docstring), or None when switched off."""
    chosen = os.environ.get(CACHE_ENV, "")
    if chosen.lower() == "off":
        return None
    if chosen:
        return Path(chosen)
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "gait-designer"


@functools.lru_cache(maxsize=1)
def code_key() -> str:
    """SHA-256 of the package version and of every module of ``planners/`` and ``robots/`` (once per process)."""
    from gait_designer import __version__
    from gait_designer import robots as robots_pkg

    digest = hashlib.sha256(str(__version__).encode())
    for root in (Path(__file__).resolve().parents[1], Path(robots_pkg.__file__).resolve().parent):
        for path in sorted(root.rglob("*.py")):
            digest.update(path.relative_to(root).as_posix().encode() + b"\0" + path.read_bytes())
    return digest.hexdigest()


@per_robot_model(maxsize=32)
def robot_key(robot: Robot) -> str:
    """SHA-256 of the robot's ``robot.toml`` and URDF, once per robot model (an edited file loads a new model)."""
    digest = hashlib.sha256(robot.toml_path.read_bytes() + b"\0")
    digest.update(robot.urdf_path.read_bytes())
    return digest.hexdigest()


def _entry(kind: str, name: str, robot: Robot) -> Path | None:
    folder = cache_dir()
    if folder is None:
        return None
    key = hashlib.sha256(f"{kind}\0{name}\0{robot_key(robot)}\0{code_key()}".encode()).hexdigest()
    return folder / kind / f"{key}.json"


def load(kind: str, name: str, robot: Robot) -> dict[str, Any] | None:
    """The stored value of ``kind``/``name`` for ``robot``, or None."""
    try:
        path = _entry(kind, name, robot)
        if path is None or not path.is_file():
            return None
        value = json.loads(path.read_text())
        return value if isinstance(value, dict) else None
    except (OSError, ValueError):
        return None


def store(kind: str, name: str, robot: Robot, value: dict[str, Any]) -> None:
    """Keep ``value`` (plain JSON) for ``kind``/``name`` of ``robot``; whole or not at all, silently skipped when
    the folder cannot be written."""
    try:
        path = _entry(kind, name, robot)
        if path is None:
            return
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=".entry.", suffix=".tmp", dir=path.parent)
        try:
            with os.fdopen(fd, "w") as f:
                json.dump(value, f, default=_plain)
            os.replace(tmp, path)
        finally:
            if os.path.exists(tmp):
                os.unlink(tmp)
    except (OSError, TypeError, ValueError):
        return


def _plain(value: Any) -> Any:
    """numpy scalars as Python numbers (anything else is not plain JSON: TypeError)."""
    if hasattr(value, "item"):
        return value.item()
    raise TypeError(f"{type(value).__name__} is not JSON")
