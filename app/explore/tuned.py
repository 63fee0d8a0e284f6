"""The best design of a search as a ``gait-preset/1`` preset the designer and ``--preset`` load."""
from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from gait_designer.planners import get_planner
from gait_designer.planners.common.presets import Preset


def tuned_preset(*, robot_label: str, planner: str, spec: Any, best: Mapping[str, Any]) -> Preset:
    """A preset of every parameter of the ``best`` row, named after the search (objectives and constraints)."""
    names = [p.name for p in get_planner(planner).params]
    params = {k: best[k] for k in names if k in best}
    goals = ", ".join(f"{o.direction} {o.metric} = {_fmt(best.get(o.metric))}" for o in spec.objectives)
    cons = "; subject to " + ", ".join(c.describe() for c in spec.constraints) if spec.constraints else ""
    varied = ", ".join(f"{a.key} = {_fmt(best.get(a.key))}" for a in spec.axes)
    return Preset(robot=robot_label, planner=planner, params=params,
                  name=f"tuned {planner} on {robot_label}: {', '.join(o.metric for o in spec.objectives)}",
                  description=f"{goals}{cons}; {varied} (trial index {best['index']} of {spec.budget} trials, "
                              f"seed {spec.seed})")


def _fmt(value: Any) -> str:
    return f"{value:.6g}" if isinstance(value, float) else str(value)
