"""One designer session: the state of one browser tab (or, with ``--shared``, of every tab at once).

Each browser tab gets its own session, built on ``client.gui`` /
``client.scene`` when it connects; with ``--shared`` one session lives on
``server.gui`` / ``server.scene`` and every browser shows and drives it.

A session owns a robot, a planner and its parameter values (held by the
panel's inputs), the plan on screen, a pinned plan and the playback clock.
Its views are the panel (:mod:`app.panel`), the 3D scene (:mod:`app.scene`),
the physics check (:mod:`app.sim_control`: the Simulate button, the
simulated robot, its verdict) and the notifications (:mod:`app.notices`): the session tells them what to
show, the panel tells the session what the user asks for
(:class:`app.panel.PanelIntents`).  What it needs from the server comes in
one :class:`app.context.SessionContext`.

Every change re-plans in the background (:mod:`app.worker`), numbered by a
:class:`app.sequencer.PlanSequencer`: the newest request wins, a first
analytic result shows at once and iterative planners stream their progress;
a result is drawn only if it is not older than the one on screen.  A plan
that fails — bad parameters, an infeasible walk, any exception, non-finite
numbers — leaves the last good plan on screen and says why in the panel and
in a notification.  Scene and panel updates of a session all run under one
lock.
"""
from __future__ import annotations

import threading
import time
from collections.abc import Callable

import viser

from gait_designer import planners
from gait_designer.app import camera, downloads, session_robots
from gait_designer.app import param_values as pvals
from gait_designer.app import presets as preset_io
from gait_designer.app.context import SessionContext
from gait_designer.app.errors import describe_error
from gait_designer.app.explore_control import ExploreControl, ExploreHost
from gait_designer.app.explore_view import ExploreView
from gait_designer.app.notices import Notices
from gait_designer.app.panel import Panel, PanelIntents
from gait_designer.app.plan_check import display_problem
from gait_designer.app.playback import Playback
from gait_designer.app.robot_upload import MAX_UPLOAD_BYTES
from gait_designer.app.scene import PlanScene
from gait_designer.app.sequencer import PlanSequencer
from gait_designer.app.sim_control import SimControl
from gait_designer.app.tab_robots import TabRobots
from gait_designer.app.viser_internals import component_uuid, limit_uploads
from gait_designer.app.worker import PlanRequest
from gait_designer.planners import GaitPlan, Progress
from gait_designer.planners.common.presets import MAX_PRESET_BYTES, Preset
from gait_designer.planners.errors import PlannerError
from gait_designer.robots import Robot

#: seconds between time-slider updates and plot-marker updates while playing
SLIDER_INTERVAL = 0.1
MARKER_INTERVAL = 0.25

Client = viser.ClientHandle | None


