"""Robots nobody here wrote: public URDFs from the PyPI package example-robot-data (a test extra).

Each goes through ``gait-designer robot init`` (with ``--servo dynamixel-x``, as a user naming a servo
type would) → every planner at its defaults → the ZMP inside the support polygon with 3 mm to spare,
the reported ZMP equal to pinocchio's centroidal-dynamics ZMP, a finite joint table, a servo table written.

The robots are full-size humanoids (TALOS 90 kg with arms and grippers, Romeo with mesh feet, iCub whose
root link faces backwards and whose COLLADA meshes declare Y_UP), far from
the ESYS robots Furuta et al. designed strategies I–IV for: their defaults there are the ones the planners
find by planning (``planners.common.default_search``, ``planners.furuta.robot_defaults``).
"""
from __future__ import annotations

import csv
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from gait_designer.app.cli import main
from gait_designer.planners import InfeasiblePlanError, available_planners, plan
from gait_designer.planners.common.support_polygon import support_margin
from gait_designer.robots import load_robot
from gait_designer.robots.rotations import base_to_pinocchio
from gait_designer.testing.public_robots import public_biped

ROBOTS = ("talos", "romeo", "icub")
#: (robot, planner) → what goes wrong at the defaults (strict: a fix shows up as an unexpected pass)
KNOWN: dict[tuple[str, str], str] = {}
INFEASIBLE = {k for k, why in KNOWN.items() if "infeasible" in why}
#: a joint table that jumps has no ZMP at the jump: the two finite-difference readings disagree there
JUMPS: set[tuple[str, str]] = set()
MARGIN = 0.003       # [m] the ZMP stays this far inside the support polygon
ZMP_AGREEMENT = 1e-3  # [m] reported ZMP against pinocchio's centroidal ZMP


def _cases(skip: set) -> list:
    return [pytest.param(r, p, marks=pytest.mark.xfail(strict=True, reason=KNOWN[(r, p)]) if (r, p) in skip else ())
            for r in ROBOTS for p in available_planners()]


@pytest.fixture(scope="module")
def folders(tmp_path_factory) -> dict[str, Path]:
    base = tmp_path_factory.mktemp("public")
    out = {}
    for name in ROBOTS:
        out[name] = base / name
        assert main(["robot", "init", str(public_biped(name)), "--out", str(out[name]), "--servo", "dynamixel-x"]) == 0
    return out


@pytest.fixture(scope="module")
def plans(folders):
    cache: dict = {}

    def get(name: str, planner: str):
        if (name, planner) not in cache:
            robot = load_robot(folders[name])
            try:
                cache[name, planner] = (robot, plan(robot, planner))
            except InfeasiblePlanError as exc:
                cache[name, planner] = (robot, exc)
        robot, result = cache[name, planner]
        if isinstance(result, Exception):
            raise result
        return robot, result
    return get


def test_joints_outside_the_legs_are_held_inside_their_limits(folders):
    """TALOS's arms and grippers have their zero on a limit: robot init holds every joint outside the legs
    5° (at most a quarter of its range) inside its URDF limits, so the compliance feed-forward of an export
    does not command it past them."""
    robot = load_robot(folders["talos"])
    assert robot.hold, "no [hold] written"
    legs = {j for leg in robot.legs.values() for j in leg.joints}
    for col, name in enumerate(robot.joint_names):
        if name in legs:
            continue
        j = robot.model.joints[robot.model.getJointId(name)]
        lo, hi = robot.model.lowerPositionLimit[j.idx_q], robot.model.upperPositionLimit[j.idx_q]
        clear = min(np.radians(5.0), 0.25 * (hi - lo)) - 1e-9
        assert lo + clear <= robot.hold_q[col] <= hi - clear, name


def _urdf_mass(path: Path) -> float:
    return sum(float(m.get("value")) for m in ET.parse(path).getroot().iter("mass"))


