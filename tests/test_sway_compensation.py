"""The sway compensation trajectory (Kurazume Eqs. 1–6)."""
import math

import numpy as np
import pytest

from gait_designer.planners.common.footsteps import footsteps_from_params, plan_footsteps
from gait_designer.planners.common.support_polygon import support_margin
from gait_designer.planners.kurazume.sway_blocks import periodic_speed
from gait_designer.planners.kurazume.sway_compensation import natural_sway_width, sway_compensation
from gait_designer.planners.kurazume.sway_segment import sample_segments
from gait_designer.robots import GRAVITY, SHIPPED_ROBOTS

Z, T, S, TREAD = 0.2, 0.6, 0.05, 0.08
SOLE = (0.09, 0.05)


def walk(n=8, **kw):
    args = dict(n_steps=n, step_length=S, step_period=T, double_support_ratio=0.2, tread=TREAD, dt=0.005)
    args.update(kw)
    return plan_footsteps(**args)


@pytest.fixture(scope="module", params=[3, 8])
def traj(request):
    fs = walk(request.param)
    W = natural_sway_width(com_height=Z, step_period=T, double_support_ratio=0.2, tread=TREAD)
    return fs, sway_compensation(fs, com_height=Z, sway_width=W, sole=SOLE)


def test_zmp_of_every_segment_lies_on_its_support_line(traj):
    fs, tr = traj
    A = Z / GRAVITY
    for seg in tr.segments_m():
        tau = np.linspace(0.0, seg.duration, 9)
        pos, _, acc = seg.cog(tau)
        zmp = pos - A * acc                       # Eq. 1 from the COG of Eqs. 4-5
        theta, d = seg.line()                     # Eq. 2
        resid = zmp[:, 0] * math.cos(theta) + zmp[:, 1] * math.sin(theta) - d
        assert np.abs(resid).max() < 1e-6
        assert np.abs(zmp - seg.zmp(tau)).max() < 1e-6
        # and the line joins two sole centres of the walk
        centres = np.array([[p.u * fs.step_length, p.y] for p in fs.prints])
        for end in (seg.a, seg.b):
            assert np.min(np.linalg.norm(centres - end, axis=1)) < 1e-12


def test_paper_coefficients_reproduce_eqs_4_and_5(traj):
    _, tr = traj
    w = 1.0 / math.sqrt(Z / GRAVITY)
    for seg in tr.segments_m()[::3]:
        c = seg.paper_coefficients()
        t = np.linspace(0, seg.duration, 5)
        x = c["C1x"] * np.exp(w * t) + c["C2x"] * np.exp(-w * t) + c["a2"] * t ** 2 + c["a1"] * t + c["a0"]
        y = c["C1y"] * np.exp(w * t) + c["C2y"] * np.exp(-w * t) + c["b2"] * t ** 2 + c["b1"] * t + c["b0"]
        pos, _, _ = seg.cog(t)
        assert np.allclose(pos, np.column_stack([x, y]), atol=1e-9)


def test_cog_is_c1_and_zmp_continuous_across_segments(traj):
    _, tr = traj
    segs = tr.segments_m()
    for a, b in zip(segs[:-1], segs[1:]):
        assert a.t0 + a.duration == pytest.approx(b.t0, abs=1e-9)
        pa, va, _ = a.cog(np.array([a.duration]))
        pb, vb, _ = b.cog(np.array([0.0]))
        assert np.abs(pa - pb).max() < 1e-9 and np.abs(va - vb).max() < 1e-8
        assert np.abs(a.zmp(np.array([a.duration])) - b.zmp(np.array([0.0]))).max() < 1e-9


def test_walk_starts_and_ends_at_rest(traj):
    fs, tr = traj
    segs = tr.segments_m()
    p0, v0, a0 = segs[0].cog(np.array([0.0]))
    assert np.abs(p0).max() < 1e-12 and np.abs(v0).max() < 1e-12 and np.abs(a0).max() < 1e-9
    last = segs[-1]
    p1, v1, a1 = last.cog(np.array([last.duration]))
    end = np.array([fs.footsteps[-1].x, 0.5 * (fs.footsteps[-1].y + fs.footsteps[-2].y)])
    assert np.abs(p1 - end).max() < 1e-9 and np.abs(v1).max() < 1e-9 and np.abs(a1).max() < 1e-7
    # sampled: the first and last samples sit still, the ZMP under the COG
    assert np.abs(tr.cog_uy_vel[[0, -1]]).max() < 1e-9
    assert np.abs(tr.zmp[[0, -1]] - tr.cog[[0, -1], :2]).max() < 1e-7


