"""numba's ``njit`` with the project's settings.

``njit(fn)`` or ``njit(cache=True)(fn)``: ``fastmath`` off (the compiled
kernels give the numpy reference's numbers to rounding), ``error_model="numpy"``
(a division by zero gives inf/NaN as numpy does), the GIL released.  Entry
points (``cache=True``) are kept in numba's on-disk cache; helpers are
inlined into them.  Imported only once the compiled kernels are wanted
(:mod:`.compiled`).
"""
from __future__ import annotations

from collections.abc import Callable
from typing import Any

OPTIONS = {"fastmath": False, "error_model": "numpy", "nogil": True}


def njit(fn: Callable | None = None, *, cache: bool = False) -> Any:
    """``numba.njit`` with :data:`OPTIONS`: ``cache`` for the entry points the callers call; the helpers
    without it are inlined into them (a call per body and frame would cost more than its arithmetic)."""
    import numba

    if fn is None:
        return lambda f: njit(f, cache=cache)
    return numba.njit(cache=cache, **OPTIONS)(fn) if cache else numba.njit(inline="always", **OPTIONS)(fn)
