"""What a plan's display needs, computed once per plan and shared by every tab that shows it.

Under a class's load most results are plans another tab made already
(:mod:`app.plan_cache`); the traces, the robot's link poses and the charts'
data are then the same for every tab showing that plan on the same robot,
and only their sending is per tab.  :func:`per_plan` keeps the value of
``compute()`` for (plan, key) in an :class:`app.plan_cache.LruStore`, the plan
held by its entry (so its identity stays valid), the least recently used
entries dropped beyond ``SIZE``.
Values are shared: callers must not change them.
"""
from __future__ import annotations

from collections.abc import Callable, Hashable
from typing import Any, TypeVar

from gait_designer.app.plan_cache import LruStore

T = TypeVar("T")

SIZE = 96         # entries: three per plan (scene, traces, charts), about 1 MB each on Mk.3
_STORE = LruStore(SIZE)


def per_plan(plan: Any, key: Hashable, compute: Callable[[], T]) -> T:
    """``compute()`` for ``plan`` and ``key`` (everything else the value depends on), computed once."""
    k = (id(plan), key)
    value = _STORE.get(k)
    if value is None:
        value = compute()
        _STORE.put(k, value, keep=plan)
    return value
