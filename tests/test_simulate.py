"""The runtime's solution paths against each other and against energy conservation (docs/model.md sections 5-7).

References:
- the other solution path: with linear constraints the reduced ODE (CVODES)
  and the index-1 DAE (IDAS) describe the same motion, so at tight
  tolerances their tensions agree to 1e-6 relative;
- the energy balance E(t) - E(0) = int sum F v dt - int 2D dt, with F from the
  separately derived actuator-force function;
- the constraint itself: the DAE's residual stays below 1e-9 m.
Runs are shortened (n small, 2 s covering the paper profile's 1 s switch) to keep the suite fast.
"""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
import xarray as xr

from cableswing import Simulation, SlackCableError, load_case, load_model
from cableswing.core.initial_state import initial_state
from cableswing.core.result_dataset import energy_balance
from cableswing.io.result_folder import MARKER

SHORT = {"n": 3, "t_end": 2, "dt": 0.01}


def _case(case="paper-swing", **changes):
    return load_case(case).replace(**{**SHORT, **changes})


def simulate(sc):
    return Simulation(sc).run().ds


@pytest.fixture(scope="module")
def tight_pair():
    return {m: simulate(_case(rtol=1e-10, atol=1e-12, eta=1e-4, solver=m)) for m in ("ode", "dae")}


def test_ode_and_dae_tensions_agree(tight_pair):
    """Including at the 1 s switch, where the tension jumps: both must report the same (right-hand) limit."""
    a, b = tight_pair["ode"].tension.values, tight_pair["dae"].tension.values
    assert np.abs(a - b).max() / np.abs(b).max() < 1e-6
    # and the motion is not trivial: the tension swings by kilonewtons
    assert np.ptp(b[:, 0]) > 1e3


def test_dae_constraint_residual_stays_below_a_nanometre(tight_pair):
    assert np.abs(tight_pair["dae"].constraint_residual.values).max() < 1e-9


@pytest.mark.parametrize("method", ["ode", "dae"])
def test_energy_balance_without_damping(method):
    ds = simulate(_case(eta=0, rtol=1e-09, atol=1e-12, solver=method))
    eb = energy_balance(ds)
    assert eb["max_work_J"] > 100  # the actuator does real work
    assert eb["relative"] < 1e-6


def test_energy_balance_with_damping_loses_energy():
    ds = simulate(_case(eta=0.001, rtol=1e-09, atol=1e-12))
    assert ds.dissipated_work.values[-1] > 0
    assert energy_balance(ds)["relative"] < 1e-6


def test_exact_constraints_run_on_the_dae_and_stay_close_to_linear():
    lin = simulate(_case(solver="dae", eta=0.0001))
    ex = simulate(_case(solver="dae", eta=0.0001, constraint="exact"))
    d = np.abs(lin.tension.values - ex.tension.values).max() / lin.tension.values.max()
    assert 0 < d < 0.01  # small angles: the variants differ, but by little


def test_exact_with_ode_is_refused():
    with pytest.raises(ValueError, match="dae"):
        simulate(_case(constraint="exact", solver="ode"))


def test_static_start_is_equilibrium():
    """Without actuator motion the platform stays put: l = 0 held, tension m_c g / 4 throughout.

    At atol 1e-11: what moves the tension is the integrator's own error, which follows atol (the cables'
    E A / L times atol; measured 9e-3, 6e-5 and 7e-6 N at atol 1e-9, 1e-10 and 1e-11), not the start: a start
    one round-off apart moved it from 0.9e-3 to 9e-3 N at the default atol 1e-9."""
    sc = load_case("paper-swing").replace(n=2, t_end=0.5, atol=1e-11, **{"actuators.A.kind": "constant"})
    ds = simulate(sc)
    np.testing.assert_allclose(ds.tension.values, 3e4, rtol=1e-9)


def test_impulsive_start_is_consistent_and_of_least_kinetic_energy():
    sc = load_case("paper-fig9").replace(n=3)
    model = load_model(**sc.model_spec())
    p = sc.parameter_values(model.parameters)
    act = sc.actuation().function()
    l0, v0, a0 = (np.asarray(x).ravel() for x in act(0.0))
    assert np.all(v0 > 0.03)
    st, qd_imp = initial_state(model, p, act, "impulsive")
    _, qd_tr = initial_state(model, p, act, "translate")
    for qd in (qd_imp, qd_tr):
        rate = np.asarray(model["constraint_rate"](st.q, qd, l0, v0, a0, p)).ravel()
        assert np.abs(rate).max() < 1e-12
    M = np.asarray(model["mass_matrix"](st.q, qd_imp, l0, v0, a0, p))
    assert qd_imp @ M @ qd_imp < qd_tr @ M @ qd_tr


