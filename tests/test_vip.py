"""Planner ``vip`` (Furuta strategy I): ZMP of Fig. 20, σ of Eqs. 21–23, start and stop, Mk.5 of Fig. 22."""
from __future__ import annotations

import math

import numpy as np
import pytest

from gait_designer.planners import InfeasiblePlanError, ParamError, plan


@pytest.fixture(scope="module")
def walk(mk3):
    return plan(mk3, "vip", {"n_steps": 8})


def sole_frame_zmp(p, side):
    """ZMP of the single supports on ``side`` in its sole frame: (forward, inward) [m]."""
    m = p.support == side
    d = p.zmp[m] - p.feet[side][m, :2]
    yaw = p.feet[side][m, 3]
    fwd = np.cos(yaw) * d[:, 0] + np.sin(yaw) * d[:, 1]
    lat = -np.sin(yaw) * d[:, 0] + np.cos(yaw) * d[:, 1]
    return fwd, (-lat if side == "left" else lat)


def test_single_support_zmp_as_fig20(walk, mk3):
    """Fig. 20: single-support ZMP within −30…30 mm sagittally and 0…20 mm laterally (inwards of the sole centre)."""
    for side in ("left", "right"):
        fwd, inward = sole_frame_zmp(walk, side)
        assert fwd.min() > -0.030 and fwd.max() < 0.030
        assert inward.min() > -0.003 and inward.max() < 0.020
        assert np.all(np.abs(fwd) < 0.5 * mk3.sole_length) and np.all(np.abs(inward) < 0.5 * mk3.sole_width)
    assert walk.warnings == []


def test_model_end_lean_matches_sigma(walk):
    """θ1(T) of the linear model = −σ θ1s for every step that starts leaning (Eq. 23's reading of Eq. 21)."""
    steps = walk.info["steps"]
    for st in steps[1:]:
        assert st["theta1_T_model_deg"] == pytest.approx(-st["sigma"] * st["theta1s_deg"], abs=1e-6)


def test_sigma_one_repeats_steps(walk):
    steady = [st for st in walk.info["steps"] if st["sigma"] is not None and abs(st["sigma"] - 1) < 1e-9]
    assert len(steady) >= 3
    lengths = [st["step_length_m"] for st in steady]
    assert max(lengths) - min(lengths) < 1e-4
    assert lengths[0] == pytest.approx(0.04, abs=0.002)
    # two steady steps on the same foot, each after a steady step, have the same joint trajectory
    ss = walk.info["single_support_s"]
    k = [st["step"] for st in steady]
    a, b = k[1], k[3]
    ia = (walk.t >= ss[a - 1][0] + 0.015) & (walk.t < ss[a - 1][1] - 0.015)
    ib = (walk.t >= ss[b - 1][0] + 0.015) & (walk.t < ss[b - 1][1] - 0.015)
    n = min(ia.sum(), ib.sum())
    assert np.allclose(walk.q[ia][:n], walk.q[ib][:n], atol=1e-5)


@pytest.mark.parametrize("sigma,grows", [(1.1, True), (0.9, False)])
def test_sigma_changes_step_length(mk3, sigma, grows):
    p = plan(mk3, "vip", {"n_steps": 9, "sigma": sigma, "ramp_steps": 2, "step_length": 0.03})
    steady = [st["step_length_m"] for st in p.info["steps"] if st["sigma"] == pytest.approx(sigma)]
    assert len(steady) >= 3
    diffs = np.diff(steady)
    assert np.all(diffs > 0) if grows else np.all(diffs < 0)


def test_ramp_to_zero_ends_at_rest(walk):
    last = walk.info["steps"][-1]
    assert last["sigma"] == 0.0 and abs(last["step_length_m"]) < 1e-4
    v = np.diff(walk.base[-2:, :3], axis=0) / walk.dt
    assert np.max(np.abs(v)) < 1e-3
    assert np.max(np.abs(np.diff(walk.q[-2:], axis=0))) / walk.dt < 1e-2
    # first and last footprints of each side are side by side
    fl, fr = walk.feet["left"][-1], walk.feet["right"][-1]
    assert abs(fl[0] - fr[0]) < 1e-4


def test_required_speed_and_kick_reported(walk):
    """Eq. 24 as printed, F = K_kick (θ̇1s − θ̇1(0)), with K_kick from the robot's own 5-link model: F is the force
    at the hip whose moment about the ankle is the push that gives the step its speed (F L = u_k, every step);
    the first step gets its speed from the start double support, not a kick."""
    L = walk.info["leg_length_m"]
    for st in walk.info["steps"]:
        assert st["dtheta1s_rad_s"] >= 0 and math.isfinite(st["kick_force_N"])
        assert st["kick_force_N"] * L == pytest.approx(st["kick_moment_Nm"], rel=1e-9, abs=1e-12)
    assert walk.info["steps"][0]["kick_force_N"] == 0.0
    later = walk.info["steps"][1:]
    nominal = [st for st in later if st["kick_time_s"] == walk.params["kick_time"]]
    assert len(nominal) >= 3                 # most pushes keep the nominal kick time
    for st in nominal:
        assert st["kick_force_N"] == pytest.approx(
            walk.info["k_kick_N_s_per_rad"] * (st["dtheta1s_rad_s"] - st["dtheta1_0_rad_s"]), rel=1e-7)
    assert walk.series["kick_force_N"].shape == (walk.n,)
    assert np.count_nonzero(walk.series["kick_force_N"]) == len(later)



