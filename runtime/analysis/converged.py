"""The converged model of a scenario, and the pointwise differences between two results of one scenario.

The paper's basis at n = 10 drifts out of phase with the converged tensions (its platform frequencies are
about 1 % off), so its tension extremes agree while its pointwise tensions do not: judge a model against
the converged one. The converged model here is the largest enriched model shipped in generated/, on
Radau at a tight tolerance; :data:`CONVERGED_ERROR_N` says how far it is from the converged reference
(enriched n = 16, rtol 1e-10), which the runtime does not ship.

Examples
--------
>>> from cableswing.config.cases import load_case
>>> sc = converged_scenario(load_case("paper-swing"))
>>> sc.model.basis, sc.model.n, sc.solver.integrator
('enriched', 12, 'radau')
"""

from __future__ import annotations

import numpy as np

from ..config.scenario import Scenario

#: the converged model's structure: the enriched basis holds the cables' static shape exactly at any n,
#: and n = 12 is the largest shipped
CONVERGED_MODEL = {"basis": "enriched", "n": 12, "reduction": "none"}
#: its solver on the ODE path (the DAE path keeps IDAS, at the same tolerances)
CONVERGED_SOLVER = {"integrator": "radau", "rtol": 1e-8, "atol": 1e-11}
#: max |T - T_ref| over time and cables of the converged model against enriched n = 16, CVODES rtol 1e-10,
#: on paper-swing (20 s), by eta [s] (benchmarks/default_model.py --ns 12 --integrators radau --rtols 1e-8).
#: With eta = 1e-4 s: 0.39 N; rtol 1e-7 gives 0.59 N, 1e-6 2.3 N; n = 10 at 1e-8 0.35 N for half the time.
CONVERGED_ERROR_N = {1e-4: 0.39}
POSE = ("x", "y", "z", "alpha", "beta", "gamma")


def converged_scenario(sc: Scenario) -> Scenario:
    """The same scenario on the converged model (enriched basis, n = 12, no condensation, tight tolerance)."""
    solver = dict(CONVERGED_SOLVER)
    if sc.solver.method != "ode":
        del solver["integrator"]
    return sc.replace(**CONVERGED_MODEL, **solver)


def converged_error(sc: Scenario) -> float | None:
    """The converged model's own measured error [N] for this scenario's damping, if it was measured."""
    eta = set(sc.model.per_cable("eta"))
    return CONVERGED_ERROR_N.get(eta.pop()) if len(eta) == 1 else None


def tension_difference(ds, ref) -> dict:
    """Largest |T - T_ref| over time and cables [N], where it occurs, and its share of ref's peak tension."""
    d = ds.tension.values - ref.tension.values
    k, i = np.unravel_index(np.abs(d).argmax(), d.shape)
    peak = float(np.abs(ref.tension.values).max())
    return {
        "max_N": float(abs(d[k, i])),
        "time_s": float(ds.time.values[k]),
        "cable": int(ds.cable.values[i]),
        "relative_to_peak": float(abs(d[k, i]) / peak),
    }


def pose_difference(ds, ref) -> dict:
    """Largest |pose - pose_ref| over time per coordinate (x, y, z in m; alpha, beta, gamma in rad)."""
    return {k: float(np.abs(ds[k].values - ref[k].values).max()) for k in POSE}
