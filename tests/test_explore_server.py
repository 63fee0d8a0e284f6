"""The Explore tab through the server's Python-side handles: background plans yield to the tabs' own, a sweep's
cells are the planner's plans, Tune finds and loads a constrained best design, the class board in --shared mode."""
from __future__ import annotations

import threading
import time

import pytest
from conftest import wait_until

from gait_designer.app.server import start_server
from gait_designer.app.worker import PlanningPool, PlanRequest
from gait_designer.planners import plan
from gait_designer.robots import load_robot
from gait_designer.testing.chart_cells import cells_of
from gait_designer.testing.viser_client import FakeTab


def test_background_plans_run_only_when_no_tab_waits():
    order: list[str] = []
    gate = threading.Event()

    def fake_plan(robot, spec, values, cancel=None, on_progress=None):
        order.append(values["tag"])
        if values["tag"] == "bg1":
            gate.wait(5)
        return values["tag"]

    pool = PlanningPool(1, plan_fn=fake_plan)
    robot = load_robot("mk3")
    done = threading.Event()

    def req(tag, last=False):
        return PlanRequest(robot=robot, planner="sway", values={"tag": tag}, quick_first=False, stream=False,
                           on_result=(lambda *a: done.set()) if last else None)
    try:
        pool.submit_background("a", req("bg1"))
        wait_until(lambda: order == ["bg1"], 5)                  # the worker is busy with a background plan
        pool.submit_background("b", req("bg2", last=True))
        pool.submit("tab", req("edit"))                          # a tab's own edit arrives meanwhile
        gate.set()
        assert done.wait(5)
        assert order == ["bg1", "edit", "bg2"]
    finally:
        pool.shutdown()


def test_a_running_background_plan_gives_its_worker_to_a_tabs_edit_and_runs_again():
    from gait_designer.planners.errors import PlanCancelled

    order: list[str] = []
    done = threading.Event()

    def fake_plan(robot, spec, values, cancel=None, on_progress=None):
        order.append(values["tag"])
        if values["tag"] == "bg" and order.count("bg") == 1:
            assert cancel.wait(5), "the background plan was not asked to give way"
            raise PlanCancelled("gave way")
        return values["tag"]

    pool = PlanningPool(1, plan_fn=fake_plan)
    robot = load_robot("mk3")
    try:
        pool.submit_background("explore", PlanRequest(robot=robot, planner="sway", values={"tag": "bg"},
                                                      quick_first=False, stream=False,
                                                      on_result=lambda *a: done.set()))
        wait_until(lambda: order == ["bg"], 5)
        pool.submit("tab", PlanRequest(robot=robot, planner="sway", values={"tag": "edit"}, quick_first=False,
                                       stream=False))
        assert done.wait(5)
        assert order == ["bg", "edit", "bg"]
    finally:
        pool.shutdown()


@pytest.fixture(scope="module")
def shared_server():
    designer = start_server(robot="mk3", planner="sway", port=0, shared=True)
    yield designer
    designer.stop()


@pytest.fixture(scope="module")
def session(shared_server):
    tab = FakeTab(shared_server.port)
    s = shared_server.sessions[0]
    s.wait_idle(60)
    yield s
    tab.close()


def test_a_sweeps_cells_are_the_planners_own_plans(session):
    view = session.explore.view
    view.x.points.value, view.y.key.value = 4, "(none)"
    view.x.low.value, view.x.high.value = 0.02, 0.05
    session.panel.show_param_values({"n_steps": 4})
    assert session.explore.start_sweep()
    wait_until(lambda: session.explore.job is None and session.explore.shown is not None, 60)
    job = session.explore.shown
    assert [round(p["step_length"], 6) for p in job.points] == [0.02, 0.03, 0.04, 0.05]
    for i in (0, 3):
        direct = plan("mk3", "sway", job.points[i])
        assert job.rows[i]["zmp_margin_min_m"] == pytest.approx(direct.metrics["zmp_margin_min_m"], rel=1e-6)
    cells = cells_of(view.chart.content)
    assert [c.index for c in cells] == [0, 1, 2, 3] and all("step_length = " in c.title for c in cells)


def test_a_bad_range_is_refused_with_a_warning_and_keeps_the_last_chart(session):
    view = session.explore.view
    before = view.chart.content
    view.x.low.value, view.x.high.value = 0.05, 0.02
    assert not session.explore.start_sweep()
    assert "inverted range" in view.status.content and view.chart.content == before
    view.x.low.value, view.x.high.value = 0.02, 0.05


def test_tune_finds_a_constrained_best_design_loads_it_and_posts_it_to_the_class_board(session):
    view = session.explore.view
    view.x.key.value = "sway_width"
    view.x.low.value, view.x.high.value = 0.05, 0.09
    view.y.key.value = "(none)"
    view.budget.value = 10
    view.objective.value, view.goal.value = "electrical_energy_cycle_J", "minimize"
    session.panel.show_param_values({"n_steps": 8})
    assert session.explore.start_tune(who="browser 7")
    wait_until(lambda: session.explore.job is None, 120)
    assert session.explore.best is not None, view.tune_status.content
    best = session.explore.best
    rows = session.explore.best_job.search.result().rows
    feasible = [r for r in rows if r["zmp_margin_min_m"] >= 0.005]        # the default constraint: 5 mm
    assert len(rows) == 10 and best["zmp_margin_min_m"] >= 0.005
    assert best["electrical_energy_cycle_J"] == min(r["electrical_energy_cycle_J"] for r in feasible)
    session.explore.load_best()
    wait_until(lambda: session.panel.param_values()["sway_width"] == pytest.approx(best["sway_width"]), 20)
    (entry,) = session.context.board.entries()
    assert (entry.who, entry.robot, entry.planner) == ("browser 7", "mk3", "sway")
    assert entry.value == best["electrical_energy_cycle_J"] and "browser 7" in view.board.content
    assert "sway_width" in view.board.content


def test_stop_ends_a_sweep_and_its_late_results_are_dropped(session):
    view = session.explore.view
    view.x.key.value, view.x.points.value = "step_length", 15
    view.y.key.value, view.y.points.value = "step_period", 15
    assert session.explore.start_sweep()
    time.sleep(0.3)
    session.explore.stop()
    job = session.explore.shown
    n = len(job.rows)
    time.sleep(1.0)
    assert len(job.rows) <= n + 1 and len(job.rows) < 225 and session.explore.job is None
    assert "stopped" in view.status.content
