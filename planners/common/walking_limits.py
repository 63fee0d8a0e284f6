"""A robot's walking limits from its robot.toml ``[limits]`` (the papers' figures), checked against a plan.

``step_length_max_m`` [m]: the longest step the robot is known to take (Furuta et al., Sec. 2: Mk.5 "walks
with a 0.7 s period and a 50 mm maximum step").  A step is the distance from one footprint to the next
along the heading of the first; a plan with a longer one is kept, with a warning that names the limit.  The
papers' figures are rounded (Table 3's 54 mm row gives Mk.5 51 mm steps at its 0.7 s period, the walk the
paper reports), so a step within ``LIMIT_TOLERANCE`` of the limit passes.
"""
from __future__ import annotations

import math
from collections.abc import Sequence

from gait_designer.planners.common.gait import Footprint
from gait_designer.robots import Robot

LIMIT_TOLERANCE = 0.05   # [-] relative: a step up to 5 % beyond a published (rounded) limit passes


def step_lengths(footsteps: Sequence[Footprint]) -> list[float]:
    """Forward distance [m] from each footprint to the next, along the first one's heading."""
    return [math.cos(a.yaw) * (b.x - a.x) + math.sin(a.yaw) * (b.y - a.y) for a, b in zip(footsteps, footsteps[1:])]


def limit_warnings(robot: Robot, footsteps: Sequence[Footprint]) -> list[str]:
    """Warnings for steps beyond the robot's ``[limits] step_length_max_m``."""
    limit = getattr(robot, "limits", {}).get("step_length_max_m")
    if limit is None or len(footsteps) < 2:
        return []
    longest = max(abs(s) for s in step_lengths(footsteps))
    if longest <= limit * (1.0 + LIMIT_TOLERANCE) + 1e-9:
        return []
    return [f"a step of {1000 * longest:.0f} mm is beyond {robot.name}'s {1000 * limit:.0f} mm maximum step "
            f"(robot.toml [limits] step_length_max_m); shorten step_length"]
