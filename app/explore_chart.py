"""The Explore tab's chart as HTML: a heat map for two parameters, a line plot for one.

Every cell (or point) carries a ``title`` — the browser's tooltip, so hovering
reads the design's values and its metric — and a click handler that writes
the cell's number into the tab's ``Cell`` number input (its element id is
the input's wire id), which the server hears as an edit of that input and
answers by loading the design.  Cells still being planned are blank, a
design that cannot be planned is grey with a cross, a design whose ZMP
leaves the support polygon (infeasible as planned) has a red frame.  Colours run from dark
(worse) to bright (better) on the viridis scale, over the cells planned so
far.  Everything shown is text made here from numbers and parameter names,
escaped; the page gets no script but the click handlers.
"""
from __future__ import annotations

import html
import math
from collections.abc import Mapping, Sequence
from typing import Any

from gait_designer.app.explore.rows import HIGHER_IS_BETTER

#: viridis at 0, ¼, ½, ¾, 1 (matplotlib's colormap, sRGB)
_VIRIDIS = ((68, 1, 84), (59, 82, 139), (33, 145, 140), (94, 201, 98), (253, 231, 37))
_PENDING, _FAILED = "#f1f3f5", "#868e96"
SVG_W, SVG_H, PAD = 320.0, 170.0, 34.0


def metric_text(metric: str, value: Any) -> str:
    """A metric's value in the units people read it in (lengths in mm)."""
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "n/a"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if metric.endswith("_m"):
        return f"{1000 * value:.1f} mm"
    if metric.endswith("_J"):
        return f"{value:.2f} J"
    if metric.endswith("_deg"):
        return f"{value:.1f}°"
    if "ratio" in metric:
        return f"{100 * value:.0f} %"
    return f"{value:.3g}" if isinstance(value, float) else str(value)


def _short(metric: str, value: Any) -> str:
    text = metric_text(metric, value)
    return text.replace(" mm", "").replace(" J", "").replace(" %", "").replace("°", "")


def colour(t: float) -> str:
    """The viridis colour at ``t`` in [0, 1], as ``#rrggbb``."""
    t = min(max(t, 0.0), 1.0) * (len(_VIRIDIS) - 1)
    k = min(int(t), len(_VIRIDIS) - 2)
    f = t - k
    rgb = [round(a + f * (b - a)) for a, b in zip(_VIRIDIS[k], _VIRIDIS[k + 1], strict=True)]
    return "#{:02x}{:02x}{:02x}".format(*rgb)


def _scale(metric: str, rows: Mapping[int, Mapping[str, Any]]):
    """Value → [0, 1] (1 = better) from the worse side's 10th percentile to the best value of the cells so far: a
    few diverged designs (always on the worse side) must not wash out the differences that matter; they take the
    darkest colour."""
    values = sorted(float(r[metric]) for r in rows.values() if isinstance(r.get(metric), (int, float))
                    and not isinstance(r.get(metric), bool) and math.isfinite(float(r[metric])))
    better_high = metric in HIGHER_IS_BETTER
    if not values:
        lo, hi = 0.0, 1.0
    elif better_high:
        lo, hi = _percentile(values, 0.1), values[-1]
    else:
        lo, hi = values[0], _percentile(values, 0.9)

    def t(v: float) -> float:
        u = 0.5 if hi == lo else (v - lo) / (hi - lo)
        return u if better_high else 1.0 - u
    return t


def _percentile(values: Sequence[float], q: float) -> float:
    """The ``q`` quantile of sorted ``values`` (linear between neighbours)."""
    x = q * (len(values) - 1)
    k = min(int(x), len(values) - 2) if len(values) > 1 else 0
    return values[k] if len(values) == 1 else values[k] + (x - k) * (values[k + 1] - values[k])


def infeasible(row: Mapping[str, Any]) -> bool:
    """A design the robot cannot walk as planned: no plan, or its ZMP leaves the support polygon."""
    margin = row.get("zmp_margin_min_m")
    return bool(row.get("error")) or (isinstance(margin, (int, float)) and margin < 0)


