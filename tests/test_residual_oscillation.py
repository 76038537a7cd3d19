"""Residual oscillation from modal coordinates: known modal amplitudes in, the same amplitudes out."""

import math

import numpy as np
import pytest
import xarray as xr
from scipy.integrate import solve_ivp

import cableswing as cs
from cableswing.analysis.residual_oscillation import residual_oscillation
from cableswing.core.modes import modal_analysis
from cableswing.core.statics import static_equilibrium


@pytest.fixture(scope="module")
def held():
    """paper-swing at n = 2 with both actuators held, its model, parameters and modes about the statics."""
    sc = cs.load_case("paper-swing").replace(n=2, **{"actuators.A": {"cables": [1, 2], "kind": "constant"}})
    model = cs.load_model(**sc.model_spec())
    p = sc.parameter_values(model.parameters)
    l0 = np.zeros(4)
    return sc, model, p, modal_analysis(model, p, l0), static_equilibrium(model, p, l0).q


def synthetic_result(sc, model, q0, modal, amplitudes, t_end=6.0, dt=0.01):
    """A Result whose pose is the static pose plus free vibrations of the given modes: {index: (amplitude, phase)}."""
    t = np.arange(0.0, t_end + dt / 2, dt)
    pose = np.tile([q0[model.q_names.index(k)] for k in model.pose_names], (len(t), 1))
    for k, (amp, phase) in amplitudes.items():
        w = 2 * math.pi * modal.frequencies_hz[k]
        pose += np.outer(amp * np.cos(w * t + phase), modal.pose(k))
    data = {name: ("time", pose[:, j]) for j, name in enumerate(model.pose_names)}
    data["l"] = (("time", "cable"), np.zeros((len(t), 4)))
    return cs.Result(xr.Dataset(data, coords={"time": t, "cable": [1, 2, 3, 4]}), sc)


def test_known_modal_amplitudes_are_recovered(held):
    """Tilt about x, tilt about y and bounce at once, with their amplitudes in the modes' own units."""
    sc, model, p, modal, q0 = held
    tilt_x, tilt_y, bounce = (modal.labels.index(k) for k in ("tilt about x", "tilt about y", "bounce"))
    given = {tilt_x: (2e-3, 0.4), tilt_y: (5e-4, 1.9), bounce: (1e-3, -0.7)}
    out = residual_oscillation(synthetic_result(sc, model, q0, modal, given), 2.0, model=model, modal=modal)["modes"]
    for label, k in (("tilt about x", tilt_x), ("tilt about y", tilt_y), ("bounce", bounce)):
        lead = np.abs(modal.pose(k)).max()  # the mode's largest pose component, rad or m per unit amplitude
        # the envelope's derivative is a quintic spline's through 100 samples a second: exact to 4e-7 at 5.6 Hz
        assert out[label]["amplitude"] == pytest.approx(given[k][0] * lead, rel=1e-5)
    assert out["tilt about x"]["coordinate"] == "alpha" and out["bounce"]["coordinate"] == "z"
    assert out["tilt about x"]["amplitude_deg"] == pytest.approx(math.degrees(out["tilt about x"]["amplitude"]))


def test_no_vibration_gives_zero_and_t_s_is_checked(held):
    sc, model, p, modal, q0 = held
    res = synthetic_result(sc, model, q0, modal, {})
    out = residual_oscillation(res, 1.0, model=model, modal=modal)["modes"]
    assert all(v["amplitude"] < 1e-12 for v in out.values())
    with pytest.raises(cs.ScenarioError, match="t_s = 7.0: must be"):
        residual_oscillation(res, 7.0, model=model, modal=modal)
    with pytest.raises(cs.ScenarioError, match="too short for a mode of 2.336 Hz: it needs three of its periods"):
        residual_oscillation(res, 5.0, model=model, modal=modal)


def test_paper_start_matches_the_single_mode_oscillator():
    """The paper's start at 2 mm against the linear single-mode model of each platform mode,
    r'' + w^2 r = w^2 kappa l(t), kappa = dr/dl of the statics, w from the modal analysis, solved by scipy:
    its free vibration after the start, about the steady solution, is the residual. The surrogate leaves
    out the forcing by the moving cables' inertia (terms in l'') and the nonlinearity, hence 1 %; the
    correction for the forced response's lag alone is 17 % of the tilt's residual here."""
    A, t_start, w_b = 0.002, 0.5, 2 * math.pi * 0.1
    sc = cs.load_case("paper-swing").replace(basis="enriched", n=1, t_end=3.0, amplitude=A, t_start=t_start)
    sim = cs.Simulation(sc, rtol=1e-9, atol=1e-12)
    model, modal = sim.model, sim.modes()
    out = residual_oscillation(sim.run(), 1.0, model=model, modal=modal)["modes"]
    p = sc.parameter_values(model.parameters)
    fn = sc.actuation().profiles["A"].function()
    for label, coord in (("tilt about x", "alpha"), ("bounce", "z")):
        w = 2 * math.pi * modal.frequencies_hz[modal.labels.index(label)]
        i, d = model.q_names.index(coord), 1e-6
        kappa = (
            static_equilibrium(model, p, [d, d, 0, 0]).q[i] - static_equilibrium(model, p, [-d, -d, 0, 0]).q[i]
        ) / (2 * d)

        def rhs(t, y, w=w, kappa=kappa):
            return [y[1], w * w * (kappa * float(fn(t)[0]) - y[0])]

        y = solve_ivp(rhs, (0, t_start), [0, 0], method="DOP853", rtol=1e-12, atol=1e-16).y[:, -1]
        y = solve_ivp(rhs, (t_start, 3.0), y, method="DOP853", rtol=1e-12, atol=1e-16).y[:, -1]
        # steady solution after the start: kappa (c + g (l - c)), c the ramp's end, g = w^2 / (w^2 - w_b^2)
        l, v, _ = (float(x) for x in fn(3.0))
        c, g = float(fn(t_start)[0]), w * w / (w * w - w_b * w_b)
        free = math.hypot(y[0] - kappa * (c + g * (l - c)), (y[1] - kappa * g * v) / w)
        assert out[label]["amplitude"] == pytest.approx(free, rel=1e-2)
