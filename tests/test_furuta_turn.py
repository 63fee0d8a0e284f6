"""Turning walks of Furuta strategies II–IV: the footsteps' coordinate transformation (Kurazume Sec. II-A)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from gait_designer.planners import InfeasiblePlanError, plan
from gait_designer.planners.common.footsteps import PathMap
from gait_designer.planners.furuta.leg_geometry import leg_layout, support_link_angles, swing_in_own_frame, turn_leg
from gait_designer.robots import load_robot
from gait_designer.robots.ik import whole_body_ik
from gait_designer.robots.rotations import base_pose

TURNING = ("final-states", "double-support", "multiphase")


@pytest.mark.parametrize("planner", TURNING)
@pytest.mark.parametrize("turn", [5.0, -4.0])
def test_turning_walk_heads_where_the_steps_turn_it(mk3, planner, turn):
    """Each footprint turns by ``turn`` from the last; the closing step lands beside the last one, so after
    ``n_steps`` steps (start and stop counted, as in planners.common.footsteps) both feet head (n_steps − 1) · turn,
    and the walk stays clean: no warning, the ZMP inside the support polygon."""
    n = 6
    p = plan(mk3, planner, {"n_steps": n, "turn": turn})
    final = math.radians((n - 1) * turn)
    for side in ("left", "right"):
        assert p.feet[side][-1, 3] == pytest.approx(final, abs=1e-9)
    landed = sorted((f for f in p.footsteps if f.t_on > 0), key=lambda f: f.t_on)
    yaws = np.array([f.yaw for f in landed])
    assert np.allclose(np.diff(yaws[:n - 1]), math.radians(turn), atol=1e-9)     # footprints 1 … n − 1
    assert yaws[n - 1] == pytest.approx(yaws[n - 2], abs=1e-12)                  # the closing one, beside
    assert [w for w in p.warnings if not w.startswith("final state ")] == []     # but Table 3's landing note
    assert p.metrics["zmp_margin_min_m"] > 0


@pytest.mark.parametrize("planner", ["double-support", "multiphase"])
def test_footprints_follow_the_path_map(mk3, planner):
    """The footprints of strategies III and IV are those of planners.common.footsteps' path map (Kurazume Sec. II-A):
    footprint k at progress k on the turning centre line, half the tread across it, heading k · turn."""
    turn = 4.0
    p = plan(mk3, planner, {"n_steps": 6, "turn": turn})
    step = p.info["stride_m"]
    tread = abs(p.feet["left"][0, 1] - p.feet["right"][0, 1])
    path = PathMap(step, math.radians(turn))
    landed = sorted((f for f in p.footsteps if f.t_on > 0), key=lambda f: f.t_on)[:-1]   # all but the closing one
    for k, f in enumerate(landed, start=1):
        y = 0.5 * tread if f.side == "left" else -0.5 * tread
        xy, yaw = path.to_world(np.array([float(k)]), np.array([y]))
        assert [f.x, f.y] == pytest.approx(list(xy[0]), abs=1e-9)
        assert f.yaw == pytest.approx(float(yaw[0]), abs=1e-12)


@pytest.mark.parametrize("planner", TURNING)
def test_no_hip_yaw_no_turn(planner):
    with pytest.raises(InfeasiblePlanError, match="hip yaw"):
        plan("mk1", planner, {"turn": 3.0})


@pytest.mark.parametrize("name", ["mk1", "mk3", "hoap1"])
def test_leg_angles_from_the_waist_match_inverse_kinematics(name):
    """The closed form that reads a standing leg's θ1, θ2, φ1 from the waist (the double support's exit state)
    agrees with whole-body inverse kinematics, the waist turned against the foot too (robots with hip yaw)."""
    robot = load_robot(name)
    rng = np.random.default_rng(3)
    lay = leg_layout(robot, "right")
    turnable = "hip_yaw" in lay.columns
    n = 12
    sole_yaw = 0.3 if turnable else 0.0
    waist_yaw = sole_yaw + (rng.uniform(-0.1, 0.1, n) if turnable else np.zeros(n))
    sole = np.array([0.02, -0.05])
    c, s = math.cos(sole_yaw), math.sin(sole_yaw)
    dx, dy = rng.uniform(-0.04, 0.04, n), rng.uniform(-0.03, 0.03, n) - lay.hip[1]
    pos = np.column_stack([sole[0] + c * dx - s * dy, sole[1] + s * dx + c * dy, np.full(n, -lay.sole[2] - 0.02)])
    feet = {"right": np.column_stack([np.full(n, sole[0]), np.full(n, sole[1]), np.zeros(n), np.full(n, sole_yaw)])}
    q, short = whole_body_ik(robot, base_pose(pos, yaw=waist_yaw), feet)
    assert short["right"].max() == 0.0
    th1, th2, phi = support_link_angles(robot, "right", pos, waist_yaw, sole, sole_yaw)
    col = lay.columns
    assert np.allclose(th1, -q[:, col["ankle_pitch"]], atol=1e-9)
    assert np.allclose(th2, q[:, col["hip_pitch"]], atol=1e-9)
    assert np.allclose(phi, q[:, col["ankle_roll"]], atol=1e-9)          # φ1 = s ρ, ρ = −ankle roll, s = −1


def test_turned_leg_keeps_its_line():
    """Seen from a turned frame a leg keeps its knee and its ankle→hip line in the world; turning back restores it."""
    lay = leg_layout(load_robot("mk4"), "left")
    th1, th2, roll = np.array([0.3, -0.1]), np.array([0.1, -0.3]), np.array([0.05, -0.08])
    a, b, r = turn_leg(lay, th1, th2, roll, 0.2)
    assert np.allclose(a - b, th1 - th2)
    back = turn_leg(lay, a, b, r, -0.2)
    assert np.allclose(np.array(back), np.array([th1, th2, roll]), atol=1e-12)
    theta = np.column_stack([th1, th2, np.zeros(2), -th2, -th1])           # a swing leg parallel to the support leg
    t4, t5, r_sw = swing_in_own_frame(lay, theta, roll, 0.0)
    assert np.allclose(t4, -th2) and np.allclose(t5, -th1) and np.allclose(r_sw, roll)
