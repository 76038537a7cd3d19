"""Rig co-design: rig parameters and target keys chosen in one NLP with the start-up motion and the steady swing.

The design variables theta (a goal's ``[design]``) enter the condensed plant as inputs: the rig parameters
through p = p0 + D (theta - theta0), D = dp/dtheta read off the scenario and checked linear
(:func:`cableswing.analysis.local_sensitivity.model_map`), and through the cables' static-response data
c = c(p) (:func:`cableswing.core.condensed.data_function`, in SX); a target's amplitude through the target's
motion. CasADi differentiates all of it exactly. They are carried as extra plant states with zero rate, so
the transcription's RK4 interval function (:func:`cableswing.analysis.motion_ocp.interval_function`) takes
them unchanged.

The NLP (direct multiple shooting, as the motion design):

- the start-up: the free actuators' jerks on N intervals of [0, t_s], from rest in static equilibrium of
  the designed rig, the plant's node states; the limits at the nodes;
- the steady swing after t_s: the target's periodic orbit of the designed rig, shot over one period on
  ``ORBIT_INTERVALS`` nodes with its exact sine motion (periodicity as a constraint);
- the join: the actuators reach the target's state at t_s, and the plant's free oscillation about the
  orbit there (the residual, 1/2 dx^T W dx with W of the start's rig) stays within ``limits.residual``;
- the steady swing's roll amplitude within ``design.steady.roll_amplitude`` (half the roll's difference
  between the drive's two peaks, at the quarter periods);
- the objective: the steady swing's tension band (every cable, largest minus smallest, divided by the
  static tension), and the residual if weighted.

The optimiser's design then goes back to the motion design on the designed rig
(:class:`cableswing.optimization.Optimization`), whose dense replay checks every limit between the nodes.

Validity. A design moves the natural frequencies: the optimum reports them at the chosen rig,
and the steady swing's orbit there is refused as resonant by :func:`cableswing.core.motion_plant.periodic_orbit`
when one is a multiple of the swing's frequency; inside the NLP a tilt or bounce mode near the drive shows as
a large steady tension band and roll (the forced response grows as 1 / (1 - (f / f_n)^2)), which the roll
amplitude constraint and the objective push away from.
"""

from __future__ import annotations

import copy
import dataclasses
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from ..config.checks import ScenarioError
from ..config.goal_design import STEADY_OBJECTIVE
from ..config.goals import GoalSolverSection
from ..config.ranges import apply_sample
from ..core.condensed import data_expressions
from ..core.motion_plant import (
    Plant,
    actuator_map,
    condensed_plant,
    motion_expressions,
    motion_function,
    natural_frequencies,
    periodic_orbit,
    plant_expressions,
    rest_state,
)
from .actuator_chain import node_states, solve_chain
from .local_sensitivity import model_map
from .motion_ocp import chain_function, interval_function, rk4_steps, run_ipopt, simulate_intervals

#: the steady orbit's nodes over one period (a multiple of 4: the drive's peaks are nodes) and RK4 steps per
#: node. Measured on the co-designed paper-swing rig (3.13 m, 0.3 m), the orbit's tension band against the
#: CVODES orbit's (rtol 1e-10, 1249.9 N): 1282.4 N at 5 steps (h = 50 ms), 1252.3 N at 10, 1250.05 N at 20
ORBIT_INTERVALS, ORBIT_SUBSTEPS = 40, 10


@dataclass
class DesignSpace:
    """The design variables: names, bounds and start values; the first ``n_model`` are rig parameters."""

    names: list
    low: np.ndarray
    high: np.ndarray
    start: np.ndarray
    n_model: int
    D: np.ndarray  # dp/dtheta of the rig parameters at the start's scenario
    p_start: np.ndarray


