"""Local sensitivities: exact derivatives of outputs through CVODES (CasADi's forward and adjoint modes).

The simulation is written as one CasADi expression of the parameters theta:
theta -> p(theta), actuation(t; theta) -> static equilibrium and start
velocities -> chunked CVODES integrators -> tension, pose and end
displacement on the output grid. CasADi differentiates it algorithmically:
forward sensitivities (one direction per parameter) give whole histories,
adjoint sensitivities (one backward sweep per output) give gradients. No
finite differences anywhere.

How each piece is differentiated:

- Model parameters enter p linearly (a scale of all cables' E, one cable's E,
  the joint radius scaling every joint, ...): dp/dtheta is that linear map,
  read off the scenario exactly, and checked to be linear.
- Profile parameters (amplitude, frequency, ...) become CasADi symbols in the
  profile, so l, v, a are differentiated with everything else. Parameters that
  move a break point (t_start, t0, duration) are refused: the derivative would
  need the jump conditions at the moving switch.
- The static start: implicit function theorem on the Newton system that
  :mod:`statics` solves (its held coordinates stay held).
- Outputs (names of :mod:`outputs`) are over the grid samples. A peak is
  differentiated at the sample where it is attained (the derivative of the
  sampled maximum, valid while that sample stays the largest); a range as the
  difference of those at its two extremes; an RMS and an interpolated value
  are smooth.

The condensed model (``model.reduction = "condensed"``) is differentiated
the same way: its data c (the cables' static response, computed once per
parameter vector) is part of the graph, c = c(p(theta)) by
:func:`cableswing.core.condensed.data_function`, and a parameter of the
integrators, so the derivatives flow through it (E, A and L reach the
condensed outputs through c alone).

Cost. The values and the outputs' samples come from one ordinary run (the
compiled runtime); the graph then ends at the last sample any output weighs
(a peak's sample: the derivative does not depend on what comes after it),
so neither the forward taping nor the backward sweep integrates further. The
adjoint sweep runs on the compiled ODE (its exact Jacobian and its reverse
derivative ``adj1_reduced_ode`` / ``adj1_condensed_ode``), keeping CVODES's
interpolation data of the first forward pass (:data:`STEPS_PER_CHECKPOINT`).
Forward sensitivities run in CasADi's virtual machine: CasADi's forward
sensitivity equations need second derivatives of the right-hand side, which
the compiled library (first derivatives only) does not carry (given the
compiled library, CasADi took 253 s for the forward sensitivities of 8
parameters on paper-swing n = 2 over 1.5 s, where the adjoint sweep took
1.5 s). The output histories are evaluated in the virtual
machine in both modes (once per grid point, not per step).
"""

from __future__ import annotations

import copy
import json
import time as _time
from dataclasses import dataclass, field

import casadi as ca
import numpy as np
import xarray as xr

from ..config.checks import ScenarioError
from ..config.integrator_choice import solver_path
from ..config.ranges import RangesError, StudyParameter, apply_sample, nominal, slots
from ..config.scenario import Scenario
from ..config.sections import SolverSection
from ..core.condensed import (
    condensation_data,
    condensed_functions,
    condensed_problem,
    condensed_scheme,
    data_function,
    pose_indices,
)
from ..core.initial_state import impulsive_velocities
from ..core.integration_loop import chunk_integrators, on_grid, output_segments
from ..core.model import Model, load_model
from ..core.ode import ode_problem, ode_scheme
from ..core.pipeline import simulate
from ..core.reduced_ode import independent, n_integrals, reduced_functions
from ..core.statics import free_unknowns, held_coordinates, residual_function, scaled_lstsq, static_equilibrium
from .outputs import AFTER, evaluate_outputs, expand_outputs, parse_output

MOVING_BREAKS = ("t_start", "t0", "duration")
HISTORIES = ("tension", "alpha", "beta", "u_end")
#: CVODES's adjoint stores a checkpoint every so many forward steps and, in the backward sweep, integrates
#: forward again from each to rebuild the interpolation data; with more steps per checkpoint than a chunk
#: takes, it keeps the data of the first pass instead, which spares the forward right-hand sides and Jacobians
#: of the rebuild, at 10000 x 2 x 90 doubles (14 MB) of interpolation data on paper-swing at n = 10. What it
#: saves against CasADi's default 20: the derivatives' time that `.venv/bin/cableswing sensitivity --case
#: paper-swing --set basis=paper --set n=10 --set eta=1e-4 --params E --mode adjoint` prints, with this at each
STEPS_PER_CHECKPOINT = 10000
#: output-interval splits tried in turn when the backward sweep runs out of steps (:func:`_refined`)
REFINEMENTS = (1, 4, 16, 64)


