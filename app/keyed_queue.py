"""The pending work of many sessions: the newest request per key, keys taking turns.

Both background pools of the designer — planning (:mod:`app.worker`) and
physics checks (:mod:`app.sim_jobs`) — serve many browser tabs by the same
rules: a key (a session) has at most one pending request, a newer one
replacing it (a storm of slider edits collapses into one), and keys are
served in the order they asked (round robin), so one busy tab cannot starve
the rest.  The queue holds no lock: the pool that owns it guards every call
with its own condition, and :func:`wait_for_work` waits on that condition.
"""
from __future__ import annotations

import collections
import threading
from collections.abc import Callable, Hashable
from typing import Generic, TypeVar

T = TypeVar("T")
J = TypeVar("J")


class LatestPerKey(Generic[T]):
    """One pending item per key (the newest), and the keys' turns in the order they asked."""

    def __init__(self) -> None:
        self._items: dict[Hashable, T] = {}
        self._turns: collections.deque[Hashable] = collections.deque()

    def put(self, key: Hashable, item: T, *, take_turn: bool = True) -> T | None:
        """Make ``item`` the pending item of ``key`` (with ``take_turn``, ``key`` also queues for a turn);
        returns the pending item it replaced, if any."""
        old = self._items.pop(key, None)
        self._items[key] = item
        if take_turn:
            self.take_turn(key)
        return old

    def take_turn(self, key: Hashable) -> None:
        """Queue ``key`` at the back of the turns, unless it already waits for one."""
        if key not in self._turns:
            self._turns.append(key)

    def discard(self, key: Hashable) -> T | None:
        """Drop the pending item of ``key`` (returned, if any); its place in the turns stays for a newer one."""
        return self._items.pop(key, None)

    def remove(self, key: Hashable) -> T | None:
        """Drop the pending item of ``key`` (returned, if any) and its place in the turns."""
        try:
            self._turns.remove(key)
        except ValueError:
            pass
        return self._items.pop(key, None)

    def pop_next(self) -> tuple[Hashable, T] | None:
        """The key whose turn it is and its pending item (both taken out); None when no key waits."""
        while self._turns:
            key = self._turns.popleft()
            item = self._items.pop(key, None)
            if item is not None:
                return key, item
        return None

    def waiting(self) -> bool:
        """Whether some key waits for a turn."""
        return bool(self._turns)

    def clear(self) -> None:
        """Drop every pending item and turn."""
        self._items.clear()
        self._turns.clear()

    def __contains__(self, key: Hashable) -> bool:
        return key in self._items

    def __len__(self) -> int:
        return len(self._items)


def wait_for_work(cond: threading.Condition, next_job: Callable[[], J | None],
                  stopping: Callable[[], bool]) -> J | None:
    """The next job from ``next_job()``, waiting on ``cond`` (held by the caller) until there is one;
    None once ``stopping()``."""
    while not stopping():
        job = next_job()
        if job is not None:
            return job
        cond.wait()
    return None
