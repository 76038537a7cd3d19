"""The error estimate of a run (analysis/error_estimate.py) against its true error, measured here against the
measured converged reference (analysis/converged.py): within a factor of 3 of it on the paper's rig for the
default model, the paper basis and the condensed model; the warning names the estimate and its remedies."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
import xarray as xr

from cableswing import Simulation, load_case
from cableswing.analysis.converged import converged_reference
from cableswing.analysis.error_estimate import companion_scenario


def short(**changes):
    return load_case("paper-swing").replace(t_end=2.0, eta=1e-4, **changes)


def test_the_companion_is_finer_in_every_respect():
    sc = load_case("paper-swing")  # paper basis, n = 10
    c = companion_scenario(sc)
    assert (c.model.basis, c.model.n, c.model.reduction) == ("enriched", 2, "none")
    assert c.solver.rtol == pytest.approx(sc.solver.rtol / 10) and c.solver.atol == pytest.approx(sc.solver.atol / 10)
    c = companion_scenario(sc.replace(basis="enriched", n=3))
    assert (c.model.basis, c.model.n) == ("enriched", 6)
    c = companion_scenario(sc.replace(basis="enriched", n=1, reduction="condensed"))
    assert (c.model.n, c.model.reduction) == (1, "none")


@pytest.mark.parametrize(
    "changes",
    [
        {"basis": "enriched", "n": 1},  # the default model
        {"basis": "paper", "n": 10},  # the paper's
        {"basis": "enriched", "n": 1, "reduction": "condensed"},
    ],
    ids=["default", "paper-n10", "condensed"],
)
def test_the_estimate_is_within_a_factor_of_3_of_the_true_error(changes):
    sc = short(**changes)
    res = Simulation(sc).run(estimate_error=True)
    true = np.abs(res.ds.tension.values - converged_reference(sc).ds.tension.values).max()
    est = res.summary()["error_estimate_N"]
    assert true / 3 <= est <= 3 * true, (est, true)


def test_a_large_estimate_warns_with_what_would_reduce_it():
    sc = short(basis="paper", n=4, **{"output.warn_error_N": 1.0})
    s = Simulation(sc).run(estimate_error=True).summary()
    assert s["error_estimate_N"] > 1.0
    (w,) = [w for w in s["warnings"] if "estimated error" in w]
    assert f"{s['error_estimate_N']:.4g} N" in w and "output.warn_error_N = 1 N" in w
    assert "--set basis=enriched" in w and "--set rtol=1e-07" in w
    quiet = Simulation(sc.replace(**{"output.warn_error_N": 1e9})).run(estimate_error=True).summary()
    assert not [w for w in quiet["warnings"] if "estimated error" in w]


def test_the_command_line_writes_the_estimate_into_result_nc(tmp_path):
    cmd = [sys.executable, "-m", "cableswing.cli", "simulate", "--case", "paper-swing", "--no-plots"]
    for kv in ("basis=enriched", "n=1", "t_end=0.5", "eta=1e-4"):
        cmd += ["--set", kv]
    out = subprocess.run([*cmd, "--estimate-error", "--out", str(tmp_path / "r")], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    ds = xr.load_dataset(tmp_path / "r" / "result.nc")
    est = json.loads(ds.attrs["error_estimate"])
    assert ds.attrs["error_estimate_N"] == est["error_estimate_N"] > 0
    assert est["companion"]["model"] == "m4s3-enriched-n2-linear" and est["covers"] == "model and integration"
    assert f"estimated error {est['error_estimate_N']:.4g} N" in out.stdout
