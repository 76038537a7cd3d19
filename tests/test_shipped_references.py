"""The converged references the package ships (runtime/references/, written by `make references`): current for
today's physics and models, and what their own level gives when it is run again here (over the first 2 s)."""

from __future__ import annotations

import json

import numpy as np
import pytest
import xarray as xr

from cableswing import load_case
from cableswing.analysis import converged
from cableswing.core.pipeline import simulate

SHIPPED_CASES = ("paper-swing",)  # what `make references` measures: the demo's


@pytest.mark.parametrize("case", SHIPPED_CASES)
def test_the_shipped_reference_is_current(case):
    path = converged.SHIPPED / converged.reference_name(load_case(case))
    stale = sorted(p.name for p in converged.SHIPPED.glob(f"{case}-*.nc"))
    assert path.exists(), f"no current shipped reference of {case} ({stale} are stale): run `make references`"


@pytest.mark.parametrize("case", SHIPPED_CASES)
def test_the_shipped_reference_is_what_its_level_gives(case):
    sc = load_case(case)
    ds = xr.load_dataset(converged.SHIPPED / converged.reference_name(sc), engine="h5netcdf")
    record = json.loads(ds.attrs["converged_reference"])
    assert record["n"] == record["levels"][-1]["n"] and len(record["levels"]) >= 2
    short = converged.reference_scenario(sc.replace(t_end=2.0), record["n"], record["rtol"])
    again = simulate(short).tension.values
    k = len(again)
    np.testing.assert_allclose(ds.tension.values[:k], again, rtol=0, atol=1e-2)
    assert json.loads(ds.attrs["scenario"])["model"]["n"] == record["n"]
