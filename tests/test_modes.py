"""Modal analysis (runtime/core/modes.py): both constraint variants, labels, and the exact variant's pendulums.

Pendulum references for the exact constraints (symmetric layout, joints at
the centroid's height z_i = 0, vertical cables of hanging length
ell = L - s_v + u(1) at equilibrium, tension lam = m_c g / 4 each):

- sway: each cable pulls back by lam / ell per metre of lateral offset, so
  omega^2 = 4 lam / (ell m_c) = g / ell, whatever the cables' axial
  stiffness (the lateral motion does not stretch them to first order);
- yaw: a joint at radius r moves r gamma sideways: omega^2 = 4 lam r^2 / (ell I_zz).

ell uses the model's own static stretch u(1), so the comparison is exact
up to round-off: tolerance 1e-9.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from cableswing.cli import main
from cableswing.core.modes import modal_analysis

from .conftest import PAPER, parameters

S_V = 5.42


@pytest.mark.parametrize("basis", ["paper", "enriched"])
def test_linear_and_exact_agree_on_the_elastic_modes(models, basis):
    res = {c: modal_analysis(m, parameters(m), np.zeros(4)) for c in ("linear", "exact") for m in [models(3, basis, c)]}
    lin, ex = res["linear"], res["exact"]
    # the exact variant adds the three pendulum modes, the linear one has none of them
    assert ex.labels[:3] == ["sway x", "sway y", "yaw"]
    assert len(ex.frequencies_hz) == len(lin.frequencies_hz) + 3
    assert lin.labels[:3] == ["tilt about x", "tilt about y", "bounce"]
    # vertical cables at equilibrium: the constraint curvature adds nothing to axial motion
    np.testing.assert_allclose(ex.frequencies_hz[3:], lin.frequencies_hz, rtol=1e-9)


@pytest.mark.parametrize("basis", ["paper", "enriched"])
def test_exact_pendulum_modes(models, basis):
    model = models(3, basis, "exact")
    p = parameters(model)
    res = modal_analysis(model, p, np.zeros(4))
    u_end = float(model["cable_end_displacement"](res.q0, 0 * res.q0, 0, 0, 0, p)[0])
    ell = PAPER["L"] - S_V + u_end
    lam = PAPER["m_c"] * PAPER["g"] / 4
    r = 2.07
    want = {
        "sway x": np.sqrt(PAPER["g"] / ell),
        "sway y": np.sqrt(PAPER["g"] / ell),
        "yaw": np.sqrt(4 * lam * r**2 / (ell * PAPER["I_zz"])),
    }
    for label, omega in want.items():
        assert res.lowest(label) == pytest.approx(omega / (2 * np.pi), rel=1e-9)


def test_shapes_move_what_the_labels_say(models):
    model = models(2, "paper", "linear")
    res = modal_analysis(model, parameters(model), np.zeros(4))
    pose = {name: k for k, name in enumerate(model.q_names) if k >= model.n_q - 6}
    tilt, bounce = res.shapes[:, 0], res.shapes[:, 2]
    assert abs(tilt[pose["alpha"]]) > 0 and abs(tilt[pose["beta"]]) < 1e-9 * abs(tilt[pose["alpha"]])
    assert abs(bounce[pose["z"]]) > 1e3 * max(abs(bounce[pose["alpha"]]), abs(bounce[pose["beta"]]))
    # normalised: the largest joint or cable displacement is 1
    assert np.abs(tilt[pose["alpha"]]) * 2.07 / np.sqrt(2) == pytest.approx(1.0, rel=1e-6)
    # the platform carries nearly all of the platform modes' kinetic energy, the cables the rest
    assert res.platform_fraction[0] > 0.99 and res.platform_fraction[3] < 0.01


def test_modes_command_json(capsys):
    assert main(["modes", "--set", "n=2", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    f = out["frequencies_hz"]
    assert f == sorted(f) and f[0] > 1.0  # no zero (rigid-body) modes
    assert len(f) == len(out["labels"]) == 4 * 2 - 1
    assert out["labels"][:3] == ["tilt about x", "tilt about y", "bounce"]
    assert len(out["modes"][0]["u_end"]) == 4


def test_modes_command_plot(tmp_path, capsys):
    assert main(["modes", "--set", "n=2", "--set", "constraint=exact", "--out", str(tmp_path)]) == 0
    text = capsys.readouterr().out
    assert "sway x" in text and "bounce" in text
    png = tmp_path / "modes.png"
    assert png.exists() and png.stat().st_size > 10_000