class SensitivityError(ScenarioError):
    """A sensitivity request that cannot be honoured; the message says which parameter or output and why."""


@dataclass
class Sensitivities:
    """Values y and derivatives dy/dtheta of named outputs; elasticities d ln y / d ln theta."""

    outputs: list[str]
    parameters: list[str]
    theta: np.ndarray  # nominal parameter values
    values: np.ndarray  # (n_out,)
    derivatives: np.ndarray  # (n_out, n_theta)
    wall_s: dict
    #: (time, dtension/dtheta (K, m, n_theta)) when the whole tension history was asked for
    history: tuple[np.ndarray, np.ndarray] | None = None
    #: which model and solver settings ran (:meth:`Scenario.model_description`)
    model: dict = field(default_factory=dict)
    #: the outputs as the differentiated graph computes them: equal to ``values`` (the compiled run's) to the
    #: tolerance, the check that the derivatives are those of this simulation
    graph_values: np.ndarray | None = None

    @property
    def elasticities(self) -> np.ndarray:
        with np.errstate(divide="ignore", invalid="ignore"):
            return self.derivatives * self.theta[None, :] / self.values[:, None]

    def to_dataset(self) -> xr.Dataset:
        coords = {"output": self.outputs, "parameter": self.parameters}
        ds = xr.Dataset(
            {
                "value": ("output", self.values),
                "theta": ("parameter", self.theta),
                "derivative": (("output", "parameter"), self.derivatives),
                "elasticity": (("output", "parameter"), self.elasticities),
            },
            coords=coords,
            attrs={"wall_s": str(self.wall_s), "model": json.dumps(self.model)},
        )
        if self.history is not None:
            t, dT = self.history
            ds = ds.assign_coords(time=t, cable=np.arange(1, dT.shape[1] + 1))
            ds["dtension_dtheta"] = (
                ("time", "cable", "parameter"),
                dT,
                {"units": "N per unit of the parameter", "long_name": "d tension / d theta"},
            )
        return ds


# -- parameters ----------------------------------------------------------------------------------


def _is_profile_parameter(sc: Scenario, name: str) -> bool:
    return any(key.startswith("actuators.") for key, _ in slots(sc, name))


def model_map(sc: Scenario, model: Model, names: list[str], what: str = "sensitivity parameter") -> np.ndarray:
    """dp/dtheta (n_p x n_theta) of the model parameters: exact, for maps checked to be linear (``what`` names
    the parameters in the refusal)."""
    p0 = sc.parameter_values(model.parameters)
    D = np.zeros((p0.size, len(names)))
    for j, name in enumerate(names):
        if _is_profile_parameter(sc, name):
            continue
        v0 = nominal(sc, name)
        par = [StudyParameter(name, 0.0, 0.0, v0)]
        p2, p3 = (apply_sample(sc, par, [k * v0]).parameter_values(model.parameters) for k in (2.0, 3.0))
        D[:, j] = (p2 - p0) / v0
        if not np.allclose(p3 - p0, 2 * (p2 - p0), rtol=1e-12, atol=1e-12 * np.abs(p0).max()):
            raise SensitivityError(
                f"{what} {name!r} does not enter the model parameters linearly; "
                "only scalings (E, E_1, joint_radius, sheave_m, ...) are supported"
            )
    return D


def _symbolic_actuation(sc: Scenario, names: list[str], theta: ca.SX):
    """actuation (t, theta) -> (l, v, a) with the profile parameters among ``names`` as symbols."""
    act = sc.actuation()
    profiles = dict(act.profiles)
    for j, name in enumerate(names):
        if not _is_profile_parameter(sc, name):
            continue
        for key, _ in slots(sc, name):
            _, actuator, field = key.split(".")
            if field in MOVING_BREAKS:
                raise SensitivityError(
                    f"sensitivity parameter {name!r} moves a break point of actuator "
                    f"{actuator!r}; derivatives with respect to switching times are not "
                    "supported"
                )
            prof = copy.copy(profiles[actuator])
            object.__setattr__(prof, field, theta[j])  # frozen dataclass; position() only does arithmetic
            profiles[actuator] = prof
    return act.function_of(profiles, theta)


