"""The web designer in a real browser: Debian chromium, headless, driven by playwright.

Skipped (with the reason) when /usr/bin/chromium or the playwright package is missing.
Sliders are found from their label (the label's ``for`` points at the slider) and moved with
the keyboard; scene nodes are read from the page as ``window.__viserMutable.nodeRefFromName``.
"""
from __future__ import annotations

import json
import os
import re
import time

import pytest
from conftest import wait_until

pytestmark = pytest.mark.browser

CHROMIUM = "/usr/bin/chromium"
ARGS = ["--no-sandbox", "--disable-gpu", "--disable-background-networking", "--disable-component-update",
        "--no-first-run"]
NODES = ("/robot", "/footprints", "/traces/zmp", "/traces/zmp_ref", "/traces/com")
EDIT_GAP_S = 0.07     # the browser sends at most one GUI message per 50 ms per connection


@pytest.fixture(scope="module")
def browser():
    if not os.path.exists(CHROMIUM):
        pytest.skip(f"{CHROMIUM} is missing (apt-get install chromium)")
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        pytest.skip("the playwright package is missing (pip install playwright)")
    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, headless=True, args=ARGS)
        yield b
        b.close()


@pytest.fixture(scope="module")
def designer():
    from gait_designer.app.server import start_server

    d = start_server(robot="mk3", planner="sway", port=0)
    yield d
    d.stop()


@pytest.fixture(scope="module")
def page(browser, designer):
    """One tab shared by the tests below (each leaves it on the sway planner)."""
    p = open_tab(browser, designer)
    yield p
    p.close()


def open_tab(browser, designer):
    page = browser.new_page(viewport={"width": 1100, "height": 760})
    page.goto(f"http://127.0.0.1:{designer.port}")
    page.wait_for_function(
        "names => { const m = window.__viserMutable; return m && m.nodeRefFromName && "
        "names.every(n => m.nodeRefFromName[n]); }", arg=list(NODES), timeout=60000)
    wait_ready(page)
    return page


def wait_ready(page, timeout=60000):
    page.get_by_text("Plan ready").first.wait_for(timeout=timeout)


def zmp_signature(page) -> list[float]:
    """Segment count and coordinate sum of the /traces/zmp line object in the page's three.js scene."""
    return page.evaluate("""() => {
        const ref = window.__viserMutable.nodeRefFromName['/traces/zmp'];
        const root = ref.current || ref; let out = null;
        root.traverse(o => { const a = o.geometry && o.geometry.attributes && o.geometry.attributes.instanceStart;
            if (a && !out) { let s = 0; const d = a.data.array; for (let i = 0; i < d.length; i++) s += d[i];
                             out = [a.count, s]; } });
        return out; }""")


def slider_thumb(page, label: str):
    target = page.locator("label", has_text=label).filter(has_text=label).first
    for_id = target.get_attribute("for")
    return page.locator(f"[id='{for_id}'] [role=slider]")


def slider_value(page, label: str) -> float:
    return float(slider_thumb(page, label).get_attribute("aria-valuenow"))


def nudge(page, label: str, presses: int = 1, key: str = "ArrowRight") -> None:
    slider_thumb(page, label).focus()
    for _ in range(presses):
        page.keyboard.press(key)
        time.sleep(EDIT_GAP_S)


def test_the_page_shows_the_robot_and_the_traces(page):
    assert page.get_by_text("Connecting...").count() == 0
    meshes = page.evaluate("""() => { let n = 0; const r = window.__viserMutable.nodeRefFromName['/robot'];
        (r.current || r).traverse(o => { if (o.isMesh) n++; }); return n; }""")
    assert meshes >= 10                      # the URDF's boxes and cylinders
    count, _ = zmp_signature(page)
    assert count > 100
    for label in ("Robot", "Planner", "Step length", "Step period", "Sway width", "Play"):
        assert page.get_by_text(label, exact=True).count() >= 1, label


