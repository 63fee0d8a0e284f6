"""What the server hands each session: the shared, read-only parts of a running designer."""
from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass

from gait_designer.app.class_board import ClassBoard
from gait_designer.app.playback import Ticker
from gait_designer.app.robot_catalog import RobotCatalog
from gait_designer.app.sim_jobs import SimulationPool
from gait_designer.app.worker import PlanningPool
from gait_designer.planners.common.presets import Preset


@dataclass(frozen=True)
class SessionContext:
    """Everything a session needs from its server, and nothing else (sessions never see the server).

    ``robots``: the robots offered, by dropdown label; ``planners``: the
    planner names offered; ``presets``: built-in presets by name;
    ``help_topics``: help pages by title; ``pool``: the planning pool all
    sessions share; ``ticker``: the playback clock thread; ``connected(key)``:
    whether the browser tab with client id ``key`` is still connected;
    ``simulator``: the physics-check worker all sessions share (None: no checks);
    ``board``: the class board of tuned designs, shown in ``--shared`` mode (None: not shown).
    """

    robots: RobotCatalog
    planners: tuple[str, ...]
    presets: Mapping[str, Preset]
    help_topics: Mapping[str, str]
    pool: PlanningPool
    ticker: Ticker
    connected: Callable[[int], bool]
    simulator: SimulationPool | None = None
    board: ClassBoard | None = None
