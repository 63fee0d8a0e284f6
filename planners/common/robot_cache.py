"""Values derived from a loaded robot, computed once per robot model.

A robot folder loads into one :class:`~gait_designer.robots.Robot` with its own
pinocchio model (a changed robot.toml or URDF loads a new one), so a value that
is a function of the loaded robot — its size factor, its default step period,
its Furuta twin — is keyed by the model's identity.  The model is kept beside
the value, so a freed model's id reused by a new one is never mistaken for it.
"""
from __future__ import annotations

import functools
from collections.abc import Callable
from typing import TYPE_CHECKING, Any, TypeVar

if TYPE_CHECKING:
    from gait_designer.robots import Robot

T = TypeVar("T")


def per_robot_model(fn: Callable[[Robot], T] | None = None, *, maxsize: int = 256) -> Any:
    """Memoise ``fn(robot)`` per robot model (module docstring); the store is emptied past ``maxsize`` entries.

    Use as ``@per_robot_model`` or ``@per_robot_model(maxsize=16)``; ``wrapper.cache_clear()`` empties it,
    ``wrapper.peek(robot)`` gives the value if it is known (else None) without computing it, ``wrapper.put(robot,
    value)`` sets it.
    """
    def decorate(fn: Callable[[Robot], T]) -> Callable[[Robot], T]:
        store: dict[int, tuple[object, T]] = {}

        @functools.wraps(fn)
        def wrapper(robot: Robot) -> T:
            entry = store.get(id(robot.model))
            if entry is None or entry[0] is not robot.model:
                if len(store) > maxsize:
                    store.clear()
                entry = store[id(robot.model)] = (robot.model, fn(robot))
            return entry[1]

        def peek(robot: Robot) -> T | None:
            """The value for ``robot`` if it has been computed, else None (nothing is computed)."""
            entry = store.get(id(robot.model))
            return entry[1] if entry is not None and entry[0] is robot.model else None

        def put(robot: Robot, value: T) -> None:
            """Take ``value`` as the value for ``robot`` (found elsewhere, e.g. by the plan the user saw)."""
            store[id(robot.model)] = (robot.model, value)

        wrapper.cache_clear = store.clear  # type: ignore[attr-defined]
        wrapper.peek, wrapper.put = peek, put  # type: ignore[attr-defined]
        return wrapper

    return decorate if fn is None else decorate(fn)