@pytest.mark.parametrize("name", ROBOTS)
def test_init_finds_both_legs_the_soles_and_the_mass(folders, name):
    robot = load_robot(folders[name])
    assert robot.mass == pytest.approx(_urdf_mass(public_biped(name)), rel=1e-9)
    for side, leg in robot.legs.items():
        assert len(leg.joints) == 6, side
    assert 0.05 < robot.sole_width < robot.sole_length < 0.3
    assert 0.5 < robot.tread / robot.sole_width < 4
    # the stand pose: both soles flat on the floor, the COG above the middle of the feet
    robot_plan = plan(robot, "sway", {"n_steps": 1, "iterations": 0})
    np.testing.assert_allclose(robot_plan.com[0, 1], 0.0, atol=0.01)


@pytest.mark.parametrize(("name", "planner"), _cases(set(KNOWN)))
def test_every_planner_at_its_defaults_keeps_the_zmp_inside_the_soles(plans, name, planner):
    """3 mm inside, except where the planner's own reference ZMP lies on the sole's edge by design (strategy IV's
    toe phase: the foot turns about its toe edge) — there the ZMP follows it within 1 mm, never outside."""
    robot, p = plans(name, planner)
    margin = p.series["zmp_margin_m"]
    reference = support_margin(p.zmp_ref, p.feet, p.support, robot.sole_length, robot.sole_width)
    need = np.where(reference < 0.0, MARGIN, np.clip(reference - 0.001, 0.0, MARGIN))
    assert (margin >= need).all(), (margin.min(), p.warnings[:3])
    relaxed = np.flatnonzero(margin < MARGIN)
    if planner == "multiphase":     # only at the toe phases and the 0.2 s that lead the ZMP to the toe
        toe = np.flatnonzero(p.series["toe_phase"] > 0)
        assert all(np.abs(toe - i).min() * p.dt <= 0.2 + 1e-9 for i in relaxed)
    else:
        assert relaxed.size == 0


@pytest.mark.parametrize(("name", "planner"), _cases(INFEASIBLE))
def test_the_joints_put_each_sole_where_the_plan_has_it(plans, name, planner):
    """TALOS's and Romeo's sole centres lie 5–23 mm off their ankles: planned on the conventional twin, each
    sole rides on its twin foot where it is at the zero pose, so the legs reach it exactly (moved onto the
    twin's sole centre, it asked a stretched leg for 0.4 mm more than it has, and the knee flipped)."""
    _, p = plans(name, planner)
    assert p.metrics["sole_error_max_m"] < 1e-6


def centroidal_zmp(robot, base: np.ndarray, q: np.ndarray, dt: float) -> np.ndarray:
    """The ZMP (N,2) [m] from pinocchio's rate of centroidal momentum (ground wrench = ḣ_G − weight).

    v and a at frame t are the central differences of the configuration in the tangent space at q_t
    (``pin.difference``); the first and last frames are NaN.
    """
    model = robot.model
    data = model.createData()
    qp = base_to_pinocchio(base, q)
    weight = np.array([0.0, 0.0, -robot.mass * model.gravity.linear[2]])
    out = np.full((len(qp), 2), np.nan)
    for t in range(1, len(qp) - 1):
        ahead, back = pin.difference(model, qp[t], qp[t + 1]), pin.difference(model, qp[t], qp[t - 1])
        v, a = (ahead - back) / (2 * dt), (ahead + back) / dt**2
        pin.computeCentroidalMomentumTimeVariation(model, data, qp[t], v, a)
        force = data.dhg.linear + weight
        moment = np.cross(data.com[0], force) + data.dhg.angular
        out[t] = (-moment[1] / force[2], moment[0] / force[2])
    return out


@pytest.mark.parametrize(("name", "planner"), _cases(INFEASIBLE | JUMPS))
def test_the_reported_zmp_is_pinocchios_centroidal_zmp(plans, name, planner):
    robot, p = plans(name, planner)
    assert np.isfinite(p.q).all()
    ref = centroidal_zmp(robot, p.base, p.q, p.dt)
    assert np.abs(p.zmp - ref)[1:-1].max() < ZMP_AGREEMENT


