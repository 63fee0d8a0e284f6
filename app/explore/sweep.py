"""A sweep: every point of a grid or a sample planned into one table, checkpointed as it goes.

:func:`sweep_designs` turns a :class:`SweepSpec` into :class:`.rows.Design`
values (index = the point's place: row-major over the grid, the last axis
fastest; or the sample's order); :func:`run_sweep` computes the rows not in
the checkpoint on a runner (:mod:`.runners`) and returns them all, sorted by
index.  The same spec gives the same rows on any runner (but the wall time
``plan_time_s``).
"""
from __future__ import annotations

import hashlib
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from gait_designer.app.explore.checkpoint import CheckpointWriter, load_rows
from gait_designer.app.explore.robot_bundle import RobotSource
from gait_designer.app.explore.rows import Design
from gait_designer.app.explore.runners import Runner
from gait_designer.app.explore.space import Axis, grid_points, sample_points


@dataclass(frozen=True)
class SweepSpec:
    """A sweep: ``planner`` on the robot at ``source``, the ``axes`` varied over ``fixed`` values; a grid, or
    ``samples`` points of ``sampling`` (``sobol``/``random``) with ``seed``; optionally simulated."""

    source: RobotSource
    planner: str
    axes: tuple[Axis, ...]
    fixed: Mapping[str, Any] = field(default_factory=dict)
    samples: int | None = None
    sampling: str = "sobol"
    seed: int = 0
    simulate: bool = False
    rate_hz: float = 50.0
    compensation: bool = True

    def points(self) -> list[dict[str, Any]]:
        if self.samples is None:
            return grid_points(self.axes)
        return sample_points(self.axes, self.samples, method=self.sampling, seed=self.seed)

    def fingerprint(self, robot_files: Mapping[str, bytes]) -> dict[str, Any]:
        """What makes two sweeps the same (the checkpoint's header): every setting and the robot's files' hash."""
        digest = hashlib.sha256()
        for name in sorted(robot_files):
            digest.update(name.encode() + b"\0" + robot_files[name] + b"\0")
        return {"robot": self.source.ref, "robot_sha256": digest.hexdigest(), "planner": self.planner,
                "axes": [a.exact() for a in self.axes], "fixed": {k: self.fixed[k] for k in sorted(self.fixed)},
                "samples": self.samples, "sampling": self.sampling if self.samples else "grid", "seed": self.seed,
                "simulate": self.simulate, "rate_hz": self.rate_hz, "compensation": self.compensation}


def sweep_designs(spec: SweepSpec) -> list[Design]:
    """The designs of ``spec``, in index order."""
    return [Design(index=i, robot=spec.source, planner=spec.planner, values={**spec.fixed, **point},
                   simulate=spec.simulate, rate_hz=spec.rate_hz, compensation=spec.compensation)
            for i, point in enumerate(spec.points())]


def run_sweep(spec: SweepSpec, runner: Runner, *, checkpoint: Path | None = None,
              fingerprint: dict[str, Any] | None = None, resumed: Sequence[dict[str, Any]] | None = None,
              on_row: Callable[[dict[str, Any]], None] | None = None) -> list[dict[str, Any]]:
    """Every row of the sweep, sorted by index: those in ``checkpoint`` (a checkpoint of ``fingerprint``; its rows
    ``resumed`` when the caller has read them already) and the rest computed by ``runner``, each appended to the
    checkpoint as it finishes and passed to ``on_row``."""
    designs = sweep_designs(spec)
    done: dict[int, dict[str, Any]] = {}
    if checkpoint is not None:
        if resumed is None:
            resumed = load_rows(checkpoint, fingerprint or {})
        done = {int(r["index"]): r for r in resumed if "index" in r}
    todo = [d for d in designs if d.index not in done]
    writer = CheckpointWriter(checkpoint, fingerprint or {}) if checkpoint is not None else None
    try:
        for row in runner.rows(todo):
            done[int(row["index"])] = row
            if writer is not None:
                writer.add(row)
            if on_row is not None:
                on_row(row)
    finally:
        if writer is not None:
            writer.close()
    return [done[i] for i in sorted(done)]
