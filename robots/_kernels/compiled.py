"""When the compiled kernels (:mod:`.compiled_leg`, :mod:`.compiled_zmp`, :mod:`.compiled_dynamics`) are used
instead of numpy's.

Their entry points are cached on disk (:mod:`.jit`): compiled once per machine (about 20 s), next to the
installed sources or, where those cannot be written, in numba's per-user cache
folder (``NUMBA_CACHE_DIR`` chooses another); a later process loads them in
about 0.3 s, plus numba's own import.

That start-up is worth it in a process that plans many times, not in a
one-shot command, so the kernels are used once :func:`preload` has run: the
designer server's planning processes call it in the background when they
start (their first plans use numpy until it is done), the benchmarks before
their first plan, and sweep and tuning workers when the process that asked
for the sweep uses them (the same kernels give the same digits).  ``GAIT_DESIGNER_KERNELS``
overrides: ``compiled`` uses them in any process (loaded on first use),
``numpy`` never.  The numpy kernels stay the reference that tests hold the
compiled ones to (1e-9).
"""
from __future__ import annotations

import importlib.util
import os
import threading

KERNELS_ENV = "GAIT_DESIGNER_KERNELS"
_STATE = {"loaded": False}
_LOCK = threading.Lock()


def available() -> bool:
    """Whether numba is installed (without importing it)."""
    return importlib.util.find_spec("numba") is not None


def enabled() -> bool:
    """Whether the compiled kernels are used now (module docstring)."""
    choice = os.environ.get(KERNELS_ENV, "").lower()
    if choice == "numpy":
        return False
    if choice == "compiled" and not _STATE["loaded"]:
        preload()
    return _STATE["loaded"]


def preload(*, background: bool = False) -> None:
    """Load (compiling the first time on a machine) the compiled kernels, then use them; a no-op without numba
    or with ``GAIT_DESIGNER_KERNELS=numpy``.  ``background`` does it in a daemon thread and returns at once."""
    if _STATE["loaded"] or not available() or os.environ.get(KERNELS_ENV, "").lower() == "numpy":
        return
    if background:
        threading.Thread(target=preload, name="compiled-kernels", daemon=True).start()
        return
    with _LOCK:
        if _STATE["loaded"]:
            return
        from gait_designer.robots._kernels import compiled_dynamics, compiled_leg, compiled_zmp

        compiled_zmp.warm_up()
        compiled_leg.warm_up()
        compiled_dynamics.warm_up()
        _STATE["loaded"] = True
