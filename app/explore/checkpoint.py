"""A sweep's checkpoint: the rows finished so far, one JSON line each, beside the table being made.

``TABLE.checkpoint.jsonl`` starts with a header line naming the sweep
(``{"checkpoint": "gait-sweep/1", "sweep": {...}}``: robot and its files'
hash, planner, axes, fixed values, sampling, simulation); each finished row
is appended as one line and flushed.  An interrupted sweep run again with the
same arguments skips the rows already there; a checkpoint of another sweep
is refused (it would mix two sweeps in one table), but one that holds no row
yet is replaced.  A last line cut short by the interruption is ignored.  The file is removed once the table is written.
"""
from __future__ import annotations

import json
from pathlib import Path
from typing import IO, Any

from gait_designer.app.errors import ExploreError

SCHEMA = "gait-sweep/1"


def checkpoint_path(out: Path) -> Path:
    return out.with_name(out.name + ".checkpoint.jsonl")


def load_rows(path: Path, sweep: dict[str, Any]) -> list[dict[str, Any]]:
    """The rows of ``path`` if it is a checkpoint of ``sweep`` (none when it does not exist)."""
    if not path.is_file():
        return []
    lines = path.read_text().splitlines()
    try:
        header = json.loads(lines[0]) if lines else {}
    except json.JSONDecodeError:
        header = {}
    if len(lines) <= 1 and header.get("sweep") != sweep:      # stopped before its first row: start afresh
        path.unlink()
        return []
    if header.get("checkpoint") != SCHEMA or header.get("sweep") != sweep:
        raise ExploreError(f"{path} is the checkpoint of another sweep; give the same arguments to resume it, or "
                           "delete the file to start afresh")
    rows = []
    for line in lines[1:]:
        try:
            rows.append(json.loads(line))
        except json.JSONDecodeError:       # the line being written when the sweep stopped
            continue
    return rows


class CheckpointWriter:
    """Appends rows to the checkpoint at ``path`` (writing the header first when the file is new)."""

    def __init__(self, path: Path, sweep: dict[str, Any]):
        self.path = path
        fresh = not path.is_file()
        cut = not fresh and not path.read_bytes().endswith(b"\n")
        self._file: IO[str] = path.open("a", encoding="utf-8")
        if cut:
            self._file.write("\n")              # end the line the interruption cut short
        if fresh:
            self._write({"checkpoint": SCHEMA, "sweep": sweep})

    def add(self, row: dict[str, Any]) -> None:
        self._write(row)

    def _write(self, obj: dict[str, Any]) -> None:
        self._file.write(json.dumps(obj, separators=(",", ":")) + "\n")
        self._file.flush()

    def close(self) -> None:
        self._file.close()
