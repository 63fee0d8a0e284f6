"""The straight-legged planner (Kurazume Secs. III–IV) against the paper's simulation (Figs. 10–16, Table I)."""
from pathlib import Path

import numpy as np
import pytest

from gait_designer.planners import plan
from gait_designer.planners.common.evaluate import support_leg
from gait_designer.planners.common.footsteps import SIDES
from gait_designer.planners.common.params import resolve
from gait_designer.planners.common.presets import parse_preset
from gait_designer.planners.errors import ParamError
from gait_designer.planners.kurazume.cog_probes import probe_moves
from gait_designer.planners.kurazume.knee_bound import forced_bend, forced_bend_zmp_shift
from gait_designer.planners.kurazume.straight import PLANNER
from gait_designer.planners.kurazume.sway import start_walk
from gait_designer.planners.kurazume.sway_compensation import natural_sway_width
from gait_designer.planners.kurazume.waist_height import (
    bound_acceleration,
    leg_distance,
    leg_points,
    reach_heights,
    smooth_cover,
)
from gait_designer.robots import load_robot
from gait_designer.robots.geometry import crouch_com_height

PRESETS = Path(__file__).resolve().parent.parent / "static" / "presets"
LOW_WAIST_RATIO = 0.85   # Fig. 8 "keeps the low waist position and bends the knee joints": hip–ankle 0.85 of the leg


def _low_waist(robot) -> float:
    """COG height [m] of the conventional pattern: the crouch whose hip–ankle distance is 0.85 of the stretched
    leg (a standing knee of about 116°, about 120° in single support), to the millimetre."""
    return round(crouch_com_height(robot, LOW_WAIST_RATIO), 3)


def _sway_width(robot) -> float:
    """The sway width that keeps the ZMP nearest the sole centres at the paper's 2 s per step."""
    return round(natural_sway_width(com_height=_low_waist(robot), step_period=2.0, double_support_ratio=0.2,
                                    tread=robot.tread), 3)


@pytest.fixture(scope="module")
def paper():
    """HOAP-1 at the paper's settings: 4 s walking period, 100 iterations, 500 rad/s², both patterns starting
    from the conventional low waist (dt coarsened to 20 ms)."""
    robot = load_robot("hoap1")
    common = dict(n_steps=6, step_period=2.0, sway_width=_sway_width(robot), dt=0.02, com_height=_low_waist(robot))
    sway = plan(robot, "sway", common)
    heights = {}

    def seen(progress):
        if progress.motion is not None and progress.iteration:
            heights[progress.iteration] = progress.motion.series["cog_target_height"].copy()

    straight = plan(robot, "straight", dict(common, iterations=100, knee_acc_max=500.0), on_progress=seen)
    return robot, sway, straight, heights


def _cycle(p):
    t0, t1 = p.info["cycle_s"]
    return (p.t >= t0 - 1e-9) & (p.t < t1 - 1e-9)


def test_fig10_waist_moves_up_and_down_periodically(paper):
    _, sway, straight, heights = paper
    c = _cycle(straight)
    z = straight.com[:, 2]
    assert np.ptp(z[c]) > 1e-3 and np.ptp(sway.com[c, 2]) < 1e-5       # up-and-down vs constant height
    n = int(round(2.0 / straight.dt))
    i0 = int(np.flatnonzero(c)[0])
    step_a, step_b = z[i0:i0 + n], z[i0 + n:i0 + 2 * n]
    assert np.abs(step_a - step_b).max() < 0.3 * np.ptp(z[c])          # one step repeats the other
    # obtained gradually by the convergent calculation: the waist rises over the iterations
    # and the oscillation grows out of the constant height of the first iterate
    last = max(heights)
    means = [heights[i][c].mean() for i in (1, 5, 20, last)]
    assert np.all(np.diff(means) > 0)
    assert np.ptp(heights[1][c]) < np.ptp(heights[last][c])


def _single_supports(p, window):
    single = window & (p.support != "double")
    return np.split(np.flatnonzero(single), np.flatnonzero(np.diff(np.flatnonzero(single)) > 1) + 1)


