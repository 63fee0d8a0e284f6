"""The web designer's server, driven through viser's Python-side handles (no browser).

Each "tab" is a websocket client speaking viser's protocol (gait_designer/testing/viser_client.py),
so the server builds a real per-client session; the tests set GUI handles'
values, wait for the planning to finish and look at the session's plan and
scene nodes.  Worker-pool semantics (newest wins, fairness, cancellation)
use a stand-in planner with controllable timing (gait_designer/testing/toy_planner.py).
"""
from __future__ import annotations

import json
import threading
import time

import numpy as np
import pytest
from conftest import wait_until

from gait_designer import planners
from gait_designer.app import planview as pv
from gait_designer.app.resources import preset_files
from gait_designer.app.server import start_server
from gait_designer.app.urdf_view import UrdfPoser, load_urdf, resolve_mesh_path
from gait_designer.app.viser_internals import upload_states
from gait_designer.app.worker import PlanningPool, PlanRequest
from gait_designer.planners.common.presets import MAX_PRESET_BYTES, parse_preset
from gait_designer.robots import SHIPPED_ROBOTS, load_robot
from gait_designer.testing import toy_planner as _toy_planner
from gait_designer.testing.viser_client import FakeTab


@pytest.fixture(scope="module")
def sway_server():
    designer = start_server(robot="mk3", planner="sway", port=0)
    yield designer
    designer.stop()


@pytest.fixture
def tab(sway_server):
    """One connected tab on the sway server, with its first plan done."""
    before = set(sway_server.sessions)
    t = FakeTab(sway_server.port)
    deadline = time.monotonic() + 20
    while not set(sway_server.sessions) - before:
        assert time.monotonic() < deadline, "no session for the new tab"
        time.sleep(0.02)
    session = sway_server.sessions[(set(sway_server.sessions) - before).pop()]
    session.wait_idle(60)
    yield session
    t.close()


def _zmp_points(session) -> np.ndarray:
    return np.asarray(session.scene._nodes["zmp"].points, dtype=float)


# -- with the real planners ---------------------------------------------------------

def test_parameter_change_replans_and_moves_the_zmp_trace(tab):
    first = tab.plan
    assert first is not None and tab.last_error is None
    old_points = _zmp_points(tab)
    handle = tab.panel.param_handles["step_length"]
    longer = round(float(handle.value) + 0.01, 3)
    handle.value = longer
    plan = tab.wait_idle(60)
    assert plan is not first
    assert plan.params["step_length"] == pytest.approx(longer)
    new_points = _zmp_points(tab)
    # the trace on screen is the new plan's multi-body ZMP, and longer steps carry it further forward
    assert new_points[:, :, :2].reshape(-1, 2)[-1] == pytest.approx(np.asarray(plan.zmp)[-1], abs=1e-6)
    assert new_points[:, :, 0].max() > old_points[:, :, 0].max() + 0.01
    # footprints under /footprints follow the plan's footsteps
    feet = pv.footprints(plan)
    assert max(f.x for f in feet) > max(f.x for f in pv.footprints(first)) + 0.01


def test_the_sway_width_follows_the_step_period_until_it_is_set(tab):
    """A slower step swings the COG wider (the natural sway width at the new period), unless the user set it."""
    from gait_designer.planners.kurazume.sway_compensation import natural_sway_width

    width, period = tab.panel.param_handles["sway_width"], tab.panel.param_handles["step_period"]
    period.value = 1.2
    plan = tab.wait_idle(60)
    natural = natural_sway_width(com_height=plan.params["com_height"], step_period=1.2,
                                 double_support_ratio=plan.params["double_support_ratio"], tread=tab.robot.tread)
    assert plan.params["step_period"] == pytest.approx(1.2)
    assert float(width.value) == pytest.approx(natural, abs=0.002) and plan.params["sway_width"] == width.value
    width.value = 0.05                       # set by the user: it stays
    tab.wait_idle(60)
    period.value = 0.8
    plan = tab.wait_idle(60)
    assert plan.params["sway_width"] == pytest.approx(0.05) and float(width.value) == pytest.approx(0.05)


