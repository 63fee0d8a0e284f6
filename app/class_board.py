"""The class board: the designs every Tune run on this server found, for the teacher's screen in ``--shared`` mode.

Each finished search posts one :class:`BoardEntry` (who ran it, robot,
planner, the goal and the value reached, the design's parameters); the board
keeps the newest :data:`MAX_ENTRIES` and tells its listeners (the sessions
showing it) when it changes.  It holds numbers and names only, never files.
"""
from __future__ import annotations

import dataclasses
import threading
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

MAX_ENTRIES = 60


@dataclass(frozen=True)
class BoardEntry:
    """One tuned design: ``who`` ran the search, ``goal`` (``minimize electrical_energy_cycle_J``), ``value``
    reached, ``varied`` (the searched parameters' values), ``params`` (the whole design)."""

    who: str
    robot: str
    planner: str
    goal: str
    metric: str
    value: float | None
    varied: Mapping[str, Any] = field(default_factory=dict)
    params: Mapping[str, Any] = field(default_factory=dict)
    number: int = 0                   # given by the board: 1, 2, 3 … in the order posted, never reused


class ClassBoard:
    """A thread-safe list of :class:`BoardEntry`, newest last, and the callbacks to run when it changes."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._entries: list[BoardEntry] = []
        self._posted = 0
        self._listeners: dict[Any, Callable[[], None]] = {}

    def post(self, entry: BoardEntry) -> BoardEntry:
        """Add ``entry`` (numbered by the board) and tell the listeners; returns the numbered entry."""
        with self._lock:
            self._posted += 1
            entry = dataclasses.replace(entry, number=self._posted)
            self._entries = [*self._entries, entry][-MAX_ENTRIES:]
            listeners = list(self._listeners.values())
        for fn in listeners:
            try:
                fn()
            except Exception:  # a closing tab's view must not stop the others from hearing
                pass
        return entry

    def entries(self) -> list[BoardEntry]:
        """The entries, oldest first."""
        with self._lock:
            return list(self._entries)

    def listen(self, key: Any, fn: Callable[[], None]) -> None:
        """Call ``fn()`` after every post (a session's view, under ``key``)."""
        with self._lock:
            self._listeners[key] = fn

    def forget(self, key: Any) -> None:
        """Stop calling the listener of ``key`` (its tab closed)."""
        with self._lock:
            self._listeners.pop(key, None)
