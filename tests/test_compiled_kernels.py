"""The compiled kernels (robots/_kernels/compiled_*.py) give the numpy reference kernels' numbers, and the switch
between them (``GAIT_DESIGNER_KERNELS``, ``preload_kernels``) does what it says."""
from __future__ import annotations

import numpy as np
import pytest
from kin_cases import get_robot, random_base, random_q, robot_params, smooth_motion, standing_feet

from gait_designer.planners import plan
from gait_designer.robots._kernels import compiled
from gait_designer.robots.dynamics import inverse_dynamics
from gait_designer.robots.ik import com_ik, leg_ik, whole_body_ik
from gait_designer.robots.kinematics import body_poses, center_of_mass, frame_poses
from gait_designer.robots.rotations import base_pose
from gait_designer.robots.zmp import multibody_zmp, zmp_and_com

pytestmark = pytest.mark.skipif(not compiled.available(), reason="numba is not installed")


@pytest.fixture
def kernels(monkeypatch):
    """``kernels("numpy" | "compiled")`` switches this test's kernels; the process's state is restored after."""
    monkeypatch.setitem(compiled._STATE, "loaded", compiled._STATE["loaded"])

    def use(kind: str) -> None:
        monkeypatch.setenv(compiled.KERNELS_ENV, kind)
        assert compiled.enabled() is (kind == "compiled")

    return use


def _both(kernels, fn):
    kernels("numpy")
    ref = fn()
    kernels("compiled")
    return ref, fn()


@pytest.mark.parametrize("name", robot_params())
def test_compiled_zmp_and_com_equal_the_numpy_kernels(name, kernels):
    """Eqs. 7–8 on a smooth random motion of every robot and fixture (prismatic joints, tilted axes, offset
    placements), on the floor and on a raised plane."""
    robot = get_robot(name)
    base, q, _, _ = smooth_motion(np.random.default_rng(5), robot.dof, dt=0.01, duration=2.0)
    for plane in (0.0, 0.05):
        (z0, c0), (z1, c1) = _both(kernels, lambda: zmp_and_com(robot, base, q, 0.01, plane_z=plane))
        np.testing.assert_allclose(z1, z0, rtol=0, atol=1e-9)
        np.testing.assert_allclose(c1, c0, rtol=0, atol=1e-12)
    ref, fast = _both(kernels, lambda: multibody_zmp(robot, base[:2], q[:2], 0.01))   # fewer frames than the stencil
    np.testing.assert_allclose(fast, ref, rtol=0, atol=1e-12)


@pytest.mark.parametrize("name", robot_params())
def test_compiled_poses_equal_the_numpy_kernels(name, kernels):
    """Forward kinematics: every body's pose and the soles' frames, compiled and not."""
    robot = get_robot(name)
    rng = np.random.default_rng(4)
    base, q = random_base(rng, 60), random_q(robot, rng, 60)
    fids = [robot.legs[side].frame_id for side in ("left", "right")]
    (R0, p0), (R1, p1) = _both(kernels, lambda: body_poses(robot, base, q))
    np.testing.assert_allclose(R1, R0, rtol=0, atol=1e-12)
    np.testing.assert_allclose(p1, p0, rtol=0, atol=1e-12)
    (R0, p0), (R1, p1) = _both(kernels, lambda: frame_poses(robot, fids, base, q))
    np.testing.assert_allclose(R1, R0, rtol=0, atol=1e-12)
    np.testing.assert_allclose(p1, p0, rtol=0, atol=1e-12)


@pytest.mark.parametrize("name", robot_params())
def test_compiled_leg_ik_equals_the_numpy_kernels(name, kernels):
    """The analytic leg IK, compiled, on targets from random poses (tilted waists and soles) and beyond reach."""
    robot = get_robot(name)
    rng = np.random.default_rng(8)
    n = 150
    base, q = random_base(rng, n), random_q(robot, rng, n)
    for side in ("left", "right"):
        R, p = frame_poses(robot, [robot.legs[side].frame_id], base, q)
        p = p[:, 0] + np.where(np.arange(n)[:, None] % 5 == 0, 0.3 * (p[:, 0] - base[:, :3]), 0.0)  # some too far
        ref, fast = _both(kernels, lambda: leg_ik(robot, side, base, p, R[:, 0]))
        assert (ref.shortfall > 0).any()
        np.testing.assert_allclose(fast.q, ref.q, rtol=0, atol=1e-9)
        np.testing.assert_allclose(fast.shortfall, ref.shortfall, rtol=0, atol=1e-12)