def design_space(params: list, design, sc, model, targets: list, act_names: list) -> DesignSpace:
    """The space of ``design`` (its rig parameters ``params`` checked against ``sc``): starts at the scenario's
    values (the targets' for their keys), clipped into the bounds; refuses a parameter that does not enter p."""
    names = [p.name for p in params]
    D = model_map(sc, model, names, what="design parameter") if names else np.zeros((len(model.p_names), 0))
    for k, name in enumerate(names):
        if not np.any(D[:, k]):
            raise ScenarioError(
                f"design.{name}: does not enter model {model.name}'s parameters, so no design can change it; "
                f"allowed: parameters the model takes ({', '.join(sorted(set(model.p_names)))[:200]}...)"
            )
    start = [p.nominal for p in params]
    for name in design.names[len(names) :]:
        _, act, key = name.split(".")
        start.append(float(getattr(targets[act_names.index(act)], key)))
    low, high = (np.array([b[k] for b in design.bounds], float) for k in (0, 1))
    start = np.clip(np.array(start, float), low, high)
    sc0 = apply_sample(sc, params, start[: len(names)])
    return DesignSpace(design.names, low, high, start, len(names), D, sc0.parameter_values(model.parameters))


def designed_targets(targets: list, act_names: list, space: DesignSpace, theta) -> list:
    """The target profiles with the design's keys set to ``theta``'s (numbers or symbols)."""
    out = list(targets)
    for k, name in enumerate(space.names[space.n_model :]):
        _, act, key = name.split(".")
        i = act_names.index(act)
        prof = copy.copy(out[i])
        object.__setattr__(prof, key, theta[space.n_model + k])  # frozen dataclass; position() only computes
        out[i] = prof
    return out


def design_plant(sc0, model, space: DesignSpace, l_static) -> tuple[Plant, Plant]:
    """(the plant of state (x, theta), theta' = 0, whose p and c follow theta; the start rig's own plant)."""
    base = condensed_plant(sc0, model, l_static)
    nd, n_act = len(space.names), base.n_act
    x = ca.SX.sym("x", 12 + nd)
    l, v, a = (ca.SX.sym(k, n_act) for k in ("l", "v", "a"))
    th = x[12 : 12 + space.n_model]
    p = ca.DM(space.p_start) + ca.DM(space.D) @ (th - ca.DM(space.start[: space.n_model]))
    c = data_expressions(model, p)
    _, P = actuator_map(sc0)
    xdot, lam, force, _, _ = plant_expressions(model, P, x[:12], l, v, a, p, c)
    for k, name in enumerate(space.names[: space.n_model]):
        if not ca.depends_on(ca.vertcat(xdot, lam), th[k]):
            raise ScenarioError(f"design.{name}: does not enter the inner model's motion or tensions")
    ins, names, cse = [x, l, v, a], ["x", "l", "v", "a"], {"cse": True}
    ode = ca.Function("design_ode", ins, [ca.vertcat(xdot, ca.SX.zeros(nd))], names, ["xdot"], cse)
    tension = ca.Function("design_tension", ins, [lam], names, ["tension"], cse)
    force_fn = ca.Function("design_force", ins, [force], names, ["force"], cse)
    W, A = np.zeros((12 + nd, 12 + nd)), np.zeros((12 + nd, 12 + nd))
    W[:12, :12], A[:12, :12] = base.W, base.A
    x_static = np.concatenate([base.x_static, space.start])
    plant = Plant(ode, tension, force_fn, W, A, x_static, base.state_names + tuple(space.names), n_act)
    return plant, base


def target_motion(targets: list, act_names: list, space: DesignSpace) -> ca.Function:
    """(t, theta) -> (l, v, a) per actuator of the targets with the design's keys."""
    t, th = ca.SX.sym("t"), ca.SX.sym("theta", len(space.names))
    l, v, a = motion_expressions(designed_targets(targets, act_names, space, th), t)
    return ca.Function("target_motion", [t, th], [l, v, a])