def _pick(cell_id: str, index: int) -> str:
    """The click handler: put ``index`` into the Cell input as if typed (React hears the input event)."""
    return ("(function(){var e=document.getElementById('" + cell_id + "');if(!e)return;"
            "var s=Object.getOwnPropertyDescriptor(HTMLInputElement.prototype,'value').set;"
            f"s.call(e,'{index}');e.dispatchEvent(new Event('input',{{bubbles:true}}));}})()")


def _title(axes: Sequence[tuple[str, str]], point: Mapping[str, Any], row: Mapping[str, Any] | None,
           metric: str) -> str:
    where = ", ".join(f"{key} = {value_text(point[key])}{(' ' + unit) if unit else ''}" for key, unit in axes)
    if row is None:
        return f"{where}: planning…"
    if row.get("error"):
        return f"{where}: cannot be planned — {row['error']}"
    outside = ""
    if infeasible(row):
        outside = f"infeasible (ZMP {metric_text('zmp_margin_min_m', -row['zmp_margin_min_m'])} outside the soles) — "
    return f"{where}: {outside}{metric} = {metric_text(metric, row.get(metric))}, warnings {row.get('warnings', 0)}"


def value_text(v: Any) -> str:
    """A parameter's value for people: four significant digits for a number, a choice as it is."""
    return f"{v:.4g}" if isinstance(v, float) else str(v)


def chart_html(*, axes: Sequence[tuple[str, str]], values: Sequence[Sequence[Any]], points: Sequence[Mapping[str, Any]],
               rows: Mapping[int, Mapping[str, Any]], metric: str, cell_id: str) -> str:
    """The chart of a sweep: ``axes`` (key, unit) with their grid ``values``, the ``points`` in index order (the
    first axis slowest), the ``rows`` planned so far by index, the ``metric`` shown."""
    if len(axes) == 2:
        return heat_map(axes=axes, values=values, points=points, rows=rows, metric=metric, cell_id=cell_id)
    return line_plot(axes=axes, values=values, points=points, rows=rows, metric=metric, cell_id=cell_id)


def heat_map(*, axes, values, points, rows, metric: str, cell_id: str) -> str:
    """A table: columns are the first axis, rows the second (largest at the top)."""
    t = _scale(metric, rows)
    nx, ny = len(values[0]), len(values[1])
    head = "".join(f"<th style='font-weight:400;padding:0 2px'>{html.escape(value_text(v))}</th>" for v in values[0])
    body = []
    for iy in reversed(range(ny)):
        cells = [f"<th style='font-weight:400;text-align:right;padding-right:3px'>"
                 f"{html.escape(value_text(values[1][iy]))}</th>"]
        for ix in range(nx):
            i = ix * ny + iy
            cells.append(_cell(i, points[i], rows.get(i), axes, metric, t, cell_id))
        body.append("<tr>" + "".join(cells) + "</tr>")
    x_key, y_key = (html.escape(k + (f" [{u}]" if u else "")) for k, u in axes)
    return ("<div style='font-size:11px;overflow-x:auto'>"
            f"<div style='margin-bottom:2px'><b>{html.escape(metric)}</b> — rows: {y_key}, columns: {x_key}</div>"
            "<table data-chart='heat-map' style='border-collapse:collapse;table-layout:fixed'>"
            + "".join(body) + f"<tr><th></th>{head}</tr></table></div>")