def test_fig11_support_knee_stretches_twice_per_cycle(paper):
    """Fig. 11: the support knee reaches the stretched knee of Eq. 21 in both single supports of the cycle."""
    _, sway, straight, _ = paper
    phases = _single_supports(straight, _cycle(straight))
    assert len(phases) == 2
    for idx in phases:
        assert straight.series["knee_angle_deg"][idx].max() >= 179.5
        assert sway.series["knee_angle_deg"][idx].max() < 160.0
    every = _single_supports(straight, np.ones(straight.n, dtype=bool))   # and in every single support of the walk
    assert min(straight.series["knee_angle_deg"][idx].max() for idx in every) >= 179.5


def test_straight_converges_with_the_zmp_and_the_waist_height_settled(paper):
    """``converged``: the horizontal rectification and the waist height's change per iteration are both below
    the tolerance; the multi-body ZMP error of the last iterations no longer moves."""
    _, _, straight, heights = paper
    assert straight.metrics["converged"] is True and straight.metrics["iterations_run"] < 100
    last = max(heights)
    assert np.abs(heights[last] - heights[last - 1]).max() < straight.params["tolerance"] * 2
    assert straight.metrics["zmp_error_max_m"] < 1e-3


def test_the_knee_acceleration_is_reported_against_the_bound_and_a_binding_bound_holds():
    """The series ``knee_acceleration_rad_s2`` and ``info["knee_bound"]`` show the support knee's angular
    acceleration against ``knee_acc_max``; at the paper's 500 rad/s² the knee stays well under it, and a bound
    that binds limits it (within 10 %) while the knee still stretches in every single support."""
    robot = load_robot("hoap1")
    common = dict(n_steps=4, step_period=2.0, sway_width=_sway_width(robot), dt=0.02, com_height=_low_waist(robot))
    free = plan(robot, "straight", dict(common, knee_acc_max=500.0))
    acc = free.series["knee_acceleration_rad_s2"]
    knee = np.radians(free.series["knee_angle_deg"])             # the support knee, from the evaluation
    d2 = np.zeros(free.n)
    d2[1:-1] = -(knee[2:] - 2 * knee[1:-1] + knee[:-2]) / free.dt ** 2
    single = np.flatnonzero(free.support != "double")
    inner = single[np.isin(single - 1, single) & np.isin(single + 1, single)]
    assert np.abs(acc[inner] - d2[inner]).max() < 1e-6                   # the series is the support knee's
    assert free.info["knee_bound"]["largest_rad_s2"] == pytest.approx(np.abs(acc).max())
    assert np.abs(acc).max() < 500.0 and free.info["height_control"]["bounded"] == 0
    peak = free.info["knee_bound"]["largest_rad_s2"]
    tight = plan(robot, "straight", dict(common, knee_acc_max=round(0.6 * peak)))
    assert tight.info["height_control"]["bounded"] > 0 and tight.series["knee_bound_active"].any()
    assert np.abs(tight.series["knee_acceleration_rad_s2"]).max() <= 1.1 * round(0.6 * peak)
    for idx in _single_supports(tight, np.ones(tight.n, dtype=bool)):
        assert tight.series["knee_angle_deg"][idx].max() >= 179.5


def test_the_forced_bend_at_the_bound_moves_the_zmp_beyond_e_th(paper):
    """Sec. IV's bound is for ΔH forcing a stretched knee down: that bend, taken as quick as 500 rad/s² allows
    (Eq. 20's δ for ΔH, a Gaussian of peak acceleration a_max), moves HOAP-1's multi-body ZMP by several e_th,
    so the converged plan, whose ZMP error is below e_th, keeps its knee under the bound."""
    robot, _, straight, _ = paper
    delta, sigma = forced_bend(robot, "left", straight.params["delta_h"], 500.0)
    geo = leg_distance(robot, "left", np.zeros(1))[0]
    assert leg_distance(robot, "left", np.full(1, delta))[0] == pytest.approx(geo - straight.params["delta_h"],
                                                                               rel=1e-3)
    t = np.arange(-400, 401) * 1e-4
    f = delta * np.exp(-0.5 * (t / sigma) ** 2)
    assert np.abs(np.diff(f, 2)).max() / 1e-8 == pytest.approx(500.0, rel=1e-3)
    shift = straight.info["knee_bound"]["zmp_shift_at_bound_m"]
    assert shift > 3 * straight.params["e_th"]
    assert straight.metrics["zmp_error_max_m"] < straight.params["e_th"]
    assert straight.info["knee_bound"]["largest_rad_s2"] < 500.0
    # half the bound moves the ZMP about half as far: the shift is the knee's, not the window's
    half = forced_bend_zmp_shift(robot, straight.base, straight.q, straight.feet, straight.support, straight.dt,
                                 delta_h=straight.params["delta_h"] / 4, acc_max=250.0)
    assert 0.25 * shift < half < 0.75 * shift


