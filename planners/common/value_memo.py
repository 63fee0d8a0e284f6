"""The last results of a pure function of arrays, found again by the arrays' values.

An iterative planner asks for the same derived quantity many times per
iteration from inputs that do not change between iterations (the waist's
orientation and the soles of the straight-legged walk stay fixed while its
heights move): :class:`ValueMemo` keeps the last ``size`` results and returns
one when the arguments are equal (``np.array_equal``, a few microseconds)
instead of computing it again.  The result is shared: callers must not
change it.  Thread-safe.
"""
from __future__ import annotations

import threading
from collections.abc import Callable, Hashable
from typing import Generic, TypeVar

import numpy as np

T = TypeVar("T")


class ValueMemo(Generic[T]):
    """``memo(key, *arrays, context=c)`` = ``fn(c, *arrays)``, from the last ``size`` calls when ``key`` and the
    arrays' values match (``key`` stands for ``context``, which is not compared)."""

    def __init__(self, fn: Callable[..., T], size: int = 8):
        self.fn, self.size = fn, int(size)
        self._entries: list[tuple[Hashable, tuple[np.ndarray, ...], T]] = []
        self._lock = threading.Lock()

    def __call__(self, key: Hashable, *arrays: np.ndarray, context: object = None) -> T:
        with self._lock:
            for k, args, value in self._entries:
                if k == key and all(a.shape == b.shape and np.array_equal(a, b) for a, b in zip(args, arrays)):
                    return value
        value = self.fn(context, *arrays)
        with self._lock:
            self._entries.insert(0, (key, tuple(np.array(a, copy=True) for a in arrays), value))
            del self._entries[self.size:]
        return value
