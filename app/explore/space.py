"""The axes of a design space and its points: a grid, a Sobol or random sample, or an optimizer's search space.

An axis is written as on the command line (``--vary``):

* ``KEY=LO:HI:N`` — N evenly spaced values from LO to HI (a grid axis);
* ``KEY=LO:HI`` — the interval from LO to HI (a sampled or searched axis);
* ``KEY=a,b,c`` — these values (numbers, or names for a choice parameter).

Every value is checked by the planner's own parameter declaration for the
robot (:func:`planners.common.params.params_for`: the size-scaled ranges),
so a sweep never plans a value the designer's sliders would refuse.  A
space has one to four axes and at most ``max_points`` points (``--max-points``
raises the cap).
"""
from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from itertools import product
from typing import Any

import numpy as np

from gait_designer.app.errors import ExploreError
from gait_designer.planners import Param
from gait_designer.planners.common.params import param_named
from gait_designer.planners.errors import ParamError

MAX_AXES = 4
MAX_POINTS = 10_000        # default cap on the points of one sweep (``--max-points`` raises it)
SAMPLINGS = ("sobol", "random")

Value = float | int | str


@dataclass(frozen=True)
class Axis:
    """One varied parameter: ``values`` (a grid axis or a list) or the interval ``low``..``high``."""

    param: Param
    values: tuple[Value, ...] = ()
    low: float | None = None
    high: float | None = None

    @property
    def key(self) -> str:
        return self.param.name

    @property
    def is_interval(self) -> bool:
        return not self.values

    def exact(self) -> str:
        """The axis with every value in full precision (``repr``): what a checkpoint is keyed by."""
        if self.is_interval:
            return f"{self.key}={self.low!r}:{self.high!r}"
        return f"{self.key}=" + ",".join(repr(v) for v in self.values)

    def describe(self) -> str:
        """The axis as it was asked (``KEY=LO:HI`` or ``KEY=a,b,c``), to six digits."""
        if self.is_interval:
            return f"{self.key}={self.low:g}:{self.high:g}"
        return f"{self.key}=" + ",".join(f"{v:g}" if isinstance(v, float) else str(v) for v in self.values)


def parse_axes(texts: Sequence[str], params: Sequence[Param], *, planner: str,
               intervals: bool) -> tuple[Axis, ...]:
    """The axes of ``--vary`` arguments, checked against ``params`` (the planner's, sized for the robot).

    ``intervals``: ``KEY=LO:HI`` is what the caller samples or searches; else
    a numeric axis must be a grid ``KEY=LO:HI:N`` or a list.
    Raises :class:`ExploreError` with the fix.
    """
    if not texts:
        raise ExploreError("give at least one --vary KEY=LO:HI:N (or KEY=a,b,c); see 'gait-designer planners'")
    if len(texts) > MAX_AXES:
        raise ExploreError(f"{len(texts)} --vary axes: at most {MAX_AXES}; fix the others with --set KEY=VALUE")
    by_name = {p.name: p for p in params}
    axes: list[Axis] = []
    for text in texts:
        axis = parse_axis(text, by_name, planner=planner, intervals=intervals)
        if any(a.key == axis.key for a in axes):
            raise ExploreError(f"--vary {axis.key} is given twice; give each parameter once")
        axes.append(axis)
    return tuple(axes)


def parse_axis(text: str, by_name: dict[str, Param], *, planner: str, intervals: bool) -> Axis:
    """One ``--vary`` argument; see :func:`parse_axes`."""
    key, sep, spec = text.partition("=")
    key, spec = key.strip(), spec.strip()
    form = "KEY=LO:HI" if intervals else "KEY=LO:HI:N"
    if not sep or not key or not spec:
        raise ExploreError(f"--vary {text!r}: expected {form} or KEY=a,b,c")
    param = param_named(tuple(by_name.values()), key)
    if param is None:
        raise ExploreError(f"--vary {key}: unknown parameter of planner '{planner}'; known: {', '.join(by_name)}")
    if ":" in spec:
        return _range_axis(param, spec, planner=planner, intervals=intervals)
    items = [s.strip() for s in spec.split(",")]
    if any(not s for s in items):
        raise ExploreError(f"--vary {text!r}: an empty value in the list; write KEY=a,b,c")
    values = tuple(dict.fromkeys(_value(param, s, planner) for s in items))
    return Axis(param=param, values=values)


