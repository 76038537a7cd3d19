"""The DAE path: IDAS on the index-1 DAE of either constraint variant (docs/model.md section 6).

x = (q, qd), z = (qdd, lam) with M qdd - Q - G^T lam = 0 and
G qdd + gamma + 2 zeta w g_dot + w^2 g = 0 (Baumgarte's stabilisation of the
position and velocity constraints; w and zeta are solver settings). Kept
beside the reduced ODE to cross-check the reduction; the only path for the
exact constraints.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from ..config.sections import SolverSection
from .initial_state import consistent_accelerations
from .integration_loop import Trajectory, integrator_options, output_segments, run_chunks
from .model import Model
from .slack import assess


def _sym_inputs(model: Model):
    return ca.SX.sym("t"), ca.SX.sym("p", len(model.p_names))


def power_function(model: Model, actuation: ca.Function) -> ca.Function:
    """(t, q, qd, qdd, lam, p) -> (sum_i F_i v_i, 2 D, max(0, -lam)^2): quadratures of the energy balance and slack."""
    t, p = _sym_inputs(model)
    q, qd, qdd = (ca.SX.sym(k, model.n_q) for k in ("q", "qd", "qdd"))
    lam = ca.SX.sym("lam", model.m)
    l, v, a = actuation(t)
    force = model["actuator_force"](q, qd, l, v, a, p, qdd, lam)
    D = model["dissipation"](q, qd, l, v, a, p)
    # the slack integrals max(0, -lam_i)^2 of cableswing.core.slack ride along with the energies
    return ca.Function("power", [t, q, qd, qdd, lam, p], [ca.vertcat(ca.dot(force, v), 2 * D, ca.fmax(0, -lam) ** 2)])


def dae_problem(model: Model, actuation: ca.Function, opts: SolverSection):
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
    quad = power_function(model, actuation)(t, q, qd, qdd, lam, p)
    return {
        "t": tau,
        "x": ca.vertcat(q, qd),
        "z": ca.vertcat(qdd, lam),
        "p": ca.vertcat(p, t0),
        "ode": ca.vertcat(qd, qdd),
        "alg": alg,
        "quad": quad,
    }


def algebraic_abstol(model: Model, dae: dict, x, z, p, atol: float) -> np.ndarray:
    """IDAS's absolute tolerances for z = (qdd, lam): atol, raised to each block's round-off level.

    With suppress_algebraic, z's tolerances enter only Newton's convergence test (weighted RMS norm of the
    correction <= 0.33), which cannot pass while they lie below the round-off in z itself (SUNDIALS: atol
    is a component's noise level). The enriched basis' xi is nearly a combination of the sines (cable mass
    matrix cond 1.6e6 at n = 8, 17 for the paper basis), so round-off in the forces (~3e4 N) moves its
    modal accelerations by 2e-8 m/s^2 (n = 8) to 6e-8 (n = 12). With atol = 1e-9 the correction at the
    exact solution measured 0.1-0.8 (n = 8) and up to 2 (n = 12), against 4e-4 for the paper basis: IDAS
    stopped with IDA_CONV_FAIL (n = 8 at t = 5 s, n = 10 before 1 s; at rtol 1e-10, atol 1e-12 n = 8 and
    12 within 1 s); scaling lam (whose round-off is 1e-10 of its weight) did not help. The level is
    Skeel's componentwise bound eps |J_z^-1| (|J_x| |x| + |J_z| |z|) at the start, the largest in each
    block (one cable's modes, the platform, the tensions): along 20 s of paper-swing it stayed 3 to 4
    times above the round-off measured at the exact solution. (q, qd) keep atol, so the error test, and
    with it the accuracy, is unchanged.
    """
    J = ca.Function(
        "alg_jacobians",
        [dae["x"], dae["z"], dae["p"], dae["t"]],
        [ca.jacobian(dae["alg"], dae["x"]), ca.jacobian(dae["alg"], dae["z"])],
    )
    Jx, Jz = (np.asarray(ca.DM(j)) for j in J(x, z, p, 0.0))
    terms = np.abs(Jx) @ np.abs(x) + np.abs(Jz) @ np.abs(z)
    noise = np.abs(np.linalg.inv(Jz)) @ (np.finfo(float).eps * terms)
    n, m = model.n_q, model.m
    out = np.full(len(z), float(atol))
    for b in [model.cable_block(i) for i in range(m)] + [slice(m * model.n_b, n), slice(n, n + m)]:
        out[b] = max(atol, float(noise[b].max()))
    return out


def integrate_dae(
    model: Model, p, actuation: ca.Function, breaks, t_end: float, q0, qd0, opts: SolverSection, progress=None
) -> Trajectory:
    dae = dae_problem(model, actuation, opts)
    x0 = np.concatenate([q0, qd0])
    grid, segs = output_segments(t_end, opts.dt, breaks)
    n = model.n_q

    def restart(t, x):
        l, v, a = (np.asarray(y).ravel() for y in actuation(t))
        qdd, lam = consistent_accelerations(model, p, x[:n], x[n:], l, v, a)
        return np.concatenate([qdd, lam]), np.concatenate([x[n:], qdd])

    z_atol = algebraic_abstol(model, dae, x0, restart(0.0, x0)[0], np.concatenate([p, [0.0]]), opts.atol)
    abstolv = [float(v) for v in np.concatenate([np.full(len(x0), opts.atol), z_atol])]
    X, Z, wall, steps, stats = run_chunks(
        "idas", dae, x0, p, grid, segs, opts, progress, restart, extra={"abstolv": abstolv}
    )
    quads = stats.pop("work")
    tr = Trajectory(grid, X[:, :n], X[:, n:], Z[:, :n], Z[:, n:], wall, steps, "dae", stats, quads[:, :2], quads[:, 2:])
    probe = dict(integrator_options(opts, "idas"), abstolv=abstolv)
    assess(tr, opts.on_slack, X, _advance(dae, probe, p, restart))
    return tr


def _advance(dae: dict, options: dict, p, restart):
    """advance(t0, x0, tau) of :mod:`cableswing.core.slack` on the DAE."""

    def advance(t0, x0, tau):
        F = ca.integrator("slack_probe", "idas", dae, 0.0, [tau], options)
        z0, _ = restart(t0, x0)
        res = F(x0=x0, z0=z0, p=np.concatenate([p, [t0]]))
        x = np.asarray(res["xf"]).ravel()
        lam = restart(t0 + tau, x)[0][len(x) // 2 :]
        return np.asarray(res["qf"]).ravel()[2:], lam

    return advance
