"""The reference planner ``preview``: ZMP preview control with the multi-body second stage.

Kajita et al., "Biped walking pattern generation by using preview control of
zero-moment point", ICRA 2003, on the same footstep plan and ZMP reference as
``sway`` (:func:`planners.common.footsteps.footsteps_from_params`,
:func:`planners.kurazume.sway_compensation.sway_compensation`, the same sway width
default and the same waist orientation):

1. **Stage 1**: the COG (x and y, constant height z_c) from the preview
   servo on the cart-table model,
   ``u = −G_I Σ e − G_x x − Σ_j G_p(j) p_ref(k+j)`` ((C4) of
   :mod:`planners.kajita.cart_table_preview`).
2. The joint trajectory that realises this COG on the multi-body model
   (:func:`robots.ik.com_ik`) and its ZMP from the joints themselves
   (Kurazume Eqs. 7–8, :func:`robots.zmp.multibody_zmp`).
3. **Stage 2** (the paper's pattern generation for the multi-body model):
   the multi-body ZMP error ``Δp_ref = p_ref − p_multibody`` is the reference
   of a second preview servo on the same cart-table model; its output Δx
   (from rest at 0) is added to the COG, ``x ← x + Δx``, and the joints are
   solved again.  The multi-body ZMP answers a COG change nearly as the
   cart-table ZMP does, so one pass removes most of the error.  The paper
   makes one pass (``second_stage = 1``); more passes repeat step 3 on the
   error left, 0 stops after stage 1.

Per-stage ZMP errors: ``Motion.history`` holds the max multi-body ZMP error
[m] after stage 1 and after each pass of stage 2; ``Motion.info["stages"]``
the rms and max of each.
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from gait_designer.planners.common.context import PlanContext
from gait_designer.planners.common.footsteps import Footsteps, footsteps_from_params
from gait_designer.planners.common.gait import Motion
from gait_designer.planners.common.params import Param, shared
from gait_designer.planners.common.planner import Planner
from gait_designer.planners.kajita.cart_table_preview import (
    DEFAULT_HORIZON,
    DEFAULT_Q_E,
    PreviewGains,
    preview_gains,
    simulate,
)
from gait_designer.planners.kurazume.convergent import base_rotations, shortfall_warnings
from gait_designer.planners.kurazume.sway import STEP_PERIOD, SWAY_WIDTH, reference_excursion
from gait_designer.planners.kurazume.sway_compensation import sway_compensation
from gait_designer.robots import Robot
from gait_designer.robots.ik import com_ik
from gait_designer.robots.kinematics import kinematic_tree
from gait_designer.robots.zmp import multibody_zmp

SHORTFALL_WARN = 1e-4  # [m] legs short of their target by more than this are reported
DEFAULT_R = 1e-8       # [s⁶/m²]; see the help of the parameter ``r``
MAX_PASSES = 10        # [count] largest number of passes of the second stage

PARAMS: tuple[Param, ...] = (
    shared("n_steps"),
    shared("step_length"),
    STEP_PERIOD,
    SWAY_WIDTH,
    shared("com_height"),
    shared("double_support_ratio"),
    shared("swing_height"),
    shared("turn"),
    shared("dt"),
    Param("preview_horizon", "Preview horizon", DEFAULT_HORIZON, 0.1, 4.0, 0.05, "s",
          "how far ahead the controller reads the ZMP reference (Kajita et al.: 1.6 s)", scale="time"),
    Param("q_e", "ZMP error weight", DEFAULT_Q_E, 0.01, 100.0, 0.01, "1/m²",
          "weight Q_e on the ZMP error in the cost of the preview servo; only the ratio r/q_e matters"),
    Param("r", "Jerk weight", DEFAULT_R, 1e-10, 1e-2, 1e-10, "s⁶/m²",
          "weight R on the change of jerk in the cost of the preview servo; smaller follows the ZMP reference "
          "more tightly. Kajita et al. use 1e-6 for a robot with its COG at 0.81 m and a 5 ms step; for a COG at "
          "0.15-0.3 m and a 10 ms step the same tightness needs a much smaller weight"),
    Param("second_stage", "Second stage", 1, 0, MAX_PASSES, 1, "",
          "passes of the second stage, which feeds the multi-body ZMP error back through a second preview "
          "controller (Kajita et al.: 1; 0 = single mass only)", integer=True),
)


@dataclass
class TwoStageResult:
    """What :func:`two_stage_preview` produces on a time grid of N samples.

    ``com`` (N,3) the COG given to the IK [m]; ``base`` (N,7), ``q`` (N,J)
    the joint trajectory; ``zmp`` (N,2) its multi-body ZMP [m];
    ``zmp_stage1`` (N,2) the multi-body ZMP after stage 1; ``zmp_cart_table``
    (N,2) the cart-table ZMP of stage 1; ``correction`` (N,2) the summed COG
    correction of stage 2 (zeros without it); ``shortfall`` side → (N,) how
    far [m] each leg falls short of its sole target; ``stages`` the ZMP
    errors [m] after stage 1 and after stage 2; ``history`` the max error
    after stage 1 and after each pass.
    """

    com: np.ndarray
    base: np.ndarray
    q: np.ndarray
    zmp: np.ndarray
    zmp_stage1: np.ndarray
    zmp_cart_table: np.ndarray
    correction: np.ndarray
    shortfall: dict[str, np.ndarray]
    stages: dict[str, dict[str, Any]]
    history: list[float]


def zmp_errors(zmp: np.ndarray, ref: np.ndarray) -> dict[str, float]:
    """rms and max over the samples of |zmp − ref|, both (N,2) [m]."""
    e = np.linalg.norm(np.asarray(zmp) - np.asarray(ref), axis=1)
    return {"zmp_error_rms_m": float(np.sqrt(np.mean(e ** 2))), "zmp_error_max_m": float(e.max())}


def _joints(robot: Robot, com: np.ndarray, feet: Mapping[str, np.ndarray], dt: float, base_rot: np.ndarray | None
            ) -> tuple[np.ndarray, np.ndarray, dict[str, np.ndarray], np.ndarray]:
    """Waist, joints, the legs' shortfall (side → (N,) [m]) and the multi-body ZMP for a COG path (N,3)."""
    base, q, shortfall = com_ik(robot, com, feet, base_rot=base_rot)
    return base, q, shortfall, multibody_zmp(robot, base, q, dt)


