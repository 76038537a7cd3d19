#!/usr/bin/env python3
"""Sobol' study of the condensed model: wall time on 2 workers, the one-run path beside it, indices vs the full model.

The study: paper-swing, eta = 1e-4 s, the shipped ranges (8 parameters, +-10 %), SALib's Saltelli sampling
without second-order indices, N (D + 2) runs: N = 128 gives 1280 (``--quick``: N = 8, 80 runs).

1. The condensed study (``reduction = "condensed"``, the enriched basis at n = 1 unless told otherwise) on
   ``workers`` processes: wall time of the whole study, pool start included.
2. Its baseline in the same process: per-run time of the one-run path (``simulate`` and the full result
   Dataset, as before the runner was reused) and of the reused runner, serially, on the same rows, with
   the time of each phase.
3. The full model (enriched basis, n = 8, ``integrator = "radau"``): its study is read from ``--reference``
   (a study.nc of the same samples) or run here with checkpoints into that folder (resumable: about 10 min
   for the 1280 runs on 2 workers); first-order and total indices side by side, with whether
   they agree within their confidence intervals (|difference| <= conf_a + conf_b, SALib's 95 % bootstrap
   half-widths).

    .venv/bin/python benchmarks/study_bench.py --quick
    .venv/bin/python benchmarks/study_bench.py --reference results/study-full-radau

``sobol_condensed(quick)`` returns everything as a dict, for benchmarks/targets.py (case 6 of ``make bench``).
"""

from __future__ import annotations

import argparse
import json
import time
from collections import defaultdict
from pathlib import Path

import numpy as np
import xarray as xr

from cableswing import load_case, load_model
from cableswing.analysis import global_sensitivity as gs
from cableswing.analysis.outputs import evaluate_outputs
from cableswing.config.ranges import apply_sample
from cableswing.core import condensed_runs, pipeline
from cableswing.core.resolve import resolve

OUTPUTS = ("peak_tension", "tension_range", "peak_roll", "rms_u_end")
RANGES = "paper-swing"


def swing(**changes):
    return load_case("paper-swing").replace(eta=1e-4, **changes)


def condensed_case(basis: str = "enriched", n: int = 1):
    return swing(reduction="condensed", basis=basis, n=n)


def full_case():
    """The full model the indices are compared with: the enriched basis at n = 8 on Radau, 1.8 N from the converged
    model (benchmarks/targets.py) and 596 s for the 1280 runs here; the paper basis at n = 10 took 4397 s and
    is 1 % too stiff: E's total index on peak_roll comes out 1.3e-4 on it, 2.9e-4 on enriched n = 8 and on the
    condensed model."""
    return swing(basis="enriched", n=8, integrator="radau")


def model_label(ds: xr.Dataset) -> str:
    """ "full, enriched n = 8, radau": the model a study ran, from its own definition."""
    sc = json.loads(ds.attrs["definition"])["subject"]["scenario"]
    m, kind = sc["model"], "condensed" if sc["model"]["reduction"] == "condensed" else "full"
    return f"{kind}, {m['basis']} n = {m['n']}, {sc['solver']['integrator']}"


def timed(table: dict, key: str, fn, *args):
    t0 = time.perf_counter()
    out = fn(*args)
    table[key] += time.perf_counter() - t0
    return out


def one_run_phases(ev, model, x, t: dict) -> np.ndarray:
    """The one-run path (pipeline.simulate, phase by phase), timed."""
    sc = timed(t, "apply_sample (scenario checks)", apply_sample, ev.scenario, ev.parameters, x)
    s = timed(t, "resolve (p, actuation, statics)", resolve, sc, model)
    st, qd0 = timed(t, "start velocities", pipeline.start, s)
    tr = timed(t, "run: build + integrate + recover", pipeline.run, s, st, qd0)
    t["  of which integration (CVODES)"] += tr.wall_s
    ds = timed(t, "result Dataset (derived maps)", pipeline.dataset, s, st, tr)
    return timed(t, "outputs", evaluate_outputs, ds, ev.outputs)


def reused_phases(ev, runner, x, t: dict) -> np.ndarray:
    """The reused runner, timed; its integration time is the solver's own clock."""
    sc = timed(t, "apply_sample (scenario checks)", apply_sample, ev.scenario, ev.parameters, x)
    ds = timed(t, "run: statics + integrate + recover", runner.run, sc)
    t["  of which integration (CVODES)"] += ds.attrs["solve_wall_s"]
    return timed(t, "outputs", evaluate_outputs, ds, ev.outputs)


def breakdown(sc, rows: int) -> dict:
    """ms per run of each phase, one-run path and reused runner, on the same rows, interleaved."""
    d, ev = gs.scenario_study(sc, "sobol", RANGES, 128, OUTPUTS)
    X = d.sample()[: rows + 1]
    model = load_model(**sc.model_spec())
    runner = condensed_runs.CondensedRuns(model, sc)
    before, after = defaultdict(float), defaultdict(float)
    one_run_phases(ev, model, X[0], defaultdict(float))  # loads and compiles, not timed
    reused_phases(ev, runner, X[0], defaultdict(float))
    same = True
    cpu = {"one_run": 0.0, "reused": 0.0}
    for x in X[1:]:
        c0 = time.process_time()
        y0 = one_run_phases(ev, model, x, before)
        c1 = time.process_time()
        y1 = reused_phases(ev, runner, x, after)
        cpu["one_run"] += c1 - c0
        cpu["reused"] += time.process_time() - c1
        same &= bool(np.array_equal(y0, y1))
    per = {k: {name: 1e3 * v / rows for name, v in t.items()} for k, t in (("one_run", before), ("reused", after))}
    for k in per:
        per[k]["total"] = sum(v for name, v in per[k].items() if not name.startswith(" "))
        per[k]["total CPU (this process)"] = 1e3 * cpu[k] / rows
    per["speedup"] = per["one_run"]["total"] / per["reused"]["total"]
    per["rows"], per["bit_identical"] = rows, same
    return per