def test_moving_step_length_changes_the_zmp_trace(page, designer):
    (session,) = designer.sessions.values()
    start = slider_value(page, "Step length")
    sig = zmp_signature(page)
    nudge(page, "Step length", 3)
    page.wait_for_function(
        """old => { const ref = window.__viserMutable.nodeRefFromName['/traces/zmp']; let s = null;
            (ref.current || ref).traverse(o => { const a = o.geometry && o.geometry.attributes &&
                o.geometry.attributes.instanceStart; if (a && s === null) { s = 0;
                for (const v of a.data.array) s += v; } });
            return s !== null && Math.abs(s - old) > 1e-3; }""", arg=sig[1], timeout=60000)
    session.wait_idle(60)
    assert slider_value(page, "Step length") == pytest.approx(start + 0.006)
    assert session.plan.params["step_length"] == pytest.approx(start + 0.006)


def test_two_tabs_keep_their_own_parameters(page, browser, designer):
    second = open_tab(browser, designer)
    try:
        theirs = slider_value(second, "Step length")
        mine = slider_value(page, "Step length")
        nudge(page, "Step length", 2, key="ArrowLeft")
        page.wait_for_function(
            "([id, v]) => Math.abs(parseFloat(document.querySelector(`[id='${id}'] [role=slider]`)"
            ".getAttribute('aria-valuenow')) - v) > 1e-9",
            arg=[page.locator("label", has_text="Step length").first.get_attribute("for"), mine])
        wait_ready(page)
        assert slider_value(page, "Step length") == pytest.approx(mine - 0.004)
        assert slider_value(second, "Step length") == pytest.approx(theirs)
        sessions = sorted(designer.sessions.items())
        assert sessions[0][1].plan.params["step_length"] == pytest.approx(mine - 0.004)
        assert sessions[1][1].plan.params["step_length"] == pytest.approx(theirs)
    finally:
        second.close()


def test_a_preset_round_trips_through_download_and_upload(page, tmp_path):
    nudge(page, "Step length", 2)
    saved = slider_value(page, "Step length")
    page.get_by_text("Presets", exact=True).click()
    with page.expect_download(timeout=60000) as info:     # a busy machine (the CI's other tests) can be slow
        page.get_by_text("Save preset", exact=True).click()
    path = tmp_path / "preset.json"
    info.value.save_as(path)
    doc = json.loads(path.read_text())
    assert doc["schema"] == "gait-preset/1" and doc["planner"] == "sway" and doc["robot"] == "mk3"
    assert doc["params"]["step_length"] == pytest.approx(saved)
    nudge(page, "Step length", 4)
    assert slider_value(page, "Step length") == pytest.approx(saved + 0.008)
    with page.expect_file_chooser() as chooser:
        page.get_by_text("Load preset", exact=True).click()
    chooser.value.set_files(str(path))
    page.get_by_text("Loaded", exact=False).first.wait_for(timeout=30000)
    page.wait_for_function(
        "([id, v]) => Math.abs(parseFloat(document.querySelector(`[id='${id}'] [role=slider]`)"
        ".getAttribute('aria-valuenow')) - v) < 1e-9",
        arg=[page.locator("label", has_text="Step length").first.get_attribute("for"), saved])


CHART_STATE = """() => Object.values((window.__viserTestpoints || {}).uplots || {}).map(x => ({
    title: x.chart.root.querySelector('.u-title') ? x.chart.root.querySelector('.u-title').textContent : '',
    series: x.chart.series.length, ymin: x.chart.scales.y ? x.chart.scales.y.min : null,
    ymax: x.chart.scales.y ? x.chart.scales.y.max : null }))"""


ZMP_X_CHART = """() => { const c = Object.values((window.__viserTestpoints || {}).uplots || {}).find(x =>
        (x.chart.root.querySelector('.u-title') || {}).textContent === 'ZMP and COG, forward x [mm]');
    if (!c) return null; const u = c.chart;
    return { labels: u.series.map(s => s.label), data: u.data.map(d => Array.from(d)),
             x: [u.scales.x.min, u.scales.x.max], y: [u.scales.y.min, u.scales.y.max], width: u.width }; }"""


