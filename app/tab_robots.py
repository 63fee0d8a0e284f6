"""The robots one browser tab uploaded: label → uploaded robot folder, in a scratch folder removed with the tab.

Nobody else sees them (a ``--shared`` server has one session, so its robots are everyone's).  At most
``MAX_ROBOTS`` per tab; each upload gets its own folder (``app.robot_upload``).
"""
from __future__ import annotations

import shutil
import tempfile
import threading
from collections.abc import Callable, Collection
from pathlib import Path

from gait_designer.app.robot_upload import UploadedRobot, UploadError, replace_toml, unpack_robot
from gait_designer.robots import Robot

MAX_ROBOTS = 8     # uploads a tab may keep


class TabRobots:
    """A tab's uploaded robots; ``taken()`` gives the labels already in the Robot list (the shipped ones)."""

    def __init__(self, taken: Callable[[], Collection[str]]):
        self._taken = taken
        self._robots: dict[str, UploadedRobot] = {}
        self._scratch: Path | None = None
        self._lock = threading.Lock()

    @property
    def labels(self) -> tuple[str, ...]:
        return tuple(self._robots)

    def __contains__(self, label: object) -> bool:
        return label in self._robots

    def robot(self, label: str) -> Robot | None:
        entry = self._robots.get(label)
        return entry.robot if entry is not None else None

    def entry(self, label: str) -> UploadedRobot | None:
        return self._robots.get(label)

    def _label(self, name: str) -> str:
        taken = set(self._taken()) | set(self._robots)
        label, k = f"{name} (uploaded)", 2
        while label in taken:
            label, k = f"{name} (uploaded {k})", k + 1
        return label

    def add(self, filename: str, content: bytes) -> str:
        """Unpack and load an upload; its label in the Robot list.  Raises :class:`UploadError`."""
        with self._lock:
            if len(self._robots) >= MAX_ROBOTS:
                raise UploadError(f"this tab holds {MAX_ROBOTS} uploaded robots already; reload the page to start over")
            if self._scratch is None:
                self._scratch = Path(tempfile.mkdtemp(prefix="gait-designer-tab-"))
            scratch = self._scratch
        uploaded = unpack_robot(filename, content, scratch)
        with self._lock:
            label = self._label(uploaded.robot.name)
            self._robots[label] = uploaded
        return label

    def edit(self, label: str, text: str) -> Robot:
        """Replace the robot.toml of ``label`` by ``text``; the reloaded robot.  Raises :class:`UploadError`."""
        with self._lock:
            entry = self._robots.get(label)
            if entry is None:
                raise UploadError("only an uploaded robot's robot.toml can be edited; add a robot first")
            self._robots[label] = replace_toml(entry, text)
            return self._robots[label].robot

    def close(self) -> None:
        """Remove every uploaded file of the tab."""
        with self._lock:
            self._robots.clear()
            if self._scratch is not None:
                shutil.rmtree(self._scratch, ignore_errors=True)
                self._scratch = None
