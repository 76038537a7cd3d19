#!/usr/bin/env python3
"""cableswing benchmark suite (issue 6): ratios measured side by side, in one run, on this machine.

Cases (``--cases 1,2,...``; benchmarks/README.md says what each measures):

1. ``paper-swing``, n = 10, paper basis, eta = 1e-4 s and 0, rtol 1e-6: ``simulate`` against two
   baselines on the same reduced ODE, (a) scipy's RK45 (the paper's explicit Runge-Kutta) and (b)
   scipy's Radau, both with numpy evaluation; tension ranges side by side; the profile of the fast run.
2. Scaling with the number of modes, n = 2 .. 24, both bases: wall time, steps, first-time compile.
3. Model generation (the SymPy stage) for n = 4, 10, 16.
4. Throughput of a batch of parameter sets on 1 and 2 worker processes; parallel efficiency.
5. Peak memory (max RSS) of one simulation and of the batch.
6. The targets table (benchmarks/targets.py): condensed, Radau and the other target runs beside their
   baselines and scipy's, every error against the converged model (enriched n = 16, rtol 1e-10) run here.
7. Time to accuracy (benchmarks/time_to_accuracy.py): wall time against error over rtol, as a PNG.

Nothing here is a test: it prints and writes ``results/bench.json`` (``--out``). ``--quick`` is a
smoke run (short t_end, few n, small batch, short budget).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import casadi as ca
import numpy as np

from cableswing import Scenario, Simulation, load_case
from cableswing.core import pipeline
from cableswing.core import reduced_ode as reduced
from cableswing.core.initial_state import initial_state
from cableswing.core.integration_loop import integrator_options, output_segments
from cableswing.core.model import CorruptModelError, Model, load_model
from cableswing.core.ode import ode_problem, ode_scheme

ROOT = Path(__file__).resolve().parents[1]
MODEL_CACHE = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "cableswing" / "bench-models"
BLAS1 = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"}

#: the issue's targets: (key in the results, label, limit, "<" or ">=")
TARGETS = [
    ("swing_eta1e-4_wall_s", "paper-swing n=10, eta=1e-4: simulate wall [s]", 0.2, "<"),
    ("swing_eta0_wall_s", "paper-swing n=10, eta=0: simulate wall [s]", 10.0, "<"),
    ("ratio_radau-numjac_eta1e-4", "over (b) Radau, scipy's FD Jacobian, eta=1e-4", 50.0, ">="),
    ("ratio_radau-fd_eta1e-4", "over (b) Radau, forward-diff Jacobian, eta=1e-4", 50.0, ">="),
    ("ratio_radau-exact_eta1e-4", "over (b) Radau, exact Jacobian, eta=1e-4", 50.0, ">="),
    ("ratio_rk45_eta1e-4", "speed-up over (a) RK45, eta=1e-4", 200.0, ">="),
    ("generation_n10_s", "model generation n=10 [s]", 10.0, "<"),
    ("parallel_efficiency", "parallel efficiency on 2 cores", 0.8, ">="),
]


# ---------------------------------------------------------------------------
# small helpers
# ---------------------------------------------------------------------------


def say(*args) -> None:
    print(*args, flush=True)


def swing(n: int = 10, basis: str = "paper", eta: float = 1e-4, t_end: float = 20.0) -> Scenario:
    """paper-swing with these choices, rtol 1e-6 (atol is the scenario's, 1e-9)."""
    return load_case("paper-swing").replace(n=n, basis=basis, eta=eta, t_end=t_end, rtol=1e-6)


def machine() -> dict:
    cpu = next(
        (
            line.split(":", 1)[1].strip()
            for line in Path("/proc/cpuinfo").read_text().splitlines()
            if line.startswith("model name")
        ),
        platform.processor(),
    )
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True, text=True)
    import scipy

    return {
        "cpu": cpu,
        "cores": os.cpu_count(),
        "python": platform.python_version(),
        "casadi": ca.__version__,
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "commit": commit.stdout.strip(),
        "loadavg_start": os.getloadavg(),
    }