def test_the_newest_of_rapid_changes_wins(tab):
    handle = tab.panel.param_handles["step_length"]
    values = [0.02, 0.03, 0.05, 0.035, 0.045]
    seen: list[int] = []
    original = tab._on_result

    def spy(plan, final, seq):
        seen.append(seq)
        original(plan, final, seq)

    tab._on_result = spy
    try:
        for v in values:
            handle.value = v
            time.sleep(0.01)
        plan = tab.wait_idle(60)
    finally:
        tab._on_result = original
    assert plan.params["step_length"] == pytest.approx(values[-1])
    assert tab.scene.plan is plan
    # stale results are either never computed or discarded: what is shown never goes back in time
    assert tab.results >= 1 and seen == sorted(seen)


def test_a_failing_plan_keeps_the_last_good_one(tab):
    good = tab.plan
    handle = tab.panel.param_handles["step_length"]
    handle.value = 5.0                       # out of the parameter's range: the planner refuses it
    assert tab.wait_idle(60) is good
    assert tab.last_error and "step_length" in tab.last_error
    assert "Could not plan" in tab.panel.status.content
    assert tab.scene.plan is good
    shown = tab.results
    handle.value = 0.04
    plan = tab.wait_idle(60)           # the same values as a plan already made: it may be that very plan
    assert tab.results > shown and plan.params["step_length"] == pytest.approx(0.04)
    assert tab.last_error is None and "Could not plan" not in tab.panel.status.content


def test_two_sessions_stay_independent(sway_server, tab):
    other = FakeTab(sway_server.port)
    try:
        mine = tab
        theirs = [s for s in sway_server.wait_for_sessions(2) if s is not mine][-1]
        theirs.wait_idle(60)
        their_plan = theirs.plan
        their_value = theirs.panel.param_handles["step_length"].value
        mine.panel.param_handles["step_length"].value = 0.022
        mine.wait_idle(60)
        assert mine.plan.params["step_length"] == pytest.approx(0.022)
        assert theirs.panel.param_handles["step_length"].value == their_value
        assert theirs.plan is their_plan and theirs.scene is not mine.scene
        assert theirs.scene.plan is their_plan
    finally:
        other.close()


def test_switching_planner_rebuilds_the_sliders(tab):
    labels_before = {h.label for h in tab.panel.param_handles.values()}
    tab.panel.planner.value = "straight"
    plan = tab.wait_idle(90)
    assert plan.planner == "straight"
    spec = planners.get_planner("straight")
    assert {h.label for h in tab.panel.param_handles.values()} == {p.label for p in spec.params}
    assert {p.label for p in spec.params} != labels_before
    tab.panel.planner.value = "sway"
    tab.wait_idle(60)


def test_preset_round_trip_and_malformed_presets(sway_server, tab):
    tab.panel.param_handles["step_length"].value = 0.026
    tab.wait_idle(60)
    sent: list[tuple[str, bytes]] = []
    tab._send = lambda name, data, client: sent.append((name, data))   # capture the download
    data = tab.save_preset()
    assert sent and sent[0][1] == data and sent[0][0].endswith(".json")
    doc = json.loads(data)
    assert parse_preset(data).params["step_length"] == pytest.approx(0.026)
    tab.panel.param_handles["step_length"].value = 0.05
    tab.wait_idle(60)
    assert tab.load_preset("mine.json", data)
    plan = tab.wait_idle(60)
    assert plan.params["step_length"] == pytest.approx(0.026)
    assert tab.panel.param_handles["step_length"].value == pytest.approx(0.026)
    # malformed presets are refused with a message that says what is wrong; the plan stays
    kept = tab.plan
    bad = {
        "broken.json": (b"{not json", "not valid JSON"),
        "schema.json": (json.dumps({**doc, "schema": "gait-preset/0"}).encode(), "schema"),
        "unknown.json": (json.dumps({**doc, "params": {"no_such_param": 1}}).encode(), "no_such_param"),
        "range.json": (json.dumps({**doc, "params": {"step_length": 9.0}}).encode(), "out of range"),
        "huge.json": (b" " * (MAX_PRESET_BYTES + 1), "too large"),
    }
    for name, (content, words) in bad.items():
        assert not tab.load_preset(name, content)
        assert words in tab.last_error, (name, tab.last_error)
        assert "Preset not loaded" in tab.panel.preset_info.content
    assert tab.plan is kept


