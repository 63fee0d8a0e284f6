"""The walking-pattern planners, by name, and where each equation and figure of the papers lives.

Each planner module defines ``PLANNER = Planner(...)`` (:mod:`.common.planner`):
its name, a one-line summary, its parameter specification and a
``run(robot, params, ctx) -> Motion`` function.  :func:`plan` validates the
parameters, runs the planner and evaluates the motion with the shared metrics
(:mod:`.common.evaluate`), so every planner's ZMP and metrics come from the
same code.

Folders: ``kurazume/`` (Kurazume et al., straight-legged walking), ``furuta/``
(Furuta et al., the ESYS humanoids), ``kajita/`` (Kajita et al. 2003, preview
control), ``common/`` (gait types, parameters, footsteps, polynomials, support
polygon, evaluation).  :data:`PAPER_MAP` sends every equation, figure and
table of the papers to the function that implements or draws it; the full
citations are in ``docs/references.md``, the derivations in
``docs/planner-math.md``.
"""
from __future__ import annotations

import importlib
import importlib.util
import threading
import time
from collections.abc import Callable, Mapping
from typing import TYPE_CHECKING, Any

from gait_designer.planners.common.context import PlanContext, Progress
from gait_designer.planners.common.default_search import searched_plan
from gait_designer.planners.common.gait import Footprint, GaitPlan, Motion
from gait_designer.planners.common.params import SHARED, Param, resolve
from gait_designer.planners.common.planner import Planner
from gait_designer.planners.errors import (
    InfeasiblePlanError,
    ParamError,
    PlanCancelled,
    PlannerError,
    PresetError,
    UnknownPlannerError,
)

if TYPE_CHECKING:
    from gait_designer.robots import Robot

PLANNER_MODULES: dict[str, str] = {
    "sway": "gait_designer.planners.kurazume.sway",
    "straight": "gait_designer.planners.kurazume.straight",
    "vip": "gait_designer.planners.furuta.vip",
    "final-states": "gait_designer.planners.furuta.final_states",
    "double-support": "gait_designer.planners.furuta.double_support",
    "multiphase": "gait_designer.planners.furuta.multiphase",
    "preview": "gait_designer.planners.kajita.preview",
}

_K = "gait_designer.planners.kurazume."
_F = "gait_designer.planners.furuta."
_J = "gait_designer.planners.kajita."
_R = "gait_designer.robots."
_FIG = "scripts."

#: "paper, equation / figure / table" → "module.function" that implements (or, for a figure, draws) it.
PAPER_MAP: dict[str, str] = {
    # Kurazume et al., Straight Legged Walking of a Biped Robot
    "Kurazume Eqs. 1-6": _K + "sway_compensation.sway_compensation",
    "Kurazume Fig. 3": _K + "sway_compensation.sway_compensation",
    "Kurazume Eqs. 4-6 (one segment)": _K + "sway_segment.SwaySegment",
    "Kurazume Eqs. 7-8": _R + "zmp.multibody_zmp",
    "Kurazume Eqs. 9-16": _K + "convergent.converge",
    "Kurazume Eq. 15": _K + "rectification.rectification",
    "Kurazume Eq. 17": _R + "indices.knee_stretch_index",
    "Kurazume Eq. 18": _R + "indices.knee_torque_index",
    "Kurazume Eq. 19": _K + "rectification.smooth_toward",
    "Kurazume Eq. 19 (on the support knee)": _K + "stance_knee.smooth_free",
    "Kurazume Sec. IV (height control)": _K + "height_control.StretchControl",
    "Kurazume Eq. 20": _K + "waist_height.knee_bound_heights",
    "Kurazume Eq. 21": _K + "waist_height.reach_heights",
    "Kurazume Eqs. 20-21 (IK)": _R + "ik.leg_ik",
    "Kurazume Fig. 6": _K + "cog_probes.probe_moves",
    "Kurazume Fig. 8": _K + "sway.run",
    "Kurazume Figs. 9-16": _K + "straight.run",
    "Kurazume Fig. 10 (plot)": _FIG + "figs_kurazume.fig10",
    "Kurazume Fig. 11 (plot)": _FIG + "figs_kurazume.fig11",
    "Kurazume Fig. 12 (plot)": _FIG + "figs_kurazume.fig12",
    "Kurazume Fig. 13 (plot)": _FIG + "figs_kurazume.fig13",
    "Kurazume Fig. 14 (plot)": _FIG + "figs_kurazume.fig14",
    "Kurazume Fig. 15 (plot)": _FIG + "figs_kurazume.fig15",
    "Kurazume Fig. 16 (plot)": _FIG + "figs_kurazume.fig16",
    "Kurazume Table I (plot)": _FIG + "figs_kurazume.table1",
    "Kurazume Table I (the paper's joules)": _K + "table1.paper_energy_cycle",
    "Both papers' numbers beside ours (fidelity.md)": _FIG + "fidelity.measure",
    # Furuta et al., the ESYS humanoids Mk.1-Mk.5, strategies I-IV
    "Furuta Eq. 2": _F + "five_link.mass_matrix",
    "Furuta Eqs. 3-4": _R + "constrained_dynamics.constrained_acceleration",
    "Furuta Eq. 5": _R + "constrained_dynamics.impact",
    "Furuta Eq. 5 (5-link, strategy II's support exchange)": _F + "touchdown.touchdown_rates",
    "Furuta Eqs. 10-11": _F + "five_link.constrained_configuration",
    "Furuta Eq. 11": _F + "five_link.swing_flexion",
    "Furuta Eqs. 12-14": _F + "five_link.eq13",
    "Furuta Eq. 15": _F + "five_link.theta1",
    "Furuta Eqs. 18-20": _F + "five_link.k_constants",
    "Furuta Eq. 23": _F + "five_link.required_initial_speed",
    "Furuta Eq. 24": _F + "five_link.kick_gain",
    "Furuta Eqs. 25-28": _F + "lateral_pendulum.pendulum_roll",
    "Furuta Eqs. 26-27": _F + "lateral_pendulum.leg_rolls",
    "Furuta Eq. 29": "gait_designer.planners.common.polynomials.cubic",
    "Furuta Eqs. 30-32, Table 2": _F + "lateral_pendulum.stamping_roll",
    "Furuta Table 3": _F + "final_state_steps.table_to_b1",
    "Furuta Eq. 35": _F + "transition_momentum.collision_rate",
    "Furuta Eqs. 36-40": _F + "transition_momentum.momentum_bounds",
    "Furuta Sec. 3.4, strategy I, Figs. 20, 22": _F + "vip.run",
    "Furuta Sec. 3.5, strategy II, Fig. 24": _F + "final_states.run",
    "Furuta Sec. 3.6, strategy III, Fig. 25": _F + "double_support.run",
    "Furuta Sec. 3.7, strategy IV, Fig. 26": _F + "multiphase.run",
    "Furuta Fig. 20 (plot)": _FIG + "figs_furuta.fig20",
    "Furuta Fig. 22 (plot)": _FIG + "figs_furuta.fig22",
    "Furuta Fig. 24 (plot)": _FIG + "figs_furuta.fig24",
    "Furuta Fig. 25 (plot)": _FIG + "figs_furuta.fig25",
    "Furuta Fig. 26 (plot)": _FIG + "figs_furuta.fig26",
    # Kajita et al. 2003, ZMP preview control (the reference)
    "Kajita cart-table model": _J + "cart_table_preview.cart_table",
    "Kajita preview gains": _J + "cart_table_preview.preview_gains",
    "Kajita preview control": _J + "cart_table_preview.simulate",
    "Kajita two-stage preview": _J + "preview.two_stage_preview",
}


