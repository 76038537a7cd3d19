"""Slack cables: seen from the slack integrals whatever the output step, the first slack time refined.

Both paths integrate s_i = int_0^t max(0, -lam_i)^2 dt with the states. It
is exactly 0 until cable i's tension is negative at a point the integrator
evaluates, so a cable that goes slack and taut again between two output
samples is still seen (sampling alone missed it: ``paper-fig9`` at 20 Hz,
amplitude 9 mm, reported a minimum tension of 20.3 kN at dt = 0.025 s while a
dt = 0.001 s run reached -13.5 kN). The output interval in which a cable first
went slack is then bisected, integrating again from its start, to the time
where the tension first crosses zero.

Examples
--------
>>> import numpy as np
>>> t = np.array([0.0, 0.1, 0.2, 0.3, 0.4])
>>> s = np.array([[0.0], [0.0], [2.0], [2.0], [3.0]])     # cable 1: slack in (0.1, 0.2] and (0.3, 0.4]
>>> intervals(t, slack_mask(s, np.full((5, 1), 1e4)))
{1: [[0.1, 0.2], [0.3, 0.4]]}
"""

from __future__ import annotations

from collections.abc import Callable

import casadi as ca
import numpy as np

from .integration_loop import SlackCableError, Trajectory
from .reduced_ode import SLACK_SCALE

#: bisection steps on the first slack interval: 2^-40 of an output step, far below any integrator tolerance
BISECTIONS = 40

#: what a slack time found by the condensed model (core/condensed.py) is worth
CONDENSED_NOTE = (
    "the condensed model leaves out the cables' vibration and does not resolve a slack time; confirm with "
    "--set reduction=none (model.reduction = 'none')"
)

#: advance(t0, x0, tau) -> (slack integrals gained over (t0, t0 + tau], tensions at t0 + tau), from sample state x0
Advance = Callable[[float, np.ndarray, float], tuple[np.ndarray, np.ndarray]]


def slack_mask(slack: np.ndarray, tension: np.ndarray) -> np.ndarray:
    """(K, m): cable i was slack somewhere in the output interval ending at sample k (or at sample k itself)."""
    gained = np.vstack([np.zeros((1, slack.shape[1]), bool), np.diff(slack, axis=0) > 0])
    return gained | (tension < 0)


def intervals(time: np.ndarray, mask: np.ndarray) -> dict[int, list[list[float]]]:
    """cable (1-based) -> [[t_from, t_to], ...]: the output intervals in which it was slack, merged."""
    out: dict[int, list[list[float]]] = {}
    for i in range(mask.shape[1]):
        spans: list[list[float]] = []
        for k in np.flatnonzero(mask[:, i]):
            start = float(time[max(k - 1, 0)])
            if spans and spans[-1][1] >= start:
                spans[-1][1] = float(time[k])
            else:
                spans.append([start, float(time[k])])
        if spans:
            out[i + 1] = spans
    return out


def first_slack(time: np.ndarray, mask: np.ndarray) -> tuple[int, int]:
    """(sample k, cable index i) of the earliest slack interval (the lowest cable among simultaneous ones)."""
    k = int(np.flatnonzero(mask.any(axis=1))[0])
    return k, int(np.flatnonzero(mask[k])[0])


def refine(advance: Advance, t0: float, x0: np.ndarray, h: float, cable: int) -> float:
    """The time in (t0, t0 + h] where cable ``cable`` (0-based) first goes slack, by bisection."""
    lo, hi = 0.0, h
    for _ in range(BISECTIONS):
        mid = 0.5 * (lo + hi)
        gained, tension = advance(t0, x0, mid)
        if gained[cable] > 0 or tension[cable] < 0:
            hi = mid
        else:
            lo = mid
    return t0 + hi


def assess(tr: Trajectory, on_slack: str, states: np.ndarray, advance: Advance, note: str = "") -> None:
    """Record slack in ``tr.stats["slack"]``; with ``on_slack = "error"`` raise at the refined first slack time,
    with ``note`` (what the model's slack time is worth: CONDENSED_NOTE) after the message."""
    mask = slack_mask(tr.slack, tr.tension)
    if not mask.any():
        return
    k, i = first_slack(tr.time, mask)
    if k == 0:
        t_first = float(tr.time[0])
    else:
        t_first = refine(advance, float(tr.time[k - 1]), states[k - 1], float(tr.time[k] - tr.time[k - 1]), i)
    tr.stats["slack"] = {
        "first_time_s": t_first,
        "first_cable": i + 1,
        "intervals": intervals(tr.time, mask),
        "mask": mask,
    }
    if on_slack == "error":
        sampled = float(tr.tension[:, i].min())
        raise SlackCableError(
            f"cable {i + 1} went slack at t = {t_first:.6g} s (lowest sampled tension {sampled:.4g} N; the tension "
            "between samples was lower): the taut-cable model no longer holds. Reduce the excitation, or set "
            "solver.on_slack = 'record' to record and continue" + (f". Beware: {note}" if note else ""),
            time=t_first,
            cable=i + 1,
        )


def ode_advance(
    dae: dict, options: dict, p, tension: Callable[[float, np.ndarray], np.ndarray], i_slack: int
) -> Advance:
    """advance(t0, x0, tau) for an ODE whose states from ``i_slack`` on are the scaled slack integrals."""

    unit = None  # built on the first call: a run with no slack cable never bisects, and building it took 1.9 s
    # (paper n = 10, make demo)

    def advance(t0, x0, tau):
        nonlocal unit
        if "max_step_size" in options:  # a bound on the physical step: the unit interval below would scale it
            F = ca.integrator("slack_probe", "cvodes", dae, 0.0, [tau], options)
            x = F(x0=x0, p=np.concatenate([p, [t0]]))["xf"]
        else:
            if unit is None:
                unit = unit_integrator(dae, options)
            x = unit(x0=x0, p=np.concatenate([p, [t0, tau]]))["xf"]
        x = np.asarray(x).ravel()
        return (x[i_slack:] - x0[i_slack:]) / SLACK_SCALE, tension(t0 + tau, x)

    return advance


def unit_integrator(dae: dict, options: dict) -> ca.Function:
    """One integrator for every length tau, over the unit interval with tau a parameter (t = s tau): the bisection
    asks for 40 lengths, and building an integrator for each took 0.26 s (paper-fig9 enriched n = 1, 2 cores at
    load 5), 10 s of a refinement."""
    s, tau = ca.MX.sym("s"), ca.MX.sym("tau")
    scaled = {
        "t": s,
        "x": dae["x"],
        "p": ca.vertcat(dae["p"], tau),
        "ode": tau * ca.substitute(dae["ode"], dae["t"], s * tau),
    }
    return ca.integrator("slack_probe", "cvodes", scaled, 0.0, [1.0], options)
