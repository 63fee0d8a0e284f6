"""The control panel of one session: robot, planner, parameters, playback, metrics, plots, compare, export, help.

The panel is a view.  It builds the GUI elements, shows what its session
hands to its ``show_*`` methods, and turns the user's edits into intents:
the callbacks of a :class:`PanelIntents` that the session registers with
:meth:`Panel.connect`.  It never plans, draws the scene or calls the
session.  Parameter inputs are generated from the planner's
:class:`planners.Param` specification: a slider per number (label
``Param.label``; integer steps for integer parameters), a dropdown per
choice.  Labels the browser tests rely on (CONTRACT): ``Robot``,
``Planner``, the parameters' labels, ``Play``, ``Export``, ``Simulate``
(the physics check, :mod:`app.sim_control`) and ``Servo-compliance
compensation`` (Export tab).
"""
from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import viser

from gait_designer.app import metrics_view as mv
from gait_designer.app.plots import Plots
from gait_designer.app.robot_files_view import RobotFilesView
from gait_designer.planners import GaitPlan, Param, Progress
from gait_designer.robots import Robot

EXPORT_FORMATS = ("csv", "json", "servo-csv", "c-header")
SPEEDS = ("0.1", "0.25", "0.5", "1", "2")
#: a parameter with more steps than this between min and max gets a number box instead of a slider
MAX_SLIDER_STEPS = 20000

Client = viser.ClientHandle | None


def _ignore(*args: Any, **kwargs: Any) -> None:
    return None


@dataclass
class PanelIntents:
    """What the user asks for through the panel; each callback does nothing until the session registers its own.

    ``client`` is the browser tab that asked (None when the server itself set a value).
    """

    select_robot: Callable[[str], None] = _ignore
    select_planner: Callable[[str], None] = _ignore
    param_changed: Callable[[str], None] = _ignore
    reset_params: Callable[[], None] = _ignore
    toggle_play: Callable[[], None] = _ignore
    seek: Callable[[float], None] = _ignore
    set_speed: Callable[[float], None] = _ignore
    set_loop: Callable[[bool], None] = _ignore
    show_robot: Callable[[bool], None] = _ignore
    show_markers: Callable[[bool], None] = _ignore
    pin: Callable[[], None] = _ignore
    unpin: Callable[[], None] = _ignore
    preview_preset: Callable[[str], None] = _ignore
    apply_preset: Callable[[str, Client], None] = _ignore
    save_preset: Callable[[Client], None] = _ignore
    load_preset: Callable[[str, bytes, Client], None] = _ignore
    export: Callable[[str, float, bool, bool, Client], None] = _ignore   # format, rate, allow, compensation
    simulate: Callable[[Client], None] = _ignore
    export_settings_changed: Callable[[], None] = _ignore                  # rate or compensation edited
    download_replay: Callable[[Client], None] = _ignore
    download_plan: Callable[[Client], None] = _ignore
    add_robot: Callable[[str, bytes, Client], None] = _ignore
    apply_robot_toml: Callable[[str, Client], None] = _ignore
    download_robot_toml: Callable[[Client], None] = _ignore


