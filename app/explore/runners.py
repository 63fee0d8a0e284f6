"""Where the rows of a sweep or a search are computed: a local process pool or a Dask distributed cluster.

Both run :func:`.rows.design_row` on :class:`.rows.Design` values and give
the rows back as they finish (:meth:`Runner.rows`); the sweep sorts them by
``index``, so the table is the same whichever runs it.

* :class:`LocalRunner` — a :class:`concurrent.futures.ProcessPoolExecutor`,
  one process per core by default.
* :class:`DaskRunner` — a ``distributed.Client`` connected to the scheduler at
  ``--cluster ADDRESS``.  A robot that is not shipped with the package travels
  as a bundle (:mod:`.robot_bundle`), scattered to every worker once.  A task
  whose worker is lost is run again elsewhere by the scheduler (``retries``
  more times for a task that raised, though a design that fails to plan is a
  row with its error, not a raised task).

Dask rather than Ray: it is pure Python (a small install, nothing compiled),
a two-worker local cluster starts in about a second (tests start their own),
``dask scheduler`` / ``dask worker ADDRESS`` on any machine with this package
is the whole set-up, and it re-runs the in-flight tasks of a lost worker by
itself.
"""
from __future__ import annotations

import os
from collections.abc import Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from dataclasses import replace
from typing import Any, Protocol

from gait_designer.app.errors import ClusterError
from gait_designer.app.explore.robot_bundle import unpacked_source
from gait_designer.app.explore.rows import Design, design_row, error_row
from gait_designer.robots import compiled_kernels, preload_kernels

TASK_RETRIES = 2               # extra runs of a task that raised on a worker
CONNECT_TIMEOUT_S = 5.0        # [s] to reach the scheduler
WORKER_TIMEOUT_S = 30.0        # [s] for the cluster to have a worker


class Runner(Protocol):
    """Computes rows; ``workers`` is how many designs run at once."""

    workers: int

    def rows(self, designs: Sequence[Design]) -> Iterator[dict[str, Any]]: ...

    def close(self) -> None: ...


def default_workers() -> int:
    """One worker per core of this machine."""
    return max(1, os.cpu_count() or 1)


class LocalRunner:
    """A process pool on this machine (``workers`` processes, default one per core)."""

    def __init__(self, workers: int | None = None):
        self.workers = max(1, int(workers) if workers else default_workers())
        self._pool = self._new_pool()

    def _new_pool(self) -> ProcessPoolExecutor:
        return ProcessPoolExecutor(max_workers=self.workers, initializer=worker_setup, initargs=(compiled_kernels(),))

    def rows(self, designs: Sequence[Design]) -> Iterator[dict[str, Any]]:
        """The rows as they finish.  A worker process that dies (a crash in a native library, the memory killer)
        breaks the pool and every plan then in flight: those designs run again one at a time in a new pool, so
        the one that kills its process is found and becomes a row with that error; the others are planned."""
        futures = {self._pool.submit(design_row, d): d for d in designs}
        broken: list[Design] = []
        try:
            for future in as_completed(futures):
                try:
                    yield future.result()
                except BrokenProcessPool:
                    broken.append(futures[future])
        finally:
            for future in futures:
                future.cancel()
        dead = bool(broken)
        for design in sorted(broken, key=lambda d: d.index):
            if dead:
                self._pool.shutdown(wait=False, cancel_futures=True)
                self._pool, dead = self._new_pool(), False
            try:
                yield self._pool.submit(design_row, design).result()
            except BrokenProcessPool:
                dead = True
                yield error_row(design.index, design.values, "the worker process died planning this design")

    def close(self) -> None:
        self._pool.shutdown(wait=True, cancel_futures=True)


_M_TRIM_THRESHOLD, _M_MMAP_THRESHOLD = -1, -3      # glibc mallopt() parameters
MALLOC_THRESHOLD_BYTES = 32 << 20                 # 32 MiB: glibc's largest mmap threshold on 64-bit machines
_SET_UP = False


