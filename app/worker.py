"""A bounded planning pool shared fairly by every browser tab.

Rules (each session is one ``key``):

* one pending request per key — a newer request replaces the pending one
  (the newest slider value wins, a storm of edits collapses into one plan);
* a key runs on at most one worker at a time, and keys take turns in the
  order they asked (round robin), so one busy tab cannot starve the rest;
* at most ``workers`` plans run at once (default: the number of cores, at most 2);
* background requests (:meth:`PlanningPool.submit_background`: the points of
  a tab's Explore sweep or search) run only when no tab's own request waits;
* a request whose plan is in the shared cache (``shared_plans`` > 0, :mod:`app.plan_cache`: the same robot,
  planner and values, asked by any tab) is answered from it at once; so is its first (quick) stage, the full
  plan following;
* a request superseded while running is cancelled through the planner's
  ``cancel`` event if it is in its iterative stage (or has run longer than
  ``patience`` seconds); otherwise it finishes, its result is still shown
  (live feedback while a slider is dragged) and its iterative stage is skipped.

A request runs in up to two stages: when the planner has an ``iterations``
parameter that may be 0, first the analytic plan (``iterations = 0``), at
once, then the full plan with progress reports.  First stages go before
second stages: when other tabs are waiting, a finished first stage queues
its second stage behind them, so under load every tab sees its edit's first
result before any tab gets its refinement.  Intermediate motions that a
planner reports (:class:`planners.Progress` ``.motion``) are evaluated and
delivered at most every ``stream_interval`` seconds, and only while no
other tab is waiting (:mod:`app.streaming`, in this process or in the
worker's planning process, :mod:`app.plan_process`).
"""
from __future__ import annotations

import collections
import os
import threading
import time
import traceback
from collections.abc import Callable, Hashable
from dataclasses import dataclass, field
from typing import Any

from gait_designer import planners
from gait_designer.app.keyed_queue import LatestPerKey, wait_for_work
from gait_designer.app.plan_cache import PlanCache
from gait_designer.app.plan_process import PlannerProcess
from gait_designer.app.streaming import MotionStream
from gait_designer.planners import GaitPlan, Progress
from gait_designer.planners.common.planner import Planner
from gait_designer.planners.errors import PlanCancelled
from gait_designer.robots import Robot

#: what a request calls back with: (plan, final, seq) / (progress, seq) / (error, seq)
ResultCallback = Callable[[GaitPlan, bool, int], None]
ProgressCallback = Callable[[Progress, int], None]
ErrorCallback = Callable[[BaseException, int], None]


@dataclass
class PlanRequest:
    """One planning request of a session: ``robot``, ``planner`` name, ``values``."""

    robot: Robot
    planner: str
    values: dict[str, Any]
    seq: int = 0
    on_result: ResultCallback | None = None
    on_progress: ProgressCallback | None = None
    on_error: ErrorCallback | None = None
    quick_first: bool = True
    stream: bool = True          # relay progress and intermediate plans (False: only the finished plan)
    shown_quick: bool = False    # the quick stage's plan was delivered already (from the shared plans)


@dataclass
class _Job:
    key: Hashable
    request: PlanRequest
    cancel: threading.Event = field(default_factory=threading.Event)
    superseded: bool = False
    stage: str = "waiting"          # waiting | quick | iterate
    started: float = 0.0
    streamed_first: bool = False
    background: bool = False        # from the background lane: yields its worker to a tab's own request


