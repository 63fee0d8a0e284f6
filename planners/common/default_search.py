"""Robot defaults found by planning: the first candidate setting whose plan keeps the ZMP inside the soles.

A paper's default suits the paper's robot.  On another robot (a 1.7 m
humanoid whose pendulum is slower, soles narrower for its size, legs
heavier) the same setting can leave the support polygon, and no single
formula says which setting will not: the multi-body ZMP of the whole plan is
the judge.  So a planner can declare, for a few of its parameters, a list of
candidate settings in its order of preference — the paper's (size-scaled)
first, then settings that move towards physics the planner's models leave
out (a slower step, the robot's own pendulum rates) — and its default on a
robot is the first candidate whose plan, with every other parameter at its
default, is *clean*: in every frame its multi-body ZMP is

    DEFAULT_MARGIN inside the support polygon, or as far inside as the
    planner's own reference ZMP less REFERENCE_SLACK where the planner marks
    its design ZMP at the edge (series ``EDGE_SERIES``: strategy IV's toe
    phase turns the foot about its toe edge, with the ZMP on that edge),
    never outside; a reference outside the polygon is no design, and asks the
    full margin.

When none is clean the candidate with the largest margin is taken (the
first when none plans).  The search runs once per robot model and planner
(:func:`~planners.common.robot_cache.per_robot_model`), and its result is
kept on disk for later processes (:mod:`~planners.common.derived_cache`); on the shipped
robots the paper's setting is clean and it costs one plan — which is not
made twice: the plan the search accepted is handed to the first plan of the
robot's defaults (:func:`searched_plan`).
"""
from __future__ import annotations

import copy
import dataclasses
from collections.abc import Callable, Iterable, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from gait_designer.planners.common import derived_cache
from gait_designer.planners.common.context import PlanContext
from gait_designer.planners.common.gait import GaitPlan, Motion
from gait_designer.planners.common.params import Param, resolve, robot_set_defaults, scaled, size_factor
from gait_designer.planners.common.robot_cache import per_robot_model
from gait_designer.planners.common.support_polygon import support_margin
from gait_designer.planners.errors import PlannerError

if TYPE_CHECKING:
    from gait_designer.robots import Robot

DEFAULT_MARGIN = 0.003    # [m] a default plan's multi-body ZMP stays this far inside the support polygon
REFERENCE_SLACK = 0.001   # [m] ... or this near the planner's reference ZMP where that lies nearer the edge
EDGE_SERIES = "zmp_on_edge_by_design"   # a motion's series: 1 where its design puts the ZMP at the sole's edge

Candidate = dict[str, Any]
Run = Callable[[Any, dict[str, Any], PlanContext], Motion]


def clean_margin(robot: Robot, plan: GaitPlan) -> float:
    """How far [m] ``plan`` is from clean (module docstring): ≥ 0 when clean, negative by the shortfall."""
    return _clean(robot, np.asarray(plan.series["zmp_margin_m"], dtype=float), plan.zmp_ref, plan.feet, plan.support,
                  plan.series.get(EDGE_SERIES))


def motion_clean_margin(robot: Robot, motion: Motion) -> float:
    """:func:`clean_margin` of a motion not yet evaluated: its multi-body ZMP alone (Eqs. 7–8, the evaluation's
    to rounding), without the inverse dynamics and the rest that the evaluation adds — a third of a candidate's
    cost on a 29-joint humanoid."""
    from gait_designer.robots.zmp import multibody_zmp

    zmp = multibody_zmp(robot, np.asarray(motion.base, float), np.asarray(motion.q, float), motion.dt)
    margin = support_margin(zmp, motion.feet, motion.support, robot.sole_length, robot.sole_width)
    return _clean(robot, margin, motion.zmp_ref, motion.feet, motion.support, motion.series.get(EDGE_SERIES))


