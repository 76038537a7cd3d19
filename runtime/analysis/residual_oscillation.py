"""Residual tilt and bounce oscillation after a start-up: the platform's modal amplitudes about the steady swing.

Method (modal coordinates, not a fit at fixed frequencies: the swing moves
the modes' frequencies with the cable lengths, so a fixed-frequency fit
would lose its phase over a long window):

1. the reference: the quasi-static swing, the static pose at the actuators'
   l(t), solved every ``reference_step`` seconds and interpolated by a cubic
   spline;
2. the platform pose (x, y, z, alpha, beta, gamma) and the reference are
   projected onto the pose part of the platform modes of
   :func:`~cableswing.core.modes.modal_analysis` (least squares), giving
   modal coordinates r_k(t) and their quasi-static r_k^qs(t);
3. the steady forced response of mode k lags the quasi-static one by
   r_k^qs'' / omega_k^2 (the next term, of relative size (f / f_k)^4, is
   3e-6 at 0.1 Hz against 2.2 Hz), so the deviation is
   e_k = r_k - r_k^qs + r_k^qs'' / omega_k^2;
4. the residual amplitude of mode k after T_s is the largest envelope
   sqrt(e_k^2 + (e_k' / omega_k)^2) over t >= T_s (less a period at either
   end, where the spline giving e_k' is least accurate), in the mode's own
   leading pose coordinate (rad for tilt, m for bounce).

Examples
--------
>>> import cableswing as cs
>>> sc = cs.load_case("paper-swing").replace(basis="enriched", n=1, t_end=2.5)
>>> out = residual_oscillation(cs.Simulation(sc).run(), 1.0)
>>> sorted(out["modes"])
['bounce', 'tilt about x', 'tilt about y']
>>> round(out["modes"]["tilt about x"]["amplitude_deg"], 3)   # the paper's start rings the 2.2 Hz tilt
0.024
"""

from __future__ import annotations

import numpy as np
from scipy.interpolate import CubicSpline, make_interp_spline

from ..config.checks import ScenarioError, check_number
from ..config.scenario import Scenario
from ..core.model import Model, load_model
from ..core.modes import ModalResult, modal_analysis
from ..core.statics import static_equilibrium

#: the platform modes whose residual is reported: the lowest of each label
PLATFORM_LABELS = ("tilt about x", "tilt about y", "bounce", "sway x", "sway y", "yaw")
ANGLES = ("alpha", "beta", "gamma")


def residual_oscillation(
    result,
    t_s: float,
    model: Model | None = None,
    modal: ModalResult | None = None,
    reference_step: float = 0.05,
) -> dict:
    """Residual amplitude of each platform mode after ``t_s`` (s) in a :class:`~cableswing.Result`.

    ``model`` is the result's generated model (loaded if not given),
    ``modal`` its modes about the static state at l(0) (computed if not
    given); ``reference_step`` (s) is the spacing of the quasi-static
    solves. Returns ``{"t_s": ..., "modes": {label: {"frequency_hz",
    "coordinate", "amplitude", "amplitude_deg" (angles)}}}``.
    """
    ds, sc = result.ds, result.scenario
    t = ds.time.values
    t_s = check_number("t_s", t_s, low=float(t[0]), high=float(t[-1]), high_open=True)
    reference_step = check_number("reference_step", reference_step, low=0.0, low_open=True)
    model = model or load_model(**sc.model_spec())
    p = sc.parameter_values(model.parameters)
    modal = modal or modal_analysis(model, p, ds.l.values[0])
    picks = _platform_modes(modal)
    shapes = np.column_stack([modal.pose(k) for k in picks.values()])
    project = np.linalg.pinv(shapes)  # pose -> modal coordinates
    pose = np.column_stack([ds[name].values for name in model.pose_names])
    keep = t >= t_s
    r = pose[keep] @ project.T
    ref = _quasi_static(model, p, sc, ds, t_s, reference_step)
    out = {}
    for j, (label, k) in enumerate(picks.items()):
        omega = 2 * np.pi * modal.frequencies_hz[k]
        ref_r = CubicSpline(ref[0], ref[1] @ project[j])
        e = r[:, j] - ref_r(t[keep]) + ref_r(t[keep], 2) / omega**2
        envelope = _envelope(t[keep], e, omega)
        lead = int(np.argmax(np.abs(shapes[:, j])))
        entry = {
            "frequency_hz": float(modal.frequencies_hz[k]),
            "coordinate": model.pose_names[lead],
            "amplitude": float(envelope.max() * abs(shapes[lead, j])),
        }
        if entry["coordinate"] in ANGLES:
            entry["amplitude_deg"] = float(np.degrees(entry["amplitude"]))
        out[label] = entry
    return {"t_s": t_s, "modes": out}


def _envelope(t: np.ndarray, e: np.ndarray, omega: float) -> np.ndarray:
    """sqrt(e^2 + (e' / omega)^2) one period in from both ends of the window.

    e' from a quintic interpolating spline: on a pure sine sampled every
    0.01 s its envelope is exact to 2e-9 at 2.3 Hz and 4e-7 at 5.6 Hz inside
    the window, but 3e-6 and 3e-4 at its ends (a cubic spline: 3e-6 and
    9e-5 inside), so the first and last period are left out.
    """
    period = 2 * np.pi / omega
    if t[-1] - t[0] < 3 * period:
        raise ScenarioError(
            f"the window after t_s, {t[0]:g} to {t[-1]:g} s, is too short for a mode of {1 / period:.4g} Hz: "
            "it needs three of its periods"
        )
    inner = (t >= t[0] + period) & (t <= t[-1] - period)
    de = make_interp_spline(t, e, k=5)(t[inner], 1)
    return np.hypot(e[inner], de / omega)


def _platform_modes(modal: ModalResult) -> dict[str, int]:
    """label -> index of the lowest mode with that platform label."""
    picks = {}
    for k, label in enumerate(modal.labels):
        if label in PLATFORM_LABELS and label not in picks:
            picks[label] = k
    if not picks:
        raise ScenarioError("the model has no platform mode (tilt, bounce, sway, yaw): nothing to report")
    return picks


def _quasi_static(model: Model, p, sc: Scenario, ds, t_s: float, step: float) -> tuple[np.ndarray, np.ndarray]:
    """Times from t_s to the end and the static pose at the actuators' l there: (times, (K, 6) poses)."""
    t_end = float(ds.time.values[-1])
    times = np.linspace(t_s, t_end, max(int(np.ceil((t_end - t_s) / step)) + 1, 4))
    l = sc.actuation().evaluate(times)[0]
    idx = [model.q_names.index(name) for name in model.pose_names]
    poses, q = [], None
    for row in l:
        q = static_equilibrium(model, p, row, q0=q).q
        poses.append(q[idx])
    return times, np.array(poses)