def orbit_function(plant: Plant, motion: ca.Function, substeps: int) -> ca.Function:
    """(x, t0, h) -> x after h of the plant driven by the targets' exact motion from time t0 (RK4)."""
    x, t0, h = ca.SX.sym("x", plant.n_x), ca.SX.sym("t0"), ca.SX.sym("h")
    th = x[12:]
    xs = rk4_steps(plant.ode, x, lambda tau: motion(t0 + tau, th), h / substeps, substeps)
    return ca.Function("orbit_interval", [x, t0, h], [xs[-1]])


@dataclass
class DesignProblem:
    """One co-design problem; s are (n_act, 3) arrays of (l, v, a), x of the 12 plant states."""

    plant: Plant  # of state (x, theta)
    base: Plant  # the start rig's
    space: DesignSpace
    motion: ca.Function  # (t, theta) -> the targets' (l, v, a)
    x_start: np.ndarray  # rest at s_start on the start rig (the guess)
    x_orbit: np.ndarray  # the start rig's steady orbit at phase 0 (the guess)
    s_start: np.ndarray
    t_s: float
    period: float
    free: list
    limits: object  # the goal's Limits
    weights: dict
    roll: tuple = (-np.inf, np.inf)
    residual_max: float = np.inf
    intervals: int = 40
    substeps: int = 6
    free_start: bool = False
    solver: GoalSolverSection = field(default_factory=GoalSolverSection)


@dataclass
class DesignChoice:
    """The design's optimum: values by name, the steady swing's tension band and roll, IPOPT's facts."""

    values: dict
    steady_tension_min_N: list
    steady_tension_max_N: list
    roll_amplitude: float
    residual_J: float
    status: str
    iterations: int
    wall_s: float
    jerk: np.ndarray = field(repr=False, default=None)

    def as_dict(self) -> dict:
        out = {k: v for k, v in self.__dict__.items() if k != "jerk"}
        return out


def join_state(motion: ca.Function, theta, n_act: int):
    """The actuators' (l, v, a) at t_s (the target's clock at 0), stacked per actuator."""
    l, v, a = motion(0.0, theta)
    return ca.vertcat(*[ca.vertcat(l[i], v[i], a[i]) for i in range(n_act)])


def co_design(pb: DesignProblem, jerk_guess: np.ndarray) -> DesignChoice:
    """IPOPT on the co-design NLP (module docstring) from the start design and the jerks ``jerk_guess``."""
    opti, exprs, T_ref = design_nlp(pb, jerk_guess)
    return _solved(pb, opti, exprs, T_ref)


