"""The MuJoCo physics check (``robots.simulation``): model equals ours, standing, COP, falls and walks.

Measured bounds (mk3 ``sway`` defaults, 1 ms step, servos per
``robots.simulation.servos``): with the compliance feed-forward the robot
walks ~100 % of its 0.28 m and its contact COP stays within 8.1 mm rms and
31 mm max of the planned multi-body ZMP; the test allows 10 mm rms and
40 mm max.  5 mm rms is not reached: the open-loop robot rocks on its soles
at each landing (the COP runs to a sole edge for a few control periods,
which the planned ZMP never does), and the COP is that of the contact
forces, which include the landing impacts.

The robot × planner matrix plays each planner's default plan as the servo
table ``gait-designer export`` writes (50 Hz, compliance feed-forward on):
every one walks at least 0.9 of its planned distance with its COP within
35 mm rms of the plan's ZMP (measured: 6-31 mm) — where the paper's setting
falls, with the robot.toml's ``[defaults.<planner>]`` (nine entries on the
six robots, found by ``scripts/physics_defaults.py``, each saying why and
each checked to be needed).  The whole table, compensation
on and off: ``python -m benchmarks.bench_sim_matrix``.  One pair cannot
walk and is checked to fall for its stated reason: strategy IV on Mk.2,
whose toe phase asks its ankle-pitch servos 1.2× their stall torque (the
paper walked Mk.2 statically only).
"""
from __future__ import annotations

import mujoco
import numpy as np
import pytest

from gait_designer.robots import SHIPPED_ROBOTS, load_robot
from gait_designer.robots.kinematics import body_poses, center_of_mass, frame_poses
from gait_designer.robots.simulation import compliance_offsets, mujoco_model, simulate, simulate_plan
from gait_designer.robots.simulation.model import set_configuration

COP_ZMP_RMS_BOUND = 0.010   # [m] measured 0.0081 (mk3 sway)
COP_ZMP_MAX_BOUND = 0.040   # [m] measured 0.031
CANNOT_WALK: dict[tuple[str, str], str] = {
    ("multiphase", "mk2"): "l_ankle_pitch beyond its servo's stall torque",
}


@pytest.fixture(scope="module")
def sway_mk3():
    from gait_designer.planners import plan

    return plan("mk3", "sway")


def _first_frame(robot):
    """A standing first frame: the robot's own sway plan's first row (waist pose, joint angles)."""
    from gait_designer.planners import plan

    p = plan(robot.name if robot.name in SHIPPED_ROBOTS else robot.folder, "sway", {"n_steps": 2})
    return p


@pytest.mark.parametrize("name", SHIPPED_ROBOTS)
def test_mujoco_kinematics_and_mass_equal_ours(name):
    robot = load_robot(name)
    sm = mujoco_model(robot)
    m, d = sm.model, mujoco.MjData(sm.model)
    rng = np.random.default_rng(7)
    lo, hi = np.maximum(robot.lower_limits, -2.5), np.minimum(robot.upper_limits, 2.5)
    sole_ids = [robot.legs[s].frame_id for s in ("left", "right")]
    for _ in range(10):
        q = rng.uniform(lo, hi)
        quat = rng.normal(size=4)
        base = np.r_[rng.normal(size=3) * 0.2, quat / np.linalg.norm(quat)]
        set_configuration(sm, d, base, q)
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)
        R, p = body_poses(robot, base[None], q[None])
        assert np.abs(d.xpos[sm.body_ids[1:]] - p[0, 1:]).max() < 1e-9
        assert np.abs(d.xmat[sm.body_ids[1:]].reshape(-1, 3, 3) - R[0, 1:]).max() < 1e-9
        Rf, pf = frame_poses(robot, sole_ids, base[None], q[None])
        sites = [sm.sole_sites[s] for s in ("left", "right")]
        assert np.abs(d.site_xpos[sites] - pf[0]).max() < 1e-9
        com = (m.body_mass[:, None] * d.xipos).sum(axis=0) / m.body_mass.sum()
        assert np.abs(com - center_of_mass(robot, base[None], q[None])[0]).max() < 1e-9
    assert abs(m.body_mass.sum() - robot.mass) < 1e-9
    assert m.opt.timestep <= 1e-3
    assert mujoco_model(robot) is sm                     # cached


