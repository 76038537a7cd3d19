"""Studies of the condensed model reuse one runner per worker: the same outputs as one run at a time.

The reference is the one-run path (:func:`cableswing.core.pipeline.simulate`
and the full result Dataset, ``reuse=False``): every output must agree bit
for bit, whether the sample varies the actuation (new integrators) or not
(integrators reused), also after a failed run in the same batch; and the
study machinery (failure records, checkpoints and resume) works as for any
other evaluator.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import xarray as xr

from cableswing import Study, load_case
from cableswing.analysis import global_sensitivity as gs
from cableswing.analysis.global_sensitivity import FAILED, OK, PENDING, RESULT_FILE, scenario_study
from cableswing.analysis.study_backends import evaluate_rows

from .conftest import stop_after

OUTPUTS = ("peak_tension", "tension_range_2", "peak_roll", "rms_u_end", "tension_at:0.5_1")
RANGES = {"m_c": {"relative": 0.1}, "E": {"relative": 0.1}, "amplitude": {"relative": 0.1}}


@pytest.fixture(scope="module")
def short():
    return load_case("paper-swing").replace(n=2, t_end=1, eta=1e-4, reduction="condensed")


def evaluators(sc, ranges, method="sobol", samples=2):
    d, reused = scenario_study(sc, method, ranges, samples, OUTPUTS)
    return d, reused, dataclasses.replace(reused, reuse=False)


def test_reused_runs_give_the_one_run_outputs_bit_for_bit(short):
    d, reused, one_run = evaluators(short, RANGES)
    gs.RUNNERS.clear()
    X = d.sample()[:5]
    Y = np.array([reused(x) for x in X])
    assert np.array_equal(Y, np.array([one_run(x) for x in X]))
    (runner,) = gs.RUNNERS.values()  # one runner for all samples, one set of integrators per actuation
    assert len(runner.driven) == min(len({x[2] for x in X}), runner.keep)


def test_integrators_are_reused_while_the_actuation_stays(short):
    d, reused, one_run = evaluators(short, {"m_c": {"relative": 0.1}, "E": {"relative": 0.1}})
    gs.RUNNERS.clear()
    X = d.sample()[:4]
    first = reused(X[0])
    (runner,) = gs.RUNNERS.values()
    (driven,) = runner.driven.values()
    built = dict(driven.integrators)
    Y = np.array([first] + [reused(x) for x in X[1:]])
    assert len(runner.driven) == 1 and driven.integrators == built  # the same objects, none built again
    assert np.array_equal(Y, np.array([one_run(x) for x in X]))


def test_a_failing_run_in_a_batch_is_recorded_and_the_others_kept(short):
    """An amplitude of 3 m slackens the cables within 1 s: those runs fail, and the other run of the same
    batch (16 rows on 2 workers: batches of 2, failing first or second) gives the one-run outputs."""
    d, reused, one_run = evaluators(short, {"amplitude": {"low": 0.15, "high": 3.0}}, "morris", 2)
    good = np.linspace(0.18, 0.22, 8)
    X = np.array([[3.0, g] if k % 2 else [g, 3.0] for k, g in enumerate(good)]).reshape(-1, 1)
    batches = list(evaluate_rows(reused, X, np.arange(len(X)), workers=2, scheduler=None))
    assert all(len(b) == 2 for b in batches) and len(batches) == 8
    for batch in batches:
        assert sorted(r[2] for r in batch) == [OK, FAILED]  # each batch: one run failed, one kept
    rows = {r[0]: r for b in batches for r in b}
    for row in range(len(X)):
        _, y, status, reason, _ = rows[row]
        if X[row, 0] == 3.0:
            assert status == FAILED and y is None and "SlackCableError" in reason
        else:
            assert status == OK and np.array_equal(y, one_run(X[row]))
    with pytest.raises(Exception, match="went slack"):
        one_run(X[0 if X[0, 0] == 3.0 else 1])


def test_an_interrupted_condensed_study_resumes_to_the_one_run_result(short, tmp_path):
    study = Study(short, RANGES, "sobol", samples=2, outputs=OUTPUTS)
    with pytest.raises(KeyboardInterrupt):
        study.run(out=tmp_path, progress=False, callback=stop_after(4))
    cut = xr.load_dataset(tmp_path / RESULT_FILE)
    assert (cut.status.values != PENDING).sum() == 4
    resumed = study.run(out=tmp_path, progress=False, resume=True, workers=2).ds
    d, _, one_run = evaluators(short, RANGES)
    assert (resumed.status.values == OK).all()
    assert np.array_equal(resumed.Y.values, np.array([one_run(x) for x in d.sample()]))