# -- the start: statics and velocities as functions of theta ----------------------------------------


def _static_start(model: Model, p0, l0, dl0, D) -> tuple[np.ndarray, np.ndarray]:
    """Static q0 and dq0/dtheta by the implicit function theorem on the Newton system of :mod:`statics`."""
    st = static_equilibrium(model, p0, l0)
    n = model.n_q
    z = np.concatenate([st.q, st.tension])
    free = free_unknowns(model, held_coordinates(model))
    zs, ls, ps = ca.SX.sym("z", z.size), ca.SX.sym("l", model.m), ca.SX.sym("p", len(p0))
    r = residual_function(model)(zs, ls, ps)[0]
    jac = ca.Function("static_jac", [zs, ls, ps], [ca.jacobian(r, zs), ca.jacobian(r, ls), ca.jacobian(r, ps)])
    Rz, Rl, Rp = (np.asarray(a) for a in jac(z, l0, p0))
    rhs = (Rp @ D + Rl @ dl0)[free]
    dz = np.zeros((z.size, D.shape[1]))
    dz[free] = -scaled_lstsq(Rz[np.ix_(free, free)], rhs)  # the Newton step's own solve
    return st.q, dz[:n]


# -- the simulation as a CasADi expression -------------------------------------------------------


class _Graph:
    """theta -> histories (tension, alpha, beta, u_end on the grid up to ``t_last``), as one CasADi Function.

    The grid ends at ``t_last``, the last sample any output's derivative weighs: nothing after it moves the
    outputs' derivatives, so neither the forward taping nor the backward sweep goes further. ``refine``
    splits every output interval of the integrators in as many (see :func:`_refined`).
    """

    def __init__(
        self,
        sc: Scenario,
        model: Model,
        names: list[str],
        opts: SolverSection,
        compiled: bool,
        t_last: float,
        refine: int = 1,
    ):
        if model.constraint != "linear":
            raise SensitivityError("sensitivities run on the reduced ODE, which needs model.constraint = 'linear'")
        if sc.solver.start != "impulsive":
            raise SensitivityError("sensitivities support solver.start = 'impulsive' only")
        n_th = len(names)
        self.theta0 = np.array([nominal(sc, k) for k in names], float)
        self.p0 = sc.parameter_values(model.parameters)
        D = model_map(sc, model, names)
        th = ca.MX.sym("theta", n_th)
        P = self.p0 + D @ (th - self.theta0)
        act = _symbolic_actuation(sc, names, ca.SX.sym("theta", n_th))
        l0, v0, _ = act(0.0, th)
        dl0 = np.asarray(ca.Function("dl0", [th], [ca.jacobian(l0, th)])(self.theta0))
        q0n, dq0 = _static_start(model, self.p0, np.asarray(act(0.0, self.theta0)[0]).ravel(), dl0, D)
        q0 = q0n + dq0 @ (th - self.theta0)  # exact value and first derivative at theta0
        qd0 = impulsive_velocities(model, q0, l0, v0, P)
        dyn = (_Condensed if sc.model.reduction == "condensed" else _Reduced)(
            model, act, self.p0, P, th, opts, compiled
        )
        x = dyn.state(q0, qd0)
        breaks = sc.actuation().breakpoints(sc.t_end)
        self.grid, segs = output_segments(t_last, opts.dt, breaks, **dyn.chunking(t_last))
        cols = [x]
        # the adjoint sweep needs CasADi to prefer reverse mode inside the integrators: left to choose, it takes
        # forward mode for a single parameter, which needs second derivatives the compiled library does not have
        extra = (
            {"ad_weight": 1.0, "augmented_options": {"steps_per_checkpoint": STEPS_PER_CHECKPOINT}} if compiled else {}
        )
        segs = [(t0, _refined(tout, refine)) for t0, tout in segs]
        for t0, tout, F in chunk_integrators("cvodes", dyn.dae, segs, opts, dyn.scheme, "sens_chunk", extra):
            X = F(x0=x, p=ca.vertcat(dyn.parameters, t0))["xf"]
            cols += [X[:, k] for k in np.flatnonzero(on_grid(t0, tout, self.grid))]
            x = X[:, -1]
        # with a single parameter, CasADi's heuristic takes the full-Jacobian strategy for the adjoint graph and
        # runs one backward sweep per history block (13 sweeps in its virtual machine instead of 1 for n = 2 over
        # 0.3 s: 77 s against 0.74 s, the same derivative to 3e-10); jac_penalty = -1 keeps the one reverse sweep
        self.function = ca.Function(
            "histories",
            [th],
            list(self._histories(model, act, dyn, ca.horzcat(*cols), P, th)),
            ["theta"],
            HISTORIES,
            {"jac_penalty": -1} if compiled else {},
        )

    def _histories(self, model: Model, act: ca.Function, dyn, X, P, th):
        K = len(self.grid)
        l, v, a = act.map(K)(ca.DM(self.grid).T, ca.repmat(th, 1, K))
        Pk = ca.repmat(P, 1, K)
        q, qd, _, lam = dyn.outputs(K, X, l, v, a, Pk)
        u_end = model["cable_end_displacement"].map(K)(q, qd, l, v, a, Pk)
        iq = model.q_names
        alpha, beta = model.pose_names[3:5]
        return lam.T, q[iq.index(alpha), :].T, q[iq.index(beta), :].T, u_end.T