def _cell(i: int, point, row, axes, metric: str, t, cell_id: str) -> str:
    title = html.escape(_title(axes, point, row, metric), quote=True)
    style = "width:2.6em;height:1.6em;text-align:center;cursor:pointer;border:1px solid #fff;"
    if row is None:
        fill, text, fg = _PENDING, "", "#000"
    elif row.get("error") or not isinstance(row.get(metric), (int, float)):
        fill, text, fg = _FAILED, "✕", "#fff"
    else:
        u = t(float(row[metric]))
        fill, text, fg = colour(u), _short(metric, row[metric]), "#000" if u > 0.6 else "#fff"
        if infeasible(row):
            style += "outline:2px solid #e03131;outline-offset:-2px;"
    flag = " data-infeasible='1'" if row is not None and infeasible(row) else ""
    return (f"<td data-cell='{i}'{flag} title='{title}' onclick=\"{_pick(cell_id, i)}\" "
            f"style='{style}background:{fill};color:{fg}'>{html.escape(text)}</td>")


def line_plot(*, axes, values, points, rows, metric: str, cell_id: str) -> str:
    """An SVG: the metric over the one axis, a dot per point (a cross where it cannot be planned)."""
    xs = [float(v) if isinstance(v, (int, float)) else float(k) for k, v in enumerate(values[0])]
    x_lo, x_hi = min(xs), max(xs)
    ys = [float(r[metric]) for r in rows.values() if isinstance(r.get(metric), (int, float))]
    y_lo, y_hi = (min(ys), max(ys)) if ys else (0.0, 1.0)
    if y_hi == y_lo:
        y_lo, y_hi = y_lo - 1e-9 - abs(y_lo) * 0.05, y_hi + 1e-9 + abs(y_hi) * 0.05
    sx = lambda x: PAD + (SVG_W - PAD - 8) * (0.5 if x_hi == x_lo else (x - x_lo) / (x_hi - x_lo))  # noqa: E731
    sy = lambda y: SVG_H - 20 - (SVG_H - 30) * (y - y_lo) / (y_hi - y_lo)                          # noqa: E731
    line, marks = [], []
    for i, x in enumerate(xs):
        row = rows.get(i)
        title = html.escape(_title(axes, points[i], row, metric))
        click = f"onclick=\"{_pick(cell_id, i)}\" data-cell='{i}' style='cursor:pointer'"
        if row is None:
            continue
        if row.get("error") or not isinstance(row.get(metric), (int, float)):
            marks.append(f"<text x='{sx(x):.1f}' y='{SVG_H - 22:.1f}' text-anchor='middle' fill='{_FAILED}' "
                         f"data-infeasible='1' {click}>✕<title>{title}</title></text>")
            continue
        px, py = sx(x), sy(float(row[metric]))
        line.append(f"{px:.1f},{py:.1f}")
        ring = " stroke='#e03131' stroke-width='2' data-infeasible='1'" if infeasible(row) else ""
        marks.append(f"<circle cx='{px:.1f}' cy='{py:.1f}' r='5' fill='{colour(0.45)}'{ring} {click}>"
                     f"<title>{title}</title></circle>")
    key, unit = axes[0]
    labels = (f"<text x='{PAD}' y='{SVG_H - 4}' font-size='10'>{html.escape(value_text(values[0][0]))}</text>"
              f"<text x='{SVG_W - 8}' y='{SVG_H - 4}' font-size='10' text-anchor='end'>"
              f"{html.escape(value_text(values[0][-1]))}</text>"
              f"<text x='{SVG_W / 2}' y='{SVG_H - 4}' font-size='10' text-anchor='middle'>"
              f"{html.escape(key + (f' [{unit}]' if unit else ''))}</text>"
              f"<text x='2' y='12' font-size='10'>{html.escape(metric_text(metric, y_hi))}</text>"
              f"<text x='2' y='{SVG_H - 22}' font-size='10'>{html.escape(metric_text(metric, y_lo))}</text>")
    path = f"<polyline points='{' '.join(line)}' fill='none' stroke='#868e96'/>" if len(line) > 1 else ""
    return (f"<div style='font-size:11px'><b>{html.escape(metric)}</b></div>"
            f"<svg data-chart='line-plot' viewBox='0 0 {SVG_W:.0f} {SVG_H:.0f}' width='100%'>"
            f"{labels}{path}{''.join(marks)}</svg>")
