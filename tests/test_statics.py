"""Static check through the emitted functions (docs/model.md sections 3 and 7).

Reference: with l = 0 and the symmetric layout, platform equilibrium alone
gives each of m cables the tension m_c g / m. The exact static stretch of a
cable follows from its tension profile: above the exit sheave the tension is
constant, T_top = lam + rho g h (h = L - s_v, the hanging length); along the
hanging segment it falls linearly to lam at the joint. So

    u(1) = (1/EA) int_0^L T ds = (lam L + rho g h (L - s_v) + rho g h^2 / 2) / EA
         = (lam L + rho g h (L - h/2)) / EA.

With the enriched basis the end displacement is exact in any truncation (the
Green's function of an end load, xi L / EA, lies in the basis, so Galerkin
orthogonality makes u_h(1) exact): tolerance 1e-9 relative. The paper basis
has U_k'(1) = 0 and falls short like 1/n.
"""

from __future__ import annotations

import numpy as np
import pytest

from cableswing.analysis import exact_references as exact
from cableswing.core.statics import static_equilibrium

from .conftest import PAPER, parameters


def exact_stretch(lam, L, EA, rho, g, s_v):
    h = L - s_v
    return (lam * L + rho * g * h * (L - h / 2)) / EA


@pytest.mark.parametrize("sheaves", [(3, 3, 3, 3), (1, 1)])
@pytest.mark.parametrize("constraint", ["linear", "exact"])
@pytest.mark.parametrize("n", [1, 3])
def test_enriched_statics_tension_and_exact_stretch(models, sheaves, constraint, n):
    model = models(n, "enriched", constraint, sheaves)
    p = parameters(model)
    st = static_equilibrium(model, p, np.zeros(model.m))
    lam = PAPER["m_c"] * PAPER["g"] / model.m
    np.testing.assert_allclose(st.tension, lam, rtol=1e-9)
    u_end = np.asarray(model["cable_end_displacement"](st.q, 0 * st.q, 0, 0, 0, p)).ravel()
    want = exact_stretch(lam, PAPER["L"], PAPER["E"] * PAPER["A"], PAPER["rho"], PAPER["g"], 5.42)
    np.testing.assert_allclose(u_end, want, rtol=1e-9)
    if sheaves == (3, 3, 3, 3):
        assert want == pytest.approx(8.947e-3, rel=1e-3)  # docs/model.md: about 8.95 mm
    # the platform sinks by the stretch: z = -u(1) (linear constraint, l = 0)
    assert st.q[model.q_names.index("z")] == pytest.approx(-want, rel=1e-9)


def test_paper_basis_stretch_falls_short_like_one_over_n(models):
    want = exact_stretch(3e4, PAPER["L"], PAPER["E"] * PAPER["A"], PAPER["rho"], PAPER["g"], 5.42)
    errs = []
    for n in (2, 10):
        model = models(n, "paper", "linear")
        p = parameters(model)
        st = static_equilibrium(model, p, np.zeros(4))
        np.testing.assert_allclose(st.tension, 3e4, rtol=1e-9)
        u = float(model["cable_end_displacement"](st.q, 0 * st.q, 0, 0, 0, p)[0])
        errs.append((want - u) / want)
    assert 0 < errs[1] < 0.03 and errs[0] > errs[1]
    assert errs[0] / errs[1] == pytest.approx(5, rel=0.25)  # 1/n: tenfold n/5 => about fivefold error


# --- the whole static profile --------- -------------------------------------------------------------
# Reference: analysis/exact_references.py, T(s) = lam + rho g (L - max(s, s_v)) and u(s) = int_0^s T / EA (the module
# docstring above derives them). Interior points, on both sides of the exit sheave xi_v = 0.754, where
# T has a kink (slope jump rho g = 9.75 N/m).
XI = np.array([0.1, 0.3, 0.5, 0.7, 0.8, 0.9, 0.95])


def static_profile(model, lam=3e4):
    p = parameters(model)
    st = static_equilibrium(model, p, np.zeros(model.m))
    z = 0 * st.q
    u = np.array([float(model["axial_displacement"](st.q, z, 0, 0, 0, p, x)[0]) for x in XI])
    T = np.array([float(model["axial_tension"](st.q, z, 0, 0, 0, p, x)[0]) for x in XI])
    s = XI * PAPER["L"]
    args = (lam, PAPER["L"])
    rest = (PAPER["rho"], PAPER["g"], 5.42)
    return (
        u,
        T,
        exact.static_displacement(s, *args, PAPER["E"] * PAPER["A"], *rest),
        exact.static_tension(s, *args, *rest),
    )


def test_enriched_static_profile_converges_to_the_continuum(models):
    """Measured: u within 5e-7 relative and T within 0.25 N at n = 8 (n = 1: 7e-5 and 5 N).

    Tolerances 1e-6 and 0.5 N: twice the measured error; 0.5 N is 3 % of the 17 N by which T falls
    along the hanging segment, so a profile without the gravity on the hanging segment (or with it
    over the whole cable) fails."""
    err = {}
    for n in (1, 8):
        u, T, u_ex, T_ex = static_profile(models(n, "enriched"))
        err[n] = (np.abs(u / u_ex - 1).max(), np.abs(T - T_ex).max())
    assert err[8][0] < 1e-6 and err[8][1] < 0.5
    assert err[1][0] > 10 * err[8][0] and err[1][1] > 5 * err[8][1]
    # the profile ends in the closed-form stretch of the first test
    want = exact_stretch(3e4, PAPER["L"], PAPER["E"] * PAPER["A"], PAPER["rho"], PAPER["g"], 5.42)
    end = exact.static_displacement(
        PAPER["L"], 3e4, PAPER["L"], PAPER["E"] * PAPER["A"], PAPER["rho"], PAPER["g"], 5.42
    )
    assert end == pytest.approx(want, rel=1e-14)


def test_paper_static_profile(models):
    """u converges (1/n, like the end stretch: 1 % at n = 12); the tension along the cable does not
    usefully: every U_k' vanishes at xi = 1, so the expansion's tension is 0 at the joint (the joint
    tension is the multiplier, 30 kN) and is kilonewtons off inside (Gibbs-like: measured 4 kN at
    n = 12). Use the enriched basis for tension profiles."""
    u4, _, u_ex, _ = static_profile(models(4, "paper"))
    u12, T12, _, T_ex = static_profile(models(12, "paper"))
    e4, e12 = np.abs(u4 / u_ex - 1).max(), np.abs(u12 / u_ex - 1).max()
    assert e12 < 0.01 and e12 < 0.5 * e4
    assert np.abs(T12 - T_ex).max() > 1e3
    model = models(4, "paper")
    st = static_equilibrium(model, parameters(model), np.zeros(4))
    T_end = float(model["axial_tension"](st.q, 0 * st.q, 0, 0, 0, parameters(model), 1.0)[0])
    assert abs(T_end) < 1e-6 * st.tension[0]