def run_study(sc, samples: int, workers: int, out: Path | None = None) -> tuple[xr.Dataset, float]:
    d, ev = gs.scenario_study(sc, "sobol", RANGES, samples, OUTPUTS)
    t0 = time.perf_counter()
    ds = gs.run_definition(d, ev, workers=workers, out=out, progress=False, resume=out is not None)
    return ds, time.perf_counter() - t0


def reference_study(folder: Path, ds: xr.Dataset, samples: int, workers: int) -> tuple[xr.Dataset, float]:
    """The full model's study: a finished study.nc in ``folder`` is read (its X must be ``ds``'s), else run there.

    Read rather than resumed, because the full study takes an hour or more here (4397 s with Radau, load 7 to
    14) and a study file written by an earlier version of the runner is refused on resume as a different study.
    """
    done = folder / "study.nc"
    if done.exists():
        full = xr.load_dataset(done)
        if full.sizes["run"] == ds.sizes["run"] and np.array_equal(full.X.values, ds.X.values):
            return full, float(full.attrs.get("wall_s", float("nan")))
        raise ValueError(f"{done}: not the same samples as the condensed study; move it away to rerun it")
    return run_study(full_case(), samples, workers, folder)


def compare(a: xr.Dataset, b: xr.Dataset) -> list[dict]:
    """S1 and ST of two studies of the same samples, per output and parameter, and whether they agree."""
    rows = []
    for out in a.output.values:
        for par in a.parameter.values:
            row = {"output": str(out), "parameter": str(par)}
            for name in ("S1", "ST"):
                va, vb = (float(ds[name].sel(output=out, parameter=par)) for ds in (a, b))
                wa, wb = (float(ds[f"{name}_conf"].sel(output=out, parameter=par)) for ds in (a, b))
                row[name] = [va, wa, vb, wb, abs(va - vb) <= wa + wb]
            rows.append(row)
    return rows


def sobol_condensed(quick: bool, reference: str | Path | None = None, workers: int = 2, basis="enriched", n=1):
    """The study benchmark's numbers (see the module docstring) as a dict."""
    samples = 8 if quick else 128
    sc = condensed_case(basis, n)
    res = {"samples": samples, "workers": workers, "model": f"condensed, {basis} n = {n}", "outputs": OUTPUTS}
    res["breakdown_ms"] = breakdown(sc, 3 if quick else 20)
    ds, wall = run_study(sc, samples, workers)
    res.update(runs=int(ds.sizes["run"]), wall_s=wall, failed=int((ds.status.values == gs.FAILED).sum()))
    res["one_run_path_estimate_s"] = wall * res["breakdown_ms"]["speedup"]
    ref_dir = Path(reference) if reference else Path(f"results/study-full-enriched8-radau-N{samples}")
    full, full_wall = reference_study(ref_dir, ds, samples, workers)
    res["full"] = {"model": model_label(full), "wall_s": full_wall, "folder": str(ref_dir)}
    res["indices"] = compare(ds, full) if "S1" in full and "S1" in ds else []
    res["agree"] = sum(r["S1"][4] and r["ST"][4] for r in res["indices"])
    return res


def print_result(res: dict) -> None:
    b = res["breakdown_ms"]
    print(f"per run, serial, {b['rows']} rows, wall ms unless marked (Y bit-identical: {b['bit_identical']}):")
    for k in ("one_run", "reused"):
        print(f"  {k}:")
        for name, v in b[k].items():
            print(f"    {name:38s} {v:9.1f}")
    print(f"  speed-up per run {b['speedup']:.2f}x")
    print(
        f"study: {res['runs']} runs ({res['samples']} x (8 + 2)), {res['model']}, {res['workers']} workers: "
        f"{res['wall_s']:.1f} s wall, {res['failed']} failed (one-run path: ~{res['one_run_path_estimate_s']:.0f} s)"
    )
    print(f"reference: {res['full']['model']}, {res['full']['wall_s']:.0f} s here ({res['full']['folder']})")
    heads = ("S1 condensed", "S1 full", " ST condensed", "ST full")
    print(f"{'output':15s} {'parameter':13s} " + " ".join(f"{h:>19s}" for h in heads))
    for r in res["indices"]:
        s1, st = r["S1"], r["ST"]
        cell = lambda v, c: f"{v:8.4f} +- {c:6.4f}"  # noqa: E731
        mark = lambda ok: " " if ok else "*"  # noqa: E731
        print(
            f"{r['output']:15s} {r['parameter']:13s} {cell(s1[0], s1[1])} {cell(s1[2], s1[3])}{mark(s1[4])} "
            f"{cell(st[0], st[1])} {cell(st[2], st[3])}{mark(st[4])}"
        )
    print(f"{res['agree']} of {len(res['indices'])} (output, parameter) pairs agree in S1 and ST (* : do not)")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="N = 8 (80 runs) and a short breakdown")
    ap.add_argument("--reference", help="folder of the full model's study (run there, resumably, if missing)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--basis", default="enriched")
    ap.add_argument("--n", type=int, default=1)
    ap.add_argument("--json", help="also write the result here")
    a = ap.parse_args()
    res = sobol_condensed(a.quick, a.reference, a.workers, a.basis, a.n)
    print_result(res)
    if a.json:
        Path(a.json).write_text(json.dumps(res, indent=1, default=str))


if __name__ == "__main__":
    main()
