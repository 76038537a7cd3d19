#!/usr/bin/env python3
"""Case 5 of ``make bench``: peak memory (max RSS) of one simulation and of a batch on 2 workers.

One simulation in a fresh process (and that process after its imports), and the batch of case 4 on 2 workers
(taken from case 4 when it ran before, in one ``bench.py`` run; else a batch of 8): the parent's peak, each
child process's and the largest sum of them all, sampled every 0.2 s. Peak RSS is VmHWM from /proc.

    .venv/bin/python benchmarks/peak_memory.py [--quick]
    make bench ARGS="--cases 4,5"                 # the same, with case 4's batch
"""

from __future__ import annotations

import sys

from bench_common import case_main, peak_rss_mb, run_child, say, swing

from cableswing.core import pipeline


def add_arguments(ap) -> None:
    """No options of its own."""


def child_single(a: dict) -> dict:
    rss_imports = peak_rss_mb()
    ds = pipeline.simulate(swing(10, "paper", 1e-4, a["t_end"]))
    return {
        "rss_after_imports_mb": rss_imports,
        "rss_mb": peak_rss_mb(),
        "solve_wall_s": float(ds.attrs["solve_wall_s"]),
    }


def run(args, batch: dict | None = None) -> dict:
    t_end = 2.0 if args.quick else 20.0
    single = run_child("peak_memory", "single", {"t_end": t_end})
    single.pop("stderr")
    out = {"t_end": t_end, "single": single}
    if batch is None:
        batch = run_child("batch_throughput", "batch", {"runs": 8, "t_end": t_end, "seed": 6, "workers": 2})
    else:
        batch = next(r for r in batch["rows"] if r["workers"] == 2 and r["env"] == "default")
    out["batch"] = {k: batch[k] for k in ("runs", "workers", "rss_self_mb", "rss_workers_mb", "rss_total_sampled_mb")}
    return out


def report(res: dict) -> None:
    s, b = res["single"], res["batch"]
    say(f"\n== case 5: peak memory (max RSS; t_end = {res['t_end']:g} s) ==")
    say(
        f"  one simulation (fresh process): {s['rss_mb']:.0f} MB ({s['rss_after_imports_mb']:.0f} MB after the imports)"
    )
    workers = ", ".join(f"{x:.0f}" for x in b["rss_workers_mb"])
    say(
        f"  batch of {b['runs']} on {b['workers']} workers: parent {b['rss_self_mb']:.0f} MB, child processes "
        f"{workers} MB (peaks); together {b['rss_total_sampled_mb']:.0f} MB at most (sampled every 0.2 s)"
    )
    say("  (peak RSS = VmHWM from /proc; getrusage's ru_maxrss would include the parent's size at fork)")


#: the case's fresh processes: ``peak_memory.py --child TASK JSON``
CHILDREN = {"single": child_single}


if __name__ == "__main__":
    sys.exit(case_main(sys.modules[__name__]))