def ranges_of(T: np.ndarray) -> dict:
    return {"min_N": T.min(0).tolist(), "max_N": T.max(0).tolist()}


def fmt_s(x: float) -> str:
    return f"{x:.3g}" if x < 100 else f"{x:.0f}"


def loglog_slope(x, y) -> float:
    return float(np.polyfit(np.log(x), np.log(y), 1)[0])


def _status_mb(pid, field: str) -> float:
    """VmHWM (peak RSS of the process's memory map) or VmRSS from /proc, MB; 0 if the process is gone."""
    try:
        text = Path(f"/proc/{pid}/status").read_text()
    except OSError:
        return 0.0
    m = re.search(rf"^{field}:\s+(\d+) kB", text, re.M)
    return int(m.group(1)) / 1024.0 if m else 0.0


def peak_rss_mb() -> float:
    """This process's peak RSS. Not getrusage's ru_maxrss: Linux carries a parent's high-water mark over
    fork and exec into the child's, so a child started from a large process reports the parent's size."""
    return _status_mb("self", "VmHWM")


class ChildMemory:
    """Samples the children of this process (the pool's workers) every ``dt`` s, in a thread: each one's
    peak RSS (VmHWM, the last sample before it exits) and the largest sum of RSS over this process and them."""

    def __init__(self, dt: float = 0.2):
        import threading

        self.dt, self.peaks, self.total = dt, {}, 0.0
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)

    def _run(self):
        import psutil

        me = psutil.Process()
        while not self._stop.is_set():
            kids = [c.pid for c in me.children(recursive=True)]
            for pid in kids:
                self.peaks[pid] = max(self.peaks.get(pid, 0.0), _status_mb(pid, "VmHWM"))
            self.total = max(self.total, _status_mb("self", "VmRSS") + sum(_status_mb(k, "VmRSS") for k in kids))
            self._stop.wait(self.dt)

    def __enter__(self):
        self._thread.start()
        return self

    def __exit__(self, *exc):
        self._stop.set()
        self._thread.join()


def run_child(task: str, args: dict, env: dict | None = None, timeout: float | None = None) -> dict:
    """Run ``task`` in a fresh Python process (its own RSS, its own environment); its last stdout line is JSON."""
    cmd = [sys.executable, str(Path(__file__).resolve()), "--child", task, json.dumps(args)]
    res = subprocess.run(cmd, capture_output=True, text=True, env={**os.environ, **(env or {})}, timeout=timeout)
    if res.returncode != 0:
        raise RuntimeError(f"child {task} failed:\n{res.stderr[-3000:]}")
    return {**json.loads(res.stdout.strip().splitlines()[-1]), "stderr": res.stderr[-3000:]}


# ---------------------------------------------------------------------------
# case 1: the fast runtime against the baselines
# ---------------------------------------------------------------------------


def bind_buffers(f: ca.Function, ins, outs):
    """``f`` reading ``ins`` and writing ``outs`` (numpy arrays) in place: (buffer, call); keep the buffer alive."""
    buf, call = f.buffer()
    for k, arr in enumerate(ins):
        buf.set_arg(k, memoryview(arr))
    for k, arr in enumerate(outs):
        buf.set_res(k, memoryview(arr))
    return buf, call