def test_mk5_walks_fig22():
    """Mk.5, 0.7 s period, its 50 mm maximum step: start, steady, stop without NaN, ZMP in the sole, no warnings."""
    p = plan("mk5", "vip", {"step_period": 0.7, "step_length": 0.05, "n_steps": 8})
    assert np.all(np.isfinite(p.q)) and np.all(np.isfinite(p.zmp))
    single = p.support != "double"
    assert p.series["zmp_margin_m"][single].min() > 0
    assert p.warnings == []
    steady = [st["step_length_m"] for st in p.info["steps"] if st["sigma"] == 1.0]
    assert steady and steady[0] == pytest.approx(0.05, abs=0.002)


def test_bad_input(mk3):
    with pytest.raises(ParamError):
        plan(mk3, "vip", {"sigma": 3.0})
    with pytest.raises(ParamError):
        plan(mk3, "vip", {"step_period": 0.05})
    with pytest.raises(InfeasiblePlanError, match="lean"):
        plan(mk3, "vip", {"sigma": 1.5, "n_steps": 20, "step_length": 0.08})


def _single_supports(p):
    """(side, first, last) sample indices of each single support of plan ``p``."""
    out, start = [], 0
    for k in range(1, len(p.support) + 1):
        if k == len(p.support) or p.support[k] != p.support[start]:
            if p.support[start] != "double":
                out.append((p.support[start], start, k - 1))
            start = k
    return out


@pytest.mark.parametrize("dwell", [0.1, 0.15])
def test_swing_dwell_hovers_at_both_ends_and_keeps_the_lift_and_the_footsteps(mk3, walk, dwell):
    """``swing_dwell``: in the first and last ``dwell`` of each steady single support the swing sole does not move
    forward; it is never lower than Eq. 11's lift (the plan without the dwell) and the walk lands where it did."""
    hover = plan(mk3, "vip", {"n_steps": 8, "swing_dwell": dwell})
    land = np.array([(f.x, f.y) for f in hover.footsteps])
    assert np.abs(land - np.array([(f.x, f.y) for f in walk.footsteps])).max() < 1e-9
    supports = _single_supports(hover)
    assert len(supports) == 8
    for sup, i0, i1 in supports[2:-2]:
        sw = "right" if sup == "left" else "left"
        t, x = hover.t[i0:i1 + 1], hover.feet[sw][i0:i1 + 1, 0]
        s = (t - t[0]) / (t[-1] - t[0] + hover.dt)
        # the sagittal 5-link geometry holds the ankle; the legs' roll moves the sole by a fraction of a millimetre
        assert np.ptp(x[s < dwell - 1e-9]) < 5e-4 and np.ptp(x[s > 1 - dwell + 1e-9]) < 5e-4
        assert np.ptp(x) > 0.05                     # it does step (two 40 mm steps from behind to ahead)
        z_hover, z_paper = hover.feet[sw][i0:i1 + 1, 2], walk.feet[sw][i0:i1 + 1, 2]
        # Eq. 11's height, or higher where the re-timed sole is beyond the stretched leg (it stays stretched)
        assert (z_hover - z_paper).min() > -1e-4 and (z_hover - z_paper).max() < 0.002 and z_paper.max() > 0.01


@pytest.mark.parametrize("name", ["mk3", "mk4", "hoap1"])
def test_the_first_lift_off_keeps_the_zmp_on_the_lateral_model(name):
    """The first step leaves rest with the leg leaning: Eq. 26's pelvis coupling fades in as |sin|³ there (no
    pelvis roll acceleration at lift-off), so the multi-body ZMP as the foot lifts is the lateral model's (it was
    3–8 mm off with sin², the trunk jerked sideways); later in that step it strays further from the model (the
    trade is stated in lateral_pendulum.pelvis_fade), but not beyond the soles."""
    from gait_designer.robots import load_robot

    p = plan(load_robot(name), "vip")
    i = int(round(p.params["step_period"] / p.dt)) + 1          # the first frame of the first single support
    assert p.support[i] == "left"
    assert abs(p.zmp[i, 1] - p.zmp_ref[i, 1]) < 2e-3
    assert p.metrics["zmp_margin_min_m"] > 0.005


def test_the_robot_stands_on_its_sole_before_the_first_lift_off():
    """At rest on one foot the ZMP is under the centre of mass: where Eq. 25's apex would put the COG beyond the
    sole's inner edge (HOAP-1 at 0.6 s: 7.0° against the 5.9° its 60 mm sole allows), the weight shift stops
    REST_MARGIN inside it."""
    from gait_designer.planners.furuta import lateral_pendulum as la
    from gait_designer.planners.furuta.lateral_pendulum import REST_MARGIN, rest_lean
    from gait_designer.robots import load_robot

    robot = load_robot("hoap1")
    p = plan(robot, "vip")
    lat = la.lateral_model(robot, "left", la.KAPPA_EQ31)
    alpha = lat.alpha / math.sqrt(p.params["lateral_length_ratio"])
    assert lat.q_m / math.cosh(alpha * p.params["step_period"] / 2) > rest_lean(robot, lat)   # the apex is beyond
    i = int(round(p.params["step_period"] / p.dt))
    inward = p.feet["left"][i, 1] - p.com[i, 1]            # the COG's distance inwards of the left sole centre
    assert 0.0 < inward <= 0.5 * robot.sole_width - REST_MARGIN + 1e-3
