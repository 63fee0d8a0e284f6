"""A session's parameter values across switches of planner and robot (no GUI here)."""
from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from gait_designer.planners.common.planner import Planner
from gait_designer.planners.errors import PlannerError
from gait_designer.robots import Robot


def defaults(spec: Planner, robot: Robot, *, provisional: bool = False) -> dict[str, Any]:
    """Every parameter's default for ``robot``: its robot.toml ``[defaults.<planner>]`` or ``[defaults]``, else the
    robot-derived or declared default for its size (the planner's own default where the robot's cannot be
    computed).  ``provisional``: a default found by planning that is not found yet is its paper setting
    (:func:`searching`)."""
    from gait_designer.planners.common.params import resolve

    try:
        return dict(resolve(spec.params, {}, robot=robot, planner=spec.name, provisional=provisional))
    except PlannerError:
        pass
    out = {}
    for p in spec.params_for(robot):
        try:
            out[p.name] = p.default_for(robot, provisional=provisional)
        except PlannerError:
            out[p.name] = p.default
    return out


def searching(spec: Planner, robot: Robot) -> list[str]:
    """The parameters whose default on ``robot`` a search has still to find (the robot's first use here)."""
    from gait_designer.planners.common.default_search import search_pending
    from gait_designer.planners.common.params import robot_set_defaults

    robot_set = robot_set_defaults(robot, spec.name, spec.params)
    return [p.name for p in spec.params if p.name not in robot_set and search_pending(p, robot)]


def completed(spec: Planner, robot: Robot, given: Mapping[str, Any], *, provisional: bool = False) -> dict[str, Any]:
    """``given`` with every other parameter of ``spec`` at the default a plan of them takes (a default that follows
    a given value follows it); where ``given`` does not resolve, the defaults with ``given`` laid over them."""
    from gait_designer.planners.common.params import resolve

    try:
        return dict(resolve(spec.params, given, robot=robot, planner=spec.name, provisional=provisional))
    except PlannerError:
        return {**defaults(spec, robot, provisional=provisional), **given}


def carried_over(spec: Planner, robot: Robot, source: Mapping[str, Any], *, provisional: bool = False,
                 source_defaults: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """The defaults of ``spec``, with the valid values of parameters of the same name taken from ``source`` — except
    where ``robot``'s robot.toml sets the parameter for ``spec`` and ``source`` holds only its own planner's default
    (``source_defaults``): the robot's setting for this planner wins over another planner's default."""
    from gait_designer.planners.common.params import robot_set_defaults

    fixed = robot_set_defaults(robot, spec.name, spec.params)
    given: dict[str, Any] = {}
    for p in spec.params_for(robot):
        if p.name not in source:
            continue
        if p.name in fixed and source_defaults is not None and source[p.name] == source_defaults.get(p.name):
            continue
        try:
            given[p.name] = p.coerce(source[p.name])
        except PlannerError:
            pass
    return completed(spec, robot, given, provisional=provisional)


def follow_robot(spec: Planner, values: Mapping[str, Any], old: Robot, new: Robot, *,
                 provisional: bool = False) -> dict[str, Any]:
    """``values`` for robot ``new``: defaults that depend on the robot (its model or its size) follow it unless the
    user changed them; a value outside the new robot's range takes its default."""
    from gait_designer.planners.common.params import robot_set_defaults

    out = dict(values)
    old_set, new_set = robot_set_defaults(old, spec.name, spec.params), robot_set_defaults(new, spec.name, spec.params)
    old_defaults = defaults(spec, old, provisional=provisional)
    new_defaults = defaults(spec, new, provisional=provisional)
    following = [p for p in spec.params_for(old) if _follows(p, old, values)]
    for p in spec.params_for(new):
        dependent = (p.robot_default is not None or bool(p.scale)
                     or p.name in old_set or p.name in new_set)
        if dependent and out.get(p.name) == old_defaults.get(p.name):
            out[p.name] = new_defaults[p.name]
        elif p.name in out:
            try:
                out[p.name] = p.coerce(out[p.name])
            except PlannerError:
                out[p.name] = new_defaults[p.name]
    for p in following:          # still at the value it followed: it follows on the new robot, from the new values
        value = _followed(p, new, out)
        if p.name not in new_set and value is not None:
            out[p.name] = value
    return out


def _followed(p: Any, robot: Robot, values: Mapping[str, Any]) -> float | None:
    """``p.followed(robot, values)``, or None where those values cannot give it (one missing or unusable)."""
    try:
        return p.followed(robot, values)
    except (PlannerError, KeyError, ValueError, ArithmeticError, TypeError):
        return None


def _follows(p: Any, robot: Robot, values: Mapping[str, Any]) -> bool:
    """Whether ``p`` follows other parameters and ``values`` holds it at the value it follows from them."""
    if p.follow_default is None or p.name not in values:
        return False
    value = _followed(p, robot, values)
    return value is not None and abs(float(values[p.name]) - value) <= 0.5 * float(p.step or 1e-9)


def follow_params(spec: Planner, robot: Robot, before: Mapping[str, Any], now: Mapping[str, Any],
                  changed: str) -> dict[str, Any]:
    """The new values of defaults that follow ``changed`` (``Param.follows``): each one still at the value it
    followed from ``before`` (the values of the last plan asked for) moves to the one it follows from ``now``;
    one the user has moved, or the robot.toml sets, stays."""
    from gait_designer.planners.common.params import robot_set_defaults

    fixed = robot_set_defaults(robot, spec.name, spec.params)
    specs = {p.name: p for p in spec.params_for(robot)}
    try:
        specs[changed].coerce(now[changed])     # a value out of range moves nothing (its plan is refused anyway)
    except (PlannerError, KeyError):
        return {}
    out: dict[str, Any] = {}
    for p in specs.values():
        if changed not in p.follows or p.name in fixed or p.name not in now:
            continue
        if not _follows(p, robot, {**before, p.name: now[p.name]}):
            continue
        new = _followed(p, robot, now)
        if new is not None and new != now[p.name]:
            out[p.name] = new
    return out
