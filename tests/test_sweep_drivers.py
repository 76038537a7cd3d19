"""The sweep drivers cs.AmplitudeStudy and cs.ConvergenceStudy: checked when built, run in run(), and the command
line's files are theirs."""

from __future__ import annotations

import json

import pytest

import cableswing as cs
import cableswing.analysis.sweep_runs as sweep_runs
from cableswing.cli import main


@pytest.fixture
def no_runs(monkeypatch):
    def never(*args, **kwargs):
        raise AssertionError("a run was started")

    monkeypatch.setattr(sweep_runs, "simulate", never)


@pytest.mark.parametrize(
    "build, message",
    [
        (lambda sc: cs.AmplitudeStudy(sc, [0.1, -0.2]), r"amplitudes\[1\] = -0.2"),
        (lambda sc: cs.AmplitudeStudy(sc.replace(reduction="condensed", basis="enriched", n=1)), "condensed"),
        (lambda sc: cs.ConvergenceStudy(sc, modes=[1, 1]), r"modes = \[1, 1\]: 1 is given twice"),
        (lambda sc: cs.ConvergenceStudy(sc, bases=["paper", "enrich"]), r"bases\[1\] = 'enrich' \(did you mean"),
    ],
)
def test_bad_sweeps_are_refused_when_built(no_runs, build, message):
    with pytest.raises(cs.ScenarioError, match=message):
        build(cs.load_case("paper-swing"))


def test_building_a_study_runs_nothing(no_runs):
    st = cs.AmplitudeStudy(cs.load_case("paper-swing"), [0.1, 0.2])
    assert st.amplitudes == [0.1, 0.2] and st.folder.name == "paper-swing-amplitude"
    with pytest.raises(AssertionError, match="a run was started"):
        st.run(progress=None)  # the runs happen here, and only here


def test_convergence_study_saves_what_the_command_line_writes(tmp_path):
    sc = cs.load_case("paper-swing")
    res = cs.ConvergenceStudy(sc, modes=[1, 2], bases=["paper"], simulate=False).run(progress=None)
    err = [p["relative_error"]["tilt about x"] for p in res.points]
    assert err[1] < err[0]  # the paper basis converges in n
    files = res.save(tmp_path / "api")
    assert [f.name for f in files] == ["convergence_errors.png", "convergence.json"]
    argv = ["converge", "--modes", "1,2", "--basis", "paper", "--no-simulate", "--out", str(tmp_path / "cli")]
    assert main(argv) == 0
    # the other path to the same record: the command line's file, byte for byte (no timing without runs)
    assert (tmp_path / "cli" / "convergence.json").read_bytes() == (tmp_path / "api" / "convergence.json").read_bytes()
    assert json.loads(res.to_json())["overrides"] == []


def test_amplitude_study_result_saves_and_plots(tmp_path):
    sc = cs.load_case("paper-swing").replace(n=1, basis="enriched", eta=1e-4, t_end=0.5)
    res = cs.AmplitudeStudy(sc, [0.1], overrides=["t_end=0.5"]).run(progress=None)
    row = res.rows[0]
    assert not row["errors"] and 0 < row["relative_difference"]["peak_roll"] < 0.01
    assert res.first_departures()["peak_roll"] is None
    files = res.save(tmp_path / "amp")
    assert [f.name for f in files] == ["amplitude_study.png", "amplitude_study.json"]
    record = json.loads((tmp_path / "amp" / "amplitude_study.json").read_text())
    assert record["overrides"] == ["t_end=0.5"] and record["rows"][0]["amplitude_m"] == 0.1
    assert (tmp_path / "amp" / "amplitude_study.png").stat().st_size > 10_000


@pytest.mark.parametrize("integrator", ["cvodes", "radau"])
def test_an_amplitude_study_runs_on_its_own_path_whatever_the_scenarios_integrator(integrator):
    """Both variants run the DAE (the exact constraint has no ODE); a scenario's ODE integrator does not stop them,
    and the runs equal those of a scenario that names none."""
    sc = cs.load_case("paper-swing").replace(n=2, t_end=0.2)
    named = cs.AmplitudeStudy(sc.replace(integrator=integrator), [0.1]).run(progress=None).rows[0]
    plain = cs.AmplitudeStudy(sc, [0.1]).run(progress=None).rows[0]
    assert not named["errors"]
    assert named["relative_difference"] == plain["relative_difference"]