def two_stage_preview(robot: Robot, zmp_ref: np.ndarray, feet: Mapping[str, np.ndarray], gains: PreviewGains, *,
                      passes: int = 1, base_rot: np.ndarray | None = None,
                      ctx: PlanContext | None = None) -> TwoStageResult:
    """Kajita's two-stage scheme (module docstring) for the reference ZMP ``zmp_ref`` (N,2) [m] sampled every
    ``gains.dt`` seconds, the feet ``feet`` (side → (N,4) sole x y z yaw) and the COG at ``gains.com_height``.

    The robot starts at rest with its COG over ``zmp_ref[0]``.  ``passes``
    of stage 2 (0: none); ``base_rot`` (N,3,3) the waist orientation
    (default: upright, facing the mean yaw of the feet).
    """
    ctx = ctx or PlanContext()
    dt, z_c = gains.dt, gains.com_height
    zmp_ref = np.asarray(zmp_ref, dtype=float)
    n = zmp_ref.shape[0]
    height = np.full((n, 1), z_c)

    stage1 = simulate(zmp_ref, gains)
    com = np.hstack((stage1.x, height))
    base, q, short, zmp = _joints(robot, com, feet, dt, base_rot)
    zmp_stage1 = zmp
    cart_table_error = zmp_errors(stage1.zmp, zmp_ref)["zmp_error_max_m"]
    stages: dict[str, dict[str, Any]] = {"stage1": {**zmp_errors(zmp, zmp_ref),
                                                    "cart_table_zmp_error_max_m": cart_table_error}}
    history = [stages["stage1"]["zmp_error_max_m"]]
    ctx.report(1.0 / (passes + 1), "stage 1: preview control of the cart-table model", iteration=0,
               zmp_error=history[0])
    correction = np.zeros((n, 2))
    for k in range(1, int(passes) + 1):
        correction = correction + simulate(zmp_ref - zmp, gains, start=np.zeros(2)).x
        com = np.hstack((stage1.x + correction, height))
        base, q, short, zmp = _joints(robot, com, feet, dt, base_rot)
        history.append(zmp_errors(zmp, zmp_ref)["zmp_error_max_m"])
        ctx.report((k + 1) / (passes + 1), f"stage 2, pass {k}: max multi-body ZMP error {history[-1] * 1000:.2f} mm",
                   iteration=k, zmp_error=history[-1])
    if passes > 0:
        stages["stage2"] = {**zmp_errors(zmp, zmp_ref), "passes": int(passes),
                            "cog_correction_max_m": float(np.linalg.norm(correction, axis=1).max())}
    return TwoStageResult(com=com, base=base, q=q, zmp=zmp, zmp_stage1=zmp_stage1, zmp_cart_table=stage1.zmp,
                          correction=correction, shortfall=short, stages=stages, history=history)