@pytest.mark.parametrize(("name", "planner"), _cases(INFEASIBLE))
def test_a_servo_table_is_written(folders, tmp_path, name, planner):
    """``export --format servo-csv``: one row per frame, every value a finite number.  The URDFs' own
    velocity limits (Romeo's hip yaw: 0.32 rad/s) are below what some plans ask for in a few frames, so the
    table is written with --allow-violations; the violations are the servo check's findings."""
    out = tmp_path / "walk.servo.csv"
    assert main(["export", "--robot", str(folders[name]), "--planner", planner, "--format", "servo-csv",
                 "--out", str(out), "--allow-violations"]) == 0
    rows = [r for r in csv.reader(line for line in out.read_text().splitlines() if not line.startswith("#"))]
    header, body = rows[0], rows[1:]
    assert len(body) > 50 and all(len(r) == len(header) for r in body)
    assert np.isfinite(np.array(body, dtype=float)).all()


def test_a_hip_whose_axes_do_not_meet_reaches_every_pose_of_its_twin(tmp_path):
    """Unitree G1's hip pitch, roll and yaw axes lie 30 and 120 mm apart along a tilted thigh: rolled or pitched,
    its stretched leg reaches less far than its twin's, whose hip axes meet (7.9 mm of sole error at 10° of roll
    before).  The robot walks lower than the twin by the twin's sink, so every sole is where the plan has it;
    a robot whose legs are the twin's (TALOS) does not sink."""
    from gait_designer.planners.furuta.twin import twin

    folder = tmp_path / "g1"
    assert main(["robot", "init", str(public_biped("g1")), "--out", str(folder), "--servo", "dynamixel-x"]) == 0
    robot = load_robot(folder)
    t = twin(robot)
    assert 0.003 < t.sink < 0.015
    p = plan(robot, "vip", {"step_period": 1.6, "lateral_length_ratio": 1.0})
    assert p.metrics["sole_error_max_m"] < 1e-6
    assert not [w for w in p.warnings if "off its planned place" in w]
    assert p.base[:, 2].max() < plan(t.robot, "vip", {"step_period": 1.6, "lateral_length_ratio": 1.0}).base[:, 2].max()
    assert p.metrics["zmp_margin_min_m"] > MARGIN
    talos = tmp_path / "talos"
    assert main(["robot", "init", str(public_biped("talos")), "--out", str(talos)]) == 0
    assert twin(load_robot(talos)).sink == 0.0


@pytest.mark.parametrize("name", ["romeo", "icub"])
def test_a_toe_phase_turns_the_foot_about_the_robots_own_toe_edge(plans, name):
    """Romeo's and iCub's sole centres lie 23 and 46 mm ahead of the ankle: strategy IV plans them on a twin whose
    soles reach exactly to their toe edges (planners.furuta.twin.toe_twin), so while a heel is up the toe edge
    stays on the floor (it went 1.2 mm into it on a twin whose soles were centred on the ankle and shorter) and
    the ZMP lies on that edge."""
    from gait_designer.robots.kinematics import frame_poses

    robot, p = plans(name, "multiphase")
    L, W = robot.sole_length, robot.sole_width
    front = np.array([[L / 2, sy * W / 2, 0.0] for sy in (-1, 1)])
    heel = np.array([[-L / 2, sy * W / 2, 0.0] for sy in (-1, 1)])
    lifted = 0
    for side in ("left", "right"):
        R, P = frame_poses(robot, [robot.legs[side].frame_id], p.base, p.q)
        R, P = R[:, 0], P[:, 0]
        toe_z = (np.einsum("nij,kj->nki", R, front) + P[:, None, :])[:, :, 2]
        heel_z = (np.einsum("nij,kj->nki", R, heel) + P[:, None, :])[:, :, 2].min(axis=1)
        on_toe = (p.series["toe_phase"] > 0) & (p.support == side) & (heel_z > 1e-4)
        lifted += int(on_toe.sum())
        assert np.abs(toe_z[on_toe]).max() < 1e-6
        assert p.series["zmp_margin_m"][on_toe].max() < 0.002      # the ZMP at the toe edge
    assert lifted > 10
