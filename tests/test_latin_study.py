"""The Latin-hypercube study (a design search through ``Study``) and the outputs after a settling time.

The simulation study uses the 2-mode model, 1 s of the paper's swing and eta = 1e-4 s, so a run takes a
fraction of a second.
"""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

from cableswing import Study, load_case
from cableswing.analysis.global_sensitivity import StudyDefinition, StudyError, run_function
from cableswing.analysis.local_sensitivity import SensitivityError, local_sensitivities
from cableswing.analysis.outputs import OutputError, evaluate_outputs, expand_outputs, output_unit
from cableswing.config.ranges import RangesError, StudyParameter, apply_sample, parse_ranges
from cableswing.core.pipeline import simulate

PARAMS = (StudyParameter("a", 0.0, 1.0, 0.5), StudyParameter("b", -2.0, 6.0, 1.0), StudyParameter("c", 3.0, 3.5, 3.2))


def _latin(samples: int, seed: int) -> np.ndarray:
    return StudyDefinition("latin", PARAMS, samples, ("y",), {"function": "f"}, seed).sample()


@pytest.mark.parametrize("samples", [2, 7, 64])
def test_a_latin_sample_puts_one_point_in_each_bin_of_every_range(samples):
    X = _latin(samples, seed=3)
    assert X.shape == (samples, len(PARAMS))
    for j, p in enumerate(PARAMS):
        bins = np.floor((X[:, j] - p.low) / (p.high - p.low) * samples).astype(int)
        assert sorted(bins.tolist()) == list(range(samples)), p.name  # every one of the N bins exactly once


def test_a_latin_sample_is_the_seeds():
    assert np.array_equal(_latin(16, seed=5), _latin(16, seed=5))
    assert not np.allclose(_latin(16, seed=5), _latin(16, seed=6))


def _linear(x):
    return np.array([x[0] + 3.0 * x[1]])


def test_a_latin_study_records_the_outputs_at_its_points_and_no_indices():
    ds = run_function(_linear, PARAMS[:2], ["y"], method="latin", samples=8, progress=False)
    assert ds.sizes["run"] == 8  # N runs: a point stands alone, no groups
    np.testing.assert_allclose(ds.Y.values[:, 0], ds.X.values[:, 0] + 3.0 * ds.X.values[:, 1])
    assert not {"S1", "mu_star"} & set(ds.data_vars)
    assert "no indices" in ds.attrs["analysis"]


def test_a_latin_study_needs_no_salib(monkeypatch):
    import importlib.util

    find_spec = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec", lambda name, *a: None if name == "SALib" else find_spec(name, *a))
    ds = run_function(_linear, PARAMS[:2], ["y"], method="latin", samples=4, progress=False)
    assert ds.sizes["run"] == 4
    with pytest.raises(StudyError, match="needs the Python package 'SALib'"):
        run_function(_linear, PARAMS[:2], ["y"], method="sobol", samples=4, progress=False)


def test_latin_samples_are_checked():
    with pytest.raises(StudyError, match=r"samples = 1: expected an integer >= 2 .*Latin-hypercube points"):
        StudyDefinition("latin", PARAMS, 1, ("y",), {"function": "f"})


# -- the outputs after a time -------------------------------------------------------------------


def _small():
    # tension of 2 cables and the roll at t = 0, 0.5, 1, 1.5: before t = 0.5 the extremes differ from after it
    t = np.array([0.0, 0.5, 1.0, 1.5])
    return xr.Dataset(
        {
            "tension": (("time", "cable"), [[9.0, 0.0], [5.0, 4.0], [2.0, 4.5], [3.0, 1.0]]),
            "alpha": ("time", [-0.9, 0.1, -0.3, 0.2]),
        },
        coords={"time": t, "cable": [1, 2]},
    )


def test_the_outputs_after_a_time_by_hand():
    names = expand_outputs(["tension_range_after:0.5", "peak_roll_after:0.5", "peak_roll_after:1.2"], 2, 1.5)
    assert names == [
        "tension_range_after:0.5_1",
        "tension_range_after:0.5_2",
        "peak_roll_after:0.5",
        "peak_roll_after:1.2",
    ]
    # t >= 0.5: cable 1 holds 5, 2, 3 (range 3), cable 2 holds 4, 4.5, 1 (range 3.5); |alpha| 0.1, 0.3, 0.2;
    # t >= 1.2: the last sample only
    np.testing.assert_allclose(evaluate_outputs(_small(), names), [3.0, 3.5, 0.3, 0.2])
    # from t = 0 they are the whole run's outputs
    np.testing.assert_allclose(
        evaluate_outputs(_small(), ["tension_range_after:0_1", "peak_roll_after:0"]),
        evaluate_outputs(_small(), ["tension_range_1", "peak_roll"]),
    )
    assert (output_unit("tension_range_after:2_3"), output_unit("peak_roll_after:2")) == ("N", "rad")


