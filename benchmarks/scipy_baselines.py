"""The scipy baselines: scipy's RK45 and Radau on the runtime's own equations, evaluated from Python with numpy.

:class:`NumpyReducedODE` is the full model's reduced ODE, :class:`CondensedNumpyODE` the condensed model's;
:func:`run_baseline` steps a scipy solver on either as ``solve_ivp`` would, from the runtime's start state and
restarted at the actuation's break points, stopped by a wall-time budget. ``swing_baselines`` (case 1) and
``targets`` (case 6) run them beside the runtime; benchmarks/README.md says how they are built.
"""

from __future__ import annotations

import argparse
import json
import time

import casadi as ca
import numpy as np

from cableswing import Scenario
from cableswing.core import condensed
from cableswing.core import reduced_ode as reduced
from cableswing.core.initial_state import initial_state
from cableswing.core.model import Model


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
LABELS = {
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


class CondensedNumpyODE:
    """The condensed model's equations for the scipy baselines: y = (pose, pose_d), 12 states.

    ``condensed_ode`` and its Jacobian, uncompiled (SX, CasADi's virtual machine), called through the buffer
    interface as :class:`NumpyReducedODE` calls the full model's; the 6 x 6 solve is inside the expression (as in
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


def baseline_names(text: str) -> list[str]:
    """The comma-separated ``--baselines``, each a key of BASELINES."""
    names = [x for x in text.split(",") if x]
    bad = [x for x in names if x not in BASELINES]
    if bad:
        raise argparse.ArgumentTypeError(f"unknown baselines {bad}; choose from {', '.join(BASELINES)}")
    return names