def _clean(robot: Robot, margin: np.ndarray, zmp_ref: np.ndarray, feet: Any, support: Any,
           on_edge: np.ndarray | None) -> float:
    """The smallest ``margin − need``: the full margin, or where the planner marks its design ZMP at the edge
    (series ``EDGE_SERIES``) and its reference is inside, that reference's margin less the slack."""
    reference = support_margin(np.asarray(zmp_ref, float), feet, support, robot.sole_length, robot.sole_width)
    edge = np.zeros(len(margin), dtype=bool) if on_edge is None else np.asarray(on_edge, float) > 0.5
    need = np.where(edge & (reference >= 0.0), np.clip(reference - REFERENCE_SLACK, 0.0, DEFAULT_MARGIN),
                    DEFAULT_MARGIN)
    return float(np.min(margin - need))


FALLBACK_PENALTY = 1.0   # [m] a fallback plan's score is lowered by this (below every plan of its own setting)


def first_clean(robot: Robot, candidates: Iterable[Candidate], *, planner: str, specs: Sequence[Param],
                run: Run) -> Candidate:
    """The first of ``candidates`` whose plan of ``robot`` is clean, else the one nearest to it (module docstring).

    A plan the planner made with another setting than the candidate's (``Motion.info["fallback"]``: the
    candidate's own calculation failed) is never clean and ranks below every plan of its own setting.

    ``specs`` and ``run`` are the planner's parameters and run function; each
    candidate sets some of the parameters, the rest take their defaults.
    """
    from gait_designer.planners.common.evaluate import check_motion, evaluate

    best: tuple[float, Candidate] | None = None
    first = None
    for cand in candidates:
        first = cand if first is None else first
        try:
            params = resolve(specs, cand, robot=robot, planner=planner)
            motion = run(robot, params, PlanContext())
            check_motion(robot, motion)
            score = motion_clean_margin(robot, motion) - (FALLBACK_PENALTY if motion.info.get("fallback") else 0.0)
            if score >= 0.0:          # evaluated in full once, for the first plan of the defaults
                _LAST[planner] = (robot.model, params, evaluate(robot, motion, planner=planner, params=params))
                return cand
        except PlannerError:
            continue
        if not np.isfinite(score):
            continue
        if best is None or score > best[0]:
            best = (score, cand)
    if first is None:
        raise ValueError("no candidate settings to search")
    return first if best is None else best[1]


def searched_defaults(planner: str, candidates: Callable[[Robot, Sequence[Param]], Iterable[Candidate]],
                      specs: Callable[[], Sequence[Param]], run: Callable[[], Run]) -> Callable[[Robot], Candidate]:
    """``robot → setting``: :func:`first_clean` of ``candidates(robot, specs)``, once per robot model (and kept on
    disk for later processes, :mod:`.derived_cache`).

    ``specs`` and ``run`` are called when the search runs (the planner module
    declares its parameters with defaults that come from this search).
    """
    def robot_candidates(robot: Robot) -> Iterable[Candidate]:
        """``candidates``, with the values the robot.toml sets for this planner in place of theirs (the plan
        uses those; the search chooses the rest), each distinct one once."""
        fixed = robot_set_defaults(robot, planner, specs())
        seen: list[Candidate] = []
        for cand in candidates(robot, specs()):
            cand = {k: fixed.get(k, v) for k, v in cand.items()}
            if cand not in seen:
                seen.append(cand)
                yield cand

    @per_robot_model(maxsize=32)
    def search(robot: Robot) -> Candidate:
        kept = derived_cache.load("defaults", planner, robot)
        if kept is not None:                   # found by an earlier process on the same robot and code
            return kept
        found = first_clean(robot, robot_candidates(robot), planner=planner, specs=specs(), run=run())
        derived_cache.store("defaults", planner, robot, found)
        return found

    def known(robot: Robot) -> Candidate | None:
        """The setting if this process or an earlier one has found it, else None (nothing is planned); one found
        on disk is kept in memory from then on."""
        found = search.peek(robot)
        if found is None:
            found = derived_cache.load("defaults", planner, robot)
            if found is not None:
                search.put(robot, found)
        return found

    def provisional(robot: Robot) -> Candidate:
        """The setting found, or until then the first candidate (the paper's size-scaled setting), at once."""
        return known(robot) or next(iter(robot_candidates(robot)))

    search.known, search.provisional = known, provisional  # type: ignore[attr-defined]
    _SEARCHES[planner] = search
    return search


