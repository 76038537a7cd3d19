"""The shipped long-rope cases, deep-shaft-stage and koepe-hoist (docs/model.md section 8): they load, their
statics are the closed forms of a rope hanging over its sheaves (joint: the platform's weight shared by four
ropes; above the exit sheave: plus the hanging rope's weight and the stretch moved past the sheave), and they
run."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from cableswing import Simulation, list_cases, load_case
from cableswing.analysis import exact_references as exact

#: case: its ropes' minimum breaking force [N] (docs/model.md section 8) and a run into its motion [s]
CASES = {"deep-shaft-stage": (1.10e6, 2.0), "koepe-hoist": (8.18e5, 2.5)}
cases = pytest.mark.parametrize("CASE", list(CASES))


@cases
def test_listed_and_loaded(CASE):
    assert CASE in list_cases()
    out = subprocess.run([sys.executable, "-m", "cableswing", "cases"], capture_output=True, text=True, check=True)
    assert CASE in out.stdout
    md = load_case(CASE).model
    assert md.m == 4 and md.breaking_loads() == [CASES[CASE][0]] * 4


@cases
def test_statics_are_the_closed_forms(CASE):
    md = load_case(CASE).model
    st = Simulation(load_case(CASE)).statics()
    lam = md.m_c * md.g / 4
    L, rho, s_v = md.per_cable("L")[0], md.per_cable("rho")[0], max(md.sheave_positions()[0])
    EA = md.per_cable("E")[0] * md.per_cable("A")[0]
    assert st.tension == pytest.approx([lam] * 4, rel=1e-9)
    rope = exact.static_tension(np.array([0.0]), lam, L, rho, md.g, s_v, EA)[0]
    # above the exit sheave the material the stretch moved past it adds rho g u(s_v) (0.98 N on the stage, 4.9 N
    # on the hoist), which the modes hold to within 1 % at n = 4 (as on the 400 m rope of test_rope_tension.py)
    stretch = rho * md.g * s_v * (lam + rho * md.g * (L - s_v)) / EA
    assert np.abs(st.rope_tension_max - rope).max() < 1e-2 * stretch
    assert rope > 1.25 * lam  # the rope's own 388 m (1000 m) add more than a quarter to the joint's tension
    sf = list(CASES[CASE][0] / st.rope_tension_max)
    assert st.to_dict()["safety_factor_static"] == pytest.approx(sf, rel=1e-12)


@cases
def test_it_runs_and_reports_the_rope_design_quantities(CASE):
    res = Simulation(load_case(CASE).replace(t_end=CASES[CASE][1])).run()  # into the winch's step
    s = res.summary()
    static = json.loads(res.ds.attrs["static_tension_N"])
    assert np.abs(res.ds.tension.values - static).max() > 0.01 * max(static)  # the motion has moved the platform
    sf = list(CASES[CASE][0] / np.asarray(s["rope_tension_max_N"]))
    assert s["safety_factor_dynamic"] == pytest.approx(sf, rel=1e-9)
    assert not s["slack"] and s["energy_balance"]["relative"] < 1e-5
