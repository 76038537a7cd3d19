"""Exact axial frequencies (transfer matrices, runtime/analysis/exact_references.py) against the modal analysis.

Reference: one cable as a piecewise uniform bar, clamped at the actuator,
with the sheaves as point masses at s = 2, 4.8, 5.42 m (10 kg each) and the
platform as an end mass: m_c / 4 = 3000 kg for bounce, I_xx / (4 y_i^2) =
17270 kg for tilt about x, a fixed end for the saddle pattern (the reduction
is derived in runtime/analysis/exact_references.py). Paper values: tilt 2.2173 Hz, bounce
5.3104 Hz, lowest cable mode (saddle) 131.685 Hz.

What the assumed-modes model must show, and why:

- Rayleigh-Ritz gives upper bounds (every trial space is admissible: U(0) = 0,
  and the linear constraint is kept exactly) and, the bases being nested in
  n, errors that never grow with n.
- Paper basis: every U_k has U_k'(1) = 0 while the exact shapes carry the end
  force, N(L) != 0. The energy error of such a fit goes like 1/n and the
  eigenvalue error like the energy error, so n * error tends to a constant
  (measured 0.102 for tilt, 0.101 for bounce, from n = 4 on): tested to 5 %.
- Enriched basis: the quasi-static shape xi is in the basis; what is left is
  the kink of the exact shape at each sheave (slope jump m omega^2 U / EA).
  The relative error is then of order (f / f_cable)^4: tested as a bound.
  Without sheave masses nothing is left and it converges to round-off.
- The lowest cable mode has large kinks at the sheaves (10 kg against 7 kg
  of cable at 130 Hz) and converges like 1/n in both bases (2 % paper, 0.6 %
  enriched at n = 16): tested for the bound and for decrease.
"""

from __future__ import annotations

import numpy as np
import pytest

from cableswing.analysis import exact_references as exact
from cableswing.core.modes import modal_analysis

from .conftest import PAPER, PAPER_SHEAVES, parameters

A_JOINT = 2.07 / np.sqrt(2)
EA = PAPER["E"] * PAPER["A"]
NS = (1, 2, 4, 8, 12, 16)


def paper_bar(sheave_mass=10.0) -> exact.Bar:
    return exact.Bar(PAPER["L"], EA, PAPER["rho"], tuple(PAPER_SHEAVES[0]), (sheave_mass,) * 3)


def spectra(bar, count=4):
    return exact.symmetric_rig_spectra(bar, PAPER["m_c"], PAPER["I_xx"], PAPER["I_yy"], A_JOINT, A_JOINT, count)


def modal(model, sheave_mass=10.0):
    p = parameters(model)
    p[[k for k, name in enumerate(model.p_names) if name.startswith("sheave_m_")]] = sheave_mass
    return modal_analysis(model, p, np.zeros(model.m))


def test_transfer_matrix_closed_forms():
    """The reference itself, on bars with closed-form frequencies (no sheaves)."""
    bar = exact.Bar(PAPER["L"], EA, PAPER["rho"])
    c, L = bar.wave_speed, bar.L
    k = np.arange(1, 6)
    # fixed-free: (2k - 1) c / 4L; fixed-fixed: k c / 2L
    np.testing.assert_allclose(exact.axial_frequencies(bar, 0.0, 5), (2 * k - 1) * c / (4 * L), rtol=1e-12)
    np.testing.assert_allclose(exact.axial_frequencies(bar, np.inf, 5), k * c / (2 * L), rtol=1e-12)
    # end mass M: beta tan(beta) = rho L / M, beta = omega L / c
    M = 3000.0
    beta = 2 * np.pi * exact.axial_frequencies(bar, M, 3) * L / c
    np.testing.assert_allclose(beta * np.tan(beta), bar.rho * L / M, rtol=1e-9)
    # a finer scan finds the same roots (none skipped between grid points)
    np.testing.assert_allclose(
        exact.axial_frequencies(paper_bar(), M, 6, resolution=2e-4),
        exact.axial_frequencies(paper_bar(), M, 6),
        rtol=1e-12,
    )


@pytest.fixture(scope="module")
def convergence(large_models):
    """Relative errors of the lowest tilt, bounce and cable modes, per basis, for n in NS."""
    spec = spectra(paper_bar())
    ref = {
        "tilt about x": spec["tilt about x"][0],
        "bounce": spec["bounce"][0],
        "cable": exact.lowest_cable_frequency(spec),
    }
    out = {}
    for basis in ("paper", "enriched"):
        for n in NS:
            res = modal(large_models(n, basis))
            out[basis, n] = {k: (res.lowest(k) / f - 1 if k in res.labels else np.nan) for k, f in ref.items()}
    return out


def errors(convergence, basis, label):
    return np.array([convergence[basis, n][label] for n in NS])


@pytest.mark.parametrize("basis", ["paper", "enriched"])
@pytest.mark.parametrize("label", ["tilt about x", "bounce", "cable"])
def test_upper_bounds_that_never_grow(convergence, basis, label):
    e = errors(convergence, basis, label)
    e = e[~np.isnan(e)]  # paper n = 1 has no cable mode
    assert np.all(e > -1e-12), e  # Rayleigh-Ritz: from above (round-off allowed)
    assert np.all(np.diff(e) <= 1e-12), e


@pytest.mark.parametrize("label", ["tilt about x", "bounce"])
def test_paper_basis_error_falls_like_one_over_n(convergence, label):
    ne = np.array(NS) * errors(convergence, "paper", label)
    big = np.array(NS) >= 4
    np.testing.assert_allclose(ne[big], ne[big].mean(), rtol=0.05)
    assert errors(convergence, "paper", label)[-1] < 0.007  # n = 16: 0.64 %


def test_enriched_platform_modes_within_the_sheave_kink_bound(convergence):
    spec = spectra(paper_bar())
    f_cable = exact.lowest_cable_frequency(spec)
    for label in ("tilt about x", "bounce"):
        bound = (spec[label][0] / f_cable) ** 4
        assert np.all(errors(convergence, "enriched", label) < bound), label


def test_cable_mode_converges_in_both_bases(convergence):
    paper, enriched = errors(convergence, "paper", "cable"), errors(convergence, "enriched", "cable")
    assert paper[-1] < 0.5 * paper[2] and paper[-1] < 0.025  # n = 4 -> 16: 9.6 % -> 2.1 %
    assert enriched[-1] < 0.5 * enriched[2] and enriched[-1] < 0.008  # 2.1 % -> 0.64 %
    assert np.all(enriched[1:] < paper[1:])


def test_without_sheaves_the_whole_spectrum_is_the_four_bars(models):
    """No point masses, no kinks: the enriched basis converges fast, so the lowest 15 frequencies must be
    the union of the bounce, two tilt and saddle bars, which checks the symmetric decoupling itself.
    Measured at n = 8: 5e-7 on the platform modes and the first cable cluster, 9e-6 on the second;
    tolerances 2e-6 and 3e-5 still resolve the splitting inside a cluster (4e-5), so a pattern
    assigned the wrong end condition would fail."""
    union = np.sort(np.concatenate(list(spectra(exact.Bar(PAPER["L"], EA, PAPER["rho"]), 4).values())))
    res = modal(models(8, "enriched"), sheave_mass=0.0)
    np.testing.assert_allclose(res.frequencies_hz[:7], union[:7], rtol=2e-6)
    np.testing.assert_allclose(res.frequencies_hz[7:11], union[7:11], rtol=3e-5)
