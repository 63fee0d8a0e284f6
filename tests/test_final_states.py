"""Planner ``final-states`` (Furuta strategy II): Tables 2 and 3, Fig. 24 step lengths, Fig. 14 foot width."""
from __future__ import annotations

import math

import numpy as np
import pytest

from gait_designer.planners import InfeasiblePlanError, ParamError, plan
from gait_designer.planners.furuta import final_state_steps as fs
from gait_designer.planners.furuta.leg_geometry import leg_layout


def steady_lengths(p) -> list[float]:
    return [st["step_length_m"] for st in p.info["steps"][1:-1]]


def test_table3_rows_give_their_step_lengths(mk3):
    """Fig. 24 (0.6 s period): the three rows of Table 3 walk about 11, 34 and 54 mm, in that order."""
    out = {}
    for row, mm in (("11mm", 11), ("34mm", 34), ("54mm", 54)):
        p = plan(mk3, "final-states", {"final_state": row, "step_period": 0.6, "n_steps": 6})
        lengths = steady_lengths(p)
        assert max(lengths) - min(lengths) < 1e-4
        assert lengths[0] == pytest.approx(mm / 1000, abs=0.0015)
        out[row] = lengths[0]
        # the footprints themselves are that far apart
        xs = sorted({round(f.x, 6) for f in p.footsteps})
        assert np.diff(xs).max() == pytest.approx(lengths[0], abs=1e-4)
        assert p.series["zmp_margin_m"][p.support != "double"].min() > 0
    assert out["11mm"] < out["34mm"] < out["54mm"]


def test_table_convention_round_trip_and_exchange():
    th, w = fs.table_to_b1(*fs.TABLE3["54mm"])
    back = fs.b1_to_table(th, w)
    assert np.allclose(back[0], fs.TABLE3["54mm"][0]) and np.allclose(back[1], fs.TABLE3["54mm"][1])
    a, b = fs.relabel(*fs.relabel(th, w))
    assert np.allclose(a, th) and np.allclose(b, w)
    # Table 3's rates turn every link alike: the relabelled state has the same pattern
    assert np.allclose(fs.relabel(th, w)[1], w)


def test_landing_posture_puts_the_foot_on_the_floor(mk3):
    sup, sw = leg_layout(mk3, "left"), leg_layout(mk3, "right")
    for row in ("11mm", "34mm", "54mm"):
        th, _ = fs.table_to_b1(*fs.TABLE3[row])
        land = fs.landing_posture(sup, sw, th)
        x0, _ = fs.stance(sup, sw, th)
        x1, z1 = fs.stance(sup, sw, land)
        assert abs(z1) < 1e-9 and x1 == pytest.approx(x0, abs=1e-9)
        assert np.max(np.abs(np.degrees(land - th))) < 5.0


def test_stamping_needs_a_3cm_foot(mk3):
    """Fig. 14: the lateral ZMP of stamping moves over less than 3 cm, so a 3 cm wide foot suffices;
    Mk.3's 6 cm sole holds it."""
    p = plan(mk3, "final-states", {"final_state": "stamp", "n_steps": 6})
    for side in ("left", "right"):
        m = p.support == side
        lat = p.zmp[m, 1] - p.feet[side][m, 1]
        assert np.ptp(lat) < 0.030
        assert np.max(np.abs(lat)) < 0.5 * mk3.sole_width
    assert np.ptp([f.x for f in p.footsteps]) < 1e-6      # stepping on the spot


def test_custom_defaults_equal_the_34mm_row(mk3):
    a = plan(mk3, "final-states", {"final_state": "custom", "n_steps": 4})
    b = plan(mk3, "final-states", {"final_state": "34mm", "n_steps": 4})
    assert np.allclose(a.q, b.q)
    c = plan(mk3, "final-states", {"final_state": "custom", "n_steps": 4, "theta_f_1": 12.0})
    assert not np.allclose(c.q, b.q)


