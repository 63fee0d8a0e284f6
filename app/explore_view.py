"""The Explore tab's controls: the parameters to sweep and their ranges, the metric, the chart, the Tune form and,
in ``--shared`` mode, the class's tuned designs.

Pure view: it builds the inputs, fills the dropdowns for a planner and
shows what :class:`app.explore_control.ExploreControl` tells it; the control
reads the inputs and wires their callbacks.
"""
from __future__ import annotations

import html
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import viser

from gait_designer.app.class_board import BoardEntry
from gait_designer.app.explore.rows import METRIC_COLUMNS
from gait_designer.app.explore_chart import metric_text, value_text
from gait_designer.planners import Param

NONE = "(none)"
MAX_AXIS_POINTS = 15
GOALS = ("minimize", "maximize")


@dataclass(frozen=True)
class ConstraintChoice:
    """A constraint the Tune form offers: its label and ``METRIC>=BOUND`` text (``app.explore.tune``)."""

    label: str
    text: str


CONSTRAINT_CHOICES = (
    ConstraintChoice("ZMP margin ≥ 5 mm", "zmp_margin_min_m>=0.005"),
    ConstraintChoice("ZMP margin ≥ 3 mm", "zmp_margin_min_m>=0.003"),
    ConstraintChoice("servo torque ≤ 20 % of stall", "stall_torque_ratio_max<=0.2"),
    ConstraintChoice("servo torque ≤ 50 % of stall", "stall_torque_ratio_max<=0.5"),
    ConstraintChoice("no warnings", "warnings<=0"),
)


class AxisInputs:
    """The key dropdown, range and number of points of one swept parameter."""

    def __init__(self, gui: viser.GuiApi, name: str, *, optional: bool):
        self.optional = optional
        self.key = gui.add_dropdown(f"{name} parameter", (NONE,) if optional else ("",))
        self.low = gui.add_number(f"{name} from", 0.0, step=1e-4)
        self.high = gui.add_number(f"{name} to", 1.0, step=1e-4)
        self.points = gui.add_slider(f"{name} points", min=2, max=MAX_AXIS_POINTS, step=1, initial_value=7)

    def show_params(self, params: Sequence[Param], prefer: Sequence[str]) -> None:
        """Offer ``params``; select the first of ``prefer`` the planner has (else the first parameter)."""
        names = tuple(p.name for p in params)
        options = ((NONE,) if self.optional else ()) + names
        self.key.options = options
        self.key.value = next((k for k in prefer if k in options), options[0])

    def show_range(self, p: Param | None, value: Any) -> None:
        """A range around ``value`` inside the parameter's limits (choices: every one, the range is unused)."""
        numeric = p is not None and not p.is_choice
        for h in (self.low, self.high, self.points):
            h.disabled = not numeric
        if not numeric:
            return
        v = float(value)
        span = 0.5 * abs(v) if v else (float(p.max) - float(p.min)) / 4
        lo, hi = max(float(p.min), v - span), min(float(p.max), v + span)
        if hi <= lo:
            lo, hi = float(p.min), float(p.max)
        step = p.step or 1e-3
        self.low.step = self.high.step = step
        self.low.value, self.high.value = round(lo, 6), round(hi, 6)

    def text(self, p: Param) -> str:
        """The ``--vary`` text of this axis (``app.explore.space``), for a grid or, ``interval``, a search."""
        if p.is_choice:
            return f"{p.name}={','.join(p.choices or ())}"
        return f"{p.name}={float(self.low.value):g}:{float(self.high.value):g}:{int(self.points.value)}"


class ExploreView:
    """The Explore tab (built in the tab's container); ``shared``: also the class board."""

    def __init__(self, gui: viser.GuiApi, *, shared: bool):
        gui.add_markdown("Sweep one or two parameters around the current design: each cell is a plan, made in "
                         "the background while the sliders stay live. Hover a cell to read it, click it to load "
                         "that design.")
        self.x = AxisInputs(gui, "X", optional=False)
        self.y = AxisInputs(gui, "Y", optional=True)
        metrics = tuple(METRIC_COLUMNS[:-3]) + ("warnings",)
        self.metric = gui.add_dropdown("Metric", metrics, initial_value="zmp_margin_min_m")
        self.run = gui.add_button("Run sweep", icon=viser.Icon.PLAYER_PLAY)
        self.stop = gui.add_button("Stop", icon=viser.Icon.PLAYER_STOP, disabled=True)
        self.progress = gui.add_progress_bar(0.0, animated=False)
        self.status = gui.add_markdown("*No sweep yet.*")
        self.chart = gui.add_html("")
        self.cell = gui.add_number("Cell", -1, min=-1, max=MAX_AXIS_POINTS ** 2, step=1,
                                   hint="Click a cell of the chart, or type its number, to load that design")
        with gui.add_folder("Tune", expand_by_default=False):
            gui.add_markdown("Search the X (and Y) ranges above for the best design (Optuna, TPE).")
            self.objective = gui.add_dropdown("Objective", metrics, initial_value="electrical_energy_cycle_J")
            self.goal = gui.add_dropdown("Goal", GOALS, initial_value="minimize")
            self.constraints = {c.label: gui.add_checkbox(c.label, c is CONSTRAINT_CHOICES[0])
                                for c in CONSTRAINT_CHOICES}
            self.budget = gui.add_slider("Trials", min=10, max=200, step=10, initial_value=40)
            self.tune = gui.add_button("Run tune", icon=viser.Icon.ADJUSTMENTS)
            self.tune_status = gui.add_markdown("")
            self.load_best = gui.add_button("Load best design", disabled=True)
        self.board = self.board_pick = self.board_load = None
        if shared:
            with gui.add_folder("Class designs"):
                self.board = gui.add_html("<i>No tuned design yet.</i>")
                self.board_pick = gui.add_dropdown("Design", ("",))
                self.board_load = gui.add_button("Load class design", disabled=True)

    def chosen_constraints(self) -> list[str]:
        """The ``METRIC>=BOUND`` texts of the ticked constraints."""
        return [c.text for c in CONSTRAINT_CHOICES if self.constraints[c.label].value]

    def show_running(self, running: bool) -> None:
        """Buttons and progress for a sweep or a search starting (``running``) or ending."""
        self.run.disabled = self.tune.disabled = running
        self.stop.disabled = not running
        if running:
            self.progress.value = 0.0

    def show_board(self, entries: Sequence[BoardEntry]) -> None:
        if self.board is None:
            return
        if not entries:
            self.board.content = "<i>No tuned design yet.</i>"
            return
        head = "".join(f"<th style='text-align:left;padding:0 4px'>{h}</th>"
                       for h in ("#", "who", "robot", "planner", "goal", "value", "design"))
        rows = []
        for e in entries:
            design = ", ".join(f"{key} = {value_text(v)}" for key, v in e.varied.items())
            cells = (str(e.number), e.who, e.robot, e.planner, e.goal, metric_text(e.metric, e.value), design)
            rows.append("<tr>" + "".join(f"<td style='padding:0 4px'>{html.escape(c)}</td>" for c in cells) + "</tr>")
        self.board.content = (f"<table data-board='class' style='font-size:11px;border-collapse:collapse'>"
                              f"<tr>{head}</tr>{''.join(rows)}</table>")
        options = tuple(f"{e.number}: {e.who}, {e.robot} {e.planner}" for e in entries)
        chosen = self.board_pick.value
        self.board_pick.options = options
        self.board_pick.value = chosen if chosen in options else options[-1]
        self.board_load.disabled = False
