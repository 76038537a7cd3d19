"""Time integration: the reduced ODE with CVODES and the index-1 DAE with IDAS (MODEL.md section 6).

Both paths take the same inputs, a loaded model, a parameter vector, an
actuation function t -> (l, v, a) with its break points, and return the same
:class:`Trajectory`: q, qd, qdd and the tensions lam on the output grid.

ODE (linear constraints only): q = Phi p1 + W l(t) with Phi, W from the
constant Jacobian G = [G0 G1] (G0 = the dependent coordinates' columns, one
per cable, diagonal); Phi^T M Phi p1dd = Phi^T (Q - M W a). The reduced mass
matrix is factorised numerically at each evaluation (CasADi's sparse LDL),
never inverted symbolically; the right-hand side and its exact Jacobian come
compiled from runtime/reduced.py, with the actuator work and the dissipated
energy as two extra states. CVODES runs BDF (Newton, LAPACK LU) when the
cables are damped and Adams (fixed point) when they are not (:func:`ode_scheme`).
Tensions from the dependent rows of M qdd = Q + G^T lam.

DAE (both variants): x = (q, qd), z = (qdd, lam) with
M qdd - Q - G^T lam = 0 and G qdd + gamma + 2 zeta w g_dot + w^2 g = 0
(Baumgarte's stabilisation of the position and velocity constraints).

Integration stops and restarts at every break point of the actuation, and
otherwise in chunks of at most 5 s of simulated time (for the progress bar);
equal chunks share one integrator object.
"""
from __future__ import annotations

import time as _time
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from .model import Model
from .reduced import WORK_SCALE, independent, reduced_functions

METHODS = ("ode", "dae")
STARTS = ("impulsive", "translate")


class SolverError(RuntimeError):
    """The integrator failed; the message says when and why."""


class SlackCableError(RuntimeError):
    """A cable tension went negative: the model (taut cables) no longer holds."""


@dataclass
class SolverOptions:
    method: str = "ode"
    rtol: float = 1e-6
    atol: float = 1e-9
    dt: float = 0.01
    max_steps: int = 100000
    max_step: float = 0.0  # s; 0: no limit
    baumgarte_w: float = 20.0
    baumgarte_zeta: float = 1.0
    on_slack: str = "error"
    #: CVODES's scheme: "bdf", "adams" or "auto" (see :func:`ode_scheme`)
    scheme: str = "auto"
    #: evaluate the reduced ODE from compiled C (runtime/compiled.py); False: CasADi's virtual machine
    compiled: bool = True


@dataclass
class Trajectory:
    time: np.ndarray
    q: np.ndarray  # (K, n_q)
    qd: np.ndarray
    qdd: np.ndarray
    tension: np.ndarray  # (K, m)
    wall_s: float
    n_steps: int
    method: str
    stats: dict = field(default_factory=dict)
    #: (K, 2): int_0^t sum_i F_i v_i dt [J] and int_0^t 2 D dt [J], integrated with the states
    work: np.ndarray | None = None


def _sym_inputs(model: Model):
    return ca.SX.sym("t"), ca.SX.sym("p", len(model.p_names))


def _power_function(model: Model, actuation: ca.Function) -> ca.Function:
    """(t, q, qd, qdd, lam, p) -> (sum_i F_i v_i, 2 D): integrated as quadratures for the energy balance."""
    t, p = _sym_inputs(model)
    q, qd, qdd = (ca.SX.sym(k, model.n_q) for k in ("q", "qd", "qdd"))
    lam = ca.SX.sym("lam", model.m)
    l, v, a = actuation(t)
    force = model["actuator_force"](q, qd, l, v, a, p, qdd, lam)
    D = model["dissipation"](q, qd, l, v, a, p)
    return ca.Function("power", [t, q, qd, qdd, lam, p], [ca.vertcat(ca.dot(force, v), 2 * D)])