_SEARCHES: dict[str, Any] = {}     # planner → its search (searched_defaults)


def accept_provisional(planner: str, robot: Robot, plan: GaitPlan) -> bool:
    """When ``plan`` — made at every default, the searched ones provisional — is clean, its setting is the search's
    answer (the search would try that candidate first and accept it): take it without planning again, here and on
    disk.  Returns whether it was taken."""
    search = _SEARCHES.get(planner)
    if search is None or search.known(robot) is not None or clean_margin(robot, plan) < 0:
        return False
    found = dict(search.provisional(robot))
    search.put(robot, found)
    derived_cache.store("defaults", planner, robot, found)
    return True


def searched(p: Param, search: Callable[[Robot], Candidate], why: str) -> Param:
    """``p`` with its robot default taken from ``search``'s setting; ``why`` (the help's end) says how it is found.

    The default also answers without planning (``Param.default_for(robot, provisional=True)``,
    :func:`search_pending`): the designer shows the paper's setting at once and the searched one when the
    search is done.
    """
    def value(robot: Robot) -> Any:
        return search(robot)[p.name]

    value.provisional = lambda robot: search.provisional(robot)[p.name]  # type: ignore[attr-defined]
    value.pending = lambda robot: search.known(robot) is None  # type: ignore[attr-defined]
    return dataclasses.replace(p, robot_default=value, help=f"{p.help}; default: {why}")


class LateSearch:
    """A search named before it exists (a planner's parameters are declared before its run function and so
    before its search): ``LateSearch(lambda: SEARCH)`` calls, and answers ``known``/``provisional`` for, SEARCH."""

    def __init__(self, get: Callable[[], Any]):
        self._get = get

    def __call__(self, robot: Robot) -> Candidate:
        return self._get()(robot)

    def known(self, robot: Robot) -> Candidate | None:
        return self._get().known(robot)

    def provisional(self, robot: Robot) -> Candidate:
        return self._get().provisional(robot)


def search_pending(p: Param, robot: Robot) -> bool:
    """Whether ``p``'s default on ``robot`` is found by a search that has not run yet (in any process)."""
    pending = getattr(p.robot_default, "pending", None)
    return bool(pending is not None and pending(robot))


def scaled_param(specs: Sequence[Param], name: str, robot: Robot) -> Param:
    """The parameter ``name`` of ``specs`` as it applies to ``robot`` (size-scaled default and range)."""
    return scaled(next(p for p in specs if p.name == name), size_factor(robot))


def period_candidates(p: Param, *, span: float = 2.5) -> list[float]:
    """Step periods [s] from ``p``'s default up, every other slider step, to ``span`` times it (within its range)."""
    stride = 2 * float(p.step or 0.05)
    top = min(float(p.default) * span, float(p.max if p.max is not None else np.inf))
    return [round(float(p.default) + stride * k, 9) for k in range(int((top - float(p.default)) / stride + 1e-9) + 1)]


_LAST: dict[str, tuple[object, dict[str, Any], GaitPlan]] = {}   # planner → the plan its last search accepted


def searched_plan(robot: Robot, planner: str, params: dict[str, Any]) -> GaitPlan | None:
    """A copy of the plan ``planner``'s last search accepted, when it was for ``robot`` with exactly ``params``
    (the plan of a robot's defaults need not be made twice), else None."""
    entry = _LAST.get(planner)
    if entry is None or entry[0] is not robot.model or entry[1] != params:
        return None
    del _LAST[planner]
    return copy.deepcopy(entry[2])