class Session:
    """The state and behaviour of one designer view; ``target`` is a ``viser.ClientHandle`` or ``viser.ViserServer``."""

    def __init__(self, context: SessionContext, target: viser.ClientHandle | viser.ViserServer, *, key: int,
                 robot_label: str, planner: str):
        self.context = context
        self.target = target
        self.key = key
        self.shared = isinstance(target, viser.ViserServer)
        self._lock = threading.RLock()
        self.closed = False
        self._asked: dict[str, object] = {}      # the values of the last plan asked for (defaults that follow)
        self.robot_label = robot_label
        self.robot: Robot = context.robots.load(robot_label)
        self.planner_name = planner
        self.spec = planners.get_planner(planner)
        self.plan: GaitPlan | None = None
        self.pinned: GaitPlan | None = None
        self.last_error: str | None = None
        self.results = 0
        self.sequencer = PlanSequencer(self._lock)
        self.playback = Playback()
        self.notices = Notices(self._clients)
        self._visible = {"robot": True, "markers": True}
        self._last_slider = 0.0
        self._last_marker = 0.0
        self._camera_pending = True
        self.tab_robots = TabRobots(lambda: context.robots.labels)
        self.defaults_pending: tuple | None = None    # a first use's provisional defaults (app.session_robots)
        self.defaults_search: object | None = None    # the token of the search running for them
        caps = limit_uploads(target, MAX_PRESET_BYTES) if not self.shared else None
        with self._lock:
            self.scene = PlanScene(target, self.robot)
            self.panel = Panel(target.gui, robot_labels=context.robots.labels, robot_label=robot_label,
                               planners=context.planners, planner=planner, help_topics=context.help_topics,
                               presets=list(context.presets), robot=self.robot)
            self.panel.show_params(self.spec.params_for(self.robot),
                                   pvals.defaults(self.spec, self.robot, provisional=True))
            self.panel.show_summary(self._summary())
            self.sim = SimControl(self._lock, target, self.robot, self.panel, context.simulator, key, self._gone,
                                  lambda: self.playback.time)
            self.panel.connect(self._intents())
            with self.panel.explore_tab:
                view = ExploreView(target.gui, shared=context.board is not None)
            self.explore = ExploreControl(self._lock, view, self._explore_host(), context.pool, key, context.board)
            self.explore.show_planner()
            self.find_defaults()
            if caps is not None:
                caps[component_uuid(self.panel.robot_files.upload)] = MAX_UPLOAD_BYTES
            self._frame_camera()
        context.ticker.add(key, self.tick)
        self.request_plan()

    def _intents(self) -> PanelIntents:
        """This session's handlers of what the user asks for in the panel."""
        return PanelIntents(
            select_robot=self.select_robot, select_planner=self.select_planner, param_changed=self.param_changed,
            reset_params=self.reset_params, toggle_play=self.toggle_play, seek=self.seek, set_speed=self.set_speed,
            set_loop=self.set_loop, show_robot=lambda on: self.set_view(robot=on),
            show_markers=lambda on: self.set_view(markers=on), pin=self.pin_plan, unpin=self.unpin_plan,
            preview_preset=self.preview_builtin_preset,
            apply_preset=lambda name, client: self.apply_builtin_preset(name, client=client),
            save_preset=lambda client: self.save_preset(client=client),
            load_preset=lambda name, content, client: self.load_preset(name, content, client=client),
            export=lambda fmt, rate, allow, comp, client: self.export_table(fmt, rate, allow, compensation=comp,
                                                                            client=client),
            simulate=lambda client: self.simulate(), export_settings_changed=self.simulate,
            download_replay=lambda client: self.download_replay(client=client),
            download_plan=lambda client: self.download_plan(client=client),
            add_robot=lambda name, content, client: session_robots.add_robot(self, name, content, client),
            apply_robot_toml=lambda text, client: session_robots.apply_robot_toml(self, text, client),
            download_robot_toml=lambda client: session_robots.download_robot_toml(self, client))

    def _explore_host(self) -> ExploreHost:
        return ExploreHost(robot_label=lambda: self.robot_label, robot=lambda: self.robot, planner=lambda: self.spec,
                           values=self.panel.param_values, load=self.load_design,
                           notify=lambda title, body: self.notify(title, body, color="yellow"),
                           label_for=self.context.robots.label_for)

    # -- internals -----------------------------------------------------------
    def _summary(self) -> str:
        r = self.robot
        return (f"**{self.spec.name}** — {self.spec.summary}  \n"
                f"Robot **{r.name}**: {r.dof} joints, {r.mass:.2f} kg, sole {1000 * r.sole_length:.0f} × "
                f"{1000 * r.sole_width:.0f} mm.")

    def _gone(self) -> bool:
        """Whether this session's tab has disconnected (its close() may not have run yet)."""
        if self.closed:
            return True
        if not self.shared and not self.context.connected(self.key):
            self.closed = True
        return self.closed

    def _clients(self) -> list[viser.ClientHandle]:
        """The browser tabs that show this session."""
        if isinstance(self.target, viser.ViserServer):
            return list(self.target.get_clients().values())
        return [self.target]

    def notify(self, title: str, body: str, *, color: str = "red", client: Client = None,
               auto_close: float | None = 8.0) -> None:
        """A notification in the asking browser, or in every browser of this session."""
        self.notices.note(title, body, color=color, client=client, auto_close=auto_close)

    def _send(self, filename: str, data: bytes, client: Client) -> None:
        """Download generated bytes to the asking browser (or, without one, to this session's browsers)."""
        (client or self.target).send_file_download(filename, data, save_immediately=True)

    # -- planning ------------------------------------------------------------
    def request_plan(self) -> int:
        """Ask for a plan with the panel's current values; returns its sequence number."""
        with self._lock:
            if self.closed:
                return self.sequencer.seq
            seq = self.sequencer.next()
            self._asked = self.panel.param_values()
            request = PlanRequest(robot=self.robot, planner=self.planner_name, values=self._asked,
                                  seq=seq, on_result=self._on_result, on_progress=self._on_progress,
                                  on_error=self._on_error)
            self.panel.show_planning(first=self.plan is None)
        self.context.pool.submit(self.key, request)
        return seq

    def _on_result(self, plan: GaitPlan, final: bool, seq: int) -> None:
        with self._lock:
            if self._gone() or not self.sequencer.wants(seq):
                return
            problem = display_problem(plan, self.robot)
            if problem:
                self._fail(seq, problem)
                return
            if plan is not self.plan:
                self.sim.clear()          # the check belonged to the plan it simulated
            self.plan = plan
            self.playback.set_duration(plan.duration)
            self.scene.show_plan(plan, pinned=self.pinned)
            newest = self.sequencer.shown(seq, final)
            self.panel.show_plan(plan, self.robot, pinned=self.pinned, time=self.playback.time, final=final,
                                 newest=newest)
            if final and newest:
                self.last_error = None
                self.notices.clear_failure()
            if self._camera_pending:
                self._camera_pending = False
                self._frame_camera(plan)
            self.results += 1
            if final and self.defaults_pending is not None:
                session_robots.first_plan_seen(self, plan)

    def _on_progress(self, progress: Progress, seq: int) -> None:
        if not self.sequencer.progress_due(seq):
            return
        with self._lock:
            if self._gone() or not self.sequencer.is_newest(seq):
                return
            self.panel.show_progress(progress)

    def _on_error(self, exc: BaseException, seq: int) -> None:
        self._fail(seq, describe_error(exc))

    def _fail(self, seq: int, message: str) -> None:
        with self._lock:
            if self._gone():
                self.sequencer.wake()
                return
            if not self.sequencer.failed(seq):
                return          # a newer request is on its way
            self.last_error = message
            self.panel.show_failure(message, kept=self.plan is not None)
            self.notices.failure(message)
            if self.defaults_pending is not None:         # the paper's setting does not plan here: search
                session_robots.first_plan_seen(self, None)

    def wait_idle(self, timeout: float = 30.0) -> GaitPlan | None:
        """Block until the newest request has finished (plan shown or failure reported); returns the plan on screen."""
        with self._lock:
            self.sequencer.wait_idle(timeout)
            return self.plan

    # -- edits from the panel ------------------------------------------------
    def param_changed(self, name: str) -> None:
        with self._lock:         # a default that follows this parameter (sway width ← step period) moves with it
            moved = pvals.follow_params(self.spec, self.robot, self._asked, self.panel.param_values(), name)
            if moved:
                self.panel.show_param_values(moved)
        self.request_plan()

    def reset_params(self) -> None:
        with self._lock:
            self.panel.show_param_values(pvals.defaults(self.spec, self.robot, provisional=True))
            self.find_defaults()
        self.request_plan()

    def select_planner(self, name: str, *, replan: bool = True, values: dict | None = None) -> None:
        """Switch to planner ``name``, keeping the values of parameters with the same name (or taking ``values``)."""
        with self._lock:
            if name not in self.context.planners:
                self.panel.show_planner(self.planner_name)
                return
            try:
                spec = planners.get_planner(name)
            except PlannerError as exc:
                self.notify("Planner not available", str(exc))
                self.panel.show_planner(self.planner_name)
                return
            own = None if values is not None else pvals.defaults(self.spec, self.robot, provisional=True)
            new = pvals.carried_over(spec, self.robot, values if values is not None else self.panel.param_values(),
                                     provisional=True, source_defaults=own)
            self.spec, self.planner_name = spec, name
            self.sequencer.start_over()
            self.panel.show_planner(name)
            self.panel.show_params(spec.params_for(self.robot), new)
            self.panel.show_summary(self._summary())
            self.explore.show_planner()
            self.find_defaults()
        if replan:
            self.request_plan()

    def select_robot(self, label: str, *, replan: bool = True) -> None:
        """Switch to the robot listed as ``label`` (:func:`app.session_robots.select_robot`)."""
        session_robots.select_robot(self, label, replan=replan)

    # -- playback ------------------------------------------------------------
    def toggle_play(self) -> None:
        with self._lock:
            pb = self.playback
            if not pb.playing and pb.duration > 0 and pb.time >= pb.duration - 1e-9:
                pb.time = 0.0
            pb.playing = not pb.playing and pb.duration > 0
            self.panel.show_play_state(pb.playing)

    def seek(self, t: float) -> None:
        with self._lock:
            self.playback.seek(t)
            self._pose(self.playback.time)
            self.panel.show_time(self.playback.time, slider=False)

    def _pose(self, t: float) -> None:
        """The planned and the simulated robot at playback time ``t`` [s], applied together."""
        with self.target.atomic():
            self.scene.set_time(t)
            self.sim.set_time(t)

    def set_view(self, *, robot: bool | None = None, markers: bool | None = None) -> None:
        """Show or hide the robot and the current-time markers."""
        with self._lock:
            for name, on in (("robot", robot), ("markers", markers)):
                if on is not None:
                    self._visible[name] = bool(on)
            self.scene.set_visible(robot=robot, markers=markers)

    def set_speed(self, speed: float) -> None:
        with self._lock:
            self.playback.speed = max(0.01, float(speed))

    def set_loop(self, loop: bool) -> None:
        with self._lock:
            self.playback.loop = bool(loop)

    def tick(self, wall_dt: float) -> None:
        """Advance playback by ``wall_dt`` wall-clock seconds (called by the shared ticker)."""
        if not self.playback.playing:
            return
        with self._lock:
            if self._gone() or self.plan is None or not self.playback.advance(wall_dt):
                return
            t = self.playback.time
            self._pose(t)
            now = time.monotonic()
            stopped = not self.playback.playing
            if now - self._last_slider >= SLIDER_INTERVAL or stopped:
                self._last_slider = now
                self.panel.show_time(t, marker=False)
            if now - self._last_marker >= MARKER_INTERVAL or stopped:
                self._last_marker = now
                self.panel.show_time(t, slider=False)
            if stopped:
                self.panel.show_play_state(False)

    # -- compare ---------------------------------------------------------------
    def pin_plan(self) -> None:
        with self._lock:
            if self.plan is None:
                self.notify("Nothing to pin", "Wait for a plan first.", color="yellow")
                return
            self._show_pinned(self.plan)

    def unpin_plan(self) -> None:
        with self._lock:
            self._show_pinned(None)

    def _show_pinned(self, pinned: GaitPlan | None) -> None:
        self.pinned = pinned
        self.scene.set_pinned(pinned)
        self.panel.show_pinned(self.plan, pinned, self.playback.time)

    # -- presets ---------------------------------------------------------------
    def current_preset(self) -> Preset:
        """The robot, planner and parameter values shown, as a preset."""
        with self._lock:
            return Preset(robot=self.robot.name, planner=self.planner_name, params=self.panel.param_values(),
                          name=f"{self.robot.name} {self.planner_name}")

    def save_preset(self, *, client: Client = None) -> bytes:
        """Download the current settings as a ``gait-preset/1`` file; returns its bytes."""
        filename, data = preset_io.preset_file(self.current_preset())
        self._send(filename, data, client)
        return data

    def load_preset(self, filename: str, content: bytes, *, client: Client = None) -> bool:
        """Apply an uploaded preset (parsed in memory); a clear notification when it is refused."""
        try:
            preset = preset_io.read_upload(filename, content, self.context.planners)
        except PlannerError as exc:
            with self._lock:
                self.last_error = str(exc)
                self.panel.show_preset_info(f"**Preset not loaded:** {exc}")
            self.notify("Preset not loaded", str(exc), client=client, auto_close=15.0)
            return False
        self.apply_preset(preset, client=client)
        return True

    def apply_builtin_preset(self, name: str, *, client: Client = None) -> None:
        preset = self.context.presets.get(name)
        if preset is not None:
            self.apply_preset(preset, client=client)

    def preview_builtin_preset(self, name: str) -> None:
        """Describe the built-in preset chosen in the panel (before it is applied)."""
        with self._lock:
            self.panel.show_preset_info(preset_io.describe(self.context.presets.get(name)))

    def apply_preset(self, preset: Preset, *, client: Client = None) -> None:
        """Switch to the preset's robot (when offered here) and planner, and show its parameter values."""
        with self._lock:
            label = self.context.robots.label_for(preset.robot)
            note = " ".join(preset.notes)         # e.g. a parameter under its older name, read as the current one
            if label is None:
                note += f" Robot '{preset.robot}' is not offered here; the parameters went to {self.robot.name}."
            elif label != self.robot_label:
                self.select_robot(label, replan=False)
            note = note.strip()
            values = pvals.completed(planners.get_planner(preset.planner), self.robot, preset.params)
            if preset.planner != self.planner_name:
                self.select_planner(preset.planner, replan=False, values=values)
            else:
                self.panel.show_param_values(values)
            title = preset.name or f"{preset.robot} {preset.planner}"
            self.panel.show_preset_info(f"Loaded **{title}**." + (f"  \n**Note:** {note}" if note else ""))
        if note:
            self.notify("Preset loaded with a change", note, color="yellow", client=client)
        self.request_plan()

    def find_defaults(self) -> None:
        """This robot's planning-found defaults, without waiting (:func:`app.session_robots.find_defaults`)."""
        session_robots.find_defaults(self)

    def load_design(self, robot_label: str, planner: str, values: dict, title: str) -> None:
        """Show a design found in the Explore tab (its robot, planner and values) and plan it."""
        with self._lock:
            if robot_label != self.robot_label:
                self.select_robot(robot_label, replan=False)
            if planner != self.planner_name:
                self.select_planner(planner, replan=False, values=values)
            else:
                self.panel.show_param_values(values)
            self.panel.show_preset_info(f"Loaded **{title}**.")
        self.request_plan()

    # -- physics check -------------------------------------------------------------
    def simulate(self) -> int:
        """Check the plan on screen in physics, as the Export tab's table (rate, compensation); returns its number."""
        with self._lock:
            rate, compensation = self.panel.export_settings()
            return self.sim.request(self.plan, rate, compensation)

    def wait_simulation(self, timeout: float = 60.0):
        """Block until the newest physics check is answered; returns the ``PhysicsCheck`` on screen (or None)."""
        return self.sim.wait(timeout)

    # -- downloads ---------------------------------------------------------------
    def export_table(self, fmt: str, rate_hz: float, allow_violations: bool, *, compensation: bool = True,
                     client: Client = None) -> bool:
        """Download a joint table of the plan on screen (``app.export``); problems become notifications."""
        return self._download("Nothing to export", client, lambda robot, plan: downloads.joint_table(
            robot, plan, fmt, float(rate_hz), bool(allow_violations), compliance_compensation=bool(compensation)))

    def download_replay(self, *, client: Client = None) -> bool:
        """Download a self-contained HTML replay of the plan on screen (``app.replay``)."""
        return self._download("Nothing to replay", client, downloads.replay)

    def download_plan(self, *, client: Client = None) -> bool:
        """Download the plan on screen as a ``gait-plan/1`` JSON file."""
        return self._download("No plan", client, downloads.plan_file)

    def _download(self, nothing: str, client: Client,
                  make: Callable[[Robot, GaitPlan], downloads.Download]) -> bool:
        """Send what ``make`` builds from the plan on screen; ``nothing`` is the note's title when there is none."""
        plan, robot = self.plan, self.robot
        if plan is None:
            self.notify(nothing, "Wait for a plan first.", color="yellow", client=client)
            return False
        try:
            download = make(robot, plan)
        except downloads.DownloadRefused as exc:
            with self._lock:
                self.panel.show_export_status(f"**Not done:** {exc}")
            self.notify("Export", str(exc), color="yellow", client=client, auto_close=15.0)
            return False
        self._send(download.filename, download.data, client)
        if download.status:
            with self._lock:
                self.panel.show_export_status(download.status)
        return True

    # -- camera and lifetime -----------------------------------------------------
    def _frame_camera(self, plan: GaitPlan | None = None) -> None:
        if not self.closed:
            camera.frame_walk(self._clients(), self.robot, plan)

    def close(self) -> None:
        """Stop planning and playback for this session (its browser tab closed)."""
        with self._lock:
            self.closed = True
        self.sequencer.wake()
        self.sim.close()
        self.explore.close()
        self.context.pool.forget((self.key, "defaults"))
        self.context.pool.forget(self.key)
        self.context.ticker.remove(self.key)
        self.tab_robots.close()
