"""Physics checks in the background: one bounded simulation worker shared by every tab, latest wins.

Where a simulation runs, and why.  A check (:func:`app.physics_check.check_in_physics`)
steps MuJoCo once per millisecond from a Python loop that takes a record per
control period: for the 0.3–1 s a walk takes it holds the interpreter lock
most of the time, so in the server process it would stall every tab's
sliders, scene and plot messages.  It therefore runs in a child process that
speaks the planning children's protocol (:mod:`app.plan_process`, the
``("simulate", ...)`` job), but in a child of its own, driven by one thread
of its own, rather than in one of the planning pool's workers: a simulation
never takes one of the (at most two) planning slots, so re-planning stays
as fast for every tab while a check runs, and at most one MuJoCo run is
going at any time (a bounded cost however many tabs click Simulate).  The
child starts with the first check (a designer nobody simulates in pays
nothing).  With ``processes=False`` (tests with planners registered at run
time) checks run in the worker thread itself.

Rules (each session is one ``key``):

* one pending request per key — a newer request (a new Simulate click, new
  Export settings) replaces the pending one;
* a request superseded while it runs (a newer request, or :meth:`forget` —
  a new plan on screen, the tab closed) runs to its end (MuJoCo has no
  cancel hook; a run is short) and its result is dropped, never delivered;
* keys take turns in the order they asked (round robin).

The session checks the request's ``seq`` once more when a result arrives
(:mod:`app.sim_control`), so nothing stale reaches the screen.
"""
from __future__ import annotations

import threading
from collections.abc import Callable, Hashable
from dataclasses import dataclass
from typing import Any

from gait_designer.app.keyed_queue import LatestPerKey, wait_for_work
from gait_designer.app.plan_process import PlannerProcess
from gait_designer.app.worker import ErrorCallback, report_error, safe_call
from gait_designer.planners import GaitPlan
from gait_designer.robots import Robot

#: what a check calls back with: (PhysicsCheck, seq) / (error, seq)
CheckCallback = Callable[[Any, int], None]


@dataclass
class SimRequest:
    """Simulate ``plan`` of ``robot`` as the joint table exported at ``rate_hz`` with or without ``compensation``."""

    robot: Robot
    plan: GaitPlan
    rate_hz: float = 50.0
    compensation: bool = True
    seq: int = 0
    on_result: CheckCallback | None = None
    on_error: ErrorCallback | None = None


def check_here(robot: Robot, plan: GaitPlan, *, rate_hz: float, compensation: bool) -> Any:
    """:func:`app.physics_check.check_in_physics` in this process (MuJoCo is imported on first use)."""
    from gait_designer.app.physics_check import check_in_physics

    return check_in_physics(robot, plan, rate_hz=rate_hz, compensation=compensation)


class SimulationPool:
    """One worker thread (and its child process) that runs physics checks for many sessions; see the module docstring.

    ``check_fn(robot, plan, rate_hz=, compensation=)`` replaces the check (tests:
    controllable timing; it runs in the worker thread).
    """

    def __init__(self, *, processes: bool = True, check_fn: Callable[..., Any] | None = None):
        self._check_fn = check_fn
        self.processes = bool(processes) and check_fn is None
        self._child: PlannerProcess | None = None
        self._cond = threading.Condition()
        self._queue: LatestPerKey[SimRequest] = LatestPerKey()
        self._running: dict[Hashable, SimRequest] = {}
        self._stale: set[int] = set()                  # id() of running requests whose result is not wanted
        self._stopping = False
        self.completed = 0
        self.dropped = 0
        self.failed = 0
        self._thread = threading.Thread(target=self._loop, name="simulator", daemon=True)
        self._thread.start()

    # -- public ------------------------------------------------------------
    def submit(self, key: Hashable, request: SimRequest) -> None:
        """Queue ``request`` for ``key``, replacing its pending request; a running one's result will be dropped."""
        with self._cond:
            if self._stopping:
                return
            if self._queue.put(key, request) is not None:
                self.dropped += 1
            running = self._running.get(key)
            if running is not None:
                self._stale.add(id(running))
            self._cond.notify()

    def forget(self, key: Hashable) -> None:
        """Drop ``key``'s pending request and the result of its running one (a new plan, a closed tab)."""
        with self._cond:
            if self._queue.discard(key) is not None:
                self.dropped += 1
            running = self._running.get(key)
            if running is not None:
                self._stale.add(id(running))

    def busy(self, key: Hashable) -> bool:
        """Whether ``key`` has a check waiting or running."""
        with self._cond:
            return key in self._queue or key in self._running

    def shutdown(self, timeout: float = 5.0) -> None:
        """Drop every request, stop the worker and the child."""
        with self._cond:
            self._stopping = True
            self._queue.clear()
            self._stale.update(id(r) for r in self._running.values())
            self._cond.notify_all()
        self._thread.join(timeout)            # a check in progress ends (its result is dropped)
        with self._cond:
            child, self._child = self._child, None
        if child is not None:
            child.close()

    # -- the worker ----------------------------------------------------------
    def _loop(self) -> None:
        while True:
            with self._cond:
                job = wait_for_work(self._cond, self._queue.pop_next, lambda: self._stopping)
                if job is None:
                    return
                key, request = job
                self._running[key] = request
            try:
                self._run(request)
            finally:
                with self._cond:
                    self._running.pop(key, None)
                    self._stale.discard(id(request))

    def _check(self, req: SimRequest) -> Any:
        kwargs = {"rate_hz": float(req.rate_hz), "compensation": bool(req.compensation)}
        if self._check_fn is not None:
            return self._check_fn(req.robot, req.plan, **kwargs)
        if not self.processes:
            return check_here(req.robot, req.plan, **kwargs)
        with self._cond:
            if self._stopping:
                raise RuntimeError("the simulator stopped")
            if self._child is None:
                self._child = PlannerProcess()
            child = self._child
        return child.simulate(req.robot, req.plan, **kwargs)

    def _wanted(self, req: SimRequest) -> bool:
        with self._cond:
            return not self._stopping and id(req) not in self._stale

    def _run(self, req: SimRequest) -> None:
        try:
            check = self._check(req)
        except BaseException as exc:  # any failure of a check is reported, never raised into the worker
            if not self._wanted(req):
                self.dropped += 1
                return
            self.failed += 1
            report_error(req.on_error, exc, req.seq)
            return
        if not self._wanted(req):
            self.dropped += 1
            return
        self.completed += 1
        safe_call(req.on_result, check, req.seq)