def test_export_replay_and_plan_downloads_are_generated(tab):
    sent: list[tuple[str, bytes]] = []
    tab._send = lambda name, data, client: sent.append((name, data))
    assert tab.export_table("csv", 25.0, True)
    name, data = sent[-1]
    assert name.endswith(".csv") and "/" not in name
    lines = data.decode().splitlines()
    assert lines[0].split(",")[0] == "time_s" and lines[0].split(",")[1:] == list(tab.robot.joint_names)
    assert len(lines) - 1 == pytest.approx(tab.plan.duration * 25.0, abs=2)      # one row per frame at the rate
    assert "Exported" in tab.panel.export_status.content
    assert not tab.export_table("no-such-format", 25.0, True)                     # refused with a note, no download
    assert len(sent) == 1 and "Not done" in tab.panel.export_status.content
    assert tab.download_plan()
    doc = json.loads(sent[-1][1])
    assert doc["schema"] == "gait-plan/1" and doc["params"]["step_length"] == tab.plan.params["step_length"]
    assert tab.download_replay()
    assert sent[-1][0].endswith(".html") and b"<html" in sent[-1][1][:2000].lower()


def test_builtin_presets_are_valid_and_reproduce_the_papers():
    files = preset_files()
    assert len(files) >= 7
    seen = set()
    for path in files:
        preset = parse_preset(path.read_bytes(), source=path.name)
        assert preset.robot in SHIPPED_ROBOTS, path.name
        assert preset.name and preset.description, path.name
        seen.add((preset.robot, preset.planner))
    assert {("hoap1", "sway"), ("hoap1", "straight"), ("mk3", "vip"), ("mk3", "final-states"),
            ("mk3", "double-support"), ("mk3", "multiphase"), ("mk5", "vip")} <= seen


# -- designer plumbing (any planner) -------------------------------------------------

def _tab_session(designer, count=1):
    tabs = [FakeTab(designer.port) for _ in range(count)]
    sessions = designer.wait_for_sessions(count)
    for s in sessions:
        s.wait_idle(30)
    return tabs, sessions


def test_robot_dropdown_offers_only_known_robots(toy_server, tmp_path):
    tabs, (session,) = _tab_session(toy_server)
    try:
        assert set(session.panel.robot.options) == set(toy_server.robot_choices) == set(SHIPPED_ROBOTS)
        robot = session.robot
        session.select_robot(str(tmp_path))              # a value no dropdown offers: ignored
        assert session.robot is robot and session.panel.robot.value == "mk3"
        session.panel.robot.value = "mk1"
        plan = session.wait_idle(30)
        assert session.robot.name == "mk1" and plan.robot == "mk1"
        joints = session.scene.urdf_joint_names
        assert tuple(joints) != () and set(joints) == set(session.robot.joint_names)
    finally:
        for t in tabs:
            t.close()


def test_a_robot_folder_from_the_command_line_is_offered(monkeypatch, tmp_path):
    import shutil

    _toy_planner.install(monkeypatch)
    folder = tmp_path / "student_bot"
    shutil.copytree(load_robot("mk3").folder, folder)
    toml = folder / "robot.toml"
    toml.write_text(toml.read_text().replace('name = "mk3"', 'name = "student"'))
    designer = start_server(robot=str(folder), planner="toy", port=0, processes=False)
    try:
        assert designer.default_robot == "student" and "student" in designer.robot_choices
        tabs, (session,) = _tab_session(designer)
        assert session.robot.name == "student" and session.plan.robot == "student"
        for t in tabs:
            t.close()
    finally:
        designer.stop()


def test_an_oversized_upload_is_dropped_before_it_is_buffered(toy_server):
    tab = FakeTab(toy_server.port)
    try:
        (session,) = toy_server.wait_for_sessions(1)
        states = upload_states(session.target)          # viser's upload buffers
        big = tab.start_upload("Load preset", "huge.json", MAX_PRESET_BYTES + 1, part_count=100)
        small = tab.start_upload("Load preset", "ok.json", 100)
        wait_until(lambda: small in states)          # messages are handled in order: the big one came first
        assert big not in states
    finally:
        tab.close()