def worker_setup(compiled: bool = False) -> None:
    """Make this process a plain numeric worker, once: one BLAS/OpenMP thread, the compiled kernels when the
    process that asked for the sweep uses them (``compiled``: the same kernels give the same digits, which the
    physics check would otherwise carry to a tenth of a percent of the distance walked;
    :func:`gait_designer.robots.preload_kernels`), and glibc's malloc keeping freed memory up to 32 MiB.

    One thread: the workers already fill the cores, and sums taken in the same order on every worker give the
    same digits (a 4-thread BLAS and a 1-thread one differ in the last bits, which the convergent calculation
    carries to 1e-6 of a metric).  Malloc: a Dask worker starts with ``MALLOC_TRIM_THRESHOLD_=65536``, which
    hands every freed block of the planners' arrays back to the system and makes a plan 35-50 % slower
    (measured: mk3 sway 88 ms in a plain process, 141 ms in a Dask worker, 86 ms after this).
    """
    global _SET_UP
    if _SET_UP:
        return
    from threadpoolctl import threadpool_limits

    threadpool_limits(1)
    if compiled:
        preload_kernels()
    try:
        import ctypes

        libc = ctypes.CDLL("libc.so.6")
        libc.mallopt(_M_TRIM_THRESHOLD, MALLOC_THRESHOLD_BYTES)
        libc.mallopt(_M_MMAP_THRESHOLD, MALLOC_THRESHOLD_BYTES)
    except (OSError, AttributeError):      # not glibc: its allocator keeps its own defaults
        pass
    _SET_UP = True


def _row_on_worker(design: Design, bundle: bytes | None, compiled: bool = False) -> dict[str, Any]:
    """A Dask task: the row of ``design``, its robot unpacked from ``bundle`` when it came as one, with the
    kernels of the process that asked (``compiled``)."""
    worker_setup(compiled)
    return design_row(replace(design, robot=unpacked_source(design.robot, bundle)))


class DaskRunner:
    """The designs on a Dask distributed cluster whose scheduler listens at ``address`` (``tcp://host:8786``)."""

    def __init__(self, address: str, *, bundle: bytes | None = None):
        try:
            from distributed import Client
        except ImportError:                                  # pragma: no cover - a declared dependency
            raise ClusterError("--cluster needs the 'distributed' package; pip install 'dask[distributed]'") from None
        self.address = address
        try:
            self.client = Client(address, timeout=CONNECT_TIMEOUT_S, set_as_default=False)
        except (OSError, TimeoutError, ValueError) as exc:
            raise ClusterError(f"--cluster {address}: cannot reach a Dask scheduler there ({_short(exc)}); start "
                               "one with 'dask scheduler' and workers with 'dask worker ADDRESS', or leave out "
                               "--cluster to run on this machine") from None
        try:
            self.client.wait_for_workers(1, timeout=WORKER_TIMEOUT_S)
        except (OSError, TimeoutError) as exc:
            self.client.close()
            raise ClusterError(f"--cluster {address}: the scheduler has no worker ({_short(exc)}); start one with "
                               f"'dask worker {address}'") from None
        self.workers = max(1, sum(w.get("nthreads", 1) for w in self.client.scheduler_info()["workers"].values()))
        self._bundle = self.client.scatter(bundle, broadcast=True) if bundle is not None else None

    def rows(self, designs: Sequence[Design]) -> Iterator[dict[str, Any]]:
        from distributed import as_completed as dask_completed

        futures = {self.client.submit(_row_on_worker, d, self._bundle, compiled_kernels(), pure=False,
                                      retries=TASK_RETRIES): d
                   for d in designs}
        try:
            for future in dask_completed(list(futures), loop=self.client.loop):
                try:
                    yield future.result()
                except Exception as exc:  # the task killed its workers (KilledWorker) or could not get its robot
                    d = futures[future]
                    yield error_row(d.index, d.values, f"on the cluster: {type(exc).__name__}: {exc}")
        finally:
            self.client.cancel(list(futures))

    def close(self) -> None:
        self.client.close()


def _short(exc: BaseException) -> str:
    return " ".join(str(exc).split())[:160] or type(exc).__name__
