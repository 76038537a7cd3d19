"""The motion-design optimal control problem: direct multiple shooting, fixed-step RK4, IPOPT through CasADi.

Decision: each free actuator's jerk, constant on N equal intervals of [0, T_s]
(T_s itself too when the time is minimised), so its (l, v, a) is exact and C2
(:mod:`cableswing.analysis.actuator_chain`); the plant's state at the N + 1
nodes. Each interval's plant response comes from ``substeps`` RK4 steps of the
plant's ODE with the actuators' exact (l, v, a) at every stage, one
``ca.Function`` mapped over the intervals; the shooting gaps are equality
constraints. CasADi differentiates it all exactly (IPOPT's exact Hessian).
The limits on l, v and the tensions hold at the nodes, or with ``dense`` also
at the end of every RK4 substep, each bound tightened by its ``backoff``
(:mod:`cableswing.analysis.dense_replay` decides both).

Why multiple shooting with RK4 and not collocation: the plant is 12 smooth,
lightly coupled states whose fastest mode (5.3 Hz) is resolved by RK4 at
h = 5 ms to 1e-6 of its phase per period; collocation at the same accuracy
needs as many points, each one a set of NLP variables, where shooting keeps
the substeps inside the interval function (measured on paper-swing-start,
see docs/model.md "Motion design").

Objective (weights of the goal):
- ``residual``: the free oscillation left at T_s, 1/2 dx^T W dx with dx the
  gap from the target's steady periodic swing, divided by the same energy of
  the start's gap (so 1 means as much ringing as starting the swing at once);
- ``peak_tension``: the largest tension over [0, T_s] above the static one,
  divided by the static tension; ``tension_range``: the largest minus the
  smallest, also divided by it;
- ``time``: T_s divided by its upper bound.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from ..config.goals import Goal, GoalSolverSection
from ..core.motion_plant import Plant
from ..errors import CableswingError
from .actuator_chain import chain_step, node_states

#: IPOPT from a neighbouring optimum: a small barrier parameter, so that the start is not pushed off the
#: bounds it already touches (measured on paper-swing-min-time: at IPOPT's default mu_init = 0.1 the re-solves
#: took 72 and 64 iterations, more than the first solve's 41)
WARM_OPTIONS = {"ipopt.mu_init": 1e-4, "ipopt.warm_start_init_point": "yes"}


class OptimizationError(CableswingError, RuntimeError):
    """IPOPT did not find an optimum: the message carries its return status."""


@dataclass
class Problem:
    """One motion-design problem on a plant; s are (n_act, 3) arrays of (l, v, a)."""

    plant: Plant
    x_start: np.ndarray
    s_start: np.ndarray
    x_join: np.ndarray
    s_join: np.ndarray
    t_s: float
    free: list
    limits: list  # the goal's Limits per actuator
    tension: tuple = (-np.inf, np.inf)
    weights: dict = field(default_factory=lambda: {"residual": 1.0})
    t_min: float | None = None  # the time is a decision in [t_min, t_s] when weights["time"] > 0
    residual_max: float = np.inf  # J
    intervals: int = 40
    substeps: int = 6
    solver: GoalSolverSection = field(default_factory=GoalSolverSection)
    expand: bool = False
    free_start: bool = False  # the free actuators start from rest anywhere in their stroke
    #: the limits on l, v and the tensions also at every RK4 substep, not only at the nodes
    dense: bool = False
    #: other models the motion must also leave without ringing (robustness): each a :class:`Sample` with the
    #: same static states as ``plant`` (its frequencies scaled by its masses); the residual term is their mean
    others: list = field(default_factory=list)
    #: how far each bound is tightened: "tension_low", "tension_high" (N, per cable), "stroke_low",
    #: "stroke_high" (m), "velocity" (m/s), "residual" (J); see :mod:`cableswing.analysis.dense_replay`
    backoff: dict = field(default_factory=dict)

    @classmethod
    def for_goal(cls, goal: Goal, plant: Plant, states: dict, free: list, t_min: float, others: list) -> Problem:
        """The problem of a goal on ``plant``: its limits (the same for every actuator), transcription, weights,
        solver section and free_start; ``states`` holds x_start, s_start, x_join and s_join, ``free`` the free
        actuators' indices, ``others`` the robust :class:`Sample` models."""
        lim = goal.limits
        return cls(
            plant=plant,
            **states,
            t_s=goal.t_s,
            free=free,
            limits=[lim] * plant.n_act,
            tension=lim.tension,
            # only the weights' ratios define the optimum, and IPOPT's tolerances are absolute on the
            # objective: measured, residual weight 1e-300 stopped at 0.66 J of ringing against 8e-8 J at 1,
            # and 1e300 failed in its first step
            weights={k: w / max(goal.weights.values()) for k, w in goal.weights.items()},
            t_min=t_min,
            residual_max=lim.residual,
            intervals=goal.intervals,
            substeps=goal.substeps,
            solver=goal.solver,
            free_start=goal.free_start,
            others=others,
        )

    @property
    def free_time(self) -> bool:
        return self.weights.get("time", 0.0) > 0

    def energy_scale(self) -> float:
        return max(self.plant.energy(self.x_start - self.x_join), 1e-300)