def design_nlp(pb: DesignProblem, jerk_guess: np.ndarray) -> tuple:
    """The co-design NLP, its initial guess set: (opti, (theta, hi, lo, orbit tensions, roll, residual, jerk,
    z), the static tension scale)."""
    plant, base, sp = pb.plant, pb.base, pb.space
    N, n_act, n, nd = pb.intervals, plant.n_act, 12, len(sp.names)
    opti = ca.Opti()
    z = opti.variable(nd)  # the design, 0 to 1 over its bounds
    theta = ca.DM(sp.low) + ca.diag(ca.DM(sp.high - sp.low)) @ z
    opti.subject_to(opti.bounded(0, z, 1))
    jlim = np.array([pb.limits.jerk if np.isfinite(pb.limits.jerk) else 1.0] * n_act)
    U = opti.variable(len(pb.free), N)
    rows = {i: k for k, i in enumerate(pb.free)}
    jerk = ca.vertcat(*[jlim[i] * U[rows[i], :] if i in rows else ca.DM.zeros(1, N) for i in range(n_act)])
    h = pb.t_s / N
    S = opti.variable(3 * n_act, N + 1)
    opti.subject_to(ca.vec(S[:, 1:] - chain_function(n_act).map(N)(S[:, :N], jerk, ca.repmat(h, 1, N))) == 0)
    xs0 = base.x_static
    scale = np.maximum(np.abs(pb.x_orbit - xs0), np.abs(pb.x_start - xs0))
    scale = np.where(scale > 0, scale, 1.0) + 1e-3 * scale.max()
    Xi, Oi = opti.variable(n, N + 1), opti.variable(n, ORBIT_INTERVALS)
    X, O = (ca.repmat(ca.DM(xs0), 1, k) + ca.diag(ca.DM(scale)) @ V for V, k in ((Xi, N + 1), (Oi, ORBIT_INTERVALS)))

    def aug(V):
        return ca.vertcat(V, ca.repmat(theta, 1, V.shape[1]))

    F = interval_function(plant, n_act, pb.substeps)
    xf = F.map(N)(aug(X[:, :N]), S[:, :N], jerk, ca.repmat(h, 1, N))[:n, :]
    opti.subject_to(ca.vec((xf - X[:, 1:]) / ca.DM(scale)) == 0)
    ho = pb.period / ORBIT_INTERVALS
    t_o = np.arange(ORBIT_INTERVALS) * ho
    G = orbit_function(plant, pb.motion, ORBIT_SUBSTEPS)
    of = G.map(ORBIT_INTERVALS)(aug(O), ca.DM(t_o).T, ca.repmat(ho, 1, ORBIT_INTERVALS))[:n, :]
    opti.subject_to(ca.vec((of - ca.horzcat(O[:, 1:], O[:, 0])) / ca.DM(scale)) == 0)
    _rest_start(pb, opti, S, X, aug, scale)
    opti.subject_to(S[:, N] == join_state(pb.motion, theta, n_act))
    held = [k for k in range(6) if base.W[k, k] <= 0]
    if held:  # no stiffness: any constant is periodic, so the orbit holds them where the start does
        opti.subject_to(Oi[held, 0] == 0)
    lam = plant.tension.map(N + 1)(aug(X), S[0::3, :], S[1::3, :], S[2::3, :])
    lo_motion = [pb.motion(float(t), theta) for t in t_o]
    lam_o = ca.horzcat(*[plant.tension(aug(O[:, k]), *lo_motion[k]) for k in range(ORBIT_INTERVALS)])
    T_ref = float(np.abs(np.asarray(base.tension(pb.x_start, *pb.s_start.T))).max())
    _limits(pb, opti, U, S, ca.horzcat(lam, lam_o), T_ref)
    hi, lo = opti.variable(), opti.variable()
    opti.subject_to(ca.vec(lam_o) / T_ref <= hi)
    opti.subject_to(ca.vec(lam_o) / T_ref >= lo)
    dx = X[:, N] - O[:, 0]
    residual = 0.5 * ca.bilin(ca.DM(base.W), dx, dx)
    if np.isfinite(pb.residual_max):
        opti.subject_to(residual / pb.residual_max <= 1)
    Og = _orbit_guess(pb, G, ho, t_o)
    roll = _roll_amplitude(plant, O, Og)
    if np.isfinite(pb.roll[0]):
        opti.subject_to(roll >= pb.roll[0])
    if np.isfinite(pb.roll[1]):
        opti.subject_to(roll <= pb.roll[1])
    w = pb.weights
    e_scale = pb.residual_max if np.isfinite(pb.residual_max) else max(base.energy(pb.x_start - pb.x_orbit), 1e-300)
    opti.minimize(w.get("steady_tension_range", 0.0) * (hi - lo) + w.get("residual", 0.0) * residual / e_scale)
    _guess(pb, opti, (z, U, S, Xi, Oi, hi, lo), jerk_guess, jlim, scale, (F, Og, t_o), T_ref)
    return opti, (theta, hi, lo, lam_o, roll, residual, jerk, z), T_ref


def _rest_start(pb: DesignProblem, opti, S, X, aug, scale) -> None:
    """Rest in static equilibrium of the designed rig, at the scenario's l(0) or (free_start) anywhere."""
    n_act = pb.plant.n_act
    fixed = [r for i in range(n_act) for r in range(3 * i, 3 * i + 3) if not pb.free_start or i not in pb.free or r % 3]
    opti.subject_to(S[fixed, 0] == ca.DM(pb.s_start.ravel()[fixed]))
    opti.subject_to(X[6:12, 0] / ca.DM(scale[6:12]) == 0)
    held = [k for k in range(6) if pb.base.W[k, k] <= 0]
    stiff = [k for k in range(6) if k not in held]
    if held:
        opti.subject_to(X[held, 0] == ca.DM(pb.base.x_static[held]))
    z = ca.DM.zeros(n_act)
    acc = pb.plant.ode(aug(X[:, 0]), S[0::3, 0], z, z)[[6 + k for k in stiff]]
    opti.subject_to(acc / ca.DM(scale[[6 + k for k in stiff]]) == 0)


