"""Local sensitivities: AD through CVODES against central finite differences of the same simulation."""

from __future__ import annotations

import json

import numpy as np
import pytest

from cableswing import Simulation, load_case
from cableswing.analysis.local_sensitivity import SensitivityError, central_differences
from cableswing.analysis.outputs import evaluate_outputs
from cableswing.cli import main

#: n = 2 and 1.5 s keep it quick; the window holds the 1 s switch of actuator A, so the peak sits after a jump
#: of the acceleration; tight tolerances so that the finite differences are accurate
CASE = {"n": 2, "t_end": 1.5, "eta": 1e-4, "rtol": 1e-10, "atol": 1e-12}
PARAMS = ["m_c", "E", "amplitude", "joint_radius"]
OUTPUTS = ["peak_tension", "tension_range", "peak_roll", "rms_u_end", "tension_at:1.234_1"]


@pytest.fixture(scope="module")
def forward():
    sc = load_case("paper-swing").replace(**CASE)
    return sc, Simulation(sc).sensitivities(PARAMS, OUTPUTS, mode="forward")


def _assert_matches_differences(sc, s, params):
    """Where the finite difference is itself accurate, AD agrees with it to 1e-4 relative.

    Accuracy of a difference quotient: steps h = 1e-4 and 2e-4 (relative) must agree to 1e-5; that holds when
    truncation (O(h^2)) and the solver's own error (its global error over h) are both small for that entry.
    Entries that fail it are not evidence either way and are skipped. The tensions after the 1 s switch ring
    at the cable frequencies, and their global error (not rtol) limits the differences: measured at rtol
    1e-10, the two steps disagree by 2e-5 to 2e-4 on the tension outputs against E, amplitude and
    joint_radius, by as much with h = 1e-3 and 2e-3, while peak_roll and rms_u_end agree to 1e-6. So the
    evidence asked for is an accurate entry for every parameter.
    """
    fd1, fd2 = (central_differences(sc, params, s.outputs, rel) for rel in (1e-4, 2e-4))
    accurate = np.abs(fd1 - fd2) <= 1e-5 * np.abs(fd1)
    assert accurate.any(axis=0).all(), f"no accurate difference for {np.array(params)[~accurate.any(axis=0)]}"
    err = np.abs(s.derivatives - fd1) / np.abs(fd1)
    assert np.all(err[accurate] <= 1e-4), f"worst {err[accurate].max():.2e}"


def test_forward_sensitivities_match_central_differences(forward):
    sc, s = forward
    _assert_matches_differences(sc, s, PARAMS)


def test_values_are_the_simulation_outputs(forward):
    """The differentiated graph simulates the same case: its outputs equal the compiled run's to the tolerance.

    The graph is CasADi's virtual machine in forward mode, and ends at the last sample an output weighs. Its
    values come from the nominal run on CVODES, the sweeps' integrator, whatever "auto" takes for one run."""
    sc, s = forward
    ref = evaluate_outputs(Simulation(sc, integrator="cvodes").run().ds, s.outputs)
    assert np.array_equal(s.values, ref)
    assert np.allclose(s.graph_values, ref, rtol=1e-7, atol=0)
    assert s.wall_s["t_last"] == pytest.approx(1.5)  # rms_u_end weighs every sample


def test_the_adjoint_graph_ends_at_the_peak():
    """A peak's derivative needs the history up to its sample only: the graph ends there, and the derivative
    is the one of the whole run (the forward sensitivities of the graph up to t_end)."""
    sc = load_case("paper-swing").replace(n=2, t_end=1.5, eta=1e-4, rtol=1e-8, atol=1e-10)
    a = Simulation(sc).sensitivities(["m_c", "amplitude"], ["peak_tension_1"], mode="adjoint")
    f = Simulation(sc).sensitivities(["m_c", "amplitude"], ["peak_tension_1", "rms_u_end"], mode="forward")
    ds = Simulation(sc).run().ds
    t, k = ds.time.values, int(np.argmax(ds.tension.values[:, 0]))
    assert k < len(t) - 1 and a.wall_s["t_last"] == pytest.approx(t[k])
    assert f.wall_s["t_last"] == pytest.approx(1.5)
    np.testing.assert_allclose(a.derivatives[0], f.derivatives[0], rtol=1e-5)