class NumpyReducedODE:
    """The baselines' right-hand side: the same reduced ODE, evaluated from Python with numpy.

    Mr and r come from an uncompiled CasADi function of (x, l, v, a, p) built from the same SX
    expressions as the runtime's (``reduced.ReducedSymbols``), evaluated in CasADi's virtual machine; l, v, a
    from the actuation function; then ``np.linalg.solve``. The functions are called through CasADi's
    buffer interface (numpy arrays in and out, no DM conversions): the cheapest way to call them from
    Python, so that the baselines are not slowed by the call path (``rhs_naive`` is the plain DM
    call, measured for comparison). The state is y = (p1, p1d); the runtime also carries the two
    work integrals w, which take no part in its step-size control (reduced.WORK_SCALE).

    ``jac`` is the exact Jacobian, built as the runtime builds its own: with
    K = d(r - Mr a_bar)/dy at a_bar = Mr^-1 r, d(p1dd)/dy = Mr^-1 K.
    """

    def __init__(self, model: Model, p, actuation: ca.Function):
        s = reduced.ReducedSymbols(model)
        nr = self.nr = s.nr
        t = ca.SX.sym("t")
        self.act = ca.Function("act", [t], [ca.densify(o) for o in actuation(t)])
        self.terms = ca.Function("terms", s.inputs, [ca.densify(s.Mr), ca.densify(s.r)])
        a_bar = ca.SX.sym("a_bar", nr)
        K = ca.jacobian(s.r - s.Mr @ a_bar, s.x)[:, : 2 * nr]
        self.kfun = ca.Function("K", s.inputs + [a_bar], [ca.densify(K)])
        m = model.m
        self.T, self.x = np.zeros(1), np.zeros(2 * nr + reduced.n_integrals(model.m))
        self.l, self.v, self.a, self.p = np.zeros(m), np.zeros(m), np.zeros(m), np.asarray(p, float).copy()
        self.Mr, self.r, self.acc, self.Kt = np.zeros((nr, nr)), np.zeros(nr), np.zeros(nr), np.zeros((2 * nr, nr))
        self._act = bind_buffers(self.act, [self.T], [self.l, self.v, self.a])
        ins = [self.x, self.l, self.v, self.a, self.p]
        self._terms = bind_buffers(self.terms, ins, [self.Mr, self.r])  # Mr symmetric: column-major is fine
        self._k = bind_buffers(self.kfun, ins + [self.acc], [self.Kt])  # K column-major = K^T row-major
        self.outputs = reduced.reduced_functions(model, compiled=False)["reduced_outputs"]
        self.ind = reduced.independent(model)

    def start(self, q, qd) -> np.ndarray:
        """y0 = (p1, p1d) from the full model's start."""
        return np.concatenate([q[self.ind], qd[self.ind]])

    def _eval(self, t, y):
        self.T[0] = t
        self._act[1]()
        self.x[: 2 * self.nr] = y
        self._terms[1]()

    def rhs(self, t, y):
        self._eval(t, y)
        return np.concatenate([y[self.nr :], np.linalg.solve(self.Mr, self.r)])

    def rhs_naive(self, t, y):
        l, v, a = self.act(t)
        Mr, r = self.terms(np.concatenate([y, np.zeros(len(self.x) - len(y))]), l, v, a, self.p)
        return np.concatenate([y[self.nr :], np.linalg.solve(Mr.full(), r.full().ravel())])

    def jac(self, t, y):
        self._eval(t, y)
        self.acc[:] = np.linalg.solve(self.Mr, self.r)
        self._k[1]()
        nr = self.nr
        J = np.zeros((2 * nr, 2 * nr))
        J[:nr, nr:] = np.eye(nr)
        J[nr:] = np.linalg.solve(self.Mr, self.Kt.T)
        return J

    def tension(self, grid, Y) -> np.ndarray:
        """Tensions from the states with the runtime's output function (uncompiled), on the grid."""
        K = len(grid)
        l, v, a = self.act.map(K)(grid)
        X = np.vstack([Y.T, np.zeros((len(self.x) - Y.shape[1], K))])  # the integrals play no part here
        return np.asarray(self.outputs.map(K)(X, l, v, a, ca.repmat(ca.DM(self.p), 1, K))[3]).T


def _per_call_us(fn, *args, k: int = 2000) -> float:
    fn(*args)
    t0 = time.perf_counter()
    for _ in range(k):
        fn(*args)
    return (time.perf_counter() - t0) / k * 1e6


