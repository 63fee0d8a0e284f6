"""Live uPlot charts of a plan against time, with the pinned plan and a playback-time marker.

Each chart is one ``gui.add_uplot``; the series come from the plan's arrays
and from ``GaitPlan.series`` (computed by :mod:`planners.common.evaluate`); a chart
whose series the plan does not have is hidden.  A physics check of the plan
(:meth:`Plots.set_simulated`) adds its measured centre of pressure,
``COP (simulated)``, to the two ZMP charts.  Curves are thinned to at
most ``max_points`` samples for drawing.  The playback time is a thin spike
on its own hidden scale ``"now"`` (the chart's x axis is shared by all
series, so a vertical line is drawn as a one-sample peak).

The x and y ranges are computed here and sent as fixed scale ranges
(:func:`axis_range`) rather than left to the browser's autoscaling: the
browser redraws a chart on every data update (the marker moves at the
playback rate) without re-ranging its scales, so a chart that was built
while its tab was hidden, or whose plan changed with the same duration,
would otherwise keep a stale or empty range (no curves, "-0" ticks).
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import viser

from gait_designer.app import planview as pv
from gait_designer.app.per_plan import per_plan
from gait_designer.planners import GaitPlan
from gait_designer.robots import Robot

Curve = tuple[str, np.ndarray, str, tuple[float, ...] | None]   # label, values on the plan's t, CSS colour, dash
CurveFn = Callable[[GaitPlan, Robot], list[Curve] | None]
#: the label and colour of the measured centre of pressure of a physics check
SIM_COP_LABEL = "COP (simulated)"
SIM_COP_COLOR = "#c81e78"
#: the charts that show it, and the axis they show
_SIM_AXES = {"zmp_x": 0, "zmp_y": 1}


@dataclass(frozen=True)
class ChartSpec:
    """One chart: a title, its y unit, and a function plan → curves (None: the plan lacks them)."""

    key: str
    title: str
    curves: CurveFn
    pinned: CurveFn | None = None


def _series(plan: GaitPlan, name: str, scale: float = 1.0) -> np.ndarray | None:
    s = plan.series.get(name)
    if s is None or np.shape(s) != (plan.n,):
        return None
    return np.asarray(s, dtype=float) * scale


def _zmp(axis: int) -> CurveFn:
    """Reference ZMP, ZMP and COG along ``axis`` (0 forward, 1 lateral) in millimetres."""
    def curves(plan: GaitPlan, robot: Robot) -> list[Curve]:
        return [("reference ZMP", 1000.0 * np.asarray(plan.zmp_ref)[:, axis], "#555555", (6.0, 4.0)),
                ("ZMP", 1000.0 * np.asarray(plan.zmp)[:, axis], "#8232be", None),
                ("COG", 1000.0 * np.asarray(plan.com)[:, axis], "#eb8714", None)]
    return curves


def _zmp_pinned(axis: int) -> CurveFn:
    def curves(plan: GaitPlan, robot: Robot) -> list[Curve]:
        return [("pinned ZMP", 1000.0 * np.asarray(plan.zmp)[:, axis], "#c8a0e0", (3.0, 3.0))]
    return curves


def _waist(plan: GaitPlan, robot: Robot) -> list[Curve]:
    return [("waist height", np.asarray(plan.base)[:, 2], "#2a6fdb", None),
            ("COG height", np.asarray(plan.com)[:, 2], "#eb8714", None)]


def _waist_pinned(plan: GaitPlan, robot: Robot) -> list[Curve]:
    return [("pinned waist", np.asarray(plan.base)[:, 2], "#9aa0b0", (3.0, 3.0))]


def _named(*items: tuple[str, str, str, float]) -> CurveFn:
    def curves(plan: GaitPlan, robot: Robot) -> list[Curve] | None:
        out = []
        for name, label, color, scale in items:
            s = _series(plan, name, scale)
            if s is not None:
                out.append((label, s, color, None))
        return out or None
    return curves


def _named_pinned(*items: tuple[str, str, float]) -> CurveFn:
    def curves(plan: GaitPlan, robot: Robot) -> list[Curve] | None:
        out = []
        for name, label, scale in items:
            s = _series(plan, name, scale)
            if s is not None:
                out.append((label, s, "#9aa0b0", (3.0, 3.0)))
        return out or None
    return curves


def _speeds(plan: GaitPlan, robot: Robot) -> list[Curve] | None:
    s = _series(plan, "joint_speed_max_rad_s")
    if s is None:
        return None
    out: list[Curve] = [("fastest joint", s, "#2a6fdb", None)]
    limits = np.asarray(robot.velocity_limits, dtype=float)
    limits = limits[np.isfinite(limits)]
    if limits.size:
        out.append(("servo limit", np.full(plan.n, float(limits.min())), "#e11919", (6.0, 4.0)))
    return out


def _knee_acceleration(plan: GaitPlan, robot: Robot) -> list[Curve] | None:
    """The straight-legged walk's support-knee acceleration against the bound ``knee_acc_max`` (±): the bound
    acts where the curve meets its lines (``Motion.info["knee_bound"]`` counts the frames)."""
    acc = _series(plan, "knee_acceleration_rad_s2")
    bound = plan.params.get("knee_acc_max")
    if acc is None or bound is None:
        return None
    return [("knee acceleration", acc, "#138a72", None),
            ("bound", np.full(plan.n, float(bound)), "#e11919", (6.0, 4.0)),
            ("−bound", np.full(plan.n, -float(bound)), "#e11919", (6.0, 4.0))]


def _margin(plan: GaitPlan, robot: Robot) -> list[Curve]:
    m = margin_of(plan, robot)
    return [("ZMP margin", 1000.0 * m, "#8232be", None), ("edge", np.zeros(plan.n), "#e11919", (6.0, 4.0))]


_MARGINS: dict[int, tuple[GaitPlan, np.ndarray]] = {}


def margin_of(plan: GaitPlan, robot: Robot) -> np.ndarray:
    """The plan's ZMP margin [m] per frame (:func:`app.planview.zmp_margins`), remembered for the last plans."""
    hit = _MARGINS.get(id(plan))
    if hit is not None and hit[0] is plan:
        return hit[1]
    m = pv.zmp_margins(plan, robot.sole_length, robot.sole_width)
    if len(_MARGINS) > 64:
        _MARGINS.clear()
    _MARGINS[id(plan)] = (plan, m)
    return m