def test_fig12_convergent_calculation_reduces_the_zmp_error_despite_the_height_changes(paper):
    _, _, straight, _ = paper
    without = straight.info["zmp_error_without_rectification_m"]
    assert straight.metrics["zmp_error_max_m"] < without
    assert straight.metrics["zmp_margin_min_m"] > 0.0


def test_figs14_to_16_knee_indices_and_torque_are_smaller(paper):
    _, sway, straight, _ = paper
    for key in ("ksi_mean", "kti_mean", "knee_torque_rms_Nm"):
        assert straight.metrics[key] < 0.7 * sway.metrics[key], key
    assert straight.metrics["knee_angle_max_deg"] > sway.metrics["knee_angle_max_deg"] + 20


def test_conventional_pattern_bends_the_knee_to_about_120_degrees(paper):
    _, sway, _, _ = paper
    assert 110.0 <= sway.metrics["knee_angle_max_deg"] <= 130.0
    assert np.ptp(sway.com[_cycle(sway), 2]) < 1e-5                     # and keeps the waist low and level


def test_table1_straight_legs_halve_the_actuators_energy_per_cycle(paper):
    """Table I: 13.3 J → 6.5 J (ratio 0.49) for all actuators in one walking cycle.  A slow walk's servos spend
    their energy mostly as the Joule heat of holding torque, Σ∫τ²/k_m² dt; the mechanical Σ∫|τ q̇| dt alone
    is about the same for both patterns (reported, not asserted)."""
    _, sway, straight, _ = paper
    el = {k: p.metrics["electrical_energy_cycle_J"] for k, p in (("sway", sway), ("straight", straight))}
    mech = {k: p.metrics["energy_cycle_J"] for k, p in (("sway", sway), ("straight", straight))}
    print(f"\nenergy per cycle, electrical: {el['sway']:.1f} J → {el['straight']:.1f} J "
          f"({el['straight'] / el['sway']:.2f}); mechanical: {mech['sway']:.2f} J → {mech['straight']:.2f} J")
    assert el["straight"] <= 0.55 * el["sway"], (el, mech)
    for p in (sway, straight):
        assert 0.0 < p.metrics["energy_cycle_J"] < p.metrics["electrical_energy_cycle_J"]
        assert p.metrics["electrical_energy_cycle_J"] < p.metrics["electrical_energy_J"]


def test_table1_joules_are_shown_beside_the_papers_with_the_actuator_model_named(paper):
    """The Metrics panel, the compare view and the command-line summary show Table I's joules beside ours and
    say that HOAP-1's actuator model is an estimate; robots the paper does not measure show none."""
    from gait_designer.app.cli import summary_text
    from gait_designer.app.metrics_view import compare_markdown, metrics_markdown

    _, sway, straight, _ = paper
    robot = load_robot("hoap1")
    panel = metrics_markdown(straight, robot)
    assert "Kurazume Table I at the paper's settings (HOAP-1's own motors) | 6.5 J |" in panel
    assert "estimated actuator model (Dynamixel XM430-W210 class" in panel and "not published" in panel
    assert "| 13.3 |" not in panel
    assert "| … the paper's (Kurazume Table I, HOAP-1) [J] | 6.5 | 13.3 | × 0.49 |" in compare_markdown(straight, sway)
    assert "Kurazume Table I gives 13.3 J per cycle" in summary_text(sway)
    other = plan("mk3", "sway", {"n_steps": 2, "iterations": 0})
    assert "Table I at the paper's" not in metrics_markdown(other, load_robot("mk3"))
    assert "| … the paper's (Kurazume Table I, HOAP-1) [J] | — | 13.3 | — |" in compare_markdown(other, sway)
    assert "the paper's" not in compare_markdown(other, other)