def test_out_of_range_final_states(mk3):
    with pytest.raises(ParamError, match="theta_f_1"):
        plan(mk3, "final-states", {"final_state": "custom", "theta_f_1": 40})
    with pytest.raises(ParamError, match="theta_f_4"):
        plan(mk3, "final-states", {"final_state": "custom", "theta_f_4": 179, "theta_f_5": 175})
    with pytest.raises(InfeasiblePlanError, match=r"between \d+ and \d+ deg/s"):
        plan(mk3, "final-states", {"final_state": "custom", **{f"dtheta_f_{i}": 150 for i in (1, 2, 4, 5)}})
    with pytest.raises(ParamError):
        plan(mk3, "final-states", {"final_state": "99mm"})


def test_mk5_walks(tmp_path):
    p = plan("mk5", "final-states", {"final_state": "54mm", "step_period": 0.7})
    assert np.all(np.isfinite(p.q))
    assert p.series["zmp_margin_m"][p.support != "double"].min() > 0
    assert [w.split(":")[0] for w in p.warnings] == ["final state 54mm"]      # only the landing note
    assert steady_lengths(p)[0] == pytest.approx(0.051, abs=0.002)
    assert math.isfinite(p.metrics["energy_J"])


@pytest.mark.parametrize("planner", ["final-states", "double-support"])
@pytest.mark.parametrize("row,changed", [("11mm", 0.5), ("34mm", 2.8), ("54mm", 4.3)])
def test_a_table3_row_that_does_not_land_the_foot_says_so_with_the_angles_used(mk3, planner, row, changed):
    """Table 3's printed angles (rounded to the degree) leave the swing ankle below the support ankle on Mk.3's
    legs; the row is changed as little as possible to land the foot, and the plan says so: how far, by how much,
    the printed angles and the ones used (those of info["landing_correction_deg"] for strategy II)."""
    from gait_designer.planners.furuta.final_state_steps import TABLE3

    p = plan(mk3, planner, {"final_state": row, "n_steps": 3})
    notes = [w for w in p.warnings if w.startswith(f"final state {row}:")]
    assert len(notes) == 1, p.warnings
    printed = ", ".join(f"{v:.1f}" for v in TABLE3[row][0])
    assert f"θf = ({printed}) → (" in notes[0] and f"by up to {changed:.1f}°" in notes[0]
    if planner == "final-states":
        used = np.asarray(TABLE3[row][0]) + np.asarray(p.info["landing_correction_deg"]) * [1, 1, 1, -1, -1]
        assert ", ".join(f"{v:.1f}" for v in used) in notes[0]
    assert not [w for w in plan(mk3, planner, {"final_state": "stamp", "n_steps": 3}).warnings
                if w.startswith("final state")]


@pytest.mark.parametrize("planner", ["final-states", "double-support"])
def test_final_state_step_length_walks_the_asked_step(mk3, planner):
    """final_state=step_length solves the final state for step_length from Table 3's rows (linear between the rows
    at their stances on these legs, then landed at exactly that step): every steady step is that long, at a row's
    own stance it is that row, and Mk.5's 50 mm at 0.7 s can be asked of strategies II and III."""
    from gait_designer.planners.furuta.final_state_steps import TABLE3, landing_posture, stance, table_to_b1
    from gait_designer.planners.furuta.leg_geometry import leg_layout

    for length in (0.02, 0.045, 0.06):
        p = plan(mk3, planner, {"final_state": "step_length", "step_length": length, "n_steps": 5})
        steady = [st["step_length_m"] for st in p.info["steps"][:-1]]
        assert np.allclose(steady, length, atol=1e-6), (length, steady)
        assert not [w for w in p.warnings if w.startswith("final state")]
    legs = leg_layout(mk3, "left"), leg_layout(mk3, "right")
    row = table_to_b1(*TABLE3["34mm"])[0]
    at_row = stance(*legs, landing_posture(*legs, row))[0]
    a = plan(mk3, "final-states", {"final_state": "step_length", "step_length": at_row, "n_steps": 4})
    b = plan(mk3, "final-states", {"final_state": "34mm", "n_steps": 4})
    assert np.allclose(a.info["final_state_deg"], b.info["final_state_deg"], atol=1e-6)
    mk5 = plan("mk5", planner, {"final_state": "step_length", "step_length": 0.05, "step_period": 0.7})
    assert mk5.info["steps"][1]["step_length_m"] == pytest.approx(0.05, abs=1e-6)
    assert mk5.metrics["zmp_margin_min_m"] > 0
    with pytest.raises(ParamError, match="step_length=.*Table 3's rows"):
        plan(mk3, planner, {"final_state": "step_length", "step_length": 0.1})