def test_failure_notice_and_recovery_with_an_infeasible_plan(toy_server):
    tabs, (session,) = _tab_session(toy_server)
    try:
        good = session.plan
        session.panel.param_handles["fail"].value = 1
        assert session.wait_idle(30) is good
        assert "cannot stay in the sole" in session.last_error
        shown = session.results
        session.panel.param_handles["fail"].value = 0          # the good values again (their plan may be reused)
        assert session.wait_idle(30) is not None and session.results > shown and session.last_error is None
    finally:
        for t in tabs:
            t.close()


def test_pinning_overlays_the_pinned_plan(toy_server):
    tabs, (session,) = _tab_session(toy_server)
    try:
        session.pin_plan()
        pinned = session.pinned
        session.panel.param_handles["step_length"].value = 0.07
        plan = session.wait_idle(30)
        assert session.pinned is pinned and plan is not pinned
        assert session.scene._nodes["pin_zmp"].points.shape[0] == pinned.n - 1
        assert "pinned" in [s["label"].split()[0] for s in session.panel.plots.handles["zmp_x"].series[1:]]
        assert "| metric | current | pinned |" in session.panel.compare.content
        session.unpin_plan()
        assert not any(k.startswith("pin_") for k in session.scene._nodes)
    finally:
        for t in tabs:
            t.close()


def test_playback_moves_the_robot(toy_server):
    tabs, (session,) = _tab_session(toy_server)
    try:
        base = session.scene._base
        session.seek(1.0)
        start = np.array(base.position)
        session.toggle_play()
        assert session.panel.play.label == "Pause"
        time.sleep(0.6)
        session.toggle_play()
        assert session.panel.play.label == "Play"
        t = session.playback.time
        assert 1.0 < t < session.plan.duration
        i = pv.frame_index(session.plan.n, session.plan.dt, t)
        assert np.array(base.position) == pytest.approx(session.plan.base[i, :3], abs=1e-6)
        assert not np.allclose(np.array(base.position), start)
    finally:
        for t in tabs:
            t.close()


# -- the planning pool ------------------------------------------------------------

def _toy_request(robot, seq, log, **values):
    return PlanRequest(robot=robot, planner="toy", values=values, seq=seq, quick_first=False,
                       on_result=lambda plan, final, s: log.append((s, final, plan.params)),
                       on_error=lambda exc, s: log.append((s, "error", str(exc))))


def test_pool_keeps_one_pending_request_per_session(monkeypatch):
    _toy_planner.install(monkeypatch)
    robot = load_robot("mk3")
    pool = PlanningPool(1, patience=10.0)
    log: list = []
    try:
        pool.submit("a", _toy_request(robot, 1, log, delay=0.3))
        time.sleep(0.05)
        for seq in range(2, 8):
            pool.submit("a", _toy_request(robot, seq, log, delay=0.0, step_length=0.01 * seq))
        wait_until(pool.idle)
        # the running request finished (it is not iterative and short), the queued ones collapsed to the newest
        assert [entry[0] for entry in log] == [1, 7]
        assert log[-1][2]["step_length"] == pytest.approx(0.07)
    finally:
        pool.shutdown()


def test_pool_is_fair_between_sessions(monkeypatch):
    _toy_planner.install(monkeypatch)
    robot = load_robot("mk3")
    pool = PlanningPool(1, patience=10.0)
    log: list = []
    stop = threading.Event()

    def busy_tab():
        seq = 0
        while not stop.is_set():
            seq += 1
            pool.submit("busy", _toy_request(robot, seq, log, delay=0.05))
            time.sleep(0.005)

    spammer = threading.Thread(target=busy_tab)
    try:
        spammer.start()
        wait_until(lambda: len(log) >= 2)
        submitted_at = len(log)
        pool.submit("quiet", PlanRequest(robot=robot, planner="toy", values={"delay": 0.0}, seq=1, quick_first=False,
                                         on_result=lambda plan, final, s: log.append(("quiet", final, None))))
        wait_until(lambda: any(e[0] == "quiet" for e in log))
        # the quiet tab waits for at most the busy tab's running plan (and one already queued before it),
        # not for the busy tab's stream of newer requests
        quiet_at = next(i for i, e in enumerate(log) if e[0] == "quiet")
        assert quiet_at - submitted_at <= 2
    finally:
        stop.set()
        spammer.join()
        pool.shutdown()


