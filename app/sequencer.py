"""The plan requests of one session, in order: the newest wins, and results stream in without going back in time.

Every request gets the next sequence number.  The planning pool
(:mod:`app.worker`) may deliver several results per request (a first
analytic plan, intermediate plans, the final plan) and results of requests
that a newer one superseded; :meth:`PlanSequencer.wants` lets a result
through only if it is not older than the one on screen (nor a second final
result of the same request), nor older than the last switch of robot or
planner (:meth:`PlanSequencer.start_over`).  The session is idle once its
newest request has delivered its final plan or failed.

A sequencer has no lock of its own: it runs under its session's lock, which
its condition variable shares.
"""
from __future__ import annotations

import threading
import time

#: seconds between two progress reports that are shown
PROGRESS_INTERVAL = 0.1


class PlanSequencer:
    """Sequence numbers and delivery state of one session's plan requests; see the module docstring."""

    def __init__(self, lock: threading.RLock, *, progress_interval: float = PROGRESS_INTERVAL):
        self._cond = threading.Condition(lock)
        self.progress_interval = float(progress_interval)
        self.seq = 0                  # the newest request
        self._shown = -1              # the request whose result is on screen
        self._shown_final = False
        self._floor = 0               # results of requests before this one belong to another robot or planner
        self._done = 0                # the newest request that finished (final plan shown, or failed)
        self._last_progress = 0.0

    def next(self) -> int:
        """Number a new request."""
        with self._cond:
            self.seq += 1
            return self.seq

    def start_over(self) -> None:
        """The robot or planner changed: results of the requests made so far are not wanted any more."""
        with self._cond:
            self._floor = self.seq + 1

    def is_newest(self, seq: int) -> bool:
        return seq == self.seq

    def wants(self, seq: int) -> bool:
        """Whether a result of request ``seq`` may replace the one on screen."""
        return not (seq < self._shown or seq < self._floor or (seq == self._shown and self._shown_final))

    def shown(self, seq: int, final: bool) -> bool:
        """A result of request ``seq`` is on screen; returns whether it belongs to the newest request."""
        with self._cond:
            self._shown, self._shown_final = seq, final
            newest = seq == self.seq
            if final and newest:
                self._done = max(self._done, seq)
            self._cond.notify_all()
            return newest

    def failed(self, seq: int) -> bool:
        """Request ``seq`` failed; returns whether to report it (False: a newer request is on its way)."""
        with self._cond:
            if seq >= self.seq:
                self._done = max(self._done, seq)
            self._cond.notify_all()
            return seq >= self.seq

    def progress_due(self, seq: int) -> bool:
        """Whether to show a progress report of request ``seq`` now (the newest, and not too soon after the last)."""
        now = time.monotonic()
        if seq != self.seq or now - self._last_progress < self.progress_interval:
            return False
        self._last_progress = now
        return True

    def wake(self) -> None:
        """Wake :meth:`wait_idle` callers (the session closed)."""
        with self._cond:
            self._cond.notify_all()

    def wait_idle(self, timeout: float = 30.0) -> None:
        """Block until the newest request has finished; raises TimeoutError after ``timeout`` seconds."""
        with self._cond:
            if not self._cond.wait_for(lambda: self._done >= self.seq, timeout):
                raise TimeoutError(f"no plan within {timeout} s (request {self.seq}, done {self._done})")