CHARTS: tuple[ChartSpec, ...] = (
    ChartSpec("zmp_x", "ZMP and COG, forward x [mm]", _zmp(0), _zmp_pinned(0)),
    ChartSpec("zmp_y", "ZMP and COG, lateral y [mm]", _zmp(1), _zmp_pinned(1)),
    ChartSpec("margin", "ZMP margin to the support polygon's edge [mm]", _margin),
    ChartSpec("waist", "Waist and COG height [m]", _waist, _waist_pinned),
    ChartSpec("knee", "Support-knee angle [deg] (180 = stretched)",
              _named(("knee_angle_deg", "knee angle", "#138a72", 1.0)),
              _named_pinned(("knee_angle_deg", "pinned knee", 1.0))),
    ChartSpec("ksi", "Knee Stretch / Torque Index KSI, KTI",
              _named(("ksi", "KSI", "#2a6fdb", 1.0), ("kti", "KTI", "#eb8714", 1.0)),
              _named_pinned(("ksi", "pinned KSI", 1.0))),
    ChartSpec("knee_acc", "Support-knee angular acceleration [rad/s²] against the bound", _knee_acceleration),
    ChartSpec("torque", "Support-knee torque [N·m]",
              _named(("knee_torque_Nm", "knee torque", "#b0306a", 1.0)),
              _named_pinned(("knee_torque_Nm", "pinned torque", 1.0))),
    ChartSpec("speed", "Joint speed [rad/s] against the servo limit", _speeds),
)