def _refined(tout: np.ndarray, refine: int) -> np.ndarray:
    """Output times with every interval split in ``refine`` equal parts.

    CVODES's backward sweep takes at most 500 steps per output interval (its default: CasADi 3.8 never calls
    CVodeSetMaxNumStepsB) and the adjoint resolves the cable modes that the sampled peak excites, which the
    forward solution may not carry: paper-swing n = 2 at rtol 1e-10 runs out at t = 0.23 s, before the
    actuation starts. More output times give the backward sweep more steps; they are not grid samples.
    """
    if refine == 1:
        return tout
    edges = np.concatenate([[0.0], tout])
    parts = [np.linspace(a, b, refine + 1)[1:] for a, b in zip(edges[:-1], edges[1:])]
    return np.round(np.concatenate(parts), 12)


class _Reduced:
    """The full model's dynamics in the graph: the reduced ODE of :mod:`cableswing.core.reduced_ode`."""

    def __init__(self, model: Model, act: ca.Function, p0, P, th, opts: SolverSection, compiled: bool):
        self.model, self.parameters = model, ca.vertcat(P, th)
        self.dae = ode_problem(model, act, compiled, th.numel())
        self.scheme = ode_scheme(model, p0, opts.scheme)

    def state(self, q0, qd0):
        ind = independent(self.model)
        return ca.vertcat(q0[ind], qd0[ind], ca.MX(n_integrals(self.model.m), 1))

    def chunking(self, t_last: float) -> dict:
        return {}  # the runtime's chunks (output_segments' default)

    def outputs(self, K: int, X, l, v, a, Pk):
        return reduced_functions(self.model, compiled=False)["reduced_outputs"].map(K)(X, l, v, a, Pk)


class _Condensed:
    """The condensed model's dynamics in the graph; its data c = c(p) is part of the graph, so that the
    derivatives with respect to the model parameters flow through it (:func:`condensed.data_function`)."""

    def __init__(self, model: Model, act: ca.Function, p0, P, th, opts: SolverSection, compiled: bool):
        condensation_data(model, p0)  # refuses a singular static response before any work
        self.model, self.C = model, data_function(model)(P)
        self.parameters = ca.vertcat(P, self.C, th)
        self.dae = condensed_problem(model, act, None, compiled, th.numel())
        self.scheme = condensed_scheme(opts.scheme)

    def state(self, q0, qd0):
        pose = pose_indices(self.model)
        return ca.vertcat(q0[pose], qd0[pose], ca.MX(n_integrals(self.model.m), 1))

    def chunking(self, t_last: float) -> dict:
        return {"chunk": t_last}  # as integrate_condensed: one chunk between break points

    def outputs(self, K: int, X, l, v, a, Pk):
        fn = condensed_functions(self.model, compiled=False)["condensed_outputs"]
        return fn.map(K)(X, l, v, a, Pk, ca.repmat(self.C, 1, K))


# -- outputs as linear functionals of the histories at their active samples ------------------------