@dataclass
class Sample:
    """A model beside the nominal plant: its plant and the steady swing's state at t_s it must join."""

    plant: Plant
    x_join: np.ndarray


@dataclass
class Solution:
    """The optimum: node times, (l, v, a) (N + 1, n_act, 3), jerks (N, n_act), states, tensions, solver facts."""

    t_s: float
    times: np.ndarray
    s: np.ndarray
    jerk: np.ndarray
    x: np.ndarray
    tension: np.ndarray
    residual_J: float
    objective: float
    terms: dict
    status: str
    success: bool
    iterations: int
    wall_s: float
    duals: np.ndarray | None = None  # IPOPT's constraint multipliers, for a warm start


def interval_function(plant: Plant, n_act: int, substeps: int, points: bool = False) -> ca.Function:
    """(x, s (3 n_act: l, v, a per actuator), j (n_act), h) -> x after h.

    ``points``: also the states (n_x, substeps - 1) and the actuators' l, v, a (n_act, substeps - 1) at the
    ends of the substeps inside the interval, where the limits are constrained between the nodes (the last
    end is the next node, constrained there already: a second copy of an active constraint is degenerate).
    """
    x, s, j, h = ca.SX.sym("x", plant.n_x), ca.SX.sym("s", 3 * n_act), ca.SX.sym("j", n_act), ca.SX.sym("h")
    l, v, a = s[0::3], s[1::3], s[2::3]

    def motion(tau):  # the actuators' exact state tau after the interval's start
        return l + v * tau + a * tau**2 / 2 + j * tau**3 / 6, v + a * tau + j * tau**2 / 2, a + j * tau

    dt = h / substeps
    xs = rk4_steps(plant.ode, x, motion, dt, substeps)
    xk = xs[-1]
    if not points:
        return ca.Function("interval", [x, s, j, h], [xk], ["x", "s", "j", "h"], ["xf"])
    xs = xs[:-1]
    lva = [ca.horzcat(*c) for c in zip(*(motion((k + 1) * dt) for k in range(substeps - 1)))]
    return ca.Function(
        "interval_points", [x, s, j, h], [xk, ca.horzcat(*xs), *lva], ["x", "s", "j", "h"], ["xf", "xs", "l", "v", "a"]
    )


def rk4_steps(ode, x, motion, dt, substeps: int) -> list:
    """The states after each of ``substeps`` RK4 steps of ``dt`` of ode(x, l, v, a), motion(tau) -> (l, v, a)."""
    xk, xs = x, []
    for k in range(substeps):
        t0 = k * dt
        k1 = ode(xk, *motion(t0))
        k2 = ode(xk + dt / 2 * k1, *motion(t0 + dt / 2))
        k3 = ode(xk + dt / 2 * k2, *motion(t0 + dt / 2))
        k4 = ode(xk + dt * k3, *motion(t0 + dt))
        xk = xk + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        xs.append(xk)
    return xs


def chain_function(n_act: int) -> ca.Function:
    """(s (3 n_act), j (n_act), h) -> s after h: the actuators' exact triple integrators over one interval."""
    s, j, h = ca.SX.sym("s", 3 * n_act), ca.SX.sym("j", n_act), ca.SX.sym("h")
    Phi, gam = chain_step(h)
    out = [sum(Phi[r][c] * s[3 * i + c] for c in range(3)) + gam[r] * j[i] for i in range(n_act) for r in range(3)]
    return ca.Function("chain", [s, j, h], [ca.vertcat(*out)], ["s", "j", "h"], ["sf"])


def simulate_intervals(F: ca.Function, x0, S: np.ndarray, jerk: np.ndarray, h: float):
    """Forward runs of the interval function: node states (n_x, N + 1)."""
    X = [np.asarray(x0, float)]
    for k in range(jerk.shape[1]):
        X.append(np.asarray(F(X[-1], S[:, k], jerk[:, k], h)).ravel())
    return np.array(X).T


