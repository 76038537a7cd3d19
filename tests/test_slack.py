"""Slack cables are found whatever the output step, and the first slack time is refined.

Reference: the other output step and the other solution path. ``paper-fig9`` driven at 20 Hz with 9 mm
unloads the cables within the first 10 ms. Sampled every 25 ms the tension never looks negative (its
lowest sample is 21 kN), sampled every 0.5 ms it is negative from the 7 ms sample on; the slack integrals
see it at either step, and the bisected first slack time lies in the fine run's first slack interval, the
same on CVODES and IDAS.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
import xarray as xr

from cableswing import Simulation, SlackCableError, load_case

FAST = {"n": 3, "t_end": 0.3, "amplitude": 0.009, "frequency": 20}


def _run(**changes):
    return Simulation(load_case("paper-fig9").replace(**{**FAST, **changes})).run()


@pytest.fixture(scope="module")
def fine():
    return _run(dt=0.0005, on_slack="record")


@pytest.mark.parametrize("method", ["ode", "dae"])
def test_slack_between_samples_stops_the_run(method):
    with pytest.raises(SlackCableError, match=r"cable 1 went slack at t = 0\.0069"):
        _run(dt=0.025, solver=method)


@pytest.mark.parametrize("method", ["ode", "dae"])
def test_the_first_slack_time_is_refined(fine, method):
    coarse = _run(dt=0.025, solver=method, on_slack="record")
    assert coarse.ds.tension.values.min() > 2e4  # the samples alone show nothing
    t = fine.ds.time.values
    k = int(np.flatnonzero((fine.ds.tension.values < 0).any(axis=1))[0])
    first = coarse.summary()["slack"]["first_time_s"]
    assert t[k - 1] < first <= t[k]
    assert abs(first - fine.summary()["slack"]["first_time_s"]) < 1e-7


def test_record_marks_the_result(fine, tmp_path):
    s = fine.summary()
    assert s["slack"]["first_cable"] == 1 and any("slack" in w for w in s["warnings"])
    assert fine.ds.slack.values.any() and fine.ds.slack.dims == ("time", "cable")
    mask, T = fine.ds.slack.values.astype(bool), fine.ds.tension.values
    assert mask[T < 0].all() and not mask[0].any()  # every negative sample is marked, the taut start is not
    fine.save(tmp_path)
    back = xr.load_dataset(tmp_path / "result.nc")
    assert json.loads(back.attrs["slack"])["intervals"]["1"][0][0] == pytest.approx(0.0065)


def test_a_taut_run_has_no_slack_mark():
    res = Simulation(load_case("paper-swing").replace(n=2, t_end=1.5, eta=1e-4)).run()
    assert not res.ds.slack.values.any() and res.summary()["slack"] == {} and res.summary()["warnings"] == []
