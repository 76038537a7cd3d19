"""The main job in phases: a scenario in, a result Dataset out.

:func:`simulate` runs the phases one after the other; each is a function of
its own, so that the :class:`cableswing.Simulation` driver, the analyses and
the benchmarks time or reuse one phase without re-typing the others:

1. :func:`~cableswing.core.resolve.resolve`: the generated model, the parameter vector, the actuation, the
   shapers tuned to the modes, the static equilibrium at l(0) and the solver path;
2. :func:`start`: the start state and velocities;
3. :func:`run`: the integration on the resolved solver path (CVODES, Radau or IDAS: ``sc.solver``, "auto"
   resolved by :func:`~cableswing.config.integrator_choice.choose_integrator`);
4. :func:`dataset`: everything derived from the trajectory, as a Dataset.

Examples
--------
>>> from cableswing.config.cases import load_case
>>> ds = simulate(load_case("paper-swing").replace(n=2, t_end=0.5, eta=1e-4))
>>> ds.tension.dims, round(float(ds.tension[0, 0]))
(('time', 'cable'), 30000)
"""

from __future__ import annotations

import dataclasses
import json
import logging
from contextlib import contextmanager

import numpy as np
import xarray as xr

from ..config.scenario import Scenario
from .initial_state import initial_velocities, periodic_start
from .integration_loop import Trajectory
from .model import Model
from .resolve import ResolvedProblem, integrator_function, resolve
from .result_dataset import build_dataset, energy_balance
from .rope_tension import (
    ENVELOPE_STATIONS,
    ROPE_DESCRIPTIONS,
    ROPE_UNITS,
    RopeMotion,
    rope_variables,
    static_rope_tension,
)
from .statics import StaticState

log = logging.getLogger("cableswing")


def start(s: ResolvedProblem) -> tuple[StaticState, np.ndarray]:
    """The start state of ``solver.start``: the static equilibrium at l(0) and consistent velocities, or
    (``periodic``) that equilibrium with q the steady swing's at t = 0; and the start velocities."""
    sc = s.scenario
    if sc.solver.start != "periodic":
        v0 = np.asarray(s.act(0.0)[1]).ravel()
        return s.statics, initial_velocities(s.model, s.p, s.statics.q, s.l0, v0, sc.solver.start)
    q0, qd0 = periodic_start(sc, s.model, sc.solver.start_period)
    return dataclasses.replace(s.statics, q=q0), qd0


@contextmanager
def _progress_bar(t_end: float, enabled: bool):
    """A bar of simulated time on a terminal (none in a log: disable=None), with log lines printed above it."""
    if not enabled:
        # no tqdm at all: even a disabled one makes a multiprocessing lock, which a study worker stopped by
        # Ctrl-C leaves behind ("leaked semaphore objects" at exit)
        yield None
        return
    from tqdm import tqdm
    from tqdm.contrib.logging import logging_redirect_tqdm

    bar = tqdm(
        total=t_end,
        unit="s sim",
        disable=None,
        leave=False,
        mininterval=0.5,
        bar_format="{l_bar}{bar}| {n:.1f}/{total:.1f} s simulated [{elapsed}<{remaining}]",
    )
    with bar, logging_redirect_tqdm(loggers=[log]):
        yield bar


def run(s: ResolvedProblem, st: StaticState, qd0: np.ndarray, progress: bool = False) -> Trajectory:
    """Integrate from the start to t_end on the resolved solver path (its integrator recorded in the
    trajectory's stats); ``progress`` shows a bar of simulated time."""
    sc, opts, choice = s.scenario, s.scenario.solver, s.choice
    if opts.method == "ode":
        opts = dataclasses.replace(opts, integrator=s.path.integrator)
    log.info(
        "%s: %s, %s on %s, t_end = %g s, rtol = %g",
        sc.name,
        s.model.name + (", condensed" if sc.model.reduction == "condensed" else ""),
        opts.method.upper(),
        choice.describe(),
        sc.t_end,
        opts.rtol,
    )
    fn = integrator_function(s.path)
    with _progress_bar(sc.t_end, progress) as bar:
        q0, qd0 = np.asarray(st.q, float), np.asarray(qd0, float)
        tr = fn(s.model, np.asarray(s.p, float), s.act, s.breakpoints, sc.t_end, q0, qd0, opts, bar)
    tr.stats.update(integrator=choice.name, integrator_choice=choice.reason)
    return tr


def dataset(s: ResolvedProblem, st: StaticState, tr: Trajectory) -> xr.Dataset:
    """The result Dataset of a trajectory, with the scenario and the energy balance in its attributes."""
    sc = s.scenario
    if sc.solver.start == "periodic":  # st holds the swing's start: the static references are at rest
        st = s.statics
    attrs = {
        "scenario": sc.to_dict(),
        "start": start_description(sc),
        "static_tension_N": st.tension.tolist(),
        "actuation": s.actuation.describe(),
        "title": f"cableswing result: {sc.name}",
        "case": sc.name,
        # what ran, and why: the integrator "auto" resolved to (run records it in the trajectory's stats)
        "integrator": tr.stats.get("integrator", ""),
        "integrator_choice": tr.stats.get("integrator_choice", ""),
    }
    ds = build_dataset(s.model, s.p, s.act, tr, attrs)
    ds.attrs["energy_balance"] = json.dumps(energy_balance(ds))
    return with_rope_tension(ds, s, st, tr)


def start_description(sc: Scenario) -> str:
    """What a run starts from, as its results record it (attribute ``start``)."""
    if sc.solver.start == "periodic":
        return f"the steady periodic swing of the actuation's first {sc.solver.start_period:g} s, at its t = 0"
    return f"static equilibrium at l(0), {sc.solver.start} velocities"


def with_rope_tension(ds: xr.Dataset, s: ResolvedProblem, st: StaticState, tr: Trajectory) -> xr.Dataset:
    """The rope's tension field (:mod:`cableswing.core.rope_tension`) added to a result Dataset."""
    l, v, a = (np.asarray(x).T for x in s.act.map(len(tr.time))(tr.time[None, :]))
    motion = RopeMotion(l, v, a, tr.q, tr.qd, tr.qdd, tr.tension)
    static = static_rope_tension(s.model, s.p, l[0], st.tension, st.q)
    variables = rope_variables(s.model, s.p, tr.time, motion, static, s.scenario.model.breaking_loads())
    sheaves = np.arange(1, max(s.model.manifest["sheaves"]) + 1)
    ds = ds.assign_coords(station=np.linspace(0.0, 1.0, ENVELOPE_STATIONS), sheave=sheaves)
    ds = ds.assign(variables)
    for name in variables:
        ds[name].attrs.update({"units": ROPE_UNITS.get(name, "N"), "long_name": ROPE_DESCRIPTIONS[name]})
    ds["station"].attrs.update({"units": "1", "long_name": "material coordinate xi = s / L from the actuator end"})
    return ds


def simulate(sc: Scenario, model: Model | None = None, progress: bool = False) -> xr.Dataset:
    """All phases: the resolved problem (statics at t = 0), then integrate; returns the result Dataset."""
    s = resolve(sc, model)
    st, qd0 = start(s)
    return dataset(s, st, run(s, st, qd0, progress))