@pytest.mark.parametrize("name", SHIPPED_ROBOTS)
def test_holding_the_first_planned_frame_stays_standing(name):
    """The servos hold the first frame of the robot's sway plan for 5 s, targets offset by their static
    compliance (τ/k_p).  (Without the offset HOAP-1 — 6 kg on 3 N·m X servos, k_p 15.4 N·m/rad — sags
    3.5° at the knees and tips over backwards within 1.5 s: see the report.)"""
    robot = load_robot(name)
    p = _first_frame(robot)
    sp = mujoco_model(robot).servos
    off = compliance_offsets(robot, p, sp.kp, sp.damping, sp.armature)[:1]
    res = simulate(robot, p.t[:1], p.q[:1] + off, p.base[0], q0=p.q[0], settle_s=5.0)
    assert not res.fell, (res.fell_at_s, res.fall_reason)
    assert res.tilt_deg.max() < 5.0
    assert res.base[-1, 2] > 0.95 * res.base[0, 2]


def test_cop_of_a_robot_standing_still_is_its_cog_projection(mk3, sway_mk3):
    """After 4 s (its rocking on the soles has died out by ~2.5 s) the contact COP is the COG's projection."""
    p = sway_mk3
    res = simulate(mk3, p.t[:1], p.q[:1], p.base[0], settle_s=4.0)
    assert not res.fell
    com = center_of_mass(mk3, res.base[-1:], res.q[-1:])[0]
    assert np.all(np.isfinite(res.cop[-1]))
    assert np.linalg.norm(res.cop[-1] - com[:2]) < 0.002
    assert np.linalg.norm(res.cop[-1] - res.cop[-20]) < 5e-4      # at rest: the COP no longer moves


def test_a_robot_tilted_past_its_sole_edge_falls(mk3, sway_mk3):
    p = sway_mk3
    base = p.base[0].copy()
    # roll the whole robot about the x axis by 35°: its COM is far outside the sole edge it stands on
    a = np.radians(35.0)
    base[3:7] = [np.cos(a / 2), np.sin(a / 2), 0.0, 0.0]
    res = simulate(mk3, p.t[:1], p.q[:1], base, settle_s=3.0)
    assert res.fell and res.fall_reason in ("tilt", "height")
    # and upright it does not
    upright = simulate(mk3, p.t[:1], p.q[:1], p.base[0], settle_s=3.0)
    assert not upright.fell


def test_mk3_sway_with_compliance_feedforward_walks_and_tracks_the_zmp(mk3, sway_mk3):
    res = simulate_plan(mk3, sway_mk3, feedforward=True)
    assert res.walked and not res.fell
    assert res.distance_ratio > 0.8
    assert abs(res.lateral_drift) < 0.03
    assert res.cop_zmp_rms < COP_ZMP_RMS_BOUND
    assert res.cop_zmp_max < COP_ZMP_MAX_BOUND


def test_mk3_sway_without_feedforward_falls(mk3, sway_mk3):
    """Without the feed-forward, servos that give a few degrees under load let the default plan fall."""
    res = simulate_plan(mk3, sway_mk3, feedforward=False)
    assert res.fell and not res.walked


def test_sway_without_iterations_and_without_sway_falls(mk3):
    from gait_designer.planners import plan

    p = plan("mk3", "sway", {"iterations": 0, "sway_width": 0.0})
    res = simulate_plan(mk3, p, feedforward=True)
    assert res.fell and not res.walked


def _matrix_cases():
    from gait_designer.planners import available_planners

    for robot in SHIPPED_ROBOTS:
        for name in available_planners():
            if (name, robot) not in CANNOT_WALK:
                yield pytest.param(robot, name, id=f"{robot}-{name}")


@pytest.mark.parametrize(("robot_name", "planner"), list(_matrix_cases()))
def test_every_planner_walks_every_robot_with_compensation(robot_name, planner):
    from gait_designer.app.physics_check import check_in_physics, walks_fully
    from gait_designer.planners import plan

    robot = load_robot(robot_name)
    res = check_in_physics(robot, plan(robot, planner), rate_hz=50.0).result
    assert walks_fully(res), res.to_json()


def _physics_defaults():
    for name in SHIPPED_ROBOTS:
        for planner in load_robot(name).planner_defaults:
            yield pytest.param(name, planner, id=f"{name}-{planner}")


