"""A session's robot: choosing one from the Robot list, adding one by upload, editing an uploaded one's robot.toml,
and finding its defaults by planning in the background on its first use.

The functions take the session (``app.session.Session``) and run its robot switch under its lock; the
uploaded robots of a tab live in its :class:`app.tab_robots.TabRobots` (removed when the tab closes).
"""
from __future__ import annotations

from typing import Any

from gait_designer.app import param_values as pvals
from gait_designer.app.errors import describe_error
from gait_designer.app.robot_upload import UploadError
from gait_designer.app.scene import PlanScene
from gait_designer.app.worker import PlanRequest
from gait_designer.planners.common.default_search import accept_provisional
from gait_designer.robots import Robot
from gait_designer.robots.errors import RobotError


def robot_labels(s: Any) -> tuple[str, ...]:
    """The Robot list of session ``s``: the server's robots, then the tab's uploads."""
    return (*s.context.robots.labels, *s.tab_robots.labels)


def select_robot(s: Any, label: str, *, replan: bool = True) -> None:
    """Switch ``s`` to the robot listed as ``label`` (only listed robots can be chosen)."""
    with s._lock:
        if label not in s.context.robots and label not in s.tab_robots:
            s.panel.show_robot(s.robot_label)
            return
        if label == s.robot_label:
            return
        try:
            robot = s.tab_robots.robot(label) or s.context.robots.load(label)
        except RobotError as exc:
            s.notify("Robot not loaded", describe_error(exc))
            s.panel.show_robot(s.robot_label)
            return
        switch_robot(s, label, robot)
    if replan:
        s.request_plan()


def switch_robot(s: Any, label: str, robot: Robot) -> None:
    """Show ``robot`` (listed as ``label``) in ``s``: scene, sliders (this robot's ranges), summary (under the lock)."""
    values = pvals.follow_robot(s.spec, s.panel.param_values(), s.robot, robot, provisional=True)
    resized = s.spec.params_for(robot) != s.spec.params_for(s.robot)
    s.scene.remove()
    s.sim.clear(robot=robot)
    s.robot, s.robot_label = robot, label
    s.sequencer.start_over()
    s.scene = PlanScene(s.target, robot)
    s.scene.set_visible(**s._visible)
    s.plan = None
    if resized:     # another size: the sliders get this robot's ranges (planners.common.params.params_for)
        s.panel.show_params(s.spec.params_for(robot), values)
    else:
        s.panel.show_param_values(values)
    s.panel.show_robot(label, robot)
    s.panel.robot_files.show(s.tab_robots.entry(label))
    s.panel.show_summary(s._summary())
    s.explore.show_planner()
    s.find_defaults()
    s._camera_pending = True
    s._frame_camera()


def add_robot(s: Any, filename: str, content: bytes, client: Any) -> str | None:
    """Unpack, load and show an uploaded robot; its label, or None (a notification says why) when refused."""
    try:
        label = s.tab_robots.add(filename, content)
    except UploadError as exc:
        _refused(s, "Robot not added", exc, client)
        return None
    with s._lock:
        s.panel.show_robot_options(robot_labels(s))
    select_robot(s, label)
    return label


def apply_robot_toml(s: Any, text: str, client: Any) -> bool:
    """Reload the uploaded robot on screen with an edited robot.toml; False (and a notification) when refused."""
    with s._lock:
        label = s.robot_label
        try:
            robot = s.tab_robots.edit(label, text)
        except UploadError as exc:
            _refused(s, "robot.toml not applied", exc, client)
            return False
        switch_robot(s, label, robot)
    s.request_plan()
    return True


def _refused(s: Any, title: str, exc: Exception, client: Any) -> None:
    """Say why in a notification (and in ``s.last_error``); the tab keeps its robot."""
    s.last_error = str(exc)
    s.notify(title, str(exc), client=client, auto_close=20.0)


def download_robot_toml(s: Any, client: Any) -> None:
    """Send the uploaded robot's robot.toml to the tab."""
    entry = s.tab_robots.entry(s.robot_label)
    if entry is not None:
        s._send("robot.toml", entry.toml_text.encode("utf-8"), client)


def find_defaults(s: Any) -> None:
    """A robot's first use here: the defaults a search finds by planning show as the paper's setting at once (its
    first candidate) and the search starts in the background (the planning pool's background lane, on another
    worker than the first plan); the first plan may settle it sooner (:func:`first_plan_seen`).  When the search
    is done, the sliders the user has not moved since take the found values (:func:`_defaults_found`)."""
    pending = pvals.searching(s.spec, s.robot)
    s.defaults_pending = s.defaults_search = None
    if not pending:
        return
    provisional = pvals.defaults(s.spec, s.robot, provisional=True)
    robot, planner = s.robot, s.planner_name
    s.defaults_pending = (robot, planner, provisional)
    shown = {k: provisional[k] for k in pending}
    token = s.defaults_search = object()      # a newer search, or one called off, makes this one's result stale

    def found(result: Any, final: bool, seq: int) -> None:
        if final and s.defaults_search is token:
            _defaults_found(s, robot, planner, shown, result)

    s.context.pool.submit_background((s.key, "defaults"), PlanRequest(
        robot=robot, planner=planner, values={}, on_result=found, quick_first=False, stream=False))


def first_plan_seen(s: Any, plan: Any) -> None:
    """The first finished plan after :func:`find_defaults` (None: it failed): when it is the plan of the provisional
    defaults and it is clean, those are the robot's defaults — the search would accept that very candidate first —
    and the search is called off."""
    robot, planner, provisional = s.defaults_pending
    if plan is not None and robot is s.robot and planner == s.planner_name and \
            all(plan.params.get(k) == v for k, v in provisional.items()) and accept_provisional(planner, robot, plan):
        s.defaults_search = None
        s.context.pool.forget((s.key, "defaults"))
    s.defaults_pending = None


def _defaults_found(s: Any, robot: Robot, planner: str, shown: dict, plan: Any) -> None:
    """The search is done: the sliders not moved since take its values; its plan is shown when it is the plan of
    the sliders' values (nothing else moved), else the walk is planned again."""
    with s._lock:
        if s.closed or robot is not s.robot or planner != s.planner_name:
            return
        current = s.panel.param_values()
        update = {k: plan.params[k] for k, v in shown.items() if current.get(k) == v and plan.params[k] != v}
        if not update:
            return
        s.panel.show_param_values(update)
        seq = s.sequencer.next() if s.panel.param_values() == dict(plan.params) else None
    words = ", ".join(f"{k} = {v:g}" if isinstance(v, float) else f"{k} = {v}" for k, v in update.items())
    s.notify("Defaults found for this robot", f"{words} (at the paper's setting its walk leaves the soles or "
             "cannot be planned)", color="blue")
    if seq is None:
        s.request_plan()
    else:
        s._on_result(plan, True, seq)         # the search's accepted plan is the plan of these values