def test_pool_cancels_a_superseded_long_plan(monkeypatch):
    _toy_planner.install(monkeypatch)
    robot = load_robot("mk3")
    pool = PlanningPool(1, patience=0.1)
    log: list = []
    try:
        pool.submit("a", _toy_request(robot, 1, log, delay=3.0))
        time.sleep(0.3)                      # longer than the patience: the running plan is cancelled
        pool.submit("a", _toy_request(robot, 2, log, delay=0.0))
        wait_until(pool.idle, timeout=20.0)
        assert [e[0] for e in log] == [2]            # the long plan never delivered a result
        assert pool.cancelled >= 1
    finally:
        pool.shutdown()


# -- pure functions -----------------------------------------------------------------

def test_a_diverged_plan_is_refused(monkeypatch):
    from gait_designer.app.plan_check import display_problem

    robot = load_robot("mk3")
    plan = _toy_planner.plan(robot, "toy", {})
    assert display_problem(plan, robot) == ""
    plan.zmp = plan.zmp * 1e12
    assert "diverged" in display_problem(plan, robot)
    plan.zmp = plan.zmp * np.nan
    assert "non-finite" in display_problem(plan, robot)


def test_support_polygon_margin_is_signed_distance():
    square = np.array([[0.0, 0.0], [0.1, 0.0], [0.1, 0.1], [0.0, 0.1]])
    pts = np.array([[0.05, 0.05], [0.02, 0.05], [0.15, 0.05], [0.13, 0.14]])
    d = pv.signed_distance(pts, square)
    assert d == pytest.approx([0.05, 0.02, -0.05, -np.hypot(0.03, 0.04)])
    feet = {"left": np.array([0.0, 0.05, 0.0, 0.0]), "right": np.array([0.1, -0.05, 0.0, 0.3])}
    hull = pv.support_polygon(feet, "double", 0.08, 0.05)
    corners = np.concatenate([pv.sole_corners(feet[s], 0.08, 0.05) for s in feet])
    assert np.all(pv.signed_distance(corners, hull) >= -1e-12)       # both soles inside the hull
    mid = 0.5 * (feet["left"][:2] + feet["right"][:2])
    assert pv.signed_distance(mid[None], hull)[0] > 0                # and the gap between them


def test_fast_urdf_poses_match_yourdfpy():
    import viser

    robot = load_robot("mk3")
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        from viser.extras import ViserUrdf

        urdf = load_urdf(robot.urdf_path)
        viewer = ViserUrdf(server, urdf, root_node_name="/robot")
        poser = UrdfPoser(viewer)
        rng = np.random.default_rng(1)
        q = rng.uniform(-0.5, 0.5, size=(3, len(poser.names)))
        wxyz, pos = poser.poses(q)
        for i in range(3):
            urdf.update_cfg(q[i])
            for k, (joint, _) in enumerate(poser._moving):
                t = urdf.get_transform(joint.child, joint.parent)
                assert pos[i, k] == pytest.approx(t[:3, 3], abs=1e-9)
                w = wxyz[i, k]
                x, y, z = w[1:]
                r = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w[0]), 2 * (x * z + y * w[0])],
                              [2 * (x * y + z * w[0]), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w[0])],
                              [2 * (x * z - y * w[0]), 2 * (y * z + x * w[0]), 1 - 2 * (x * x + y * y)]])
                assert r == pytest.approx(t[:3, :3], abs=1e-9)
    finally:
        server.stop()


def test_package_mesh_paths_resolve_beside_the_urdf(tmp_path):
    (tmp_path / "meshes").mkdir()
    mesh = tmp_path / "meshes" / "foot.stl"
    mesh.write_bytes(b"solid x\nendsolid x\n")
    assert resolve_mesh_path("package://my_robot/meshes/foot.stl", tmp_path) == str(mesh)
    assert resolve_mesh_path("meshes/foot.stl", tmp_path) == str(mesh)


