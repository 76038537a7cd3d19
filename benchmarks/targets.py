#!/usr/bin/env python3
"""Case 6 of ``make bench``, the targets table: each target run beside its baselines, in one process.

Every error is the largest tension difference over the whole history and the cables, max |T - T_ref|, from the
**converged model**, measured (``cableswing.analysis.converged``: the enriched basis refined in n and rtol until
the tensions move less than 1 N; ``reference_runs``); the rows that are about the integrator alone are also held
to their own model's tight run (the same model, CVODES at rtol 1e-10, atol 1e-13). Beside each row: "today", the
run the target improves on (the runtime's default for that scenario: paper n = 10 on CVODES for the condensed
rows, CVODES on the same model for the Radau rows), and scipy's Radau (exact Jacobian) and RK45 on the same
equations (``scipy_baselines``, case 1's; the condensed model's equations for its rows). The Sobol' row and the
gradient row come from ``benchmarks/study_bench.py`` and ``benchmarks/sensitivity_check.py``.

    .venv/bin/python benchmarks/targets.py [--quick] [--budget 300]
    make bench ARGS="--cases 6"                   # the same, within the benchmark suite

Each run writes the rows' numbers to benchmarks/targets.json (results/targets-quick.json with ``--quick``), with
the command and the machine that produced them.
"""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass

from bench_common import add_shared, case_main, fmt_s, run_fast, say
from reference_runs import CONDENSED_MODEL, Runs, model_of, scenario, shared_runs
from scipy_baselines import LABELS, CondensedNumpyODE, run_baseline

#: the scipy solvers each row is compared with (scipy_baselines.BASELINES)
SCIPY = ("radau-exact", "rk45")
#: the case's fresh processes (none)
CHILDREN: dict = {}


@dataclass(frozen=True)
class Row:
    """One target: the changes to paper-swing, the limits, what the error is against, and today's run."""

    key: str
    label: str
    changes: dict
    wall_s: float  # integration time, at most
    error_N: float  # at most
    against: str  # "converged" or "own" (the same model's tight run)
    today: dict  # changes to paper-swing for the run the target improves on


#: the condensed rows at rtol 2e-7, where the default rtol 1e-6 gives several times the error for about the
#: same integration time: the condensed CVODES points of benchmarks/time_to_accuracy.png, left panel
#: (`.venv/bin/python benchmarks/time_to_accuracy.py` writes them to time_to_accuracy.json beside it)
CONDENSED = {**CONDENSED_MODEL, "rtol": 2e-7}
#: the same rows on the Radau IIA at the default rtol 1e-6, which reaches CVODES's error there in about half
#: its time (the condensed points of benchmarks/time_to_accuracy.png, both integrators in one process)
CONDENSED_RADAU = {**CONDENSED_MODEL, "integrator": "radau"}
ROWS = (
    Row("condensed-radau-eta1e-4", "paper-swing, eta=1e-4, condensed, Radau", {"eta": 1e-4, **CONDENSED_RADAU},
        0.010, 2.0, "converged", {"eta": 1e-4}),
    Row("condensed-radau-eta0", "paper-swing, undamped, condensed, Radau", {"eta": 0.0, **CONDENSED_RADAU},
        0.010, 4.0, "converged", {"eta": 0.0}),
    Row("condensed-eta1e-4", "paper-swing, eta=1e-4, condensed", {"eta": 1e-4, **CONDENSED}, 0.010, 2.0,
        "converged", {"eta": 1e-4}),
    Row("condensed-eta0", "paper-swing, undamped, condensed", {"eta": 0.0, **CONDENSED}, 0.010, 4.0,
        "converged", {"eta": 0.0}),
    Row("radau-paper10-eta1e-4", "paper n=10, eta=1e-4, Radau", {"eta": 1e-4, "integrator": "radau"}, 0.25, 0.5,
        "own", {"eta": 1e-4}),
    Row("radau-paper10-eta0", "paper n=10, undamped, Radau", {"eta": 0.0, "integrator": "radau"}, 7.0, 1.0,
        "own", {"eta": 0.0}),
    Row("radau-enriched8-eta1e-4", "enriched n=8, eta=1e-4, Radau",
        {"eta": 1e-4, "basis": "enriched", "n": 8, "integrator": "radau"}, 0.3, 2.0,
        "converged", {"eta": 1e-4, "basis": "enriched", "n": 8}),
)  # fmt: skip


def summary(r: dict, errors: dict) -> dict:
    keep = ("wall_s", "integration_s", "stepping_s", "steps", "scheme", "status", "t_reached")
    return {**{k: r[k] for k in keep if k in r}, "error_N": errors}


