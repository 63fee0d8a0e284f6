"""Finished plans shared by every tab of a server: the same robot, planner and values give the same plan.

A class moves the same sliders to the same values; a plan asked for again is
delivered from here at once instead of being planned again.  Keyed by the
robot object (a shipped robot is one object for every tab; an uploaded one
is its tab's own, so tabs never see each other's uploads), the planner's
name and the values (their ``repr``, sorted by name); least recently used
entries go first beyond ``size`` plans.  :class:`LruStore` is the store
itself (:mod:`app.per_plan` keeps a plan's display data in one too).
Thread-safe.
"""
from __future__ import annotations

import collections
import threading
from collections.abc import Hashable
from typing import Any

from gait_designer.planners import GaitPlan
from gait_designer.robots import Robot


class LruStore:
    """At most ``size`` values by key, least recently used dropped first (``size`` 0 keeps none).

    Keys may hold ``id()``s: each entry keeps the objects named by ``keep``
    alive, so such an id cannot be reused while its entry is here."""

    def __init__(self, size: int):
        self.size = max(0, int(size))
        self._entries: collections.OrderedDict[Hashable, tuple[Any, Any]] = collections.OrderedDict()
        self._lock = threading.Lock()
        self.hits = 0

    def get(self, key: Hashable) -> Any | None:
        """The value kept for ``key``, or None."""
        with self._lock:
            entry = self._entries.get(key)
            if entry is None:
                return None
            self._entries.move_to_end(key)
            self.hits += 1
            return entry[1]

    def put(self, key: Hashable, value: Any, *, keep: Any = None) -> None:
        """Keep ``value`` for ``key`` (and ``keep`` alive with it)."""
        if not self.size:
            return
        with self._lock:
            self._entries[key] = (keep, value)
            self._entries.move_to_end(key)
            while len(self._entries) > self.size:
                self._entries.popitem(last=False)

    def __len__(self) -> int:
        return len(self._entries)


def plan_key(robot: Robot, planner: str, values: dict[str, Any]) -> Hashable:
    """The cache key of one request (the robot by identity: an entry keeps its robot alive)."""
    return id(robot), planner, tuple(sorted((str(k), repr(v)) for k, v in values.items()))


class PlanCache(LruStore):
    """At most ``size`` finished plans, by request (:func:`plan_key`)."""

    def plan(self, robot: Robot, planner: str, values: dict[str, Any]) -> GaitPlan | None:
        """The plan kept for this request, or None."""
        return self.get(plan_key(robot, planner, values))

    def keep(self, robot: Robot, planner: str, values: dict[str, Any], plan: GaitPlan) -> None:
        """Keep ``plan`` for this request."""
        self.put(plan_key(robot, planner, values), plan, keep=robot)