def test_the_zmp_chart_opened_during_playback_draws_the_plan(page, designer):
    """Opening the Plots tab while the marker moves (data pushed every frame) still shows the curves."""
    import numpy as np

    (session,) = designer.sessions.values()
    page.get_by_role("button", name="Play").first.click()
    try:
        time.sleep(1.0)
        page.get_by_text("Plots", exact=True).first.click()
        page.wait_for_function(f"() => {{ const c = ({ZMP_X_CHART})(); return c && c.width > 0; }}")
        time.sleep(0.5)
        chart = page.evaluate(ZMP_X_CHART)
    finally:
        page.get_by_text("Gait", exact=True).first.click()
        page.get_by_role("button", name="Pause").first.click()
    t = np.array(chart["data"][0])
    zmp = np.array(chart["data"][chart["labels"].index("ZMP")])
    assert np.all(np.isfinite(t)) and np.all(np.isfinite(zmp))
    assert np.ptp(zmp) > 10.0                                  # mm: the robot walks forward
    plan = session.plan
    assert np.allclose(zmp, 1000.0 * np.interp(t, plan.t, plan.zmp[:, 0]), atol=1e-6)
    x0, x1 = chart["x"]
    assert x0 is not None and x1 is not None and x0 == pytest.approx(t[0]) and x1 == pytest.approx(t[-1])
    y0, y1 = chart["y"]
    assert y0 is not None and y1 is not None and y0 < zmp.min() and zmp.max() < y1
    assert y1 - y0 < 2.0 * np.ptp(zmp)                         # the curves fill the chart


def test_pinning_overlays_the_plots_and_keeps_them_readable(page):
    page.get_by_text("Plots", exact=True).first.click()
    page.wait_for_function(f"() => ({CHART_STATE})().some(c => c.title.startsWith('ZMP and COG, forward'))")
    before = {c["title"]: c["series"] for c in page.evaluate(CHART_STATE)}
    page.get_by_text("Compare", exact=True).first.click()
    page.get_by_text("Pin current plan", exact=True).first.click()
    page.get_by_text("Plots", exact=True).first.click()
    title = "ZMP and COG, forward x [mm]"
    page.wait_for_function(
        f"([t, n]) => ({CHART_STATE})().some(c => c.title === t && c.series > n)", arg=[title, before[title]])
    for chart in page.evaluate(CHART_STATE):
        if chart["title"].startswith("ZMP and COG"):
            assert chart["ymin"] is not None and chart["ymax"] is not None and chart["ymin"] < chart["ymax"], chart
    page.get_by_text("Compare", exact=True).first.click()
    page.get_by_text("Clear pinned plan", exact=True).first.click()
    page.get_by_text("Nothing pinned.", exact=True).wait_for(timeout=30000)
    page.get_by_text("Gait", exact=True).first.click()


def test_switching_planner_changes_the_sliders(page, designer):
    assert page.locator("label", has_text="ΔH").count() == 0
    planner_input = page.locator(f"[id='{page.locator('label', has_text='Planner').first.get_attribute('for')}']")
    switched = 0
    for planner, label in (("straight", "ΔH"), ("vip", "σ"), ("final-states", "Final state")):
        if planner not in designer.planners:
            continue
        planner_input.click()
        page.get_by_role("option", name=planner, exact=True).click()
        page.locator("label", has_text=label).first.wait_for(timeout=30000)
        switched += 1
        if planner != "straight":
            assert page.locator("label", has_text="ΔH").count() == 0
    assert switched
    if "final-states" in designer.planners:
        assert page.locator("label", has_text="Sway width").count() == 0   # not a parameter of final-states
    planner_input.click()
    page.get_by_role("option", name="sway", exact=True).click()
    page.locator("label", has_text="Sway width").first.wait_for(timeout=30000)


SIM_NODES = ("/sim/robot", "/sim/cop")
NODES_PRESENT = ("names => { const m = window.__viserMutable; return names.every(n => m.nodeRefFromName[n]); }")
NODES_ABSENT = ("names => { const m = window.__viserMutable; return names.every(n => !m.nodeRefFromName[n]); }")


