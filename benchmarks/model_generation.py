#!/usr/bin/env python3
"""Case 3 of ``make bench``: model generation (the SymPy stage) for n = 4, 10, 16.

Paper basis, linear constraints, the paper's rig, ``--jobs 1``, into a temporary folder: the time the
generator prints for the model, and the whole command's.

    .venv/bin/python benchmarks/model_generation.py [--quick]      # --quick: n = 4 only
    make bench ARGS="--cases 3"                   # the same, within the benchmark suite
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

from bench_common import case_main, generate_models, say

#: the case's fresh processes (none)
CHILDREN: dict = {}


def add_arguments(ap) -> None:
    """No options of its own."""


def run(args) -> dict:
    rows = []
    for n in [4] if args.quick else [4, 10, 16]:
        with tempfile.TemporaryDirectory(prefix="cableswing-gen-") as tmp:
            gen = generate_models([n], ["paper"], Path(tmp))
        model_s = next(iter(gen["models_s"].values()), float("nan"))
        rows.append({"n": n, "model_s": model_s, "process_s": gen["process_s"]})
        say(f"  [case 3] n={n}: {model_s:.2f} s ({gen['process_s']:.2f} s with the interpreter and imports)")
    return {"rows": rows}


def report(res: dict) -> None:
    say("\n== case 3: model generation (SymPy stage; paper basis, linear, 4 cables x 3 sheaves, --jobs 1) ==")
    say(f"{'n':>3} {'model [s]':>10} {'whole command [s]':>18}")
    for r in res["rows"]:
        say(f"{r['n']:>3} {r['model_s']:>10.2f} {r['process_s']:>18.2f}")


if __name__ == "__main__":
    sys.exit(case_main(sys.modules[__name__]))