def scipy_runs(runs: Runs, row: Row, budget: float) -> dict:
    """scipy's Radau (exact Jacobian) and RK45 on the row's equations and tolerances (scipy_baselines.run_baseline)."""
    sc = scenario(row.changes, runs.t_end)
    equations = CondensedNumpyODE if sc.model.reduction == "condensed" else None
    out = {}
    for name in SCIPY:
        say(f"  [case 6] {row.key}: {LABELS[name]} (budget {budget:g} s) ...")
        kw = {"equations": equations} if equations else {}
        b = run_baseline(model_of(sc), sc, name, budget, **kw)
        out[name] = summary(b, runs.errors(row.changes, b["tension"]))
        say(f"    {fmt_s(b['wall_s'])} s, {b['status']}, t = {b['t_reached']:.4g} s, {b['steps']} steps")
    return out


def measure_row(runs: Runs, row: Row, budget: float) -> dict:
    tic = time.perf_counter()
    r = runs.run(row.changes, row.key)
    today = runs.run(row.today, "today")
    res = {
        "row": row.key,
        "label": row.label,
        "changes": row.changes,
        "target": {"integration_s": row.wall_s, "error_N": row.error_N, "against": row.against},
        "run": summary(r, runs.errors(row.changes, r["tension"])),
        "today": {"changes": row.today, **summary(today, runs.errors(row.today, today["tension"]))},
        "scipy": scipy_runs(runs, row, budget),
    }
    run = res["run"]
    run["met"] = run["integration_s"] <= row.wall_s and run["error_N"][row.against] <= row.error_N
    res["wall_s"] = time.perf_counter() - tic
    say(
        f"  [case 6] {row.key}: integration {run['integration_s']:.4g} s, error {run['error_N'][row.against]:.3g} N "
        f"against {row.against}; today {res['today']['integration_s']:.4g} s"
    )
    return res


def external_rows(quick: bool) -> dict:
    """The Sobol' and gradient rows from their own benchmarks, or why they failed."""
    from sensitivity_check import gradient_cost
    from study_bench import sobol_condensed

    out = {}
    for key, fn, args in (
        ("Sobol' study, condensed", sobol_condensed, (quick,)),
        ("gradient, condensed", gradient_cost, ("condensed", quick)),
        ("gradient, full model", gradient_cost, ("none", quick)),
    ):
        name = f"{fn.__module__}.{fn.__name__}{args}"
        say(f"  [case 6] {name} ...")
        try:
            out[key] = {"available": True, **fn(*args)}
        except Exception as exc:  # another benchmark's failure: reported in its row, the table still printed
            out[key] = {"available": False, "reason": f"{name} failed: {exc!r}"}
    return out


def add_arguments(ap) -> None:
    add_shared(ap, "budget")


def run(args) -> dict:
    t_end = 2.0 if args.quick else 20.0
    budget = min(args.budget, 20.0 if args.quick else 300.0)
    runs = shared_runs(t_end, args.repeat)
    say(f"\n[case 6] targets: converged references (measured: n and rtol refined to 1 N), t_end {t_end:g} s ...")
    for eta in (1e-4, 0.0):
        tic = time.perf_counter()
        runs.converged(eta)
        say(f"  converged reference eta={eta:g}: {time.perf_counter() - tic:.1f} s")
    rows = [measure_row(runs, row, budget) for row in ROWS]
    for row, res in zip(ROWS, rows):
        if res["run"]["wall_s"] < 5.0:
            second_pass(runs, row, res)
    return {"t_end": t_end, "budget_s": budget, "rows": rows, "external": external_rows(args.quick)}


def second_pass(runs: Runs, row: Row, res: dict) -> None:
    """A row of runs under 5 s timed again (fastest of 15) after all the rows, both passes kept, the faster counted.

    This machine's speed drifts for minutes at a time (how far: each row's two passes, its ``passes_s`` in the
    benchmarks/targets.json a run writes), and the repeats of one pass all fall within one such spell; two passes
    twenty minutes apart do not. The row's own "today" baseline is timed again beside it, so
    that its speed-up stays a ratio of runs made together.
    """
    sc, today = scenario(row.changes, runs.t_end), scenario(row.today, runs.t_end)
    again, base = run_fast(model_of(sc), sc, 15, row.key), run_fast(model_of(today), today, 1, "today")
    run = res["run"]
    run["passes_s"] = [run["integration_s"], again["integration_s"]]
    res["today"]["passes_s"] = [res["today"]["integration_s"], base["integration_s"]]
    if again["integration_s"] < run["integration_s"]:
        run["integration_s"], res["today"]["integration_s"] = again["integration_s"], base["integration_s"]
    run["met"] = run["integration_s"] <= row.wall_s and run["error_N"][row.against] <= row.error_N
    say(
        f"  [case 6] {row.key}, second pass: integration {again['integration_s']:.4g} s "
        f"(first {run['passes_s'][0]:.4g} s); today {base['integration_s']:.4g} s"
    )


