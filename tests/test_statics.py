"""Static check through the emitted functions (MODEL.md sections 3 and 7).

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

from cableswing.runtime.statics import static_equilibrium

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
        assert want == pytest.approx(8.947e-3, rel=1e-3)  # MODEL.md: about 8.95 mm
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