def solve(pb: Problem, jerk_guess: np.ndarray, warm: Solution | None = None) -> Solution:
    """IPOPT on the transcribed problem from ``jerk_guess`` (n_act, N), the jerks of the free actuators' guess
    over t_s, or from ``warm``, a solution of the same problem with other limits (all its primal values)."""
    plant, N, n_act = pb.plant, pb.intervals, pb.plant.n_act
    F = interval_function(plant, n_act, pb.substeps)
    jlim = np.array([lim.jerk if np.isfinite(lim.jerk) else 1.0 for lim in pb.limits])
    opti = ca.Opti()
    U = opti.variable(len(pb.free), N)  # jerk / jerk limit of the free actuators
    rows = {i: k for k, i in enumerate(pb.free)}
    jerk = ca.vertcat(*[jlim[i] * U[rows[i], :] if i in rows else ca.DM.zeros(1, N) for i in range(n_act)])
    T = opti.variable() if pb.free_time else pb.t_s
    h = T / N
    S = opti.variable(3 * n_act, N + 1)
    opti.subject_to(ca.vec(S[:, 1:] - chain_function(n_act).map(N)(S[:, :N], jerk, ca.repmat(h, 1, N))) == 0)
    scale = np.maximum(np.abs(pb.x_join - plant.x_static), np.abs(pb.x_start - plant.x_static))
    scale = np.where(scale > 0, scale, 1.0) + 1e-3 * scale.max()
    Xi = opti.variable(plant.n_x, N + 1)
    X = ca.repmat(ca.DM(plant.x_static), 1, N + 1) + ca.diag(ca.DM(scale)) @ Xi
    _start_constraints(pb, opti, S, X, Xi, scale)
    shoot = interval_function(plant, n_act, pb.substeps, points=True) if pb.dense else F
    out = shoot.map(N)(X[:, :N], S[:, :N], jerk, ca.repmat(h, 1, N))
    xf = out[0] if pb.dense else out
    opti.subject_to(ca.vec((xf - X[:, 1:]) / ca.DM(scale)) == 0)
    opti.subject_to(S[:, N] == ca.DM(pb.s_join.ravel()))
    lam = plant.tension.map(N + 1)(X, S[0::3, :], S[1::3, :], S[2::3, :])
    terms, T_ref = _objective_terms(pb, opti, X[:, N], lam, T)
    others = [_other_model(pb, opti, o, X[:, 0], S, jerk, h) for o in pb.others]
    if others:  # the residual averaged over the models: the motion must not ring on any of them
        terms["residual"] = (terms["residual"] + sum(r for *_, r in others)) / (1 + len(others))
    _chain_constraints(pb, opti, U, S, lam, T_ref, T)
    if pb.dense and pb.substeps > 1:  # the same limits at every substep: the tensions peak between the nodes
        l, v, a = out[2:]
        _point_constraints(pb, opti, plant.tension.map(N * (pb.substeps - 1))(out[1], l, v, a), l, v, T_ref)
    if np.isfinite(pb.residual_max):
        opti.subject_to(terms["residual"] * pb.energy_scale() <= pb.residual_max - pb.backoff.get("residual", 0.0))
    opti.minimize(sum(pb.weights.get(k, 0.0) * v for k, v in terms.items()))
    if warm is None:
        _initial_guess(pb, opti, F, (U, Xi, S, T), jerk_guess, jlim, scale)
    else:
        _warm_start(pb, opti, (U, Xi, S, T), warm, jlim, scale)
    for Xo, Fo, so, _ in others:  # each model's guess: its own response to the guessed motion, from the start
        Sg, jg, x0 = (opti.value(v, opti.initial()) for v in (S, jerk, X[:, 0]))
        Tg = opti.value(T, opti.initial()) if pb.free_time else pb.t_s
        Xg = simulate_intervals(Fo, np.asarray(x0).ravel(), np.asarray(Sg), np.atleast_2d(jg), Tg / N)
        opti.set_initial(Xo, (Xg - pb.plant.x_static[:, None]) / so[:, None])
    opts = {**pb.solver.ipopt_options(), "ipopt.print_level": 0, "print_time": False, "expand": pb.expand}
    if warm is not None:
        opts.update(WARM_OPTIONS)
    opti.solver("ipopt", opts)
    sol, stats, wall = run_ipopt(opti, "IPOPT", "the goal's limits may leave no feasible motion")
    return _solution(pb, opti, sol.value, T, S, jerk, X, lam, terms, stats, wall)


