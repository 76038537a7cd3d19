"""The runs of paper-swing that the targets table (case 6) and the time-to-accuracy curve (case 7) share.

Each is simulated once per process (:class:`Runs`, one per t_end: :func:`shared_runs`), so that both cases,
run together by ``bench.py``, measure their errors against the same references: the **converged model**
(measured: ``cableswing.analysis.converged``, the enriched basis refined in n and rtol until the tensions move
less than 1 N, kept under a hash of the scenario, so a second benchmark run reads it) and each model's own
tight run (the same model on CVODES at rtol 1e-10, atol 1e-13).
"""

from __future__ import annotations

import json

import numpy as np
from bench_common import cached_model, run_fast

from cableswing import Scenario, load_case
from cableswing.analysis.converged import converged_reference
from cableswing.core.model import Model

#: the tolerances of each model's own tight run
REFERENCE = {"rtol": 1e-10, "atol": 1e-13, "max_steps": 1_000_000}
#: s: the converged reference's budget; undamped it stops at n = 8, where the cables' ringing keeps the
#: tensions 4.6 N apart (docs/model.md section 12)
REFERENCE_BUDGET_S = 1800.0
#: the condensed model: the enriched basis at n = 1, whose static shape is exact at any n (the paper basis is
#: 2 % too stiff and drifts kilonewtons out of phase)
CONDENSED_MODEL = {"reduction": "condensed", "basis": "enriched", "n": 1}


def scenario(changes: dict, t_end: float) -> Scenario:
    """paper-swing with these changes (its own tolerances, rtol 1e-6 and atol 1e-9, unless changed)."""
    return load_case("paper-swing").replace(**{**changes, "t_end": t_end})


def model_of(sc: Scenario) -> Model:
    return cached_model(sc.model.n, sc.model.basis)[0]


class Runs:
    """Runs shared by the rows (and by the time-to-accuracy curve): each simulated once per process."""

    def __init__(self, t_end: float, repeat: int):
        self.t_end, self.repeat, self.cache = t_end, repeat, {}

    def run(self, changes: dict, label: str = "run", timed: bool = True) -> dict:
        """``bench_common.run_fast`` of paper-swing with ``changes``: the fastest of ``repeat`` runs (15 under
        0.1 s, one over 5 s); ``timed=False``: one run (the references, whose time is not reported)."""
        key = json.dumps(changes, sort_keys=True)
        if key not in self.cache:
            sc = scenario(changes, self.t_end)
            r = run_fast(model_of(sc), sc, 1, label)
            more = 15 if r["wall_s"] < 0.1 else self.repeat - 1 if r["wall_s"] < 5.0 else 0
            if timed and more > 0:
                again = run_fast(model_of(sc), sc, more, label)
                fastest = min(r["integration_s"], again["integration_s"])
                r = {**(again if again["wall_s"] < r["wall_s"] else r), "integration_s": fastest}
            self.cache[key] = r
        return self.cache[key]

    def converged(self, eta: float) -> np.ndarray:
        if ("converged", eta) not in self.cache:
            sc = scenario({"eta": eta}, self.t_end)
            ref = converged_reference(sc, budget_s=REFERENCE_BUDGET_S, say=print)
            self.cache["converged", eta] = ref.ds.tension.values
            self.cache["converged record", eta] = ref.record()
        return self.cache["converged", eta]

    def own_tight(self, changes: dict) -> np.ndarray:
        """The same model (basis, n, reduction, eta) on CVODES at the reference tolerances."""
        same = {k: v for k, v in changes.items() if k in ("eta", "basis", "n", "reduction")}
        return self.run({**same, **REFERENCE}, "own tight", timed=False)["tension"]

    def errors(self, changes: dict, T: np.ndarray) -> dict:
        """max |T - T_ref| [N] against the converged model and against the same model's tight run."""
        k = len(T)
        return {
            "converged": float(np.abs(T - self.converged(changes.get("eta", 0.0))[:k]).max()),
            "own": float(np.abs(T - self.own_tight(changes)[:k]).max()),
        }


_SHARED: dict[float, Runs] = {}


def shared_runs(t_end: float, repeat: int) -> Runs:
    """One Runs per t_end in this process: case 6 and the time-to-accuracy curve share their references."""
    if t_end not in _SHARED:
        _SHARED[t_end] = Runs(t_end, repeat)
    return _SHARED[t_end]