def test_kurazume_presets_start_both_patterns_from_the_conventional_low_waist():
    robot = load_robot("hoap1")
    docs = {}
    for path in sorted(PRESETS.glob("*kurazume_hoap1*.json")):
        preset = parse_preset(path.read_bytes(), source=path.name)
        docs[preset.planner] = preset.params
    assert set(docs) == {"sway", "straight"}
    for params in docs.values():
        assert params["com_height"] == pytest.approx(_low_waist(robot), abs=1e-9)
        assert params["step_period"] == 2.0 and params["iterations"] == 100
        assert params["sway_width"] == pytest.approx(_sway_width(robot), abs=1e-9)
    assert docs["straight"]["knee_acc_max"] == 500.0


@pytest.mark.parametrize("bad", [dict(knee_acc_max=0.0), dict(index="torque"), dict(delta_h=0.5),
                                 dict(iterations=-1), dict(e_th=-0.001), dict(step_period=10.0)])
def test_out_of_range_parameters_raise(bad):
    with pytest.raises(ParamError):
        plan("hoap1", "straight", bad)


@pytest.mark.parametrize("planner", ["sway", "straight"])
def test_an_unreachable_height_gives_warnings_not_a_crash(planner):
    p = plan("hoap1", planner, {"com_height": 0.35, "n_steps": 2, "iterations": 3})
    assert p.warnings and any("reach" in w for w in p.warnings)
    for a in (p.com, p.zmp, p.base, p.q):
        assert np.all(np.isfinite(a))
    assert all(np.isfinite(v) for v in p.metrics.values() if isinstance(v, float))


def test_linear_probe_picks_the_circle_search_candidate():
    robot = load_robot("hoap1")
    params = resolve(PLANNER.params, {"n_steps": 3}, robot=robot)
    params["com_height"] = 0.24
    start = start_walk(robot, params)
    fs, tr = start.footsteps, start.sway
    leg = support_leg(fs.support, fs.feet, tr.zmp)
    mask = fs.support != "double"
    kw = dict(radius=0.001, index="ksi", dt=fs.dt)
    circle = probe_moves(robot, start.state, fs.feet, tr.zmp, tr.heading, leg, mask, method="circle", **kw)
    linear = probe_moves(robot, start.state, fs.feet, tr.zmp, tr.heading, leg, mask, method="linear", **kw)
    same = np.all(np.abs(circle - linear) < 1e-12, axis=1)[mask]
    assert same.mean() > 0.9
    assert np.any(circle[mask, 2] > 0)         # bent knees: the search lifts the COG


def test_the_gradient_search_reaches_the_walk_of_the_circle_search():
    """ΔP_min by the index gradient from two probes (the default) against Fig. 6's circle of eight candidates
    solved one by one, over the whole convergent calculation at the paper's settings (the straight-legged
    preset, 100 iterations): the same walk within half a millimetre, the same stretched knee and energy."""
    path = next(PRESETS.glob("*kurazume_hoap1_straight*.json"))
    preset = parse_preset(path.read_bytes(), source=path.name)
    walks = {m: plan(preset.robot, "straight", dict(preset.params, probe=m, dt=0.02, n_steps=6))
             for m in ("linear", "circle")}
    a, b = walks["linear"], walks["circle"]
    assert a.params["probe"] == "linear" == PLANNER.params[[p.name for p in PLANNER.params].index("probe")].default
    assert np.abs(a.com - b.com).max() < 6e-4 and np.abs(a.base[:, 2] - b.base[:, 2]).max() < 5e-4
    assert a.metrics["knee_angle_max_deg"] == pytest.approx(b.metrics["knee_angle_max_deg"], abs=0.05)
    assert a.metrics["electrical_energy_cycle_J"] == pytest.approx(b.metrics["electrical_energy_cycle_J"], rel=2e-3)
    assert a.metrics["ksi_mean"] == pytest.approx(b.metrics["ksi_mean"], rel=0.05)


def test_bound_acceleration_meets_the_bound_and_leaves_smooth_trajectories_alone():
    t = np.linspace(0.0, 1.0, 201)
    kinked = np.abs(t - 0.5)
    for bound in (1e-3, 1e-4):
        y = bound_acceleration(kinked, bound, lower=0.0)
        assert np.abs(np.diff(y, 2)).max() <= bound * 1.01 and y.min() >= 0.0
    smooth = 0.1 * np.sin(2 * np.pi * t)
    assert np.array_equal(bound_acceleration(smooth, 1e-2), smooth)


