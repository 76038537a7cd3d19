"""Newton's stopping test in the statics (core/statics.py): converged wherever the equilibrium exists, at any load
and rope length, and a failure's hint true of the last iterate.

References: with l = 0 and the symmetric layout each of the m cables carries m_c g / m at its joint, and the
rope hanging from the exit sheave s_v adds its own weight above it, T(s) = lam + rho g (L - max(s, s_v))
(analysis/exact_references.py); the enriched basis gives the joint's stretch exactly at any n
(tests/test_statics.py derives u(1) = (lam L + rho g h (L - h / 2)) / EA, h = L - s_v).
"""

from __future__ import annotations

import numpy as np
import pytest

from cableswing import Simulation, Study, load_case
from cableswing.analysis import exact_references as exact
from cableswing.analysis.global_sensitivity import OK
from cableswing.core.statics import StaticsError, static_equilibrium

from .conftest import PAPER, parameters
from .test_statics import exact_stretch

#: a deep-shaft stage: 400 m ropes over an exit sheave 10 m from the drum, 390 m hanging;
#: a 40 t stage on four 8 cm^2 steel ropes of 6 kg/m: the rope's weight adds 23 % to the joint's tension above it
SHAFT = {"L": 400.0, "rho": 6.0, "A": 8e-4, "E": 1e11, "m_c": 4e4}
SHAFT_EXIT = 10.0  # m


def _check_taut_statics(model, p, m_c, L, EA, rho, s_v):
    st = static_equilibrium(model, p, np.zeros(model.m))
    lam = m_c * PAPER["g"] / model.m
    np.testing.assert_allclose(st.tension, lam, rtol=1e-12)
    assert st.iterations <= 5  # Newton's quadratic convergence: measured 2
    u_end = np.asarray(model["cable_end_displacement"](st.q, 0 * st.q, 0, 0, 0, p)).ravel()
    np.testing.assert_allclose(u_end, exact_stretch(lam, L, EA, rho, PAPER["g"], s_v), rtol=1e-9)
    return st, lam


@pytest.mark.parametrize("m_c", [6.67e5, 1e6])
@pytest.mark.parametrize("basis, n, constraint", [("enriched", 1, "linear"), ("paper", 10, "linear")])
def test_heavy_platform_statics_converge_to_the_weight_share(models, m_c, basis, n, constraint):
    """m_c = 6.67e5 and 1e6 kg: 55 and 83 times the paper's platform; the cables stretch by 0.5 and 0.75 m.
    The relative step test that stopped Newton before (1e-13) never passed: the steps stayed at 2e-13 to 8e-13,
    round-off, and the statics reported a failure and blamed the cables' tautness."""
    model = models(n, basis, constraint)
    p = parameters(model, m_c=m_c)
    if basis == "enriched":
        _check_taut_statics(model, p, m_c, PAPER["L"], PAPER["E"] * PAPER["A"], PAPER["rho"], 5.42)
    else:  # the paper basis falls short of the stretch like 1/n (tests/test_statics.py): the tension only
        np.testing.assert_allclose(static_equilibrium(model, p, np.zeros(4)).tension, m_c * PAPER["g"] / 4, rtol=1e-12)


def test_heavy_platform_statics_from_the_command_line():
    # the reported case: `cableswing statics --case paper-swing --set basis=enriched --set n=1 --set m_c=6.67e5`
    sc = load_case("paper-swing").replace(basis="enriched", n=1, m_c=6.67e5)
    np.testing.assert_allclose(Simulation(sc).statics().tension, 6.67e5 * 10.0 / 4, rtol=1e-12)


@pytest.mark.parametrize("n", [16, pytest.param(24, marks=pytest.mark.slow)])
def test_long_rope_statics_at_high_n(large_models, n):
    """The shaft at n = 16 and 24 (generated once into pytest's cache: 63 s and 118 s on the shared machine).
    The joint's tension and stretch are exact; the tension along the hanging rope, the rope's weight
    (rho g h = 23.4 kN over 390 m) above the joint's share, is within 0.1 % of that weight away from the exit
    sheave's kink, which a sum of smooth modes rounds off (measured 14 N at n = 16, 11 N at n = 24; n = 1:
    3.4 kN)."""
    model = large_models(n, "enriched")
    p = parameters(model, **SHAFT)
    for i in range(1, model.m + 1):
        p[model.parameter_index("sheave_s", i, 3)] = SHAFT_EXIT
    st, lam = _check_taut_statics(model, p, SHAFT["m_c"], SHAFT["L"], SHAFT["E"] * SHAFT["A"], SHAFT["rho"], SHAFT_EXIT)
    xi = np.array([0.1, 0.5, 0.9, 0.99])
    T = np.array([float(model["axial_tension"](st.q, 0 * st.q, 0, 0, 0, p, x)[0]) for x in xi])
    want = exact.static_tension(xi * SHAFT["L"], lam, SHAFT["L"], SHAFT["rho"], PAPER["g"], SHAFT_EXIT)
    weight = SHAFT["rho"] * PAPER["g"] * (SHAFT["L"] - SHAFT_EXIT)
    assert np.abs(T - want).max() < 1e-3 * weight


def test_a_failure_with_taut_cables_does_not_blame_tautness(models):
    model = models(1, "enriched", "linear")
    with pytest.raises(StaticsError) as e:
        static_equilibrium(model, parameters(model), np.zeros(4), max_iter=1)
    msg = str(e.value)
    assert "every cable is taut at the last iterate (tensions 30000, 30000, 30000, 30000 N)" in msg
    assert "check that every cable is taut" not in msg


def test_a_failure_with_a_slack_cable_names_it(models):
    """Joints all on one side of the centroid: the moment balance needs a negative tension in cable 3, the one
    farthest from the centroid's side (x = y = 0 outside the joints' outline)."""
    model = models(1, "enriched", "linear")
    p = parameters(model)
    for i, (x, y) in enumerate([(1.0, 1.0), (2.0, 1.0), (2.0, 2.0), (1.0, 2.0)], start=1):
        p[model.parameter_index("joint_x", i)], p[model.parameter_index("joint_y", i)] = x, y
    with pytest.raises(StaticsError, match=r"at the last iterate cable\(s\) 3 \(-[0-9.e+]+ N\) carry no tension"):
        static_equilibrium(model, p, np.zeros(4), max_iter=1)


def test_a_study_over_heavy_platforms_runs_every_sample():
    """m_c from 5e5 to 1e6 kg: before, a third of the runs failed in the statics and the study gave no indices."""
    sc = load_case("paper-swing").replace(basis="enriched", n=1, t_end=0.2)
    ds = Study(sc, {"m_c": {"low": 5e5, "high": 1e6}}, "morris", 2, ["peak_tension"], 0).run().ds
    assert ds.status.values.size == 4 and np.all(ds.status.values == OK)
    # actuator A starts at 1 s: over 0.2 s every cable holds its static share m_c g / 4
    np.testing.assert_allclose(ds.Y.values[:, 0], ds.X.values[:, 0] * PAPER["g"] / 4, rtol=1e-9)
    assert np.isfinite(ds.mu_star.values).all()  # the indices are there