class Plots:
    """The charts of :data:`CHARTS` in ``container`` (a GUI tab or folder of ``gui``).

    A chart whose set of curves changes (a pinned plan added, a planner with
    other series) is replaced by a new one in the same place, so that its
    data and series always reach the browser together.
    """

    def __init__(self, gui: viser.GuiApi, robot: Robot, container: Any, *, max_points: int = 500):
        import viser.uplot as up

        self._up = up
        self.gui = gui
        self.container = container
        self._labels: dict[str, tuple[str, ...]] = {}
        self.robot = robot
        self.max_points = int(max_points)
        self._plan: GaitPlan | None = None
        self._pinned: GaitPlan | None = None
        self._base: dict[str, tuple[tuple[np.ndarray, ...], int]] = {}
        self._ranges: dict[str, tuple[tuple[float, float], tuple[float, float]]] = {}
        self._time = 0.0
        self._sim: Callable[[np.ndarray], np.ndarray | None] | None = None
        self.handles: dict[str, Any] = {}
        self._note = gui.add_markdown("*The charts appear with the first plan.*")
        empty = (np.zeros(2), np.zeros(2))
        for spec in CHARTS:
            self.handles[spec.key] = gui.add_uplot(
                data=empty, series=(up.Series(label="t [s]"), up.Series(label="…")), title=spec.title,
                scales={"x": up.Scale(time=False, auto=True)}, aspect=1.6, visible=False)

    @property
    def available(self) -> list[str]:
        """Keys of the charts the shown plan has data for."""
        return [k for k, h in self.handles.items() if h.visible]

    def show(self, plan: GaitPlan, pinned: GaitPlan | None = None, *, time: float | None = None) -> None:
        """Draw ``plan`` (and ``pinned`` dashed) in every chart it has data for, the playback marker at ``time``
        [s] (default: where it is; each chart's data goes to the browser once).  Without a pinned plan or a
        physics check the charts' data is computed once per plan (:mod:`app.per_plan`)."""
        self._plan, self._pinned = plan, pinned
        if time is not None:
            self._time = float(time)
        up = self._up
        if pinned is None and self._sim is None:
            charts = per_plan(plan, ("charts", id(self.robot), self.max_points), lambda: self._charts(plan, None))
        else:
            charts = self._charts(plan, pinned)
        for spec in CHARTS:
            h = self.handles[spec.key]
            chart = charts[spec.key]
            if chart is None:
                h.visible = False
                continue
            series, base, labels, ranges = chart
            self._base[spec.key] = (base, len(base[0]))
            data = base + (self._marker(base[0]),)
            scales = {"x": up.Scale(time=False, auto=False, range=ranges[0]),
                      "y": up.Scale(auto=False, range=ranges[1]),
                      "now": up.Scale(auto=False, range=(0.02, 1.0))}
            if labels != self._labels.get(spec.key):
                order = h.order
                h.remove()
                with self.container:
                    h = self.handles[spec.key] = self.gui.add_uplot(
                        data=data, series=series, title=spec.title, order=order, aspect=1.6,
                        scales=scales, axes=(up.Axis(), up.Axis(), up.Axis(scale="now", show=False)))
                self._labels[spec.key] = labels
            else:
                h.data = data
                if ranges != self._ranges.get(spec.key):
                    h.scales = scales
                if not h.visible:
                    h.visible = True
            self._ranges[spec.key] = ranges
        self._note.content = ("Hover a chart to read values; drag to zoom, double-click to reset. "
                              "The thin red line is the playback time." +
                              ("  Dashed grey: the pinned plan." if pinned is not None else ""))

    def _charts(self, plan: GaitPlan, pinned: GaitPlan | None) -> dict[str, tuple | None]:
        """Per chart: (series, (t, *curves) sampled, labels, (x range, y range)), or None without data."""
        up = self._up
        idx = pv.decimation(plan.n, self.max_points)
        t = np.asarray(plan.t, dtype=float)[idx]
        out: dict[str, tuple | None] = {}
        for spec in CHARTS:
            curves = spec.curves(plan, self.robot)
            if not curves:
                out[spec.key] = None
                continue
            if pinned is not None and spec.pinned is not None:
                extra = spec.pinned(pinned, self.robot) or []
                for label, values, color, dash in extra:
                    curves = curves + [(label, _resample(np.asarray(pinned.t), values, t), color, dash)]
            cop = self._sim(t) if self._sim is not None and spec.key in _SIM_AXES else None
            if cop is not None:
                curves = curves + [(SIM_COP_LABEL, 1000.0 * cop[:, _SIM_AXES[spec.key]], SIM_COP_COLOR, None)]
            sampled = [np.asarray(v, dtype=float)[idx] if len(v) == plan.n else v for _, v, _, _ in curves]
            series = [up.Series(label="t [s]")]
            for label, _, color, dash in curves:
                s = up.Series(label=label, stroke=color, width=1.5, points=up.Series_Points(show=False))
                if dash:
                    s["dash"] = dash
                series.append(s)
            series.append(up.Series(label="now", stroke="rgba(225,25,25,0.7)", width=1.0, scale="now",
                                    points=up.Series_Points(show=False)))
            base = tuple([t] + [_finite(s) for s in sampled])
            out[spec.key] = (tuple(series), base, tuple(c[0] for c in curves),
                             (axis_range(t), axis_range(*base[1:], pad=0.06)))
        return out

    def set_simulated(self, cop: Callable[[np.ndarray], np.ndarray | None] | None, *, redraw: bool = True) -> None:
        """Show a physics check's COP in the ZMP charts: ``cop(t)`` gives (len(t), 2) [m] (None: remove it).

        With ``redraw`` the plan on screen is drawn again at once.
        """
        self._sim = cop
        if redraw and self._plan is not None:
            self.show(self._plan, self._pinned)
            self.set_time(self._time)

    def set_time(self, t: float) -> None:
        """Move the playback-time marker of every chart to ``t`` [s]."""
        self._time = float(t)
        for key, (base, _) in self._base.items():
            h = self.handles[key]
            if h.visible:
                h.data = base + (self._marker(base[0]),)

    def _marker(self, t: np.ndarray) -> np.ndarray:
        m = np.zeros(len(t))
        if len(t):
            m[int(np.argmin(np.abs(t - self._time)))] = 1.0
        return m


