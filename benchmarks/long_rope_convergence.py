#!/usr/bin/env python3
"""The deep-shaft-stage case's convergence in n: what docs/model.md section 8 quotes.

Per n on the enriched basis (the integrator "auto" picks, at --rtol, the case's other settings), the
static joint tension and the rope's largest static tension, and over the run the largest joint tension, the
rope's largest tension and max |T_n - T_finest| of the joint tension history against the finest n given.

    .venv/bin/python benchmarks/long_rope_convergence.py --ns 1,2,4,8,12 --t-end 5
    .venv/bin/python benchmarks/long_rope_convergence.py --case koepe-hoist --ns 1,2,4,8,12,16,24 --t-end 10 \
        --rtol 1e-9 --set sheave_m=1.0

``--set`` takes the command line's overrides (``key=value``, TOML values, a whole table too).

Writes every number to ``--json`` (default ``benchmarks/long_rope_convergence-<case>.json``, with ``--set``
``results/long_rope_convergence-<case>-set.json``), with the command line, the date and the load average.
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import numpy as np
from bench_common import HERE, ROOT, write_record

from cableswing import Simulation, load_case
from cableswing.config.overrides import apply_overrides


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", default="deep-shaft-stage")
    ap.add_argument("--ns", default="1,2,4,8,12")
    ap.add_argument("--t-end", type=float, default=5.0)
    ap.add_argument("--rtol", type=float, default=1e-8)
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="a scenario override")
    ap.add_argument("--json", type=Path, help="where the numbers go (default: see above)")
    args = ap.parse_args()
    out = args.json or (
        ROOT / "results" / f"long_rope_convergence-{args.case}-set.json"
        if args.set
        else HERE / f"long_rope_convergence-{args.case}.json"
    )
    load_start = os.getloadavg()
    ns = [int(n) for n in args.ns.split(",")]
    runs = {}
    for n in ns:
        sc = apply_overrides(load_case(args.case), args.set).replace(basis="enriched", n=n, t_end=args.t_end)
        sim = Simulation(sc, rtol=args.rtol)
        st = sim.statics()
        t0 = time.perf_counter()
        res = sim.run()
        runs[n] = (st, res, time.perf_counter() - t0)
    ref = runs[ns[-1]][1].ds.tension.values
    print(
        f"{args.case} {' '.join(args.set)}, enriched basis, rtol {args.rtol:g}, t_end = {args.t_end:g} s; "
        f"difference against n = {ns[-1]}"
    )
    print("   n  joint static N  rope static max N  joint max N  rope max N  max|T - T_ref| N  run s")
    rows = []
    for n, (st, res, wall) in runs.items():
        s = res.summary()
        row = {
            "n": n,
            "joint_static_N": float(st.tension.max()),
            "rope_static_max_N": float(st.rope_tension_max.max()),
            "joint_max_N": float(max(s["tension_max_N"])),
            "rope_max_N": float(max(s["rope_tension_max_N"])),
            "max_abs_T_minus_T_ref_N": float(np.abs(res.ds.tension.values - ref).max()),
            "run_s": wall,
            "integrator": res.ds.attrs.get("integrator"),
            "n_steps": int(res.ds.attrs["n_steps"]),
        }
        rows.append(row)
        print(
            f"{n:4d} {row['joint_static_N']:15.3f} {row['rope_static_max_N']:18.3f} {row['joint_max_N']:12.3f} "
            f"{row['rope_max_N']:11.3f} {row['max_abs_T_minus_T_ref_N']:17.3f} {wall:6.2f}"
        )
    record = {"case": args.case, "set": args.set, "basis": "enriched", "rtol": args.rtol, "t_end": args.t_end}
    write_record(out, record | {"reference_n": ns[-1], "rows": rows}, load_start)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
