"""The reference planner ``preview``: ZMP preview control with the multi-body second stage.

Kajita et al., "Biped walking pattern generation by using preview control of
zero-moment point", ICRA 2003, on the same footstep plan and ZMP reference as
``sway`` (:func:`planners.footsteps.footsteps_from_params`,
:func:`planners.sway_compensation.sway_compensation`):

1. **Stage 1** (Kajita Sec. III): the COG (x and y, constant height z_c)
   from the preview servo on the cart-table model,
   ``u = −G_I Σ e − G_x x − Σ_j G_p(j) p_ref(k+j)`` (Eq. 8,
   :mod:`planners.preview_control`).
2. The joint trajectory that realises this COG on the multi-body model
   (:func:`robots.ik.com_ik`) and its ZMP from the joints themselves
   (Kurazume Eqs. 7–8, :func:`robots.zmp.multibody_zmp`).
3. **Stage 2** (Kajita Sec. IV, Fig. 8): the multi-body ZMP error
   ``Δp_ref = p_ref − p_multibody`` is the reference of a second preview
   servo on the same cart-table model; its output Δx (from rest at 0) is
   added to the COG, ``x ← x + Δx``, and the joints are solved again.  The
   multi-body ZMP responds to a COG change almost as the cart-table ZMP does,
   so one pass removes most of the error; the rest is the model mismatch.

Per-stage ZMP errors are in ``Motion.history`` (max error [m] of the
multi-body ZMP after stage 1 and, with the second stage, after stage 2) and
in ``Motion.info["stages"]``.
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from .context import PlanContext
from .footsteps import footsteps_from_params
from .gait import Motion
from .params import Param, shared
from .preview_control import DEFAULT_HORIZON, DEFAULT_Q_E, DEFAULT_R, PreviewGains, preview_gains, simulate
from .registry import Planner
from .sway_compensation import sway_compensation

SHORTFALL_WARN = 1e-4  # [m] legs short of their target by more than this are reported

PARAMS: tuple[Param, ...] = (
    shared("n_steps"),
    shared("step_length"),
    shared("step_period"),
    shared("sway_width", help="peak-to-peak lateral COG sway of the ZMP reference (the sway compensation "
                              "trajectory of Kurazume Sec. II, shared with the sway planner)"),
    shared("com_height"),
    shared("double_support_ratio"),
    shared("swing_height"),
    shared("turn"),
    shared("dt"),
    Param("preview_horizon", "Preview horizon", DEFAULT_HORIZON, 0.1, 4.0, 0.05, "s",
          "how far ahead the controller reads the ZMP reference (Kajita 2003: 1.6 s)"),
    Param("q_e", "ZMP error weight", DEFAULT_Q_E, 0.01, 100.0, 0.01, "1/m²",
          "weight Q_e on the ZMP error in the cost of Kajita Eq. 7; only the ratio r/q_e matters"),
    Param("r", "Jerk weight", DEFAULT_R, 1e-10, 1e-2, 1e-10, "s⁶/m²",
          "weight R on the jerk increment in the cost of Kajita Eq. 7; smaller tracks the ZMP more tightly"),
    Param("second_stage", "Second stage", "on", choices=("on", "off"),
          help="feed the multi-body ZMP error back through a second preview controller (Kajita Sec. IV)"),
)


def _gains(robot: Any, params: dict[str, Any]) -> PreviewGains:
    from robots.kinematics import kinematic_tree

    return preview_gains(float(params["dt"]), float(params["com_height"]), horizon=float(params["preview_horizon"]),
                         q_e=float(params["q_e"]), r=float(params["r"]), gravity=kinematic_tree(robot).gravity)


@dataclass
class TwoStageResult:
    """What :func:`two_stage_preview` produces on a time grid of N samples.

    ``com`` (N,3) COG target given to the IK [m]; ``base`` (N,7), ``q`` (N,J)
    the joint trajectory; ``zmp`` (N,2) its multi-body ZMP [m];
    ``zmp_stage1`` (N,2) the multi-body ZMP after stage 1; ``zmp_cart_table``
    (N,2) the cart-table ZMP of stage 1; ``correction`` (N,2) the COG
    correction of stage 2 (zeros without it); ``shortfall`` [m] the legs'
    largest shortfall; ``stages`` the per-stage ZMP errors [m].
    """

    com: np.ndarray
    base: np.ndarray
    q: np.ndarray
    zmp: np.ndarray
    zmp_stage1: np.ndarray
    zmp_cart_table: np.ndarray
    correction: np.ndarray
    shortfall: float
    stages: dict[str, dict[str, float]]


def zmp_errors(zmp: np.ndarray, ref: np.ndarray) -> dict[str, float]:
    """rms and max of |zmp − ref| over the samples, (N,2) arrays [m]."""
    e = np.linalg.norm(np.asarray(zmp) - np.asarray(ref), axis=1)
    return {"zmp_error_rms_m": float(np.sqrt(np.mean(e ** 2))), "zmp_error_max_m": float(e.max())}


def _joints(robot: Any, com: np.ndarray, feet: Mapping[str, np.ndarray], dt: float
            ) -> tuple[np.ndarray, np.ndarray, float, np.ndarray]:
    """Waist, joints, the legs' largest shortfall [m] and the multi-body ZMP for a COG path (N,3)."""
    from robots.ik import com_ik
    from robots.zmp import multibody_zmp

    base, q, shortfall = com_ik(robot, com, feet)
    short = max((float(np.max(v)) for v in shortfall.values()), default=0.0)
    return base, q, short, multibody_zmp(robot, base, q, dt)


