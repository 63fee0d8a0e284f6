"""Tuning: the best design under constraints, searched by Optuna's TPE sampler on black-box plans.

The objective is one metric to minimise or maximise, or several (then the
result is their Pareto front); constraints are ``METRIC>=BOUND`` /
``METRIC<=BOUND`` (a strict ``>``/``<`` is read as its non-strict form).  Each
trial plans one design (:func:`.rows.design_row`); its constraint values
``c`` (feasible when every ``c <= 0``: ``BOUND - value`` for ``>=``,
``value - BOUND`` for ``<=``) are set on the trial (``Trial.set_constraint``), so the
search learns where the feasible region is.  A design that fails to plan, or
lacks an objective's metric, is a failed trial.

Trials are asked in batches of ``batch`` and evaluated together on the runner,
then told in the order asked: with the same seed and batch the search takes
the same steps on any runner, so a cluster gives the local run's result.
"""
from __future__ import annotations

import math
import re
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from gait_designer.app.errors import ExploreError
from gait_designer.app.explore.robot_bundle import RobotSource
from gait_designer.app.explore.rows import METRIC_COLUMNS, SIM_COLUMNS, Design
from gait_designer.app.explore.runners import Runner
from gait_designer.app.explore.space import Axis

MAX_BUDGET = 5_000            # trials of one search
_CONSTRAINT = re.compile(r"^\s*([A-Za-z_][A-Za-z0-9_]*)\s*(>=|<=|>|<)\s*([-+0-9.eE]+)\s*$")


@dataclass(frozen=True)
class Objective:
    metric: str
    direction: str            # "minimize" | "maximize"


@dataclass(frozen=True)
class Constraint:
    """``metric op bound``; :meth:`value` is ≤ 0 where it holds."""

    metric: str
    op: str
    bound: float

    def value(self, row: Mapping[str, Any]) -> float:
        x = row.get(self.metric)
        if x is None or (isinstance(x, float) and not math.isfinite(x)):
            return math.inf
        return self.bound - float(x) if self.op in (">=", ">") else float(x) - self.bound

    def describe(self) -> str:
        return f"{self.metric}{self.op}{self.bound:g}"


def tunable_metrics(simulate: bool, params: Sequence[str] = ()) -> tuple[str, ...]:
    """What an objective or a constraint may name: the metrics (the simulation's with ``simulate``) and the
    numeric parameters ``params`` (e.g. maximise ``step_length`` subject to a margin)."""
    sim = tuple(c for c in SIM_COLUMNS if c != "sim_fall_cause") if simulate else ()
    return (*METRIC_COLUMNS, "warnings", *sim, *params)


def check_metric(name: str, simulate: bool, flag: str, params: Sequence[str] = ()) -> str:
    known = tunable_metrics(simulate, params)
    if name not in known:
        extra = "" if simulate or not name.startswith("sim_") else " (add --simulate for the sim_* metrics)"
        raise ExploreError(f"{flag} {name}: unknown metric{extra}; known: {', '.join(known)}")
    return name


def parse_constraint(text: str, simulate: bool, params: Sequence[str] = ()) -> Constraint:
    """``METRIC>=BOUND`` (or ``<=``, ``>``, ``<``) from ``--subject-to``."""
    m = _CONSTRAINT.match(text)
    if m is None:
        raise ExploreError(f"--subject-to {text!r}: expected METRIC>=NUMBER or METRIC<=NUMBER, "
                           "e.g. 'zmp_margin_min_m>=0.005'")
    try:
        bound = float(m.group(3))
    except ValueError:
        raise ExploreError(f"--subject-to {text!r}: {m.group(3)!r} is not a number") from None
    return Constraint(metric=check_metric(m.group(1), simulate, "--subject-to", params), op=m.group(2), bound=bound)


@dataclass(frozen=True)
class TuneSpec:
    """A search: the ``axes`` (intervals or lists) of ``planner`` on ``source`` over ``fixed`` values."""

    source: RobotSource
    planner: str
    axes: tuple[Axis, ...]
    objectives: tuple[Objective, ...]
    constraints: tuple[Constraint, ...] = ()
    fixed: Mapping[str, Any] = field(default_factory=dict)
    budget: int = 50
    batch: int = 4
    seed: int = 0
    simulate: bool = False
    rate_hz: float = 50.0
    compensation: bool = True


@dataclass(frozen=True)
class TuneResult:
    """Every trial's row (with ``feasible``, ``pareto`` and the constraint values) and the best one (or None)."""

    rows: list[dict[str, Any]]
    best: dict[str, Any] | None


