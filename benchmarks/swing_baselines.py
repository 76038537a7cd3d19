#!/usr/bin/env python3
"""Case 1 of ``make bench``: paper-swing, n = 10, paper basis, eta = 1e-4 s and 0, against scipy's solvers.

``simulate`` (rtol 1e-6; also at rtol 1e-8, "tight", and the reference at 1e-10) beside the baselines of
``scipy_baselines`` on the same reduced ODE, (a) scipy's RK45 (the paper's explicit Runge-Kutta) and (b)
scipy's Radau with three Jacobians; tension ranges side by side; then the profile of the fast run.

    .venv/bin/python benchmarks/swing_baselines.py [--quick] [--budget 300] [--baselines rk45,radau-exact]
    make bench ARGS="--cases 1"                   # the same, within the benchmark suite
"""

from __future__ import annotations

import sys
import time

import casadi as ca
import numpy as np
from bench_common import add_shared, case_main, fmt_s, run_fast, say, swing
from scipy_baselines import BASELINES, baseline_names, run_baseline
from scipy_baselines import LABELS as BASELINE_LABELS

from cableswing import Scenario, Simulation
from cableswing.core import reduced_ode as reduced
from cableswing.core.integration_loop import integrator_options, output_segments
from cableswing.core.model import Model, load_model
from cableswing.core.ode import ode_problem, ode_scheme

#: tighter runs of the runtime: "tight" to compare at about the baselines' accuracy, "reference" to measure it
TIGHT, REFERENCE = {"rtol": 1e-8, "atol": 1e-12}, {"rtol": 1e-10, "atol": 1e-13}
LABELS = {"cableswing-tight": "cableswing, rtol 1e-8", "reference": "reference, rtol 1e-10", **BASELINE_LABELS}
#: the case's fresh processes (none)
CHILDREN: dict = {}


def add_arguments(ap) -> None:
    add_shared(ap, "budget")
    ap.add_argument(
        "--baselines",
        default=",".join(BASELINES),
        type=baseline_names,
        help=f"case 1's baselines, of {', '.join(BASELINES)} (default: all)",
    )


def ranges_of(T: np.ndarray) -> dict:
    return {"min_N": T.min(0).tolist(), "max_N": T.max(0).tolist()}


def _cvodes_profile(model: Model, p, act, actuation, sc: Scenario, tr) -> dict:
    """The integration again, chunk by chunk as integration_loop.run_chunks does, with CVODES's timers on."""
    opts = sc.solver
    scheme = ode_scheme(model, p, opts.scheme)
    tic = time.perf_counter()
    dae = ode_problem(model, act, opts.compiled)
    _, segs = output_segments(sc.t_end, opts.dt, actuation.breakpoints(sc.t_end))
    integrators = {}
    for _, tout in segs:
        if tuple(tout) not in integrators:
            o = dict(integrator_options(opts, "cvodes", scheme), record_time=True)
            integrators[tuple(tout)] = ca.integrator("chunk", "cvodes", dae, 0.0, list(tout), o)
    build = time.perf_counter() - tic
    ind = reduced.independent(model)
    x = np.concatenate([tr.q[0, ind], tr.qd[0, ind], np.zeros(reduced.n_integrals(model.m))])
    keys = (
        "t_wall_total",
        "t_proc_total",
        "t_wall_daeF",
        "t_wall_jacF",
        "n_call_daeF",
        "n_call_jacF",
        "nsteps",
        "nlinsetups",
        "nniters",
        "netfails",
    )
    acc = dict.fromkeys(keys, 0.0)
    for t0, tout in segs:
        F = integrators[tuple(tout)]
        x = np.asarray(F(x0=x, p=np.concatenate([p, [t0]]))["xf"])[:, -1]
        st = F.stats()
        for k in keys:
            acc[k] += float(st.get(k, 0.0))
    total = acc["t_wall_total"]
    f_s, j_s = acc["t_wall_daeF"], acc["t_wall_jacF"]
    return {
        "scheme": scheme,
        "build_integrators_s": build,
        "cvodes_wall_s": total,
        "cvodes_cpu_s": acc["t_proc_total"],
        "rhs_s": f_s,
        "jac_s": j_s,
        "solver_internal_s": total - f_s - j_s,
        "rhs_calls": int(acc["n_call_daeF"]),
        "jac_calls": int(acc["n_call_jacF"]),
        "rhs_us": 1e6 * f_s / max(acc["n_call_daeF"], 1),
        "jac_us": 1e6 * j_s / max(acc["n_call_jacF"], 1),
        "steps": int(acc["nsteps"]),
        "lu_factorisations": int(acc["nlinsetups"]),
        "newton_iterations": int(acc["nniters"]),
        "error_test_failures": int(acc["netfails"]),
    }