def _err(r: dict, against: str) -> str:
    return f"{r['error_N'][against]:.3g}"


def _speedup(base: dict, wall: float, base_wall: float) -> str:
    if base["status"] == "budget":
        return f"> {base_wall / wall:.3g}"
    return "failed" if base["status"] != "done" else f"{base_wall / wall:.3g}"


def report(res: dict) -> None:
    quick = " (quick: t_end shortened, not the targets' conditions)" if res["t_end"] < 20 else ""
    say(f"\n== case 6: the targets, t_end = {res['t_end']:g} s{quick} ==")
    say(
        "error: max |T - T_ref| over time and cables [N], T_ref the measured converged model (the n and rtol "
        "it reached are printed above) or, where the target says 'own', the same model at rtol 1e-10; integration: "
        "the integrator calls' wall time [s]; simulate: the whole call"
    )
    say(
        f"{'run':34} {'integr. [s]':>11} {'simulate':>9} {'err conv':>9} {'err own':>8}  {'target':18} {'met':4}"
        f" {'today: integr.':>14} {'error':>8} {'speed-up':>8}"
    )
    for x in res["rows"]:
        r, t, td = x["run"], x["target"], x["today"]
        target = f"{t['integration_s']:g} s, {t['error_N']:g} N {t['against']}"
        say(
            f"{x['label']:34} {r['integration_s']:>11.4g} {r['wall_s']:>9.4g} {_err(r, 'converged'):>9} "
            f"{_err(r, 'own'):>8}  {target:18} {'yes' if r['met'] else 'NO':4} {td['integration_s']:>14.4g} "
            f"{_err(td, t['against']):>8} {td['integration_s'] / r['integration_s']:>8.3g}"
        )
    for x in res["rows"]:
        if "passes_s" in x["run"]:
            a, b = x["run"]["passes_s"]
            ta, tb = x["today"]["passes_s"]
            say(f"  {x['label']}: two passes, {a:.4g} and {b:.4g} s (today {ta:.4g} and {tb:.4g} s); the faster counts")
    for key, ext in res["external"].items():
        if not ext.get("available"):
            say(f"{key:34} not available: {ext['reason']}")
            continue
        shown = {k: v for k, v in ext.items() if k != "available" and not isinstance(v, (list, dict))}
        say(f"{key:34} " + ", ".join(f"{k} {v:.4g}" if isinstance(v, float) else f"{k} {v}" for k, v in shown.items()))
    say(
        "  today: paper-swing's default run (paper n = 10, CVODES) for the condensed rows, CVODES on the same "
        "model for the Radau rows; its error by the row's target; speed-up: today's integration / the row's"
    )
    print_scipy(res)


def print_scipy(res: dict) -> None:
    say(f"\n-- case 6: speed-up over scipy on the same equations (budget {res['budget_s']:g} s each) --")
    say(
        f"{'run':34} {'integr. [s]':>11} {'simulate':>9} | {'scipy':22} {'integr. [s]':>15} {'error':>9} "
        f"{'x integr.':>9} {'x simulate':>10}"
    )
    for x in res["rows"]:
        r, against = x["run"], x["target"]["against"]
        for k, name in enumerate(SCIPY):
            b = x["scipy"][name]
            reached = "" if b["status"] == "done" else f" (t={b['t_reached']:.3g})"
            head = f"{x['label']:34} {r['integration_s']:>11.4g} {r['wall_s']:>9.4g}" if k == 0 else " " * 56
            say(
                f"{head} | {LABELS[name]:22} {fmt_s(b['stepping_s']) + reached:>15} {_err(b, against):>9} "
                f"{_speedup(b, r['integration_s'], b['stepping_s']):>9} {_speedup(b, r['wall_s'], b['wall_s']):>10}"
            )
    say(
        "  scipy's integration: its steps and dense output, from the start state to t_end (case 1's baselines, "
        "scipy_baselines.py); x integr.: its integration / the row's integrator calls; x simulate: its whole run "
        "(statics, integration, tensions) / the row's simulate; error by the row's target; a run stopped by the "
        "budget: its error over the part it reached, its speed-up a lower bound"
    )


if __name__ == "__main__":
    sys.exit(case_main(sys.modules[__name__]))
