"""Walking-pattern planners of the Kurazume and Furuta papers, and the reference preview control."""
from .context import PlanContext, Progress
from .errors import InfeasiblePlanError, ParamError, PlanCancelled, PlannerError, PresetError, UnknownPlannerError
from .gait import Footstep, GaitPlan, Motion
from .params import SHARED, Param, resolve
from .registry import Planner, all_planners, available_planners, get_planner, plan

__all__ = [
    "Footstep", "GaitPlan", "InfeasiblePlanError", "Motion", "Param", "ParamError", "PlanCancelled",
    "PlanContext", "Planner", "PlannerError", "PresetError", "Progress", "SHARED", "UnknownPlannerError",
    "all_planners", "available_planners", "get_planner", "plan", "resolve",
]
