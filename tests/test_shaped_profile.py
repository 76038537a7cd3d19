"""The shaped profile: ZV/ZVD input shaping checked on a single oscillator against the closed-form residual."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import cableswing as cs
from cableswing.config.checks import ProfileError
from cableswing.config.input_shapers import residual_vibration, shaper_impulses
from cableswing.config.profiles import (
    Paper,
    Shaped,
    Sine,
    SmoothStep,
    profile_from_config,
)

from .test_profiles import fd_check, lva

STEP = SmoothStep(height=0.1, t0=0.0, duration=0.2)


def residual_after(profile, f_n, zeta=0.0, t_end=2.0):
    """Free vibration amplitude of x'' + 2 zeta w x' + w^2 x = w^2 l(t) at t_end, after the motion has ended."""
    w = 2 * math.pi * f_n
    fn = profile.function()

    def rhs(t, y):
        return [y[1], w * w * (float(fn(t)[0]) - y[0]) - 2 * zeta * w * y[1]]

    y, t0 = [0.0, 0.0], 0.0
    for t1 in (*profile.breakpoints(t_end), t_end):  # restart where the input's derivatives jump
        y = solve_ivp(rhs, (t0, t1), y, method="DOP853", rtol=1e-12, atol=1e-14).y[:, -1]
        t0 = t1
    wd = w * math.sqrt(1 - zeta**2)
    e, ed = y[0] - 0.1, y[1]  # about the held end value
    return math.hypot(e, (ed + zeta * w * e) / wd)


@pytest.mark.parametrize("shaper", ["zv", "zvd"])
def test_residual_of_a_single_oscillator_is_the_closed_form_ratio(shaper):
    """Shaped residual / unshaped residual = V(f) = |sum A_j exp(i w t_j)| at every oscillator frequency
    (linearity: the shaped input is a sum of delayed copies); zero at the tuned one."""
    f_tuned = 2.0
    shaped = Shaped(base=STEP, frequencies=(f_tuned,), shaper=shaper)
    amp, times = shaped.impulses()
    for f in (1.0, 1.7, 2.6, 3.1):
        ratio = residual_after(shaped, f) / residual_after(STEP, f)
        assert ratio == pytest.approx(residual_vibration(amp, times, f), rel=1e-6)
    assert residual_after(shaped, f_tuned) < 1e-7 * residual_after(STEP, f_tuned)


def test_zvd_has_zero_slope_at_the_tuned_frequency_zv_does_not():
    """Undamped: V_ZV = |cos(pi f / 2 f_n)|, V_ZVD = cos^2(pi f / 2 f_n): first against second order off tune."""
    f_n, h = 2.0, 1e-3
    for shaper, power in (("zv", 1), ("zvd", 2)):
        amp, times = shaper_impulses(shaper, [f_n])
        for f in (f_n * (1 - h), f_n * (1 + h), 3.3):
            assert residual_vibration(amp, times, f) == pytest.approx(abs(math.cos(math.pi * f / (2 * f_n))) ** power)
    zvd = shaper_impulses("zvd", [f_n])
    slope = (residual_vibration(*zvd, f_n * (1 + h)) - residual_vibration(*zvd, f_n * (1 - h))) / (2 * h * f_n)
    assert abs(slope) < 1e-12


def test_damped_mode_and_two_modes_by_convolution():
    shaped = Shaped(base=STEP, frequencies=(2.0,), damping=(0.1,), shaper="zvd")
    assert residual_after(shaped, 2.0, zeta=0.1) < 1e-7 * residual_after(STEP, 2.0, zeta=0.1)
    two = Shaped(base=STEP, frequencies=(2.2, 5.3), shaper="zv")
    assert len(two.impulses()[0]) == 4 and two.impulses()[0].sum() == pytest.approx(1.0)
    for f in (2.2, 5.3):
        assert residual_after(two, f) < 1e-7 * residual_after(STEP, f)


def test_compensation_keeps_the_steady_amplitude_and_delays_by_half_the_duration():
    A, f = 0.2, 0.1
    base = Sine(amplitude=A, frequency=f)
    kept = Shaped(base=base, frequencies=(2.2, 5.3))
    plain = Shaped(base=base, frequencies=(2.2, 5.3), compensate=False)
    duration = kept.impulses()[1][-1]
    assert duration == pytest.approx(1 / 2.2 + 1 / 5.3)
    # a symmetric shaper's gain at f: the product of cos^2(pi f / 2 f_n), times the delay exp(-i w duration / 2)
    gain = math.prod(math.cos(math.pi * f / (2 * fn)) ** 2 for fn in (2.2, 5.3))
    for t in np.linspace(duration, 12.0, 9):
        steady = math.sin(2 * math.pi * f * (t - duration / 2))
        assert lva(kept, t)[0] == pytest.approx(A * steady, abs=1e-12)
        assert lva(plain, t)[0] == pytest.approx(gain * A * steady, abs=1e-12)
    assert kept.describe()["steady_delay_s"] == pytest.approx(duration / 2)


