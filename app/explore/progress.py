"""Progress of a sweep or a search, and the time left: a bar on a terminal, a line per 10 % otherwise."""
from __future__ import annotations

import sys
import time
from typing import TextIO


class Progress:
    """Counts finished points out of ``total`` (``done`` of them finished before, e.g. from a checkpoint).

    On a terminal a tqdm bar (rate and time left); otherwise one line each
    time another tenth is done: ``sweep: 40 % (160/400), 12 s so far, about 18 s left``.
    The time left is this run's time per point times the points left.
    """

    def __init__(self, total: int, *, done: int = 0, label: str = "sweep", stream: TextIO | None = None):
        self.total, self.done, self.label = int(total), int(done), label
        self.stream = stream if stream is not None else sys.stderr
        self._start_done = self.done
        self._t0 = time.monotonic()
        self._next_tenth = self.done * 10 // max(self.total, 1) + 1
        self._bar = None
        if _is_tty(self.stream):
            from tqdm import tqdm

            self._bar = tqdm(total=self.total, initial=self.done, desc=label, unit="plan", file=self.stream,
                             dynamic_ncols=True)

    def update(self, n: int = 1) -> None:
        self.done += n
        if self._bar is not None:
            self._bar.update(n)
            return
        crossed = False
        while self._next_tenth <= 10 and self.done * 10 >= self._next_tenth * self.total:
            self._next_tenth += 1
            crossed = True
        if crossed:
            print(self.line(), file=self.stream, flush=True)

    def seconds_left(self) -> float | None:
        """Estimated seconds to finish, from this run's pace (None before the first point)."""
        ran = self.done - self._start_done
        if ran <= 0:
            return None
        return (time.monotonic() - self._t0) / ran * max(self.total - self.done, 0)

    def line(self) -> str:
        pct = 100 * self.done // max(self.total, 1)
        left = self.seconds_left()
        eta = f", about {_duration(left)} left" if left is not None and self.done < self.total else ""
        return (f"{self.label}: {pct} % ({self.done}/{self.total}), "
                f"{_duration(time.monotonic() - self._t0)} so far{eta}")

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()


def _duration(seconds: float) -> str:
    if seconds < 90:
        return f"{seconds:.0f} s"
    if seconds < 5400:
        return f"{seconds / 60:.0f} min"
    return f"{seconds / 3600:.1f} h"


def _is_tty(stream: TextIO) -> bool:
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError):
        return False
