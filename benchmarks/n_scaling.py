#!/usr/bin/env python3
"""Case 2 of ``make bench``: scaling with the number of modes, n = 2 .. 24, both bases, eta = 1e-4 s.

Wall time, steps and time per step, their log-log slope over n >= 4, the same run in a fresh process with
``OPENBLAS_NUM_THREADS=1``, and apart from the simulation what a new process pays once per model ("prepare")
and the same with an empty library cache ("first time", the C compiler runs). n = 16 and 24 are generated once
into ~/.cache/cableswing/bench-models.

    .venv/bin/python benchmarks/n_scaling.py [--quick] [--ns 4,8,16] [--no-compile] [--no-blas-variant]
    make bench ARGS="--cases 2"                   # the same, within the benchmark suite
"""

from __future__ import annotations

import re
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from bench_common import BLAS1, add_shared, cached_model, case_main, fmt_s, run_child, run_fast, say, swing

from cableswing.core import reduced_ode as reduced
from cableswing.core.model import load_model


def add_arguments(ap) -> None:
    ap.add_argument(
        "--ns",
        default=None,
        type=lambda s: [int(x) for x in s.split(",")],
        help="n for case 2 (default 2,4,8,12,16,24; 2,4 with --quick)",
    )
    ap.add_argument(
        "--no-compile",
        dest="compile",
        action="store_false",
        help="case 2: skip the first-time compile of each model (into an empty cache)",
    )
    add_shared(ap, "blas_variant")


def loglog_slope(x, y) -> float:
    return float(np.polyfit(np.log(x), np.log(y), 1)[0])


def child_prepare(a: dict) -> dict:
    """The runtime's functions of one model, built and compiled (run with an empty CABLESWING_CACHE)."""
    model = load_model(n=a["n"], basis=a["basis"], root=a["root"])
    tic = time.perf_counter()
    reduced.reduced_functions(model)
    return {"prepare_s": time.perf_counter() - tic}


def child_fast(a: dict) -> dict:
    model = load_model(n=a["n"], basis=a["basis"], root=a["root"])
    r = run_fast(model, swing(a["n"], a["basis"], 1e-4, a["t_end"]), a["repeat"])
    return {"wall_s": r["wall_s"], "steps": r["steps"]}


def first_compile(n: int, basis: str, root: Path | None) -> dict:
    """First-time prepare (SX, C code generation, C compiler) in a fresh process with an empty library cache."""
    with tempfile.TemporaryDirectory(prefix="cableswing-cc-") as tmp:
        r = run_child(
            "n_scaling",
            "prepare",
            {"n": n, "basis": basis, "root": str(root) if root else None},
            {"CABLESWING_CACHE": tmp},
        )
    size = re.search(r"\((\d+) kB of C\)", r.pop("stderr", ""))
    r["c_source_kB"] = int(size.group(1)) if size else None
    return r


def run(args) -> dict:
    ns = args.ns or ([2, 4] if args.quick else [2, 4, 8, 12, 16, 24])
    t_end = 2.0 if args.quick else 20.0
    rows = []
    for basis in ("paper", "enriched"):
        for n in ns:
            model, root, gen_s = cached_model(n, basis)
            fresh = first_compile(n, basis, root) if args.compile else {}
            tic = time.perf_counter()
            reduced.reduced_functions(model)
            prep = time.perf_counter() - tic
            repeat = 2 if args.repeat > 1 else 1
            fast = run_fast(model, swing(n, basis, 1e-4, t_end), repeat)
            blas1 = {}
            if args.blas_variant:
                blas1 = run_child(
                    "n_scaling",
                    "fast",
                    {"n": n, "basis": basis, "t_end": t_end, "repeat": repeat, "root": str(root) if root else None},
                    BLAS1,
                )
            nr = len(reduced.independent(model))
            rows.append(
                {
                    "n": n,
                    "basis": basis,
                    "states": 2 * nr + reduced.n_integrals(model.m),
                    "wall_s": fast["wall_s"],
                    "steps": fast["steps"],
                    "integration_s": fast["integration_s"],
                    "us_per_step": 1e6 * fast["integration_s"] / fast["steps"],
                    "wall_blas1_s": blas1.get("wall_s"),
                    "steps_blas1": blas1.get("steps"),
                    "prepare_s": prep,
                    "first_prepare_s": fresh.get("prepare_s"),
                    "c_source_kB": fresh.get("c_source_kB"),
                    "generated_s": gen_s,
                }
            )
            say(
                f"  [case 2] n={n:2d} {basis:8}: {fmt_s(fast['wall_s'])} s, {fast['steps']} steps, prepare {prep:.1f} s"
                + (f", {fmt_s(blas1['wall_s'])} s with 1 BLAS thread" if blas1 else "")
                + (f", first time {fresh['prepare_s']:.1f} s" if fresh else "")
            )
    slopes = {}
    for basis in ("paper", "enriched"):
        r = [x for x in rows if x["basis"] == basis and x["n"] >= 4] or [x for x in rows if x["basis"] == basis]
        if len(r) >= 2:
            n = [x["n"] for x in r]
            slopes[basis] = {k: loglog_slope(n, [x[k] for x in r]) for k in ("wall_s", "steps", "us_per_step")}
            if all(x["wall_blas1_s"] for x in r):
                slopes[basis]["wall_blas1_s"] = loglog_slope(n, [x["wall_blas1_s"] for x in r])
    return {"t_end": t_end, "eta": 1e-4, "rows": rows, "loglog_slopes_n>=4": slopes}


def report(res: dict) -> None:
    say(f"\n== case 2: scaling with n (paper-swing, eta = {res['eta']:g} s, rtol 1e-6, t_end = {res['t_end']:g} s) ==")
    say(
        f"{'basis':9} {'n':>3} {'states':>6} {'wall [s]':>9} {'steps':>7} {'us/step':>8} {'1 BLAS thread':>14} "
        f"{'prepare [s]':>12} {'first time [s]':>15} {'C [kB]':>7}"
    )
    for r in res["rows"]:
        first = "-" if r["first_prepare_s"] is None else f"{r['first_prepare_s']:.1f}"
        note = f"  (model generated now in {r['generated_s']:.0f} s)" if r["generated_s"] else ""
        b1 = "-" if r["wall_blas1_s"] is None else fmt_s(r["wall_blas1_s"])
        say(
            f"{r['basis']:9} {r['n']:>3} {r['states']:>6} {fmt_s(r['wall_s']):>9} {r['steps']:>7} "
            f"{r['us_per_step']:>8.1f} {b1:>14} {r['prepare_s']:>12.2f} {first:>15} {r['c_source_kB'] or '-':>7}{note}"
        )
    say(
        "  prepare: building the reduced functions and loading the cached C library, as every new process does;"
        " first time: the same with an empty library cache (C generated and compiled), in a fresh process;"
        " 1 BLAS thread: wall [s] of the same run in a fresh process with OPENBLAS_NUM_THREADS=1"
    )
    for basis, s in res["loglog_slopes_n>=4"].items():
        b1 = f"; with 1 BLAS thread ~ n^{s['wall_blas1_s']:.2f}" if "wall_blas1_s" in s else ""
        say(
            f"  {basis}: cost ~ n^{s['wall_s']:.2f} (steps ~ n^{s['steps']:.2f}, "
            f"time per step ~ n^{s['us_per_step']:.2f})" + b1
        )


#: the case's fresh processes: ``n_scaling.py --child TASK JSON``
CHILDREN = {"prepare": child_prepare, "fast": child_fast}

if __name__ == "__main__":
    sys.exit(case_main(sys.modules[__name__]))
