"""Evaluation of a motion: support polygon margin, metrics, warnings, the plan file."""
import json
import math

import numpy as np
import pytest

from gait_designer.planners import plan
from gait_designer.planners.common.evaluate import evaluate
from gait_designer.planners.common.gait import GaitPlan, Motion
from gait_designer.planners.common.support_polygon import (
    polygon_margin,
    rectangle_margin,
    sole_corners,
    support_margin,
)
from gait_designer.robots import load_robot
from gait_designer.robots.ik import com_ik


def _rect_signed_distance(p, centre, yaw, length, width):
    """Independent signed distance to a rotated rectangle (local coordinates)."""
    c, s = math.cos(yaw), math.sin(yaw)
    d = p - centre
    x, y = c * d[0] + s * d[1], -s * d[0] + c * d[1]
    qx, qy = abs(x) - length / 2, abs(y) - width / 2
    if qx <= 0 and qy <= 0:
        return -max(qx, qy)
    return -math.hypot(max(qx, 0.0), max(qy, 0.0))


def test_single_support_margin_is_the_distance_to_the_sole_edges():
    rng = np.random.default_rng(3)
    n = 400
    foot = np.column_stack([rng.normal(size=n) * 0.1, rng.normal(size=n) * 0.1, np.zeros(n), rng.uniform(-3, 3, n)])
    pts = foot[:, :2] + rng.normal(size=(n, 2)) * 0.06
    got = polygon_margin(pts, sole_corners(foot, 0.1, 0.06))
    want = [_rect_signed_distance(pts[i], foot[i, :2], foot[i, 3], 0.1, 0.06) for i in range(n)]
    assert np.allclose(got, want, atol=1e-12)
    # the rectangle's own formula (what support_margin uses in single support) and the hull's agree
    assert np.allclose(rectangle_margin(pts, foot, 0.1, 0.06), got, rtol=0, atol=1e-12)
    assert (got > 0).any() and (got < 0).any()
    support = np.where(np.arange(n) % 2 == 0, "left", "right").astype(object)
    feet = {"left": foot, "right": foot[::-1].copy()}
    both = support_margin(pts, feet, support, 0.1, 0.06)
    for side in ("left", "right"):
        on = support == side
        assert np.allclose(both[on], polygon_margin(pts[on], sole_corners(feet[side][on], 0.1, 0.06)), atol=1e-12)


def test_double_support_polygon_is_the_hull_of_both_soles():
    feet = {"left": np.array([[0.0, 0.04, 0.0, 0.0]] * 3), "right": np.array([[0.05, -0.04, 0.0, 0.0]] * 3)}
    support = np.array(["double", "double", "left"], dtype=object)
    pts = np.array([[0.025, 0.0], [0.025, 0.0], [0.025, 0.0]])
    m = support_margin(pts, feet, support, 0.08, 0.04)
    assert m[0] > 0 and m[0] == m[1]          # between the soles: inside the hull
    assert m[2] < 0                           # but outside the left sole alone
    assert m[2] == pytest.approx(_rect_signed_distance(pts[2], feet["left"][0, :2], 0.0, 0.08, 0.04))
    # a point beyond the hull: minus its distance to it (here to the right sole's front edge, x = 0.09)
    far = support_margin(np.array([[0.2, -0.04]] * 3), feet, support, 0.08, 0.04)
    assert far[0] == pytest.approx(-(0.2 - 0.09), abs=1e-12)
    corner = support_margin(np.array([[0.2, 0.0]] * 3), feet, support, 0.08, 0.04)
    assert corner[0] == pytest.approx(-math.hypot(0.2 - 0.09, 0.02), abs=1e-12)   # nearest: the corner (0.09, -0.02)


@pytest.fixture(scope="module")
def standing():
    """HOAP-1 standing still for one second."""
    robot = load_robot("hoap1")
    n = 51
    w = robot.tread / 2
    feet = {"left": np.tile([0.0, w, 0.0, 0.0], (n, 1)), "right": np.tile([0.0, -w, 0.0, 0.0], (n, 1))}
    com = np.tile([0.0, 0.0, robot.stand_com_height], (n, 1))
    base, q, _ = com_ik(robot, com, feet)
    motion = Motion(dt=0.02, base=base, q=q, feet=feet, support=np.array(["double"] * n, dtype=object),
                    zmp_ref=np.zeros((n, 2)), iterations_run=0, converged=True)
    return robot, motion


def test_a_robot_standing_still(standing):
    robot, motion = standing
    p = evaluate(robot, motion, planner="test", params={})
    assert np.allclose(p.zmp, p.com[:, :2], atol=1e-9)           # static: the ZMP under the COM
    assert p.metrics["zmp_error_max_m"] < 1e-6
    assert p.metrics["energy_J"] == pytest.approx(0.0, abs=1e-12)
    assert p.metrics["joint_speed_max_rad_s"] == pytest.approx(0.0, abs=1e-12)
    assert p.metrics["zmp_margin_min_m"] > 0 and p.warnings == []
    # both legs carry the weight: the support knee torque is what holding the pose costs, not zero
    assert p.metrics["knee_torque_rms_Nm"] > 0.1
    # ... and the servos' electrical power while holding it is steady Joule heat, not zero
    el = p.series["electrical_power_W"]
    assert el.min() > 0.1 and np.ptp(el) < 1e-6 * el.max()
    assert p.metrics["electrical_energy_J"] == pytest.approx(el[0] * (motion.n - 1) * motion.dt, rel=1e-6)


