"""The physics check of one session: ask for it, show it, drop it when it no longer belongs to the plan on screen.

A check simulates the plan on screen as the joint table the Export tab would
write (its Rate and its "Servo-compliance compensation" setting), in the
background (:mod:`app.sim_jobs`).  Asked for by the Simulate button and by
every change of those Export settings; the newest request wins: each gets
the next number, and a result is shown only if it is the newest request's and
the plan it simulated is still on screen.  A new plan (or robot) clears the
check: the simulated robot and COP trace (:mod:`app.sim_view`), the
``COP (simulated)`` plot series, the verdicts in the Gait and Export tabs.

Runs under its session's lock (the ``lock`` given), as the sequencer does.
"""
from __future__ import annotations

import threading
from collections.abc import Callable
from typing import Any

import viser

from gait_designer.app.errors import describe_error
from gait_designer.app.panel import Panel
from gait_designer.app.sim_jobs import SimRequest, SimulationPool
from gait_designer.app.sim_view import SimScene, cop_on
from gait_designer.planners import GaitPlan
from gait_designer.robots import Robot


class SimControl:
    """One session's physics check; ``gone()``: the session's tab has closed; ``clock()``: the playback time [s]."""

    def __init__(self, lock: threading.RLock, target: viser.ViserServer | viser.ClientHandle, robot: Robot,
                 panel: Panel, pool: SimulationPool | None, key: int, gone: Callable[[], bool],
                 clock: Callable[[], float]):
        self._cond = threading.Condition(lock)
        self.target = target
        self.panel = panel
        self.pool = pool
        self.key = key
        self._gone = gone
        self._clock = clock
        self.scene = SimScene(target, robot)
        self.robot = robot
        self.seq = 0                      # the newest request
        self._done = 0                    # the newest request answered (or given up)
        self.plan: GaitPlan | None = None    # the plan of the newest request
        self.check: Any = None            # the PhysicsCheck on screen
        self.last_error: str | None = None

    def request(self, plan: GaitPlan | None, rate_hz: float, compensation: bool) -> int:
        """Simulate ``plan`` as exported at ``rate_hz`` [Hz] with or without ``compensation``; returns its number."""
        with self._cond:
            if plan is None or self.pool is None:
                self.panel.show_sim_idle("*Nothing to simulate yet: wait for a plan.*" if plan is None else
                                         "*This designer runs no physics checks.*")
                return self.seq
            self.seq += 1
            seq = self.seq
            self.plan = plan
            request = SimRequest(robot=self.robot, plan=plan, rate_hz=float(rate_hz), compensation=bool(compensation),
                                 seq=seq, on_result=self._on_result, on_error=self._on_error)
            self.panel.show_sim_running(rate_hz, compensation)
        self.pool.submit(self.key, request)
        return seq

    def _wanted(self, seq: int) -> bool:
        return not self._gone() and seq == self.seq

    def _on_result(self, check: Any, seq: int) -> None:
        with self._cond:
            if not self._wanted(seq):
                return
            self.check = check
            self.last_error = None
            self.scene.show(check, self._clock())
            result = check.result
            self.panel.show_sim(check, cop=lambda t: cop_on(result, t))
            self._finish(seq)

    def _on_error(self, exc: BaseException, seq: int) -> None:
        with self._cond:
            if not self._wanted(seq):
                return
            self.last_error = describe_error(exc)
            self.panel.show_sim_failure(self.last_error)
            self._finish(seq)

    def _finish(self, seq: int) -> None:
        self._done = max(self._done, seq)
        self._cond.notify_all()

    def clear(self, *, robot: Robot | None = None) -> None:
        """The plan on screen changed (or, with ``robot``, the robot did): drop the check and any on its way."""
        with self._cond:
            outstanding = self._done < self.seq
            if self.check is None and not outstanding and robot is None and self.plan is None:
                return
            self.seq += 1
            self._finish(self.seq)
            self.plan = self.check = None
            self.last_error = None
            self.scene.clear()
            if robot is not None:
                self.robot = robot
                self.scene = SimScene(self.target, robot)
            self.panel.show_sim(None)
        if outstanding and self.pool is not None:
            self.pool.forget(self.key)

    def set_time(self, t: float) -> None:
        """Pose the simulated robot at playback time ``t`` [s]."""
        if self.check is not None:
            self.scene.set_time(t)

    def wait(self, timeout: float = 60.0) -> Any:
        """Block until the newest request is answered; returns the check on screen (None after a failure)."""
        with self._cond:
            if not self._cond.wait_for(lambda: self._done >= self.seq, timeout):
                raise TimeoutError(f"no physics check within {timeout} s (request {self.seq})")
            return self.check

    def close(self) -> None:
        with self._cond:
            self.seq += 1
            self._finish(self.seq)
        if self.pool is not None:
            self.pool.forget(self.key)
