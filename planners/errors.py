"""Exceptions raised by the planners package."""
from __future__ import annotations


class PlannerError(ValueError):
    """Base class: a planning request that cannot be carried out as asked."""


class UnknownPlannerError(PlannerError):
    """No planner of that name."""


class ParamError(PlannerError):
    """A parameter is unknown, malformed or outside its range; the message says how to mend it."""


class PresetError(PlannerError):
    """A ``gait-preset/1`` document is malformed."""


class InfeasiblePlanError(PlannerError):
    """The parameters describe a walk the robot cannot perform (the message says which limit)."""


class PlanCancelled(Exception):
    """Raised inside a planner when a newer request superseded this one."""
