"""A robot's first use in the designer: defaults found by planning do not hold up the first plan — the paper's
setting shows at once; when its plan is clean it is the default (no search), otherwise the search runs in the
background and its result then takes the sliders."""
from __future__ import annotations

import time

import pytest
from conftest import wait_until

from gait_designer.app.server import start_server
from gait_designer.planners.common import default_search
from gait_designer.robots.model import _load_cached
from gait_designer.testing.viser_client import FakeTab

SEARCH_S = 2.0          # [s] how long the stand-in search takes


@pytest.fixture
def slow_search(monkeypatch, tmp_path):
    """The vip search takes SEARCH_S and picks its last candidate (a slower step, as on a robot the paper's
    setting does not suit); nothing found earlier is on disk."""
    monkeypatch.setenv("GAIT_DESIGNER_CACHE", str(tmp_path / "cache"))
    _load_cached.cache_clear()                 # a new robot model: no search result in memory either
    real = default_search.first_clean

    def slow(robot, candidates, **kwargs):
        found = list(candidates)[-1]
        time.sleep(SEARCH_S)
        real(robot, [found], **kwargs)
        return found

    monkeypatch.setattr(default_search, "first_clean", slow)
    yield
    _load_cached.cache_clear()                 # later tests get a model whose defaults are the real ones


def test_a_clean_first_plan_settles_the_defaults_before_the_search_ends(slow_search):
    designer = start_server(robot="mk4", planner="vip", port=0, processes=False)
    tab = FakeTab(designer.port)
    t0 = time.monotonic()
    try:
        wait_until(lambda: designer.sessions, 20)
        (session,) = designer.sessions.values()
        wait_until(lambda: session.plan is not None and session.defaults_pending is None, 20)
        vip = next(p for p in session.spec.params if p.name == "step_period")
        assert not default_search.search_pending(vip, session.robot)     # taken from the clean first plan
        assert time.monotonic() - t0 < SEARCH_S
        time.sleep(SEARCH_S + 0.5)                                       # the search, called off, changes nothing
        assert session.panel.param_values()["step_period"] == pytest.approx(0.6)
        assert session.plan.params["step_period"] == pytest.approx(0.6)
    finally:
        tab.close()
        designer.stop()


def test_the_first_plan_comes_at_once_and_the_searched_defaults_follow(slow_search, monkeypatch):
    monkeypatch.setattr(default_search, "clean_margin", lambda robot, plan: -1.0)   # the paper's setting leaves
    t0 = time.monotonic()
    designer = start_server(robot="mk4", planner="vip", port=0, processes=False)
    tab = FakeTab(designer.port)
    try:
        wait_until(lambda: designer.sessions, 20)
        (session,) = designer.sessions.values()
        wait_until(lambda: session.plan is not None, 20)
        first = session.plan
        assert time.monotonic() - t0 < SEARCH_S                  # not held up by the search
        assert first.params["step_period"] == pytest.approx(0.6)  # the paper's setting, meanwhile
        wait_until(lambda: session.panel.param_values()["step_period"] != pytest.approx(0.6), 30)
        found = session.panel.param_values()["step_period"]
        wait_until(lambda: session.plan is not None and session.plan.params["step_period"] == found, 30)
        assert found > 0.6
    finally:
        tab.close()
        designer.stop()