def run_ipopt(opti: ca.Opti, what: str, why: str) -> tuple:
    """``opti.solve()``, timed: (solution, IPOPT's stats, wall s), or OptimizationError with IPOPT's status,
    ``what`` ran and ``why`` it may have failed."""
    t0 = time.perf_counter()
    try:
        sol = opti.solve()
    except RuntimeError:
        stats = opti.stats()
        raise OptimizationError(
            f"{what} stopped with status {stats.get('return_status', 'unknown')!r} after "
            f"{stats.get('iter_count', '?')} iterations: {why}, "
            "or the optimiser needs more iterations (solver.max_iter)"
        ) from None
    return sol, opti.stats(), time.perf_counter() - t0


def _other_model(pb: Problem, opti: ca.Opti, o: Sample, x0, S, jerk, h):
    """Another model's shooting over the same motion from the same start (its static states are the
    nominal's): (its node states, its interval function, their scale, its residual term)."""
    N, n_act = pb.intervals, pb.plant.n_act
    Fo = interval_function(o.plant, n_act, pb.substeps)
    scale = np.maximum(np.abs(o.x_join - pb.plant.x_static), np.abs(pb.x_start - pb.plant.x_static))
    scale = np.where(scale > 0, scale, 1.0) + 1e-3 * scale.max()
    Xo = opti.variable(o.plant.n_x, N + 1)
    X = ca.repmat(ca.DM(pb.plant.x_static), 1, N + 1) + ca.diag(ca.DM(scale)) @ Xo
    opti.subject_to((X[:, 0] - x0) / ca.DM(scale) == 0)
    xf = Fo.map(N)(X[:, :N], S[:, :N], jerk, ca.repmat(h, 1, N))
    opti.subject_to(ca.vec((xf - X[:, 1:]) / ca.DM(scale)) == 0)
    dx = X[:, N] - ca.DM(o.x_join)
    return Xo, Fo, scale, 0.5 * ca.bilin(ca.DM(o.plant.W), dx, dx) / pb.energy_scale()


def _start_constraints(pb: Problem, opti: ca.Opti, S, X, Xi, scale) -> None:
    """The start: the given states, or (``free_start``) rest in static equilibrium at a free position."""
    if not pb.free_start:
        opti.subject_to(S[:, 0] == ca.DM(pb.s_start.ravel()))
        opti.subject_to(Xi[:, 0] == (pb.x_start - pb.plant.x_static) / scale)
        return
    fixed = [r for i in range(pb.plant.n_act) for r in range(3 * i, 3 * i + 3) if i not in pb.free or r % 3]
    opti.subject_to(S[fixed, 0] == ca.DM(pb.s_start.ravel()[fixed]))
    n = pb.plant.n_x // 2
    stiff = [k for k in range(n) if pb.plant.W[k, k] > 0]
    held = [k for k in range(n) if k not in stiff]
    opti.subject_to(Xi[n:, 0] == 0)
    if held:
        opti.subject_to(Xi[held, 0] == 0)
    z = ca.DM.zeros(pb.plant.n_act)
    acc = pb.plant.ode(X[:, 0], S[0::3, 0], z, z)[[n + k for k in stiff]]
    opti.subject_to(acc / ca.DM(scale[[n + k for k in stiff]]) == 0)


def _objective_terms(pb: Problem, opti: ca.Opti, x_end, lam, T):
    """The objective's terms as expressions; ``T_ref`` the static tension scale."""
    dx = x_end - ca.DM(pb.x_join)
    T_ref = float(np.max(np.abs(np.asarray(pb.plant.tension(pb.x_start, *pb.s_start.T)))))
    terms = {"residual": 0.5 * ca.bilin(ca.DM(pb.plant.W), dx, dx) / pb.energy_scale()}
    if pb.weights.get("peak_tension", 0) > 0 or pb.weights.get("tension_range", 0) > 0:
        hi, lo = opti.variable(), opti.variable()
        opti.subject_to(ca.vec(lam) <= hi * T_ref)
        opti.subject_to(ca.vec(lam) >= lo * T_ref)
        opti.set_initial(hi, 1.0)
        opti.set_initial(lo, 1.0)
        terms["peak_tension"] = hi - 1.0
        terms["tension_range"] = hi - lo
    terms["time"] = T / pb.t_s
    return terms, T_ref