def _limits(pb: DesignProblem, opti, U, S, lam, T_ref: float) -> None:
    """Jerk, stroke, velocity, acceleration at the start-up's nodes; tensions there and on the orbit."""
    lim = pb.limits
    opti.subject_to(opti.bounded(-1, ca.vec(U), 1))
    for x, bound in ((S[1::3, 1:], lim.velocity), (S[2::3, 1:], lim.acceleration)):
        if np.isfinite(bound):
            opti.subject_to(opti.bounded(-1, ca.vec(x) / bound, 1))
    for k, op in enumerate((lambda a, b: a >= b, lambda a, b: a <= b)):
        if np.isfinite(lim.stroke[k]):
            opti.subject_to(op(ca.vec(S[0::3, :]), lim.stroke[k]))
        if np.isfinite(lim.tension[k]):
            opti.subject_to(op(ca.vec(lam) / T_ref, lim.tension[k] / T_ref))


def _roll_amplitude(plant: Plant, O, Og: np.ndarray):
    """Half the roll's difference between the drive's peaks (quarter periods of a phase-0 sine), made positive
    with its sign on the start design's orbit ``Og``."""
    k, q = plant.state_names.index("alpha"), ORBIT_INTERVALS // 4
    return float(np.sign(Og[k, q] - Og[k, 3 * q])) * (O[k, q] - O[k, 3 * q]) / 2


def _orbit_guess(pb: DesignProblem, G: ca.Function, ho: float, t_o) -> np.ndarray:
    """The start design's steady orbit at the orbit's nodes (12, ORBIT_INTERVALS), by the orbit's RK4."""
    Og = [np.concatenate([pb.x_orbit, pb.space.start])]
    for t in t_o[:-1]:
        Og.append(np.asarray(G(Og[-1], t, ho)).ravel())
    return np.array(Og).T[:12]


def _guess(pb: DesignProblem, opti, variables, jerk_guess, jlim, scale, shooting, T_ref) -> None:
    """The start design's own motion: the guessed jerks' response from rest, and its steady orbit."""
    z, U, S, Xi, Oi, hi, lo = variables
    F, Og, t_o = shooting
    sp, N = pb.space, pb.intervals
    jerk = np.asarray(jerk_guess, float)
    h = pb.t_s / N
    Sg = np.vstack([node_states(pb.s_start[i], jerk[i], h).T for i in range(pb.plant.n_act)])
    th = sp.start
    Xg = simulate_intervals(F, np.concatenate([pb.x_start, th]), Sg, jerk, h)[:12]
    xs0 = pb.base.x_static[:, None]
    opti.set_initial(z, (sp.start - sp.low) / (sp.high - sp.low))
    opti.set_initial(U, jerk[pb.free] / jlim[pb.free, None])
    opti.set_initial(S, Sg)
    opti.set_initial(Xi, (Xg - xs0) / scale[:, None])
    opti.set_initial(Oi, (Og - xs0) / scale[:, None])
    motion = [pb.motion(float(t), th) for t in t_o]
    lam = np.array([np.asarray(pb.plant.tension(np.r_[Og[:, k], th], *motion[k])).ravel() for k in range(len(t_o))])
    opti.set_initial(hi, lam.max() / T_ref)
    opti.set_initial(lo, lam.min() / T_ref)


