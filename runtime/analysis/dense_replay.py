"""The dense replay of an optimum: its motion on the inner model by CVODES, every limit checked between the nodes.

The transcription (:mod:`cableswing.analysis.motion_ocp`) constrains the tensions, velocities and strokes at
its points only, the nodes or every RK4 substep; between them a limit can be broken (measured:
``paper-swing-min-time``'s optimum, constrained at its nodes, went 14 N below and 26 N above its tension
band between them). This replay shares nothing with the transcription but the plant: each interval's exact
constant-jerk motion drives the plant's ODE under CVODES, sampled at ``points`` equal steps per interval.
Its margins (bound minus value, >= 0 where a limit is met) decide whether an optimum is returned, and
:func:`backed_off` tightens the bounds a violated optimum is re-solved with.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import casadi as ca
import numpy as np

from .motion_ocp import OptimizationError, solve

#: samples per interval: the tension between two nodes is a smooth response of a 5.3 Hz bounce to a cubic
#: motion over 40 ms; at 20 samples the largest tension between them is sampled to 1e-3 N (measured on
#: paper-swing-min-time: 40 samples moved the worst margin by less than that)
POINTS = 20
#: CVODES's relative tolerance (absolute: 1e-3 of it), 1e4 below the RK4 transcription's own error
RTOL = 1e-10
#: a limit is met if its margin is at least -ACCEPT times its scale (the static tension, the stroke's width,
#: the velocity bound, the residual bound): the RK4 transcription's error against CVODES at an active
#: constraint (measured: 2e-3 N of 30 kN on paper-swing-min-time, 7e-8)
ACCEPT = 1e-6
#: a violated bound is tightened by this multiple of its violation: the optimum moves by about the back-off,
#: and the peak between the points by a little more (measured on paper-swing-min-time)
BACKOFF_GAIN = 1.5


@dataclass(frozen=True)
class Margin:
    """One limit's worst margin on the replay: ``key`` the goal's key path, ``at`` a cable or an actuator."""

    key: str
    at: str
    margin: float
    t: float
    unit: str
    scale: float
    backoff: str  # the Problem.backoff entry that tightens it
    index: int  # the cable (tension) or -1

    @property
    def violated(self) -> bool:
        return self.margin < -ACCEPT * self.scale

    def describe(self) -> str:
        where = f" on {self.at}" if self.at else ""
        return f"{self.key}{where} broken by {-self.margin:.4g} {self.unit} at t = {self.t:.4g} s"

    def as_dict(self) -> dict:
        return {"limit": self.key, "at": self.at, "margin": self.margin, "t": self.t, "unit": self.unit}


@dataclass
class DenseReplay:
    """The replay: sample times (K,), actuators' (l, v, a) (K, n_act, 3), tensions (K, m), residual energy."""

    times: np.ndarray
    s: np.ndarray
    tension: np.ndarray
    residual_J: float


def interval_replay(plant, n_act: int, h: float, points: int) -> ca.Function:
    """CVODES over one interval of length h: (x0, p = (s0 (3 n_act), jerk (n_act))) -> xf at ``points`` steps."""
    t, x = ca.SX.sym("t"), ca.SX.sym("x", plant.n_x)
    s, j = ca.SX.sym("s", 3 * n_act), ca.SX.sym("j", n_act)
    l, v, a = s[0::3], s[1::3], s[2::3]
    motion = (l + v * t + a * t**2 / 2 + j * t**3 / 6, v + a * t + j * t**2 / 2, a + j * t)
    dae = {"t": t, "x": x, "p": ca.vertcat(s, j), "ode": plant.ode(x, *motion)}
    opts = {"abstol": RTOL * 1e-3, "reltol": RTOL, "max_num_steps": 100000}
    return ca.integrator("dense", "cvodes", dae, 0.0, np.linspace(0.0, h, points + 1)[1:], opts)


def dense_replay(pb, sol, points: int = POINTS) -> DenseReplay:
    """The optimum ``sol`` of problem ``pb`` replayed on its plant from its start, sampled ``points`` per interval."""
    N, n_act = pb.intervals, pb.plant.n_act
    h = sol.t_s / N
    F = interval_replay(pb.plant, n_act, h, points)
    tau = np.linspace(0.0, h, points + 1)[1:, None]
    x, xs, ss = np.asarray(sol.x[0], float), [sol.x[0]], [sol.s[0]]
    for k in range(N):
        s0, j = sol.s[k], sol.jerk[k]
        xk = np.asarray(F(x0=x, p=np.concatenate([s0.ravel(), j]))["xf"])
        l, v, a = s0[:, 0], s0[:, 1], s0[:, 2]
        lva = np.stack([l + v * tau + a * tau**2 / 2 + j * tau**3 / 6, v + a * tau + j * tau**2 / 2, a + j * tau], -1)
        xs.extend(xk.T)
        ss.extend(lva)
        x = xk[:, -1]
    X, S = np.array(xs), np.array(ss)
    ten = np.asarray(pb.plant.tension.map(len(X))(X.T, S[:, :, 0].T, S[:, :, 1].T, S[:, :, 2].T)).T
    times = np.concatenate([[0.0], (np.arange(N)[:, None] * h + tau.T).ravel()])
    return DenseReplay(times, S, ten, pb.plant.energy(X[-1] - pb.x_join))


