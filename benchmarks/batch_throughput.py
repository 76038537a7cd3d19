#!/usr/bin/env python3
"""Case 4 of ``make bench``: throughput of a batch of parameter sets on 1 and 2 worker processes.

256 parameter sets (E, m_c and L uniform within +-10 % of paper-swing, eta = 1e-4 s, n = 10, seed 6; output
peak_tension) through the study machinery (``study.SimulationEvaluator``), each batch in a fresh process: runs
per second and parallel efficiency (rate_2 / rate_1) / 2, and the 2 workers again with OPENBLAS_NUM_THREADS=1.

    .venv/bin/python benchmarks/batch_throughput.py [--quick] [--batch 64] [--no-blas-variant]
    make bench ARGS="--cases 4"                   # the same, within the benchmark suite
"""

from __future__ import annotations

import os
import sys
import time

import numpy as np
from bench_common import BLAS1, ChildMemory, add_shared, case_main, fmt_s, peak_rss_mb, run_child, say, swing


def add_arguments(ap) -> None:
    ap.add_argument("--batch", type=int, default=256, help="parameter sets in case 4")
    add_shared(ap, "blas_variant")


def child_batch(a: dict) -> dict:
    """A batch of runs through the study machinery (study.SimulationEvaluator and its process pool)."""
    from cableswing.analysis import global_sensitivity as study
    from cableswing.analysis.outputs import expand_outputs
    from cableswing.config.ranges import parse_ranges

    sc = swing(10, "paper", 1e-4, a["t_end"])
    params = tuple(parse_ranges({k: {"relative": 0.1} for k in ("E", "m_c", "L")}, sc))
    rng = np.random.default_rng(a["seed"])
    X = np.array([[rng.uniform(q.low, q.high) for q in params] for _ in range(a["runs"])])
    evaluate = study.SimulationEvaluator(sc, params, tuple(expand_outputs(["peak_tension"], sc.model.m, sc.t_end)))
    rows = np.arange(a["runs"])
    tic = time.perf_counter()
    with ChildMemory() as mem:
        batches = study.evaluate_rows(evaluate, X, rows, a["workers"], None)
        done = [r for batch in batches for r in batch]
    wall = time.perf_counter() - tic
    walls = [r[4] for r in done]
    return {
        "workers": a["workers"],
        "runs": len(done),
        "failed": sum(r[2] != study.OK for r in done),
        "wall_s": wall,
        "runs_per_s": len(done) / wall,
        "run_wall_median_s": float(np.median(walls)),
        "rss_self_mb": peak_rss_mb(),
        "rss_workers_mb": sorted(mem.peaks.values(), reverse=True),
        "rss_total_sampled_mb": mem.total,
        "loadavg_end": os.getloadavg(),
    }


def run(args) -> dict:
    a = {"runs": 16 if args.quick else args.batch, "t_end": 2.0 if args.quick else 20.0, "seed": 6}
    rows = []
    for workers, env in ((1, {}), (2, {}), (2, BLAS1)):
        if env and not args.blas_variant:
            continue
        say(f"  [case 4] {a['runs']} runs, {workers} worker(s){' with OPENBLAS_NUM_THREADS=1' if env else ''} ...")
        r = run_child("batch_throughput", "batch", {**a, "workers": workers}, env)
        r.pop("stderr")
        r["env"] = " ".join(f"{k}={v}" for k, v in env.items()) or "default"
        rows.append(r)
        say(f"    {r['runs_per_s']:.3f} runs/s ({r['failed']} failed), median run {r['run_wall_median_s']:.3f} s")
    rate1 = rows[0]["runs_per_s"]
    for r in rows:
        r["efficiency"] = r["runs_per_s"] / rate1 / r["workers"]
    default2 = next(r for r in rows if r["workers"] == 2 and r["env"] == "default")
    return {**a, "rows": rows, "parallel_efficiency": default2["efficiency"]}


def report(res: dict) -> None:
    say(
        f"\n== case 4: batch of {res['runs']} parameter sets (E, m_c, L uniform +-10 %, seed {res['seed']}; "
        f"paper-swing n=10 eta=1e-4, t_end = {res['t_end']:g} s; study.SimulationEvaluator) =="
    )
    say(f"{'workers':>7} {'environment':40} {'wall [s]':>9} {'runs/s':>8} {'median run [s]':>15} {'efficiency':>11}")
    for r in res["rows"]:
        say(
            f"{r['workers']:>7} {r['env']:40} {fmt_s(r['wall_s']):>9} {r['runs_per_s']:>8.3f} "
            f"{r['run_wall_median_s']:>15.3f} {100 * r['efficiency']:>10.0f}%"
        )
    say(
        "  efficiency = (rate_w / rate_1) / w, against the 1-worker run in the default environment; "
        "1 worker runs in the process itself, 2 in a spawned pool (startup included)"
    )


#: the case's fresh processes: ``batch_throughput.py --child TASK JSON`` (case 5 runs "batch" too)
CHILDREN = {"batch": child_batch}


if __name__ == "__main__":
    sys.exit(case_main(sys.modules[__name__]))
