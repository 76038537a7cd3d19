"""The plant a motion is designed on: the condensed model as CasADi expressions of (x, l, v, a) per actuator.

The optimiser needs a smooth, cheap model whose derivatives CasADi forms
itself: the condensed model (:mod:`cableswing.core.condensed`, 12 pose
states, no cable modes) in its uncompiled SX form, with the static-response
data ``c`` and the parameters ``p`` fixed to numbers. The actuators' (l, v,
a) enter per actuator and are spread over the cables by the actuator map.

A :class:`Plant` holds what the transcription needs: ``ode`` (x, l, v, a) ->
xdot, ``tension`` (x, l, v, a) -> cable tensions, the energy norm ``W`` of
the platform linearised about its static state (so that 1/2 dx^T W dx is the
energy of a free oscillation dx), and the static state. Any other model with
the same four members (a single mode in the tests) goes through the same
optimiser.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..config.scenario import Scenario
from ..errors import CableswingError
from .condensed import condensation_data, condensed_functions, pose_indices
from .model import Model
from .reduced_ode import n_integrals
from .statics import StaticState, static_equilibrium

#: relative distance of f * period from an integer below which the periodic orbit is refused as resonant
RESONANCE = 1e-3
MAX_NEWTON = 20


class PeriodicOrbitError(CableswingError, RuntimeError):
    """The steady periodic swing of a target motion could not be found (resonance, or no convergence)."""


@dataclass
class Plant:
    """An inner model: ``ode`` and ``tension`` are ca.Functions of (x, l, v, a), l, v, a per actuator."""

    ode: ca.Function
    tension: ca.Function
    force: ca.Function
    W: np.ndarray
    A: np.ndarray
    x_static: np.ndarray
    state_names: tuple
    n_act: int

    @property
    def n_x(self) -> int:
        return self.W.shape[0]

    def energy(self, dx) -> float:
        """1/2 dx^T W dx: the energy of the free oscillation dx about the static state, J."""
        dx = np.asarray(dx, float).ravel()
        return 0.5 * float(dx @ self.W @ dx)


def actuator_map(sc: Scenario) -> tuple[list[str], np.ndarray]:
    """Actuator names and the m x n_act matrix that gives the cables' l from the actuators' l."""
    names = list(sc.actuators)
    P = np.zeros((sc.model.m, len(names)))
    for k, name in enumerate(names):
        for c in sc.actuators[name]["cables"]:
            P[c - 1, k] = 1.0
    return names, P


def condensed_plant(sc: Scenario, model: Model, l_static) -> Plant:
    """The condensed model of ``sc`` (on ``model``) with p and c fixed; linearised about the rest at ``l_static``."""
    p = sc.parameter_values(model.parameters)
    c = condensation_data(model, p)
    names, P = actuator_map(sc)
    n_act = len(names)
    x = ca.SX.sym("x", 12)
    l, v, a = (ca.SX.sym(k, n_act) for k in ("l", "v", "a"))
    xdot, lam, force, args, qqd = plant_expressions(model, P, x, l, v, a, ca.DM(p), ca.DM(c))
    ins, in_names = [x, l, v, a], ["x", "l", "v", "a"]
    ode = ca.Function("plant_ode", ins, [xdot], in_names, ["xdot"], {"cse": True})
    tension = ca.Function("plant_tension", ins, [lam], in_names, ["tension"], {"cse": True})
    force_fn = ca.Function("plant_force", ins, [force], in_names, ["force"], {"cse": True})
    l0 = np.asarray(l_static, float)
    x_static = rest_state(sc, model, l0)
    Mr = ca.Function("Mr", ins, [_kinetic_matrix(model, *qqd, x, args)])
    z = np.zeros(n_act)
    M = np.asarray(Mr(x_static, l0, z, z))
    A = np.asarray(ca.Function("A", ins, [ca.jacobian(xdot, x)])(x_static, l0, z, z))
    K = -M @ A[6:, :6]
    W = np.zeros((12, 12))
    W[:6, :6], W[6:, 6:] = 0.5 * (K + K.T), 0.5 * (M + M.T)
    state = tuple(model.pose_names) + tuple(f"{k}_dot" for k in model.pose_names)
    return Plant(ode, tension, force_fn, W, A, x_static, state, n_act)


def plant_expressions(model: Model, P: np.ndarray, x, l, v, a, p, c) -> tuple:
    """(xdot, tensions, force per actuator, the condensed functions' arguments, (q, qd)) of the 12 plant states
    ``x`` with the actuators' ``l, v, a`` spread over the cables by ``P``; ``p`` and ``c`` numbers or expressions."""
    fns = condensed_functions(model, compiled=False)
    Pm = ca.DM(P)
    xi = ca.vertcat(x, ca.SX.zeros(n_integrals(model.m)))
    args = (xi, Pm @ l, Pm @ v, Pm @ a, p, c)
    xdot = fns["condensed_ode"](*args)[:12]
    q, qd, qdd, lam = fns["condensed_outputs"](*args)
    force = model["actuator_force"](q, qd, Pm @ l, Pm @ v, Pm @ a, p, qdd, lam)
    # the force per actuator: the sum over the cables it drives
    return xdot, lam, Pm.T @ force, args, (q, qd)


def motion_expressions(profiles: list, t) -> tuple:
    """(l, v, a) per actuator of a list of profiles at the symbol ``t`` (their numbers may be symbols too)."""
    l = ca.vertcat(*[ca.SX(p.position(t)) for p in profiles])
    v = ca.jacobian(l, t)
    return l, v, ca.jacobian(v, t)


def motion_function(profiles: list) -> ca.Function:
    """t -> (l, v, a) per actuator of a list of profiles."""
    t = ca.SX.sym("t")
    return ca.Function("motion", [t], list(motion_expressions(profiles, t)))


def rest_statics(sc: Scenario, model: Model, l_act) -> StaticState:
    """The static equilibrium (q, tensions) with the actuators at ``l_act``."""
    _, P = actuator_map(sc)
    return static_equilibrium(model, sc.parameter_values(model.parameters), P @ np.asarray(l_act, float))


def rest_state(sc: Scenario, model: Model, l_act) -> np.ndarray:
    """The plant state (pose, pose rates) at rest in static equilibrium with the actuators at ``l_act``."""
    return np.concatenate([rest_statics(sc, model, l_act).q[pose_indices(model)], np.zeros(6)])


def _kinetic_matrix(model: Model, q, qd, x, args) -> ca.SX:
    """T^T M T, T = d qd / d pose_d: the platform's mass matrix with the cables in their static response."""
    T = ca.jacobian(qd, x[6:12])
    M = model["mass_matrix"](q, qd, *args[1:5])
    return T.T @ M @ T


def natural_frequencies(plant: Plant) -> np.ndarray:
    """Undamped frequencies of the linearised plant, Hz (a check of W against the modes analysis)."""
    n = plant.n_x // 2
    K, M = plant.W[:n, :n], plant.W[n:, n:]
    w2 = np.sort(np.linalg.eigvals(np.linalg.solve(M, K)).real)
    return np.sqrt(np.clip(w2, 0.0, None)) / (2 * np.pi)


def integrator_over(plant: Plant, motion: ca.Function, period: float, rtol: float = 1e-10) -> ca.Function:
    """CVODES over [0, period] of the plant driven by ``motion`` t -> (l, v, a): x0 -> x(period)."""
    t, x = ca.SX.sym("t"), ca.SX.sym("x", plant.n_x)
    l, v, a = motion(t)
    dae = {"t": t, "x": x, "ode": plant.ode(x, l, v, a)}
    opts = {"abstol": rtol * 1e-3, "reltol": rtol, "max_num_steps": 200000}
    return ca.integrator("orbit", "cvodes", dae, 0.0, period, opts)


def periodic_orbit(plant: Plant, motion: ca.Function, period: float, x_guess=None, tol: float = 1e-6) -> np.ndarray:
    """The state at t = 0 of the steady periodic swing under ``motion`` (period ``period``): periodic shooting.

    Quasi-Newton iterations on x(period; x0) - x0 = 0 (CVODES at rtol 1e-10). Undamped, the orbit is the
    forced response without the free oscillation; it exists unless a natural frequency is a multiple of
    1/period (then I - monodromy is singular: refused).
    """
    freqs = natural_frequencies(plant)
    near = [f for f in freqs if f > 1e-6 and abs(f * period - round(f * period)) < RESONANCE * f * period]
    if near:
        raise PeriodicOrbitError(
            f"no periodic swing of period {period:g} s: the natural frequency {near[0]:.6g} Hz is a multiple "
            f"of {1 / period:g} Hz to within {RESONANCE:g} (resonance)"
        )
    from scipy.linalg import expm

    F = integrator_over(plant, motion, period)
    x0 = np.asarray(plant.x_static if x_guess is None else x_guess, float).copy()
    # the monodromy matrix of the linearised plant: the swing is nearly linear, so this quasi-Newton
    # iteration contracts by the nonlinearity's share per step (measured: 4 plain CVODES runs of 0.2 s on
    # paper-swing), where Newton with CVODES's 12 forward sensitivities of the uncompiled model took 34 s
    J = expm(plant.A * period) - np.eye(plant.n_x)
    for _ in range(MAX_NEWTON):
        r = np.asarray(F(x0=x0)["xf"]).ravel() - x0
        # the coordinates without stiffness (x, y, gamma of the linear constraints) make J singular: their
        # least-norm step leaves them where they are
        dx = np.linalg.lstsq(J, -r, rcond=1e-10)[0]
        x0 = x0 + dx
        size = max(np.sqrt(2 * plant.energy(x0 - plant.x_static)), 1.0)
        if np.sqrt(2 * plant.energy(dx)) <= tol * size:
            return x0
    raise PeriodicOrbitError(f"periodic shooting over {period:g} s did not converge in {MAX_NEWTON} iterations")