def _ode_problem(model: Model, actuation: ca.Function, compiled: bool = True, n_theta: int = 0) -> dict:
    """The CVODES problem: the (compiled) reduced ODE with this run's actuation; parameters (p, theta, t0).

    Integrator time is local to a chunk, t = tau + t0 with t0 a parameter, so that one integrator
    serves many chunks. With ``n_theta`` > 0 the actuation is ``(t, theta) -> (l, v, a)`` (profile
    parameters as symbols, for sensitivities).
    """
    fns = reduced_functions(model, compiled=compiled)
    nx = fns["reduced_ode"].size1_in(0)
    tau, t0, th = ca.MX.sym("tau"), ca.MX.sym("t0"), ca.MX.sym("theta", n_theta)
    x, p = ca.MX.sym("x", nx), ca.MX.sym("p", len(model.p_names))
    l, v, a = actuation(tau + t0, th) if n_theta else actuation(tau + t0)
    return {"t": tau, "x": x, "p": ca.vertcat(p, th, t0), "ode": fns["reduced_ode"](x, l, v, a, p)}


def ode_scheme(model: Model, p, scheme: str = "auto") -> str:
    """CVODES's multistep scheme: BDF with Newton's method, or Adams with fixed-point iteration.

    "auto" takes Adams when every cable's eta is 0 and BDF otherwise. Without damping nothing is stiff: every
    eigenvalue is on the imaginary axis and the error test makes any method resolve the fastest excited cable
    mode, so BDF's Newton iterations, Jacobians and factorisations buy no longer steps (paper-swing n = 10:
    Adams 2.0 s, BDF 3.5 s). Kelvin-Voigt damping puts eigenvalues -eta w^2 / 2 far out on the real axis,
    and there Adams' stability bound makes it 15 times slower than BDF (measured, eta = 1e-4 s).
    """
    if scheme not in ("auto", "bdf", "adams"):
        raise ValueError(f"solver.scheme must be 'auto', 'bdf' or 'adams', got {scheme!r}")
    if scheme != "auto":
        return scheme
    eta = [float(v) for k, v in zip(model.p_names, p) if k.startswith("eta_")]
    return "adams" if not any(eta) else "bdf"


def _dae_functions(model: Model, actuation: ca.Function, opts: SolverOptions):
    tau, t0, p = ca.SX.sym("tau"), ca.SX.sym("t0"), ca.SX.sym("p", len(model.p_names))
    t = tau + t0  # chunk-local integrator time, as in the ODE
    n, m = model.n_q, model.m
    q, qd = ca.SX.sym("q", n), ca.SX.sym("qd", n)
    qdd, lam = ca.SX.sym("qdd", n), ca.SX.sym("lam", m)
    l, v, a = actuation(t)
    args = (q, qd, l, v, a, p)
    M, Q = model["mass_matrix"](*args), model["generalized_forces"](*args)
    G, gamma = model["constraint_jacobian"](*args), model["constraint_acceleration_bias"](*args)
    g, g_dot = model["constraint"](*args), model["constraint_rate"](*args)
    w, zeta = opts.baumgarte_w, opts.baumgarte_zeta
    alg = ca.vertcat(M @ qdd - Q - G.T @ lam, G @ qdd + gamma + 2 * zeta * w * g_dot + w**2 * g)
    quad = _power_function(model, actuation)(t, q, qd, qdd, lam, p)
    return {"t": tau, "x": ca.vertcat(q, qd), "z": ca.vertcat(qdd, lam), "p": ca.vertcat(p, t0),
            "ode": ca.vertcat(qd, qdd), "alg": alg, "quad": quad}


