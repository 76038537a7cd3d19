"""Energy properties of the derived equations (docs/model.md sections 3 and 5).

1. With eta = 0 and the actuators at rest, Q is conservative: at zero
   velocity Q = -grad_q V, with V the separately emitted potential energy.
2. Power balance, dE/dt = sum_i F_i v_i - 2 D, at random states with the
   accelerations and tensions of the constrained equations of motion
   (M qdd = Q + G^T lam, G qdd + gamma = 0) and constraint-consistent
   velocities. dE/dt is taken by algorithmic differentiation of the emitted
   energy, so the check couples four emitted functions that SymPy derived
   separately (M, Q, F and E). It holds for both constraint variants and any
   damping; tolerance 1e-9 of the largest power term.
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from .conftest import parameters

CASES = [(3, "paper", (3, 3, 3, 3)), (2, "enriched", (3, 3, 3, 3)), (2, "paper", (1, 1)), (3, "enriched", (1, 1))]


def _sym(model):
    names = ("q", "qd", "l", "v", "a")
    sizes = (model.n_q, model.n_q, model.m, model.m, model.m)
    return [ca.SX.sym(k, s) for k, s in zip(names, sizes)] + [ca.SX.sym("p", len(model.p_names))]


@pytest.mark.parametrize("n,basis,sheaves", CASES)
@pytest.mark.parametrize("constraint", ["linear", "exact"])
def test_forces_are_conservative_at_rest(models, n, basis, sheaves, constraint):
    model = models(n, basis, constraint, sheaves)
    q, qd, l, v, a, p = _sym(model)
    V = model["energy"](q, qd, l, v, a, p)[1]
    grad = ca.Function("grad", [q, l, p], [ca.gradient(V, q)])
    rng = np.random.default_rng(4)
    for _ in range(4):
        pv = parameters(model, rng, eta=0.0)
        qv = rng.normal(0, 1e-2, model.n_q)
        lv = rng.uniform(-0.3, 0.3, model.m)
        zq, zm = np.zeros(model.n_q), np.zeros(model.m)
        Q = np.asarray(model["generalized_forces"](qv, zq, lv, zm, zm, pv)).ravel()
        np.testing.assert_allclose(Q, -np.asarray(grad(qv, lv, pv)).ravel(), rtol=1e-10, atol=1e-9)


def _consistent_state(model, p, rng):
    q = rng.normal(0, 1e-2, model.n_q)
    qd = rng.normal(0, 1e-1, model.n_q)
    l, v, a = rng.uniform(-0.3, 0.3, (3, model.m))
    G = np.asarray(model["constraint_jacobian"](q, qd, l, v, a, p))
    rate = np.asarray(model["constraint_rate"](q, qd, l, v, a, p)).ravel()
    qd = qd - G.T @ np.linalg.solve(G @ G.T, rate)
    return q, qd, l, v, a


@pytest.mark.parametrize("n,basis,sheaves", CASES)
@pytest.mark.parametrize("constraint", ["linear", "exact"])
@pytest.mark.parametrize("eta", [0.0, 1e-3])
def test_power_balance(models, n, basis, sheaves, constraint, eta):
    model = models(n, basis, constraint, sheaves)
    q, qd, l, v, a, p = _sym(model)
    qdd = ca.SX.sym("qdd", model.n_q)
    E = model["energy"](q, qd, l, v, a, p)[2]
    dE = ca.jtimes(E, ca.vertcat(q, qd, l, v), ca.vertcat(qd, qdd, v, a))
    dEdt = ca.Function("dEdt", [q, qd, l, v, a, p, qdd], [dE])
    rng = np.random.default_rng(9)
    for _ in range(4):
        pv = parameters(model, rng, eta=eta)
        x = _consistent_state(model, pv, rng)
        M = np.asarray(model["mass_matrix"](*x, pv))
        Q = np.asarray(model["generalized_forces"](*x, pv)).ravel()
        G = np.asarray(model["constraint_jacobian"](*x, pv))
        gamma = np.asarray(model["constraint_acceleration_bias"](*x, pv)).ravel()
        K = np.block([[M, -G.T], [G, np.zeros((model.m, model.m))]])
        sol = np.linalg.solve(K, np.concatenate([Q, -gamma]))
        acc, lam = sol[: model.n_q], sol[model.n_q :]
        F = np.asarray(model["actuator_force"](*x, pv, acc, lam)).ravel()
        D = float(model["dissipation"](*x, pv))
        v_ = x[3]
        lhs = float(dEdt(*x, pv, acc))
        scale = max(abs(lhs), np.abs(F * v_).sum(), 2 * abs(D))
        assert lhs == pytest.approx(F @ v_ - 2 * D, abs=1e-9 * scale)
        if eta > 0:
            assert D > 0
