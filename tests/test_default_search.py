"""Defaults found by planning (planners.common.default_search, planners.furuta.robot_defaults).

The search keeps a paper's setting where it plans cleanly, takes the first clean candidate in the stated
order otherwise, and falls back to the nearest one when none is clean.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from gait_designer.planners import available_planners, get_planner, plan, resolve
from gait_designer.planners.common.default_search import DEFAULT_MARGIN, clean_margin, first_clean
from gait_designer.planners.common.params import robot_set_defaults
from gait_designer.planners.furuta import robot_defaults as rd
from gait_designer.robots import SHIPPED_ROBOTS, load_robot

CANDIDATES = {"vip": rd.vip_candidates, "final-states": rd.final_states_candidates,
              "double-support": rd.double_support_candidates, "multiphase": rd.multiphase_candidates}


@pytest.mark.parametrize("name", SHIPPED_ROBOTS)
def test_the_shipped_robots_keep_the_papers_settings(name):
    robot = load_robot(name)
    for planner, candidates in CANDIDATES.items():
        spec = get_planner(planner)
        paper = next(iter(candidates(robot, spec.params)))
        got = resolve(spec.params, {}, robot=robot, planner=planner)
        searched = [k for k in paper if k not in robot_set_defaults(robot, planner)]   # not set by the robot.toml
        if planner not in robot.paper_defaults:        # (a robot's own paper walk is searched around, see below)
            assert {k: got[k] for k in searched} == {k: paper[k] for k in searched}, planner
        p = plan(robot, planner)
        if planner in robot.planner_defaults:         # a physics finding: inside the soles, the margin aside
            assert p.metrics["zmp_margin_min_m"] > 0.0, planner
        else:
            assert clean_margin(robot, p) >= 0.0, planner


def test_a_robots_own_paper_walk_keeps_the_searched_rest_clean():
    """Mk.5's own walk (Furuta Sec. 2: 0.7 s, 50 mm) is every Furuta planner's default on Mk.5, and what the
    paper leaves to the search there plans inside the support polygon.  (Strategy III's double support is a
    physics finding: the search's 0.16 of the step falls in MuJoCo, Mk.3's 0.25 walks; robot.toml.)"""
    robot = load_robot("mk5")
    for planner in CANDIDATES:
        got = resolve(get_planner(planner).params, {}, robot=robot, planner=planner)
        assert (got["step_period"], got["step_length"]) == (0.7, 0.05), planner
        assert plan(robot, planner).metrics["zmp_margin_min_m"] > 0.0, planner
    got = resolve(get_planner("double-support").params, {}, robot=robot, planner="double-support")
    assert got["double_support_ratio"] == pytest.approx(0.25) and got["final_state"] == "step_length"


def test_the_first_clean_candidate_wins_and_the_nearest_when_none_is_clean():
    robot, spec = load_robot("mk3"), get_planner("vip")
    fast, faster, paper, slow = ({"step_period": 0.32}, {"step_period": 0.3}, {"step_period": 0.6},
                                 {"step_period": 0.8})
    score = {c["step_period"]: clean_margin(robot, plan(robot, "vip", c)) for c in (fast, faster, paper, slow)}
    assert score[0.3] < score[0.32] < 0.0 <= min(score[0.6], score[0.8])
    assert first_clean(robot, [fast, paper, slow], planner="vip", specs=spec.params, run=spec.run) is paper
    assert first_clean(robot, [faster, fast], planner="vip", specs=spec.params, run=spec.run) is fast
    assert first_clean(robot, [{"step_period": 9.0}, faster], planner="vip", specs=spec.params,
                       run=spec.run) is faster       # a candidate that does not plan is passed over


def test_a_clean_plan_keeps_its_zmp_inside_by_the_margin_or_on_its_reference():
    """clean_margin against a direct reading: margin ≥ 3 mm, or ≥ the reference's margin less 1 mm where the
    planner puts its reference nearer the edge (mk3's toe phase), never outside."""
    robot = load_robot("mk3")
    for planner in ("vip", "multiphase"):
        p = plan(robot, planner)
        margin = p.series["zmp_margin_m"]
        assert margin.min() >= 0.0
        near = margin < DEFAULT_MARGIN
        assert (near.any() and planner == "multiphase") or not near.any()
        if near.any():      # the toe phases: the reference on the toe edge and the ZMP with it
            assert np.all(p.series["toe_phase"][near] + np.roll(p.series["toe_phase"], -10)[near] > 0)


VARIANTS = Path(__file__).parent / "data" / "variants"


@pytest.fixture(scope="module")
def variant_robots(tmp_path_factory) -> dict[str, object]:
    from gait_designer.app.cli import main

    out = {}
    for name in ("conventional", "roll_before_pitch", "arms_head", "scaled_x4"):
        folder = tmp_path_factory.mktemp("variants") / name
        assert main(["robot", "init", str(VARIANTS / name), "--out", str(folder)]) == 0
        out[name] = load_robot(folder)
    return out


@pytest.mark.parametrize("planner", available_planners())
@pytest.mark.parametrize("variant", ["conventional", "roll_before_pitch", "arms_head", "scaled_x4"])
def test_every_planner_plans_cleanly_at_its_defaults_on_the_test_robots(variant_robots, variant, planner):
    """The conventions the shipped robots do not use (roll before pitch, arms and a head, four times the size):
    every default plan keeps the ZMP 3 mm inside, or on its reference's edge (toe phases), never outside —
    ``straight`` on the 4× robot needed a longer height smoothing, ``multiphase`` on roll-before-pitch hips
    its toe phases corrected on the robot's own ZMP rather than the twin's."""
    robot = variant_robots[variant]
    p = plan(robot, planner)
    assert p.metrics["zmp_margin_min_m"] >= 0.0
    assert clean_margin(robot, p) >= 0.0, (p.metrics["zmp_margin_min_m"], p.warnings[:2])


def test_the_plan_the_search_accepted_is_the_plan_of_the_defaults(variant_robots):
    """The first plan of a robot's defaults is the one the search made (not planned twice), and it is the plan a
    fresh run makes: the same parameters, ZMP, joints and metrics."""
    from gait_designer.planners.common import default_search

    robot = variant_robots["scaled_x4"]
    from gait_designer.planners.kurazume import straight

    default_search._LAST.clear()
    straight._DEFAULTS.cache_clear()
    first = plan(robot, "straight")
    assert not default_search._LAST                          # taken by the plan of the defaults
    assert first.params["height_smoothing"] > 0.17          # the scaled 0.17 s diverges (smoothing_candidates)
    again = plan(robot, "straight")
    assert again.params == first.params
    for name in ("zmp", "com", "q", "base"):
        np.testing.assert_array_equal(getattr(again, name), getattr(first, name))
    assert {k: v for k, v in again.metrics.items() if k != "plan_time_s"} == \
        {k: v for k, v in first.metrics.items() if k != "plan_time_s"}


@pytest.mark.parametrize("planner", ["vip", "multiphase", "sway"])
def test_the_search_scores_a_motion_as_its_evaluation_would(planner):
    """The search judges a candidate on its multi-body ZMP alone (no inverse dynamics): the same margin as the
    full evaluation's, to rounding."""
    from gait_designer.planners import get_planner
    from gait_designer.planners.common.context import PlanContext
    from gait_designer.planners.common.default_search import motion_clean_margin
    from gait_designer.planners.common.evaluate import evaluate

    robot, spec = load_robot("mk4"), get_planner(planner)
    for cand in ({"step_period": 0.6}, {"step_period": 0.8}):
        params = resolve(spec.params, cand, robot=robot, planner=planner)
        motion = spec.run(robot, params, PlanContext())
        full = clean_margin(robot, evaluate(robot, motion, planner=planner, params=params))
        assert motion_clean_margin(robot, motion) == pytest.approx(full, abs=1e-12)