def _chain_constraints(pb: Problem, opti: ca.Opti, U, S, lam, T_ref: float, T) -> None:
    opti.subject_to(opti.bounded(-1, ca.vec(U), 1))
    # the acceleration is piecewise linear: exact at the nodes
    _point_constraints(pb, opti, lam, S[0::3, :], S[1::3, 1:], T_ref, S[2::3, 1:])
    if pb.free_time:
        opti.subject_to(opti.bounded(pb.t_min, T, pb.t_s))


def _point_constraints(pb: Problem, opti: ca.Opti, lam, l, v, T_ref: float, a=None) -> None:
    """Stroke, velocity, acceleration (rows per actuator) and tension (rows per cable) limits at a set of
    points (columns), the bounds backed off by ``pb.backoff``."""
    b = pb.backoff
    for i, lim in enumerate(pb.limits):
        for x, bound in ((a, lim.acceleration), (v, lim.velocity - b.get("velocity", 0.0))):
            if x is not None and np.isfinite(bound):
                opti.subject_to(opti.bounded(-1, x[i, :].T / bound, 1))
        lo, hi = lim.stroke[0] + b.get("stroke_low", 0.0), lim.stroke[1] - b.get("stroke_high", 0.0)
        if np.isfinite(lo):
            opti.subject_to(l[i, :].T >= lo)
        if np.isfinite(hi):
            opti.subject_to(l[i, :].T <= hi)
    m, K = lam.shape
    lo = pb.tension[0] + np.broadcast_to(b.get("tension_low", 0.0), m)
    hi = pb.tension[1] - np.broadcast_to(b.get("tension_high", 0.0), m)
    if np.all(np.isfinite(lo)):
        opti.subject_to(ca.vec(lam) / T_ref >= np.tile(lo / T_ref, K))
    if np.all(np.isfinite(hi)):
        opti.subject_to(ca.vec(lam) / T_ref <= np.tile(hi / T_ref, K))


def _initial_guess(pb: Problem, opti, F, variables, jerk_guess, jlim, scale) -> None:
    U, Xi, Svar, T = variables
    h = pb.t_s / pb.intervals
    jerk = np.asarray(jerk_guess, float)
    S = np.vstack([node_states(pb.s_start[i], jerk[i], h).T for i in range(pb.plant.n_act)])
    X = simulate_intervals(F, pb.x_start, S, jerk, h)
    opti.set_initial(U, jerk[pb.free] / jlim[pb.free, None])
    opti.set_initial(Svar, S)
    opti.set_initial(Xi, (X - pb.plant.x_static[:, None]) / scale[:, None])
    if pb.free_time:
        opti.set_initial(T, pb.t_s)


def _warm_start(pb: Problem, opti, variables, warm: Solution, jlim, scale) -> None:
    # measured on paper-swing-min-time: from the jerks alone (the start's l(0) not the optimum's) the
    # re-solve took 118 iterations, against 41 for the first solve
    U, Xi, Svar, T = variables
    opti.set_initial(U, warm.jerk.T[pb.free] / jlim[pb.free, None])
    opti.set_initial(Svar, warm.s.reshape(len(warm.times), -1).T)
    opti.set_initial(Xi, (warm.x.T - pb.plant.x_static[:, None]) / scale[:, None])
    if pb.free_time:
        opti.set_initial(T, warm.t_s)
    if warm.duals is not None and warm.duals.size == opti.ng:  # the same constraints, other bounds
        opti.set_initial(opti.lam_g, warm.duals)


def _solution(pb, opti, val, T, S, jerk, X, lam, terms, stats, wall) -> Solution:
    t_s = float(val(T)) if pb.free_time else pb.t_s
    N, n_act = pb.intervals, pb.plant.n_act
    s = np.asarray(val(S)).T.reshape(N + 1, n_act, 3)
    x = np.asarray(val(X))
    dx = x[:, -1] - pb.x_join
    values = {k: float(val(v)) for k, v in terms.items()}
    return Solution(
        t_s=t_s,
        times=np.linspace(0.0, t_s, N + 1),
        s=s,
        jerk=np.asarray(val(jerk)).reshape(n_act, N).T,
        x=x.T,
        tension=np.asarray(val(lam)).T,
        residual_J=pb.plant.energy(dx),
        objective=float(sum(pb.weights.get(k, 0.0) * v for k, v in values.items())),
        terms=values,
        status=stats["return_status"],
        success=bool(stats["success"]),
        iterations=int(stats["iter_count"]),
        wall_s=wall,
        duals=np.asarray(val(opti.lam_g)).ravel(),
    )