#: baseline name -> (scipy method, Jacobian): "numjac" is solve_ivp's default (scipy's adaptive
#: finite differences), "fd" plain forward differences (scipy.optimize's approx_derivative), "exact" NumpyReducedODE.jac
BASELINES = {
    "rk45": ("RK45", None),
    "radau-numjac": ("Radau", "numjac"),
    "radau-fd": ("Radau", "fd"),
    "radau-exact": ("Radau", "exact"),
}
#: tighter runs of the runtime: "tight" to compare at about the baselines' accuracy, "reference" to measure it
TIGHT, REFERENCE = {"rtol": 1e-8, "atol": 1e-12}, {"rtol": 1e-10, "atol": 1e-13}
LABELS = {
    "cableswing-tight": "cableswing, rtol 1e-8",
    "reference": "reference, rtol 1e-10",
    "rk45": "(a) scipy RK45",
    "radau-numjac": "(b) Radau, scipy's FD J",
    "radau-fd": "(b) Radau, forward-diff J",
    "radau-exact": "(b) Radau, exact J",
}


def _jacobian(ode: NumpyReducedODE, kind: str | None) -> dict:
    if kind == "exact":
        return {"jac": ode.jac}
    if kind == "fd":
        from scipy.optimize._numdiff import approx_derivative

        def fd(t, y):
            return approx_derivative(lambda z: ode.rhs(t, z), y, method="2-point", f0=ode.rhs(t, y))

        return {"jac": fd}
    return {}


#: scipy runs of this process by (model, scenario without the runtime's integrator, baseline, equations)
_BASELINE_RUNS: dict[tuple, dict] = {}


def run_baseline(model: Model, sc: Scenario, name: str, budget: float, equations=NumpyReducedODE) -> dict:
    """:func:`scipy_baseline`, once per process for the same equations and inputs (cases 1 and 6 share the
    paper n = 10 runs); a run stopped by a budget is run again if a larger one is asked for."""
    raw = sc.to_dict()
    raw["solver"] = {k: v for k, v in raw["solver"].items() if k != "integrator"}  # the runtime's, not scipy's
    key = (model.name, json.dumps(raw, sort_keys=True, default=str), name, equations.__name__)
    done = _BASELINE_RUNS.get(key)
    if done is None or (done["status"] == "budget" and done["budget_s"] < budget):
        _BASELINE_RUNS[key] = {**scipy_baseline(model, sc, name, budget, equations), "budget_s": budget}
    return _BASELINE_RUNS[key]