def test_shaped_paper_start_is_continuous_at_rest_and_v_is_dl_dt():
    p = Shaped(base=Paper(t_start=1.36), frequencies=(2.217, 5.31))
    assert lva(p, 0.0) == [0.0, 0.0, 0.0]
    cuts = p.breakpoints(20.0)
    assert 1.36 in cuts and max(cuts) == pytest.approx(1.36 + 1 / 2.217 + 1 / 5.31)
    for b in cuts:  # position and velocity continuous across every breakpoint
        below, above = lva(p, b - 1e-9), lva(p, b + 1e-9)
        assert above[0] == pytest.approx(below[0], abs=1e-9) and above[1] == pytest.approx(below[1], abs=1e-7)
    fd_check(p, [0.05, 0.3, 0.7, 1.2, 1.5, 2.5, 9.0])


def test_config_round_trip_and_replay():
    cfg = {
        "kind": "shaped",
        "shaper": "zv",
        "frequencies": [2.2],
        "base": {"kind": "sine", "amplitude": 0.1, "frequency": 0.2},
    }
    p = profile_from_config(cfg)
    assert profile_from_config(p.config()) == p
    sc = cs.load_case("paper-swing").replace(**{"actuators.A": {"cables": [1, 2], **cfg}})
    assert sc.replace(**{"actuators.A.base.amplitude": 0.05}).actuators["A"]["base"]["amplitude"] == 0.05
    assert cs.load_case("paper-swing").with_actuator("A", p).actuators["A"]["base"]["frequency"] == 0.2


@pytest.mark.parametrize(
    "change, message",
    [
        ({"shaper": "zvdd"}, "actuators.A.shaper = 'zvdd' (did you mean 'zvd'?)"),
        ({"frequencies": [2.2, -1.0]}, "actuators.A.frequencies[1] = -1.0: must be > 0"),
        ({"frequencies": []}, "actuators.A.frequencies = []: expected a non-empty list"),
        (
            {"frequencies": "mode"},
            "actuators.A.frequencies = 'mode': expected a non-empty list of frequencies in Hz, or 'modes'",
        ),
        ({"damping": [1.0]}, "actuators.A.damping[0] = 1.0: must be"),
        ({"damping": [0.1, 0.1]}, "actuators.A.damping = [0.1, 0.1]: give one damping ratio per frequency (1)"),
        ({"base": {"kind": "sine", "amplitude": 0.1}}, "actuators.A.base.frequency is missing"),
        (
            {"base": {"kind": "shaped", "frequencies": [1.0], "base": {"kind": "constant"}}},
            "actuators.A.base.kind = 'shaped'",
        ),
        ({"delay": 1.0}, "unknown key 'actuators.A.delay'"),
    ],
)
def test_bad_keys_are_named(change, message):
    cfg = {"cables": [1, 2], "kind": "shaped", "frequencies": [2.2], "base": {"kind": "paper"}} | change
    with pytest.raises(ProfileError) as err:
        cs.load_case("paper-swing").replace(**{"actuators.A": cfg})
    assert message in str(err.value)


def test_frequencies_from_the_models_own_modes():
    sc = cs.load_case("paper-swing").replace(
        n=2,
        **{"actuators.A": {"cables": [1, 2], "kind": "shaped", "frequencies": "modes", "base": {"kind": "paper"}}},
    )
    with pytest.raises(ProfileError, match="frequencies = 'modes' is filled in from the model's modes"):
        sc.actuation().function()
    sim = cs.Simulation(sc)
    modes = sim.modes()
    assert sim.scenario.actuators["A"]["frequencies"] == [modes.lowest("tilt about x"), modes.lowest("bounce")]
    bad = sc.replace(**{"actuators.A.mode_labels": ["twist"]})
    with pytest.raises(cs.ScenarioError, match="actuators.A.mode_labels: no mode of this model is labelled 'twist'"):
        cs.Simulation(bad)