def test_smooth_cover_never_lies_below():
    h = np.zeros(100)
    h[40:45] = [0.001, 0.003, 0.002, 0.004, 0.001]
    cov = smooth_cover(h, 6)
    assert np.all(cov >= h - 1e-15) and np.abs(np.diff(cov, 2)).max() < 0.5 * h.max()


def test_reach_heights_bring_every_hip_within_reach():
    robot = load_robot("hoap1")
    params = resolve(PLANNER.params, {"n_steps": 3, "com_height": 0.3}, robot=robot)
    start = start_walk(robot, params)
    fs = start.footsteps
    base = start.state.base.copy()
    base[:, 2] += reach_heights(robot, base, fs.feet, fs.support)
    from gait_designer.planners.kurazume.waist_height import (
        SINGLE_KNEE_MIN_DEG,
        STANCE_KNEE_MIN_DEG,
        SWING_KNEE_MIN_DEG,
    )

    for side in SIDES:
        hip, ankle = leg_points(robot, side, base, fs.feet[side])
        margin = np.where(fs.support == "double", STANCE_KNEE_MIN_DEG,
                          np.where(fs.support == side, SINGLE_KNEE_MIN_DEG, SWING_KNEE_MIN_DEG))
        assert np.all(np.linalg.norm(hip - ankle, axis=1) <= leg_distance(robot, side, np.radians(margin)) + 1e-9)


@pytest.fixture(scope="module")
def mk1_start():
    robot = load_robot("mk1")              # five-joint legs: the numeric leg IK
    params = resolve(PLANNER.params, {"n_steps": 2}, robot=robot)
    start = start_walk(robot, params)
    fs, tr = start.footsteps, start.sway
    return robot, start, support_leg(fs.support, fs.feet, tr.zmp), fs.support != "double"


def test_kept_joint_changes_and_bounded_steps_leave_the_probe_choice_alone(mk1_start, monkeypatch):
    import gait_designer.planners.kurazume.cog_probes as cog_probes
    from gait_designer.planners.kurazume.convergent import solve_motion

    robot, start, leg, mask = mk1_start
    fs, tr = start.footsteps, start.sway
    kw = dict(radius=0.001, index="ksi", dt=fs.dt, method="linear")
    memo: dict = {}
    first = probe_moves(robot, start.state, fs.feet, tr.zmp, tr.heading, leg, mask, memo=memo, **kw)
    assert memo and np.any(first[mask] != 0.0)
    # the next iterate: the COG moved by the chosen moves, the legs followed
    nxt = solve_motion(robot, start.state.target + first, fs.feet, start.base_rot, fs.dt, previous=start.state)
    warm = probe_moves(robot, nxt, fs.feet, tr.zmp, tr.heading, leg, mask, memo=memo, **kw)
    monkeypatch.setattr(cog_probes, "PROBE_MAX_ITER", 80)     # the solver's own bound: every frame runs to the end
    cold = probe_moves(robot, nxt, fs.feet, tr.zmp, tr.heading, leg, mask, **kw)
    assert np.array_equal(warm, cold)


def test_a_bounded_leg_solve_reports_what_it_still_misses(mk1_start):
    from gait_designer.robots.errors import KinematicsError
    from gait_designer.robots.ik import leg_ik
    from gait_designer.robots.rotations import yaw_matrix

    robot, start, _, _ = mk1_start
    sole = start.footsteps.feet["left"]
    args = (robot, "left", start.state.base, sole[:, :3], yaw_matrix(sole[:, 3]))
    full = leg_ik(*args)
    assert np.array_equal(leg_ik(*args, max_iter=80).q, full.q)          # the default bound
    assert full.shortfall.max() == 0.0
    one = leg_ik(*args, max_iter=1)                                     # one step from the cold start
    assert one.shortfall.max() > 1e-6 and np.all(one.shortfall >= 0.0)
    for bad in (0, 2.5, True):
        with pytest.raises(KinematicsError):
            leg_ik(*args, max_iter=bad)