def scipy_baseline(model: Model, sc: Scenario, name: str, budget: float, equations=NumpyReducedODE) -> dict:
    """A scipy solver on the reduced ODE as solve_ivp runs it (the same solver class, stepped, with its
    dense output on the 0.01 s grid), restarted at the actuation's break points as the runtime is;
    stopped after ``budget`` seconds of wall time. ``equations(model, p, act)``: the right-hand side, with
    ``rhs``, ``jac``, ``start(q, qd) -> y0`` and ``tension(grid, Y)`` (the condensed model has its own)."""
    from scipy.integrate import RK45, Radau

    method, jac_kind = BASELINES[name]
    cls = {"RK45": RK45, "Radau": Radau}[method]
    p = sc.parameter_values(model.parameters)
    actuation = sc.actuation()
    act = actuation.function()
    ode = equations(model, p, act)
    rtol, atol, dt = sc.solver.rtol, sc.solver.atol, sc.solver.dt
    grid = np.round(np.arange(0.0, sc.t_end + 0.5 * dt, dt), 12)
    cuts = [0.0, *actuation.breakpoints(sc.t_end), float(grid[-1])]
    kw = _jacobian(ode, jac_kind)
    tic = time.perf_counter()
    st, qd0 = initial_state(model, p, act, sc.solver.start)
    y = ode.start(st.q, qd0)
    stepping = time.perf_counter()
    ys, k_next, steps, counts, t, status = [y], 1, 0, {"nfev": 0, "njev": 0, "nlu": 0}, 0.0, "done"
    for t0, t1 in zip(cuts[:-1], cuts[1:]):
        solver = cls(ode.rhs, t0, y, t1, rtol=rtol, atol=atol, **kw)
        while solver.status == "running":
            try:
                solver.step()
            except (ValueError, np.linalg.LinAlgError) as exc:
                status = f"failed at t = {solver.t:.4g} s: {exc}"
                break
            if solver.status == "failed":
                status = f"failed at t = {solver.t:.4g} s"
                break
            steps += 1
            t = solver.t
            hi = k_next
            while hi < len(grid) and grid[hi] <= t + 1e-12:
                hi += 1
            if hi > k_next:
                ys += list(solver.dense_output()(grid[k_next:hi]).T)
                k_next = hi
            if time.perf_counter() - tic > budget:
                status = "budget"
                break
        for key in counts:
            counts[key] += int(getattr(solver, key, 0))
        y = solver.y
        if status != "done":
            break
    wall = time.perf_counter() - tic
    Y = np.array(ys)
    T = ode.tension(grid[: len(Y)], Y)
    return {
        "method": name,
        "status": status,
        "t_reached": float(t),
        "wall_s": time.perf_counter() - tic,
        "integration_s": wall,
        "stepping_s": wall - (stepping - tic),
        "steps": steps,
        **counts,
        "tension": T,
        "rhs_us": _per_call_us(ode.rhs, 0.5, y),
        "rhs_naive_us": _per_call_us(ode.rhs_naive, 0.5, y) if hasattr(ode, "rhs_naive") else None,
        "jac_us": _per_call_us(ode.jac, 0.5, y, k=200),
    }


def run_fast(model: Model, sc: Scenario, repeat: int, label: str = "cableswing") -> dict:
    """``simulate`` with the model loaded and its compiled library warmed by a short run first."""
    short = sc.replace(t_end=0.05)
    pipeline.simulate(short, model=model)
    walls, integrations, ds = [], [], None
    for _ in range(repeat):
        tic = time.perf_counter()
        ds = pipeline.simulate(sc, model=model)
        walls.append(time.perf_counter() - tic)
        integrations.append(float(ds.attrs["solve_wall_s"]))
        if walls[-1] > 5.0:
            break  # long runs once
    stats = json.loads(ds.attrs["solver_stats"])
    return {
        "method": label,
        "status": "done",
        "t_reached": sc.t_end,
        "wall_s": min(walls),
        "walls_s": walls,
        "integration_s": min(integrations),  # the fastest, as the wall time (not the last run's)
        "steps": int(ds.attrs["n_steps"]),
        "nfev": stats.get("nfevals"),
        "nlu": stats.get("nlinsetups"),
        "scheme": stats.get("scheme"),
        "tension": ds.tension.values,
        "energy_balance": json.loads(ds.attrs["energy_balance"]),
    }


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


def case1(args) -> dict:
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


def print_case1(res: dict) -> None:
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


# ---------------------------------------------------------------------------
# case 2: scaling with n
# ---------------------------------------------------------------------------


def _generate(ns, bases, out: Path) -> dict:
    """modeling.generate --out (one process, --jobs 1); returns the seconds it printed per model."""
    cmd = [
        sys.executable,
        "-m",
        "cableswing.modeling.generate",
        "--n",
        ",".join(map(str, ns)),
        "--basis",
        ",".join(bases),
        "--constraint",
        "linear",
        "--jobs",
        "1",
        "--out",
        str(out),
    ]
    tic = time.perf_counter()
    res = subprocess.run(cmd, capture_output=True, text=True)
    if res.returncode != 0:
        raise RuntimeError(f"model generation failed:\n{res.stderr[-3000:]}")
    per = {m.group(1): float(m.group(2)) for m in re.finditer(r"\]\s+(\S+)\s+([\d.]+) s", res.stdout)}
    return {"models_s": per, "process_s": time.perf_counter() - tic}


