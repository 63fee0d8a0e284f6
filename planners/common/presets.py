"""``gait-preset/1`` documents: a robot, a planner and its parameters.

``{"schema": "gait-preset/1", "robot": ..., "planner": ..., "params": {...}}``
— what the designer's "Save preset" writes and "Load preset", ``--preset``
read.  Optional keys: ``"name"`` and ``"description"`` (shown in the GUI).
"""
from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from gait_designer.planners import get_planner
from gait_designer.planners.common.params import canonical, resolve
from gait_designer.planners.errors import ParamError, PlannerError, PresetError

PRESET_SCHEMA = "gait-preset/1"
MAX_PRESET_BYTES = 64 * 1024


@dataclass(frozen=True)
class Preset:
    """A parsed ``gait-preset/1`` document; ``extra`` keeps the keys this version does not know; ``notes`` says
    what was read differently from how it is written (a parameter under an older name, :func:`canonical`)."""

    robot: str
    planner: str
    params: dict[str, Any]
    name: str = ""
    description: str = ""
    extra: dict[str, Any] = field(default_factory=dict)
    notes: tuple[str, ...] = ()

    def to_json(self) -> dict[str, Any]:
        """The preset as a ``gait-preset/1`` document (``extra`` keys are not written)."""
        doc: dict[str, Any] = {"schema": PRESET_SCHEMA, "robot": self.robot, "planner": self.planner,
                               "params": dict(self.params)}
        if self.name:
            doc["name"] = self.name
        if self.description:
            doc["description"] = self.description
        return doc


def parse_preset(data: bytes | str | dict[str, Any], *, source: str = "preset") -> Preset:
    """Validate a preset document (bytes, text or parsed JSON); raise :class:`PresetError` saying what to fix.

    The planner and every parameter are checked against the planner's
    specification (unknown names and out-of-range values are refused); the
    robot name is kept as given (the caller loads it).
    """
    if isinstance(data, (bytes, bytearray)):
        if len(data) > MAX_PRESET_BYTES:
            raise PresetError(f"{source}: {len(data)} bytes is too large for a preset (at most {MAX_PRESET_BYTES})")
        try:
            data = data.decode("utf-8")
        except UnicodeDecodeError:
            raise PresetError(f"{source}: not UTF-8 text; a preset is a JSON file") from None
    if isinstance(data, str):
        if len(data) > MAX_PRESET_BYTES:
            raise PresetError(f"{source}: too large for a preset (at most {MAX_PRESET_BYTES} bytes)")
        try:
            data = json.loads(data)
        except json.JSONDecodeError as exc:
            raise PresetError(f"{source}: not valid JSON ({exc.msg} at line {exc.lineno}); "
                              "save a preset from the designer to see the format") from None
    if not isinstance(data, dict):
        raise PresetError(f"{source}: expected a JSON object with schema, robot, planner and params")
    if data.get("schema") != PRESET_SCHEMA:
        raise PresetError(f"{source}: key 'schema' must be \"{PRESET_SCHEMA}\", got {data.get('schema')!r}")
    for key in ("robot", "planner"):
        if not isinstance(data.get(key), str) or not data[key]:
            raise PresetError(f"{source}: key '{key}' must be a non-empty string")
    params = data.get("params", {})
    if not isinstance(params, dict):
        raise PresetError(f"{source}: key 'params' must be an object of parameter values")
    try:
        spec = get_planner(data["planner"])
        resolve(spec.params, params, planner=spec.name)
        current = canonical(spec.params, params, planner=spec.name)
    except (ParamError, PlannerError) as exc:
        raise PresetError(f"{source}: {exc}") from None
    renamed = [f"{old} (now {new})" for old, new in zip(params, current) if old != new]
    notes = (f"{source} names {', '.join(renamed)}: read under the current name{'s' if len(renamed) > 1 else ''}, "
             "with the same meaning",) if renamed else ()
    extra = {k: v for k, v in data.items() if k not in ("schema", "robot", "planner", "params", "name", "description")}
    return Preset(robot=data["robot"], planner=data["planner"], params=current,
                  name=str(data.get("name", "")), description=str(data.get("description", "")), extra=extra,
                  notes=notes)


def read_preset(path: str | Path) -> Preset:
    """Read a preset file; unreadable or malformed files raise :class:`PresetError`."""
    path = Path(path)
    try:
        size = path.stat().st_size
        if size > MAX_PRESET_BYTES:
            raise PresetError(f"{path}: {size} bytes is too large for a preset (at most {MAX_PRESET_BYTES})")
        data = path.read_bytes()
    except OSError as exc:
        raise PresetError(f"{path}: cannot read ({exc.strerror}); check the path") from None
    return parse_preset(data, source=str(path))
