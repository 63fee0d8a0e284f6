"""A sweep's table on disk: CSV or Parquet by the file's extension, written whole or not at all.

Both are files pandas reads (``pandas.read_csv``, ``pandas.read_parquet``):
one row per design, the columns of :func:`.rows.columns_of`.  In CSV an
empty cell is a missing value (a metric of a design that failed), booleans
are ``True``/``False`` and numbers keep their full precision (``repr``).
"""
from __future__ import annotations

import csv
import io
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from gait_designer.app.errors import ExploreError
from gait_designer.app.fileio import write_atomic

FORMATS = {".csv": "csv", ".parquet": "parquet", ".pq": "parquet"}


def table_format(path: Path, flag: str = "--out") -> str:
    """``csv`` or ``parquet`` from the extension; :class:`ExploreError` (naming ``flag``) for another."""
    fmt = FORMATS.get(path.suffix.lower())
    if fmt is None:
        raise ExploreError(f"{flag} {path}: name the table .csv or .parquet (the format follows the extension)")
    return fmt


def table_bytes(rows: Sequence[Mapping[str, Any]], columns: Sequence[str], fmt: str) -> bytes:
    """The table of ``rows`` (missing keys are missing values) as CSV or Parquet bytes."""
    if fmt == "csv":
        text = io.StringIO()
        writer = csv.writer(text, lineterminator="\n")
        writer.writerow(columns)
        for row in rows:
            writer.writerow(["" if row.get(c) is None else _cell(row[c]) for c in columns])
        return text.getvalue().encode("utf-8")
    import pyarrow as pa
    import pyarrow.parquet as pq

    table = pa.table({c: pa.array([row.get(c) for row in rows]) for c in columns})
    buf = io.BytesIO()
    pq.write_table(table, buf)
    return buf.getvalue()


def write_table(path: Path, rows: Sequence[Mapping[str, Any]], columns: Sequence[str]) -> Path:
    """Write the table to ``path`` atomically, in the format its extension names."""
    return write_atomic(path, table_bytes(rows, columns, table_format(path)))


def _cell(value: Any) -> str:
    return repr(value) if isinstance(value, float) else str(value)
