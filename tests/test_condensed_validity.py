"""The condensed model's a priori validity check (analysis/condensed_validity.py) against the measured error.

Every condensed run estimates its tension error against the full model from the full model's modes and the
run's own tensions, and warns above ``output.warn_error_N``. Here the warning's prediction is set beside the
error that ``condensation-check`` measures on the same short run (same basis and n): the warning must fire
where the measured error exceeds the threshold (a 400 m shaft rope, whose first cable mode is six times its
bounce frequency) and stay silent where it does not (the paper's rig, a factor 26), and the estimate must be
within a factor of 3 of the measured error.
"""

from __future__ import annotations

import json
import logging

import numpy as np
import pytest

from cableswing import Simulation, load_case
from cableswing.analysis.condensed_validity import excitation_bandwidth, validity_text
from cableswing.config.checks import ScenarioError

SHORT = {"basis": "enriched", "n": 1, "t_end": 2.0}  # across the paper profile's break at 1 s
SHAFT = {"L": 400.0, "sheave_s": [5.0, 10.0, 12.0], "rho": 8.0, "m_c": 4e4, "A": 1e-3, "I_c": [4e5, 4e5, 1e5]}
RIGS = {
    "paper-swing damped": ("paper-swing", {"eta": 1e-4}),
    "shaft damped": ("paper-swing", {**SHAFT, "eta": 1e-4}),
    "shaft undamped": ("paper-swing", SHAFT),
    "paper-fig9 (impulsive start)": ("paper-fig9", {}),
}


@pytest.fixture(scope="module")
def measured():
    """condensed_and_measured per rig, computed once: a condensed run and a condensation check (two more runs),
    6 to 9 s a rig on 2 shared cores, which the separation and threshold tests take from the rigs' own test."""
    cache = {}

    def get(rig: str):
        if rig not in cache:
            cache[rig] = condensed_and_measured(rig)
        return cache[rig]

    return get


def condensed_and_measured(rig: str):
    case, changes = RIGS[rig]
    sc = load_case(case).replace(**{**SHORT, **changes})
    # on the check's own integrator (CVODES): the estimate scales with the run's dynamic tension, which the
    # default's Radau gives 3e-5 apart
    res = Simulation(sc.replace(reduction="condensed", integrator="cvodes")).run()
    check = Simulation(sc).condensation_check()
    # the check reports the same a priori estimate beside its measurement
    assert check["a_priori"] == pytest.approx(res.summary()["condensed_validity"], rel=1e-9)
    return sc, res, check["tension"]["max_N"]


@pytest.mark.parametrize("rig", RIGS)
def test_warning_fires_exactly_where_the_measured_error_exceeds_the_threshold(rig, measured):
    sc, res, error = measured(rig)
    validity = res.summary()["condensed_validity"]
    threshold = sc.output.warn_threshold(json.loads(res.ds.attrs["static_tension_N"]))
    assert threshold == pytest.approx(1e-3 * max(json.loads(res.ds.attrs["static_tension_N"])))
    warned = [w for w in res.warnings() if "condensed model's tension is estimated" in w]
    assert bool(warned) == (error > threshold)
    assert 1 / 3 < error / validity["error_estimate_N"] < 3
    if warned:
        assert "condensed" in warned[0] and f"{validity['error_estimate_N']:.4g} N" in warned[0]
        assert "reduction = 'none'" in warned[0]


def test_separation_is_the_full_models_modes(measured):
    _, res, _ = measured("shaft undamped")
    v = res.summary()["condensed_validity"]
    modes = Simulation(load_case("paper-swing").replace(**SHORT, **SHAFT)).modes()
    assert v["first_cable_mode_hz"] == pytest.approx(modes.lowest("cable"), rel=1e-12)
    assert v["highest_platform_mode_hz"] == pytest.approx(modes.lowest("bounce"), rel=1e-12)
    # the paper profile's start over t_start = 1 s reaches about 1 Hz, above the 0.83 Hz bounce
    assert v["excitation_frequency_hz"] == 1.0 and modes.lowest("bounce") < 1.0
    assert v["separation"] == pytest.approx(modes.lowest("cable") / 1.0, rel=1e-12)


def test_a_threshold_above_the_estimate_silences_it(measured):
    sc, res, _ = measured("shaft damped")
    est = res.summary()["condensed_validity"]["error_estimate_N"]
    quiet = Simulation(sc.replace(reduction="condensed", **{"output.warn_error_N": 1.01 * est})).run()
    assert not [w for w in quiet.warnings() if "estimated" in w]
    assert any("estimated" in w for w in res.warnings())


def test_full_runs_have_no_estimate():
    res = Simulation(load_case("paper-swing").replace(**{**SHORT, "t_end": 0.2})).run()
    assert res.summary()["condensed_validity"] is None


def test_warn_error_must_be_a_positive_number():
    with pytest.raises(ScenarioError, match=r"output\.warn_error_N = -1.*must be"):
        load_case("paper-swing").replace(**{"output.warn_error_N": -1})


def test_header_line_names_the_reduction(caplog):
    sc = load_case("paper-swing").replace(**{**SHORT, "t_end": 0.1})
    with caplog.at_level(logging.INFO, logger="cableswing"):
        Simulation(sc.replace(reduction="condensed")).run()
        Simulation(sc).run()
    heads = [r.getMessage() for r in caplog.records if "t_end = " in r.getMessage()]
    assert "m4s3-enriched-n1-linear, condensed, ODE" in heads[0]
    assert "condensed" not in heads[-1]


def test_excitation_bandwidth_of_a_sine_and_of_rest():
    t = np.arange(0.0, 20.0 + 1e-9, 0.01)
    f = excitation_bandwidth(t, np.cos(2 * np.pi * 1.5 * t)[:, None])
    assert abs(f - 1.5) < 3 / 20  # within three bins of 1 / 20 s
    assert excitation_bandwidth(t, np.zeros((len(t), 2))) == 0.0


def test_a_model_without_cable_modes_has_nothing_to_leave_out():
    """The paper basis at n = 1: the constraints take each cable's one mode, so the full model has no cable mode
    and the estimate is 0; the full model itself agrees (its cables' inertia rides with the platform)."""
    sc = load_case("paper-swing").replace(n=1, t_end=2.0, reduction="condensed")
    s = Simulation(sc).run().summary()
    v = s["condensed_validity"]
    assert v["first_cable_mode_hz"] is None and v["separation"] is None and v["error_estimate_N"] == 0.0
    assert "no cable mode" in validity_text(v) and not [w for w in s["warnings"] if "condensed" in w]
    check = Simulation(sc).condensation_check()
    assert check["tension"]["max_N"] < check["threshold_N"]