def test_shared_mode_drives_one_session_from_every_tab(monkeypatch):
    _toy_planner.install(monkeypatch)
    designer = start_server(robot="mk3", planner="toy", port=0, shared=True, processes=False)
    try:
        (session,) = designer.sessions.values()
        assert session.shared
        session.wait_idle(30)
        tabs = [FakeTab(designer.port), FakeTab(designer.port)]
        seen: list = []
        uuid = tabs[1].wait_for_label("Step length")
        tabs[1].watchers.append(lambda msg, now: seen.append(msg) if msg.get("uuid") == uuid and
                                "value" in (msg.get("updates") or {}) else None)
        tabs[0].set_value("Step length", 0.058)
        wait_until(lambda: session.plan.params["step_length"] == pytest.approx(0.058)
                   and not session.context.pool.busy(0))
        assert len(designer.sessions) == 1                            # tabs do not get sessions of their own
        wait_until(lambda: any(m["updates"]["value"] == pytest.approx(0.058) for m in seen))   # the other tab follows
        for t in tabs:
            t.close()
    finally:
        designer.stop()


def test_share_addresses_name_this_machine():
    from gait_designer.app.server import share_addresses

    urls = share_addresses(8123)
    assert all(u.startswith("http://") and u.endswith(":8123") for u in urls)
    assert "http://0.0.0.0:8123" not in urls


def test_playback_clock_loops_or_stops_at_the_end():
    from gait_designer.app.playback import Playback

    pb = Playback(duration=2.0, playing=True, speed=0.5, loop=True)
    pb.advance(3.0)                              # 1.5 s of plan time
    assert pb.time == pytest.approx(1.5) and pb.playing
    pb.advance(2.0)                              # 1.0 s more: wraps to 0.5
    assert pb.time == pytest.approx(0.5)
    pb.loop = False
    pb.advance(10.0)
    assert pb.time == pytest.approx(2.0) and not pb.playing
    assert not pb.advance(1.0)                   # stopped: the clock stays


def test_help_pages_explain_the_papers_equations():
    from gait_designer.app.resources import help_topics

    pages = help_topics()
    assert len(pages) >= 5
    text = "\n".join(pages.values())
    for needle in ("Eq. 1", "Eqs. 7–8", "Eq. 17", "Eq. 18", "Eq. 21", "Eqs. 29–33", "Eqs. 34–40", "σ", "ΔH"):
        assert needle in text, needle


def test_a_child_process_plans_the_same_walk_and_returns_its_errors():
    from gait_designer.app.plan_process import PlannerProcess
    from gait_designer.planners import plan as plan_here
    from gait_designer.planners.errors import ParamError

    robot = load_robot("mk3")
    child = PlannerProcess()
    try:
        values = {"n_steps": 4, "iterations": 3}
        progress: list = []
        there = child.plan(robot, "sway", values, on_progress=progress.append)
        here = plan_here(robot, "sway", values)
        assert np.allclose(there.zmp, here.zmp) and np.allclose(there.q, here.q)
        assert there.params == here.params and progress and progress[-1].fraction <= 1.0
        with pytest.raises(ParamError, match="step_length"):
            child.plan(robot, "sway", {"step_length": 3.0})
        assert child.alive()
    finally:
        child.stop()
    assert not child.alive()


def test_export_that_breaks_a_servo_limit_lists_the_violations_and_sends_nothing(tab):
    import dataclasses

    sent: list[tuple[str, bytes]] = []
    tab._send = lambda name, data, client: sent.append((name, data))
    plan = tab.plan
    knee = tab.robot.column(tab.robot.legs["left"].knee)
    q = plan.q.copy()
    q[:, knee] = tab.robot.upper_limits[knee] + 0.3                              # beyond the servo's range
    tab.plan = dataclasses.replace(plan, q=q)
    try:
        assert not tab.export_table("csv", 25.0, False)
    finally:
        tab.plan = plan
    status = tab.panel.export_status.content
    assert sent == [] and "Not done" in status
    assert "violation(s) of servo limits" in status and tab.robot.legs["left"].knee in status


# -- the physics check ------------------------------------------------------------------

def _scene_names(session) -> set[str]:
    return set(session.target.scene._handle_from_node_name)      # viser's own registry of the tab's scene nodes


def _series_labels(session, key="zmp_x") -> list[str]:
    return [s["label"] for s in session.panel.plots.handles[key].series]