def profile_fast(model: Model, sc: Scenario) -> dict:
    """Where simulate's time goes: its public pieces called in sequence and timed, then CVODES's own timers."""
    phases, tic = {}, time.perf_counter()

    def lap(name):
        nonlocal tic
        now = time.perf_counter()
        phases[name] = now - tic
        tic = now

    sim = Simulation(sc, model)
    s = sim.setup
    p, actuation, act = s.p, s.actuation, s.act
    lap("setup (parameters, actuation, checks)")
    _ = sim.start
    lap("statics and initial velocities")
    tr = sim.integrate()
    lap("integrate")
    sim.outputs(tr)
    lap("outputs (derived quantities, xarray, energy balance)")
    cv = _cvodes_profile(model, p, act, actuation, sc, tr)
    ind = reduced.independent(model)
    X = np.column_stack([tr.q[:, ind], tr.qd[:, ind], tr.work * reduced.WORK_SCALE, tr.slack * reduced.SLACK_SCALE]).T
    K = len(tr.time)
    tic = time.perf_counter()
    l, v, a = act.map(K)(tr.time)
    post = reduced.reduced_functions(model)["reduced_outputs"].map(K)
    post(X, l, v, a, ca.repmat(ca.DM(p), 1, K))
    outputs_s = time.perf_counter() - tic
    integrate_s = phases["integrate"]
    inside = {
        "CVODES (integrator calls)": tr.wall_s,
        "integrator construction": cv["build_integrators_s"],
        "states -> tensions (reduced_outputs over the grid)": outputs_s,
    }
    inside["rest of integrate (Python glue)"] = integrate_s - sum(inside.values())
    return {
        "phases_s": phases,
        "total_s": sum(phases.values()),
        "integrate_s": integrate_s,
        "inside_integrate_s": inside,
        "cvodes": cv,
    }


def _compare(fast_T: np.ndarray, T: np.ndarray) -> float:
    """Largest |T - T_fast| over the common part of the grid [N]."""
    k = min(len(fast_T), len(T))
    return float(np.abs(T[:k] - fast_T[:k]).max())


def run(args) -> dict:
    t_end = 2.0 if args.quick else 20.0
    budget = min(args.budget, 60.0) if args.quick else args.budget
    model = load_model(n=10, basis="paper")
    out = {"t_end": t_end, "budget_s": budget, "runs": {}}
    for eta in (1e-4, 0.0):
        sc = swing(10, "paper", eta, t_end)
        say(f"\n[case 1] paper-swing n=10 paper, eta={eta:g} s, rtol 1e-6, atol {sc.solver.atol:g}, t_end {t_end:g} s")
        fast = run_fast(model, sc, args.repeat)
        say(f"  cableswing: {fmt_s(fast['wall_s'])} s ({fast['steps']} steps, {fast['scheme']})")
        ref = run_fast(model, sc.replace(**REFERENCE), 1, "reference")
        runs = [fast, run_fast(model, sc.replace(**TIGHT), args.repeat, "cableswing-tight"), ref]
        say(f"  tight and reference runs: {fmt_s(runs[1]['wall_s'])} s, {fmt_s(ref['wall_s'])} s")
        for name in args.baselines:
            say(f"  {LABELS[name]} (budget {budget:g} s) ...")
            b = run_baseline(model, sc, name, budget)
            runs.append(b)
            say(
                f"  {LABELS[name]}: {fmt_s(b['wall_s'])} s, {b['status']}, t = {b['t_reached']:.4g} s, "
                f"{b['steps']} steps"
            )
        for r in runs:
            r["ratio"] = r["wall_s"] / fast["wall_s"]
            r["ratio_is_lower_bound"] = r["status"] == "budget"
            r["failed"] = r["status"] not in ("done", "budget")
            if r["status"] == "budget" and r["t_reached"] > 0:
                r["ratio_extrapolated"] = r["ratio"] * t_end / r["t_reached"]
            r["max_dev_from_fast_N"] = _compare(fast["tension"], r["tension"])
            r["error_N"] = _compare(ref["tension"], r["tension"])
            r.update(ranges_of(r["tension"]))
        say("  profile of the fast run ...")
        prof = profile_fast(model, sc)
        out["runs"][f"{eta:g}"] = {
            "results": [{k: v for k, v in r.items() if k != "tension"} for r in runs],
            "profile": prof,
        }
    return out