def test_steady_walking_has_the_sway_width_and_the_periodic_speed():
    fs = walk(10)
    W = 0.05
    tr = sway_compensation(fs, com_height=Z, sway_width=W)
    mids = fs.mid_single[3:-3]
    pos, vel, _, _ = sample_segments(tr.segments, mids)
    assert np.allclose(np.abs(pos[:, 1]), W / 2, atol=1e-9)       # peak-to-peak sway W
    assert np.abs(vel[:, 1]).max() < 1e-9                          # lateral extreme at mid single support
    assert np.allclose(pos[:, 0], np.round(pos[:, 0]), atol=1e-9)  # COG above the sole centre (u integer)
    # the forward speed there: the closed form of docs/planner-math.md §A1, written independently
    A = Z / GRAVITY
    h = 0.5 * T / math.sqrt(A)
    v_y = W / (T - 2 * math.sqrt(A) * math.tanh(h))
    v_x = v_y * S / TREAD
    C = (S - v_x * T) / (4 * math.sinh(h))
    V_b = v_x + 2 * C / math.sqrt(A) * math.cosh(h)
    assert periodic_speed(A, T, TREAD, W) * S == pytest.approx(V_b, rel=1e-9)
    assert np.allclose(vel[:, 0] * S, V_b, rtol=1e-7)


def test_sampled_zmp_matches_the_discrete_single_mass_model():
    fs = walk(6, dt=0.001)
    tr = sway_compensation(fs, com_height=Z, sway_width=0.05)
    c = tr.cog[:, :2]
    A = Z / GRAVITY
    acc = (c[2:] - 2 * c[1:-1] + c[:-2]) / fs.dt ** 2
    zmp_fd = c[1:-1] - A * acc
    assert np.abs(zmp_fd - tr.zmp[1:-1]).max() < 2e-4


def test_zmp_stays_in_the_support_polygon_for_a_suitable_sway_width(traj):
    fs, tr = traj
    assert tr.zmp_in_soles
    margin = support_margin(tr.zmp, fs.feet, fs.support, *SOLE)
    assert margin.min() > 0.0


def test_an_unsuitable_sway_width_is_reported():
    fs = walk(8)
    tr = sway_compensation(fs, com_height=Z, sway_width=0.0, sole=SOLE)
    assert not tr.zmp_in_soles
    assert support_margin(tr.zmp, fs.feet, fs.support, *SOLE).min() < 0


def test_natural_sway_width_minimises_the_single_support_zmp_offset():
    W0 = natural_sway_width(com_height=Z, step_period=T, double_support_ratio=0.2, tread=TREAD)
    assert 0 < W0 < TREAD

    def offset(W):
        fs = walk(10)
        tr = sway_compensation(fs, com_height=Z, sway_width=W)
        steady = (fs.t > fs.mid_single[3]) & (fs.t < fs.mid_single[-4]) & (fs.support != "double")
        d = [np.linalg.norm(tr.zmp[i] - fs.feet[fs.support[i]][i, :2]) for i in np.flatnonzero(steady)]
        return float(np.sqrt(np.mean(np.square(d))))

    assert offset(W0) < offset(W0 - 0.01) and offset(W0) < offset(W0 + 0.01)


def test_turning_walk_is_continuous_and_follows_the_feet():
    fs = walk(8, turn_deg=12.0)
    tr = sway_compensation(fs, com_height=Z, sway_width=0.05)
    step = np.linalg.norm(np.diff(tr.cog[:, :2], axis=0), axis=1)
    assert step.max() < 0.5 * fs.dt   # under 0.5 m/s everywhere: no jumps
    assert tr.heading[-1] == pytest.approx(fs.footsteps[-1].yaw, abs=1e-9)
    # the turned walk is the straight one, mapped
    straight = sway_compensation(walk(8), com_height=Z, sway_width=0.05)
    xy, _ = fs.path.to_world(straight.cog_uy[:, 0], straight.cog_uy[:, 1])
    assert np.allclose(xy, tr.cog[:, :2], atol=1e-12)


def test_a_re_plan_reuses_the_blocks_and_gives_the_same_trajectory():
    from gait_designer.planners.kurazume import sway_blocks as blocks

    fs = walk(8)
    blocks.clear_cache()
    solved = []
    real = blocks._solve_chain

    def counting(*args):
        solved.append(1)
        return real(*args)

    blocks._solve_chain = counting
    try:
        first = sway_compensation(fs, com_height=Z, sway_width=0.05, sole=SOLE)
        n_first = len(solved)
        first.segments[0].coef[:] = 99.0          # a caller scribbling on its copy must not reach the kept block
        again = sway_compensation(fs, com_height=Z, sway_width=0.05, sole=SOLE)
        n_again = len(solved) - n_first
        other = sway_compensation(fs, com_height=Z, sway_width=0.04, sole=SOLE)   # another width: solved afresh
    finally:
        blocks._solve_chain = real
    assert n_first == 3 and n_again == 0 and len(solved) == 6    # start, steady window, stop
    blocks.clear_cache()
    fresh = sway_compensation(fs, com_height=Z, sway_width=0.05, sole=SOLE)
    for a in ("cog", "zmp", "cog_uy_vel", "cog_uy_acc"):
        assert np.array_equal(getattr(again, a), getattr(fresh, a))
    assert np.abs(other.cog[:, 1] - fresh.cog[:, 1]).max() > 1e-3


