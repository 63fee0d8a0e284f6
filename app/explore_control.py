"""The Explore tab's behaviour: sweeps and searches of one tab, planned in the background planning pool.

A sweep's points (:mod:`app.explore.space`, from the X and Y inputs, over
the tab's current values) and a search's trials (:class:`app.explore.tune.Search`)
go one at a time to the pool's background lane
(:meth:`app.worker.PlanningPool.submit_background`), which serves them only
while no tab's own plan waits — the sliders stay live and every tab's edits
go first.  Each finished plan becomes a row (:func:`app.explore.rows.plan_row`)
and a cell of the chart (redrawn at most every ``REDRAW_S``).  Clicking a cell
(or typing its number into ``Cell``) loads that design into the sliders and
the 3D view.  A finished search offers its best design, and in ``--shared``
mode posts it to the class board (:mod:`app.class_board`).  Starting a sweep
or a search stops the one running; so do a change of robot or planner and
closing the tab.
"""
from __future__ import annotations

import itertools
import threading
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

from gait_designer.app.class_board import BoardEntry, ClassBoard
from gait_designer.app.errors import AppError
from gait_designer.app.explore.robot_bundle import local_source
from gait_designer.app.explore.rows import error_row, plan_row
from gait_designer.app.explore.space import Axis, grid_points, parse_axes
from gait_designer.app.explore.tune import Objective, Search, TuneSpec, parse_constraint
from gait_designer.app.explore_chart import chart_html, metric_text, value_text
from gait_designer.app.explore_view import NONE, ExploreView
from gait_designer.app.worker import PlanningPool, PlanRequest
from gait_designer.planners import get_planner
from gait_designer.planners.errors import PlannerError
from gait_designer.robots import Robot

REDRAW_S = 0.25            # [s] at most this often the chart is redrawn while a sweep runs
X_PREFERRED = ("step_length", "final_state", "sway_width", "step_period")     # what a user sweeps first
Y_PREFERRED = ("step_period", "sigma", "lateral_lean", "double_support_ratio")
_JOBS = itertools.count(1)


@dataclass
class _Job:
    """A running sweep or search: its points (a sweep's, or a search's asked so far) and rows by index."""

    number: int
    kind: str                               # "sweep" | "tune"
    robot_label: str
    robot: Robot
    planner: str
    axes: tuple[Axis, ...]
    fixed: dict[str, Any]
    points: list[dict[str, Any]] = field(default_factory=list)
    rows: dict[int, dict[str, Any]] = field(default_factory=dict)
    search: Search | None = None
    who: str = ""
    started: float = field(default_factory=time.monotonic)


@dataclass(frozen=True)
class ExploreHost:
    """What the Explore tab needs of its session: the robot and planner shown, the values of the sliders, how to
    load a design (robot label, planner, values, title) and how to tell the user something."""

    robot_label: Callable[[], str]
    robot: Callable[[], Robot]
    planner: Callable[[], Any]
    values: Callable[[], dict[str, Any]]
    load: Callable[[str, str, dict[str, Any], str], None]
    notify: Callable[[str, str], None]
    label_for: Callable[[str], str | None] = lambda name: None   # a robot's dropdown label from its name