class Panel:
    """GUI elements of one session, in ``gui`` (a ``client.gui`` or the shared ``server.gui``)."""

    def __init__(self, gui: viser.GuiApi, *, robot_labels: Sequence[str], robot_label: str, planners: Sequence[str],
                 planner: str, help_topics: Mapping[str, str], presets: Sequence[str], robot: Robot):
        self.gui = gui
        self.intents = PanelIntents()
        self.param_handles: dict[str, Any] = {}
        self._param_reset: Any = None
        self._suspend = 0
        self._help = dict(help_topics)
        tabs = gui.add_tab_group()
        with tabs.add_tab("Gait", icon=viser.Icon.WALK):
            self._build_gait(robot_labels, robot_label, planners, planner, presets)
        with tabs.add_tab("Metrics", icon=viser.Icon.GAUGE):
            self.metrics = gui.add_markdown("*No plan yet.*")
            self.warnings = gui.add_markdown("")
        plots_tab = tabs.add_tab("Plots", icon=viser.Icon.CHART_LINE)
        with plots_tab:
            self.plots = Plots(gui, robot, plots_tab)
        with tabs.add_tab("Compare", icon=viser.Icon.GIT_COMPARE):
            gui.add_markdown("Pin the current plan, then change parameters or the planner: the pinned plan stays "
                             "in the 3D view (grey, translucent robot) and in the plots (dashed grey).")
            self.pin = gui.add_button("Pin current plan", icon=viser.Icon.PIN)
            self.unpin = gui.add_button("Clear pinned plan", icon=viser.Icon.PINNED_OFF, disabled=True)
            self.compare = gui.add_markdown("*Nothing pinned.*")
        with tabs.add_tab("Export", icon=viser.Icon.FILE_EXPORT):
            self._build_export()
        self.explore_tab = tabs.add_tab("Explore", icon=viser.Icon.COMPASS)     # filled by app.explore_view
        with tabs.add_tab("Help", icon=viser.Icon.HELP):
            topics = tuple(self._help) or ("Help",)
            self.help_topic = gui.add_dropdown("Topic", topics, initial_value=topics[0])
            self.help_text = gui.add_markdown(self._help.get(topics[0], "No help pages were found."))
        self._wire()

    def _build_gait(self, robot_labels: Sequence[str], robot_label: str, planners: Sequence[str], planner: str,
                    presets: Sequence[str]) -> None:
        gui = self.gui
        self.robot = gui.add_dropdown("Robot", tuple(robot_labels), initial_value=robot_label,
                                      hint="the robot model (shipped robots, the one given on the command line, "
                                           "and the ones this tab added)")
        self.robot_files = RobotFilesView(gui)
        self.planner = gui.add_dropdown("Planner", tuple(planners), initial_value=planner,
                                        hint="the walking-pattern generator; see the Help tab")
        self.summary = gui.add_markdown("")
        self.progress = gui.add_progress_bar(0.0, animated=False)
        self.status = gui.add_markdown("Planning…")
        with gui.add_folder("Playback", expand_by_default=True):
            self.play = gui.add_button("Play", icon=viser.Icon.PLAYER_PLAY,
                                       hint="play or pause the walk in the 3D view")
            self.time = gui.add_slider("Time", 0.0, 1.0, 0.01, 0.0, hint="playback time [s]; drag to scrub")
            self.speed = gui.add_dropdown("Speed", SPEEDS, initial_value="1", hint="playback speed (1 = real time)")
            self.loop = gui.add_checkbox("Loop", True, hint="start again at the end")
            self.robot_visible = gui.add_checkbox("Show robot", True,
                                               hint="hide the robot to see the COG, the COG–ZMP line and the knee axis")
            self.markers_visible = gui.add_checkbox("Show markers", True,
                                                 hint="the support polygon, ZMP, COG and knee axis at this instant")
        with gui.add_folder("Physics check", expand_by_default=True):
            self.simulate = gui.add_button("Simulate", icon=viser.Icon.ROBOT,
                                           hint="play the Export tab's joint table in MuJoCo: does it walk?")
            self.sim_status = gui.add_markdown(SIM_IDLE)
        self._param_folder = gui.add_folder("Parameters", expand_by_default=True)
        with gui.add_folder("Presets", expand_by_default=False):
            choices = tuple(presets) or ("(none)",)
            self.preset_choice = gui.add_dropdown("Built-in", choices, initial_value=choices[0],
                                                  hint="settings from the Kurazume and Furuta papers")
            self.preset_apply = gui.add_button("Apply built-in preset", icon=viser.Icon.SCHOOL, disabled=not presets)
            self.preset_info = gui.add_markdown("")
            self.preset_save = gui.add_button("Save preset", icon=viser.Icon.DEVICE_FLOPPY,
                                              hint="download the robot, planner and parameters as gait-preset/1 JSON")
            self.preset_load = gui.add_upload_button("Load preset", icon=viser.Icon.FILE_IMPORT,
                                                     mime_type="application/json",
                                                     hint="open a gait-preset/1 JSON file saved before")

    def _build_export(self) -> None:
        gui = self.gui
        gui.add_markdown("A joint table for servo upload, checked against every servo's angle and speed limits.")
        self.export_format = gui.add_dropdown("Format", EXPORT_FORMATS, initial_value="csv",
                                              hint="csv / json: angles in degrees; servo-csv / c-header: servo units")
        self.export_rate = gui.add_slider("Rate", 10.0, 200.0, 5.0, 50.0, hint="frames per second [Hz]")
        self.export_allow = gui.add_checkbox("Allow violations", False,
                                             hint="export even when a servo limit is broken (not for a real robot)")
        self.export_compensation = gui.add_checkbox(
            "Servo-compliance compensation", True,
            hint="add to each angle what the servo will lag under the planned load (Δq = τ/kp + b·q̇/kp)")
        self.export_sim = gui.add_markdown(EXPORT_SIM_IDLE)
        self.export = gui.add_button("Export", icon=viser.Icon.DOWNLOAD)
        self.replay = gui.add_button("Download replay", icon=viser.Icon.DOWNLOAD,
                                     hint="one HTML file that plays this walk in 3D in any browser")
        self.plan_json = gui.add_button("Download plan (JSON)", icon=viser.Icon.DOWNLOAD,
                                        hint="the gait-plan/1 file: every trajectory and metric")
        self.export_status = gui.add_markdown("")

    # -- intents -------------------------------------------------------------
    def connect(self, intents: PanelIntents) -> None:
        """Send the user's edits to ``intents`` from now on (and preview the preset chosen so far)."""
        self.intents = intents
        intents.preview_preset(self.preset_choice.value)

    def _wire(self) -> None:
        """Every input's edits and every button's clicks → an intent (an edit the panel itself makes is none)."""
        edits: list[tuple[Any, Callable[[], None]]] = [
            (self.robot, lambda: self.intents.select_robot(self.robot.value)),
            (self.planner, lambda: self.intents.select_planner(self.planner.value)),
            (self.time, self._seek),
            (self.speed, self._speed),
            (self.loop, lambda: self.intents.set_loop(bool(self.loop.value))),
            (self.robot_visible, lambda: self.intents.show_robot(bool(self.robot_visible.value))),
            (self.markers_visible, lambda: self.intents.show_markers(bool(self.markers_visible.value))),
            (self.preset_choice, lambda: self.intents.preview_preset(self.preset_choice.value)),
            (self.help_topic, self._show_help),
            (self.export_rate, lambda: self.intents.export_settings_changed()),
            (self.export_compensation, lambda: self.intents.export_settings_changed()),
        ]
        for handle, act in edits:
            self._on_edit(handle, act)
        clicks: list[tuple[Any, Callable[[Client], None]]] = [
            (self.play, lambda client: self.intents.toggle_play()),
            (self.pin, lambda client: self.intents.pin()),
            (self.unpin, lambda client: self.intents.unpin()),
            (self.preset_apply, lambda client: self.intents.apply_preset(self.preset_choice.value, client)),
            (self.preset_save, lambda client: self.intents.save_preset(client)),
            (self.export, lambda client: self.intents.export(self.export_format.value, self.export_settings()[0],
                                                             bool(self.export_allow.value),
                                                             self.export_settings()[1], client)),
            (self.simulate, lambda client: self.intents.simulate(client)),
            (self.replay, lambda client: self.intents.download_replay(client)),
            (self.plan_json, lambda client: self.intents.download_plan(client)),
        ]
        for button, click in clicks:
            button.on_click(lambda event, click=click: click(event.client))
        self.robot_files.wire(lambda: self.intents)
        self.preset_load.on_upload(lambda event: self.intents.load_preset(
            self.preset_load.value.name, self.preset_load.value.content, event.client))

    def _on_edit(self, handle: Any, act: Callable[[], None]) -> None:
        @handle.on_update
        def _(event: Any) -> None:
            if not self._suspend:
                act()

    def _seek(self) -> None:
        t = _finite(self.time.value)
        if t is not None:
            self.intents.seek(t)

    def _speed(self) -> None:
        speed = _finite(self.speed.value) if self.speed.value in SPEEDS else None
        if speed is not None:
            self.intents.set_speed(speed)

    def _show_help(self) -> None:
        self.help_text.content = self._help.get(self.help_topic.value, "")

    # -- parameters ----------------------------------------------------------
    def show_params(self, params: Sequence[Param], values: Mapping[str, Any]) -> None:
        """(Re)build the parameter inputs of a planner's ``params`` showing ``values``."""
        for h in self.param_handles.values():
            h.remove()
        if self._param_reset is not None:
            self._param_reset.remove()
        self.param_handles = {}
        with self._param_folder:
            for p in params:
                self.param_handles[p.name] = self._input(p, values.get(p.name, p.default))
            self._param_reset = self.gui.add_button("Reset to defaults", icon=viser.Icon.RESTORE,
                                                    hint="every parameter back to the planner's default for this robot")
        self._param_reset.on_click(lambda event: self.intents.reset_params())

    def _input(self, p: Param, value: Any) -> Any:
        gui = self.gui
        unit = f" [{p.unit}]" if p.unit else ""
        hint = f"{p.help}{unit} · {p.name}" if p.help else f"{p.name}{unit}"
        if p.is_choice:
            h = gui.add_dropdown(p.label, tuple(p.choices), initial_value=str(value), hint=hint)
        elif p.min is None or p.max is None or not p.step or (p.max - p.min) / p.step > MAX_SLIDER_STEPS:
            h = gui.add_number(p.label, initial_value=_num(p, value), min=_num(p, p.min) if p.min is not None else None,
                               max=_num(p, p.max) if p.max is not None else None, step=p.step or None, hint=hint)
        else:
            lo, hi, step = _num(p, p.min), _num(p, p.max), _num(p, p.step)
            marks = ((lo, f"{_fmt(lo)}"), (hi, f"{_fmt(hi)}{(' ' + p.unit) if p.unit else ''}"))
            h = gui.add_slider(p.label, lo, hi, step, _num(p, value), marks=marks, hint=hint)
        self._on_edit(h, lambda name=p.name: self.intents.param_changed(name))
        return h

    def param_values(self) -> dict[str, Any]:
        """The values the inputs show, by parameter name."""
        return {name: h.value for name, h in self.param_handles.items()}

    def show_param_values(self, values: Mapping[str, Any]) -> None:
        """Show ``values`` (without an intent per input)."""
        self._suspend += 1
        try:
            for name, v in values.items():
                h = self.param_handles.get(name)
                if h is None:
                    continue
                current = h.value
                h.value = type(current)(v) if not isinstance(current, str) else str(v)
        finally:
            self._suspend -= 1

    def _set_quiet(self, handle: Any, value: Any) -> None:
        """Assign ``handle.value`` without an intent."""
        self._suspend += 1
        try:
            handle.value = value
        finally:
            self._suspend -= 1

    # -- views: what the session shows ---------------------------------------------
    def show_robot_options(self, labels: Sequence[str]) -> None:
        """The Robot list offers ``labels`` (the current choice kept)."""
        current = self.robot.value
        self._suspend += 1
        try:
            self.robot.options = tuple(labels)
            self.robot.value = current
        finally:
            self._suspend -= 1

    def show_robot(self, label: str, robot: Robot | None = None) -> None:
        """The Robot dropdown shows ``label``; with ``robot``, a new robot whose first plan is on its way."""
        self._set_quiet(self.robot, label)
        if robot is not None:
            self.plots.robot = robot
            self.metrics.content = "*Planning for the new robot…*"

    def show_planner(self, name: str) -> None:
        self._set_quiet(self.planner, name)

    def show_summary(self, text: str) -> None:
        self.summary.content = text

    def show_planning(self, *, first: bool) -> None:
        """A plan was asked for (``first``: none is on screen yet)."""
        self.progress.animated = True
        self.progress.value = 5.0
        if first:
            self.status.content = "Planning…"

    def show_progress(self, progress: Progress) -> None:
        """How far the planner is."""
        self.progress.value = float(5.0 + 95.0 * max(0.0, min(1.0, progress.fraction)))
        bits = [progress.message] if progress.message else []
        if not bits and progress.iteration is not None:
            bits.append(f"iteration {progress.iteration}")
        if not bits and progress.zmp_error is not None and math.isfinite(progress.zmp_error):
            bits.append(f"max ZMP error {1000 * progress.zmp_error:.2f} mm")
        self.status.content = "Planning: " + (", ".join(bits) if bits else "…")

    def show_plan(self, plan: GaitPlan, robot: Robot, *, pinned: GaitPlan | None, time: float, final: bool,
                  newest: bool) -> None:
        """A plan on screen at playback ``time`` [s]: its metrics, warnings, plots and status.

        ``final``: the planner's last word on its request; ``newest``: the
        request is the newest one (else a newer one is still being planned).
        """
        self.time.max = max(round(plan.duration, 2), 0.01)
        self._set_quiet(self.time, round(time, 2))
        self.metrics.content = mv.metrics_markdown(plan, robot)
        self.warnings.content = mv.warnings_markdown(plan)
        self.plots.show(plan, pinned, time=time)
        if pinned is not None:
            self.compare.content = mv.compare_markdown(plan, pinned)
        self.status.content = mv.status_markdown(plan, final=final) if newest else \
            "Planning the newest values… (showing an earlier result)"
        if final and newest:
            self.progress.value = 100.0
            self.progress.animated = False

    def show_failure(self, message: str, *, kept: bool) -> None:
        """The newest request failed (``kept``: the last good plan stays on screen)."""
        self.progress.animated = False
        self.progress.value = 0.0
        kept_text = " The last good plan stays on screen." if kept else ""
        self.status.content = f"**Could not plan:** {message.rstrip('.')}.{kept_text}"

    def show_pinned(self, plan: GaitPlan | None, pinned: GaitPlan | None, time: float) -> None:
        """The plan on screen compared with ``pinned`` (or with nothing)."""
        if plan is not None:
            self.plots.show(plan, pinned)
            self.plots.set_time(time)
        self.compare.content = mv.compare_markdown(plan, pinned)
        self.unpin.disabled = pinned is None

    def show_time(self, t: float, *, slider: bool = True, marker: bool = True) -> None:
        """Playback time ``t`` [s] on the Time slider and as the plots' marker."""
        if slider:
            self._set_quiet(self.time, round(t, 2))
        if marker:
            self.plots.set_time(t)

    def show_play_state(self, playing: bool) -> None:
        self.play.label = "Pause" if playing else "Play"
        self.play.icon = viser.Icon.PLAYER_PAUSE if playing else viser.Icon.PLAYER_PLAY

    def show_preset_info(self, text: str) -> None:
        self.preset_info.content = text

    def show_export_status(self, text: str) -> None:
        self.export_status.content = text

    def export_settings(self) -> tuple[float, bool]:
        """The Export tab's rate [Hz] and servo-compliance compensation setting."""
        return _finite(self.export_rate.value) or 50.0, bool(self.export_compensation.value)

    # -- the physics check ----------------------------------------------------------
    def show_sim_idle(self, text: str) -> None:
        self.sim_status.content = text

    def show_sim_running(self, rate_hz: float, compensation: bool) -> None:
        self.sim_status.content = f"Simulating the {_table_words(rate_hz, compensation)}…"
        self.export_sim.content = "**Physics check of this table:** simulating…"

    def show_sim(self, check: Any, *, cop: Callable[[Any], Any] | None = None) -> None:
        """A physics check's verdict (a ``PhysicsCheck``; None: the plan on screen is not simulated yet).

        ``cop(t)`` gives its measured centre of pressure for the ZMP charts.
        """
        if check is None:
            self.sim_status.content = SIM_IDLE
            self.export_sim.content = EXPORT_SIM_IDLE
            self.plots.set_simulated(None, redraw=False)
            return
        verdict = check.verdict_text()
        table = _table_words(check.rate_hz, check.compensation)
        self.sim_status.content = (f"**Physics check:** {verdict}.  \n{table[0].upper() + table[1:]}; the pink robot "
                                   "is the simulation, the pink floor trace its centre of pressure (COP).")
        self.export_sim.content = f"**Physics check of this table:** {verdict}."
        self.plots.set_simulated(cop)

    def show_sim_failure(self, message: str) -> None:
        self.sim_status.content = f"**Physics check failed:** {message.rstrip('.')}."
        self.export_sim.content = f"**Physics check of this table failed:** {message.rstrip('.')}."


#: what the physics-check texts say before a check of the plan on screen
SIM_IDLE = "*Not simulated yet.* The check plays the Export tab's joint table on a simulated robot (MuJoCo)."
EXPORT_SIM_IDLE = "**Physics check of this table:** not simulated yet."


def _table_words(rate_hz: float, compensation: bool) -> str:
    return f"{rate_hz:g} Hz table, {'with' if compensation else 'without'} servo-compliance compensation"


def _finite(value: Any) -> float | None:
    """``value`` as a finite float, or None (a browser can send anything)."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


def _num(p: Param, value: Any) -> float | int:
    if p.integer:
        return int(round(float(value)))
    return float(value)


def _fmt(x: float) -> str:
    return f"{x:g}" if math.isfinite(x) else str(x)