def get_planner(name: str) -> Planner:
    """The planner called ``name``; raises :class:`UnknownPlannerError` with the known names."""
    module = PLANNER_MODULES.get(name)
    if module is None:
        raise UnknownPlannerError(f"unknown planner '{name}'; use one of: {', '.join(available_planners())}")
    return importlib.import_module(module).PLANNER


def available_planners() -> list[str]:
    """Names of the planners, in the CONTRACT's order."""
    return list(PLANNER_MODULES)


def all_planners() -> list[Planner]:
    """Every planner, in the CONTRACT's order."""
    return [get_planner(name) for name in available_planners()]


def _check_planner_defaults(robot: Robot) -> None:
    """A robot.toml ``[defaults.<name>]`` or ``[paper.<name>]`` table must name a planner (a misspelt one would be
    silently unused)."""
    for table, attr in (("defaults", "planner_defaults"), ("paper", "paper_defaults")):
        unknown = sorted(set(getattr(robot, attr, {})) - set(PLANNER_MODULES))
        if unknown:
            raise ParamError(f"{robot.toml_path}: key '{table}.{unknown[0]}': no planner is called "
                             f"'{unknown[0]}'; planners: {', '.join(PLANNER_MODULES)}")


def plan(robot: Robot | str, planner: str | Planner, values: Mapping[str, Any] | None = None, *,
         on_progress: Callable[[Progress], None] | None = None,
         cancel: threading.Event | None = None) -> GaitPlan:
    """Plan a walk: validate ``values`` against the planner's parameters, run it, evaluate the motion.

    ``robot`` is a :class:`~gait_designer.robots.Robot` or a name/path for
    :func:`~gait_designer.robots.load_robot`.  Raises
    :class:`~gait_designer.planners.errors.ParamError` for bad parameters,
    :class:`~gait_designer.planners.errors.PlanCancelled` when ``cancel`` is set meanwhile.
    """
    from gait_designer.planners.common.evaluate import evaluate
    from gait_designer.robots import Robot, load_robot

    if not isinstance(robot, Robot):
        robot = load_robot(robot)
    spec = planner if isinstance(planner, Planner) else get_planner(planner)
    _check_planner_defaults(robot)
    start = time.perf_counter()
    params = resolve(spec.params, values, robot=robot, planner=spec.name)
    reused = searched_plan(robot, spec.name, params)
    if reused is not None:          # the search for the robot's defaults has just made this very plan
        reused.metrics["plan_time_s"] = time.perf_counter() - start
        return reused
    ctx = PlanContext(on_progress=on_progress, cancel=cancel)
    motion = spec.run(robot, params, ctx)
    ctx.check()
    result = evaluate(robot, motion, planner=spec.name, params=params)
    result.metrics["plan_time_s"] = time.perf_counter() - start
    return result


__all__ = [
    "PAPER_MAP", "PLANNER_MODULES", "SHARED", "Footprint", "GaitPlan", "InfeasiblePlanError", "Motion", "Param",
    "ParamError", "PlanCancelled", "PlanContext", "Planner", "PlannerError", "PresetError", "Progress",
    "UnknownPlannerError", "all_planners", "available_planners", "get_planner", "plan", "resolve",
]