def test_joint_range_and_speed_violations_are_reported(standing):
    robot, motion = standing
    q = motion.q.copy()
    j = robot.column("l_knee")
    q[20:25, j] = robot.upper_limits[j] + 0.05                        # beyond its range for 0.1 s
    bad = Motion(dt=motion.dt, base=motion.base, q=q, feet=motion.feet, support=motion.support,
                 zmp_ref=motion.zmp_ref)
    p = evaluate(robot, bad, planner="test", params={})
    text = " | ".join(p.warnings)
    assert "l_knee above its range from t=0.40 s to t=0.48 s" in text
    assert "l_knee faster than its limit" in text


def test_zmp_outside_the_polygon_is_reported(standing):
    robot, motion = standing
    feet = {k: v.copy() for k, v in motion.feet.items()}
    support = motion.support.copy()
    support[10:20] = "left"                                # claims single support while the COM is centred
    p = evaluate(robot, Motion(dt=motion.dt, base=motion.base, q=motion.q, feet=feet, support=support,
                               zmp_ref=motion.zmp_ref), planner="test", params={})
    msg = [w for w in p.warnings if w.startswith("ZMP outside")]
    assert len(msg) == 1 and "from t=0.20 s to t=0.38 s" in msg[0]
    assert p.metrics["zmp_margin_min_m"] < -0.005


@pytest.fixture(scope="module")
def walk():
    return plan("mk3", "sway", {"n_steps": 4, "iterations": 5})


def test_metrics_and_series_of_a_walk(walk):
    p = walk
    n = p.n
    for key in ("zmp_error_rms_m", "zmp_error_max_m", "zmp_margin_min_m", "ksi_mean", "kti_mean",
                "knee_angle_max_deg", "knee_torque_rms_Nm", "energy_J", "energy_cycle_J", "electrical_energy_J",
                "electrical_energy_cycle_J", "waist_height_range_m", "joint_speed_max_rad_s", "iterations_run",
                "converged", "plan_time_s"):
        assert key in p.metrics
    assert p.metrics["zmp_error_rms_m"] <= p.metrics["zmp_error_max_m"]
    for name in ("zmp_single_mass_x", "waist_height", "knee_angle_deg", "ksi", "kti", "knee_torque_Nm",
                 "joint_speed_max_rad_s", "zmp_margin_m", "power_W", "electrical_power_W"):
        assert p.series[name].shape == (n,) and np.all(np.isfinite(p.series[name]))
    # energy: the trapezoidal integral of the power series, over the walk and over the cycle
    power, dt = p.series["power_W"], p.dt
    assert p.metrics["energy_J"] == pytest.approx(np.trapezoid(power, dx=dt), rel=1e-9)
    t0, t1 = p.info["cycle_s"]
    c = (p.t >= t0 - 1e-9) & (p.t <= t1 + 1e-9)
    assert p.metrics["energy_cycle_J"] == pytest.approx(np.trapezoid(power[c], dx=dt), rel=1e-9)
    assert t1 - t0 == pytest.approx(2 * p.params["step_period"])
    # electrical: the same integrals of the electrical power, which adds the Joule heat τ²/k_m² to |τ q̇|
    el = p.series["electrical_power_W"]
    assert p.metrics["electrical_energy_J"] == pytest.approx(np.trapezoid(el, dx=dt), rel=1e-9)
    assert p.metrics["electrical_energy_cycle_J"] == pytest.approx(np.trapezoid(el[c], dx=dt), rel=1e-9)
    assert np.all(el >= power - 1e-12) and p.metrics["electrical_energy_cycle_J"] > p.metrics["energy_cycle_J"]
    # the support knee angle is the paper's convention: straight legs would read 180
    assert np.all(p.series["knee_angle_deg"] < 180.5) and p.metrics["knee_angle_max_deg"] > 90
    assert np.all(p.series["ksi"] >= 0) and np.all(p.series["ksi"] < 1)


def test_plan_file_round_trip_without_nan(walk):
    doc = walk.to_json()
    text = json.dumps(doc, allow_nan=False)
    back = GaitPlan.from_json(json.loads(text))
    assert back.n == walk.n and np.allclose(back.q, walk.q, atol=1e-9)
    assert back.metrics["energy_J"] == pytest.approx(walk.metrics["energy_J"])
    assert doc["params"]["sway_width"] == walk.params["sway_width"]


def test_a_step_beyond_the_robots_known_limit_warns():
    """Mk.5 walks with a 50 mm maximum step (Furuta Sec. 2, robots/mk5/robot.toml [limits]): longer steps warn."""
    from gait_designer.planners.common.walking_limits import step_lengths

    long = plan("mk5", "sway", {"n_steps": 4, "step_length": 0.08})
    assert max(step_lengths(long.footsteps)) == pytest.approx(0.08, abs=1e-9)
    assert any("50 mm maximum step" in w for w in long.warnings), long.warnings
    ok = plan("mk5", "sway", {"n_steps": 4, "step_length": 0.05})
    assert not any("maximum step" in w for w in ok.warnings)
    assert not any("maximum step" in w for w in plan("mk3", "sway", {"n_steps": 4, "step_length": 0.08}).warnings)
