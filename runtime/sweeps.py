"""Parameter sweeps of issue 4: linear against exact geometry, and convergence in the number of modes.

Both run one scenario many times with ``--set``-style overrides. A run that
fails (slack cable, sheave leaving the cable, solver failure) is recorded
with its reason and the sweep goes on.

Measures compared between runs (cable tensions at the joints, roll angle):

- ``tension_range``: max - min of cable 1's tension, the quantity the paper
  plots and a designer sizes for;
- ``tension_max``, ``tension_min``: its extremes;
- ``peak_roll``: max |alpha|;
- ``tension_pointwise``: max_t |T_a - T_b| / max_t T_b, which also counts any
  phase drift of the undamped oscillation, so it is the strictest.
"""
from __future__ import annotations

import json
from dataclasses import dataclass, field

import numpy as np

from .model import load_model
from .scenario import Scenario, apply_overrides
from .solve import SlackCableError, SolverError

MEASURES = ("tension_range", "tension_max", "tension_min", "peak_roll")


@dataclass
class Run:
    """One run of a sweep: its overrides, and the result Dataset or the reason it failed."""

    overrides: list[str]
    ds: object = None
    error: str | None = None
    wall_s: float = 0.0
    extra: dict = field(default_factory=dict)


def run_one(sc: Scenario, overrides: list[str]) -> Run:
    from .simulate import simulate
    try:
        ds = simulate(apply_overrides(sc, overrides))
    except (SlackCableError, SolverError, ValueError) as exc:
        return Run(overrides, error=f"{type(exc).__name__}: {exc}")
    return Run(overrides, ds, wall_s=float(ds.attrs["solve_wall_s"]))


def measures(ds, cable: int = 1) -> dict[str, float]:
    """The compared scalars of one result (see the module docstring)."""
    t = ds.tension.sel(cable=cable).values
    return {"tension_range": float(t.max() - t.min()), "tension_max": float(t.max()),
            "tension_min": float(t.min()), "peak_roll": float(np.abs(ds.alpha.values).max())}


def relative_differences(ds, ref, cable: int = 1) -> dict[str, float]:
    """|measure(ds) - measure(ref)| / |measure(ref)| for every measure, and the pointwise tension difference."""
    a, b = measures(ds, cable), measures(ref, cable)
    out = {k: abs(a[k] - b[k]) / abs(b[k]) for k in MEASURES}
    ta, tb = ds.tension.sel(cable=cable).values, ref.tension.sel(cable=cable).values
    out["tension_pointwise"] = float(np.abs(ta - tb).max() / np.abs(tb).max())
    return out


# -- linear against exact constraints ------------------------------------------------------------

def amplitude_study(sc: Scenario, amplitudes, overrides=(), progress=print) -> list[dict]:
    """paper-swing-like runs at each actuator amplitude with the linear and the exact constraints.

    Both variants use the DAE path (the exact one has no ODE reduction; the
    same integrator for both keeps the comparison fair).
    """
    rows = []
    for amp in amplitudes:
        runs = {c: run_one(sc, [*overrides, f"amplitude={amp}", "solver=dae", f"constraint={c}"])
                for c in ("linear", "exact")}
        row = {"amplitude_m": float(amp), "errors": {c: r.error for c, r in runs.items() if r.error},
               "wall_s": {c: r.wall_s for c, r in runs.items()}}
        if not row["errors"]:
            row["relative_difference"] = relative_differences(runs["linear"].ds, runs["exact"].ds)
            row["linear"] = measures(runs["linear"].ds)
            row["exact"] = measures(runs["exact"].ds)
        rows.append(row)
        if progress:
            progress(_amplitude_line(row))
    return rows


def _amplitude_line(row: dict) -> str:
    if row["errors"]:
        return f"amplitude {row['amplitude_m']:5.2f} m: " + "; ".join(f"{c}: {e}" for c, e in row["errors"].items())
    d = row["relative_difference"]
    return (f"amplitude {row['amplitude_m']:5.2f} m: linear vs exact, tension range {d['tension_range']:.2e}, "
            f"max {d['tension_max']:.2e}, min {d['tension_min']:.2e}, peak roll {d['peak_roll']:.2e}, "
            f"pointwise tension {d['tension_pointwise']:.2e}")


def first_departure(rows: list[dict], measure: str, limit: float = 0.01) -> float | None:
    """Smallest amplitude at which ``measure`` differs by more than ``limit`` (None: nowhere in the sweep)."""
    for row in rows:
        if "relative_difference" in row and row["relative_difference"][measure] > limit:
            return row["amplitude_m"]
    return None


# -- convergence in the number of modes -----------------------------------------------------------