@pytest.mark.parametrize(("robot_name", "planner"), list(_physics_defaults()))
def test_each_robot_toml_planner_default_is_needed(robot_name, planner, tmp_path):
    """Every ``[defaults.<planner>]`` of a shipped robot.toml is a finding: without it the paper's setting, or one
    within 4 % of it in a value the entry sets, does not walk its exported table in a walk of 4, 8 or 12 steps at
    50 or 100 Hz (what ``scripts/physics_defaults.py`` asks of a setting) — it falls, covers less than 0.9 of the
    planned distance or leaves the planned ZMP by 35 mm rms."""
    import re
    import shutil

    from gait_designer.app.physics_check import check_in_physics, walks_fully
    from gait_designer.planners import get_planner, plan
    from gait_designer.planners.common.params import resolve

    robot = load_robot(robot_name)
    entry = robot.planner_defaults[planner]
    folder = tmp_path / robot_name           # the same robot, its robot.toml without that table
    shutil.copytree(robot.folder, folder)
    toml = folder / "robot.toml"
    toml.write_text(re.sub(rf"\[defaults\.{re.escape(planner)}\]\n(?:[^\[].*\n|\n)*", "", toml.read_text()))
    paper = load_robot(folder)
    assert planner not in paper.planner_defaults and paper.model is not robot.model
    values = resolve(get_planner(planner).params, {}, robot=paper, planner=planner)
    settings = [{}] + [{key: values[key] * f} for key in entry if isinstance(values[key], float) and values[key]
                       for f in (0.96, 1.04)]
    for setting in settings:
        for n_steps in (8, 4, 12):
            p = plan(paper, planner, {**setting, "n_steps": n_steps})
            for rate in (50.0, 100.0):
                res = check_in_physics(paper, p, rate_hz=rate).result
                if not walks_fully(res):
                    return
    pytest.fail(f"{robot_name} {planner} walks every run without its robot.toml [defaults.{planner}]")


@pytest.mark.parametrize(("planner", "robot_name"), list(CANNOT_WALK))
def test_a_default_plan_beyond_the_servos_warns_and_falls(planner, robot_name):
    """The plan says which servo it overloads, and the physics check agrees: the robot falls."""
    from gait_designer.app.physics_check import check_in_physics
    from gait_designer.planners import plan

    robot = load_robot(robot_name)
    p = plan(robot, planner)
    assert any(CANNOT_WALK[(planner, robot_name)] in w for w in p.warnings), p.warnings
    assert check_in_physics(robot, p, rate_hz=50.0).result.fell


def test_to_json_has_exactly_the_contract_keys(mk3, sway_mk3):
    import json

    res = simulate_plan(mk3, sway_mk3, feedforward=True)
    out = res.to_json()
    assert list(out) == ["engine", "walked", "fell_at_s", "fall_cause", "settle_s", "rate_hz",
                         "compliance_compensation", "torso_tilt_max_deg", "distance_m", "planned_distance_m",
                         "distance_ratio", "heading_deg", "planned_heading_deg", "lateral_drift_m", "cop_zmp_rms_m",
                         "cop_zmp_max_m", "foot_slip_max_m", "saturated_s", "peak_torque_ratio", "real_time_factor"]
    json.dumps(out)
    assert out["engine"].startswith("mujoco ") and out["walked"] and out["fall_cause"] is None
    assert out["compliance_compensation"] is True and out["settle_s"] == 1.0 and out["rate_hz"] == 100.0
    assert abs(out["heading_deg"] - out["planned_heading_deg"]) < 3.0
    assert out["foot_slip_max_m"] < 0.005 and out["torso_tilt_max_deg"] < 5.0
    assert set(out["saturated_s"]) == set(mk3.joint_names) == set(out["peak_torque_ratio"])
    assert max(out["peak_torque_ratio"].values()) < 1.0


def test_a_plan_that_must_fall_names_a_sole_edge_or_saturation(mk3):
    from gait_designer.planners import plan

    res = simulate_plan(mk3, plan("mk3", "sway", {"iterations": 0, "sway_width": 0.0}), feedforward=True)
    assert res.fell
    assert "edge of the" in res.fall_cause or "saturates" in res.fall_cause, res.fall_cause
    assert res.to_json()["fall_cause"] == res.fall_cause


