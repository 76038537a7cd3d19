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

Cost. The adjoint sweep runs on the compiled reduced ODE (runtime/core/reduced_ode.py
gives it the exact Jacobian and the reverse derivative ``adj1_reduced_ode``).
Forward sensitivities run in CasADi's virtual machine: CasADi's forward
sensitivity equations need second derivatives of the right-hand side, which
the compiled library (first derivatives only) does not carry. The output
histories are evaluated in the virtual machine in both modes (once per grid
point, not per step).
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
from ..config.ranges import RangesError, StudyParameter, apply_sample, nominal, slots
from ..config.scenario import Scenario
from ..config.sections import SolverSection
from ..core.initial_state import impulsive_velocities
from ..core.integration_loop import chunk_integrators, on_grid, output_segments
from ..core.model import Model, load_model
from ..core.ode import ode_problem, ode_scheme
from ..core.pipeline import simulate
from ..core.reduced_ode import independent, n_integrals, reduced_functions
from ..core.statics import free_unknowns, held_coordinates, residual_function, scaled_lstsq, static_equilibrium
from .outputs import evaluate_outputs, expand_outputs, parse_output

MOVING_BREAKS = ("t_start", "t0", "duration")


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


def _model_map(sc: Scenario, model: Model, names: list[str]) -> np.ndarray:
    """dp/dtheta (n_p x n_theta) of the model parameters: exact, for maps checked to be linear."""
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
                f"sensitivity parameter {name!r} does not enter the model parameters linearly; "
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
    """theta -> histories (tension, alpha, beta, u_end on the grid), as one CasADi Function."""

    def __init__(self, sc: Scenario, model: Model, names: list[str], opts: SolverSection, compiled: bool):
        if model.constraint != "linear":
            raise SensitivityError("sensitivities run on the reduced ODE, which needs model.constraint = 'linear'")
        if sc.solver.start != "impulsive":
            raise SensitivityError("sensitivities support solver.start = 'impulsive' only")
        n_th = len(names)
        self.theta0 = np.array([nominal(sc, k) for k in names], float)
        self.p0 = sc.parameter_values(model.parameters)
        D = _model_map(sc, model, names)
        th = ca.MX.sym("theta", n_th)
        P = self.p0 + D @ (th - self.theta0)
        act = _symbolic_actuation(sc, names, ca.SX.sym("theta", n_th))
        l0, v0, _ = act(0.0, th)
        dl0 = np.asarray(ca.Function("dl0", [th], [ca.jacobian(l0, th)])(self.theta0))
        q0n, dq0 = _static_start(model, self.p0, np.asarray(act(0.0, self.theta0)[0]).ravel(), dl0, D)
        q0 = q0n + dq0 @ (th - self.theta0)  # exact value and first derivative at theta0
        qd0 = impulsive_velocities(model, q0, l0, v0, P)
        ind = independent(model)
        x = ca.vertcat(q0[ind], qd0[ind], ca.MX(n_integrals(model.m), 1))
        self.grid, segs = output_segments(sc.t_end, opts.dt, sc.actuation().breakpoints(sc.t_end))
        scheme = ode_scheme(model, self.p0, opts.scheme)
        dae = ode_problem(model, act, compiled, n_th)
        cols = [x]
        # the adjoint sweep needs CasADi to prefer reverse mode inside the integrators: left to choose, it takes
        # forward mode for a single parameter, which needs second derivatives the compiled library does not have
        extra = {"ad_weight": 1.0} if compiled else {}
        for t0, tout, F in chunk_integrators("cvodes", dae, segs, opts, scheme, "sens_chunk", extra):
            X = F(x0=x, p=ca.vertcat(P, th, t0))["xf"]
            cols += [X[:, k] for k in np.flatnonzero(on_grid(t0, tout, self.grid))]
            x = X[:, -1]
        self.function = ca.Function(
            "histories",
            [th],
            list(self._histories(model, act, ca.horzcat(*cols), P, th)),
            ["theta"],
            ["tension", "alpha", "beta", "u_end"],
        )

    def _histories(self, model: Model, act: ca.Function, X, P, th):
        K = len(self.grid)
        l, v, a = act.map(K)(ca.DM(self.grid).T, ca.repmat(th, 1, K))
        Pk = ca.repmat(P, 1, K)
        q, qd, _, lam = reduced_functions(model, compiled=False)["reduced_outputs"].map(K)(X, l, v, a, Pk)
        u_end = model["cable_end_displacement"].map(K)(q, qd, l, v, a, Pk)
        iq = model.q_names
        alpha, beta = model.pose_names[3:5]
        return lam.T, q[iq.index(alpha), :].T, q[iq.index(beta), :].T, u_end.T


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
    if sc.model.reduction != "none":
        raise SensitivityError(
            f"model.reduction = {sc.model.reduction!r}: local sensitivities are built on the full model "
            "only; set model.reduction = 'none'"
        )
    if history and mode != "forward":
        raise SensitivityError(
            "the whole tension history's derivative needs mode = 'forward' (the adjoint mode "
            "would take one backward sweep per sample and cable)"
        )
    if not parameters:
        raise SensitivityError("no parameters given: name at least one (e.g. E, m_c, amplitude)")
    if sc.solver.integrator != "cvodes":
        raise SensitivityError(
            f"solver.integrator = {sc.solver.integrator!r}: sensitivities run through CVODES "
            "(its forward and adjoint sweeps); set solver.integrator = 'cvodes'"
        )
    if sc.solver.method != "ode":
        raise SensitivityError(
            f"solver.method = {sc.solver.method!r}: sensitivities are computed through the reduced "
            "ODE (CVODES) only; drop solver=dae (both paths integrate the same equations)"
        )
    try:
        for name in parameters:
            slots(sc, name)
    except RangesError as exc:
        raise SensitivityError(str(exc).replace("study parameter", "sensitivity parameter")) from None
    model = model or load_model(**sc.model_spec())
    outputs = expand_outputs(outputs, model.m, sc.t_end)
    tic = _time.perf_counter()
    g = _Graph(sc, model, list(parameters), sc.solver, compiled=mode == "adjoint" and sc.solver.compiled)
    wall = {"build_s": _time.perf_counter() - tic}
    tic = _time.perf_counter()
    H = dict(zip(("tension", "alpha", "beta", "u_end"), (np.asarray(h) for h in g.function(g.theta0))))
    for k in ("alpha", "beta"):
        H[k] = H[k].ravel()
    wall["simulate_s"] = _time.perf_counter() - tic
    ds = xr.Dataset(
        {
            "tension": (("time", "cable"), H["tension"]),
            "alpha": ("time", H["alpha"]),
            "beta": ("time", H["beta"]),
            "u_end": (("time", "cable"), H["u_end"]),
        },
        coords={"time": g.grid, "cable": np.arange(1, model.m + 1)},
    )
    values = evaluate_outputs(ds, outputs)
    weights = [output_weights(H, name, g.grid) for name in outputs]
    tic = _time.perf_counter()
    dY, dH = _derivatives(g, weights, mode, history)
    wall["derivatives_s"] = _time.perf_counter() - tic
    hist = None
    if history:
        K, m = H["tension"].shape
        hist = (g.grid, dH["tension"].reshape(m, K, -1).transpose(1, 0, 2))  # rows of vec(): column-major
    return Sensitivities(outputs, list(parameters), g.theta0, values, dY, wall, hist, sc.model_description())


def _derivatives(g: _Graph, weights, mode: str, history: bool = False):
    th = ca.MX.sym("theta", g.theta0.size)
    hist = dict(zip(("tension", "alpha", "beta", "u_end"), g.function(th)))
    if mode == "forward":
        keys = sorted({k for k, _ in weights} | ({"tension"} if history else set()))
        J = ca.Function("dH", [th], [ca.jacobian(ca.vec(hist[k]), th) for k in keys])
        dH = dict(zip(keys, (np.asarray(j) for j in J.call([g.theta0]))))
        return np.array([np.ravel(w, order="F") @ dH[k] for k, w in weights]), dH
    # one reverse sweep per output (ca.gradient is reverse mode): the backward CVODES integration
    grads = [ca.gradient(ca.dot(ca.DM(w.reshape(hist[k].shape, order="F")), hist[k]), th) for k, w in weights]
    return np.asarray(ca.Function("dY", [th], [ca.horzcat(*grads).T])(g.theta0)), None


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