def two_stage_preview(robot: Any, zmp_ref: np.ndarray, feet: Mapping[str, np.ndarray], gains: PreviewGains, *,
                      second_stage: bool = True, ctx: PlanContext | None = None) -> TwoStageResult:
    """Kajita's two-stage scheme (module docstring) for a reference ZMP ``zmp_ref`` (N,2) [m] sampled every
    ``gains.dt`` seconds, the feet ``feet`` (side → (N,4) sole x y z yaw) and the COG at ``gains.com_height``.

    The robot starts at rest with its COG over ``zmp_ref[0]``.
    """
    ctx = ctx or PlanContext()
    dt, z_c = gains.dt, gains.com_height
    zmp_ref = np.asarray(zmp_ref, dtype=float)
    n = zmp_ref.shape[0]
    height = np.full((n, 1), z_c)

    stage1 = simulate(zmp_ref, gains)
    com = np.hstack((stage1.x, height))
    base, q, short, zmp = _joints(robot, com, feet, dt)
    zmp_stage1 = zmp
    stages = {"stage1": {**zmp_errors(zmp, zmp_ref),
                         "cart_table_zmp_error_max_m": zmp_errors(stage1.zmp, zmp_ref)["zmp_error_max_m"]}}
    ctx.report(0.5, "stage 1: preview control of the cart-table model", iteration=0,
               zmp_error=stages["stage1"]["zmp_error_max_m"])
    correction = np.zeros((n, 2))
    if second_stage:
        correction = simulate(zmp_ref - zmp, gains, start=np.zeros(2)).x
        com = np.hstack((stage1.x + correction, height))
        base, q, short, zmp = _joints(robot, com, feet, dt)
        stages["stage2"] = {**zmp_errors(zmp, zmp_ref),
                            "cog_correction_max_m": float(np.linalg.norm(correction, axis=1).max())}
        ctx.report(0.95, "stage 2: multi-body ZMP error fed back", iteration=1,
                   zmp_error=stages["stage2"]["zmp_error_max_m"])
    return TwoStageResult(com=com, base=base, q=q, zmp=zmp, zmp_stage1=zmp_stage1, zmp_cart_table=stage1.zmp,
                          correction=correction, shortfall=short, stages=stages)


def run(robot: Any, params: dict[str, Any], ctx: PlanContext) -> Motion:
    """Plan a walk by two-stage ZMP preview control on the footsteps and ZMP reference of ``sway``."""
    dt = float(params["dt"])
    z_c = float(params["com_height"])
    fs = footsteps_from_params(params, robot.tread)
    zmp_ref = sway_compensation(fs, com_height=z_c, sway_width=float(params["sway_width"])).zmp
    gains = _gains(robot, params)
    ctx.report(0.05, "footsteps and ZMP reference")
    res = two_stage_preview(robot, zmp_ref, fs.feet, gains, second_stage=params["second_stage"] == "on", ctx=ctx)
    series = {"zmp_stage1_x": res.zmp_stage1[:, 0], "zmp_stage1_y": res.zmp_stage1[:, 1],
              "zmp_cart_table_x": res.zmp_cart_table[:, 0], "zmp_cart_table_y": res.zmp_cart_table[:, 1]}
    if "stage2" in res.stages:
        series["cog_correction_x"], series["cog_correction_y"] = res.correction[:, 0], res.correction[:, 1]
    history = [res.stages[k]["zmp_error_max_m"] for k in ("stage1", "stage2") if k in res.stages]
    warnings = []
    if res.shortfall > SHORTFALL_WARN:
        warnings.append(f"the legs cannot reach the COG path: up to {1000 * res.shortfall:.1f} mm short; "
                        "lower com_height or shorten step_length")
    info = {
        "stages": res.stages,
        "preview_samples": gains.n_preview,
        "gains": {"G_I": gains.G_I, "G_x": gains.G_x.tolist(), "G_p_first": float(gains.G_p[0]),
                  "G_p_last": float(gains.G_p[-1])},
        "ik_shortfall_max_m": res.shortfall,
    }
    return Motion(dt=dt, base=res.base, q=res.q, feet=fs.feet, support=fs.support, zmp_ref=zmp_ref,
                  footsteps=fs.footsteps, series=series, info=info, warnings=warnings, history=history,
                  iterations_run=len(history) - 1, converged=None)


PLANNER = Planner(
    name="preview",
    summary="Reference: ZMP preview control on the cart-table model with the multi-body second stage (Kajita et al. 2003)",
    params=PARAMS,
    run=run,
)
