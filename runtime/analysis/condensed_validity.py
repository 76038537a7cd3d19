"""Whether the condensed model applies to a run: an estimate of its tension error, without the full model.

The condensed model (core/condensed.py) holds the cables in their static response, which leaves out two
things the full model has:

- the cables' dynamic amplification. A cable mode at f_c driven at f responds 1 / (1 - (f / f_c)^2) times
  its static response, so the quasi-static share misses about (f / f_c)^2 of the dynamic tension. f is the
  larger of the platform's highest mode and the excitation's bandwidth, f_c the lowest cable mode, both
  from the full model's modal analysis (core/modes.py), the excitation's from the profiles' fields (or the
  actuator rates' spectrum); the dynamic tension scale is the run's own largest |T - T_static|;
- the ringing of an impulsive start (``solver.start = "impulsive"`` with v(0) != 0): the rope end jumps to
  v(0) while the platform stays, which launches a tension wave of Z |v(0)|, Z = sqrt(EA rho) the rope's
  impedance, doubled where it reflects from the heavy platform. The condensed model has no such wave.

The estimate is their sum, per cable, the largest over the cables. Measured against ``condensation-check``
(same basis and n, enriched n = 1; docs/model.md section 6), the measured error over 5 s is 0.4 to 1.6 times the
estimate: paper-swing 2.2 N (estimate 4.6 N) with eta = 1e-4 s, 3.2 N (4.7 N) undamped, paper-fig9 328 N
(310 N, the start's wave), a 400 m shaft rope 159 N (391 N) and 183 N undamped, a 50 m hoist 6.2 N (8.8 N).
Where the dynamic tension is mostly at a lower platform mode than the highest it overstates the error: the
shipped deep-shaft-stage's smooth step drives the 0.30 Hz tilt more than the 0.82 Hz bounce, 72 N measured
against 678 N estimated, a warning erring on the safe side.

Examples
--------
>>> from cableswing.config.basic_profiles import Paper, SmoothStep
>>> declared_bandwidth(Paper(amplitude=0.2, frequency=0.1, t_start=0.5)), declared_bandwidth(
...     SmoothStep(height=0.1, t0=1.0, duration=4.0))
(2.0, 0.25)
"""

from __future__ import annotations

import json

import numpy as np
import xarray as xr

from ..config.actuation import Actuation
from ..config.profile_base import Profile
from ..config.scenario import Scenario
from ..core.modes import ModalResult

#: share of the actuator rate's spectral energy below the excitation bandwidth
BANDWIDTH_SHARE = 0.99
#: a profile's field -> the highest frequency [Hz] it gives its motion: a swing's own frequency, a start-up's
#: content reaching about 1 / t_start, a smooth step's 1 / duration
DECLARED = {"frequency": lambda f: f, "t_start": lambda t: 1.0 / t, "duration": lambda d: 1.0 / d}


def declared_bandwidth(profile: Profile) -> float | None:
    """Hz: the highest frequency a profile's fields declare (0 held still), None where they declare none
    (a table, an expression, a splice). A shaped profile has its base's: the shaper's impulses only scale the
    base's spectrum, by a gain of at most 1."""
    if profile.kind == "constant":
        return 0.0
    if profile.kind == "shaped":
        return declared_bandwidth(profile.base)
    values = [rule(getattr(profile, key)) for key, rule in DECLARED.items() if hasattr(profile, key)]
    return max(values) if values else None


def excitation_frequency(actuation: Actuation, time: np.ndarray, v: np.ndarray) -> float:
    """Hz: the excitation's highest frequency, declared by the profiles, else the rates' spectral bandwidth
    (:func:`excitation_bandwidth`), which on a run of a few seconds its resolution 1 / t_end overstates."""
    declared = [declared_bandwidth(p) for p in actuation.profiles.values()]
    if any(f is None for f in declared):
        return excitation_bandwidth(time, v)
    return max(declared)


def excitation_bandwidth(time: np.ndarray, v: np.ndarray) -> float:
    """Hz: the frequency below which BANDWIDTH_SHARE of the actuator rates' spectral energy lies (0 at rest).

    The rate, not the position: a profile's offset and its drift leave it, and it is continuous for every
    profile kind. A Hann window keeps a sine's leakage within a few bins of it (without one, the window's
    ends spread a 0.1 Hz sine over hertz).
    """
    v = np.asarray(v, float)
    if len(time) < 4 or not np.any(v - v.mean(0)):
        return 0.0
    spectrum = np.abs(np.fft.rfft((v - v.mean(0)) * np.hanning(len(time))[:, None], axis=0)) ** 2
    energy = np.cumsum(spectrum.sum(1))
    k = int(np.searchsorted(energy, BANDWIDTH_SHARE * energy[-1]))
    return float(np.fft.rfftfreq(len(time), time[1] - time[0])[min(k, len(energy) - 1)])


