"""Command line of the model stage: derive models and write them into generated/.

``python -m cableswing.modeling.generate`` (what ``make model`` runs) writes
the default set: the paper's rig (4 cables, 3 sheaves each) for n = 1..12
with both bases and both constraint variants, and the two-rope hoist
(2 cables, 1 sheave each) for the same n, and the paper rig's enriched linear
models at n = 16 and 24, the converged reference's upper rungs. Any other set
on request, e.g.::

    python -m cableswing.modeling.generate --n 10 --basis paper --constraint exact --sheaves 1,2,3
"""

from __future__ import annotations

import argparse
import itertools
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from .emit import DEFAULT_OUT, write_model
from .rig import ModelSpec, Rig

PAPER_RIG = (3, 3, 3, 3)
HOIST_RIG = (1, 1)
DEFAULT_N = tuple(range(1, 13))
#: the converged reference's upper rungs (runtime's analysis/converged.py): on a 400 m rope the joint tensions
#: still move 3.8 N from n = 16 to 24, where the paper rig's stop moving by n = 8; 22 s and 47 s to derive
#: (n = 32 takes 684 s, and is left to `--n 32 --out DIR`)
LADDER_N = (16, 24)


def default_specs() -> list[ModelSpec]:
    combos = itertools.product((PAPER_RIG, HOIST_RIG), ("paper", "enriched"), ("linear", "exact"), DEFAULT_N)
    specs = [ModelSpec(n=n, basis=b, constraint=c, sheaves=s) for s, b, c, n in combos]
    return specs + [ModelSpec(n=n, basis="enriched", constraint="linear", sheaves=PAPER_RIG) for n in LADDER_N]


def _int_list(text: str) -> list[int]:
    out = []
    for part in text.split(","):
        lo, _, hi = part.partition("-")
        out += list(range(int(lo), int(hi) + 1)) if hi else [int(lo)]
    return out


def _build(spec: ModelSpec, out: Path) -> tuple[str, float]:
    t0 = time.perf_counter()
    write_model(Rig(spec), out)
    return spec.name, time.perf_counter() - t0


def parse_args(argv=None) -> argparse.Namespace:
    ap = argparse.ArgumentParser(
        prog="python -m cableswing.modeling.generate",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    ap.add_argument("--n", type=_int_list, help="modes per cable: list and ranges, e.g. 1-12 or 4,10")
    ap.add_argument("--basis", default=None, help="paper, enriched or both (comma-separated)")
    ap.add_argument("--constraint", default=None, help="linear, exact or both (comma-separated)")
    ap.add_argument(
        "--sheaves",
        type=_int_list,
        default=None,
        help="sheaves on each cable, e.g. 3,3,3,3 (the paper's rig) or 1,1 (two-rope hoist)",
    )
    ap.add_argument("--out", type=Path, default=DEFAULT_OUT, help=f"output folder (default {DEFAULT_OUT})")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1, help="parallel processes")
    return ap.parse_args(argv)


def requested_specs(args: argparse.Namespace) -> list[ModelSpec]:
    if args.n is None and args.basis is None and args.constraint is None and args.sheaves is None:
        return default_specs()
    ns = args.n or [10]
    bases = (args.basis or "paper").split(",")
    variants = (args.constraint or "linear").split(",")
    sheaves = tuple(args.sheaves or PAPER_RIG)
    return [
        ModelSpec(n=n, basis=b, constraint=c, sheaves=sheaves) for b, c, n in itertools.product(bases, variants, ns)
    ]


def main(argv=None) -> int:
    # SymPy's and Python's hashing must not vary from run to run, or the files would
    if os.environ.get("PYTHONHASHSEED") != "0":
        env = dict(os.environ, PYTHONHASHSEED="0")
        os.execve(sys.executable, [sys.executable, "-m", "cableswing.modeling.generate", *sys.argv[1:]], env)
    args = parse_args(argv)
    try:
        specs = requested_specs(args)
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    t0 = time.perf_counter()
    print(f"generating {len(specs)} model(s) into {args.out} with {args.jobs} process(es)", flush=True)
    with ProcessPoolExecutor(max_workers=max(1, args.jobs)) as pool:
        futures = [pool.submit(_build, s, args.out) for s in specs]
        for k, fut in enumerate(futures, start=1):
            name, dt = fut.result()
            print(f"[{k:3d}/{len(specs)}] {name:32s} {dt:6.2f} s", flush=True)
    print(f"done in {time.perf_counter() - t0:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