def test_the_one_point_state_rows_equal_the_batched_ones():
    """SegmentChain.state_row (scalars, for the boundary conditions) is state_rows at one point (Eqs. 4–5)."""
    from gait_designer.planners.kurazume.segment_conditions import SegmentChain
    from gait_designer.planners.kurazume.sway_blocks import window_specs

    fs = walk(8)
    specs = [sp for k in range(4) for sp in window_specs(fs, k, SOLE)]
    chain = SegmentChain(specs, Z / GRAVITY, TREAD)
    js = np.repeat(np.arange(len(specs)), 3)
    taus = np.array([[0.0, 0.4 * sp.T, sp.T] for sp in specs]).ravel()
    rows, off = chain.state_rows(js, taus)
    for m, (j, tau) in enumerate(zip(js.tolist(), taus.tolist())):
        r, o = chain.state_row(j, tau)
        np.testing.assert_allclose(r, rows[m], rtol=1e-14, atol=1e-15)
        np.testing.assert_allclose(o, off[m], rtol=0, atol=0)


@pytest.mark.parametrize("name", SHIPPED_ROBOTS)
def test_the_default_sway_width_follows_the_period_and_keeps_the_reference_zmp_in_the_soles(name):
    """Unset, ``sway_width`` is the natural width at the walk's own step period and COG height: from 1 s to 4 s
    per step the reference ZMP stays inside the soles (at a fixed width it left them by up to 39 mm on HOAP-1);
    set, it stays as set."""
    from gait_designer.planners import plan
    from gait_designer.robots import load_robot

    robot = load_robot(name)
    for period in (1.0, 2.0, 3.0, 4.0):
        p = plan(robot, "sway", {"step_period": period, "iterations": 0})
        natural = natural_sway_width(com_height=p.params["com_height"], step_period=period,
                                     double_support_ratio=p.params["double_support_ratio"], tread=robot.tread)
        assert p.params["sway_width"] == pytest.approx(natural, abs=0.002)
        margin = support_margin(p.zmp_ref, p.feet, p.support, robot.sole_length, robot.sole_width)
        assert margin.min() > 0.0, (period, margin.min())
    assert plan(robot, "sway", {"step_period": 2.0, "sway_width": 0.03, "iterations": 0}).params["sway_width"] == 0.03
    from gait_designer.planners import get_planner

    entry = get_planner("sway").to_json_for(robot)
    (width,) = [e for e in entry["params"] if e["name"] == "sway_width"]
    assert width["follows"] == ["com_height", "step_period", "double_support_ratio"]


@pytest.mark.parametrize("name", SHIPPED_ROBOTS)
def test_the_reference_zmp_stays_inside_the_soles_for_every_period_in_range(name):
    """``step_period``'s range starts at the shortest period at which the robot's default walk keeps its
    reference ZMP inside the soles (sway's, straight's and preview's, which share it): every slider step from
    there to 1 s, and 2 to 4 s, keeps it inside; one step below, it leaves them (at 0.3 s Mk.3's left by 33 mm)."""
    from gait_designer.planners import ParamError, get_planner, plan
    from gait_designer.planners.common.params import params_for
    from gait_designer.robots import load_robot

    robot = load_robot(name)
    for planner in ("sway", "straight", "preview"):
        (spec,) = [p for p in params_for(get_planner(planner).params, robot) if p.name == "step_period"]
        assert spec.min >= 0.4, planner
    low, step = spec.min, spec.step
    periods = [round(low + k * step, 9) for k in range(int(round((1.0 - low) / step)) + 1)] + [2.0, 3.0, 4.0]
    for period in periods:
        p = plan(robot, "sway", {"step_period": period, "iterations": 0})
        margin = support_margin(p.zmp_ref, p.feet, p.support, robot.sole_length, robot.sole_width)
        assert margin.min() > 0.0, (period, margin.min())
    with pytest.raises(ParamError, match="step_period=.* is out of range"):
        plan(robot, "sway", {"step_period": round(low - step, 9)})
    quick = round(low - step, 9)                 # one slider step below the range: the soles do not hold it
    fs = footsteps_from_params(p.params, robot.tread, step_period=quick)
    tr = sway_compensation(fs, com_height=p.params["com_height"], sole=(robot.sole_length, robot.sole_width),
                           sway_width=natural_sway_width(com_height=p.params["com_height"], step_period=quick,
                                                         double_support_ratio=p.params["double_support_ratio"],
                                                         tread=robot.tread))
    assert support_margin(tr.zmp, fs.feet, fs.support, robot.sole_length, robot.sole_width).min() < 0.0