class Search:
    """An Optuna study of ``spec``, asked and told one design at a time (the designer's Tune form) or in batches
    (:func:`run_tune`); see the module docstring."""

    def __init__(self, spec: TuneSpec):
        import optuna

        optuna.logging.set_verbosity(optuna.logging.WARNING)
        self.spec = spec
        sampler = optuna.samplers.TPESampler(seed=spec.seed, n_startup_trials=min(10, max(spec.budget // 4, 2)))
        self.study = optuna.create_study(directions=[o.direction for o in spec.objectives], sampler=sampler)
        self.rows: list[dict[str, Any]] = []
        self._asked: dict[int, Any] = {}

    @property
    def done(self) -> bool:
        """Every trial of the budget told."""
        return len(self.rows) >= self.spec.budget

    def ask(self, n: int = 1) -> list[Design]:
        """Up to ``n`` new designs (fewer near the end of the budget)."""
        n = max(0, min(n, self.spec.budget - len(self.rows) - len(self._asked)))
        trials = [self.study.ask() for _ in range(n)]
        self._asked.update((t.number, t) for t in trials)
        return [_design(self.spec, t) for t in trials]

    def tell(self, row: dict[str, Any]) -> dict[str, Any]:
        """Report the row of an asked design; returns it with ``feasible`` and the constraint values."""
        trial = self._asked.pop(int(row["index"]))
        told = _told(self.study, trial, row, self.spec)
        self.rows.append(told)
        return told

    def result(self) -> TuneResult:
        """Every told row, in trial order, with ``pareto`` marked, and the best."""
        rows = sorted(self.rows, key=lambda r: r["index"])
        mark_front(rows, self.spec.objectives)
        return TuneResult(rows=rows, best=best_row(rows, self.spec.objectives))


def run_tune(spec: TuneSpec, runner: Runner, *,
             on_trial: Callable[[dict[str, Any]], None] | None = None) -> TuneResult:
    """Search ``spec.budget`` trials on ``runner``, ``spec.batch`` at a time, told in the order asked."""
    search = Search(spec)
    while not search.done:
        designs = search.ask(spec.batch)
        by_index = {int(r["index"]): r for r in runner.rows(designs)}
        for d in designs:
            row = search.tell(by_index[d.index])
            if on_trial is not None:
                on_trial(row)
    return search.result()


def _design(spec: TuneSpec, trial: Any) -> Design:
    point: dict[str, Any] = {}
    for axis in spec.axes:
        if not axis.is_interval:
            point[axis.key] = trial.suggest_categorical(axis.key, list(axis.values))
        elif axis.param.integer:
            point[axis.key] = trial.suggest_int(axis.key, math.ceil(axis.low), math.floor(axis.high))
        else:
            point[axis.key] = trial.suggest_float(axis.key, axis.low, axis.high)
    return Design(index=trial.number, robot=spec.source, planner=spec.planner, values={**spec.fixed, **point},
                  simulate=spec.simulate, rate_hz=spec.rate_hz, compensation=spec.compensation)


def _told(study: Any, trial: Any, row: dict[str, Any], spec: TuneSpec) -> dict[str, Any]:
    import optuna

    values = [row.get(o.metric) for o in spec.objectives]
    cons = [c.value(row) for c in spec.constraints]
    row = {**row, **{f"constraint:{c.describe()}": v for c, v in zip(spec.constraints, cons, strict=True)}}
    ok = row.get("error") is None and all(isinstance(v, (int, float)) and math.isfinite(v) for v in values)
    row["feasible"] = bool(ok and all(v <= 0 for v in cons))
    for c, v in zip(spec.constraints, cons, strict=True):
        trial.set_constraint(c.describe(), min(v, 1e9))      # the sampler models the feasible region
    if ok:
        study.tell(trial, [float(v) for v in values])
    else:
        study.tell(trial, state=optuna.trial.TrialState.FAIL)
    return row


def _key(row: Mapping[str, Any], objectives: Sequence[Objective]) -> tuple[float, ...]:
    """Objective values as quantities to minimise."""
    return tuple(float(row[o.metric]) * (1.0 if o.direction == "minimize" else -1.0) for o in objectives)


def mark_front(rows: list[dict[str, Any]], objectives: Sequence[Objective]) -> None:
    """Set ``pareto`` on every row: a feasible row no other feasible row is at least as good as in every objective
    and better in one (for one objective: the best rows)."""
    feasible = [r for r in rows if r["feasible"]]
    keys = [_key(r, objectives) for r in feasible]
    for r in rows:
        r["pareto"] = False
    for r, k in zip(feasible, keys, strict=True):
        r["pareto"] = not any(all(a <= b for a, b in zip(o, k, strict=True)) and o != k for o in keys)


def best_row(rows: Sequence[dict[str, Any]], objectives: Sequence[Objective]) -> dict[str, Any] | None:
    """The Pareto row best in the first objective (then the next; the earliest trial on a tie), or None."""
    front = [r for r in rows if r.get("pareto")]
    if not front:
        return None
    return min(front, key=lambda r: (*_key(r, objectives), r["index"]))
