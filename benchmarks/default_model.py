#!/usr/bin/env python3
"""Which basis and n reach the converged tension fastest: the measurement behind ModelSection's defaults.

paper-swing for 20 s with eta = 1e-4 s and undamped; the error of a run is max |T - T_ref| over time and
cables against the converged reference (enriched basis, n = 16, CVODES at rtol 1e-10, atol 1e-12). For
every basis, n, integrator and rtol it prints the integration wall time (fastest of --repeat runs, the
compiled functions built beforehand), the whole Simulation.run() wall time and the error; then, per error
threshold, the fastest configuration that reaches it.

    .venv/bin/python -m cableswing.modeling.generate --n 16 --basis enriched --constraint linear --out /tmp/cs-models
    CABLESWING_MODEL_PATH=/tmp/cs-models .venv/bin/python benchmarks/default_model.py --eta 1e-4
    CABLESWING_MODEL_PATH=/tmp/cs-models .venv/bin/python benchmarks/default_model.py --eta 0 --ns 4,8,12

The reference is kept in --cache (one .npy per eta), so that reruns skip it. The machine may be shared:
compare times within one run. ``--json FILE`` writes every row, atomically, with the command line, the date and
the load average (the README's table quotes ``--json benchmarks/default_model.json``).
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import numpy as np
from bench_common import write_record

from cableswing import Simulation, load_case

REFERENCE = {"basis": "enriched", "n": 16, "rtol": 1e-10, "atol": 1e-12}


def scenario(eta: float, t_end: float, **changes):
    return load_case("paper-swing").replace(eta=eta, t_end=t_end, max_steps=10**7, **changes)


def reference(eta: float, t_end: float, cache: Path) -> np.ndarray:
    path = cache / f"reference-eta{eta:g}-t{t_end:g}.npy"
    if path.exists():
        return np.load(path)
    tic = time.perf_counter()
    T = Simulation(scenario(eta, t_end, **REFERENCE)).run().ds.tension.values
    print(f"reference {REFERENCE}: {time.perf_counter() - tic:.1f} s")
    cache.mkdir(parents=True, exist_ok=True)
    np.save(path, T)
    return T


def measure(sc, T_ref: np.ndarray, repeat: int) -> dict:
    Simulation(sc.replace(t_end=0.05)).run()  # compiled functions built (or loaded) before anything is timed
    best = None
    for _ in range(repeat):
        tic = time.perf_counter()
        ds = Simulation(sc).run().ds
        total = time.perf_counter() - tic
        row = {"solve_s": float(ds.attrs["solve_wall_s"]), "total_s": total, "steps": int(ds.attrs["n_steps"])}
        row["error_N"] = float(np.abs(ds.tension.values - T_ref).max())
        if best is None or row["solve_s"] < best["solve_s"]:
            best = row
    return best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--eta", type=float, default=1e-4, help="Kelvin-Voigt retardation time [s]")
    ap.add_argument("--t-end", type=float, default=20.0)
    ap.add_argument("--bases", default="paper,enriched")
    ap.add_argument("--ns", default="1,2,4,8,10,12")
    ap.add_argument("--integrators", default="cvodes,radau")
    ap.add_argument("--rtols", default="1e-5,1e-6,1e-7,1e-8")
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--thresholds", default="2,5,20", help="errors [N] to report the fastest run for")
    ap.add_argument("--cache", type=Path, default=Path("/tmp/cs-default-model"))
    ap.add_argument("--json", type=Path, help="write every row here")
    a = ap.parse_args()
    load_start = os.getloadavg()
    print(f"load average before: {load_start[0]:.2f} (2 cores, shared)")
    T_ref = reference(a.eta, a.t_end, a.cache)
    rows = []
    print(
        f"{'basis':<9}{'n':>3} {'integrator':<8}{'rtol':>7}{'solve [s]':>10}{'run [s]':>9}{'steps':>8}{'error [N]':>11}"
    )
    for basis in a.bases.split(","):
        for n in (int(x) for x in a.ns.split(",")):
            for integrator in a.integrators.split(","):
                for rtol in (float(x) for x in a.rtols.split(",")):
                    sc = scenario(a.eta, a.t_end, basis=basis, n=n, integrator=integrator, rtol=rtol)
                    r = {"basis": basis, "n": n, "integrator": integrator, "rtol": rtol, **measure(sc, T_ref, a.repeat)}
                    rows.append(r)
                    print(
                        f"{basis:<9}{n:>3} {integrator:<8}{rtol:>7.0e}{r['solve_s']:>10.3f}{r['total_s']:>9.3f}"
                        f"{r['steps']:>8}{r['error_N']:>11.3g}",
                        flush=True,
                    )
    for th in (float(x) for x in a.thresholds.split(",")):
        ok = [r for r in rows if r["error_N"] <= th]
        if not ok:
            print(f"error <= {th:g} N: reached by none")
            continue
        r = min(ok, key=lambda r: r["total_s"])
        print(
            f"error <= {th:g} N: fastest {r['basis']} n = {r['n']}, {r['integrator']} rtol {r['rtol']:.0e}: "
            f"{r['solve_s']:.3f} s integration, {r['total_s']:.3f} s run, error {r['error_N']:.3g} N"
        )
    print(f"load average after: {os.getloadavg()[0]:.2f}")
    if a.json:
        record = {"eta_s": a.eta, "t_end": a.t_end, "reference": REFERENCE, "repeat": a.repeat, "rows": rows}
        write_record(a.json, record, load_start)
        print(f"wrote {a.json}")


if __name__ == "__main__":
    main()