def _segments(t_end: float, dt: float, breaks, chunk: float = 5.0):
    """Output grid, and chunks (start, local output times) that end at every break point.

    Chunks are at most ``chunk`` long so that progress can be shown; chunks of
    equal length share one integrator. Every restart costs steps (the multistep
    method starts again at order 1): paper-swing, eta = 1e-4 s, takes 25029 steps
    in 1 s chunks, 22356 in 5 s chunks and 20232 in one.
    """
    grid = np.round(np.arange(0.0, t_end + 0.5 * dt, dt), 12)
    t_last = float(grid[-1])
    cuts = set(np.round(np.arange(0.0, t_last, chunk), 12)) | {round(b, 12) for b in breaks if 0 < b < t_last}
    cuts = sorted(cuts | {t_last})
    segs = []
    for t0, t1 in zip(cuts[:-1], cuts[1:]):
        inner = grid[(grid > t0 + 1e-12) & (grid < t1 - 1e-12)]
        segs.append((t0, np.round(np.concatenate([inner, [t1]]) - t0, 12)))
    return grid, segs


def _integrator_opts(opts: SolverOptions, kind: str, scheme: str | None = None) -> dict:
    out = {"reltol": opts.rtol, "abstol": opts.atol, "max_num_steps": opts.max_steps}
    if opts.max_step > 0:
        out["max_step_size"] = opts.max_step
    if kind == "cvodes" and scheme == "adams":
        out.update(linear_multistep_method="adams", nonlinear_solver_iteration="functional")
    elif kind == "cvodes":
        # the Newton matrix I - gamma J is dense (Mr^-1 couples every reduced coordinate): LAPACK's dense LU
        # factorises it in 0.6 of CSparse's time (measured, paper-swing n = 10, eta = 1e-4 s)
        out.update(linear_multistep_method="bdf", linear_solver="lapacklu")
    if kind == "idas":
        # qdd and lam are functions of (q, qd) (index 1); holding them to the error test as well fails
        # Newton's convergence or takes too many steps at tight tolerances (measured: IDA_CONV_FAIL at
        # rtol 1e-10 on paper-swing n = 10), while controlling only (q, qd) gives tensions within 7e-8
        out["suppress_algebraic"] = True
    return out


def _call_chunk(F, kind, dae, tout, opts, args, xdot):
    """One chunk; IDAS's consistency search (IDACalcIC) can fail on values that are consistent already
    to round-off, in which case the chunk restarts from them as given. Returns the result and the
    integrator that produced it (for its statistics)."""
    try:
        return F(**args), F
    except RuntimeError as exc:
        if kind != "idas" or "IDACalcIC" not in str(exc):
            raise
    given = dict(_integrator_opts(opts, kind), calc_ic=False, init_xdot=list(xdot))
    G = ca.integrator("chunk_restart", kind, dae, 0.0, list(tout), given)
    return G(**args), G


def _run_segments(kind: str, dae: dict, x0, p, grid, segs, opts: SolverOptions, progress=None, restart=None,
                  scheme: str | None = None):
    """Integrate chunk by chunk; returns states (and, for the DAE, algebraic states) on the grid.

    For the DAE, ``restart(t, x) -> (z, xdot)`` gives the consistent algebraic states and state
    derivatives at t. qdd and lam jump where the actuator acceleration does, so every chunk starts from
    them, and a chunk's last sample records them too: at a break point the output is the right-hand
    limit, as on the ODE path.
    """
    x = np.asarray(x0, float)
    xs, qs, q_off = [x], [np.zeros(2)], np.zeros(2)
    zs = [restart(0.0, x)[0]] if restart else None
    steps, stats, wall, cache = 0, {}, 0.0, {}
    for t0, tout in segs:
        key = tuple(tout)
        if key not in cache:
            cache[key] = ca.integrator("chunk", kind, dae, 0.0, list(tout), _integrator_opts(opts, kind, scheme))
        F = cache[key]
        args = {"x0": x, "p": np.concatenate([p, [t0]])}
        xdot = None
        if restart:
            args["z0"], xdot = restart(t0, x)
        tic = _time.perf_counter()
        try:
            res, used = _call_chunk(F, kind, dae, tout, opts, args, xdot)
        except RuntimeError as exc:
            raise SolverError(f"{kind.upper()} failed between t = {t0:g} s and t = {t0 + tout[-1]:g} s: "
                              f"{str(exc).splitlines()[-1]}") from None
        wall += _time.perf_counter() - tic
        st = used.stats()
        steps += int(st.get("nsteps", 0))
        for k in ("nfevals", "nlinsetups", "netfails", "nniters"):
            stats[k] = stats.get(k, 0) + int(st.get(k, 0))
        X = np.asarray(res["xf"]).reshape(len(x), -1)
        on_grid = np.isin(np.round(tout + t0, 12), grid)
        if "quad" in dae:
            W = np.asarray(res["qf"]).reshape(2, -1) + q_off[:, None]
            qs += list(W[:, on_grid].T)
            q_off = W[:, -1]
        xs += list(X[:, on_grid].T)
        x = X[:, -1]
        if restart:
            Z = np.asarray(res["zf"]).reshape(-1, X.shape[1])
            Z[:, -1] = restart(t0 + tout[-1], x)[0]
            zs += list(Z[:, on_grid].T)
        if progress is not None:
            progress.update(float(tout[-1]))
    if "quad" in dae:
        stats["work"] = np.array(qs)
    return np.array(xs), (np.array(zs) if restart else None), wall, steps, stats


