"""Playback of a plan: the clock of one session, and one ticker thread that advances every playing session.

:class:`Playback` is the pure state (time [s], playing, speed, loop);
:meth:`Playback.advance` moves it by a wall-clock interval.  :class:`Ticker`
calls ``tick(wall_dt)`` on every registered session about ``fps`` times a
second from a single thread, and lowers its rate when the ticks take long
(so many playing tabs share the machine instead of starving planning).
"""
from __future__ import annotations

import threading
import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass


@dataclass
class Playback:
    """Playback clock: ``time`` [s] in ``[0, duration]``, ``speed`` (1 = real time), ``loop``."""

    time: float = 0.0
    duration: float = 0.0
    playing: bool = False
    speed: float = 1.0
    loop: bool = True

    def advance(self, wall_dt: float) -> bool:
        """Advance by ``wall_dt`` wall-clock seconds; returns whether the time changed.

        At the end the clock wraps to 0 when looping, else stops at the end.
        """
        if not self.playing or self.duration <= 0:
            return False
        t = self.time + max(wall_dt, 0.0) * self.speed
        if t > self.duration:
            if self.loop:
                t = t % self.duration if self.duration > 0 else 0.0
            else:
                t = self.duration
                self.playing = False
        self.time = t
        return True

    def seek(self, t: float) -> None:
        """Jump to ``t`` [s] (clamped to the plan)."""
        self.time = min(max(float(t), 0.0), self.duration)

    def set_duration(self, duration: float) -> None:
        """A new plan of ``duration`` [s]: keep the time where it fits."""
        self.duration = max(float(duration), 0.0)
        self.time = min(self.time, self.duration)


class Ticker:
    """One thread calling every registered ``tick(wall_dt)`` about ``fps`` times a second."""

    def __init__(self, fps: float = 30.0, *, max_duty: float = 0.5):
        self.period = 1.0 / float(fps)
        self.max_duty = float(max_duty)
        self._ticks: dict[int, Callable[[float], None]] = {}
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._loop, name="playback-ticker", daemon=True)
        self._thread.start()

    def add(self, key: int, tick: Callable[[float], None]) -> None:
        with self._lock:
            self._ticks[key] = tick

    def remove(self, key: int) -> None:
        with self._lock:
            self._ticks.pop(key, None)

    def stop(self) -> None:
        self._stop.set()
        self._thread.join(timeout=2.0)

    def _loop(self) -> None:
        last = time.monotonic()
        while not self._stop.is_set():
            start = time.monotonic()
            wall_dt, last = start - last, start
            with self._lock:
                ticks = list(self._ticks.values())
            for tick in ticks:
                try:
                    tick(wall_dt)
                except Exception:
                    traceback.print_exc()
            busy = time.monotonic() - start
            # sleep at least the frame period, and long enough that ticking uses at most max_duty of a core
            self._stop.wait(max(self.period - busy, busy * (1.0 / self.max_duty - 1.0), 0.001))
