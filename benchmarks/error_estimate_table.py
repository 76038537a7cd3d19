#!/usr/bin/env python3
"""The error estimate against the true error, per rig, model and damping: what docs/model.md section 12 quotes.

For each rig (a shipped case) and damping, each model runs with ``estimate_error=True``; its true error is
max |T - T_ref| over time and cables against the measured converged reference (analysis/converged.py, the
enriched basis refined in n and rtol until the tensions move less than 1 N). Printed and written to
benchmarks/error_estimate_table.json: the estimate, the true error, their ratio (the issue asks for 1/3 to 3),
the estimate's cost as the companion's wall time over the run's (the same process, one after the other),
and what the reference reached (n, rtol, its last change, converged or not).

    .venv/bin/python benchmarks/error_estimate_table.py                      # all rigs, about an hour
    .venv/bin/python benchmarks/error_estimate_table.py --cases paper-swing --etas 1e-4
    .venv/bin/python benchmarks/error_estimate_table.py --models "condensed (enriched n=1)"   # those rows again
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from cableswing import Simulation, load_case
from cableswing.analysis.converged import converged_description, converged_reference

OUT = Path(__file__).with_suffix(".json")
CASES = ("paper-swing", "deep-shaft-stage", "koepe-hoist")
#: the models of the table: the paper's basis at n = 10, the default model (enriched n = 1), the condensed
#: model, and the enriched basis at n = 4 (the long-rope cases' own choice)
MODELS = {
    "paper n=10": {"basis": "paper", "n": 10},
    "default (enriched n=1)": {"basis": "enriched", "n": 1},
    "condensed (enriched n=1)": {"basis": "enriched", "n": 1, "reduction": "condensed"},
    "enriched n=4": {"basis": "enriched", "n": 4},
}


def row(sc, label: str, ref) -> dict:
    """One model's estimate, true error and cost on scenario ``sc``."""
    res = Simulation(sc).run(estimate_error=True)
    est = res.summary()["error_estimate"]
    true = float(np.abs(res.ds.tension.values - ref.ds.tension.values).max())
    return {
        "model": label,
        "estimate_N": est["error_estimate_N"],
        "true_N": true,
        "ratio": est["error_estimate_N"] / true if true > 0 else None,
        "companion": est["companion"]["model"],
        "companion_rtol": est["companion"]["rtol"],
        "cost_ratio": est["cost"]["ratio"],
        "run_wall_s": est["cost"]["run_wall_s"],
        "companion_wall_s": est["cost"]["companion_wall_s"],
    }


def rig_table(case: str, eta: float, models: dict, budget_s: float) -> dict:
    sc = load_case(case).replace(eta=eta)
    t0 = time.perf_counter()
    ref = converged_reference(sc, say=lambda line: print(f"  {line}", flush=True), budget_s=budget_s)
    out = {"case": case, "eta_s": eta, "reference": ref.record(), "reference_wall_s": time.perf_counter() - t0}
    out["rows"] = []
    for label, changes in models.items():
        r = row(sc.replace(**changes), label, ref)
        out["rows"].append(r)
        print(
            f"{case:17} eta={eta:<7g} {label:25} est {r['estimate_N']:10.4g} N  true {r['true_N']:10.4g} N  "
            f"ratio {r['ratio']:5.2f}  cost {r['cost_ratio']:5.2f}x ({r['companion']})",
            flush=True,
        )
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", default=",".join(CASES))
    ap.add_argument("--etas", default="1e-4,0")
    ap.add_argument("--out", type=Path, default=OUT)
    ap.add_argument(
        "--models", help=f"comma-separated rows to run again, replacing theirs in --out: {', '.join(MODELS)}"
    )
    # the reference climbs the whole ladder here (to n = 24), where a user's default budget stops it earlier
    ap.add_argument("--budget", type=float, default=3600.0, help="s: the converged reference's budget")
    args = ap.parse_args()
    models = MODELS
    if args.models:
        models = {k: MODELS[k] for k in args.models.split(",")}  # a KeyError names a row that does not exist
    tables = json.loads(args.out.read_text())["tables"] if args.models else []
    for case in args.cases.split(","):
        for eta in (float(e) for e in args.etas.split(",")):
            table = rig_table(case, eta, models, args.budget)
            old = next((t for t in tables if (t["case"], t["eta_s"]) == (case, eta)), None)
            if old is None:
                tables.append(table)
                continue
            rows = {r["model"]: r for r in old["rows"]}
            rows.update({r["model"]: r for r in table["rows"]})
            old["rows"] = [rows[k] for k in MODELS if k in rows]
            print(f"  reference: {converged_description(table['reference'])}")
            record = {"command": "benchmarks/error_estimate_table.py", "tables": tables}
            args.out.write_text(json.dumps(record, indent=1))  # after each rig: a stopped run keeps what it measured
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