def _check_slack(tr: Trajectory, on_slack: str) -> None:
    bad = np.argwhere(tr.tension < 0)
    if bad.size and on_slack == "error":
        k, i = bad[0]
        raise SlackCableError(f"cable {i + 1} went slack at t = {tr.time[k]:.4g} s (tension "
                              f"{tr.tension[k, i]:.4g} N): the taut-cable model no longer holds. Reduce the "
                              "excitation, or set solver.on_slack = 'record' to record and continue")


def integrate_ode(model: Model, p, actuation: ca.Function, breaks, t_end: float,
                  q0, qd0, opts: SolverOptions, progress=None) -> Trajectory:
    dae = _ode_problem(model, actuation, opts.compiled)
    ind = independent(model)
    x0 = np.concatenate([np.asarray(q0)[ind], np.asarray(qd0)[ind], np.zeros(2)])
    grid, segs = _segments(t_end, opts.dt, breaks)
    scheme = ode_scheme(model, p, opts.scheme)
    X, _, wall, steps, stats = _run_segments("cvodes", dae, x0, p, grid, segs, opts, progress, scheme=scheme)
    stats["scheme"] = scheme
    stats["work"] = X[:, -2:] / WORK_SCALE
    K = len(grid)
    l, v, a = actuation.map(K)(grid)
    post = reduced_functions(model, compiled=opts.compiled)["reduced_outputs"].map(K)
    q, qd, qdd, lam = (np.asarray(r).T for r in post(X.T, l, v, a, ca.repmat(ca.DM(p), 1, K)))
    tr = Trajectory(grid, q, qd, qdd, lam, wall, steps, "ode", stats, stats.pop("work"))
    _check_slack(tr, opts.on_slack)
    return tr


def consistent_accelerations(model: Model, p, q, qd, l, v, a):
    """qdd and lam of M qdd = Q + G^T lam, G qdd + gamma = 0 at one state."""
    args = (q, qd, l, v, a, p)
    M = np.asarray(model["mass_matrix"](*args))
    Q = np.asarray(model["generalized_forces"](*args)).ravel()
    G = np.asarray(model["constraint_jacobian"](*args))
    gamma = np.asarray(model["constraint_acceleration_bias"](*args)).ravel()
    m = model.m
    K = np.block([[M, -G.T], [G, np.zeros((m, m))]])
    sol = np.linalg.solve(K, np.concatenate([Q, -gamma]))
    return sol[:model.n_q], sol[model.n_q:]


