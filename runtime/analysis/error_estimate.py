"""An estimate of a result's error against the converged tensions, from one refined companion run.

The companion is the same scenario on a model that is better in every respect the run's may lack: the
enriched basis (which holds the cables' static shape at any n), the full model (no condensation), twice
the modes of an enriched run (2 for a paper-basis run, which the enriched basis betters by orders of
magnitude at any n; the run's own n for a condensed run, whose condensation dwarfs the modes' error), and
a tenfold tighter rtol and atol. The estimate is max |T - T_companion| over
time and cables: the run's own error less the companion's, so within a factor of 2 of the true error
whenever the companion is at least three times closer to the converged tensions than the run. Measured
against the measured converged reference (analysis/converged.py; benchmarks/error_estimate_table.json, the
table of docs/model.md section 12), it is 0.42 to 1.18 times the true error on the paper's rig and on two
long-rope rigs, for paper n = 10, the default model, the condensed model and enriched n = 4, damped and
undamped; low, not high, where doubling n gains less than a factor of three (n = 4 on the long ropes).

Examples
--------
>>> from cableswing.config.cases import load_case
>>> sc = load_case("paper-swing")
>>> companion_scenario(sc).model_description()["model"], companion_scenario(sc).solver.rtol
('m4s3-enriched-n2-linear', 1e-07)
>>> companion_scenario(sc.replace(basis="enriched", n=1, reduction="condensed")).model.n
1
"""

from __future__ import annotations

import numpy as np

from ..config.scenario import Scenario
from ..core.model import model_available

#: the companion's tolerances against the run's: tenfold tighter, so that the integration error the run
#: makes is in the estimate and the companion's own is a tenth of it
TIGHTER = 10.0
#: rtol and atol are not tightened below these (RADAU5's bound on rtol is 10 machine epsilons; the
#: companion of a run at rtol 1e-13 gains nothing from more)
RTOL_FLOOR, ATOL_FLOOR = 1e-12, 1e-15
#: the enriched n a companion may use, smallest first: every n the model stage writes by default
COMPANION_NS = (*range(1, 13), 16, 24, 32)


def companion_n(sc: Scenario) -> int | None:
    """The companion's enriched n: the run's own for a condensed run; 2 for a paper-basis run, whose error the
    enriched basis at n = 2 betters by orders of magnitude on every shipped rig (paper n = 10: 2.5 to 4 kN;
    enriched n = 2: 0.5 to 60 N) at a fraction of the cost where the cables ring undamped (a companion at n = 5
    cost 8 times paper-swing's paper n = 10 run); else the smallest generated n of at least twice the run's,
    or failing that the largest generated n above it. None when no such model is generated."""
    m = sc.model
    if m.reduction == "condensed":
        # the full model at the run's own n: the condensation's error dwarfs the modes' (enriched n = 1: 1.9
        # against 0.9 N on paper-swing, 73 against 42 N and 1131 against 245 N on the long ropes), and a
        # companion at 2n cost up to 3.4 condensed runs where the cables ring undamped
        return m.n if model_available(m.n, "enriched", m.constraint, m.sheaves) else None
    generated = [n for n in COMPANION_NS if model_available(n, "enriched", m.constraint, m.sheaves)]
    if m.basis != "enriched":
        return next((n for n in generated if n >= 2), None)
    finer = [n for n in generated if n > m.n]
    return next((n for n in finer if n >= 2 * m.n), finer[-1] if finer else None)


def companion_scenario(sc: Scenario) -> Scenario:
    """The refined companion of ``sc`` (module docstring): the same n when no finer model is generated, so that
    its estimate covers the integration alone (:func:`error_estimate` says so)."""
    n = companion_n(sc)
    s = sc.solver
    changes = {
        "basis": "enriched",
        "reduction": "none",
        "n": n if n is not None else sc.model.n,
        "rtol": max(s.rtol / TIGHTER, RTOL_FLOOR),
        "atol": max(s.atol / TIGHTER, ATOL_FLOOR),
    }
    return sc.replace(**changes)


def error_estimate(sc: Scenario, ds, companion: Scenario, companion_ds) -> dict:
    """The estimate of ``ds`` (a run of ``sc``) from its companion's result: ``error_estimate_N`` and where it
    occurs, what the companion was, what it covers, and what would reduce the error."""
    d = np.abs(ds.tension.values - companion_ds.tension.values)
    k, i = np.unravel_index(d.argmax(), d.shape)
    covers_model = companion.model.n > sc.model.n or (sc.model.basis, sc.model.reduction) != ("enriched", "none")
    return {
        "error_estimate_N": float(d[k, i]),
        "time_s": float(ds.time.values[k]),
        "cable": int(ds.cable.values[i]),
        "companion": {**companion.model_description(), "solve_wall_s": float(companion_ds.attrs["solve_wall_s"])},
        "covers": "model and integration" if covers_model else "integration only: no finer model is generated",
        "remedies": remedies(sc, companion),
    }


def remedies(sc: Scenario, companion: Scenario) -> list[str]:
    """What would bring a run of ``sc`` closer to the converged tensions, cheapest first."""
    m, out = sc.model, []
    if m.reduction == "condensed":
        out.append("the full model (--set reduction=none)")
    if m.basis != "enriched":
        out.append("the enriched basis (--set basis=enriched), which holds the cables' static shape at any n")
    if companion.model.n > m.n:
        out.append(f"a larger n (--set n={companion.model.n}, the companion's)")
    out.append(f"a tighter rtol (--set rtol={companion.solver.rtol:g})")
    return out


def estimate_warning(estimate: dict, threshold_N: float) -> str | None:
    """The warning of an estimate above ``threshold_N`` (``output.warn_error_N``), else None."""
    est = estimate["error_estimate_N"]
    if not est > threshold_N:
        return None
    return (
        f"the tensions' estimated error is {est:.4g} N (cable {estimate['cable']}, t = {estimate['time_s']:.4g} s), "
        f"more than output.warn_error_N = {threshold_N:.4g} N; to reduce it use " + ", or ".join(estimate["remedies"])
    )


def estimate_text(estimate: dict) -> str:
    """The estimate on one line, as the CLI prints it."""
    c = estimate["companion"]
    return (
        f"estimated error {estimate['error_estimate_N']:.4g} N (max |T - T_companion|, cable {estimate['cable']} at "
        f"t = {estimate['time_s']:.4g} s; companion {c['model']} at rtol {c['rtol']:g}, {c['solve_wall_s']:.2f} s "
        f"integration; covers {estimate['covers']})"
    )
