"""Planner ``double-support`` (Furuta strategy III): Fig. 25's smaller lateral ZMP and no impulsive landing."""
from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import script_module

from gait_designer.planners import ParamError, plan
from gait_designer.planners.furuta import double_support_pendulum as dsp

steady_lateral_excursion = script_module("fidelity").steady_lateral_excursion   # Fig. 25's quantity


def landing_foot_speed(p) -> float:
    """Largest speed of a swing sole over the last sample before it lands [m/s]."""
    out = 0.0
    for _t0, t1 in p.info["single_support_s"][1:-1]:
        i = int(round(t1 / p.dt))
        sup = p.support[i - 2]
        sw = "left" if sup == "right" else "right"
        out = max(out, float(np.linalg.norm(p.feet[sw][i, :3] - p.feet[sw][i - 1, :3]) / p.dt))
    return out


def test_stamping_lateral_zmp_smaller_than_strategy_ii(mk3):
    """Fig. 25: with the double support, the lateral ZMP of stamping moves less than without (strategy II)."""
    ii = plan(mk3, "final-states", {"final_state": "stamp", "n_steps": 6})
    iii = plan(mk3, "double-support", {"final_state": "stamp", "n_steps": 6})
    assert steady_lateral_excursion(iii) < 0.7 * steady_lateral_excursion(ii)
    assert iii.warnings == []


def test_no_impulsive_landing(mk3):
    """The swing sole lands at rest: its last-sample speed vanishes with dt (an impact would not), unlike
    strategy II."""
    speeds = {}
    for dt in (0.01, 0.0025):
        iii = plan(mk3, "double-support", {"n_steps": 5, "dt": dt})
        ii = plan(mk3, "final-states", {"n_steps": 5, "dt": dt})
        speeds[dt] = (landing_foot_speed(iii), landing_foot_speed(ii))
    assert speeds[0.0025][0] < 0.35 * speeds[0.01][0]          # O(dt): no jump of speed
    assert speeds[0.0025][1] > 0.7 * speeds[0.01][1] > 0.02     # strategy II touches down moving
    assert speeds[0.0025][0] < 0.2 * speeds[0.0025][1]


def test_double_supports_reach_the_designed_state(mk3):
    p = plan(mk3, "double-support", {"n_steps": 6})
    assert len(p.info["double_supports"]) == 5
    for d in p.info["double_supports"]:
        assert d["state_miss"] < 1e-5
        assert d["pendulum_length_m"] is None or math.isfinite(d["pendulum_length_m"])
    # both soles stay on the floor during each double support
    for side in ("left", "right"):
        z = p.feet[side][p.support == "double", 2]
        assert np.max(np.abs(z)) < 1e-6


def test_virtual_pendulum_closed_forms():
    t = np.linspace(0, 0.15, 7)
    for w2 in (30.0, 0.0, -20.0):
        x, v, a = dsp.virtual_pendulum(0.01, 0.2, w2, -0.02, t)
        assert np.allclose(np.gradient(x, t)[2:-2], v[2:-2], rtol=2e-2)
        assert x[0] == pytest.approx(0.01) and v[0] == pytest.approx(0.2)
    w2 = dsp.solve_lateral_length(0.01, 0.3, 0.15)
    x, v, _ = dsp.virtual_pendulum(-0.01, 0.3, w2, 0.0, np.array([0.15]))
    assert x[0] == pytest.approx(0.01, abs=1e-9) and v[0] == pytest.approx(0.3, abs=1e-9)
    c = dsp.pivot_for_speed(0.0, 0.1, 40.0, 0.25, 0.15)
    assert dsp.virtual_pendulum(0.0, 0.1, 40.0, c, np.array([0.15]))[1][0] == pytest.approx(0.25)


def test_mk5_walks_its_papers_steps():
    """Mk.5's defaults are its paper walk (0.7 s, 50 mm): the final state is solved for the 50 mm step, which the
    plan walks without a landing note; a Table 3 row instead says how its angles were changed to land."""
    p = plan("mk5", "double-support")
    assert (p.params["step_period"], p.params["step_length"], p.params["final_state"]) == (0.7, 0.05, "step_length")
    assert np.all(np.isfinite(p.q))
    assert p.series["zmp_margin_m"][p.support != "double"].min() > 0
    assert not p.warnings
    steady = [s["step_length_m"] for s in p.info["steps"][1:-1]] if "steps" in p.info else []
    assert steady and np.allclose(steady, 0.05, atol=1e-3)
    row = plan("mk5", "double-support", {"final_state": "34mm"})
    assert [w.split(":")[0] for w in row.warnings] == ["final state 34mm"]          # the landing note


def test_bad_input(mk3):
    with pytest.raises(ParamError):
        plan(mk3, "double-support", {"double_support_ratio": 0.9})
    with pytest.raises(ParamError):
        plan(mk3, "double-support", {"final_state": "custom"})
