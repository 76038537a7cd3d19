"""Integrate a model from a state: the reduced ODE (CVODES) or the DAE (IDAS), one call for both.

Both paths take the same inputs, a loaded model, a parameter vector, an
actuation function t -> (l, v, a) with its break points, and return the same
:class:`~cableswing.core.integration_loop.Trajectory`: q, qd, qdd and the
tensions lam on the output grid.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from ..config.checks import ScenarioError
from ..config.sections import METHODS, SolverSection
from .dae import integrate_dae
from .integration_loop import Trajectory
from .model import Model
from .ode import integrate_ode


def integrate(
    model: Model, p, actuation: ca.Function, breaks, t_end: float, q0, qd0, opts: SolverSection, progress=None
) -> Trajectory:
    """Integrate from (q0, qd0) at t = 0 to t_end; ``progress`` is a tqdm-like bar in seconds of simulated time."""
    if opts.method not in METHODS:
        raise ScenarioError(f"solver.method must be one of {METHODS}, got {opts.method!r}")
    if opts.method == "ode" and model.constraint != "linear":
        raise ScenarioError(
            "the ODE path needs the linear constraints (the exact variant has no ODE "
            "reduction): set solver.method = 'dae' or model.constraint = 'linear'"
        )
    fn = integrate_ode if opts.method == "ode" else integrate_dae
    return fn(
        model,
        np.asarray(p, float),
        actuation,
        breaks,
        t_end,
        np.asarray(q0, float),
        np.asarray(qd0, float),
        opts,
        progress,
    )
