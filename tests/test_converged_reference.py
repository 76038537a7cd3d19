"""The measured converged reference (analysis/converged.py): it stops where the tensions stop moving, says so
truthfully when they do not, and is read back, not rerun, for the same physics.

The independent check is a finer model run here on its own: the reference must be within its tolerance of
the next level up the ladder, and the change it records must be the one these separate runs give.
"""

from __future__ import annotations

import numpy as np
import pytest

from cableswing import load_case
from cableswing.analysis import converged
from cableswing.config.checks import ScenarioError
from cableswing.core.pipeline import simulate


def short(**changes):
    return load_case("paper-swing").replace(t_end=0.6, eta=1e-4, **changes)


def test_the_reference_is_within_its_tolerance_of_the_next_finer_model():
    sc = short()
    ref = converged.converged_reference(sc)
    assert ref.converged and ref.levels[-1].change_N < ref.tolerance_N
    below, last = ref.levels[-2], ref.levels[-1]
    t_below = simulate(converged.reference_scenario(sc, below.n, below.rtol)).tension.values
    assert np.abs(ref.ds.tension.values - t_below).max() == pytest.approx(last.change_N, rel=1e-6)
    finer = [(n, r) for n, r in converged.LADDER if n > last.n][0]
    t_finer = simulate(converged.reference_scenario(sc, *finer)).tension.values
    assert np.abs(ref.ds.tension.values - t_finer).max() < ref.tolerance_N


def test_a_ladder_that_runs_out_is_reported_as_not_converged(monkeypatch):
    # n = 1 and 2 on the paper rig differ by about 0.3 N; a tolerance of 1 mN is out of their reach
    monkeypatch.setattr(converged, "LADDER", ((1, 1e-7), (2, 1e-8)))
    ref = converged.converged_reference(short(), tolerance_N=1e-3, cache=False)
    assert not ref.converged and [lv.n for lv in ref.levels] == [1, 2]
    assert ref.levels[-1].change_N > 1e-3
    assert "NOT converged to 0.001 N" in ref.describe() and "n = 1" in ref.describe()


def test_a_reference_is_read_back_for_the_same_physics_only(measured_references):
    sc = short()
    first = converged.converged_reference(sc)
    again = converged.converged_reference(sc.replace(basis="paper", n=3, rtol=1e-5))  # own model: not in the key
    assert again.cached and np.array_equal(again.ds.tension.values, first.ds.tension.values)
    assert again.levels == first.levels
    assert converged.reference_key(sc.replace(m_c=1.3e4), 1.0) != converged.reference_key(sc, 1.0)
    assert converged.reference_key(sc, 0.5) != converged.reference_key(sc, 1.0)
    assert any(measured_references.glob("paper-swing-*.nc"))


def test_a_rig_without_its_models_is_refused_before_any_run():
    sc = short(**{"model.sheave_s": [[2.0, 4.8], [2.0, 4.8], [2.0, 4.8], [2.0, 4.8]], "model.sheave_m": 10.0})
    with pytest.raises(ScenarioError, match=r"model.sheaves = \[2, 2, 2, 2\].*fewer than two"):
        converged.converged_reference(sc)


@pytest.mark.parametrize("tol", [0.0, -1.0, float("nan"), "1"])
def test_a_bad_tolerance_is_refused(tol):
    with pytest.raises(ScenarioError, match="tolerance = "):
        converged.converged_reference(short(), tolerance_N=tol)