def test_simulate_shows_the_verdict_the_simulated_robot_and_its_cop(sway_server, tab):
    assert "Not simulated yet" in tab.panel.sim_status.content
    assert "not simulated yet" in tab.panel.export_sim.content
    assert tab.panel.export_compensation.value is True
    tab.simulate()
    check = tab.wait_simulation(90)
    assert check is not None, tab.sim.last_error
    verdict = check.verdict_text()
    assert verdict == "walks in simulation" or verdict.startswith("falls at")
    assert verdict in tab.panel.sim_status.content and verdict in tab.panel.export_sim.content
    assert check.rate_hz == pytest.approx(50.0) and check.compensation is True
    assert {"/sim/robot", "/sim/cop"} <= _scene_names(tab)
    segments = np.asarray(tab.sim.scene._cop.points)
    assert len(segments) > 50 and np.allclose(segments[:, :, 2], segments[0, 0, 2])   # a floor polyline
    for key in ("zmp_x", "zmp_y"):
        assert "COP (simulated)" in _series_labels(tab, key)
    # the simulated robot plays at the playback time, from the simulation's measured waist pose
    result = check.result
    tab.seek(2.0)
    i = int(np.searchsorted(result.t, 2.0 - 1e-9))
    assert np.array(tab.sim.scene._frame.position) == pytest.approx(result.base[i, :3], abs=1e-6)
    # a new plan clears the check: it belonged to the plan it simulated
    tab.panel.param_handles["step_length"].value = round(float(tab.plan.params["step_length"]) + 0.004, 3)
    tab.wait_idle(60)
    assert tab.sim.check is None and not {"/sim/robot", "/sim/cop"} & _scene_names(tab)
    assert "COP (simulated)" not in _series_labels(tab)
    assert "Not simulated yet" in tab.panel.sim_status.content


def test_the_newest_simulation_wins_and_a_stale_one_is_dropped(sway_server, tab):
    shown: list[float] = []
    original = tab.sim._on_result

    def spy(check, seq):
        original(check, seq)
        if tab.sim.check is check:
            shown.append(check.rate_hz)

    tab.sim._on_result = spy
    try:
        tab.simulate()                                        # 50 Hz, then the Export tab's settings change
        tab.panel.export_rate.value = 25.0                    # → a check at 25 Hz replaces it
        check = tab.wait_simulation(90)
        assert check is not None and check.rate_hz == pytest.approx(25.0)
        wait_until(lambda: not sway_server.simulator.busy(tab.key), 60)
        assert shown == [25.0] and tab.sim.check is check
        assert "25 Hz" in tab.panel.sim_status.content
        # the compensation checkbox re-checks the table without it
        tab.panel.export_compensation.value = False
        check = tab.wait_simulation(90)
        assert check.compensation is False and check.verdict_text() in tab.panel.export_sim.content
        # a result of an older request never reaches the screen
        original(object(), tab.sim.seq - 1)
        assert tab.sim.check is check
        # a new plan while a check runs: its result is dropped
        tab.simulate()
        tab.panel.param_handles["step_length"].value = round(float(tab.plan.params["step_length"]) + 0.002, 3)
        tab.wait_idle(60)
        wait_until(lambda: not sway_server.simulator.busy(tab.key), 60)
        assert tab.sim.check is None and "/sim/robot" not in _scene_names(tab)
    finally:
        tab.sim._on_result = original
        tab.panel.export_rate.value = 50.0
        tab.panel.export_compensation.value = True
        tab.wait_simulation(90)


def test_simulation_pool_keeps_the_newest_request_per_tab():
    from gait_designer.app.sim_jobs import SimRequest, SimulationPool

    release = threading.Event()
    started: list[float] = []

    def check(robot, plan, *, rate_hz, compensation):
        started.append(rate_hz)
        if len(started) == 1:
            release.wait(10)
        return (rate_hz, compensation)

    pool = SimulationPool(check_fn=check)
    got: list = []
    robot = load_robot("mk3")

    def request(rate, seq):
        return SimRequest(robot=robot, plan=None, rate_hz=rate, seq=seq, on_result=lambda c, s: got.append((s, c)))

    try:
        pool.submit("a", request(10.0, 1))
        wait_until(lambda: started == [10.0])
        for seq, rate in ((2, 20.0), (3, 30.0), (4, 40.0)):       # while 1 runs: each replaces the pending one
            pool.submit("a", request(rate, seq))
        pool.submit("b", request(99.0, 1))
        release.set()
        wait_until(lambda: not pool.busy("a") and not pool.busy("b"))
        assert started == [10.0, 40.0, 99.0] or started == [10.0, 99.0, 40.0]
        assert sorted(got, key=lambda x: x[1][0]) == [(4, (40.0, True)), (1, (99.0, True))]   # 1 of "a" was stale
        pool.submit("a", request(50.0, 5))
        pool.forget("a")                                             # a new plan: nothing more for "a"
        time.sleep(0.1)
        assert all(s != 5 for s, _ in got)
    finally:
        release.set()
        pool.shutdown()