def cached_model(n: int, basis: str) -> tuple[Model, Path | None, float | None]:
    """The model from generated/, else from the bench cache (generated there first if missing or stale):
    (model, the folder it came from if not generated/, seconds it took to generate it now)."""
    try:
        return load_model(n=n, basis=basis), None, None
    except (FileNotFoundError, CorruptModelError):
        pass
    try:
        return load_model(n=n, basis=basis, root=MODEL_CACHE), MODEL_CACHE, None
    except (FileNotFoundError, CorruptModelError):
        say(f"  generating n={n} {basis} into {MODEL_CACHE} (once) ...")
        gen = _generate([n], [basis], MODEL_CACHE)
        return load_model(n=n, basis=basis, root=MODEL_CACHE), MODEL_CACHE, gen["process_s"]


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
            "prepare", {"n": n, "basis": basis, "root": str(root) if root else None}, {"CABLESWING_CACHE": tmp}
        )
    size = re.search(r"\((\d+) kB of C\)", r.pop("stderr", ""))
    r["c_source_kB"] = int(size.group(1)) if size else None
    return r


def case2(args) -> dict:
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


def print_case2(res: dict) -> None:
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


# ---------------------------------------------------------------------------
# case 3: model generation
# ---------------------------------------------------------------------------


def case3(args) -> dict:
    rows = []
    for n in [4] if args.quick else [4, 10, 16]:
        with tempfile.TemporaryDirectory(prefix="cableswing-gen-") as tmp:
            gen = _generate([n], ["paper"], Path(tmp))
        model_s = next(iter(gen["models_s"].values()), float("nan"))
        rows.append({"n": n, "model_s": model_s, "process_s": gen["process_s"]})
        say(f"  [case 3] n={n}: {model_s:.2f} s ({gen['process_s']:.2f} s with the interpreter and imports)")
    return {"rows": rows}


def print_case3(res: dict) -> None:
    say("\n== case 3: model generation (SymPy stage; paper basis, linear, 4 cables x 3 sheaves, --jobs 1) ==")
    say(f"{'n':>3} {'model [s]':>10} {'whole command [s]':>18}")
    for r in res["rows"]:
        say(f"{r['n']:>3} {r['model_s']:>10.2f} {r['process_s']:>18.2f}")


# ---------------------------------------------------------------------------
# cases 4 and 5: batch throughput, memory (in fresh processes)
# ---------------------------------------------------------------------------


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


def child_single(a: dict) -> dict:
    rss_imports = peak_rss_mb()
    ds = pipeline.simulate(swing(10, "paper", 1e-4, a["t_end"]))
    return {
        "rss_after_imports_mb": rss_imports,
        "rss_mb": peak_rss_mb(),
        "solve_wall_s": float(ds.attrs["solve_wall_s"]),
    }


def case4(args) -> dict:
    a = {"runs": 16 if args.quick else args.batch, "t_end": 2.0 if args.quick else 20.0, "seed": 6}
    rows = []
    for workers, env in ((1, {}), (2, {}), (2, BLAS1)):
        if env and not args.blas_variant:
            continue
        say(f"  [case 4] {a['runs']} runs, {workers} worker(s){' with OPENBLAS_NUM_THREADS=1' if env else ''} ...")
        r = run_child("batch", {**a, "workers": workers}, env)
        r.pop("stderr")
        r["env"] = " ".join(f"{k}={v}" for k, v in env.items()) or "default"
        rows.append(r)
        say(f"    {r['runs_per_s']:.3f} runs/s ({r['failed']} failed), median run {r['run_wall_median_s']:.3f} s")
    rate1 = rows[0]["runs_per_s"]
    for r in rows:
        r["efficiency"] = r["runs_per_s"] / rate1 / r["workers"]
    default2 = next(r for r in rows if r["workers"] == 2 and r["env"] == "default")
    return {**a, "rows": rows, "parallel_efficiency": default2["efficiency"]}


def print_case4(res: dict) -> None:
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


