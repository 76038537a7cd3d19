"""Closed-form mode integrals and the emitted energies against numerical quadrature (scipy).

Reference: direct quadrature of docs/model.md section 3's integrals with the trial
functions written out again in numpy, at random parameters and states.
Tolerance 1e-9 relative: quad is accurate to ~1e-12 on these smooth integrands.
"""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp
from scipy.integrate import quad

from cableswing.modeling.basis import Basis

from .conftest import parameters


def trial(basis: str, n: int):
    """The trial functions and slopes, written independently of the modeling code."""
    ks = np.arange(1, n + 1)
    w = (2 * ks - 1) * np.pi / 2

    def U(x):
        s = np.sqrt(2) * np.sin(w * x)
        return np.concatenate([[x], s]) if basis == "enriched" else s

    def dU(x):
        s = np.sqrt(2) * w * np.cos(w * x)
        return np.concatenate([[1.0], s]) if basis == "enriched" else s

    return U, dU


def _quad(f):
    return quad(f, 0, 1, epsabs=1e-14, epsrel=1e-12, limit=200)[0]


@pytest.mark.parametrize("kind", ["paper", "enriched"])
def test_integral_matrices_match_quadrature(kind):
    n = 5
    b = Basis(n, kind)
    U, dU = trial(kind, n)
    N = len(b)
    mass = np.array(b.mass().evalf(), float)
    stiff = np.array(b.stiffness().evalf(), float)
    load = np.array(b.load().evalf(), float).ravel()
    for i in range(N):
        assert load[i] == pytest.approx(_quad(lambda x: U(x)[i]), rel=1e-10)
        for j in range(N):
            assert mass[i, j] == pytest.approx(_quad(lambda x: U(x)[i] * U(x)[j]), rel=1e-10, abs=1e-13)
            assert stiff[i, j] == pytest.approx(_quad(lambda x: dU(x)[i] * dU(x)[j]), rel=1e-10, abs=1e-11)


@pytest.mark.parametrize("kind", ["paper", "enriched"])
def test_tail_load_matches_quadrature_at_random_boundaries(kind):
    rng = np.random.default_rng(1)
    b = Basis(4, kind)
    U, _ = trial(kind, 4)
    lo = sp.Symbol("lo")
    tail = sp.lambdify(lo, b.tail_load(lo), "numpy")
    for x0 in rng.uniform(0.05, 0.95, 5):
        got = np.asarray(tail(x0), float).ravel()
        want = [quad(lambda x: U(x)[i], x0, 1, epsabs=1e-14)[0] for i in range(len(b))]
        np.testing.assert_allclose(got, want, rtol=1e-11, atol=1e-14)


def reference_energy(model, p, q, qd, l, v, basis, n):
    """Kinetic and potential energy by quadrature of docs/model.md sections 3 and 4."""
    P = dict(zip(model.p_names, p))
    U, dU = trial(basis, n)
    T = V = 0.0
    for i in range(model.m):
        c = i + 1
        rho, L, EA = P[f"rho_{c}"], P[f"L_{c}"], P[f"E_{c}"] * P[f"A_{c}"]
        qi, qdi = q[model.cable_block(i)], qd[model.cable_block(i)]
        ns = model.manifest["sheaves"][i]
        s = [P[f"sheave_s_{c}_{j}"] for j in range(1, ns + 1)]
        ms = [P[f"sheave_m_{c}_{j}"] for j in range(1, ns + 1)]
        T += 0.5 * rho * L * _quad(lambda x: (v[i] + U(x) @ qdi) ** 2)
        T += sum(0.5 * mj * (v[i] + U((sj - l[i]) / L) @ qdi) ** 2 for sj, mj in zip(s, ms))
        V += 0.5 * EA / L * _quad(lambda x: (dU(x) @ qi) ** 2)
        xv = (s[-1] - l[i]) / L
        V -= rho * P["g"] * L * quad(lambda x: l[i] + L * x + U(x) @ qi - s[-1], xv, 1, epsabs=1e-14)[0]
    x, y, z, al, be, ga = q[-6:]
    Ic = np.array(
        [[P["I_xx"], P["I_xy"], P["I_xz"]], [P["I_xy"], P["I_yy"], P["I_yz"]], [P["I_xz"], P["I_yz"], P["I_zz"]]]
    )
    Em = np.array(
        [[np.cos(be) * np.cos(ga), np.sin(ga), 0], [-np.cos(be) * np.sin(ga), np.cos(ga), 0], [np.sin(be), 0, 1]]
    )
    w = Em @ qd[-3:]
    T += 0.5 * P["m_c"] * qd[-6:-3] @ qd[-6:-3] + 0.5 * w @ Ic @ w
    V += P["m_c"] * P["g"] * z
    return T, V


@pytest.mark.parametrize("basis", ["paper", "enriched"])
@pytest.mark.parametrize("sheaves", [(3, 3, 3, 3), (1, 1)])
def test_emitted_energy_matches_quadrature(models, basis, sheaves):
    """Sheave point terms and the moving gravity boundary included, at random l."""
    n = 2
    model = models(n, basis, "linear", sheaves)
    rng = np.random.default_rng(7)
    for _ in range(3):
        p = parameters(model, rng)
        p[model.p_names.index("I_xy")] = 3e3
        p[model.p_names.index("I_yz")] = -2e3
        q = rng.normal(0, 1e-3, model.n_q)
        qd = rng.normal(0, 1e-1, model.n_q)
        l, v, a = rng.uniform(-0.3, 0.3, (3, model.m))
        T, V, E = (float(x) for x in model["energy"](q, qd, l, v, a, p))
        T_ref, V_ref = reference_energy(model, p, q, qd, l, v, basis, n)
        assert T == pytest.approx(T_ref, rel=1e-10)
        assert V == pytest.approx(V_ref, rel=1e-10)
        assert E == pytest.approx(T + V, rel=1e-14)