@pytest.mark.parametrize(
    "name, words",
    [
        ("peak_roll_after:1.5", ["'peak_roll_after:1.5'", "t = 1.5 s", "0 <= t < t_end = 1.5 s"]),
        ("tension_range_after:-1", ["'tension_range_after:-1'", "t = -1 s", "0 <= t < t_end"]),
        ("tension_range_after:2_1", ["'tension_range_after:2_1'", "t = 2 s"]),
        ("tension_range_after:0.5_3", ["cable 3 is out of range (1..2)", "tension_range_after:<t>_<i>"]),
        ("peak_roll_after:0.5_1", ["not per cable", "'peak_roll_after:0.5_1'", "peak_roll_after:<t>"]),
        ("peak_roll_after:soon", ["time 'soon' is not a number", "'peak_roll_after:soon'"]),
    ],
)
def test_bad_after_outputs_are_refused_naming_the_output(name, words):
    with pytest.raises(OutputError) as err:
        expand_outputs([name], 2, 1.5)
    for w in words:
        assert w in str(err.value)


def test_local_sensitivities_refuse_the_after_outputs_before_any_run():
    sc = load_case("paper-swing").replace(n=2, t_end=1, eta=0.0001)
    with pytest.raises(SensitivityError, match=r"tension_range_after:0.5_1.*use them in a study"):
        local_sensitivities(sc, ["m_c"], outputs=["tension_range_after:0.5"], model=object())


# -- the study of a shaped start's amplitude ----------------------------------------------------

SHAPED = {
    "cables": [1, 2],
    "kind": "shaped",
    "shaper": "zvd",
    "frequencies": [4.0],
    "base": {"kind": "sine", "amplitude": 0.2, "frequency": 0.1},
}


def test_a_shaped_profiles_base_is_a_study_parameter():
    sc = load_case("paper-swing").replace(n=2, t_end=1, **{"actuators.A": SHAPED})
    (p,) = parse_ranges({"actuators.A.base.amplitude": {"relative": 0.5}}, sc)
    assert (p.low, p.high, p.nominal) == pytest.approx((0.1, 0.3, 0.2))
    assert apply_sample(sc, [p], [0.25]).actuators["A"]["base"]["amplitude"] == 0.25
    with pytest.raises(
        RangesError, match=r"'actuators.A.base.value': no such numeric profile key.*A: .*base.amplitude"
    ):
        parse_ranges({"actuators.A.base.value": {"relative": 0.1}}, sc)


def test_a_latin_study_of_a_simulation_reports_no_indices(tmp_path):
    sc = load_case("paper-swing").replace(n=2, t_end=1, eta=0.0001, **{"actuators.A": SHAPED})
    ranges = {"joint_radius": {"low": 1.8, "high": 2.4}, "actuators.A.base.amplitude": {"low": 0.1, "high": 0.3}}
    st = Study(sc, ranges, method="latin", samples=3, outputs=["tension_range_after:0.5", "peak_roll_after:0.5"])
    res = st.run(progress=False, out=tmp_path / "lhs")
    s = res.summary()
    assert (s["method"], s["runs"], s["failed"], s["indices"]) == ("latin", 3, 0, {})
    assert "no indices" in s["analysis"]["note"]
    assert not res.has_indices() and res.plot(tmp_path) == []
    assert [p.name for p in res.files()] == ["study.nc"]
    assert np.all(res.ds.Y.values > 0)
    # a run is the scenario at its point (the shaper's frequency is given, so nothing is tuned)
    params = parse_ranges(ranges, sc)
    one = simulate(apply_sample(sc, params, res.ds.X.values[0]))
    names = [str(o) for o in res.ds.output.values]
    np.testing.assert_allclose(res.ds.Y.values[0], evaluate_outputs(one, names), rtol=1e-4)


def test_cli_latin_study_says_it_has_no_indices_and_writes_no_plot(tmp_path, capsys):
    from cableswing.cli import main

    args = ["study", "--case", "paper-swing", "--set", "n=2", "--set", "t_end=1", "--set", "eta=1e-4"]
    args += ["--ranges", "paper-swing", "--method", "latin", "--samples", "2", "--outputs", "peak_roll_after:0.5"]
    assert main([*args, "--out", str(tmp_path / "lhs")]) == 0
    out = capsys.readouterr().out
    assert "latin study: 2 runs, 0 failed" in out and "analysis: no indices" in out
    assert sorted(p.name for p in (tmp_path / "lhs").iterdir() if not p.name.startswith(".")) == ["study.nc"]