def test_simulate_shows_the_simulated_robot_and_its_centre_of_pressure(page, designer):
    (session,) = designer.sessions.values()
    session.wait_idle(60)              # the plan on screen is the one to simulate (a loaded machine is slow)
    wait_ready(page)
    page.get_by_role("button", name="Simulate").first.click()
    page.wait_for_function(NODES_PRESENT, arg=list(SIM_NODES), timeout=90000)
    verdict = page.get_by_text(re.compile(r"walks in simulation|falls at \d")).first
    verdict.wait_for(timeout=30000)
    assert session.sim.check is not None and session.sim.check.verdict_text() in verdict.text_content()
    meshes, segments = page.evaluate("""() => { let n = 0, s = 0; const m = window.__viserMutable.nodeRefFromName;
        const r = m['/sim/robot']; (r.current || r).traverse(o => { if (o.isMesh) n++; });
        const c = m['/sim/cop']; (c.current || c).traverse(o => { const a = o.geometry && o.geometry.attributes &&
            o.geometry.attributes.instanceStart; if (a) s = Math.max(s, a.count); }); return [n, s]; }""")
    assert meshes >= 10 and segments > 50           # a whole robot, and a trace over the walk
    nudge(page, "Step length", 1, key="ArrowLeft")    # a new plan clears the check
    page.wait_for_function(NODES_ABSENT, arg=list(SIM_NODES), timeout=60000)
    page.get_by_text("Not simulated yet.", exact=False).first.wait_for(timeout=30000)


def test_a_zipped_robot_folder_uploads_walks_and_stays_in_its_tab(page, browser, designer, tmp_path):
    import zipfile
    from pathlib import Path

    folder = Path(__file__).resolve().parent / "data" / "variants" / "package_meshes"
    archive = tmp_path / "my_bot.zip"
    with zipfile.ZipFile(archive, "w") as z:
        for f in folder.rglob("*"):
            if f.is_file():
                z.write(f, "my_bot/" + f.relative_to(folder).as_posix())
    second = open_tab(browser, designer)
    try:
        with page.expect_file_chooser() as chooser:
            page.get_by_text("Add robot", exact=True).click()
        chooser.value.set_files(str(archive))
        page.get_by_text("Inferred from the URDF", exact=False).first.wait_for(timeout=60000)
        wait_ready(page)
        (mine,) = [s for s in designer.sessions.values() if s.robot.name == "package_meshes"]
        plan = mine.wait_idle(60)
        assert plan.robot == "package_meshes" and plan.metrics["zmp_margin_min_m"] > 0
        assert page.evaluate("() => !!window.__viserMutable.nodeRefFromName['/robot']")
        theirs = [s for s in designer.sessions.values() if s is not mine]
        assert all("package_meshes (uploaded)" not in s.panel.robot.options for s in theirs)
        assert second.get_by_text("package_meshes (uploaded)").count() == 0
        mine.select_robot("mk3")          # leave the shared tab as the other tests expect it
        mine.wait_idle(60)
    finally:
        second.close()


def test_explore_fills_a_heat_map_that_reads_on_hover_and_loads_on_click(browser, designer):
    page = open_tab(browser, designer)
    try:
        session = max(designer.sessions.items())[1]            # the newest tab's session
        page.get_by_role("tab", name="Explore").click()
        view = session.explore.view
        view.x.points.value = 3                                 # a 3 x 3 grid: nine plans
        view.y.points.value = 3
        page.get_by_role("button", name="Run sweep").click()
        page.wait_for_function("() => document.querySelectorAll('td[data-cell]').length === 9", timeout=30000)
        page.wait_for_function("() => [...document.querySelectorAll('td[data-cell]')].every(td => "
                               "td.textContent.length > 0)", timeout=120000)
        job = session.explore.shown
        assert job is not None and len(job.rows) == 9
        cell = page.locator("td[data-cell='5']")
        title = cell.get_attribute("title")                     # the browser's tooltip: what hover reads
        point = job.points[5]
        assert f"step_length = {point['step_length']:.4g} m" in title
        assert f"step_period = {point['step_period']:.4g} s" in title and "zmp_margin_min_m = " in title
        cell.hover()
        cell.click()
        wait_until(lambda: abs(session.panel.param_values()["step_length"] - point["step_length"]) < 1e-9
                   and abs(session.panel.param_values()["step_period"] - point["step_period"]) < 1e-9, 20)
        wait_until(lambda: session.plan is not None
                   and session.plan.params["step_length"] == pytest.approx(point["step_length"]), 60)
        view.y.key.value = "(none)"                             # one parameter: a line plot
        page.get_by_role("button", name="Run sweep").click()
        page.wait_for_function("() => document.querySelectorAll('svg[data-chart] circle[data-cell], "
                               "svg[data-chart] text[data-cell]').length === 3", timeout=60000)
    finally:
        page.close()