def reference_warnings(robot: Robot, fs: Footsteps, zmp_ref: np.ndarray, params: Mapping[str, Any]) -> list[str]:
    """A hint when the reference ZMP itself leaves the support polygon (no controller can then keep it inside)."""
    out = reference_excursion(robot, fs, zmp_ref, float(params["com_height"]))
    if out is None:
        return []
    depth, t, hint = out
    return [f"the reference ZMP leaves the support polygon by {depth * 1000:.1f} mm at t={t:.2f} s; "
            f"sway_width≈{hint:.3f} m keeps it nearest the sole centres"]


def planner_gains(robot: Robot, params: Mapping[str, Any]) -> PreviewGains:
    """The (cached) preview gains for a planner's parameters, with the robot model's gravity."""
    return preview_gains(float(params["dt"]), float(params["com_height"]), horizon=float(params["preview_horizon"]),
                         q_e=float(params["q_e"]), r=float(params["r"]), gravity=kinematic_tree(robot).gravity)


def run(robot: Robot, params: dict[str, Any], ctx: PlanContext) -> Motion:
    """Plan a walk by two-stage ZMP preview control on the footsteps and ZMP reference of ``sway``."""
    z_c = float(params["com_height"])
    fs = footsteps_from_params(params, robot.tread)
    sway = sway_compensation(fs, com_height=z_c, sway_width=float(params["sway_width"]),
                             sole=(robot.sole_length, robot.sole_width))
    zmp_ref = sway.zmp
    gains = planner_gains(robot, params)
    ctx.check()
    res = two_stage_preview(robot, zmp_ref, fs.feet, gains, passes=int(params["second_stage"]),
                            base_rot=base_rotations(sway.heading), ctx=ctx)
    series = {"zmp_stage1_x": res.zmp_stage1[:, 0], "zmp_stage1_y": res.zmp_stage1[:, 1],
              "zmp_cart_table_x": res.zmp_cart_table[:, 0], "zmp_cart_table_y": res.zmp_cart_table[:, 1]}
    if "stage2" in res.stages:
        series["cog_correction_x"], series["cog_correction_y"] = res.correction[:, 0], res.correction[:, 1]
    warnings = reference_warnings(robot, fs, zmp_ref, params) + shortfall_warnings(res.shortfall, fs.t,
                                                                                    floor=SHORTFALL_WARN)
    info = {
        "stages": res.stages,
        "preview_samples": gains.n_preview,
        "gains": {"G_I": gains.G_I, "G_x": gains.G_x.tolist(), "G_p_first": float(gains.G_p[0]),
                  "G_p_last": float(gains.G_p[-1])},
        "ik_shortfall_max_m": max((float(np.max(v)) for v in res.shortfall.values()), default=0.0),
        "cycle_s": list(fs.cycle()),
    }
    return Motion(dt=fs.dt, base=res.base, q=res.q, feet=fs.feet, support=fs.support, zmp_ref=zmp_ref,
                  footsteps=list(fs.footsteps), series=series, info=info, warnings=warnings, history=res.history,
                  iterations_run=len(res.history) - 1, converged=None)


PLANNER = Planner(
    name="preview",
    summary="Reference: ZMP preview control on the cart-table model with the multi-body second stage "
            "(Kajita et al. 2003)",
    params=PARAMS,
    run=run,
)
