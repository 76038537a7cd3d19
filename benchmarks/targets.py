#!/usr/bin/env python3
"""The targets table of ``make bench`` (case 6): each target run beside its baselines, in one process.

Every error is the largest tension difference over the whole history and the cables, max |T - T_ref|, from
the **converged model** (enriched basis, n = 16, CVODES at rtol 1e-10, atol 1e-13), which this module runs
itself; the rows that are about the integrator alone are also held to their own model's tight run (the same
model, CVODES at rtol 1e-10, atol 1e-13). Beside each row: "today", the run the target improves on (the
runtime's default for that scenario: paper n = 10 on CVODES for the condensed rows, CVODES on the same model
for the Radau rows), and scipy's Radau (exact Jacobian) and RK45 on the same equations (benchmarks/bench.py's
baselines; the condensed model's equations here). The Sobol' row and the gradient row come from
``benchmarks/study_bench.py`` and ``benchmarks/sensitivity_check.py`` where those provide them.

    .venv/bin/python benchmarks/bench.py --cases 6 [--quick]    # or within make bench
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass

import casadi as ca
import numpy as np
from bench import LABELS, bind_buffers, cached_model, fmt_s, run_baseline, run_fast, say

from cableswing import Scenario, load_case
from cableswing.core import condensed
from cableswing.core.model import Model

#: the converged model and the tolerances of every reference run
CONVERGED = {"basis": "enriched", "n": 16}
REFERENCE = {"rtol": 1e-10, "atol": 1e-13, "max_steps": 1_000_000}
#: the scipy solvers each row is compared with (bench.BASELINES)
SCIPY = ("radau-exact", "rk45")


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


#: the condensed rows on the enriched basis at n = 1 (its static shape is exact at any n; the paper basis is
#: 2 % too stiff and drifts kilonewtons out of phase) at rtol 2e-7: 1.8 N where the defaults give 6.7 N for the
#: same 7 ms (README, measured against the converged model)
CONDENSED = {"reduction": "condensed", "basis": "enriched", "n": 1, "rtol": 2e-7}
#: the same rows on the Radau IIA at the default rtol 1e-6 (8.2 ms for 1.87 N, against CVODES's 15.1 ms for 1.83 N,
#: measured in one process)
CONDENSED_RADAU = {"reduction": "condensed", "basis": "enriched", "n": 1, "integrator": "radau"}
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


class CondensedNumpyODE:
    """The condensed model's equations for the scipy baselines: y = (pose, pose_d), 12 states.

    ``condensed_ode`` and its Jacobian, uncompiled (SX, CasADi's virtual machine), called through the buffer
    interface as bench.NumpyReducedODE calls the full model's; the 6 x 6 solve is inside the expression (as in
    the runtime's). The work and slack integrals are left out, as the full model's baselines leave them out.
    """

    def __init__(self, model: Model, p, actuation: ca.Function):
        self.p = np.asarray(p, float)
        self.c = condensed.condensation_data(model, self.p)
        fns = condensed.condensed_functions(model, compiled=False)
        self.outputs = fns["condensed_outputs"]
        self.n_x = self.outputs.size1_in(0)
        t, y = ca.SX.sym("t"), ca.SX.sym("y", 12)
        lva = [ca.densify(o) for o in actuation(t)]
        self.act = ca.Function("act", [t], lva)
        x = ca.vertcat(y, ca.SX.zeros(self.n_x - 12))
        ydot = ca.densify(fns["condensed_ode"](x, *lva, ca.DM(self.p), ca.DM(self.c))[:12])  # the buffer: dense
        f = ca.Function("f", [t, y], [ydot], {"cse": True})
        jac = ca.Function("J", [t, y], [ca.densify(ca.jacobian(ydot, y))], {"cse": True})
        self.T, self.y, self.ydot, self.J = np.zeros(1), np.zeros(12), np.zeros(12), np.zeros((12, 12))
        self._f = bind_buffers(f, [self.T, self.y], [self.ydot])
        self._jac = bind_buffers(jac, [self.T, self.y], [self.J])
        self.pose = condensed.pose_indices(model)

    def start(self, q, qd) -> np.ndarray:
        return np.concatenate([q[self.pose], qd[self.pose]])

    def rhs(self, t, y):
        self.T[0], self.y[:] = t, y
        self._f[1]()
        return self.ydot.copy()

    def jac(self, t, y):
        self.T[0], self.y[:] = t, y
        self._jac[1]()
        return self.J.T.copy()  # column-major out

    def tension(self, grid, Y) -> np.ndarray:
        K = len(grid)
        l, v, a = self.act.map(K)(grid)
        X = np.vstack([Y.T, np.zeros((self.n_x - 12, K))])
        P, C = ca.repmat(ca.DM(self.p), 1, K), ca.repmat(ca.DM(self.c), 1, K)
        return np.asarray(self.outputs.map(K)(X, l, v, a, P, C)[3]).T


def scenario(changes: dict, t_end: float) -> Scenario:
    """paper-swing with these changes (its own tolerances, rtol 1e-6 and atol 1e-9, unless changed)."""
    return load_case("paper-swing").replace(**{**changes, "t_end": t_end})


def model_of(sc: Scenario) -> Model:
    return cached_model(sc.model.n, sc.model.basis)[0]


class Runs:
    """Runs shared by the rows (and by the time-to-accuracy curve): each simulated once per process."""

    def __init__(self, t_end: float, repeat: int):
        self.t_end, self.repeat, self.cache = t_end, repeat, {}

    def run(self, changes: dict, label: str = "run", timed: bool = True) -> dict:
        """``bench.run_fast`` of paper-swing with ``changes``: the fastest of ``repeat`` runs (15 under 0.1 s, one
        over 5 s); ``timed=False``: one run (the references, whose time is not reported)."""
        key = json.dumps(changes, sort_keys=True)
        if key not in self.cache:
            sc = scenario(changes, self.t_end)
            r = run_fast(model_of(sc), sc, 1, label)
            more = 15 if r["wall_s"] < 0.1 else self.repeat - 1 if r["wall_s"] < 5.0 else 0
            if timed and more > 0:
                again = run_fast(model_of(sc), sc, more, label)
                fastest = min(r["integration_s"], again["integration_s"])
                r = {**(again if again["wall_s"] < r["wall_s"] else r), "integration_s": fastest}
            self.cache[key] = r
        return self.cache[key]

    def converged(self, eta: float) -> np.ndarray:
        return self.run({"eta": eta, **CONVERGED, **REFERENCE}, "converged", timed=False)["tension"]

    def own_tight(self, changes: dict) -> np.ndarray:
        """The same model (basis, n, reduction, eta) on CVODES at the reference tolerances."""
        same = {k: v for k, v in changes.items() if k in ("eta", "basis", "n", "reduction")}
        return self.run({**same, **REFERENCE}, "own tight", timed=False)["tension"]

    def errors(self, changes: dict, T: np.ndarray) -> dict:
        """max |T - T_ref| [N] against the converged model and against the same model's tight run."""
        k = len(T)
        return {
            "converged": float(np.abs(T - self.converged(changes.get("eta", 0.0))[:k]).max()),
            "own": float(np.abs(T - self.own_tight(changes)[:k]).max()),
        }


_SHARED: dict[float, Runs] = {}


def shared_runs(t_end: float, repeat: int) -> Runs:
    """One Runs per t_end in this process: case 6 and the time-to-accuracy curve share their references."""
    if t_end not in _SHARED:
        _SHARED[t_end] = Runs(t_end, repeat)
    return _SHARED[t_end]


def summary(r: dict, errors: dict) -> dict:
    keep = ("wall_s", "integration_s", "stepping_s", "steps", "scheme", "status", "t_reached")
    return {**{k: r[k] for k in keep if k in r}, "error_N": errors}


def scipy_runs(runs: Runs, row: Row, budget: float) -> dict:
    """scipy's Radau (exact Jacobian) and RK45 on the row's equations and tolerances (bench.run_baseline)."""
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
    """The Sobol' and gradient rows from their own benchmarks, or why they are not there."""
    out = {}
    for key, module, function, args in (
        ("Sobol' study, condensed", "study_bench", "sobol_condensed", (quick,)),
        ("gradient, condensed", "sensitivity_check", "gradient_cost", ("condensed", quick)),
        ("gradient, full model", "sensitivity_check", "gradient_cost", ("none", quick)),
    ):
        try:
            fn = getattr(__import__(module), function)
        except (ImportError, AttributeError) as exc:
            out[key] = {"available": False, "reason": f"benchmarks/{module}.py: {function} not available ({exc})"}
            continue
        say(f"  [case 6] {module}.{function}{args} ...")
        try:
            out[key] = {"available": True, **fn(*args)}
        except Exception as exc:  # another benchmark's failure: reported in its row, the table still printed
            out[key] = {"available": False, "reason": f"{module}.{function}{args} failed: {exc!r}"}
    return out


def case6(args) -> dict:
    t_end = 2.0 if args.quick else 20.0
    budget = min(args.budget, 20.0 if args.quick else 300.0)
    runs = shared_runs(t_end, args.repeat)
    say(f"\n[case 6] targets: converged references (enriched n=16, rtol 1e-10), t_end {t_end:g} s ...")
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

    This machine's speed drifts by up to 2x for minutes at a time (the same condensed run took 8.5 and 16 ms
    in one hour; enriched n = 8 on Radau 0.20 and 0.31 s), and the repeats of one pass all fall within one such
    spell; two passes twenty minutes apart do not. The row's own "today" baseline is timed again beside it, so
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


def print_case6(res: dict) -> None:
    quick = " (quick: t_end shortened, not the targets' conditions)" if res["t_end"] < 20 else ""
    say(f"\n== case 6: the targets, t_end = {res['t_end']:g} s{quick} ==")
    say(
        "error: max |T - T_ref| over time and cables [N], T_ref the converged model (enriched n = 16, rtol 1e-10, "
        "atol 1e-13) or, where the target says 'own', the same model at rtol 1e-10; integration: the integrator "
        "calls' wall time [s]; simulate: the whole call"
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
        "  scipy's integration: its steps and dense output, from the start state to t_end (bench.py case 1's "
        "baselines); x integr.: its integration / the row's integrator calls; x simulate: its whole run (statics, "
        "integration, tensions) / the row's simulate; error by the row's target; a run stopped by the budget: "
        "its error over the part it reached, its speed-up a lower bound"
    )