@pytest.mark.parametrize("name", robot_params())
def test_compiled_com_ik_equals_the_numpy_kernels(name, kernels):
    """Kurazume's step 2 (the waist for a COG trajectory): the compiled centre of mass in its iteration."""
    robot = get_robot(name)
    geo, feet = standing_feet(robot, 40)
    com = center_of_mass(robot, base_pose(np.tile([0.0, 0.0, -geo["left"].sole_p0[2]], (40, 1))),
                         np.zeros((40, robot.dof)))
    com[:, 0] += np.linspace(-0.01, 0.01, 40)
    com[:, 2] -= np.linspace(0.01, 0.03, 40)
    (b0, q0, _), (b1, q1, _) = _both(kernels, lambda: com_ik(robot, com, feet))
    np.testing.assert_allclose(b1, b0, rtol=0, atol=1e-9)
    np.testing.assert_allclose(q1, q0, rtol=0, atol=1e-9)


@pytest.mark.parametrize("name", robot_params())
def test_compiled_inverse_dynamics_equals_the_numpy_kernels(name, kernels):
    """The joint torques and the feet's wrenches of a walk-like motion in all three phases, the double support
    split at a given ZMP and at the wrench's own."""
    robot = get_robot(name)
    base, q, _, _ = smooth_motion(np.random.default_rng(9), robot.dof, dt=0.01, duration=1.5)
    n = base.shape[0]
    support = ["left"] * (n // 3) + ["double"] * (n // 3) + ["right"] * (n - 2 * (n // 3))
    _, feet = standing_feet(robot, n)
    for zmp in (None, np.column_stack([np.linspace(-0.01, 0.01, n), np.zeros(n)])):
        ref, fast = _both(kernels, lambda: inverse_dynamics(robot, base, q, 0.01, support, feet, zmp))
        np.testing.assert_allclose(fast.tau, ref.tau, rtol=0, atol=1e-9)
        np.testing.assert_allclose(fast.qdot, ref.qdot, rtol=0, atol=1e-12)
        for side in ("left", "right"):
            np.testing.assert_allclose(fast.wrenches[side], ref.wrenches[side], rtol=0, atol=1e-9)


def test_compiled_kernels_give_the_same_plan(kernels):
    """A whole plan (the convergent calculation iterates IK and ZMP) is the same with either kernel set."""
    ref, fast = _both(kernels, lambda: plan("mk3", "sway", {"n_steps": 4}))
    assert fast.metrics.keys() == ref.metrics.keys()
    for key, value in ref.metrics.items():
        if isinstance(value, float) and key != "plan_time_s":
            assert fast.metrics[key] == pytest.approx(value, rel=1e-7, abs=1e-9), key
    np.testing.assert_allclose(fast.q, ref.q, rtol=0, atol=1e-9)
    np.testing.assert_allclose(fast.zmp, ref.zmp, rtol=0, atol=1e-9)
    np.testing.assert_allclose(fast.com, ref.com, rtol=0, atol=1e-9)


def test_the_numpy_setting_keeps_the_numpy_kernels_after_a_preload(kernels, monkeypatch):
    kernels("numpy")
    compiled.preload()
    assert compiled.enabled() is False
    monkeypatch.delenv(compiled.KERNELS_ENV)
    compiled._STATE["loaded"] = False
    assert compiled.enabled() is False           # the default: numpy until preloaded
    compiled.preload()
    assert compiled.enabled() is True


def test_whole_body_ik_with_the_compiled_kernels_meets_the_soles(kernels):
    """The compiled IK's own check: the soles land on their targets (forward kinematics, not the reference)."""
    kernels("compiled")
    robot = get_robot("hoap1")
    n = 50
    base = base_pose(np.column_stack([np.linspace(0, 0.05, n), np.zeros(n), np.full(n, 0.26)]))
    feet = {s: np.column_stack([np.linspace(0, 0.04, n), np.full(n, 0.04 if s == "left" else -0.04),
                                np.linspace(0, 0.02, n), np.linspace(0, 0.2, n)]) for s in ("left", "right")}
    q, short = whole_body_ik(robot, base, feet)
    for side in ("left", "right"):
        _, p = frame_poses(robot, [robot.legs[side].frame_id], base, q)
        assert np.all(short[side] == 0)
        np.testing.assert_allclose(p[:, 0], feet[side][:, :3], rtol=0, atol=1e-9)