class PlanningPool:
    """Worker threads that run :func:`planners.plan` for many sessions; see the module docstring."""

    def __init__(self, workers: int | None = None, *, patience: float = 1.0, stream_interval: float = 0.3,
                 plan_fn: Callable[..., Any] | None = None, processes: bool = False, shared_plans: int = 0):
        cores = os.cpu_count() or 1
        self.workers = max(1, min(int(workers) if workers else min(2, cores), cores))
        self.patience = float(patience)
        self.stream_interval = float(stream_interval)
        self._plan_fn = plan_fn
        self.processes = bool(processes) and plan_fn is None
        # one planning process per worker thread, started here so that a failure to start one shows at once
        self._children = [PlannerProcess(stream_interval=self.stream_interval) for _ in range(self.workers)] \
            if self.processes else []
        self.shared = PlanCache(shared_plans)
        self._cond = threading.Condition()
        self._queue: LatestPerKey[PlanRequest] = LatestPerKey()
        self._background: LatestPerKey[PlanRequest] = LatestPerKey()
        self._refine: collections.OrderedDict[Hashable, _Job] = collections.OrderedDict()
        self._running: dict[Hashable, _Job] = {}
        self._stopping = False
        self.completed = 0
        self.cancelled = 0
        self.failed = 0
        self._threads = [threading.Thread(target=self._loop, args=(self._children[k] if self._children else None,),
                                          name=f"planner-{k}", daemon=True) for k in range(self.workers)]
        for t in self._threads:
            t.start()

    # -- public ------------------------------------------------------------
    def submit(self, key: Hashable, request: PlanRequest) -> None:
        """Queue ``request`` for ``key``, replacing its pending request and superseding its running one; a plan
        already in the shared cache is delivered at once instead."""
        cached = self.shared.plan(request.robot, request.planner, request.values)
        quick = None if cached is not None else self._shared_quick(request)
        with self._cond:
            if self._stopping:
                return
            at_once = key not in self._running       # else a result of this key may still come: keep the order
            if at_once and cached is not None:
                self._drop(key)
                self.completed += 1
        if at_once and cached is not None:
            safe_call(request.on_result, cached, True, request.seq)
            return
        if at_once and quick is not None:          # the first result at once; the full plan is still to come
            request.shown_quick = True
            safe_call(request.on_result, quick, False, request.seq)
        with self._cond:
            self._queue.put(key, request, take_turn=False)
            if self._refine.pop(key, None) is not None:
                self.cancelled += 1
            job = self._running.get(key)
            if job is not None:
                job.superseded = True
                if job.stage == "iterate" or (time.monotonic() - job.started) > self.patience:
                    job.cancel.set()
            else:
                self._queue.take_turn(key)
                self._preempt_background()
            self._cond.notify()

    def _shared_quick(self, request: PlanRequest) -> GaitPlan | None:
        """The shared quick (analytic) plan of ``request``, when it has a quick stage and another tab made it."""
        if not request.quick_first or not self.shared.size:
            return None
        try:
            quick = _quick_values(planners.get_planner(request.planner), request.values)
        except Exception:          # an unknown planner: the worker reports it
            return None
        return None if quick is None else self.shared.plan(request.robot, request.planner, quick)

    def _preempt_background(self) -> None:
        """Every worker busy and one on a background plan: cancel that plan (it is queued again when it stops).
        Holds the lock."""
        if len(self._running) < self.workers:
            return
        job = next((j for j in self._running.values() if j.background and not j.cancel.is_set()), None)
        if job is not None:
            job.cancel.set()

    def submit_background(self, key: Hashable, request: PlanRequest) -> None:
        """Queue ``request`` for ``key`` behind every foreground request (it runs when no tab's own plan waits);
        a newer background request of ``key`` replaces its pending one."""
        with self._cond:
            if self._stopping:
                return
            self._background.put(key, request)
            self._cond.notify()

    def forget(self, key: Hashable) -> None:
        """Drop ``key``'s pending request and cancel its running one (a tab that closed)."""
        with self._cond:
            self._drop(key)
            self._background.remove(key)

    def _drop(self, key: Hashable) -> None:
        """Drop ``key``'s pending and queued requests and cancel its running one.  Holds the lock."""
        self._queue.remove(key)
        self._refine.pop(key, None)
        job = self._running.get(key)
        if job is not None:
            job.superseded = True
            job.cancel.set()

    def busy(self, key: Hashable) -> bool:
        """Whether ``key`` has a request waiting or running."""
        with self._cond:
            return key in self._queue or key in self._running or key in self._refine or key in self._background

    def idle(self) -> bool:
        with self._cond:
            return not self._queue and not self._running and not self._refine and not self._background

    def shutdown(self, timeout: float = 5.0) -> None:
        """Cancel everything and stop the workers."""
        with self._cond:
            self._stopping = True
            self._queue.clear()
            self._background.clear()
            self._refine.clear()
            for job in self._running.values():
                job.cancel.set()
            self._cond.notify_all()
        deadline = time.monotonic() + timeout
        for t in self._threads:
            t.join(max(0.0, deadline - time.monotonic()))
        for child in list(self._children):
            child.stop()
        self._children.clear()

    # -- workers -----------------------------------------------------------
    def _next(self) -> _Job | None:
        """The next job: a new request (round robin over keys), else a queued second stage, else a background
        request whose key is not running. Holds the lock."""
        nxt = self._queue.pop_next()
        if nxt is not None:
            return _Job(*nxt, started=time.monotonic())
        if self._refine:
            key, job = self._refine.popitem(last=False)
            job.started = time.monotonic()
            return job
        skipped, job = [], None
        while (nxt := self._background.pop_next()) is not None:
            if nxt[0] not in self._running:                    # one background plan per key at a time
                job = _Job(*nxt, started=time.monotonic(), background=True)
                break
            skipped.append(nxt)
        for key, request in skipped:
            self._background.put(key, request)
        return job

    def _loop(self, child: PlannerProcess | None) -> None:
        while True:
            with self._cond:
                job = wait_for_work(self._cond, self._next, lambda: self._stopping)
                if job is None:
                    return
                self._running[job.key] = job
            try:
                self._run(job, child)
            finally:
                with self._cond:
                    self._running.pop(job.key, None)
                    if job.key in self._queue:
                        self._queue.take_turn(job.key)   # at the back: the other keys go first
                    self._cond.notify()

    def _plan(self, job: _Job, spec: Planner, values: dict[str, Any], *, stream: bool,
              child: PlannerProcess | None) -> GaitPlan:
        """Run one stage of ``job``: in this worker's child process, or in this thread.

        With ``stream``, progress is relayed and intermediate plans are
        delivered as results (only while no other tab is waiting).
        """
        req = job.request

        def progress(p: Progress) -> None:
            safe_call(req.on_progress, p, req.seq)

        def partial(plan: GaitPlan) -> None:
            safe_call(req.on_result, plan, False, req.seq)

        streaming = stream and req.on_result is not None
        if child is not None:
            return child.plan(req.robot, spec, values, cancel=job.cancel, on_progress=progress if stream else None,
                              on_partial=partial if streaming else None, delay_first_stream=job.streamed_first,
                              busy=self._queue.waiting)
        fn = self._plan_fn or planners.plan
        if not stream:
            return fn(req.robot, spec, values, cancel=job.cancel)
        motions = MotionStream(req.robot, spec, req.values, partial, interval=self.stream_interval,
                               delay_first=job.streamed_first, enabled=lambda: streaming and not self._queue.waiting(),
                               cancel=job.cancel)

        def relay(p: Progress) -> None:
            progress(p)
            motions.offer(p.motion)

        return fn(req.robot, spec, values, cancel=job.cancel, on_progress=relay)

    def _cancelled(self, job: _Job) -> None:
        """Count a cancelled job; a background plan that gave way to a tab's request is queued again."""
        self.cancelled += 1
        if job.background and not self._stopping:
            with self._cond:
                if job.key not in self._background and not job.superseded:
                    self._background.put(job.key, job.request)
                    self._cond.notify()

    def _run(self, job: _Job, child: PlannerProcess | None) -> None:
        req = job.request
        try:
            spec = planners.get_planner(req.planner)
            cached = self.shared.plan(req.robot, req.planner, req.values)
            if cached is not None:                   # made by another tab while this one waited
                self.completed += 1
                safe_call(req.on_result, cached, True, req.seq)
                return
            if job.stage == "waiting":
                quick = _quick_values(spec, req.values) if req.quick_first else None
                if quick is not None:
                    job.stage = "quick"
                    if not req.shown_quick:
                        result = self.shared.plan(req.robot, req.planner, quick)
                        if result is None:
                            result = self._plan(job, spec, quick, stream=False, child=child)
                            self.shared.keep(req.robot, req.planner, quick, result)
                        safe_call(req.on_result, result, False, req.seq)
                    with self._cond:
                        if job.superseded or job.key in self._queue:
                            self.cancelled += 1
                            return
                        job.stage = "iterate"
                        job.streamed_first = True
                        if self._queue.waiting() and not self._stopping:
                            self._refine[job.key] = job      # the other tabs' first results go first
                            return
                else:
                    job.stage = "quick"       # single stage: allowed to finish unless it runs long
            result = self._plan(job, spec, req.values, stream=req.stream, child=child)
            self.shared.keep(req.robot, req.planner, req.values, result)
            self.completed += 1
            safe_call(req.on_result, result, True, req.seq)
        except PlanCancelled:
            self._cancelled(job)
        except BaseException as exc:  # any failure of a planner is reported, never raised into the pool
            if job.cancel.is_set():
                self._cancelled(job)
                return
            self.failed += 1
            report_error(req.on_error, exc, req.seq)


def _quick_values(spec: Planner, values: dict[str, Any]) -> dict[str, Any] | None:
    """``values`` with ``iterations = 0`` when that gives a quicker analytic plan, else None."""
    try:
        p = spec.param("iterations")
    except KeyError:
        return None
    if p.is_choice or (p.min is not None and p.min > 0):
        return None
    current = values.get("iterations", p.default)
    try:
        if float(current) <= 0:
            return None
    except (TypeError, ValueError):
        return None
    return {**values, "iterations": 0}


def safe_call(fn: Callable[..., None] | None, *args: Any) -> None:
    """Call a session's callback; its errors are printed, never raised into a worker (a cancellation is)."""
    if fn is None:
        return
    try:
        fn(*args)
    except PlanCancelled:
        raise
    except Exception:
        traceback.print_exc()


def report_error(on_error: ErrorCallback | None, exc: BaseException, seq: int) -> None:
    """A failed request's error to its session's ``on_error`` (:func:`safe_call`); printed when it has none.
    Called while ``exc`` is being handled."""
    if on_error is not None:
        safe_call(on_error, exc, seq)
    else:
        traceback.print_exc()