def _one_hot(shape, index, value=1.0) -> np.ndarray:
    w = np.zeros(shape)
    w[index] = value
    return w


def _cable_weights(family: str, T: np.ndarray, u: np.ndarray, i: int) -> tuple[str, np.ndarray]:
    if family == "peak_tension":
        return "tension", _one_hot(T.shape, (int(np.argmax(T[:, i])), i))
    if family == "tension_range":
        return "tension", _one_hot(T.shape, (int(np.argmax(T[:, i])), i)) - _one_hot(
            T.shape, (int(np.argmin(T[:, i])), i)
        )
    rms = np.sqrt(np.mean(u[:, i] ** 2))
    w = np.zeros(u.shape)
    w[:, i] = u[:, i] / (u.shape[0] * rms)
    return "u_end", w


def output_weights(H: dict, name: str, grid: np.ndarray) -> tuple[str, np.ndarray]:
    """(history, w) with d output = sum(w * d history) at the nominal histories H (see the module docstring)."""
    T, u = H["tension"], H["u_end"]
    m = T.shape[1]
    family, cable, t = parse_output(name, m, float(grid[-1]))
    if family in ("peak_roll", "peak_pitch"):
        key = "alpha" if family == "peak_roll" else "beta"
        k = int(np.argmax(np.abs(H[key])))
        return key, _one_hot(H[key].shape, k, float(np.sign(H[key][k])))
    if family == "tension_at":
        k = int(np.clip(np.searchsorted(grid, t) - 1, 0, len(grid) - 2))
        s = (t - grid[k]) / (grid[k + 1] - grid[k])
        return "tension", _one_hot(T.shape, (k, cable - 1), 1 - s) + _one_hot(T.shape, (k + 1, cable - 1), s)
    if cable is None:  # the family's largest cable (outputs.py): differentiate that cable's value
        per = {
            "peak_tension": T.max(0),
            "tension_range": T.max(0) - T.min(0),
            "rms_u_end": np.sqrt(np.mean(u**2, axis=0)),
        }[family]
        cable = int(np.argmax(per)) + 1
    return _cable_weights(family, T, u, cable - 1)


# -- the entry point -----------------------------------------------------------------------------

MODES = ("forward", "adjoint")