def margins(pb, rep: DenseReplay, names: list[str], tension_scale: float) -> list[Margin]:
    """Every finite limit's worst margin on ``rep``: stroke and velocity per actuator, tension per cable, residual."""
    out = []
    for i, (name, lim) in enumerate(zip(names, pb.limits)):
        l, v = rep.s[:, i, 0], rep.s[:, i, 1]
        width = lim.stroke[1] - lim.stroke[0]
        checks = (
            ("limits.stroke[0]", l - lim.stroke[0], "m", width, "stroke_low"),
            ("limits.stroke[1]", lim.stroke[1] - l, "m", width, "stroke_high"),
            ("limits.velocity", lim.velocity - np.abs(v), "m/s", lim.velocity, "velocity"),
        )
        for key, m, unit, scale, backoff in checks:
            if np.isfinite(scale):
                k = int(np.argmin(m))
                out.append(Margin(key, f"actuator {name}", float(m[k]), float(rep.times[k]), unit, scale, backoff, -1))
    lo, hi = pb.tension
    for c in range(rep.tension.shape[1]):
        for key, m, backoff in (
            ("limits.tension[0]", rep.tension[:, c] - lo, "tension_low"),
            ("limits.tension[1]", hi - rep.tension[:, c], "tension_high"),
        ):
            if np.all(np.isfinite(m)):
                k, at = int(np.argmin(m)), f"cable {c + 1}"
                out.append(Margin(key, at, float(m[k]), float(rep.times[k]), "N", tension_scale, backoff, c))
    if np.isfinite(pb.residual_max):
        m = pb.residual_max - rep.residual_J
        out.append(Margin("limits.residual", "", m, float(rep.times[-1]), "J", pb.residual_max, "residual", -1))
    return out


def backed_off(backoff: dict, violated: list[Margin], m: int) -> dict:
    """``backoff`` with each violated bound tightened by BACKOFF_GAIN times its violation (tensions per cable)."""
    out = {k: np.array(v, float) if k.startswith("tension") else v for k, v in backoff.items()}
    steps = {}  # one bound for every actuator: tightened by the largest of their violations
    for mg in violated:
        step = -BACKOFF_GAIN * mg.margin
        if mg.index >= 0:
            out.setdefault(mg.backoff, np.zeros(m))[mg.index] += step
        else:
            steps[mg.backoff] = max(steps.get(mg.backoff, 0.0), step)
    for key, step in steps.items():
        out[key] = out.get(key, 0.0) + step
    return out


def solve_within_limits(pb, guess, names: list[str], refinements: int) -> tuple:
    """IPOPT on ``pb`` from the jerks ``guess``, re-solved until the optimum's dense replay meets every limit:
    first with the limits at every RK4 substep (and the residual backed off), then with each violated bound
    tightened by its violation; (problem, solution, rounds), or OptimizationError naming the violations if
    ``refinements`` re-solves do not do. ``names``: the actuators'."""
    sol = solve(pb, guess)
    rounds, T_ref = [], float(np.abs(np.asarray(pb.plant.tension(pb.x_start, *pb.s_start.T))).max())
    for k in range(refinements + 1):
        rep = dense_replay(pb, sol)
        found = margins(pb, rep, names, T_ref)
        bad = [m for m in found if m.violated]
        rounds.append(round_record(pb, sol, found))
        if not bad:
            return pb, sol, rounds
        if k == refinements:
            break
        if not pb.dense and pb.substeps > 1:
            # the limits between the nodes are met by constraining them there: only the residual (at the
            # last node, where the RK4 transcription errs) is backed off in the same re-solve
            bad = [m for m in bad if m.backoff == "residual"]
            pb = dataclasses.replace(pb, dense=True)
        pb = dataclasses.replace(pb, backoff=backed_off(pb.backoff, bad, rep.tension.shape[1]))
        sol = solve(pb, sol.jerk.T, warm=sol)
    raise OptimizationError(
        f"IPOPT found an optimum ({sol.status}), but its dense replay ({POINTS} samples per interval) breaks the "
        f"goal's limits after {len(rounds) - 1} refinements (solver.refinements): "
        + "; ".join(m.describe() for m in bad)
        + "; allowed: more solver.refinements, more transcription.intervals or substeps, or wider limits"
    )


def round_record(pb, sol, found: list[Margin]) -> dict:
    """One solve of the refinement: where its limits were constrained, their back-offs, IPOPT, the margins."""
    worst = min(found, key=lambda m: m.margin / m.scale, default=None)
    return {
        "constrained_at": "every RK4 substep" if pb.dense else "the nodes",
        "backoff": {k: np.asarray(v).tolist() for k, v in pb.backoff.items()},
        "status": sol.status,
        "iterations": sol.iterations,
        "ipopt_wall_s": sol.wall_s,
        "t_s": sol.t_s,
        "worst_margin": worst.as_dict() if worst else None,
        "margins": [m.as_dict() for m in found],
    }