def test_every_planner_takes_a_step_length():
    from gait_designer.planners import available_planners, get_planner

    for name in available_planners():
        assert "step_length" in [p.name for p in get_planner(name).params], name


def test_the_support_exchange_applies_the_impact_model_of_eq5():
    """Furuta Eq. 5 on the 5-link model at every touch-down of strategy II: the landing ankle stops, the
    angular momentum about it is kept (the floor's impulse acts there), kinetic energy is lost; the next step
    starts from those rates — not from the previous step's, which the landing foot, moving at Table 3's final
    rates, cannot keep."""
    import pinocchio as pin

    from gait_designer.planners.furuta import five_link as fl
    from gait_designer.planners.furuta import touchdown as td
    from gait_designer.planners.furuta.final_state_steps import relabel
    from gait_designer.robots import load_robot
    from gait_designer.robots.constrained_dynamics import mass_matrix

    robot = load_robot("mk3")
    p = plan(robot, "final-states")
    steps = p.info["steps"]
    model5 = fl.five_link_from_robot(robot, "left")
    model, fid = td._floating_model(model5)
    data = model.createData()
    changed = 0.0
    for k, step in enumerate(steps[:-1]):
        before, after = (np.asarray(step["touchdown_rad_s"][w]) for w in ("before", "after"))
        theta = np.radians(np.asarray(step["landing_theta_deg"]))
        q = np.concatenate([[0.0, 0.0], td._joint_coordinates(theta)])
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        J = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)[[0, 2]]
        links = td._joint_coordinates(after)
        root = -J[:, 2:] @ links                      # the old support ankle's velocity with the landing ankle at rest
        vs = [np.concatenate([[0.0, 0.0], td._joint_coordinates(before)]), np.concatenate([root, links])]
        assert root[1] >= 0.0                                                         # it lifts, not into the floor
        ankle = data.oMf[fid].translation
        momentum = []
        for v in vs:
            pin.computeCentroidalMomentum(model, data, q, v)
            momentum.append(data.hg.angular[1] + np.cross(data.com[0] - ankle, data.hg.linear)[1])
        assert momentum[1] == pytest.approx(momentum[0], rel=1e-9, abs=1e-12)      # about the landing ankle
        A = mass_matrix(model, data, q)
        assert vs[1] @ A @ vs[1] <= vs[0] @ A @ vs[0] + 1e-12                        # energy lost, never gained
        changed = max(changed, float(np.abs(after - before).max()))
        assert relabel(theta, after)[1] == pytest.approx(np.asarray(steps[k + 1]["start_rate_rad_s"]), abs=1e-9)
    assert changed > 0.1                                    # the impulse changes the rates: Eq. 5 is not the identity


def test_a_step_length_a_row_does_not_use_is_said_so():
    """A step_length moved from its default while a Table 3 row sets the step gets a warning naming the row's
    step and the choice that walks the asked one; at the default, or with final_state=step_length, none."""
    moved = plan("mk3", "final-states", {"step_length": 0.05, "final_state": "34mm"})
    note = [w for w in moved.warnings if "is not used" in w]
    assert len(note) == 1 and "final_state=34mm" in note[0] and "34.6 mm" in note[0] and "step_length" in note[0]
    for values in ({"final_state": "34mm"}, {"step_length": 0.05, "final_state": "step_length"}):
        assert not [w for w in plan("mk3", "final-states", values).warnings if "is not used" in w], values
