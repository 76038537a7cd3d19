"""The condensed model's error against the full model on one scenario (``cableswing condensation-check``).

The condensed model (core/condensed.py) neglects the cables' own dynamics, the axial vibration. Whether
that matters depends on the scenario: this runs it both ways and reports the largest tension difference
over time and cables, when and on which cable it occurs, the largest pose difference, and the platform
frequencies of both models linearised about the static state (the condensation keeps the platform's
stiffness and inertia, so they agree unless the cable modes come down near the platform's). The full model
is the scenario's own basis and n (``reference="same"``) or the converged model (``"converged"``:
:func:`cableswing.analysis.converged.converged_reference`, measured by refining n and rtol).

Examples
--------
>>> from cableswing.config.cases import load_case
>>> sc = load_case("paper-swing").replace(basis="enriched", n=1, t_end=0.3, eta=1e-4)
>>> r = condensation_check(sc)
>>> r["tension"]["max_N"] < r["threshold_N"], r["exceeds_threshold"]
(True, False)
"""

from __future__ import annotations

import json

import casadi as ca
import numpy as np

from ..config.checks import ScenarioError
from ..config.scenario import Scenario
from ..core import condensed
from ..core.model import Model, load_model
from ..core.modes import modal_analysis
from ..core.pipeline import simulate
from ..core.statics import static_equilibrium
from .condensed_validity import scenario_validity
from .converged import converged_reference, pose_difference, tension_difference

#: N; the condensed model's error on paper-swing against the converged model is 1.9 N with eta = 1e-4 s and
#: 3.4 N undamped (`true_N` of the condensed rows in benchmarks/error_estimate_table.json): above 5 N the cable
#: vibration matters more than on the paper's rig
THRESHOLD_N = 5.0
REFERENCES = ("same", "converged")
#: omega^2 below this share of the largest is a rigid-body mode (x, y and yaw of the linear constraints)
RIGID = 1e-9


def check_scenarios(sc: Scenario, reference: str = "same") -> tuple[Scenario, Scenario]:
    """(condensed, full) versions of ``sc``; ScenarioError (before any run) where the condensation does not apply."""
    if reference not in REFERENCES:
        raise ScenarioError(f"reference = {reference!r}: allowed values are {', '.join(map(repr, REFERENCES))}")
    # the condensed model on CVODES, whose Adams steps suit it (no stiff cable modes left); the full one keeps
    # the scenario's integrator
    cond = sc.replace(reduction="condensed", integrator="cvodes")
    return cond, sc.replace(reduction="none")


def condensed_frequencies(model: Model, p, l0) -> np.ndarray:
    """Nonzero platform frequencies [Hz, ascending] of the condensed model linearised about the static state."""
    p, l0 = np.asarray(p, float), np.asarray(l0, float)
    c = condensed.condensation_data(model, p)
    st = static_equilibrium(model, p, l0)
    ode = condensed.condensed_functions(model, compiled=False)["condensed_ode"]
    x = ca.MX.sym("x", ode.size1_in(0))
    z = np.zeros(model.m)
    J = ca.Function("J", [x], [ca.jacobian(ode(x, l0, z, z, p, c), x)])
    x0 = np.zeros(x.numel())
    x0[:6] = st.q[condensed.pose_indices(model)]
    A = np.asarray(J(x0))[6:12, :6]  # d pose_dd / d pose at rest: -M^-1 K of the platform
    w2 = np.sort(np.linalg.eigvals(-A).real)
    return np.sqrt(w2[w2 > RIGID * w2.max()]) / (2 * np.pi)


def condensation_check(sc: Scenario, threshold_N: float = THRESHOLD_N, reference: str = "same") -> dict:
    """Run ``sc`` condensed and full; their tension and pose differences and platform frequencies."""
    if not threshold_N > 0:
        raise ScenarioError(f"threshold = {threshold_N!r}: expected a tension difference in N, > 0")
    cond_sc, full_sc = check_scenarios(sc, reference)
    runs = {}
    for key, s in (("condensed", cond_sc), ("full", full_sc)):
        if key == "full" and reference == "converged":
            ref = converged_reference(s)
            s, ds = ref.scenario, ref.ds
            runs[key] = (s, load_model(**s.model_spec()), ds)
            continue
        model = load_model(**s.model_spec())
        runs[key] = (s, model, simulate(s, model))
    diff = tension_difference(runs["condensed"][2], runs["full"][2])
    s, model, ds = runs["condensed"]
    p, l0 = s.parameter_values(model.parameters), ds.l.values[0]
    modes = modal_analysis(model, p, l0)  # the condensed model's full counterpart, as Simulation.run's check
    full_s, full_model, _ = runs["full"]
    full_modes = modal_analysis(full_model, full_s.parameter_values(full_model.parameters), l0)
    freqs = {"condensed": condensed_frequencies(model, p, l0), "full": full_modes.frequencies_hz}
    k = len(freqs["condensed"])
    out = {
        "scenario": sc.name,
        "reference": reference,
        "threshold_N": threshold_N,
        "tension": diff,
        "pose": pose_difference(runs["condensed"][2], runs["full"][2]),
        "platform_frequencies_hz": {"condensed": freqs["condensed"].tolist(), "full": freqs["full"][:k].tolist()},
        "exceeds_threshold": diff["max_N"] > threshold_N,
        # what every condensed run estimates without the full model (analysis/condensed_validity.py)
        "a_priori": scenario_validity(cond_sc, ds, modes),
    }
    for key, (s, _, ds) in runs.items():
        out[key] = {**s.model_description(), "solve_wall_s": float(ds.attrs["solve_wall_s"])}
    if reference == "converged":
        out["full"]["converged_reference"] = json.loads(runs["full"][2].attrs["converged_reference"])
    out["warnings"] = warnings(out)
    return out


def warnings(res: dict) -> list[str]:
    """What the check found against the condensed model."""
    if not res["exceeds_threshold"]:
        return []
    d = res["tension"]
    return [
        f"the condensed model's tension differs from the full model's by {d['max_N']:.4g} N (cable {d['cable']}, "
        f"t = {d['time_s']:.6g} s), more than the threshold {res['threshold_N']:g} N: the cables' own vibration "
        "matters here; use model.reduction = 'none'"
    ]
