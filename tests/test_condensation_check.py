"""The condensation check (Simulation.condensation_check, `cableswing condensation-check`) against independent
computations: the two runs' difference computed here from two Results, and the platform frequencies against
the full model's modal analysis and the exact transfer-matrix frequencies.

The condensed model keeps the platform and the cables' static stiffness, and adds the cables' inertia in
their static shape (Guyan): its linearised platform frequencies are Rayleigh quotients of the static shape,
above the exact ones by order (f / f_cable)^2 times the cables' share of the kinetic energy, (5.3 / 131.7)^2
x 7 kg / 3000 kg = 4e-6 for bounce; measured 2e-6 against the exact 5.31038 Hz. Hence 1e-5.
"""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from cableswing import Simulation, load_case
from cableswing.analysis import exact_references as exact
from cableswing.analysis.condensation_check import condensed_frequencies
from cableswing.config.checks import ScenarioError
from cableswing.core.model import load_model
from cableswing.core.modes import modal_analysis

CASE = {"basis": "enriched", "n": 2, "t_end": 1.5, "eta": 1e-4}  # across the profile's break at 1 s


def case(**changes):
    return load_case("paper-swing").replace(**{**CASE, **changes})


@pytest.fixture(scope="module")
def check():
    return Simulation(case()).condensation_check()


def test_reported_error_is_the_difference_of_the_two_runs(check):
    cond = Simulation(case(reduction="condensed", integrator="cvodes")).run().ds  # the check's condensed run
    full = Simulation(case()).run().ds
    d = np.abs(cond.tension.values - full.tension.values)
    k, i = np.unravel_index(d.argmax(), d.shape)
    t = check["tension"]
    assert t["max_N"] == pytest.approx(d.max(), rel=1e-9)
    assert t["time_s"] == pytest.approx(cond.time.values[k]) and t["cable"] == i + 1
    assert check["pose"]["alpha"] == pytest.approx(np.abs(cond.alpha.values - full.alpha.values).max(), rel=1e-9)
    assert check["pose"]["z"] == pytest.approx(np.abs(cond.z.values - full.z.values).max(), rel=1e-9)
    # what the check is for: the condensed model misses only the cable ringing at the break (about 1.8 N)
    assert 0.1 < t["max_N"] < check["threshold_N"] and not check["exceeds_threshold"] and not check["warnings"]
    assert check["condensed"]["reduction"] == "condensed" and check["full"]["reduction"] == "none"
    assert check["full"]["model"] == check["condensed"]["model"] == "m4s3-enriched-n2-linear"


def test_condensed_platform_frequencies_are_the_full_models_modes():
    sc = case(n=4)
    model = load_model(**sc.model_spec())
    p, l0 = sc.parameter_values(model.parameters), np.zeros(model.m)
    f = condensed_frequencies(model, p, l0)
    full = modal_analysis(model, p, l0)
    assert len(f) == 3  # tilt about x and y, bounce; x, y and yaw are free with linear constraints
    np.testing.assert_allclose(f, full.frequencies_hz[:3], rtol=1e-5)
    assert full.labels[:3] == ["tilt about x", "tilt about y", "bounce"]
    bar = exact.Bar(7.19, 1.2e11 * 2.01e-4, 0.9753, (2.0, 4.8, 5.42), (10.0,) * 3)
    a = 2.07 / np.sqrt(2)
    tilt, bounce = (exact.axial_frequencies(bar, mass, 1)[0] for mass in (1.48e5 / (4 * a**2), 1.2e4 / 4))
    np.testing.assert_allclose(f, [tilt, tilt, bounce], rtol=1e-5)
    assert f[2] >= bounce * (1 - 1e-9)  # a Rayleigh quotient: from above


def test_threshold_exceeded_warns(check):
    low = check["tension"]["max_N"] / 2
    res = Simulation(case()).condensation_check(threshold_N=low)
    assert res["exceeds_threshold"] and res["tension"]["max_N"] == pytest.approx(check["tension"]["max_N"])
    assert len(res["warnings"]) == 1 and f"threshold {low:g} N" in res["warnings"][0]


@pytest.mark.parametrize(
    "changes, kwargs, words",
    [
        ({"constraint": "exact", "solver": "dae"}, {}, "model.constraint = 'linear'"),
        ({}, {"reference": "paper"}, "reference = 'paper'"),
        ({}, {"threshold_N": 0.0}, "threshold = 0.0"),
    ],
)
def test_refusals_before_any_run(changes, kwargs, words, monkeypatch):
    from cableswing.analysis import condensation_check as module

    monkeypatch.setattr(module, "simulate", lambda *a: pytest.fail("ran before refusing"))
    with pytest.raises(ScenarioError) as info:
        Simulation(case(**changes)).condensation_check(**kwargs)
    assert words in str(info.value)


def test_cli_json_against_the_converged_model():
    """The command measures its converged reference (enriched n = 4, then 8, on Radau at rtol 1e-8 and 1e-9): 18.6 s
    for the first command alone at load 2.5, 28 s in the suite; that measurement is what the record checks."""
    cmd = [sys.executable, "-m", "cableswing.cli", "condensation-check", "--case", "paper-swing"]
    for kv in ("basis=enriched", "n=1", "t_end=0.5", "eta=1e-4"):
        cmd += ["--set", kv]
    out = subprocess.run([*cmd, "--reference", "converged", "--json"], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    res = json.loads(out.stdout)
    record = res["full"]["converged_reference"]
    assert res["reference"] == "converged" and record["converged"]
    assert res["full"]["model"] == f"m4s3-enriched-n{record['n']}-linear" and res["full"]["rtol"] == record["rtol"]
    assert res["full"]["integrator"] == "radau" and res["condensed"]["n"] == 1
    assert res["tension"]["max_N"] < res["threshold_N"]
    out = subprocess.run([*cmd, "--threshold", "-1"], capture_output=True, text=True)
    assert out.returncode == 2 and "threshold = -1.0" in out.stderr