def _range_axis(param: Param, spec: str, *, planner: str, intervals: bool) -> Axis:
    key = param.name
    if param.is_choice:
        raise ExploreError(f"--vary {key}={spec}: {key} is a choice, not a number; list the names: "
                           f"{key}={','.join(param.choices or ())}")
    parts = spec.split(":")
    want = (2,) if intervals else (3,)
    if len(parts) not in want:
        form = "LO:HI" if intervals else "LO:HI:N"
        raise ExploreError(f"--vary {key}={spec}: expected {key}={form}" +
                           (" (with --samples or for tune, no N)" if intervals else " (N values from LO to HI)"))
    lo, hi = (_number(param, s, planner) for s in parts[:2])
    if lo > hi:
        raise ExploreError(f"--vary {key}={spec}: inverted range (LO {lo:g} > HI {hi:g}); write {key}={hi:g}:{lo:g}")
    if intervals:
        if lo == hi:
            raise ExploreError(f"--vary {key}={spec}: empty range (LO = HI); widen it or fix the value with --set")
        return Axis(param=param, low=lo, high=hi)
    n = _count(key, parts[2])
    if n > 1 and lo == hi:
        raise ExploreError(f"--vary {key}={spec}: empty range (LO = HI) for {n} values; widen it or use N = 1")
    grid = [lo] if n == 1 else [round(float(v), 12) for v in np.linspace(lo, hi, n)]
    if param.integer and any(abs(v - round(v)) > 1e-9 for v in grid):
        raise ExploreError(f"--vary {key}={spec}: {key} takes whole numbers; choose N so that the steps are whole "
                           f"(e.g. {key}={lo:g}:{hi:g}:{int(hi - lo) + 1})")
    values = tuple(dict.fromkeys(_value(param, v, planner) for v in grid))
    return Axis(param=param, values=values)


def _count(key: str, text: str) -> int:
    try:
        n = float(text)
    except ValueError:
        n = math.nan
    if not (math.isfinite(n) and n >= 1 and n == int(n)):
        raise ExploreError(f"--vary {key}: N = {text!r} must be a whole number of values, 1 or more")
    return int(n)


def _number(param: Param, text: str, planner: str) -> float:
    try:
        return float(param.coerce(text, planner=planner))
    except ParamError as exc:
        raise ExploreError(f"--vary {exc}") from None


def _value(param: Param, value: Any, planner: str) -> Value:
    try:
        return param.coerce(value, planner=planner)
    except ParamError as exc:
        raise ExploreError(f"--vary {exc}") from None


def point_count(axes: Sequence[Axis], samples: int | None) -> int:
    """How many points the space has: the grid's product, or ``samples``."""
    if samples is not None:
        return int(samples)
    return math.prod(len(a.values) for a in axes)


def check_size(axes: Sequence[Axis], samples: int | None, max_points: int = MAX_POINTS) -> int:
    """The number of points; :class:`ExploreError` when a grid still has an interval axis or it passes the cap."""
    if samples is None:
        loose = [a.describe() for a in axes if a.is_interval]
        if loose:
            raise ExploreError(f"--vary {loose[0]}: a grid axis needs a count, KEY=LO:HI:N (or pass --samples N)")
    elif samples < 1:
        raise ExploreError(f"--samples {samples}: expected at least 1 point")
    n = point_count(axes, samples)
    if n > max_points:
        raise ExploreError(f"{n} points are more than the cap of {max_points}; ask for fewer, or raise the cap with "
                           f"--max-points {n}")
    return n


def grid_points(axes: Sequence[Axis]) -> list[dict[str, Value]]:
    """Every combination of the axes' values, the last axis varying fastest."""
    return [dict(zip([a.key for a in axes], combo, strict=True)) for combo in product(*(a.values for a in axes))]


def sample_points(axes: Sequence[Axis], n: int, *, method: str = "sobol", seed: int = 0) -> list[dict[str, Value]]:
    """``n`` points of a scrambled Sobol sequence (or uniform random numbers) mapped onto the axes.

    An interval axis takes LO + u (HI − LO) (a whole number for an integer
    parameter, each equally likely); a list axis takes the item ⌊u · count⌋.
    """
    d = len(axes)
    if method == "sobol":
        from scipy.stats import qmc

        with warnings.catch_warnings():         # n need not be a power of two for a sweep
            warnings.simplefilter("ignore", UserWarning)
            u = qmc.Sobol(d, scramble=True, seed=seed).random(n)
    elif method == "random":
        u = np.random.default_rng(seed).random((n, d))
    else:
        raise ExploreError(f"--sampling {method!r}: use one of {', '.join(SAMPLINGS)}")
    return [{a.key: _at(a, float(u[i, j])) for j, a in enumerate(axes)} for i in range(n)]


def _at(axis: Axis, u: float) -> Value:
    u = min(max(u, 0.0), 1.0 - 1e-12)
    if not axis.is_interval:
        return axis.values[int(u * len(axis.values))]
    lo, hi = float(axis.low), float(axis.high)          # type: ignore[arg-type]
    if axis.param.integer:
        return int(math.ceil(lo) + int(u * (math.floor(hi) - math.ceil(lo) + 1)))
    return round(lo + u * (hi - lo), 12)
