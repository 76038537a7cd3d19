"""Structure of the emitted mass matrix and constraint Jacobians (docs/model.md section 5)."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

from cableswing.modeling.platform import Platform

from .conftest import parameters

CASES = [(2, "paper", (3, 3, 3, 3)), (4, "enriched", (3, 3, 3, 3)), (3, "paper", (1, 1)), (2, "enriched", (1, 1))]


def _state(model, rng):
    return (rng.normal(0, 1e-2, model.n_q), rng.normal(0, 1e-1, model.n_q), *rng.uniform(-0.3, 0.3, (3, model.m)))


@pytest.mark.parametrize("n,basis,sheaves", CASES)
@pytest.mark.parametrize("constraint", ["linear", "exact"])
def test_mass_matrix_symmetric_positive_definite(models, n, basis, sheaves, constraint):
    model = models(n, basis, constraint, sheaves)
    rng = np.random.default_rng(3)
    for _ in range(5):
        p = parameters(model, rng)
        q, qd, l, v, a = _state(model, rng)
        q[-3:] = rng.uniform(-0.5, 0.5, 3)  # large angles: M_p(theta) must stay definite
        M = np.asarray(model["mass_matrix"](q, qd, l, v, a, p))
        np.testing.assert_allclose(M, M.T, rtol=0, atol=1e-9 * np.abs(M).max())
        assert np.linalg.eigvalsh(M).min() > 0


@pytest.mark.parametrize("n,basis,sheaves", CASES)
def test_linear_jacobian_has_the_rows_of_model_md(models, n, basis, sheaves):
    """Rows [U_1(1) .. U_n(1) in the cable's block; 0, 0, 1, y_i, -x_i, 0]."""
    model = models(n, basis, "linear", sheaves)
    rng = np.random.default_rng(5)
    p = parameters(model, rng)
    G = np.asarray(model["constraint_jacobian"](*_state(model, rng), p))
    P = dict(zip(model.p_names, p))
    k = np.arange(1, n + 1)
    ends = np.sqrt(2) * np.sin((2 * k - 1) * np.pi / 2)
    ends = np.concatenate([[1.0], ends]) if basis == "enriched" else ends
    want = np.zeros_like(G)
    for i in range(model.m):
        want[i, model.cable_block(i)] = ends
        want[i, -6:] = [0, 0, 1, P[f"joint_y_{i + 1}"], -P[f"joint_x_{i + 1}"], 0]
    np.testing.assert_allclose(G, want, rtol=0, atol=1e-14)


@pytest.mark.parametrize("n,basis,sheaves", CASES)
def test_exact_constraint_reduces_to_linear_at_reference(models, n, basis, sheaves):
    lin, ex = models(n, basis, "linear", sheaves), models(n, basis, "exact", sheaves)
    p = parameters(lin, np.random.default_rng(11))
    z, zm = np.zeros(lin.n_q), np.zeros(lin.m)
    for f in ("constraint", "constraint_jacobian", "constraint_rate"):
        a = np.asarray(lin[f](z, z, zm, zm, zm, p))
        b = np.asarray(ex[f](z, z, zm, zm, zm, p))
        np.testing.assert_allclose(b, a, rtol=0, atol=1e-12)
    # and to first order nearby: g_exact - g_linear is second order in the pose
    rng = np.random.default_rng(2)
    q = np.zeros(lin.n_q)
    q[-6:] = rng.normal(0, 1, 6)
    diffs = []
    for h in (1e-3, 1e-4):
        d = np.asarray(ex["constraint"](h * q, z, zm, zm, zm, p)) - np.asarray(
            lin["constraint"](h * q, z, zm, zm, zm, p)
        )
        diffs.append(np.abs(d).max())
    assert diffs[1] < diffs[0] / 50  # ratio 100 for a quadratic remainder


def test_rate_matrix_gives_body_angular_velocity():
    """E(theta) theta_dot equals the axial vector of R^T dR/dt."""
    pf = Platform()
    t = sp.Symbol("t")
    angles = [sp.Function(n)(t) for n in ("a", "b", "c")]
    subs = dict(zip([pf.alpha, pf.beta, pf.gamma], angles))
    R = pf.rotation().subs(subs)
    W = (R.T * R.diff(t)).applyfunc(sp.simplify)
    omega = sp.Matrix([W[2, 1], W[0, 2], W[1, 0]])
    E = pf.rate_matrix().subs(subs) * sp.Matrix([f.diff(t) for f in angles])
    assert (omega - E).applyfunc(sp.simplify) == sp.zeros(3, 1)