def condensed_validity(modes: ModalResult, f_x: float, v0, tension, static_tension, impedance, start: str) -> dict:
    """The condensed run's estimated tension error [N] and the separation it comes from.

    ``modes``: the full model's modes about the run's static state; ``f_x``: the excitation's highest frequency
    [Hz] (:func:`excitation_frequency`); ``v0``: the actuator rates at t = 0; ``tension`` (time, cable): the
    condensed run's; ``impedance``: sqrt(EA rho) per cable [N s/m]; ``start``: ``solver.start``.
    """
    cable = [f for f, lab in zip(modes.frequencies_hz, modes.labels) if lab.startswith("cable")]
    platform = [f for f, lab in zip(modes.frequencies_hz, modes.labels) if not lab.startswith("cable")]
    # no cable mode (the paper basis at n = 1, whose one mode per cable the constraints take): the full model has
    # no cable dynamics for the condensation to leave out
    f_c, f_p = (float(min(cable)) if cable else None), float(max(platform))
    dynamic = np.abs(np.asarray(tension) - np.asarray(static_tension)).max(0)
    quasi_static = dynamic * (max(f_p, f_x) / f_c) ** 2 if f_c else 0.0 * dynamic
    jump = np.abs(np.asarray(v0, float)) if start == "impulsive" else np.zeros_like(dynamic)
    wave = 2.0 * np.asarray(impedance) * jump
    estimate = quasi_static + wave
    return {
        "error_estimate_N": float(estimate.max()),
        "cable": int(estimate.argmax()) + 1,
        "first_cable_mode_hz": f_c,
        "highest_platform_mode_hz": f_p,
        "excitation_frequency_hz": float(f_x),
        "separation": f_c / max(f_p, f_x) if f_c else None,
        "dynamic_tension_N": float(dynamic.max()),
        "quasi_static_part_N": float(quasi_static.max()),
        "start_wave_part_N": float(wave.max()),
    }


def validity_text(validity: dict) -> str:
    """The estimate and the separation it comes from, in a line."""
    v = validity
    if v["first_cable_mode_hz"] is None:
        return (
            f"estimated {v['error_estimate_N']:.4g} N off the full model, which has no cable mode at this basis and n"
        )
    return (
        f"estimated {v['error_estimate_N']:.4g} N off the full model; first cable mode {v['first_cable_mode_hz']:.4g} "
        f"Hz, {v['separation']:.3g} times the highest of the platform's modes and the excitation"
    )


def validity_warning(validity: dict, threshold_N: float) -> str | None:
    """The warning of an estimate above ``threshold_N`` (``output.warn_error_N``), else None."""
    est = validity["error_estimate_N"]
    if not est > threshold_N:
        return None
    f_ref = max(validity["highest_platform_mode_hz"], validity["excitation_frequency_hz"])
    if validity["start_wave_part_N"] > validity["quasi_static_part_N"]:
        cause = (
            f"the impulsive start's tension wave ({validity['start_wave_part_N']:.4g} N), which the condensed "
            "model leaves out"
        )
    else:
        cause = (
            f"the first cable mode ({validity['first_cable_mode_hz']:.4g} Hz) is only {validity['separation']:.3g} "
            f"times the platform's highest mode or the excitation's ({f_ref:.4g} Hz)"
        )
    return (
        f"the condensed model's tension is estimated {est:.4g} N off the full model's (cable {validity['cable']}), "
        f"more than output.warn_error_N = {threshold_N:.4g} N: {cause}; use model.reduction = 'none' "
        "(condensation-check measures it)"
    )


def scenario_validity(sc: Scenario, ds: xr.Dataset, modes: ModalResult) -> dict:
    """:func:`condensed_validity` of a condensed run of ``sc`` (its result Dataset ``ds``), with ``modes`` the
    full model's about the same static state."""
    m = sc.model
    impedance = np.sqrt(np.multiply(m.per_cable("E"), m.per_cable("A")) * m.per_cable("rho"))
    return condensed_validity(
        modes,
        excitation_frequency(sc.actuation(), ds.time.values, ds.v.values),
        ds.v.values[0],
        ds.tension.values,
        json.loads(ds.attrs["static_tension_N"]),
        impedance,
        sc.solver.start,
    )