def report(res: dict) -> None:
    say(
        f"\n== case 1: paper-swing, n = 10, paper basis, rtol 1e-6, atol 1e-9, t_end = {res['t_end']:g} s, "
        f"baseline budget {res['budget_s']:g} s =="
    )
    say(
        f"{'eta [s]':>7} {'method':24} {'wall [s]':>9} {'ratio':>9} {'steps':>8} {'RHS evals':>10} {'LU':>6}"
        f" {'error [N]':>10}  status"
    )
    for eta, block in res["runs"].items():
        for r in block["results"]:
            name = f"cableswing ({r.get('scheme')})" if r["method"] == "cableswing" else LABELS[r["method"]]
            ratio = "-" if r["failed"] else ("> " if r["ratio_is_lower_bound"] else "") + f"{r['ratio']:.3g}"
            status = r["status"] if r["status"] != "budget" else f"> budget (reached t = {r['t_reached']:.4g} s)"
            if "ratio_extrapolated" in r:
                status += f", ~{r['ratio_extrapolated']:.3g}x extrapolated"
            say(
                f"{eta:>7} {name:24} {fmt_s(r['wall_s']):>9} {ratio:>9} {r['steps']:>8} {r.get('nfev') or 0:>10} "
                f"{r.get('nlu') or 0:>6} {r['error_N']:>10.3g}  {status}"
            )
        say(f"{'':>7} tension range per cable [N] (min .. max):")
        for r in block["results"]:
            rng = "  ".join(f"{lo:.1f}..{hi:.1f}" for lo, hi in zip(r["min_N"], r["max_N"]))
            say(f"{'':>9}{r['method']:>16}: {rng}" + ("  (partial)" if r["status"] != "done" else ""))
        rk = block["results"][-1]
        say(
            f"{'':>9}per call from Python: baseline RHS {rk['rhs_us']:.0f} us (buffer interface; "
            f"{rk['rhs_naive_us']:.0f} us with DM conversions), baseline exact Jacobian {rk['jac_us']:.0f} us"
        )
    say(
        "  ratio: wall / wall of cableswing at rtol 1e-6; error: max over the history and the cables of |T - T_ref|, "
        "T_ref the reference run (rtol 1e-10, atol 1e-13; a partial run over its part); tight: rtol 1e-8, atol 1e-12"
    )
    for eta, block in res["runs"].items():
        pr = block["profile"]
        cv = pr["cvodes"]
        say(f"\n-- profile of the fast run, eta = {eta} s: simulate's pieces in sequence, {pr['total_s']:.3f} s --")
        for name, s in pr["phases_s"].items():
            say(f"  {name:48} {s:8.3f} s  {100 * s / pr['total_s']:5.1f} %")
        say("  of which in integrate:")
        for name, s in pr["inside_integrate_s"].items():
            say(f"    {name:46} {s:8.3f} s")
        say(
            f"  CVODES timers (record_time; {cv['scheme']}): total {cv['cvodes_wall_s']:.3f} s wall, "
            f"{cv['cvodes_cpu_s']:.3f} s CPU"
        )
        say(
            f"    right-hand side (compiled)   {cv['rhs_s']:8.3f} s  {cv['rhs_calls']:>8} calls  "
            f"{cv['rhs_us']:6.1f} us/call"
        )
        say(
            f"    Jacobian (compiled, exact)   {cv['jac_s']:8.3f} s  {cv['jac_calls']:>8} calls  "
            f"{cv['jac_us']:6.1f} us/call"
        )
        say(
            f"    CVODES itself (LU, solves, steps) {cv['solver_internal_s']:6.3f} s  ({cv['steps']} steps, "
            f"{cv['lu_factorisations']} LU, {cv['newton_iterations']} Newton iterations, "
            f"{cv['error_test_failures']} error-test failures)"
        )


if __name__ == "__main__":
    sys.exit(case_main(sys.modules[__name__]))
