#!/usr/bin/env python3
"""The deep-shaft-stage case's convergence in n: what docs/model.md section 8 quotes.

Per n on the enriched basis (the integrator "auto" picks, at --rtol, the case's other settings), the
static joint tension and the rope's largest static tension, and over the run the largest joint tension, the
rope's largest tension and max |T_n - T_finest| of the joint tension history against the finest n given.

    .venv/bin/python benchmarks/long_rope_convergence.py --ns 1,2,4,8,12 --t-end 5
    .venv/bin/python benchmarks/long_rope_convergence.py --case koepe-hoist --ns 1,2,4,8,12,16,24 --t-end 10 \
        --rtol 1e-9 --set sheave_m=1.0

``--set`` takes the command line's overrides (``key=value``, TOML values, a whole table too).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from cableswing import Simulation, load_case
from cableswing.config.overrides import apply_overrides


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", default="deep-shaft-stage")
    ap.add_argument("--ns", default="1,2,4,8,12")
    ap.add_argument("--t-end", type=float, default=5.0)
    ap.add_argument("--rtol", type=float, default=1e-8)
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="a scenario override")
    args = ap.parse_args()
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
    for n, (st, res, wall) in runs.items():
        s = res.summary()
        diff = np.abs(res.ds.tension.values - ref).max()
        print(
            f"{n:4d} {st.tension.max():15.3f} {st.rope_tension_max.max():18.3f} {max(s['tension_max_N']):12.3f} "
            f"{max(s['rope_tension_max_N']):11.3f} {diff:17.3f} {wall:6.2f}"
        )


if __name__ == "__main__":
    main()
