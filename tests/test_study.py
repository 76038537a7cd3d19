"""Global sensitivity studies: outputs, ranges, the SALib wiring, failures, resume, backends, CLI.

Simulation studies use the 2-mode model, 1 s of the paper's swing and
eta = 1e-4 s, so a run takes a fraction of a second.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import xarray as xr
from SALib.analyze import sobol as salib_sobol
from SALib.sample import sobol as salib_sobol_sample
from SALib.test_functions import Ishigami

from cableswing import Study, load_case
from cableswing.analysis.global_sensitivity import FAILED, OK, PENDING, RESULT_FILE, StudyError, run_function
from cableswing.analysis.outputs import OutputError, evaluate_outputs, expand_outputs
from cableswing.cli import main
from cableswing.config.ranges import RangesError, StudyParameter, apply_sample, changes, load_ranges, parse_ranges

from .conftest import stop_after


@pytest.fixture(scope="module")
def short():
    return load_case("paper-swing").replace(n=2, t_end=1, eta=0.0001)


# ---------------------------------------------------------------------------
# outputs
# ---------------------------------------------------------------------------


def _fake_result(rng, K=21, m=3):
    t = np.linspace(0.0, 2.0, K)
    return xr.Dataset(
        {
            "tension": (("time", "cable"), rng.uniform(1e4, 4e4, (K, m))),
            "u_end": (("time", "cable"), rng.normal(0.0, 1e-3, (K, m))),
            "alpha": ("time", rng.normal(0.0, 0.01, K)),
            "beta": ("time", rng.normal(0.0, 0.01, K)),
        },
        coords={"time": t, "cable": np.arange(1, m + 1)},
    )


def test_outputs_follow_their_definitions():
    ds = _fake_result(np.random.default_rng(1))
    T, u = ds.tension.values, ds.u_end.values
    names = expand_outputs(
        [
            "peak_tension",
            "peak_tension_2",
            "tension_range",
            "tension_range_3",
            "peak_roll",
            "peak_pitch",
            "rms_u_end",
            "rms_u_end_1",
            "tension_at:0.5",
            "tension_at:0.25_3",
        ],
        m=3,
        t_end=2.0,
    )
    got = dict(zip(names, evaluate_outputs(ds, names)))
    assert got["peak_tension"] == T.max() and got["peak_tension_2"] == T[:, 1].max()
    assert got["tension_range"] == max(T[:, i].max() - T[:, i].min() for i in range(3))
    assert got["tension_range_3"] == T[:, 2].max() - T[:, 2].min()
    assert got["peak_roll"] == np.abs(ds.alpha.values).max() and got["peak_pitch"] == np.abs(ds.beta.values).max()
    rms = [math.sqrt(sum(x * x for x in u[:, i]) / len(u)) for i in range(3)]
    assert got["rms_u_end_1"] == pytest.approx(rms[0], rel=1e-14)
    assert got["rms_u_end"] == pytest.approx(max(rms), rel=1e-14)
    # t = 0.5 s is sample 5 of the 0.1 s grid; 0.25 s is halfway between samples 2 and 3
    assert [got[f"tension_at:0.5_{i}"] for i in (1, 2, 3)] == T[5].tolist()
    assert got["tension_at:0.25_3"] == pytest.approx(0.5 * (T[2, 2] + T[3, 2]), rel=1e-14)


@pytest.mark.parametrize(
    "name, words",
    [
        ("peak_tensoin", ["'peak_tensoin'", "did you mean 'peak_tension'", "Allowed", "tension_at:<t>"]),
        ("peak_tension_5", ["cable 5", "1..4"]),
        ("peak_roll_1", ["unknown output 'peak_roll_1'"]),
        ("tension_at:30", ["t = 30 s", "0 <= t <= t_end = 20 s"]),
        ("tension_at:soon", ["'soon' is not a number"]),
    ],
)
def test_bad_output_names_are_refused_with_the_allowed_ones(name, words):
    with pytest.raises(OutputError) as err:
        expand_outputs([name], m=4, t_end=20.0)
    for w in words:
        assert w in str(err.value)


# ---------------------------------------------------------------------------
# parameters and ranges
# ---------------------------------------------------------------------------


def test_relative_and_absolute_ranges(short):
    ps = parse_ranges(
        {"m_c": {"relative": 0.1}, "I_xx": {"low": 1.4e5, "high": 1.6e5}, "actuators.A.amplitude": {"relative": 0.2}},
        short,
    )
    assert [(p.low, p.high, p.nominal) for p in ps] == [
        (1.2e4 * 0.9, 1.2e4 * 1.1, 1.2e4),
        (1.4e5, 1.6e5, 1.48e5),
        (0.2 * 0.8, 0.2 * 1.2, 0.2),
    ]


def _parameters(sc, model) -> dict[str, float]:
    return dict(zip(model.p_names, sc.parameter_values(model.parameters)))


def run_study(sc, method, ranges, samples=2, outputs=("peak_tension",), seed=0, **run):
    return Study(sc, ranges, method, samples, outputs, seed).run(**run).ds


def test_a_sample_sets_exactly_the_addressed_values(short, models):
    names = ["E_2", "I_yy", "sheave_m_3_1", "L", "amplitude", "joint_radius"]
    ps = [StudyParameter(n, 0.0, 1.0, 0.0) for n in names]
    x = [1.3e11, 1.6e5, 12.5, 7.0, 0.25, 2.2]
    sc = apply_sample(short, ps, x)
    model = models(2)
    new, old = _parameters(sc, model), _parameters(short, model)
    expected = {"E_2": 1.3e11, "I_yy": 1.6e5, "sheave_m_3_1": 12.5, **{f"L_{i}": 7.0 for i in range(1, 5)}}
    joint = {k for k in old if k.startswith("joint_") and old[k] != 0.0}  # the joint radius moves x, y
    changed = {k for k in old if new[k] != old[k]}
    assert changed == set(expected) | joint
    assert all(new[k] == v for k, v in expected.items())
    assert math.hypot(new["joint_x_1"], new["joint_y_1"]) == pytest.approx(2.2, rel=1e-14)
    assert sc.actuators["A"]["amplitude"] == 0.25 and "amplitude" not in sc.actuators["B"]
    assert changes(short, ps[:1], x[:1]) == {"model.E": [1.2e11, 1.3e11, 1.2e11, 1.2e11]}


@pytest.mark.parametrize(
    "table, words",
    [
        ({"E": {"low": 2e11, "high": 1e11}}, ["[E]", "low = 2e+11 >= high = 1e+11", "low < high"]),
        ({"E": {"low": -1.0, "high": 1e11}}, ["[E] low = -1", "model.E", "> 0"]),
        ({"m_c": {"relative": 1.5}}, ["[m_c] low = -6000", "model.m_c"]),
        ({"Emod": {"relative": 0.1}}, ["'Emod'", "Allowed forms", "E_<i>"]),
        ({"E_7": {"relative": 0.1}}, ["'E_7'", "cable 7", "1..4"]),
        ({"E": {"relative": 0.1}, "E_1": {"relative": 0.1}}, ["'E' and 'E_1' both set model.E"]),
        ({"E": {"relative": 0.1, "low": 1.0}}, ["[E]", "not both"]),
        ({"E": {"relativ": 0.1}}, ["[E]", "'relativ'", "allowed: low and high, or relative"]),
        ({"E": {"relative": -0.1}}, ["relative", "-0.1"]),
        ({"value": {"relative": 0.1}}, ["[value]", "scenario value is 0"]),
        ({"sheave_s": {"relative": 0.1}}, ["sheave_s_<i>_<j>"]),
        ({}, ["ranges", "one table per parameter"]),
    ],
)
def test_bad_ranges_name_the_parameter_the_value_and_what_is_allowed(short, table, words):
    with pytest.raises(RangesError) as err:
        parse_ranges(table, short)
    for w in words:
        assert w in str(err.value)


def test_a_group_parameter_is_refused_where_the_cables_differ(short):
    sc = short.replace(L=[7.0, 7.1, 7.2, 7.3])
    with pytest.raises(RangesError, match=r"'L'.*differ \(\[7.0, 7.1, 7.2, 7.3\]\).*one by one"):
        parse_ranges({"L": {"relative": 0.05}}, sc)
    assert [p.nominal for p in parse_ranges({"L_4": {"relative": 0.05}}, sc)] == [7.3]


def test_the_shipped_paper_swing_ranges():
    ps = load_ranges("paper-swing", load_case("paper-swing"))
    assert [p.name for p in ps] == ["m_c", "I_xx", "E", "L", "rho", "sheave_m", "joint_radius", "amplitude"]
    assert all(p.low == pytest.approx(0.9 * p.nominal) and p.high == pytest.approx(1.1 * p.nominal) for p in ps)


# ---------------------------------------------------------------------------
# the SALib wiring, on functions with known indices
# ---------------------------------------------------------------------------


def ishigami(x):
    return Ishigami.evaluate(np.atleast_2d(x))


def ishigami_indices(a=7.0, b=0.1):
    """Closed-form first-order and total indices of the Ishigami function on [-pi, pi]^3."""
    v1, v2, v13 = 0.5 * (1 + b * math.pi**4 / 5) ** 2, a * a / 8, 8 * b * b * math.pi**8 / 225
    v = v1 + v2 + v13
    return np.array([v1, v2, 0.0]) / v, np.array([v1 + v13, v2, v13]) / v


PI3 = [StudyParameter(f"x{i}", -math.pi, math.pi, 0.0) for i in (1, 2, 3)]


def test_sobol_indices_of_the_ishigami_function():
    ds = run_function(ishigami, PI3, ["f"], method="sobol", samples=1024, progress=False)
    s1, st = ishigami_indices()
    # the machinery hands SALib exactly its own sample and the outputs in order: same indices
    X = salib_sobol_sample.sample(
        {"num_vars": 3, "names": ["x1", "x2", "x3"], "bounds": [[-math.pi, math.pi]] * 3},
        1024,
        calc_second_order=False,
        seed=0,
    )
    ref = salib_sobol.analyze(
        {"num_vars": 3, "names": ["x1", "x2", "x3"], "bounds": [[-math.pi, math.pi]] * 3},
        Ishigami.evaluate(X),
        calc_second_order=False,
        seed=0,
    )
    assert np.array_equal(ds.X.values, X)
    assert np.array_equal(ds.S1.sel(output="f").values, ref["S1"])
    # and the estimates agree with the closed form within two 95 % half-widths (about 4 standard errors)
    for name, exact in (("S1", s1), ("ST", st)):
        est, conf = ds[name].sel(output="f").values, ds[f"{name}_conf"].sel(output="f").values
        assert np.all(conf < 0.1)
        assert np.all(np.abs(est - exact) <= 2 * conf), (name, est, exact, conf)


def linear(x):
    return np.array([2.0 * x[0] - 0.5 * x[1], x[0]])


def test_morris_of_a_linear_function_is_exact():
    ps = [StudyParameter("a", 1.0, 3.0, 2.0), StudyParameter("b", -1.0, 5.0, 2.0)]
    ds = run_function(linear, ps, ["y", "z"], method="morris", samples=6, progress=False)
    # elementary effects of c . x over the unit cube scaled to [low, high]: c_i (high_i - low_i), no spread
    assert ds.mu_star.values == pytest.approx(np.array([[4.0, 3.0], [2.0, 0.0]]), abs=1e-12)
    assert ds.mu.values == pytest.approx(np.array([[4.0, -3.0], [2.0, 0.0]]), abs=1e-12)
    assert ds.sigma.values == pytest.approx(np.zeros((2, 2)), abs=1e-12)


# ---------------------------------------------------------------------------
# failures
# ---------------------------------------------------------------------------


def fails_above_two(x):
    if x[0] > 2.0:
        raise ValueError(f"x = {x[0]} is too large")
    return np.array([x[0] ** 2 + x[1]])


def test_failed_runs_are_recorded_and_whole_groups_dropped_from_the_analysis():
    ps = [StudyParameter("a", 0.0, 2.02, 1.0), StudyParameter("b", 0.0, 1.0, 0.5)]
    ds = run_function(fails_above_two, ps, ["y"], method="sobol", samples=64, progress=False, max_failed_fraction=0.5)
    bad = ds.X.values[:, 0] > 2.0
    assert bad.any() and not bad.all()
    assert np.array_equal(ds.status.values == FAILED, bad) and np.all(ds.status.values[~bad] == OK)
    assert all("ValueError: x = " in r for r in ds.reason.values[bad]) and not any(ds.reason.values[~bad])
    assert np.isnan(ds.Y.values[bad]).all() and np.isfinite(ds.Y.values[~bad]).all()
    # the indices are those of the complete Saltelli blocks (k + 2 = 4 runs each), not of the whole matrix
    blocks = bad.reshape(-1, 4).any(axis=1)
    keep = np.repeat(~blocks, 4)
    ref = salib_sobol.analyze(
        {"num_vars": 2, "names": ["a", "b"], "bounds": [[0.0, 2.02], [0.0, 1.0]]},
        ds.Y.values[keep, 0],
        calc_second_order=False,
        seed=0,
    )
    assert np.array_equal(ds.ST.sel(output="y").values, ref["ST"])
    info = __import__("json").loads(ds.attrs["analysis"])
    assert info["groups_dropped"] == int(blocks.sum()) and "complete groups only" in info["note"]


def test_too_many_failed_groups_give_no_indices():
    ps = [StudyParameter("a", 0.0, 4.0, 1.0), StudyParameter("b", 0.0, 1.0, 0.5)]
    ds = run_function(fails_above_two, ps, ["y"], method="morris", samples=8, progress=False)
    assert "mu_star" not in ds and "no indices" in ds.attrs["analysis"]


def test_a_slack_cable_fails_its_run_and_the_study_goes_on(short, tmp_path):
    ds = run_study(
        short,
        "morris",
        {"amplitude": {"low": 0.2, "high": 3.0}},
        samples=4,
        outputs=["peak_tension"],
        out=tmp_path,
        progress=False,
    )
    failed = ds.status.values == FAILED
    assert 0 < failed.sum() < ds.sizes["run"]
    assert all("SlackCableError" in r for r in ds.reason.values[failed])
    assert ds.X.values[failed, 0].min() > ds.X.values[~failed, 0].max()  # the large amplitudes fail
    stored = xr.load_dataset(tmp_path / RESULT_FILE)
    assert stored.attrs["n_failed"] == failed.sum() and np.array_equal(stored.Y.values, ds.Y.values, equal_nan=True)


# ---------------------------------------------------------------------------
# resume and backends
# ---------------------------------------------------------------------------

RANGES = {"m_c": {"relative": 0.1}, "amplitude": {"relative": 0.1}}


def test_an_interrupted_study_resumes_to_the_uninterrupted_result(short, tmp_path):
    full = run_study(short, "sobol", RANGES, samples=2, out=tmp_path / "full", progress=False)
    with pytest.raises(KeyboardInterrupt):
        run_study(short, "sobol", RANGES, samples=2, out=tmp_path / "cut", progress=False, callback=stop_after(3))
    cut = xr.load_dataset(tmp_path / "cut" / RESULT_FILE)
    assert (cut.status.values != PENDING).sum() == 3 and cut.attrs["n_done"] == 3
    with pytest.raises(StudyError, match="exists .3 of 8 runs done.: pass resume=True"):
        run_study(short, "sobol", RANGES, samples=2, out=tmp_path / "cut", progress=False)
    done = []
    resumed = run_study(
        short,
        "sobol",
        RANGES,
        samples=2,
        out=tmp_path / "cut",
        progress=False,
        resume=True,
        callback=lambda c: done.append(c["done"]),
    )
    assert done[0] == 4  # the three finished runs were not run again
    assert np.array_equal(resumed.Y.values, full.Y.values) and np.array_equal(resumed.ST.values, full.ST.values)


def test_resume_refuses_another_study(short, tmp_path):
    run_study(short, "sobol", RANGES, samples=2, out=tmp_path, progress=False)
    with pytest.raises(StudyError, match=r"different study \(differs in: samples\)"):
        run_study(short, "sobol", RANGES, samples=4, out=tmp_path, progress=False, resume=True)


def test_every_backend_gives_the_same_bytes(short):
    # 17 s in the suite: a process pool and a local Dask cluster are started, which is what it compares
    kw = dict(samples=2, outputs=["peak_tension", "peak_roll", "tension_at:0.5"], progress=False)
    serial = run_study(short, "sobol", RANGES, **kw)
    pool = run_study(short, "sobol", RANGES, workers=2, **kw)
    dask = run_study(short, "sobol", RANGES, workers=2, scheduler="local", **kw)
    assert (serial.status.values == OK).all()
    for other in (pool, dask):
        assert np.array_equal(other.Y.values, serial.Y.values)
        assert np.array_equal(other.S1.values, serial.S1.values, equal_nan=True)
        assert np.array_equal(other.S1_conf.values, serial.S1_conf.values, equal_nan=True)


def test_bad_backend_arguments(short):
    with pytest.raises(StudyError, match="workers = 0"):
        run_study(short, "sobol", RANGES, samples=2, workers=0, progress=False)
    with pytest.raises(StudyError, match="scheduler = 'cluster'.*tcp://"):
        run_study(short, "sobol", RANGES, samples=2, scheduler="cluster", progress=False)
    with pytest.raises(StudyError, match="method = 'fast'"):
        run_study(short, "fast", RANGES, samples=2, progress=False)


# ---------------------------------------------------------------------------
# command line
# ---------------------------------------------------------------------------


def test_cli_study_writes_the_result_and_the_plot(tmp_path, capsys):
    ranges = tmp_path / "ranges.toml"
    ranges.write_text("[m_c]\nrelative = 0.1\n[E]\nrelative = 0.1\n")
    args = [
        "study",
        "--case",
        "paper-swing",
        "--set",
        "n=2",
        "--set",
        "t_end=1",
        "--set",
        "eta=1e-4",
        "--ranges",
        str(ranges),
        "--method",
        "morris",
        "--samples",
        "2",
        "--outputs",
        "peak_tension,peak_roll",
        "--out",
        str(tmp_path / "out"),
    ]
    assert main(args) == 0
    text = capsys.readouterr().out
    assert "morris study: 6 runs, 0 failed" in text and "peak_roll [rad]" in text
    model = "m4s3-paper-n2-linear (basis paper, n = 2, constraint linear, reduction none)"
    assert f"model: {model}, ODE on cvodes (auto: a study, whose runs reuse CVODES's integrators)" in text
    assert (tmp_path / "out" / RESULT_FILE).exists() and (tmp_path / "out" / "indices.png").exists()
    recorded = json.loads(xr.load_dataset(tmp_path / "out" / RESULT_FILE).attrs["model"])
    assert recorded == load_case("paper-swing").replace(n=2, t_end=1, eta=1e-4).model_description("study")
    assert recorded["n"] == 2 and recorded["rtol"] == 1e-6
    ranges.write_text("[m_c]\nlow = 2e4\nhigh = 1e4\n")
    assert main(args + ["--resume"]) == 2
    assert "ranges [m_c]: low = 20000 >= high = 10000; need low < high" in capsys.readouterr().err