def test_the_result_says_which_model_ran(forward, tmp_path, capsys):
    sc, s = forward
    assert s.model == sc.model_description("sensitivities") and s.model["model"] == "m4s3-paper-n2-linear"
    assert s.model["rtol"] == 1e-10 and s.model["integrator"] == "cvodes" and s.model["reduction"] == "none"
    assert json.loads(s.to_dataset().attrs["model"]) == s.model
    args = ["sensitivity", "--case", "paper-swing", "--set", "n=2", "--set", "t_end=0.3", "--params", "m_c"]
    assert main([*args, "--outputs", "peak_tension", "--out", str(tmp_path / "a")]) == 0
    text = capsys.readouterr().out
    assert "model: m4s3-paper-n2-linear (basis paper, n = 2, constraint linear, reduction none)" in text
    assert main([*args, "--set", "rtol=1e-7", "--out", str(tmp_path / "b"), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["model"]["rtol"] == 1e-7


def test_adjoint_equals_forward():
    """Two independent AD paths (backward CVODES sweep vs forward sensitivity equations) agree to the tolerance."""
    sc = load_case("paper-swing").replace(n=2, t_end=1.5, eta=0.0001, rtol=1e-08, atol=1e-10)
    names, outs = ["m_c", "amplitude", "sheave_m"], ["peak_tension", "peak_roll"]
    f = Simulation(sc).sensitivities(names, outs, mode="forward")
    a = Simulation(sc).sensitivities(names, outs, mode="adjoint")
    assert np.allclose(a.derivatives, f.derivatives, rtol=1e-5, atol=1e-5 * np.abs(f.derivatives).max())


def test_elasticity_of_the_roll_with_respect_to_the_amplitude_is_one(forward):
    """Closed form: actuator A alone drives a pure roll, and for roll alone the equations are linear in the
    motion (linear constraints, omega = alpha_dot e_x, gravity acting at the joint plane), so with
    l(t) = A f(t) and a static start independent of A (l(0) = 0) the roll scales with A: elasticity 1."""
    _, s = forward
    e = s.elasticities[s.outputs.index("peak_roll"), s.parameters.index("amplitude")]
    assert e == pytest.approx(1.0, abs=1e-6)


@pytest.fixture(scope="module")
def condensed():
    """The condensed model on the same case; E and L reach the derivatives through its data c(p) only."""
    sc = load_case("paper-swing").replace(**CASE, reduction="condensed")
    names = ["m_c", "E", "L", "amplitude"]
    sims = {mode: Simulation(sc).sensitivities(names, OUTPUTS, mode=mode) for mode in ("forward", "adjoint")}
    return sc, names, sims


def test_condensed_sensitivities_match_central_differences(condensed):
    sc, names, sims = condensed
    for s in sims.values():
        _assert_matches_differences(sc, s, names)


def test_condensed_adjoint_equals_forward(condensed):
    """The backward sweep (compiled reverse derivative) and the forward sensitivity equations (virtual machine)
    agree, c's chain rule included: elasticities to 1e-5 relative, or 1e-6 of each output's largest one."""
    _, _, sims = condensed
    f, a = sims["forward"].elasticities, sims["adjoint"].elasticities
    scale = np.abs(f).max(axis=1, keepdims=True)
    assert np.all(np.abs(a - f) <= 1e-5 * np.abs(f) + 1e-6 * scale)
    # E and L enter only through the cables' static response c: had c's chain rule been missed, their
    # elasticities would be zero for every output (rms_u_end, the static stretch, has about -1 and 1)
    assert np.all(np.abs(f[:, 1:3]).max(axis=0) > 0.5)


def test_condensed_values_are_the_condensed_run(condensed):
    sc, _, sims = condensed
    # sensitivities run on CVODES; the default integrator takes Radau for the condensed model, 1.5e-7 apart
    ref = evaluate_outputs(Simulation(sc, integrator="cvodes").run().ds, sims["adjoint"].outputs)
    for s in sims.values():
        assert np.allclose(s.graph_values, ref, rtol=1e-7, atol=0)


def test_unimplemented_combinations_are_refused():
    """Radau has no sensitivity equations here, and the DAE path none either: both say what to set instead."""
    sc = load_case("paper-swing").replace(n=1, t_end=0.2)
    with pytest.raises(SensitivityError, match="sensitivities = 'forward' with solver.integrator = 'radau' is not a"):
        Simulation(sc.replace(integrator="radau")).sensitivities(["E"], ["peak_tension"])
    with pytest.raises(SensitivityError, match="sensitivities = 'adjoint' with solver.method = 'dae'.*reduced ODE"):
        Simulation(sc.replace(solver="dae")).sensitivities(["E"], ["peak_tension"], mode="adjoint")
    with pytest.raises(SensitivityError, match="needs mode = 'forward'"):
        Simulation(sc.replace(reduction="condensed")).sensitivities(["E"], ["peak_tension"], "adjoint", True)


def test_bad_requests_are_refused():
    sc = load_case("paper-swing").replace(n=1, t_end=0.2)
    with pytest.raises(SensitivityError, match="unknown sensitivity parameter 'E_young'"):
        Simulation(sc).sensitivities(["E_young"], ["peak_tension"])
    with pytest.raises(SensitivityError, match="break point"):
        Simulation(sc).sensitivities(["t_start"], ["peak_tension"])
    with pytest.raises(SensitivityError, match="mode"):
        Simulation(sc).sensitivities(["E"], ["peak_tension"], mode="central")
    with pytest.raises(SensitivityError, match="constraint = 'exact' with sensitivities = 'forward'.*reduced ODE"):
        Simulation(sc.replace(constraint="exact", solver="dae")).sensitivities(["E"], ["peak_tension"])
    with pytest.raises(SensitivityError, match="solver.method = 'dae'"):
        Simulation(sc.replace(solver="dae")).sensitivities(["E"], ["peak_tension"])


def test_an_adjoint_gradient_of_one_parameter_is_the_forward_one():
    """One parameter alone: CasADi, left to choose, takes forward mode inside the adjoint sweep (it crashed), or
    the full Jacobian of the graph, one backward sweep per history block (425 s where one sweep takes 12 s)."""
    sc = load_case("paper-swing").replace(n=2, t_end=1.5, eta=1e-4, rtol=1e-8, atol=1e-10)
    a = Simulation(sc).sensitivities(["m_c"], ["peak_tension"], mode="adjoint")
    f = Simulation(sc).sensitivities(["m_c"], ["peak_tension"], mode="forward")
    assert a.derivatives.shape == (1, 1) and a.derivatives[0, 0] != 0
    np.testing.assert_allclose(a.derivatives, f.derivatives, rtol=1e-5)


def test_history_derivative_holds_the_output_derivatives(forward):
    """The peak's derivative is the history's derivative at the peak sample (the stated definition)."""
    sc, _ = forward
    s = Simulation(sc).sensitivities(["m_c", "amplitude"], ["peak_tension_1", "tension_at:1.2_2"], history=True)
    t, dT = s.history
    k = int(np.argmax(Simulation(sc).run().ds.tension.values[:, 0]))
    assert np.allclose(dT[k, 0], s.derivatives[0], rtol=1e-9)
    k2 = int(np.flatnonzero(np.isclose(t, 1.2))[0])
    assert np.allclose(dT[k2, 1], s.derivatives[1], rtol=1e-9)
    assert s.to_dataset().dtension_dtheta.dims == ("time", "cable", "parameter")