def axis_range(*values: np.ndarray, pad: float = 0.0) -> tuple[float, float]:
    """The span ``(lo, hi)`` of the finite entries of ``values``, widened by ``pad`` × span on each side.

    A constant set gets ±5 % of its magnitude (±1 of its unit around zero, and
    an empty set ``(-1, 1)``), so that a chart's ticks stay readable and distinct.
    """
    finite = [v[np.isfinite(v)] for v in (np.asarray(x, dtype=float).ravel() for x in values)]
    finite = [v for v in finite if v.size]
    if not finite:
        return (-1.0, 1.0)
    lo = float(min(v.min() for v in finite))
    hi = float(max(v.max() for v in finite))
    span = hi - lo
    if span <= 1e-9 * max(abs(lo), abs(hi), 1.0):
        size = max(abs(lo), abs(hi))
        half = 0.05 * size if size > 0 else 1.0
        return (lo - half, hi + half)
    return (lo - pad * span, hi + pad * span)


def _finite(values: np.ndarray) -> np.ndarray:
    v = np.asarray(values, dtype=float)
    return np.where(np.isfinite(v), v, 0.0)


def _resample(t_src: np.ndarray, values: np.ndarray, t: np.ndarray) -> np.ndarray:
    """``values`` on ``t_src`` interpolated at ``t``, held at the last value beyond its end."""
    values = np.asarray(values, dtype=float)
    if len(t_src) < 2:
        return np.full(len(t), values[0] if len(values) else 0.0)
    return np.interp(t, t_src, values)
