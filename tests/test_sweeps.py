"""The sweeps of runtime/analysis/sweeps.py: failures are recorded, errors are measured against the exact values."""

from __future__ import annotations

import json

from cableswing import load_case
from cableswing.analysis.amplitude_sweep import amplitude_study, first_departure
from cableswing.cli import main


def test_amplitude_study_records_failures_and_compares():
    sc = load_case("paper-swing").replace(n=1, basis="enriched", eta=0.0001, t_end=1.5)
    # 4 m (l = 0.52 A by t = 1.5 s) pulls cable 1 past its first sheave (s = 2 m): recorded, not raised
    rows = amplitude_study(sc, [0.2, 4.0], progress=None)
    assert not rows[0]["errors"] and "sheave" in rows[1]["errors"]["linear"]
    d = rows[0]["relative_difference"]
    # exact and linear geometry differ, but by far less than 1 % at 0.2 m over 1.5 s
    assert 0 < d["tension_range"] < 0.01 and 0 < d["peak_roll"] < 0.01
    assert first_departure(rows, "peak_roll") is None


def test_converge_command_frequencies_and_stretch(tmp_path, capsys):
    assert main(["converge", "--modes", "1,4", "--no-simulate", "--out", str(tmp_path), "--json"]) == 0
    pts = json.loads(capsys.readouterr().out)["points"]
    err = {(p["basis"], p["n"]): p["relative_error"] for p in pts}
    # enriched: the stretch is exact at any n; paper: 1/n short
    assert (
        err["enriched", 1]["static_stretch"]
        < 1e-9
        < err["paper", 4]["static_stretch"]
        < err["paper", 1]["static_stretch"]
    )
    assert err["paper", 4]["tilt about x"] < err["paper", 1]["tilt about x"]
    assert err["paper", 1]["cable"] is None  # n = 1 of the paper basis has no cable mode
    assert (tmp_path / "convergence_errors.png").stat().st_size > 10_000