def _solved(pb: DesignProblem, opti, exprs, T_ref: float) -> DesignChoice:
    theta, hi, lo, lam_o, roll, residual, jerk, _ = exprs
    opti.solver("ipopt", {**pb.solver.ipopt_options(), "ipopt.print_level": 0, "print_time": False})
    why = "the design's bounds, limits.residual or design.steady may leave no feasible rig"
    sol, stats, wall = run_ipopt(opti, "the rig design's IPOPT", why)
    lam = np.asarray(sol.value(lam_o))
    return DesignChoice(
        values=dict(zip(pb.space.names, np.atleast_1d(sol.value(theta)).astype(float).tolist())),
        steady_tension_min_N=lam.min(1).tolist(),
        steady_tension_max_N=lam.max(1).tolist(),
        roll_amplitude=float(sol.value(roll)),
        residual_J=float(sol.value(residual)),
        status=stats["return_status"],
        iterations=int(stats["iter_count"]),
        wall_s=wall,
        jerk=np.atleast_2d(sol.value(jerk)),
    )


def choose_design(sc, model, goal, params: list, act_names: list, targets: list, s_start, free: list, period: float):
    """The co-design of ``goal`` on the inner scenario ``sc``: (DesignChoice, the start rig's plant)."""
    pb, guess = design_problem(sc, model, goal, params, act_names, targets, s_start, free, period)
    return co_design(pb, guess), pb.base


def design_problem(sc, model, goal, params: list, act_names: list, targets: list, s_start, free: list, period):
    """The co-design problem of ``goal`` on the inner scenario ``sc`` and its jerks' guess (the actuators'
    least-norm motion to the start design's target)."""
    design = goal.design
    space = design_space(params, design, sc, model, targets, act_names)
    sc0 = apply_sample(sc, params, space.start[: space.n_model])
    targets0 = designed_targets(targets, act_names, space, space.start)
    join0 = np.array([[float(x) for x in p.function()(0.0)] for p in targets0])
    plant, base = design_plant(sc0, model, space, join0[:, 0])
    x_orbit = periodic_orbit(base, motion_function(targets0), period, base.x_static)
    x_start = rest_state(sc0, model, s_start[:, 0])
    N = goal.intervals
    guess = np.array(
        [
            solve_chain(s_start[i], join0[i], goal.t_s, N, goal.limits) if i in free else np.zeros(N)
            for i in range(len(act_names))
        ]
    )
    pb = DesignProblem(
        plant=plant,
        base=base,
        space=space,
        motion=target_motion(targets, act_names, space),
        x_start=x_start,
        x_orbit=x_orbit,
        s_start=np.asarray(s_start, float),
        t_s=goal.t_s,
        period=period,
        free=free,
        limits=goal.limits,
        weights={k: w / max(goal.weights.values()) for k, w in goal.weights.items()},
        roll=design.steady.get("roll_amplitude", (-np.inf, np.inf)),
        residual_max=goal.limits.residual,
        intervals=N,
        substeps=goal.substeps,
        free_start=goal.free_start,
        solver=goal.solver,
    )
    return pb, guess


def designed_scenario(sc, params: list, choice: DesignChoice):
    """The scenario with the chosen rig parameters (the design's target keys go to the goal)."""
    return apply_sample(sc, params, [choice.values[p.name] for p in params])


def designed_goal(goal, choice: DesignChoice):
    """The goal of the motion design on the chosen rig: its targets with the chosen keys, no design, and the
    residual as the objective (the steady swing, and so its tension band, is the rig's now)."""
    target = dict(goal.target)
    for name, value in choice.values.items():
        if name.startswith("target."):
            _, act, key = name.split(".")
            target[act] = dataclasses.replace(target[act], **{key: value})
    weights = {**goal.weights, STEADY_OBJECTIVE: 0.0}
    if not any(weights.values()):
        weights["residual"] = 1.0
    return dataclasses.replace(goal, target=target, design=None, weights=weights)


def rig_facts(plant: Plant) -> dict:
    """What a design did to the model's validity: the chosen rig's natural frequencies, Hz."""
    return {"natural_frequencies_Hz": natural_frequencies(plant).tolist()}