def test_a_child_process_runs_the_physics_check():
    from gait_designer.app.plan_process import PlannerProcess
    from gait_designer.planners import plan as plan_here

    robot = load_robot("mk3")
    p = plan_here(robot, "sway", {"n_steps": 2})
    child = PlannerProcess()
    try:
        check = child.simulate(robot, p, rate_hz=50.0, compensation=True)
        assert check.rate_hz == pytest.approx(50.0) and check.compensation
        assert check.result.q.shape[1] == robot.dof and check.verdict_text()
    finally:
        child.close()
    with pytest.raises(Exception, match="closed"):
        child.simulate(robot, p)


def test_the_export_follows_the_compensation_checkbox(tab):
    sent: list[tuple[str, bytes]] = []
    tab._send = lambda name, data, client: sent.append((name, data))
    try:
        for on in (True, False):
            tab.panel.export_compensation.value = on
            rate, compensation = tab.panel.export_settings()
            assert compensation is on
            assert tab.export_table("json", rate, True, compensation=compensation)
    finally:
        tab.panel.export_compensation.value = True
        tab.wait_simulation(90)
    with_ff, without = (json.loads(data) for _, data in sent)
    assert not np.allclose(np.asarray(with_ff["frames"]), np.asarray(without["frames"]))


def test_pool_answers_a_request_another_tab_made_from_the_shared_plans(monkeypatch):
    """A class moves the same slider to the same value: the second tab's request is answered from the plan the
    first one made, at once, and a different value is planned."""
    _toy_planner.install(monkeypatch)
    robot = load_robot("mk3")
    pool = PlanningPool(1, patience=10.0, shared_plans=4)
    log: list = []
    try:
        pool.submit("a", _toy_request(robot, 1, log, delay=0.2, step_length=0.03))
        wait_until(pool.idle)
        t0 = time.monotonic()
        pool.submit("b", _toy_request(robot, 1, log, delay=0.2, step_length=0.03))
        assert time.monotonic() - t0 < 0.1 and len(log) == 2 and log[1][1] is True
        assert log[1][2] == log[0][2] and pool.shared.hits == 1
        pool.submit("b", _toy_request(robot, 2, log, delay=0.0, step_length=0.04))
        wait_until(pool.idle)
        assert len(log) == 3 and log[2][2]["step_length"] == pytest.approx(0.04) and pool.shared.hits == 1
        other = load_robot("mk4")                                   # another robot is another plan
        pool.submit("c", _toy_request(other, 1, log, delay=0.0, step_length=0.03))
        wait_until(pool.idle)
        assert pool.shared.hits == 1 and len(pool.shared) == 3
    finally:
        pool.shutdown()


def test_shared_plans_keep_the_most_recently_used():
    from gait_designer.app.plan_cache import PlanCache

    robot = load_robot("mk3")
    cache = PlanCache(2)
    plans = [_toy_planner.plan(robot, "toy", {"step_length": 0.01 * k}) for k in range(3)]
    for k in range(2):
        cache.keep(robot, "toy", {"step_length": 0.01 * k}, plans[k])
    assert cache.plan(robot, "toy", {"step_length": 0.0}) is plans[0]        # 0 is now the most recent
    cache.keep(robot, "toy", {"step_length": 0.02}, plans[2])
    assert cache.plan(robot, "toy", {"step_length": 0.01}) is None
    assert cache.plan(robot, "toy", {"step_length": 0.0}) is plans[0]
    assert PlanCache(0).plan(robot, "toy", {}) is None
