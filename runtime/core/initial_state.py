"""The state at t = 0: consistent velocities and accelerations (docs/model.md section 7).

The start is the static equilibrium at l(0) (:mod:`cableswing.core.statics`);
:func:`initial_velocities` adds velocities that satisfy the velocity
constraint G qd + dg/dl v(0) = 0, and :func:`consistent_accelerations` the
accelerations and tensions of a state. Or (``solver.start = "periodic"``)
:func:`periodic_start`: the steady swing of the actuation's first period.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from ..config.checks import ScenarioError
from ..config.scenario import Scenario
from .condensed import condensation_data, condensed_functions
from .model import Model
from .motion_plant import actuator_map, condensed_plant, motion_function, periodic_orbit
from .reduced_ode import n_integrals
from .statics import StaticState, static_equilibrium

#: the starts from static equilibrium, by how their velocities are chosen
VELOCITY_STARTS = ("impulsive", "translate")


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
    return sol[: model.n_q], sol[model.n_q :]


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
    """Velocities consistent with G qd + dg/dl v(0) = 0 (docs/model.md section 7).

    ``impulsive``: those of least kinetic energy (the state just after an
    impulsive start from rest); ``translate``: cables at constant strain
    (modal rates zero) and the platform moving with the actuators.
    """
    if start not in VELOCITY_STARTS:
        raise ScenarioError(f"solver.start must be one of {VELOCITY_STARTS} here, got {start!r}")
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
        raise ScenarioError(
            "start = 'translate' is inconsistent for this actuation: the platform cannot move with "
            f"actuator rates v(0) = {np.round(v0, 6).tolist()} m/s without stretching the cables; "
            "use start = 'impulsive'"
        )
    qd = zq.copy()
    qd[-6:] = pose_d
    return qd


def initial_state(model: Model, p, act: ca.Function, start: str) -> tuple[StaticState, np.ndarray]:
    """The static equilibrium at l(0) and the start velocities of ``start``."""
    l0, v0, _ = (np.asarray(x).ravel() for x in act(0.0))
    st = static_equilibrium(model, p, l0)
    qd0 = initial_velocities(model, p, st.q, l0, v0, start)
    return st, qd0


def periodic_start(sc: Scenario, model: Model, period: float) -> tuple[np.ndarray, np.ndarray]:
    """(q, qd) at t = 0 of the steady periodic swing under the actuation's first ``period`` seconds.

    The swing is found by :func:`periodic_orbit` on the condensed model of ``model`` (cables in their static
    response) and lifted to all of ``model``'s coordinates by that response: the cable modes carry no free
    vibration of their own at t = 0.
    """
    names, _ = actuator_map(sc)
    profiles = sc.actuation().profiles
    motion = motion_function([profiles[n] for n in names])
    plant = condensed_plant(sc, model, np.asarray(motion(0.0)[0], float).ravel())
    x0 = periodic_orbit(plant, motion, period, plant.x_static)
    p = sc.parameter_values(model.parameters)
    lva = (np.asarray(x, float).ravel() for x in sc.actuation().function()(0.0))
    xi = np.concatenate([x0, np.zeros(n_integrals(model.m))])
    outputs = condensed_functions(model, compiled=False)["condensed_outputs"]
    q, qd, *_ = outputs(xi, *lva, p, condensation_data(model, p))
    return np.asarray(q, float).ravel(), np.asarray(qd, float).ravel()