def case5(args, batch: dict | None) -> dict:
    t_end = 2.0 if args.quick else 20.0
    single = run_child("single", {"t_end": t_end})
    single.pop("stderr")
    out = {"t_end": t_end, "single": single}
    if batch is None:
        batch = run_child("batch", {"runs": 8, "t_end": t_end, "seed": 6, "workers": 2})
    else:
        batch = next(r for r in batch["rows"] if r["workers"] == 2 and r["env"] == "default")
    out["batch"] = {k: batch[k] for k in ("runs", "workers", "rss_self_mb", "rss_workers_mb", "rss_total_sampled_mb")}
    return out


def print_case5(res: dict) -> None:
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


# ---------------------------------------------------------------------------
# targets and main
# ---------------------------------------------------------------------------


def headline(results: dict) -> dict:
    """The values the targets are about, where the selected cases measured them."""
    out = {}
    for eta, key in (("0.0001", "eta1e-4"), ("0", "eta0")):
        block = results.get("case1", {}).get("runs", {}).get(eta)
        if block:
            by = {r["method"]: r for r in block["results"]}
            out[f"swing_{key}_wall_s"] = (by["cableswing"]["wall_s"], False)
            for name, r in by.items():
                if name in BASELINES:
                    out[f"ratio_{name}_{key}"] = (None if r["failed"] else r["ratio"], r["ratio_is_lower_bound"])
                    if "cableswing-tight" in by and not r["failed"]:
                        tight = by["cableswing-tight"]
                        out[f"tight_ratio_{name}_{key}"] = (r["wall_s"] / tight["wall_s"], r["ratio_is_lower_bound"])
    gen = {r["n"]: r["model_s"] for r in results.get("case3", {}).get("rows", [])}
    if 10 in gen:
        out["generation_n10_s"] = (gen[10], False)
    if "case4" in results:
        out["parallel_efficiency"] = (results["case4"]["parallel_efficiency"], False)
    return out


def print_targets(results: dict) -> None:
    vals = headline(results)
    short = " (quick mode: t_end shortened, not the targets' conditions)" if results["quick"] else ""
    say(f"\n== targets (issue 6){short} ==")
    say(f"{'target':48} {'limit':>8} {'measured':>10}  met")
    for key, label, limit, op in TARGETS:
        if key not in vals:
            say(f"{label:48} {op + ' ' + format(limit, 'g'):>8} {'-':>10}  not measured")
            continue
        v, lower = vals[key]
        if v is None:
            say(f"{label:48} {op + ' ' + format(limit, 'g'):>8} {'-':>10}  baseline failed (see case 1)")
            continue
        met = v < limit if op == "<" else v >= limit
        shown = f"{100 * v:.0f} %" if key == "parallel_efficiency" else f"{v:.3g}"
        verdict = "yes" if met else ("no" if not lower else "not decided (lower bound)")
        if op == "<":
            miss = f" ({v / limit:.2g}x the limit)" if not met else ""
        else:
            miss = f" ({v / limit:.2g} of the limit)" if not met and not lower else ""
        say(f"{label:48} {op + ' ' + format(limit, 'g'):>8} {('> ' if lower else '') + shown:>10}  {verdict}{miss}")
    say(
        "no target; speed-up over the baselines at eta = 0, and over each baseline of the runtime at rtol 1e-8, "
        "atol 1e-12 (tight: about the baselines' accuracy at rtol 1e-6, see case 1's error column):"
    )
    for key in sorted(k for k in vals if (k.startswith("ratio") and k.endswith("eta0")) or k.startswith("tight")):
        v, lower = vals[key]
        shown = "failed" if v is None else ("> " if lower else "") + f"{v:.3g}"
        say(f"  {key:46} {'':>8} {shown:>10}")


def _jsonable(x):
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, np.generic):
        return x.item()
    return str(x) if isinstance(x, Path) else x


def _baselines(text: str) -> list[str]:
    names = [x for x in text.split(",") if x]
    bad = [x for x in names if x not in BASELINES]
    if bad:
        raise argparse.ArgumentTypeError(f"unknown baselines {bad}; choose from {', '.join(BASELINES)}")
    return names


