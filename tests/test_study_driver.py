"""cs.Study as a driver: built without work, run in run(), and its StudyResult saves what `cableswing study` writes,
whole or not at all."""

from __future__ import annotations

import pytest
import xarray as xr

import cableswing as cs
import cableswing.analysis.global_sensitivity as global_sensitivity
import cableswing.core.resolve as resolve
import cableswing.study as study_module
from cableswing.analysis.study_backends import StudyError
from cableswing.cli import main

SHORT = {"n": 2, "t_end": 0.5, "eta": 1e-4}
RANGES = {"m_c": {"relative": 0.1}, "E": {"relative": 0.1}}
TIMING = ("wall_s", "runs_per_s")  # attributes of study.nc; wall_s is also a variable


@pytest.fixture
def no_model(monkeypatch):
    def never(*args, **kwargs):
        raise AssertionError("a model was loaded")

    for module in (resolve, global_sensitivity):  # the definition's (resolve's) and the runs' loads
        monkeypatch.setattr(module, "load_model", never)


def _shaped():
    """A scenario whose shaper is tuned to the model's modes when its study's runs are defined, on the model they
    load; n = 3, enriched: a model no other study test loads, so no process cache answers in place of the loader."""
    shaped = {"cables": [1, 2], "kind": "shaped", "frequencies": "modes", "base": {"kind": "paper"}}
    return cs.load_case("paper-swing").replace(n=3, basis="enriched", t_end=1.0, eta=1e-4, **{"actuators.A": shaped})


def test_building_a_study_runs_nothing(no_model):
    st = cs.Study(_shaped(), RANGES, "morris", samples=2)
    assert st.scenario.actuators["A"]["frequencies"] == "modes"  # not tuned yet
    with pytest.raises(AssertionError, match="a model was loaded"):
        st.run(progress=False)  # the work happens here, and only here


@pytest.mark.parametrize(
    "option, message",
    [({"workers": 0}, "workers = 0: expected an integer >= 1"), ({"scheduler": "cluster"}, "scheduler = 'cluster'")],
)
def test_bad_run_options_are_refused_before_any_model_is_loaded(no_model, option, message):
    with pytest.raises(StudyError, match=message):
        cs.Study(_shaped(), RANGES, "morris", samples=2).run(progress=False, **option)


@pytest.fixture(scope="module")
def command_and_api(tmp_path_factory):
    """The same tiny Morris study by `cableswing study --out` and by Study(...).run().save()."""
    tmp = tmp_path_factory.mktemp("study")
    (tmp / "ranges.toml").write_text("[m_c]\nrelative = 0.1\n[E]\nrelative = 0.1\n")
    sets = [a for k, v in SHORT.items() for a in ("--set", f"{k}={v}")]
    args = ["study", "--case", "paper-swing", *sets, "--ranges", str(tmp / "ranges.toml"), "--method", "morris"]
    assert main([*args, "--samples", "2", "--outputs", "peak_tension,peak_roll", "--out", str(tmp / "cli")]) == 0
    sc = cs.load_case("paper-swing").replace(**SHORT)
    res = cs.Study(sc, RANGES, "morris", samples=2, outputs=["peak_tension", "peak_roll"]).run(progress=False)
    return tmp, res


def test_study_result_saves_the_files_of_the_command_line(command_and_api):
    tmp, res = command_and_api
    cli = xr.load_dataset(tmp / "cli" / "study.nc", engine="h5netcdf")
    # the timing of these runs is the only thing that may differ: take the command's, and the bytes must agree
    res.ds["wall_s"] = cli.wall_s
    res.ds.attrs.update({k: cli.attrs[k] for k in TIMING})
    files = res.save(tmp / "api")
    assert [f.name for f in files] == ["study.nc", "indices.png"]
    assert sorted(p.name for p in (tmp / "cli").iterdir()) == sorted(f.name for f in files)
    for f in files:
        assert f.read_bytes() == (tmp / "cli" / f.name).read_bytes(), f.name
    sc = cs.load_case("paper-swing").replace(**SHORT)
    study = cs.Study(sc, RANGES, "morris", samples=2, outputs=["peak_tension", "peak_roll"])
    again = study.run(out=tmp / "api", resume=True, progress=False)
    assert again.ds.Y.equals(res.ds.Y) and again.files() == files  # a saved study is one to resume


def test_study_result_summary_is_its_dataset(command_and_api):
    _, res = command_and_api
    s = res.summary()
    assert (s["method"], s["runs"], s["failed"], s["failures"]) == ("morris", 6, 0, [])
    assert s["model"]["n"] == 2 and s["indices"]["peak_roll"]["unit"] == "rad"
    e = s["indices"]["peak_tension"]["parameters"]["E"]
    assert set(e) == {"mu_star", "mu_star_conf", "sigma"}
    assert e["mu_star"] == float(res.ds.mu_star.sel(output="peak_tension", parameter="E")) > 0
    assert res.files() == [] and res.counts() == {"runs": 6, "done": 6, "failed": 0}


def test_a_failure_mid_save_leaves_no_half_folder(command_and_api, monkeypatch, tmp_path):
    _, res = command_and_api
    old = res.save(tmp_path / "old")
    before = {f.name: f.read_bytes() for f in old}

    def broken(ds, path):
        raise OSError("disk full")

    monkeypatch.setattr(study_module, "plot_indices", broken)  # after study.nc is written
    for target in ("new", "old"):
        with pytest.raises(OSError, match="disk full"):
            res.save(tmp_path / target)
    assert not (tmp_path / "new").exists()
    assert {f.name: f.read_bytes() for f in old} == before
    assert sorted(p.name for p in tmp_path.iterdir() if not p.name.endswith(".lock")) == ["old"]
