"""Convergence in the number of modes: frequencies and static stretch against exact values, and simulations.

For each basis and n, :func:`convergence_point` compares the modal
frequencies and the static stretch with the exact references of
:mod:`cableswing.analysis.exact_references`; :func:`convergence_study` adds a
simulation per point and takes the tension range against the largest n of
the enriched basis.
"""

from __future__ import annotations

import numpy as np

from ..config.checks import check_choice, check_integer
from ..config.model_section import BASES, MAX_MODES
from ..config.scenario import Scenario
from ..core.model import load_model, require_models
from ..core.modes import modal_analysis
from . import exact_references as exact
from .sweep_runs import (
    check_not_condensed,
    check_sweep_values,
    measures,
    relative_differences,
    require_some_success,
    run_one,
)


def exact_values(sc: Scenario, model, p, st, l0) -> dict[str, float]:
    """Exact lowest tilt, bounce and cable frequencies (symmetric layout only) and cable 1's static stretch."""
    L, EA = sc.model.per_cable("L")[0], sc.model.per_cable("E")[0] * sc.model.per_cable("A")[0]
    rho, g = sc.model.per_cable("rho")[0], float(sc.model.g)
    s_v = max(sc.model.sheave_positions()[0]) - l0[0]  # hanging material starts at s_v - l (docs/model.md section 2)
    out = {"static_stretch": float(exact.static_displacement(L, st.tension[0], L, EA, rho, g, s_v))}
    b = sc.model.joint_positions
    if _symmetric_four(sc):
        bar = exact.Bar(
            L, EA, rho, tuple(s - l0[0] for s in sc.model.sheave_positions()[0]), tuple(sc.model.sheave_masses()[0])
        )
        I = sc.model.inertia
        spec = exact.symmetric_rig_spectra(bar, float(sc.model.m_c), I[0, 0], I[1, 1], abs(b[0, 0]), abs(b[0, 1]), 3)
        out.update(
            {
                "tilt about x": float(spec["tilt about x"][0]),
                "bounce": float(spec["bounce"][0]),
                "cable": exact.lowest_cable_frequency(spec),
            }
        )
    return out


def _symmetric_four(sc: Scenario) -> bool:
    """Four equal cables at (+-x, +-y), z = 0, diagonal inertia, actuators level: the decoupled case."""
    b = sc.model.joint_positions
    same = all(len(set(sc.model.per_cable(k))) == 1 for k in ("rho", "L", "E", "A"))
    sheaves = all(s == sc.model.sheave_positions()[0] for s in sc.model.sheave_positions())
    masses = all(m == sc.model.sheave_masses()[0] for m in sc.model.sheave_masses())
    I = sc.model.inertia
    return (
        sc.model.m == 4
        and same
        and sheaves
        and masses
        and np.allclose(np.abs(b[:, :2]), np.abs(b[0, :2]))
        and np.allclose(b[:, 2], 0)
        and np.allclose(I, np.diag(np.diag(I)))
        and np.allclose(np.sort(np.sign(b[:, :2]).sum(axis=0)), 0)
    )


def convergence_point(sc: Scenario, n: int, basis: str) -> dict:
    """Modal frequencies and static stretch of one (n, basis) with their exact values; no integration."""
    scn = sc.replace(n=n, basis=basis, solver="dae")
    model = load_model(**scn.model_spec())
    p = scn.parameter_values(model.parameters)
    l0 = np.asarray(scn.actuation().function()(0.0)[0]).ravel()
    res = modal_analysis(model, p, l0)
    z = np.zeros(model.n_q)
    stretch = float(model["cable_end_displacement"](res.q0, z, l0, 0 * l0, 0 * l0, p)[0])
    ref = exact_values(scn, model, p, res, l0)
    got = {"static_stretch": stretch}
    for label in ("tilt about x", "bounce", "cable"):
        got[label] = res.lowest(label) if label in res.labels else float("nan")
    return {
        "n": n,
        "basis": basis,
        "model": model.name,
        "value": got,
        "exact": ref,
        "relative_error": {k: abs(got[k] / ref[k] - 1) for k in ref},
    }


#: the numbers of modes and the bases swept when none are given
MODES = (1, 2, 4, 6, 8, 10, 12, 16)


def check_convergence_study(
    sc: Scenario, ns, bases, keys: tuple[str, str] = ("modes", "basis")
) -> tuple[list[int], list[str]]:
    """The n values and bases (each once), checked with the scenario and the models' presence before any run."""
    ns = check_sweep_values(keys[0], ns, lambda k, v: check_integer(k, v, low=1, high=MAX_MODES))
    bases = check_sweep_values(keys[1], bases, lambda k, v: check_choice(k, v, BASES))
    check_not_condensed(sc, "the convergence study refines the cable modes")
    require_models([(n, b, sc.model.constraint, sc.model.sheaves) for b in bases for n in ns])
    return ns, bases


def convergence_study(
    sc: Scenario, ns, bases, simulate_runs=True, progress=print, keys: tuple[str, str] = ("modes", "basis")
) -> dict:
    """For every basis and n: modal and static errors against the exact values, and a simulation.

    The tension range has no exact value; its error is taken against the run
    of the largest n of the enriched basis (or of the only basis), which the
    frequency errors show to be the most accurate.
    """
    ns, bases = check_convergence_study(sc, ns, bases, keys)
    points, runs = [], {}
    for basis in bases:
        for n in ns:
            pt = convergence_point(sc, n, basis)
            if simulate_runs:
                run = run_one(sc, n=n, basis=basis)
                runs[basis, n] = run
                pt["run_error"] = run.error
                if run.ds is not None:
                    pt["measures"] = measures(run.ds)
                    pt["wall_s"] = run.wall_s
            points.append(pt)
            if progress:
                progress(_convergence_line(pt))
    require_some_success(list(runs.values()), "convergence study")
    ref_key = ("enriched" if "enriched" in bases else bases[0], max(ns))
    ref = runs.get(ref_key)
    if ref is not None and ref.ds is not None:
        for pt in points:
            run = runs[pt["basis"], pt["n"]]
            if run.ds is not None:
                pt["relative_error"]["tension_range"] = relative_differences(run.ds, ref.ds)["tension_range"]
    return {"points": points, "runs": runs, "tension_reference": f"{ref_key[0]} n = {ref_key[1]}"}


def _convergence_line(pt: dict) -> str:
    e = pt["relative_error"]
    text = ", ".join(f"{k} {v:.2e}" for k, v in e.items())
    m = pt.get("measures")
    extra = f"; tension 1 range {m['tension_range']:.1f} N" if m else ""
    if pt.get("run_error"):
        extra = f"; run failed: {pt['run_error']}"
    return f"{pt['basis']:8s} n = {pt['n']:2d}: relative errors {text}{extra}"