def parse_args(argv=None) -> argparse.Namespace:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cases", default="1,2,3,4,5,6,7", help="comma-separated case numbers (default: all)")
    ap.add_argument("--quick", action="store_true", help="smoke run: short t_end, few n, small batch, budget <= 60 s")
    ap.add_argument("--budget", type=float, default=900.0, help="wall-time budget of each baseline run [s]")
    ap.add_argument("--repeat", type=int, default=3, help="runs of each fast simulation (the best counts)")
    ap.add_argument(
        "--ns",
        default=None,
        type=lambda s: [int(x) for x in s.split(",")],
        help="n for case 2 (default 2,4,8,12,16,24; 2,4 with --quick)",
    )
    ap.add_argument("--batch", type=int, default=256, help="parameter sets in case 4")
    ap.add_argument(
        "--baselines",
        default=",".join(BASELINES),
        type=_baselines,
        help=f"case 1's baselines, of {', '.join(BASELINES)} (default: all)",
    )
    ap.add_argument(
        "--no-compile",
        dest="compile",
        action="store_false",
        help="case 2: skip the first-time compile of each model (into an empty cache)",
    )
    ap.add_argument(
        "--no-blas-variant",
        dest="blas_variant",
        action="store_false",
        help="cases 2 and 4: skip the runs with OPENBLAS_NUM_THREADS=1",
    )
    ap.add_argument(
        "--out",
        type=Path,
        default=None,
        help="JSON results (default results/bench.json, results/bench-quick.json with --quick)",
    )
    ap.add_argument("--child", nargs=2, metavar=("TASK", "JSON"), help=argparse.SUPPRESS)
    return ap.parse_args(argv)


def main(argv=None) -> int:
    args = parse_args(argv)
    # targets.py and time_to_accuracy.py import this module as ``bench``: let them share this one (run as
    # __main__), with the scipy runs it has cached, rather than a second copy
    sys.modules.setdefault("bench", sys.modules[__name__])
    import targets
    import time_to_accuracy

    if args.child:
        task, payload = args.child
        tasks = {"batch": child_batch, "single": child_single, "prepare": child_prepare, "fast": child_fast}
        print(json.dumps(tasks[task](json.loads(payload))))
        return 0
    cases = sorted({int(c) for c in args.cases.split(",")})
    out = args.out or ROOT / "results" / ("bench-quick.json" if args.quick else "bench.json")
    results = {"machine": machine(), "quick": args.quick, "args": {k: v for k, v in vars(args).items() if k != "child"}}
    say(
        f"cableswing benchmarks, cases {cases}{' (quick)' if args.quick else ''}: {results['machine']['cpu']}, "
        f"{results['machine']['cores']} cores, load {results['machine']['loadavg_start'][0]:.2f}"
    )
    printers = {
        1: print_case1,
        2: print_case2,
        3: print_case3,
        4: print_case4,
        5: print_case5,
        6: targets.print_case6,
        7: time_to_accuracy.print_curve,
    }
    runners = {1: case1, 2: case2, 3: case3, 4: case4, 6: targets.case6, 7: time_to_accuracy.curve}
    tic = time.perf_counter()
    for c in cases:
        t0 = time.perf_counter()
        if c == 5:
            res = case5(args, results.get("case4"))
        else:
            res = runners[c](args)
        res["wall_s"], res["loadavg_end"] = time.perf_counter() - t0, os.getloadavg()
        results[f"case{c}"] = res
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(json.dumps(_jsonable(results), indent=1))
    say("\n" + "=" * 100)
    for c in cases:
        printers[c](results[f"case{c}"])
    print_targets(results)
    results["wall_s"] = time.perf_counter() - tic
    out.write_text(json.dumps(_jsonable(results), indent=1))
    say(f"\n(benchmark wall {results['wall_s'] / 60:.1f} min; results in {out})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
