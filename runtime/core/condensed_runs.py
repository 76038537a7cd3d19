"""Many runs of one condensed scenario, everything that does not depend on the parameters built once.

A study of the condensed model (``model.reduction = "condensed"``) runs the
same equations thousands of times with other numbers: the model's parameter
vector p, the static-response data c (:func:`condensed.condensation_data`)
and the actuators' profile values (the amplitude, say). :class:`CondensedRuns`
builds, once, what :func:`condensed.integrate_condensed` and
:func:`result_dataset.build_dataset` build on every call: the map of the
recovered tensions and u_end over the output grid (the only quantities the
outputs read), and per actuation the CVODES problem, its integrators (with
(p, c, t0) as their parameters) and the actuation on the grid. A run then only
evaluates: statics, c, the integration, the recovered tensions and u_end, and
returns a small Dataset of what :mod:`cableswing.analysis.outputs` reads.

Measured on paper-swing (eta = 1e-4 s, the shipped ranges' samples, 20 runs
serially, on a shared machine, so as ratios in one process): the one-run path
spends 19 % of its wall time integrating and the rest building the integrator,
the output and derived-quantity maps (SX graphs over 2001 samples, rebuilt per
run), repeating p and c over the grid and converting CasADi matrices. Reused:
CPU per run 121 -> 53 ms (enriched n = 1) and 405 -> 166 ms (paper n = 10),
the integration then about half of it and the tension recovery at the 2001
samples most of the rest. Building the integrators again when the actuation
changes costs no measurable time (45 against 44 ms), so the actuation stays
numbers and the outputs stay bit-identical (benchmarks/study_bench.py).

Most of the recovery was not the compiled code but CasADi converting the
numpy state history to a DM element by element: called through buffers
(:class:`~cableswing.core.buffered_call.BufferedCall`), the actuation on the
grid, the tensions and u_end took 5.0 instead of 13.2 ms a run (the same
values, bit for bit; measured side by side in one process).

A runner is valid for every scenario with the same :func:`structure_key`:
same model, solver options, t_end and break points; the parameters and the
actuation's numbers may differ.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np
import xarray as xr

from ..config.scenario import Scenario
from .buffered_call import BufferedCall
from .condensed import (
    condensation_data,
    condensed_functions,
    condensed_scheme,
    data_size,
    pose_indices,
    refuse_unless_condensable,
)
from .initial_state import initial_velocities
from .integration_loop import Trajectory, integrator_options, output_segments, run_chunks
from .model import Model
from .reduced_ode import SLACK_SCALE, WORK_SCALE, n_integrals
from .resolve import check_sheaves_stay_on_cable
from .slack import CONDENSED_NOTE, assess, ode_advance
from .statics import static_equilibrium


def structure_key(sc: Scenario) -> tuple:
    """What fixes a runner: the scenario less its model parameters and its actuation."""
    act = sc.actuation()
    return (repr(sc.model_spec()), repr(sc.solver), sc.t_end, act.breakpoints(sc.t_end))


@dataclass
class Driven:
    """What one actuation fixes: its function, its values on the grid, the CVODES problem and integrators."""

    act: ca.Function
    lva: tuple  # (l, v, a) on the output grid, arrays (K, m)
    dae: dict
    integrators: dict


class CondensedRuns:
    """The condensed model's integrators and output maps for one :func:`structure_key`; :meth:`run` per scenario.

    The actuation enters the integrators as numbers, as on the one-run path (bit-identical results); the
    integrators of the last ``keep`` actuations are kept, so a study that does not vary the actuation
    builds them once.
    """

    def __init__(self, model: Model, sc: Scenario, keep: int = 4):
        opts = sc.solver
        refuse_unless_condensable(model, opts.method)
        self.model, self.opts, self.keep = model, opts, keep
        self.fns = condensed_functions(model, compiled=opts.compiled)
        breaks = sc.actuation().breakpoints(sc.t_end)
        self.grid, self.segs = output_segments(sc.t_end, opts.dt, breaks, chunk=sc.t_end)
        self.scheme = condensed_scheme(opts.scheme)
        K = len(self.grid)
        # the parameters (p and c) shared by the samples, not repeated; u_end by the model's own function, as
        # the one-run path computes it (bit for bit)
        self.recovered = BufferedCall(self.fns["condensed_outputs"].map("recovered", "serial", K, [4, 5], []))
        self.u_end = BufferedCall(model["cable_end_displacement"].map("u_end", "serial", K, [5], []))
        self.driven: dict[str, Driven] = {}

    def _driven(self, sc: Scenario) -> Driven:
        actuation = sc.actuation()
        key = repr(actuation.config())
        if key not in self.driven:
            if len(self.driven) >= self.keep:
                self.driven.pop(next(iter(self.driven)))
            act = actuation.function()
            K, m = len(self.grid), self.model.m
            lva = tuple(r.reshape(K, m) for r in BufferedCall(act.map("act_grid", "serial", K, [], []))(self.grid))
            x = ca.MX.sym("x", 12 + n_integrals(self.model.m))
            p, c = ca.MX.sym("p", len(self.model.p_names)), ca.MX.sym("c", data_size(self.model))
            tau, t0 = ca.MX.sym("tau"), ca.MX.sym("t0")
            ode = self.fns["condensed_ode"](x, *act(tau + t0), p, c)
            dae = {"t": tau, "x": x, "p": ca.vertcat(p, c, t0), "ode": ode}
            self.driven[key] = Driven(act, lva, dae, {})
        return self.driven[key]

    def run(self, sc: Scenario) -> xr.Dataset:
        """One run: the tensions, the pose and u_end on the output grid (the variables the outputs read)."""
        model, opts, grid = self.model, self.opts, self.grid
        p, d = sc.parameter_values(model.parameters), self._driven(sc)
        L, V, A = d.lva
        check_sheaves_stay_on_cable(sc, L)
        l0, v0 = L[0].copy(), V[0].copy()
        st = static_equilibrium(model, p, l0)
        qd0 = initial_velocities(model, p, st.q, l0, v0, opts.start)
        c = condensation_data(model, p)
        pose = pose_indices(model)
        x0 = np.concatenate([st.q[pose], qd0[pose], np.zeros(n_integrals(model.m))])
        pc = np.concatenate([p, c])
        X, _, wall, steps, stats = run_chunks(
            "cvodes", d.dae, x0, pc, grid, self.segs, opts, scheme=self.scheme, cache=d.integrators
        )
        q, qd, _, lam = self.recovered(X, L, V, A, p, c)
        # (time, cable) arrays laid out as the one-run path's are: numpy's sums over time (the rms of u_end)
        # round differently over another memory order
        u_end = np.asfortranarray(self.u_end(q, qd, L, V, A, p)[0].reshape(L.shape))
        lam = np.asfortranarray(lam.reshape(L.shape))
        work, slack = X[:, 12:14] / WORK_SCALE, X[:, 14:] / SLACK_SCALE
        pose = X[:, :6]  # q's pose rows are the states themselves (condensed.static_response)
        tr = Trajectory(grid, pose, None, None, lam, wall, steps, "ode", stats, work, slack)
        outputs = self.fns["condensed_outputs"]

        def tension(t, x):
            return np.asarray(outputs(x, *d.act(t), p, c)[3]).ravel()

        options = integrator_options(opts, "cvodes", self.scheme)
        assess(tr, opts.on_slack, X, ode_advance(d.dae, options, pc, tension, 14), CONDENSED_NOTE)
        return lean_dataset(model, tr, u_end)


def lean_dataset(model: Model, tr: Trajectory, u_end: np.ndarray) -> xr.Dataset:
    """tension, u_end and the pose (``tr.q``: the pose alone) on the grid, as in the full result Dataset."""
    tc = ("time", "cable")
    data = {"tension": (tc, tr.tension), "u_end": (tc, u_end)}
    for k, name in enumerate(model.pose_names):
        data[name] = ("time", tr.q[:, k])
    ds = xr.Dataset(data, coords={"time": tr.time, "cable": np.arange(1, model.m + 1)})
    ds.attrs.update({"solve_wall_s": tr.wall_s, "n_steps": tr.n_steps, "model": model.name})
    return ds
