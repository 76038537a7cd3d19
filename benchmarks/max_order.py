#!/usr/bin/env python3
"""CVODES's largest order (CasADi's ``max_order``, which reaches CVodeSetMaxOrd) on paper-swing, paper n = 10.

For BDF (eta = 1e-4 s) orders 2 to 5 and for Adams (undamped) orders 4 to 12, at rtol 1e-6 and 1e-7 (atol
1e-3 rtol): wall time of the CVODES calls, steps, right-hand sides, linear-solver set-ups, error-test failures
and the tension error against the same model at rtol 1e-10. ``max_multistep_order``, which CasADi 3.8 reads
but does not pass on, is run beside them: its steps are the default's. The choice it informs is
``integration_loop.integrator_options``'s comment.

    .venv/bin/python benchmarks/max_order.py [--t-end 20] [--schemes bdf,adams]
"""

from __future__ import annotations

import argparse
import dataclasses
import os

import numpy as np
from radau_bench import Case

from cableswing.core.integration_loop import run_chunks
from cableswing.core.ode import ode_problem

#: scheme -> (eta [s], orders)
SWEEPS = {"bdf": (1e-4, (5, 4, 3, 2)), "adams": (0.0, (12, 10, 8, 6, 4))}


def sweep(scheme: str, t_end: float) -> None:
    eta, orders = SWEEPS[scheme]
    case = Case("paper", 10, eta, t_end)
    dae = ode_problem(case.model, case.act)

    def run(rtol: float, extra: dict):
        opts = dataclasses.replace(case.opts, rtol=rtol, atol=1e-3 * rtol)
        X, _, wall, steps, st = run_chunks(
            "cvodes", dae, case.x0, case.p, case.grid, case.segs, opts, scheme=scheme, extra=extra
        )
        return case.tension(X), wall, steps, st

    T_ref, wall_ref, *_ = run(1e-10, {})
    print(
        f"\n== {scheme}, eta = {eta:g} s, t_end = {t_end:g} s; reference (rtol 1e-10) {wall_ref:.2f} s ==", flush=True
    )
    print(f"{'option':24} {'rtol':>6} {'wall [s]':>9} {'steps':>7} {'f evals':>8} {'set-ups':>8} {'err fails':>9} "
          f"{'error [N]':>10}")  # fmt: skip
    variants = [("max_multistep_order=2", {"max_multistep_order": 2})]
    variants += [(f"max_order={k}", {"max_order": k}) for k in orders]
    for rtol in (1e-6, 1e-7):
        for label, extra in variants:
            T, wall, steps, st = run(rtol, extra)
            print(
                f"{label:24} {rtol:>6g} {wall:>9.3f} {steps:>7} {st['nfevals']:>8} {st['nlinsetups']:>8} "
                f"{st['netfails']:>9} {np.abs(T - T_ref).max():>10.3g}",
                flush=True,
            )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--t-end", type=float, default=20.0, help="simulated time [s]")
    ap.add_argument("--schemes", default="bdf,adams", help="comma-separated, of bdf, adams")
    args = ap.parse_args()
    schemes = [s for s in args.schemes.split(",") if s]
    bad = [s for s in schemes if s not in SWEEPS]
    if bad:
        raise SystemExit(f"--schemes: unknown {bad}; allowed: {', '.join(SWEEPS)}")
    print(f"load average before: {os.getloadavg()[0]:.2f} (2 cores shared: compare within one run; steps are exact)")
    for s in schemes:
        sweep(s, args.t_end)
    print(f"\nload average after: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