def test_a_robot_pushed_past_its_sole_edge_falls_over_that_edge(mk3, sway_mk3):
    p = sway_mk3
    base = p.base[0].copy()
    a = np.radians(35.0)                        # rolled -35 deg about x: it stands on the left sole's outer (+y) edge
    base[3:7] = [np.cos(a / 2), -np.sin(a / 2), 0.0, 0.0]
    res = simulate(mk3, p.t[:1], p.q[:1], base, settle_s=3.0)
    assert res.fell
    assert res.fall_cause.startswith("tips over the outer edge of the left sole"), res.fall_cause


def test_servo_stiffness_override_and_robot_defaults(tmp_path):
    import shutil

    from gait_designer.planners import get_planner
    from gait_designer.planners.common.params import resolve
    from gait_designer.planners.errors import ParamError
    from gait_designer.robots.errors import RobotError
    from gait_designer.robots.simulation import servo_params

    hoap = load_robot("hoap1")
    sp = servo_params(hoap)
    assert np.allclose(sp.kp, 30.9)                                 # Position P Gain 1600 (robot_tables.py)
    folder = tmp_path / "bot"
    shutil.copytree(load_robot("mk3").folder, folder)
    toml = folder / "robot.toml"
    text = toml.read_text()
    toml.write_text(text.replace("[servos.l_knee]\n", "[servos.l_knee]\nstiffness_Nm_per_rad = 20.0\n")
                    + "\n[defaults]\nstep_period = 1.2\n")
    bot = load_robot(folder)
    k = bot.column("l_knee")
    assert servo_params(bot).kp[k] == 20.0 and servo_params(bot).kp[k + 1] == servo_params(load_robot("mk3")).kp[k + 1]
    params = resolve(get_planner("sway").params, {}, robot=bot, planner="sway")
    assert params["step_period"] == 1.2
    assert resolve(get_planner("sway").params, {"step_period": 0.7}, robot=bot)["step_period"] == 0.7
    toml.write_text(text + "\n[defaults]\nstep_period = 9.0\n")
    with pytest.raises(ParamError, match="defaults.step_period"):
        resolve(get_planner("sway").params, {}, robot=load_robot(folder), planner="sway")
    toml.write_text(text.replace("[servos.l_knee]\n", "[servos.l_knee]\nstiffness_Nm_per_rad = -1\n"))
    with pytest.raises(RobotError, match="servos.l_knee.stiffness_Nm_per_rad"):
        load_robot(folder)
    toml.write_text(text + "\n[defaults]\nstep_period = true\n")
    with pytest.raises(RobotError, match="defaults.step_period"):
        load_robot(folder)


def test_straight_legged_walk_draws_less_electrical_energy_in_physics():
    """Kurazume et al. (Table I): the straight-legged pattern needs less actuator energy than the bent-knee one.
    Here in physics: Σ ∫ |τ q̇| + τ²/k_m² dt of the *simulated* servo torques and joint speeds."""
    from pathlib import Path

    from gait_designer.planners import plan
    from gait_designer.planners.common.presets import parse_preset
    from gait_designer.robots.dynamics import electrical_energy
    from gait_designer.robots.servos import motor_constants

    robot = load_robot("hoap1")
    presets = Path(__file__).resolve().parent.parent / "static" / "presets"
    km = motor_constants(robot)
    runs = {}
    for name in ("01_kurazume_hoap1_conventional.json", "02_kurazume_hoap1_straight.json"):
        preset = parse_preset((presets / name).read_bytes(), source=name)
        params = {**preset.params, "n_steps": 4}
        runs[preset.planner] = simulate_plan(robot, plan(robot, preset.planner, params), feedforward=True)
    assert runs["straight"].walked, runs["straight"].to_json()
    # the conventional (bent-knee) walk falls at ~5 s on HOAP-1 (the left hip roll saturates, then it tips over
    # the back edge of the right sole): compare the energy over the time both were up, from the first played frame
    n = min(r.judged.stop for r in runs.values())
    energy = {}
    for planner, r in runs.items():
        sl = slice(r.n_settle, n)
        qdot = np.gradient(r.q[sl], r.period, axis=0)
        energy[planner] = electrical_energy(r.actuator_force[sl], qdot, r.period, km)
    assert n - runs["sway"].n_settle > 300                          # over 3 s of walking compared
    assert energy["straight"] < energy["sway"], energy
