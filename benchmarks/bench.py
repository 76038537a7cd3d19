#!/usr/bin/env python3
"""cableswing benchmark suite: ratios measured side by side, in one run, on this machine.

Cases (``--cases 1,2,...``; each is a module of its own, which also runs on its own; benchmarks/README.md
says what each measures):

1. ``swing_baselines``: paper-swing, n = 10, paper basis, eta = 1e-4 s and 0, rtol 1e-6: ``simulate`` against
   two baselines on the same reduced ODE (``scipy_baselines``), (a) scipy's RK45 (the paper's explicit
   Runge-Kutta) and (b) scipy's Radau, both with numpy evaluation; tension ranges side by side; the profile of
   the fast run.
2. ``n_scaling``: scaling with the number of modes, n = 2 .. 24, both bases: wall time, steps, first-time compile.
3. ``model_generation``: model generation (the SymPy stage) for n = 4, 10, 16.
4. ``batch_throughput``: a batch of parameter sets on 1 and 2 worker processes; parallel efficiency.
5. ``peak_memory``: peak memory (max RSS) of one simulation and of the batch.
6. ``targets``: the targets table, condensed, Radau and the other target runs beside their baselines and
   scipy's, every error against the converged model (enriched n = 16, rtol 1e-10) run here.
7. ``time_to_accuracy``: wall time against error over rtol, as a PNG.

Nothing here is a test: it prints, writes each case's numbers to ``benchmarks/<case>.json``
(``results/<case>-quick.json`` with ``--quick``) and all of them to ``results/bench.json`` (``--out``).
``--quick`` is a smoke run (short t_end, few n, small batch, short budget).
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import batch_throughput
import model_generation
import n_scaling
import peak_memory
import swing_baselines
import targets
import time_to_accuracy
from bench_args import check_repeat, chosen_cases
from bench_common import ROOT, add_shared, machine, say, write_case, write_json
from scipy_baselines import BASELINES

#: case number -> its module
CASES = {
    "1": swing_baselines,
    "2": n_scaling,
    "3": model_generation,
    "4": batch_throughput,
    "5": peak_memory,
    "6": targets,
    "7": time_to_accuracy,
}

#: the earlier speed targets: (key in the results, label, limit, "<" or ">=")
TARGETS = [
    ("swing_eta1e-4_wall_s", "paper-swing n=10, eta=1e-4: simulate wall [s]", 0.2, "<"),
    ("swing_eta0_wall_s", "paper-swing n=10, eta=0: simulate wall [s]", 10.0, "<"),
    ("ratio_radau-numjac_eta1e-4", "over (b) Radau, scipy's FD Jacobian, eta=1e-4", 50.0, ">="),
    ("ratio_radau-fd_eta1e-4", "over (b) Radau, forward-diff Jacobian, eta=1e-4", 50.0, ">="),
    ("ratio_radau-exact_eta1e-4", "over (b) Radau, exact Jacobian, eta=1e-4", 50.0, ">="),
    ("ratio_rk45_eta1e-4", "speed-up over (a) RK45, eta=1e-4", 200.0, ">="),
    ("generation_n10_s", "model generation n=10 [s]", 10.0, "<"),
    ("parallel_efficiency", "parallel efficiency on 2 cores", 0.8, ">="),
]


def headline(results: dict) -> dict:
    """The values the targets are about, where the selected cases measured them."""
    out = {}
    for eta, key in (("0.0001", "eta1e-4"), ("0", "eta0")):
        block = results.get("case1", {}).get("runs", {}).get(eta)
        if block:
            by = {r["method"]: r for r in block["results"]}
            out[f"swing_{key}_wall_s"] = (by["cableswing"]["wall_s"], False)
            for name, r in by.items():
                if name in BASELINES:
                    out[f"ratio_{name}_{key}"] = (None if r["failed"] else r["ratio"], r["ratio_is_lower_bound"])
                    if "cableswing-tight" in by and not r["failed"]:
                        tight = by["cableswing-tight"]
                        out[f"tight_ratio_{name}_{key}"] = (r["wall_s"] / tight["wall_s"], r["ratio_is_lower_bound"])
    gen = {r["n"]: r["model_s"] for r in results.get("case3", {}).get("rows", [])}
    if 10 in gen:
        out["generation_n10_s"] = (gen[10], False)
    if "case4" in results:
        out["parallel_efficiency"] = (results["case4"]["parallel_efficiency"], False)
    return out


def print_targets(results: dict) -> None:
    vals = headline(results)
    short = " (quick mode: t_end shortened, not the targets' conditions)" if results["quick"] else ""
    say(f"\n== the earlier speed targets{short} ==")
    say(f"{'target':48} {'limit':>8} {'measured':>10}  met")
    for key, label, limit, op in TARGETS:
        if key not in vals:
            say(f"{label:48} {op + ' ' + format(limit, 'g'):>8} {'-':>10}  not measured")
            continue
        v, lower = vals[key]
        if v is None:
            say(f"{label:48} {op + ' ' + format(limit, 'g'):>8} {'-':>10}  baseline failed (see case 1)")
            continue
        met = v < limit if op == "<" else v >= limit
        shown = f"{100 * v:.0f} %" if key == "parallel_efficiency" else f"{v:.3g}"
        verdict = "yes" if met else ("no" if not lower else "not decided (lower bound)")
        if op == "<":
            miss = f" ({v / limit:.2g}x the limit)" if not met else ""
        else:
            miss = f" ({v / limit:.2g} of the limit)" if not met and not lower else ""
        say(f"{label:48} {op + ' ' + format(limit, 'g'):>8} {('> ' if lower else '') + shown:>10}  {verdict}{miss}")
    say(
        "no target; speed-up over the baselines at eta = 0, and over each baseline of the runtime at rtol 1e-8, "
        "atol 1e-12 (tight: about the baselines' accuracy at rtol 1e-6, see case 1's error column):"
    )
    for key in sorted(k for k in vals if (k.startswith("ratio") and k.endswith("eta0")) or k.startswith("tight")):
        v, lower = vals[key]
        shown = "failed" if v is None else ("> " if lower else "") + f"{v:.3g}"
        say(f"  {key:46} {'':>8} {shown:>10}")


def parse_args(argv=None) -> argparse.Namespace:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cases", default=",".join(CASES), help="comma-separated case numbers (default: all)")
    add_shared(ap, "quick", "budget", "repeat")
    for module in CASES.values():
        module.add_arguments(ap)
    ap.add_argument(
        "--out",
        type=Path,
        default=None,
        help="JSON results (default results/bench.json, results/bench-quick.json with --quick)",
    )
    args = ap.parse_args(argv)
    check_repeat(args.repeat)
    return args


def run_case(number: str, args: argparse.Namespace, results: dict) -> dict:
    """One case, timed, its JSON written; case 5 takes case 4's batch when case 4 ran before it."""
    module, started, t0 = CASES[number], machine(), time.perf_counter()
    res = module.run(args, results.get("case4")) if module is peak_memory else module.run(args)
    res["wall_s"], res["loadavg_end"] = time.perf_counter() - t0, os.getloadavg()
    say(f"  [case {number}] numbers in {write_case(Path(module.__file__).stem, res, args, started)}")
    return res


def main(argv=None) -> int:
    args = parse_args(argv)
    cases = sorted(set(chosen_cases(args.cases, CASES)), key=int)
    out = args.out or ROOT / "results" / ("bench-quick.json" if args.quick else "bench.json")
    results = {"machine": machine(), "quick": args.quick, "args": vars(args)}
    say(
        f"cableswing benchmarks, cases {[int(c) for c in cases]}{' (quick)' if args.quick else ''}: "
        f"{results['machine']['cpu']}, {results['machine']['cores']} cores, "
        f"load {results['machine']['loadavg_start'][0]:.2f}"
    )
    tic = time.perf_counter()
    for c in cases:
        results[f"case{c}"] = run_case(c, args, results)
        write_json(out, results)
    say("\n" + "=" * 100)
    for c in cases:
        CASES[c].report(results[f"case{c}"])
    print_targets(results)
    results["wall_s"] = time.perf_counter() - tic
    write_json(out, results)
    say(f"\n(benchmark wall {results['wall_s'] / 60:.1f} min; all results in {out})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