def exact_references(sc: Scenario, model, p, st, l0) -> dict[str, float]:
    """Exact lowest tilt, bounce and cable frequencies (symmetric layout only) and cable 1's static stretch."""
    from . import exact
    L, EA = sc.per_cable("L")[0], sc.per_cable("E")[0] * sc.per_cable("A")[0]
    rho, g = sc.per_cable("rho")[0], float(sc.model["g"])
    s_v = max(sc.sheave_positions()[0]) - l0[0]  # hanging material starts at s_v - l (MODEL.md section 2)
    out = {"static_stretch": float(exact.static_displacement(L, st.tension[0], L, EA, rho, g, s_v))}
    b = sc.joint_positions
    if _symmetric_four(sc):
        bar = exact.Bar(L, EA, rho, tuple(s - l0[0] for s in sc.sheave_positions()[0]),
                        tuple(sc.sheave_masses()[0]))
        I = sc.inertia
        spec = exact.symmetric_rig_spectra(bar, float(sc.model["m_c"]), I[0, 0], I[1, 1],
                                           abs(b[0, 0]), abs(b[0, 1]), 3)
        out.update({"tilt about x": float(spec["tilt about x"][0]), "bounce": float(spec["bounce"][0]),
                    "cable": exact.lowest_cable_frequency(spec)})
    return out


def _symmetric_four(sc: Scenario) -> bool:
    """Four equal cables at (+-x, +-y), z = 0, diagonal inertia, actuators level: the decoupled case."""
    b = sc.joint_positions
    same = all(len(set(sc.per_cable(k))) == 1 for k in ("rho", "L", "E", "A"))
    sheaves = all(s == sc.sheave_positions()[0] for s in sc.sheave_positions())
    masses = all(m == sc.sheave_masses()[0] for m in sc.sheave_masses())
    I = sc.inertia
    return (sc.m == 4 and same and sheaves and masses and np.allclose(np.abs(b[:, :2]), np.abs(b[0, :2]))
            and np.allclose(b[:, 2], 0) and np.allclose(I, np.diag(np.diag(I)))
            and np.allclose(np.sort(np.sign(b[:, :2]).sum(axis=0)), 0))


def convergence_point(sc: Scenario, n: int, basis: str) -> dict:
    """Modal frequencies and static stretch of one (n, basis) with their exact values; no integration."""
    from .modes import modal_analysis
    scn = apply_overrides(sc, [f"n={n}", f"basis={basis}", "solver=dae"])
    model = load_model(**scn.model_spec())
    p = scn.parameter_values(model.p_names)
    l0 = np.asarray(scn.actuation().function()(0.0)[0]).ravel()
    res = modal_analysis(model, p, l0)
    z = np.zeros(model.n_q)
    stretch = float(model["cable_end_displacement"](res.q0, z, l0, 0 * l0, 0 * l0, p)[0])
    ref = exact_references(scn, model, p, res, l0)
    got = {"static_stretch": stretch}
    for label in ("tilt about x", "bounce", "cable"):
        got[label] = res.lowest(label) if label in res.labels else float("nan")
    return {"n": n, "basis": basis, "model": model.name, "value": got, "exact": ref,
            "relative_error": {k: abs(got[k] / ref[k] - 1) for k in ref}}


def convergence_study(sc: Scenario, ns, bases, overrides=(), simulate_runs=True, progress=print) -> dict:
    """For every basis and n: modal and static errors against the exact values, and a simulation.

    The tension range has no exact value; its error is taken against the run
    of the largest n of the enriched basis (or of the only basis), which the
    frequency errors show to be the most accurate.
    """
    sc = apply_overrides(sc, list(overrides))
    points, runs = [], {}
    for basis in bases:
        for n in ns:
            pt = convergence_point(sc, n, basis)
            if simulate_runs:
                run = run_one(sc, [f"n={n}", f"basis={basis}"])
                runs[basis, n] = run
                pt["run_error"] = run.error
                if run.ds is not None:
                    pt["measures"] = measures(run.ds)
                    pt["wall_s"] = run.wall_s
            points.append(pt)
            if progress:
                progress(_convergence_line(pt))
    ref_key = ("enriched" if "enriched" in bases else bases[0], max(ns))
    ref = runs.get(ref_key)
    if ref is not None and ref.ds is not None:
        for pt in points:
            run = runs[pt["basis"], pt["n"]]
            if run.ds is not None:
                pt["relative_error"]["tension_range"] = relative_differences(run.ds, ref.ds)["tension_range"]
    return {"points": points, "runs": runs, "tension_reference": f"{ref_key[0]} n = {ref_key[1]}",
            "overrides": list(overrides)}


def _convergence_line(pt: dict) -> str:
    e = pt["relative_error"]
    text = ", ".join(f"{k} {v:.2e}" for k, v in e.items())
    m = pt.get("measures")
    extra = f"; tension 1 range {m['tension_range']:.1f} N" if m else ""
    if pt.get("run_error"):
        extra = f"; run failed: {pt['run_error']}"
    return f"{pt['basis']:8s} n = {pt['n']:2d}: relative errors {text}{extra}"


def to_json(obj) -> str:
    """JSON of a study result without the Datasets."""
    def clean(x):
        if isinstance(x, dict):
            return {str(k): clean(v) for k, v in x.items() if k != "runs"}
        if isinstance(x, list):
            return [clean(v) for v in x]
        if isinstance(x, float) and not np.isfinite(x):
            return None
        return x
    return json.dumps(clean(obj), indent=1)