def test_studies_and_sweeps_tune_modes_shapers_as_a_simulation_does():
    """A study holds the nominal rig's shaper while it varies the rig; a sweep run tunes to its own model."""
    from cableswing.analysis.global_sensitivity import scenario_study
    from cableswing.analysis.sweep_runs import run_one

    sc = cs.load_case("paper-swing").replace(
        n=2,
        t_end=1.0,  # the zvd shaper tuned to the modes lasts 0.61 s: a run must outlast it
        eta=1e-4,
        **{"actuators.A": {"cables": [1, 2], "kind": "shaped", "frequencies": "modes", "base": {"kind": "paper"}}},
    )
    tuned = cs.Simulation(sc).scenario.actuators["A"]["frequencies"]
    d, evaluate = scenario_study(sc, "sobol", {"m_c": {"relative": 0.1}}, 2, ("peak_tension",))
    assert evaluate.scenario.actuators["A"]["frequencies"] == tuned
    assert d.subject["scenario"]["actuators"]["A"]["frequencies"] == tuned
    assert np.isfinite(evaluate(d.sample()[0])).all()
    run = run_one(sc, n=1)
    assert run.error is None, run.error
    assert run.ds.tension.shape[0] > 1


def test_motion_design_tunes_modes_shapers_as_a_simulation_does():
    """Optimization goes through the same resolve as Simulation: a zvd start tuned to the modes is filled in."""
    sc = cs.load_case("paper-swing").replace(
        n=2,
        t_end=3.0,
        **{"actuators.A": {"cables": [1, 2], "kind": "shaped", "frequencies": "modes", "base": {"kind": "paper"}}},
    )
    opt = cs.Optimization(sc, goal="paper-swing-start-coarse")
    modes = cs.Simulation(sc).modes()
    assert opt.scenario.actuators["A"]["frequencies"] == [modes.lowest("tilt about x"), modes.lowest("bounce")]
    assert opt.inner_scenario().actuators["A"]["frequencies"] == opt.scenario.actuators["A"]["frequencies"]


# --- a shaper must end within the run ------------------------------------------------------------------------


def _shaped(frequencies, damping=(), shaper="zvd"):
    cfg = {"cables": [1, 2], "kind": "shaped", "frequencies": list(frequencies), "damping": list(damping)}
    return {"actuators.A": {**cfg, "shaper": shaper, "base": {"kind": "paper"}}}


@pytest.mark.parametrize(
    "frequency, damping, shaper, duration",
    [
        (1e-6, 0.0, "zvd", 1e6),  # one period of 1e-6 Hz
        (2.2, 0.999999, "zvd", 1 / (2.2 * math.sqrt(1 - 0.999999**2))),  # 321.4 s: the damped period
        (0.04, 0.0, "zv", 12.5),  # half a period
    ],
)
def test_a_shaper_longer_than_the_run_is_refused_up_front(frequency, damping, shaper, duration):
    """The reported cases (20 s runs): the zvd shaper of 1e-6 Hz lasts 1e6 s and that of 2.2 Hz at damping
    0.999999 321 s; both ran without a word, the shaped motion never fully applied."""
    with pytest.raises(ProfileError) as e:
        cs.load_case("paper-swing").replace(t_end=10.0, **_shaped([frequency], [damping], shaper))
    msg = str(e.value)
    assert msg.startswith(f"actuators.A: the {shaper} shaper lasts {duration:.4g} s")
    assert f"frequencies[0] = {frequency:g} Hz with damping[0] = {damping:g}" in msg and "t_end = 10 s" in msg


def test_the_longest_mode_is_named_and_a_shaper_within_the_run_is_kept():
    # zvd at 2 Hz and 0.1 Hz: 0.5 s + 10 s; the run must last beyond 10.5 s
    changes = _shaped([2.0, 0.1])
    with pytest.raises(ProfileError, match=r"lasts 10.5 s .* frequencies\[1\] = 0.1 Hz .* beyond 10.5 s"):
        cs.load_case("paper-swing").replace(t_end=10.5, **changes)
    sc = cs.load_case("paper-swing").replace(t_end=10.6, **changes)
    assert sc.actuation().profiles["A"].impulses()[1][-1] == pytest.approx(10.5, rel=1e-12)


def test_damping_of_one_is_refused():
    with pytest.raises(ProfileError, match=r"actuators.A.damping\[0\] = 1.0"):
        cs.load_case("paper-swing").replace(**_shaped([2.0], [1.0]))


def test_a_modes_shaper_longer_than_the_run_is_refused_once_tuned():
    """frequencies = "modes": the modes of paper-swing at n = 2 (2.34 and 5.59 Hz) give a zvd shaper of 0.61 s."""
    sc = cs.load_case("paper-swing").replace(
        n=2,
        t_end=0.5,
        **{"actuators.A": {"cables": [1, 2], "kind": "shaped", "frequencies": "modes", "base": {"kind": "paper"}}},
    )
    with pytest.raises(ProfileError, match=r"actuators.A: the zvd shaper lasts 0.6069 s .* t_end = 0.5 s"):
        cs.Simulation(sc)
