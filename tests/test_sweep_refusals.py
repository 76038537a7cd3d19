"""The sweeps and the commands that integrate nothing: bad values and unsuitable models are refused before any
run, with the key, the value and what is allowed; a sweep in which every run fails writes nothing."""

from __future__ import annotations

import json
import subprocess
import sys
import time

import pytest

import cableswing as cs
from cableswing.core.modes import to_dict

CLI = [sys.executable, "-m", "cableswing"]
SMALL = ["--case", "paper-swing", "--set", "n=2", "--set", "t_end=0.5", "--set", "eta=1e-4"]
CONDENSED = ["--set", "reduction=condensed", "--set", "basis=enriched", "--set", "n=1"]


def refused(*args, tmp_path, message, out_option=True):
    t0 = time.monotonic()
    args = [*args, "--out", str(tmp_path / "out")] if out_option else list(args)
    out = subprocess.run([*CLI, *args], capture_output=True, text=True, timeout=600)
    assert out.returncode == 2, out.stderr
    assert message in out.stderr and "Traceback" not in out.stderr, out.stderr
    assert not (tmp_path / "out").exists()
    return time.monotonic() - t0


@pytest.mark.parametrize(
    "amplitudes, message",
    [
        ("-0.1,nan", "--amplitudes[0] = -0.1: must be > 0"),
        ("0.1,nan", "--amplitudes[1] = nan: must be a finite number"),
        ("", "--amplitudes = []: give at least one value"),
        ("0.1,0.2,0.1", "--amplitudes = [0.1, 0.2, 0.1]: 0.1 is given twice"),
    ],
)
def test_amplitude_study_refuses_bad_amplitudes(tmp_path, amplitudes, message):
    refused("amplitude-study", *SMALL, f"--amplitudes={amplitudes}", tmp_path=tmp_path, message=message)


def test_amplitude_study_refuses_the_condensed_model(tmp_path):
    refused(
        "amplitude-study",
        *SMALL,
        *CONDENSED,
        "--amplitudes=0.1",
        tmp_path=tmp_path,
        message="model.reduction = 'condensed': the amplitude study compares the linear and the exact constraints",
    )


def test_an_amplitude_study_whose_every_run_fails_writes_nothing(tmp_path):
    # over 3 s, 3 and 4 m pull cable 1's end past a sheave: each run is refused, so the study has nothing to show
    refused(
        "amplitude-study",
        *SMALL,
        "--set",
        "t_end=3",
        "--amplitudes=3,4",
        tmp_path=tmp_path,
        message="every run of the amplitude study failed (4 runs); the first: ScenarioError: cable 1",
    )


@pytest.mark.parametrize(
    "option, message",
    [
        (["--modes", ""], "--modes = []: give at least one value"),
        (["--modes", "0,2"], "--modes[0] = 0: must be an integer from 1"),
        (["--modes", "1,1"], "--modes = [1, 1]: 1 is given twice"),
        (["--modes", "1,2", "--basis", "enrich"], "--basis[0] = 'enrich' (did you mean 'enriched'?)"),
        (["--modes", "1,2", *CONDENSED], "the convergence study refines the cable modes"),
    ],
)
def test_converge_refuses_bad_values(tmp_path, option, message):
    refused("converge", "--case", "paper-swing", "--no-simulate", *option, tmp_path=tmp_path, message=message)


def test_crosscheck_on_the_condensed_model_is_refused_before_any_run(tmp_path):
    wall = refused(
        "crosscheck",
        *SMALL,
        *CONDENSED,
        tmp_path=tmp_path,
        out_option=False,
        message="crosscheck compares one model's ODE and DAE paths: model.reduction = 'condensed' with solver.method "
        "= 'dae' is not a solver path",
    )
    assert wall < 30  # nothing integrated (the ODE run came first and took its time before)


def test_modes_of_a_condensed_scenario_on_the_command_line_are_pythons():
    args = ["modes", "--case", "paper-swing", *CONDENSED, "--json"]
    out = subprocess.run([*CLI, *args], capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr
    sc = cs.load_case("paper-swing").replace(reduction="condensed", basis="enriched", n=1)
    assert json.loads(out.stdout) == json.loads(json.dumps(to_dict(cs.Simulation(sc).modes(), 12)))


@pytest.mark.parametrize("count", ["0", "-1", "two"])
def test_modes_refuses_a_count_that_lists_nothing(count):
    out = subprocess.run([*CLI, "modes", "--case", "paper-swing", "--count", count], capture_output=True, text=True)
    assert out.returncode == 2 and f"argument --count: '{count}': expected a whole number >= 1" in out.stderr
