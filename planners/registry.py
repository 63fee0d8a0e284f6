"""The planners, by name, and the one function that runs any of them.

Each planner module defines ``PLANNER = Planner(...)``: its name, a one-line
summary, its parameter specification and a ``run(robot, params, ctx) -> Motion``
function.  :func:`plan` validates the parameters, runs the planner and
evaluates the motion with the shared metrics (:mod:`planners.evaluate`), so
every planner's ZMP and metrics come from the same code.

Where the planners of each paper live:

========================  ==========================================  =============================
planner                   paper, section                              module
========================  ==========================================  =============================
``sway``                  Kurazume II (Eqs. 1–16, Figs. 3, 8, 12)     ``sway_compensation``, ``convergent``
``straight``              Kurazume III–IV (Eqs. 17–21, Figs. 9–16)    ``straight``
``vip``                   Furuta 3.4, strategy I (Eqs. 7–28)          ``vip``
``final-states``          Furuta 3.5, strategy II (Eqs. 29–33)        ``final_states``
``double-support``        Furuta 3.6, strategy III                    ``double_support``
``multiphase``            Furuta 3.7, strategy IV (Eqs. 34–40)        ``multiphase``
``preview``               Kajita et al. 2003 (reference)              ``preview``
========================  ==========================================  =============================
"""
from __future__ import annotations

import importlib
import threading
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

from .context import PlanContext, Progress
from .errors import UnknownPlannerError
from .gait import GaitPlan, Motion
from .params import Param, resolve

PLANNER_MODULES: dict[str, str] = {
    "sway": "planners.sway",
    "straight": "planners.straight",
    "vip": "planners.vip",
    "final-states": "planners.final_states",
    "double-support": "planners.double_support",
    "multiphase": "planners.multiphase",
    "preview": "planners.preview",
}


@dataclass(frozen=True)
class Planner:
    """A walking-pattern planner: name, summary, parameters and its ``run`` function."""

    name: str
    summary: str
    params: tuple[Param, ...]
    run: Callable[[Any, dict[str, Any], PlanContext], Motion]

    def to_json(self) -> dict[str, Any]:
        """The contract's ``planners --json`` entry."""
        return {"name": self.name, "summary": self.summary, "params": [p.to_json() for p in self.params]}

    def param(self, name: str) -> Param:
        for p in self.params:
            if p.name == name:
                return p
        raise KeyError(name)


def get_planner(name: str) -> Planner:
    """The planner called ``name``; raises :class:`UnknownPlannerError` with the known names."""
    module = PLANNER_MODULES.get(name)
    if module is None:
        raise UnknownPlannerError(f"unknown planner '{name}'; use one of: {', '.join(available_planners())}")
    try:
        return importlib.import_module(module).PLANNER
    except ModuleNotFoundError as exc:
        if exc.name == module:
            raise UnknownPlannerError(f"planner '{name}' is not available in this version; use one of: "
                                      f"{', '.join(available_planners())}") from None
        raise


def available_planners() -> list[str]:
    """Names of the planners that this installation provides, in the CONTRACT's order."""
    names = []
    for name, module in PLANNER_MODULES.items():
        if importlib.util.find_spec(module) is not None:
            names.append(name)
    return names


def all_planners() -> list[Planner]:
    return [get_planner(name) for name in available_planners()]


def plan(robot: Any, planner: str | Planner, values: Mapping[str, Any] | None = None, *,
         on_progress: Callable[[Progress], None] | None = None,
         cancel: threading.Event | None = None) -> GaitPlan:
    """Plan a walk: validate ``values`` against the planner's parameters, run it, evaluate the motion.

    ``robot`` is a :class:`robots.Robot` or a name/path for :func:`robots.load_robot`.
    Raises :class:`~planners.errors.ParamError` for bad parameters,
    :class:`~planners.errors.PlanCancelled` when ``cancel`` is set meanwhile.
    """
    from robots import Robot, load_robot

    from .evaluate import evaluate

    if not isinstance(robot, Robot):
        robot = load_robot(robot)
    spec = planner if isinstance(planner, Planner) else get_planner(planner)
    params = resolve(spec.params, values, robot=robot, planner=spec.name)
    ctx = PlanContext(on_progress=on_progress, cancel=cancel)
    start = time.perf_counter()
    motion = spec.run(robot, params, ctx)
    ctx.check()
    result = evaluate(robot, motion, planner=spec.name, params=params)
    result.metrics["plan_time_s"] = time.perf_counter() - start
    return result
