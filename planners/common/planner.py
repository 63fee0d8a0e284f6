"""The planner type: a name, a one-line summary, its parameters and its ``run`` function."""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from gait_designer.planners.common.context import PlanContext
from gait_designer.planners.common.gait import Motion
from gait_designer.planners.common.params import Param, params_for, resolve
from gait_designer.planners.errors import PlannerError

if TYPE_CHECKING:
    from gait_designer.robots import Robot


@dataclass(frozen=True)
class Planner:
    """A walking-pattern planner: name, summary, parameters and its ``run`` function.

    ``run(robot, params, ctx)`` gets validated parameter values (SI units, see
    :mod:`gait_designer.planners.common.params`) and returns the planned
    :class:`~gait_designer.planners.common.gait.Motion`; the registry
    (:func:`gait_designer.planners.plan`) evaluates it.
    """

    name: str
    summary: str
    params: tuple[Param, ...]
    run: Callable[[Robot, dict[str, Any], PlanContext], Motion]

    def to_json(self) -> dict[str, Any]:
        """The contract's ``planners --json`` entry."""
        return {"name": self.name, "summary": self.summary, "params": [p.to_json() for p in self.params]}

    def params_for(self, robot: Robot | None) -> tuple[Param, ...]:
        """The parameters with defaults and ranges for ``robot``'s size (``params.params_for``)."""
        return params_for(self.params, robot)

    def to_json_for(self, robot: Robot | None) -> dict[str, Any]:
        """The ``planners --json`` entry with the defaults and ranges for ``robot``: each default is the value
        a plan with nothing set takes (the robot.toml's ``[defaults.<planner>]`` or ``[defaults]``, else the one
        derived from the robot); a parameter whose robot default cannot be computed shows its declared one."""
        resolved: dict[str, Any] = {}
        if robot is not None:
            try:
                resolved = resolve(self.params, robot=robot, planner=self.name)
            except PlannerError:     # then parameter by parameter: the others still show the robot's
                pass
        entries = []
        for declared, p in zip(self.params, self.params_for(robot), strict=True):
            entry = p.to_json()
            if p.name in resolved:
                entry["default"] = resolved[p.name]
            elif robot is not None:
                try:
                    entry["default"] = resolve((declared,), robot=robot, planner=self.name)[p.name]
                except PlannerError:
                    pass
            entries.append(entry)
        return {"name": self.name, "summary": self.summary, "params": entries}

    def param(self, name: str) -> Param:
        """The parameter called ``name``; raises :class:`KeyError`."""
        for p in self.params:
            if p.name == name:
                return p
        raise KeyError(name)