def local_sensitivities(
    sc: Scenario,
    parameters: list[str],
    outputs: list[str],
    mode: str = "forward",
    model: Model | None = None,
    history: bool = False,
) -> Sensitivities:
    """Outputs and their exact derivatives with respect to ``parameters`` (names as in study ranges).

    ``mode``: "forward" (CVODES forward sensitivities, one direction per parameter: the whole histories'
    derivatives come with it; ``history=True`` keeps d tension / d theta on the grid) or "adjoint" (one
    backward sweep per output).
    """
    if mode not in MODES:
        raise SensitivityError(f"mode = {mode!r}: expected one of {MODES}")
    if history and mode != "forward":
        raise SensitivityError(
            "the whole tension history's derivative needs mode = 'forward' (the adjoint mode "
            "would take one backward sweep per sample and cable)"
        )
    if not parameters:
        raise SensitivityError("no parameters given: name at least one (e.g. E, m_c, amplitude)")
    try:  # the solver paths with sensitivities: the reduced ODE (full or condensed) on CVODES
        solver_path(sc.model, sc.solver, "sensitivities", sensitivities=mode)
    except ScenarioError as exc:
        raise SensitivityError(str(exc)) from None
    try:
        for name in parameters:
            slots(sc, name)
    except RangesError as exc:
        raise SensitivityError(str(exc).replace("study parameter", "sensitivity parameter")) from None
    after = [o for o in expand_outputs(outputs, sc.model.m, sc.t_end) if parse_output(o, sc.model.m)[0] in AFTER]
    if after:  # their weights (the extremes over a window) are not derived here; a study samples them
        raise SensitivityError(
            f"outputs {after}: local sensitivities do not differentiate the *_after outputs "
            f"({', '.join(AFTER)}); use them in a study (cs.Study), or the whole-run outputs here"
        )
    model = model or load_model(**sc.model_spec())
    outputs = expand_outputs(outputs, model.m, sc.t_end)
    tic = _time.perf_counter()
    # the nominal run (the compiled runtime, on the sweeps' integrator): values, and where each output is
    ds = simulate(sc.replace(integrator="cvodes"), model=model)
    wall = {"simulate_s": _time.perf_counter() - tic}
    H = {k: ds[k].values for k in HISTORIES}
    values = evaluate_outputs(ds, outputs)
    grid = ds.time.values
    weights = [output_weights(H, name, grid) for name in outputs]
    k_last = int(max(np.flatnonzero(np.any(w.reshape(len(grid), -1), axis=1)).max() for _, w in weights))
    if history:
        k_last = len(grid) - 1
    weights = [(k, w[: k_last + 1]) for k, w in weights]
    wall.update(build_s=0.0, derivatives_s=0.0, t_last=float(grid[k_last]))
    compiled = mode == "adjoint" and sc.solver.compiled
    for refine in REFINEMENTS:
        tic = _time.perf_counter()
        g = _Graph(sc, model, list(parameters), sc.solver, compiled, float(grid[k_last]), refine)
        wall["build_s"] += _time.perf_counter() - tic
        tic = _time.perf_counter()
        try:
            dY, Hg, dH = _derivatives(g, weights, mode, history)
            break
        except RuntimeError as exc:
            if "CVodeB" not in str(exc) or "TOO_MUCH_WORK" not in str(exc) or refine == REFINEMENTS[-1]:
                raise SensitivityError(f"the {mode} sweep failed: {str(exc).splitlines()[-1]}") from None
        finally:
            wall["derivatives_s"] += _time.perf_counter() - tic
    wall["refine"] = refine
    hist = None
    if history:
        K, m = H["tension"].shape
        hist = (g.grid, dH["tension"].reshape(m, K, -1).transpose(1, 0, 2))  # rows of vec(): column-major
    # every output is the sum of its weights times its history (a peak: the history at its sample; the RMS:
    # u / (K rms) times u): the graph's own outputs, to compare with the run's
    own = np.array([np.sum(w * Hg[k].reshape(w.shape)) for k, w in weights])
    return Sensitivities(
        outputs, list(parameters), g.theta0, values, dY, wall, hist, sc.model_description("sensitivities"), own
    )


def _derivatives(g: _Graph, weights, mode: str, history: bool = False):
    """(dY, the graph's histories, dH): one Function evaluation gives the histories with the derivatives."""
    th = ca.MX.sym("theta", g.theta0.size)
    hist = dict(zip(HISTORIES, g.function(th)))
    if mode == "forward":
        keys = sorted({k for k, _ in weights} | ({"tension"} if history else set()))
        J = ca.Function("dH", [th], [hist[k] for k in HISTORIES] + [ca.jacobian(ca.vec(hist[k]), th) for k in keys])
        res = [np.asarray(r) for r in J.call([g.theta0])]
        dH = dict(zip(keys, res[len(HISTORIES) :]))
        dY = np.array([np.ravel(w, order="F") @ dH[k] for k, w in weights])
        return dY, dict(zip(HISTORIES, res)), dH
    # one reverse sweep per output (ca.gradient is reverse mode): the backward CVODES integration
    grads = [ca.gradient(ca.dot(ca.DM(w.reshape(hist[k].shape, order="F")), hist[k]), th) for k, w in weights]
    res = ca.Function("dY", [th], [hist[k] for k in HISTORIES] + [ca.horzcat(*grads).T]).call([g.theta0])
    return np.asarray(res[-1]), dict(zip(HISTORIES, (np.asarray(r) for r in res))), None


def central_differences(
    sc: Scenario, parameters: list[str], outputs: list[str], rel: float, model: Model | None = None
) -> np.ndarray:
    """(outputs x parameters) central differences of the same simulation, relative step ``rel``: the check
    on the derivatives above (never used to compute them). ``outputs`` must be expanded names."""
    model = model or load_model(**sc.model_spec())
    out = np.zeros((len(outputs), len(parameters)))
    for j, name in enumerate(parameters):
        v0 = nominal(sc, name)
        par = [StudyParameter(name, 0.0, 0.0, v0)]
        y = [
            evaluate_outputs(simulate(apply_sample(sc, par, [v0 * (1 + s * rel)]), model=model), outputs)
            for s in (1, -1)
        ]
        out[:, j] = (y[0] - y[1]) / (2 * rel * v0)
    return out