def integrate_dae(model: Model, p, actuation: ca.Function, breaks, t_end: float,
                  q0, qd0, opts: SolverOptions, progress=None) -> Trajectory:
    dae = _dae_functions(model, actuation, opts)
    x0 = np.concatenate([q0, qd0])
    grid, segs = _segments(t_end, opts.dt, breaks)
    n = model.n_q

    def restart(t, x):
        l, v, a = (np.asarray(y).ravel() for y in actuation(t))
        qdd, lam = consistent_accelerations(model, p, x[:n], x[n:], l, v, a)
        return np.concatenate([qdd, lam]), np.concatenate([x[n:], qdd])

    X, Z, wall, steps, stats = _run_segments("idas", dae, x0, p, grid, segs, opts, progress, restart)
    tr = Trajectory(grid, X[:, :n], X[:, n:], Z[:, :n], Z[:, n:], wall, steps, "dae", stats, stats.pop("work"))
    _check_slack(tr, opts.on_slack)
    return tr


def impulsive_velocities(model: Model, q0, l0, v0, p):
    """qd of least kinetic energy with G qd + dg/dl v = 0: [M G^T; G 0] [qd; mu] = [0; b], b = -g_dot(qd = 0).

    Works on numbers and on CasADi expressions alike (sensitivities differentiate it).
    """
    n, m = model.n_q, model.m
    zq, zm = ca.DM.zeros(n), ca.DM.zeros(m)
    G = model["constraint_jacobian"](q0, zq, l0, v0, zm, p)
    b = -model["constraint_rate"](q0, zq, l0, v0, zm, p)
    M = model["mass_matrix"](q0, zq, l0, v0, zm, p)
    K = ca.vertcat(ca.horzcat(M, G.T), ca.horzcat(G, ca.DM.zeros(m, m)))
    return ca.solve(K, ca.vertcat(zq, b))[:n]


def initial_velocities(model: Model, p, q0, l0, v0, start: str = "impulsive") -> np.ndarray:
    """Velocities consistent with G qd + dg/dl v(0) = 0 (MODEL.md section 7).

    ``impulsive``: those of least kinetic energy (the state just after an
    impulsive start from rest); ``translate``: cables at constant strain
    (modal rates zero) and the platform moving with the actuators.
    """
    if start not in STARTS:
        raise ValueError(f"solver.start must be one of {STARTS}, got {start!r}")
    n, m = model.n_q, model.m
    zq = np.zeros(n)
    zm = np.zeros(m)
    G = np.asarray(model["constraint_jacobian"](q0, zq, l0, v0, zm, p))
    b = -np.asarray(model["constraint_rate"](q0, zq, l0, v0, zm, p)).ravel()  # G qd = b
    if not np.any(b):
        return zq
    if start == "impulsive":
        return np.asarray(impulsive_velocities(model, q0, l0, v0, p)).ravel()
    Gp = G[:, -6:]
    pose_d, *_ = np.linalg.lstsq(Gp, b, rcond=None)
    if np.linalg.norm(Gp @ pose_d - b) > 1e-9 * np.linalg.norm(b):
        raise ValueError("start = 'translate' is inconsistent for this actuation: the platform cannot move with "
                         f"actuator rates v(0) = {np.round(v0, 6).tolist()} m/s without stretching the cables; "
                         "use start = 'impulsive'")
    qd = zq.copy()
    qd[-6:] = pose_d
    return qd


def integrate(model: Model, p, actuation: ca.Function, breaks, t_end: float, q0, qd0,
              opts: SolverOptions, progress=None) -> Trajectory:
    """Integrate from (q0, qd0) at t = 0 to t_end; ``progress`` is a tqdm-like bar in seconds of simulated time."""
    if opts.method not in METHODS:
        raise ValueError(f"solver.method must be one of {METHODS}, got {opts.method!r}")
    if opts.method == "ode" and model.constraint != "linear":
        raise ValueError("the ODE path needs the linear constraints (the exact variant has no ODE "
                         "reduction): set solver.method = 'dae' or model.constraint = 'linear'")
    fn = integrate_ode if opts.method == "ode" else integrate_dae
    return fn(model, np.asarray(p, float), actuation, breaks, t_end, np.asarray(q0, float),
              np.asarray(qd0, float), opts, progress)
