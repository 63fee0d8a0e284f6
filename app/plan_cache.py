"""Finished plans shared by every tab of a server: the same robot, planner and values give the same plan.

A class moves the same sliders to the same values; a plan asked for again is
delivered from here at once instead of being planned again.  Keyed by the
robot object (a shipped robot is one object for every tab; an uploaded one
is its tab's own, so tabs never see each other's uploads), the planner's
name and the values (their ``repr``, sorted by name); least recently used
entries go first beyond ``size`` plans.  Thread-safe.
"""
from __future__ import annotations

import collections
import threading
from collections.abc import Hashable
from typing import Any

from gait_designer.planners import GaitPlan
from gait_designer.robots import Robot


def plan_key(robot: Robot, planner: str, values: dict[str, Any]) -> Hashable:
    """The cache key of one request (the robot by identity: an entry keeps its robot alive)."""
    return id(robot), planner, tuple(sorted((str(k), repr(v)) for k, v in values.items()))


class PlanCache:
    """At most ``size`` finished plans, least recently used dropped first (``size`` 0 keeps none)."""

    def __init__(self, size: int):
        self.size = max(0, int(size))
        self._plans: collections.OrderedDict[Hashable, tuple[Robot, GaitPlan]] = collections.OrderedDict()
        self._lock = threading.Lock()
        self.hits = 0

    def get(self, robot: Robot, planner: str, values: dict[str, Any]) -> GaitPlan | None:
        """The plan kept for this request, or None."""
        if not self.size:
            return None
        key = plan_key(robot, planner, values)
        with self._lock:
            entry = self._plans.get(key)
            if entry is None:
                return None
            self._plans.move_to_end(key)
            self.hits += 1
            return entry[1]

    def put(self, robot: Robot, planner: str, values: dict[str, Any], plan: GaitPlan) -> None:
        """Keep ``plan`` for this request."""
        if not self.size:
            return
        key = plan_key(robot, planner, values)
        with self._lock:
            self._plans[key] = (robot, plan)
            self._plans.move_to_end(key)
            while len(self._plans) > self.size:
                self._plans.popitem(last=False)

    def __len__(self) -> int:
        return len(self._plans)