class ExploreControl:
    """One tab's sweeps and searches; ``key`` is the tab's pool key (its background lane: ``(key, 'explore')``)."""

    def __init__(self, lock: threading.RLock, view: ExploreView, host: ExploreHost, pool: PlanningPool, key: Any,
                 board: ClassBoard | None = None):
        self._lock, self.view, self.host, self.pool = lock, view, host, pool
        self.bg_key = (key, "explore")
        self.board = board
        self.job: _Job | None = None
        self.best: dict[str, Any] | None = None
        self.best_job: _Job | None = None
        self.shown: _Job | None = None          # the sweep whose chart is on screen (running or done)
        self._drawn = 0.0
        self._wire()
        if board is not None:
            board.listen(self.bg_key, lambda: view.show_board(board.entries()))
            view.show_board(board.entries())

    def _wire(self) -> None:
        v = self.view
        v.run.on_click(lambda e: self.start_sweep(_who(e)))
        v.tune.on_click(lambda e: self.start_tune(_who(e)))
        v.stop.on_click(lambda e: self.stop("stopped"))
        v.cell.on_update(lambda e: self.load_cell(int(v.cell.value)) if e.client is not None else None)
        v.metric.on_update(lambda e: self.redraw(force=True))
        v.load_best.on_click(lambda e: self.load_best())
        v.x.key.on_update(lambda e: self._range(v.x))
        v.y.key.on_update(lambda e: self._range(v.y))
        if v.board_load is not None:
            v.board_load.on_click(lambda e: self.load_board(str(v.board_pick.value)))

    # -- the planner on screen ---------------------------------------------------------------------
    def show_planner(self) -> None:
        """Offer the current planner's parameters (X and Y: the first of ``X_PREFERRED`` / ``Y_PREFERRED`` it has)."""
        with self._lock:
            self.stop("the planner or the robot changed")
            params = self.host.planner().params_for(self.host.robot())
            self.view.x.show_params(params, X_PREFERRED)
            self.view.y.show_params(params, [k for k in Y_PREFERRED if k != self.view.x.key.value])
            self._range(self.view.x)
            self._range(self.view.y)

    def _param(self, key: str):
        return next((p for p in self.host.planner().params_for(self.host.robot()) if p.name == key), None)

    def _range(self, axis) -> None:
        with self._lock:
            p = self._param(str(axis.key.value))
            axis.show_range(p, self.host.values().get(p.name) if p is not None else None)

    def _axes(self, *, interval: bool) -> tuple[Axis, ...]:
        """The X (and Y) axes from the inputs, checked as ``gait-designer sweep`` checks ``--vary``."""
        spec = self.host.planner()
        texts = []
        for axis in (self.view.x, self.view.y):
            p = self._param(str(axis.key.value))
            if p is None:
                continue
            text = axis.text(p)
            texts.append(text.rsplit(":", 1)[0] if interval and not p.is_choice else text)
        return parse_axes(texts, spec.params_for(self.host.robot()), planner=spec.name, intervals=interval)

    # -- sweep ------------------------------------------------------------------------------
    def start_sweep(self, who: str = "") -> bool:
        """Plan the grid of the X (and Y) inputs around the current values; False (and a warning) on bad input."""
        with self._lock:
            try:
                axes = self._axes(interval=False)
            except (AppError, PlannerError) as exc:
                return self._refuse(str(exc))
            job = self._new_job("sweep", axes, who)
            job.points = [{**job.fixed, **p} for p in grid_points(axes)]
            self._begin(job, f"Sweeping {len(job.points)} designs…")
            self._submit(job, 0, job.points[0])
            return True

    def _new_job(self, kind: str, axes: tuple[Axis, ...], who: str) -> _Job:
        self.stop("replaced")
        fixed = {k: v for k, v in self.host.values().items() if k not in {a.key for a in axes}}
        return _Job(number=next(_JOBS), kind=kind, robot_label=self.host.robot_label(), robot=self.host.robot(),
                    planner=self.host.planner().name, axes=axes, fixed=fixed, who=who)

    def _begin(self, job: _Job, text: str) -> None:
        self.job = job
        if job.search is None:
            self.shown = job
        self.view.show_running(True)
        self.view.status.content = text
        self.redraw(force=True)

    def _submit(self, job: _Job, index: int, values: Mapping[str, Any]) -> None:
        def done(plan: Any, final: bool, seq: int) -> None:
            if final:
                self._finished(job, index, plan_row(index, plan))

        def failed(exc: BaseException, seq: int) -> None:
            self._finished(job, index, error_row(index, values, exc))

        self.pool.submit_background(self.bg_key, PlanRequest(
            robot=job.robot, planner=job.planner, values=dict(values), seq=index, on_result=done, on_error=failed,
            quick_first=False, stream=False))

    def _finished(self, job: _Job, index: int, row: dict[str, Any]) -> None:
        with self._lock:
            if self.job is not job:
                return                                  # stopped or replaced meanwhile
            try:
                self._advance(job, index, row)
            except Exception as exc:  # e.g. the optimizer refusing a value: the job ends, saying why
                self.stop(f"failed ({exc})")

    def _advance(self, job: _Job, index: int, row: dict[str, Any]) -> None:
        """Take the row of ``index``, submit the next design or complete the job; under the lock."""
        if job.search is not None:
            row = job.search.tell(row)
        job.rows[index] = row
        total = len(job.points) if job.search is None else job.search.spec.budget
        self.view.progress.value = 100.0 * len(job.rows) / max(total, 1)
        if job.search is not None:
            self.view.tune_status.content = f"Trial {len(job.rows)} of {total}…"
        nxt = self._next(job)
        if nxt is None:
            self._complete(job)
        else:
            self._submit(job, *nxt)
        self.redraw()

    def _next(self, job: _Job) -> tuple[int, dict[str, Any]] | None:
        if job.search is None:
            i = len(job.rows)
            return (i, job.points[i]) if i < len(job.points) else None
        designs = job.search.ask(1)
        if not designs:
            return None
        job.points.append(dict(designs[0].values))
        return designs[0].index, dict(designs[0].values)

    def _complete(self, job: _Job) -> None:
        self.view.show_running(False)
        failed = sum(1 for r in job.rows.values() if r.get("error"))
        took = time.monotonic() - job.started
        words = f"{len(job.rows)} designs in {took:.1f} s" + (f", {failed} could not be planned" if failed else "")
        if job.search is None:
            self.view.status.content = f"Sweep done: {words}. Click a cell to load it."
        else:
            self._tune_done(job, words)
        self.job = None             # last: no job running means its results are in place
        self.redraw(force=True)

    def stop(self, why: str = "stopped") -> None:
        with self._lock:
            job, self.job = self.job, None
            if job is None:
                return
            self.pool.forget(self.bg_key)
            self.view.show_running(False)
            self.view.status.content = f"*{job.kind.capitalize()} {why} after {len(job.rows)} designs.*"

    def redraw(self, *, force: bool = False) -> None:
        """Draw the chart of the sweep on screen (at most every ``REDRAW_S`` unless ``force``)."""
        with self._lock:
            job = self.shown
            now = time.monotonic()
            if job is None or (not force and now - self._drawn < REDRAW_S):
                return
            self._drawn = now
            units = {p.name: p.unit for p in get_planner(job.planner).params_for(job.robot)}
            axes = [(a.key, units.get(a.key, "")) for a in job.axes]
            self.view.chart.content = chart_html(
                axes=axes, values=[a.values for a in job.axes], points=job.points, rows=job.rows,
                metric=str(self.view.metric.value), cell_id=self.view.cell._impl.uuid)

    def load_cell(self, index: int) -> None:
        """Load the design of cell ``index`` of the last sweep into the sliders and the 3D view."""
        with self._lock:
            job = self.shown
            if job is None or not 0 <= index < len(job.points):
                return
            params = dict(job.points[index])
            self.view.cell.value = -1            # so that a second click on the same cell loads it again
        self.host.load(job.robot_label, job.planner, params, f"Explore cell {index}")

    def _refuse(self, message: str) -> bool:
        self.view.status.content = f"**Cannot start:** {message}"
        self.host.notify("Explore: check the ranges", message)
        return False

    # -- tune -------------------------------------------------------------------------------
    def start_tune(self, who: str = "") -> bool:
        """Search the X (and Y) ranges for the best design of the Tune form; False (and a warning) on bad input."""
        with self._lock:
            try:
                axes = self._axes(interval=True)
                constraints = tuple(parse_constraint(t, False) for t in self.view.chosen_constraints())
            except (AppError, PlannerError) as exc:
                return self._refuse(str(exc))
            job = self._new_job("tune", axes, who)
            objective = Objective(metric=str(self.view.objective.value), direction=str(self.view.goal.value))
            job.search = Search(TuneSpec(source=local_source(job.robot), planner=job.planner, axes=axes,
                                         objectives=(objective,), constraints=constraints, fixed=job.fixed,
                                         budget=int(self.view.budget.value)))
            self.view.load_best.disabled = True
            self._begin(job, f"Tuning: {objective.direction} {objective.metric}, {job.search.spec.budget} trials…")
            index, values = self._next(job)
            self._submit(job, index, values)
            return True

    def _tune_done(self, job: _Job, words: str) -> None:
        result = job.search.result()
        objective = job.search.spec.objectives[0]
        self.best, self.best_job = result.best, job
        if result.best is None:
            self.view.tune_status.content = f"No design met the constraints ({words}). Loosen one or widen the ranges."
            self.view.status.content = "Tune done: nothing feasible."
            return
        best = result.best
        varied = {a.key: best[a.key] for a in job.axes}
        shown = ", ".join(f"{k} = {value_text(v)}" for k, v in varied.items())
        value = metric_text(objective.metric, best.get(objective.metric))
        self.view.tune_status.content = (f"**Best:** {objective.metric} = {value} at {shown} "
                                         f"(trial {best['index']}; {words}).")
        self.view.status.content = "Tune done."
        self.view.load_best.disabled = False
        if self.board is not None:
            self.board.post(BoardEntry(who=job.who or "someone", robot=job.robot.name, planner=job.planner,
                                       goal=f"{objective.direction} {objective.metric}", metric=objective.metric,
                                       value=best.get(objective.metric), varied=varied,
                                       params=_design_of(best, job)))

    def load_best(self) -> None:
        with self._lock:
            best, job = self.best, self.best_job
        if best is not None and job is not None:
            params = _design_of(best, job)
            self.host.load(job.robot_label, job.planner, params, f"tuned design (trial {best['index']})")

    def load_board(self, choice: str) -> None:
        """Load the class design chosen in the ``Design`` dropdown (``"N: who, robot planner"``)."""
        if self.board is None or not choice:
            return
        try:
            number = int(choice.split(":", 1)[0])
        except ValueError:
            return
        entry = next((e for e in self.board.entries() if e.number == number), None)
        if entry is None:
            return
        label = self.host.robot_label() if entry.robot == self.host.robot().name else self.host.label_for(entry.robot)
        if label is None:
            self.host.notify("Class design not loaded", f"robot '{entry.robot}' is not offered in this tab")
            return
        self.host.load(label, entry.planner, dict(entry.params), f"class design {entry.number}: {entry.who}")

    def close(self) -> None:
        self.stop("closed")
        if self.board is not None:
            self.board.forget(self.bg_key)


def _design_of(row: Mapping[str, Any], job: _Job) -> dict[str, Any]:
    """The parameters of a row (its metrics left out): the keys the job's designs set."""
    return {k: row[k] for k in job.points[0] if k in row}


def _who(event: Any) -> str:
    client = getattr(event, "client", None)
    return f"browser {client.client_id}" if client is not None else ""


__all__ = ["NONE", "ExploreControl", "ExploreHost"]
