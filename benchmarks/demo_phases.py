#!/usr/bin/env python3
"""``make demo``'s command timed by its phases, in one process, from an empty compile cache.

Runs ``cableswing simulate --case paper-swing --compare-converged`` as ``make demo`` does (the CLI's own
``main``), in a fresh process with ``CABLESWING_CACHE`` set to an empty folder, and records when each phase
started and ended (wall clock from the process's start): the imports, the resolved problem (model, statics,
modes), the start state, the Radau library's C compiled (the model's object file and the link), the integration
(the C calls), the result Dataset, the shipped converged reference (read in a thread beside the run), the NetCDF files,
and the result files with the plots (drawn by worker processes while the NetCDF files are written). Phases that
run beside each other (the compile in the background) show as overlapping intervals.

    .venv/bin/python benchmarks/demo_phases.py                 # -> benchmarks/demo_phases.json
    .venv/bin/python benchmarks/demo_phases.py --repeat 3      # the fastest of three fresh processes
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

T0 = time.perf_counter()  # before the imports: bench_common imports cableswing, so only the parent imports it
HERE = Path(__file__).resolve().parent


def child(out: str) -> None:
    """In the fresh process: wrap the phases, run the demo's command, print the intervals as JSON."""
    import cableswing.cli as cli  # the imports phase: what the CLI loads before any work
    import cableswing.cli_prefetch as cli_prefetch
    import cableswing.simulation as simulation
    from cableswing.core import pipeline, radau

    intervals = {"imports": [[0.0, time.perf_counter() - T0]]}
    depth: dict[str, int] = {}

    def timed(label, fn):
        def wrapper(*a, **k):
            depth[label] = depth.get(label, 0) + 1
            tic = time.perf_counter() - T0
            try:
                return fn(*a, **k)
            finally:
                depth[label] -= 1
                if depth[label] == 0:  # a call inside another of the same phase keeps the outer interval
                    intervals.setdefault(label, []).append([tic, time.perf_counter() - T0])

        return wrapper

    # (label, the objects whose attribute is the phase's function (where it is defined and where it is imported
    # by name), the attribute)
    phases = (
        ("problem (model, statics, modes)", (simulation,), "resolve"),
        ("start state", (pipeline,), "start"),
        ("compile: model objects", (radau,), "model_object"),
        ("compile: link", (radau,), "compile_integrator"),
        ("integration (C)", (radau,), "_solve"),
        ("result Dataset", (pipeline,), "dataset"),
        ("converged reference: read beside the run", (cli_prefetch,), "measured_reference"),
        ("converged reference: after the run", (simulation.Simulation,), "converged"),
        ("NetCDF files", (simulation,), "write_netcdf"),
        ("result files and plots (NetCDF beside the figure workers)", (simulation.Result,), "write"),
    )
    for label, owners, name in phases:
        for owner in owners:
            setattr(owner, name, timed(label, getattr(owner, name)))
    rc = cli.main(["simulate", "--case", "paper-swing", "--compare-converged", "--out", out])
    print("PHASES " + json.dumps({"rc": rc, "total_s": time.perf_counter() - T0, "intervals": intervals}))


def run_once() -> dict:
    with tempfile.TemporaryDirectory(prefix="demo-phases-") as tmp:
        env = {**os.environ, "CABLESWING_CACHE": str(Path(tmp) / "cache")}
        tic = time.perf_counter()
        res = subprocess.run(
            [sys.executable, __file__, "--child", str(Path(tmp) / "out")], env=env, capture_output=True, text=True
        )
        wall = time.perf_counter() - tic
    lines = [ln for ln in res.stdout.splitlines() if ln.startswith("PHASES ")]
    if res.returncode or not lines:
        raise SystemExit(f"the demo's command failed ({res.returncode}):\n{res.stdout[-2000:]}\n{res.stderr[-2000:]}")
    data = json.loads(lines[0][len("PHASES ") :])
    data["process_wall_s"] = wall
    data["summary"] = [ln for ln in res.stdout.splitlines() if not ln.startswith("PHASES ")]
    return data


def report(data: dict) -> None:
    print(f"process wall {data['process_wall_s']:.1f} s (in-process total {data['total_s']:.1f} s)")
    for label, spans in data["intervals"].items():
        total = sum(b - a for a, b in spans)
        print(f"  {label:58s} {total:6.2f} s   from {spans[0][0]:6.2f} to {spans[-1][1]:6.2f} s")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=1, help="fresh processes; the fastest is kept")
    ap.add_argument("--json", type=Path, default=HERE / "demo_phases.json")
    ap.add_argument("--child", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        return child(args.child)
    from bench_common import write_record

    load = os.getloadavg()
    runs = [run_once() for _ in range(max(1, args.repeat))]
    for r in runs:
        report(r)
    best = min(runs, key=lambda r: r["process_wall_s"])
    write_record(args.json, {"fastest": best, "walls_s": [r["process_wall_s"] for r in runs]}, load)
    print(f"wrote {args.json}")


if __name__ == "__main__":
    main()