def test_slack_cable_stops_the_run_with_cable_and_time():
    # pulling cables 1-2 up hard at 3 Hz unloads them: the platform would have to push
    sc = _case(eta=0.0001, **{"actuators.A.kind": "sine", "actuators.A.amplitude": 0.05, "actuators.A.frequency": 3})
    with pytest.raises(SlackCableError, match=r"cable [12] went slack at t = "):
        simulate(sc)
    ds = simulate(sc.replace(on_slack="record"))
    assert ds.tension.values.min() < 0


def test_result_file_has_the_promised_variables(tmp_path):
    files = Simulation(_case(eta=1e-4)).run().save(tmp_path, plots=True)
    back = xr.load_dataset(tmp_path / "result.nc")
    for name in ("tension", "l", "x", "y", "z", "alpha", "beta", "gamma", "q", "u_end", "actuator_force", "energy"):
        assert name in back, name
        assert back[name].attrs["units"]
    assert back.tension.dims == ("time", "cable") and back.q.dims == ("time", "cable", "mode")
    assert back.attrs["solve_wall_s"] > 0 and back.attrs["n_steps"] > 0
    assert json.loads(back.attrs["scenario"])["model"]["n"] == 3
    assert "impulsive" in back.attrs["start"]
    expected = sorted(
        ["result.nc", "tensions.png", "pose.png", "displacement.png", "phase_q11.png", "rope_tension.png"]
    )
    assert sorted(p.name for p in files) == expected
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted([MARKER, *expected])  # and the list of them


def test_statics_cli_json():
    out = subprocess.run(
        [
            sys.executable,
            "-m",
            "cableswing.cli",
            "statics",
            "--case",
            "paper-swing",
            "--set",
            "basis=enriched",
            "--set",
            "n=4",
            "--json",
        ],
        capture_output=True,
        text=True,
    )
    assert out.returncode == 0, out.stderr
    res = json.loads(out.stdout)
    np.testing.assert_allclose(res["tension"], 3e4, rtol=1e-9)
    np.testing.assert_allclose(res["u_end"], 8.9473e-3, rtol=1e-4)


def test_cli_reports_bad_input_by_key():
    out = subprocess.run(
        [sys.executable, "-m", "cableswing.cli", "statics", "--set", "L=-1"], capture_output=True, text=True
    )
    assert out.returncode == 2
    assert "L" in out.stderr and "-1" in out.stderr


def test_compare_converged_writes_both_runs_and_their_difference(tmp_path, capsys):
    from cableswing.cli import main

    args = ["simulate", "--case", "paper-swing", "--set", "n=2", "--set", "t_end=0.5", "--set", "eta=1e-4"]
    assert main([*args, "--compare-converged", "--out", str(tmp_path)]) == 0
    text = capsys.readouterr().out
    own, conv = (xr.load_dataset(tmp_path / name) for name in ("result.nc", "converged.nc"))
    model, record = json.loads(conv.attrs["scenario"]), json.loads(conv.attrs["converged_reference"])
    assert record["converged"] and record["change_N"] < record["tolerance_N"] == 1.0
    assert model["model"]["basis"] == "enriched" and model["model"]["n"] == record["n"] >= 8
    assert model["solver"]["integrator"] == "auto" and model["solver"]["rtol"] == record["rtol"]
    assert conv.attrs["integrator"] == "radau"  # damped: auto's Radau
    assert f"converged model: enriched n = {record['n']}, rtol {record['rtol']:g}: converged" in text
    assert json.loads(own.attrs["scenario"])["model"]["n"] == 2  # the scenario's own run is untouched
    d = np.abs(own.tension.values - conv.tension.values)  # independent of Result.compare
    k, i = np.unravel_index(d.argmax(), d.shape)
    assert f"max pointwise tension difference {d.max():.4g} N" in text
    assert f"cable {i + 1} at t = {own.time.values[k]:.4g} s" in text
    # paper n = 2 has its tilt frequency 5.5 % high (2.34 against 2.217 Hz): it parts from the converged model at once
    assert 1.0 < d.max() < 1e3
    assert (tmp_path / "tensions_vs_converged.png").stat().st_size > 10_000
    assert (tmp_path / "tensions.png").exists()