def test_flexion_of_distance_inverts_the_cosine_rule_and_mirrors_beyond_the_leg():
    from gait_designer.planners.kurazume.stance_knee import flexion_of_distance

    robot = load_robot("hoap1")
    f = np.radians(np.linspace(0.0, 120.0, 25))
    d = leg_distance(robot, "left", f)
    assert np.abs(flexion_of_distance(robot, "left", d) - f).max() < 1e-7
    beyond = flexion_of_distance(robot, "left", d[0] + np.array([1e-4, 4e-4]), signed=True)
    assert np.all(beyond < 0) and beyond[1] == pytest.approx(2 * beyond[0])       # the mirrored square root
    assert np.all(flexion_of_distance(robot, "left", d[0] + np.array([1e-4, 4e-4])) == 0.0)


def test_soft_stretch_is_a_c1_max_with_zero():
    from gait_designer.planners.kurazume.stance_knee import soft_stretch

    w = np.radians(2.0)
    x = np.linspace(-3 * w, 3 * w, 6001)
    y = soft_stretch(x, w)
    assert np.all(y >= np.maximum(x, 0.0) - 1e-15) and np.all(y[x <= -w] == 0) and np.all(y[x >= w] == x[x >= w])
    slope = np.diff(y) / np.diff(x)
    assert np.abs(np.diff(slope)).max() < 2e-3                       # no corner: the slope changes gradually


def test_double_supports_join_the_single_supports_smoothly():
    from gait_designer.planners.kurazume.stance_knee import join_double_supports

    t = np.linspace(0.0, 1.0, 101)
    z = 0.2 + 0.01 * np.sin(6 * t)
    fixed = (t < 0.3) | (t > 0.6)
    out = join_double_supports(np.where(fixed, z, 0.0), fixed)
    assert np.array_equal(out[fixed], z[fixed])                     # the single supports' heights stay
    d2 = out[2:] - 2 * out[1:-1] + out[:-2]
    assert np.abs(d2).max() < 2 * np.abs(z[2:] - 2 * z[1:-1] + z[:-2]).max()   # no step, no kink at the joins
    # the smoothest curve: any other curve through the same fixed samples has a larger Σ (D² z)²
    other = out + np.where(fixed, 0.0, 1e-4 * np.sin(np.pi * (t - 0.3) / 0.3))
    assert (np.diff(other, 2) ** 2).sum() > (d2 ** 2).sum()


def test_eq19_on_the_knee_with_free_ends_solves_its_normal_equations():
    from gait_designer.planners.kurazume.stance_knee import smooth_free

    rng = np.random.default_rng(3)
    target, x, k = rng.normal(size=40), rng.normal(size=40), 7.0
    e = smooth_free(target, k, x)
    D = np.zeros((38, 40))
    for i in range(38):
        D[i, i:i + 3] = (1.0, -2.0, 1.0)
    assert np.abs(e - target + 0.25 * k * D.T @ D @ (e + x)).max() < 1e-12


def test_join_double_supports_reproduces_a_smooth_curve_across_gaps_of_one_sample():
    """The least Σ (D² z)² through samples of a quadratic is that quadratic, also where two free runs are one
    fixed sample apart (they are solved together)."""
    from gait_designer.planners.kurazume.stance_knee import join_double_supports

    i = np.arange(12.0)
    fixed = np.ones(12, dtype=bool)
    fixed[[3, 4, 6, 7]] = False
    out = join_double_supports(np.where(fixed, i ** 2, 0.0), fixed)
    assert np.abs(out - i ** 2).max() < 1e-9


def test_a_diverging_stretched_knee_is_planned_with_the_margin_and_said_so():
    """Mk.3 with four steps: the stretched-knee calculation diverges; the plan is the margin reading's (the same
    walk as asking for it), with a warning, and counts as a fallback for the default search."""
    stretched = plan("mk3", "straight", {"n_steps": 4, "knee_control": "stretch", "height_smoothing": 0.1})
    margin = plan("mk3", "straight", {"n_steps": 4, "knee_control": "margin", "height_smoothing": 0.1})
    assert stretched.info["knee_control"] == "margin" and stretched.info.get("fallback") is True
    assert any("planned with knee_control=margin" in w for w in stretched.warnings)
    np.testing.assert_allclose(stretched.q, margin.q, atol=1e-12)
    assert "fallback" not in margin.info and margin.info["knee_control"] == "margin"
