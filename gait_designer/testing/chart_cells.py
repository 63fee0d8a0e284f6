"""Reading the Explore chart's HTML back (tests and scripts): each cell's number, tooltip and whether it is marked
infeasible."""
from __future__ import annotations

import html
import re
from dataclasses import dataclass

_CELL = re.compile(r"<(td|circle|text)\b[^>]*\bdata-cell='(\d+)'([^>]*)>", re.S)


@dataclass(frozen=True)
class Cell:
    index: int
    title: str
    infeasible: bool


def cells_of(chart: str) -> list[Cell]:
    """The cells of a heat map (or the points of a line plot) in the order drawn, by their ``data-cell``."""
    out = []
    for m in _CELL.finditer(chart):
        attrs = m.group(0)
        title = re.search(r"title='([^']*)'", attrs)
        if title is None:                               # a line plot's point keeps its tooltip in <title>
            tail = chart[m.end():m.end() + 600]
            inner = re.search(r"<title>(.*?)</title>", tail, re.S)
            text = inner.group(1) if inner else ""
        else:
            text = title.group(1)
        out.append(Cell(index=int(m.group(2)), title=html.unescape(text), infeasible="data-infeasible" in attrs))
    return sorted(out, key=lambda c: c.index)
