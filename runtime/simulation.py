"""The simulation driver: one object per scenario, its phases, and a result that saves and plots itself.

Examples
--------
>>> import cableswing as cs
>>> sim = cs.Simulation(cs.load_case("paper-swing").replace(n=2, t_end=0.5, eta=1e-4), rtol=1e-7)
>>> [round(t) for t in sim.statics().tension]
[30000, 30000, 30000, 30000]
>>> res = sim.run()
>>> res.summary()["peak_roll_deg"] < 1.0
True
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import cached_property, partial
from pathlib import Path

import numpy as np
import xarray as xr

from .analysis.condensation_check import THRESHOLD_N, condensation_check
from .analysis.condensed_validity import scenario_validity, validity_warning
from .analysis.converged import (
    TOLERANCE_N,
    ConvergedReference,
    converged_reference,
    pose_difference,
    tension_difference,
)
from .analysis.error_estimate import companion_scenario, error_estimate, estimate_warning
from .analysis.local_sensitivity import Sensitivities, local_sensitivities
from .analysis.slack_confirmation import (
    condensed_slack_warning,
    confirm_on_full_model,
    near_slack_warning,
    slack_note,
)
from .config.cases import as_scenario
from .config.checks import ScenarioError, unknown_key_message
from .config.scenario import Scenario
from .config.scenario_keys import SOLVER_KEYS
from .config.sections import METHODS
from .config.solver_paths import check_combination
from .core import pipeline
from .core.integration_loop import SlackCableError, Trajectory
from .core.model import Model
from .core.modes import ModalResult, modal_analysis
from .core.resolve import ResolvedProblem, resolve
from .core.rope_tension import static_rope_tension
from .core.shaper_tuning import untuned_actuators
from .core.statics import StaticState
from .io.comparison_figures import plot_tensions_against
from .io.figure_pool import Drawing, FigurePool, draw
from .io.result_figures import SLOWEST, figures_to_draw
from .io.result_folder import result_folder
from .io.results import write_netcdf

RESULT_FILE = "result.nc"
#: beside a result, the converged model's result and the figure of both (``write(..., converged=...)``)
CONVERGED_FILE, CONVERGED_FIGURE = "converged.nc", "tensions_vs_converged.png"
#: the figures the workers start first: the two-panel ones, the slowest (CPU of the demo's: 1.02 s for the
#: comparison, 0.89 s for pose.png, 0.46 to 0.55 s for the four others), so that the last to finish is a short one
FIRST_FIGURES = (CONVERGED_FIGURE, *SLOWEST)
#: linear constraints: the largest platform angle [deg] to which they are documented to hold (docs/model.md
#: section 9): from 14.4 degrees of roll (actuator amplitude 0.6 m) the peak roll departs by more than 1 % from
#: the exact constraints' (amplitude study, paper-swing, eta = 1e-4 s, n = 10, DAE both)
LINEAR_VALIDITY_DEG = 14.0


@dataclass
class StaticsResult:
    """The static equilibrium at l(0): tension [N] and end displacement u_end [m] per cable, platform pose."""

    model: str
    tension: np.ndarray
    u_end: np.ndarray
    pose: dict[str, float]
    #: per cable, the largest static tension along the rope (above the exit sheave) [N]
    rope_tension_max: np.ndarray | None = None
    breaking_load: list[float] | None = None

    def to_dict(self) -> dict:
        out = {
            "model": self.model,
            "tension": self.tension.tolist(),
            "u_end": self.u_end.tolist(),
            "pose": self.pose,
            "rope_tension_max_N": self.rope_tension_max.tolist(),
            "units": {"tension": "N", "u_end": "m", "pose": "m, rad", "rope_tension_max_N": "N"},
        }
        if self.breaking_load is not None:
            out["safety_factor_static"] = (np.asarray(self.breaking_load) / self.rope_tension_max).tolist()
        return out


class Result:
    """A simulation's result: ``ds`` (xarray), :meth:`summary`, :meth:`save` and :meth:`plot`."""

    def __init__(self, ds: xr.Dataset, scenario: Scenario):
        self.ds, self.scenario = ds, scenario

    @classmethod
    def of_reference(cls, ref: ConvergedReference) -> Result:
        """A converged reference (:mod:`cableswing.analysis.converged`) as a result: its Dataset and scenario."""
        return cls(ref.ds, ref.scenario)

    def summary(self) -> dict:
        """Static and extreme tensions per cable, peak angles, cost: what the CLI's closing lines print."""
        ds = self.ds
        t = ds.tension.values
        return {
            "model": ds.attrs["model"],
            "method": ds.attrs["method"],
            "integrator": ds.attrs.get("integrator", ""),  # what ran ("auto" resolved), and why
            "integrator_choice": ds.attrs.get("integrator_choice", ""),
            "static_tension_N": json.loads(ds.attrs["static_tension_N"]),
            "tension_min_N": t.min(0).tolist(),
            "tension_max_N": t.max(0).tolist(),
            "peak_roll_deg": float(np.degrees(np.abs(ds.alpha.values).max())),
            "peak_pitch_deg": float(np.degrees(np.abs(ds.beta.values).max())),
            "solve_wall_s": float(ds.attrs["solve_wall_s"]),
            "n_steps": int(ds.attrs["n_steps"]),
            "energy_balance": json.loads(ds.attrs["energy_balance"]),
            "slack": json.loads(ds.attrs.get("slack", "{}")),
            # a condensed run's slack on the full model (analysis/slack_confirmation.py); None: not run
            "slack_full_model": json.loads(ds.attrs.get("slack_full_model", "null")),
            # a condensed run's estimated error and the mode separation it comes from; None: not condensed
            "condensed_validity": json.loads(ds.attrs.get("condensed_validity", "null")),
            # max |T - T_converged| estimated from a refined companion run (run(estimate_error=True)); None: not run
            "error_estimate_N": ds.attrs.get("error_estimate_N"),
            "error_estimate": json.loads(ds.attrs.get("error_estimate", "null")),
            **self.rope_summary(),
            "warnings": self.warnings(),
        }

    def rope_summary(self) -> dict:
        """The rope's largest tension (where, when), its static value, and the safety factors if a breaking load
        is given: what a rope is designed to (docs/model.md section 12)."""
        ds, out = self.ds, {}
        names = {
            "rope_tension_max": "rope_tension_max_N",
            "rope_tension_max_station": "rope_tension_max_station_m",
            "rope_tension_max_time": "rope_tension_max_time_s",
            "rope_tension_static_max": "rope_tension_static_max_N",
            "safety_factor_static": "safety_factor_static",
            "safety_factor_dynamic": "safety_factor_dynamic",
        }
        for var, key in names.items():
            if var in ds:
                out[key] = ds[var].values.tolist()
        return out

    def warnings(self) -> list[str]:
        """What makes this result less than it looks: slack cables, linear constraints past their validity."""
        out = []
        slack = json.loads(self.ds.attrs.get("slack", "{}"))
        if slack:
            out.append(
                f"cable {slack['first_cable']} went slack at t = {slack['first_time_s']:.6g} s: the "
                "taut-cable model does not hold while a tension is negative (result variable 'slack')"
            )
        if self.scenario.model.reduction == "condensed":
            out += self._condensed_warnings(bool(slack))
        if "error_estimate" in self.ds.attrs:
            static = json.loads(self.ds.attrs["static_tension_N"])
            threshold = self.scenario.output.warn_threshold(static)
            out += [w for w in [estimate_warning(json.loads(self.ds.attrs["error_estimate"]), threshold)] if w]
        for cable, spans in slack.get("intervals", {}).items():
            more = f" and {len(spans) - 4} more" if len(spans) > 4 else ""
            out.append(f"cable {cable} slack in " + ", ".join(f"{a:g}-{b:g} s" for a, b in spans[:4]) + more)
        peak = max(np.degrees(np.abs(self.ds[k].values).max()) for k in ("alpha", "beta"))
        if self.scenario.model.constraint == "linear" and peak > LINEAR_VALIDITY_DEG:
            out.append(
                f"peak platform angle {peak:.1f} deg exceeds {LINEAR_VALIDITY_DEG:g} deg, where the linear "
                "constraints depart by more than 1 % from the exact ones: use model.constraint = 'exact' "
                "(with solver.method = 'dae')"
            )
        return out

    def _condensed_warnings(self, slack: bool) -> list[str]:
        if slack:
            return [condensed_slack_warning(json.loads(self.ds.attrs.get("slack_full_model", "null")))]
        static = json.loads(self.ds.attrs["static_tension_N"])
        near = near_slack_warning(self.ds.tension.values, static)
        validity = json.loads(self.ds.attrs.get("condensed_validity", "null"))
        off = validity and validity_warning(validity, self.scenario.output.warn_threshold(static))
        return [w for w in (near, off) if w]

    def compare(self, reference: Result) -> dict:
        """The largest pointwise differences from another result of the same scenario (another model's).

        ``tension``: max |T - T_ref| over time and cables [N], its time, cable and share of the reference's
        peak tension; ``pose``: max |pose - pose_ref| per coordinate (m, rad).
        """
        return {"tension": tension_difference(self.ds, reference.ds), "pose": pose_difference(self.ds, reference.ds)}

    def label(self) -> str:
        """The model in a few words, for legends: basis, n, reduction."""
        m = self.scenario.model
        return f"{m.basis} n = {m.n}" + (", condensed" if m.reduction == "condensed" else "")

    def plot(self, folder: str | Path, converged: Result | None = None, workers: int | None = None) -> list[Path]:
        """tensions.png, pose.png, displacement.png and phase_q11.png in ``folder``; with a ``converged``
        result (:meth:`Simulation.converged`) also tensions_vs_converged.png: both models' tensions and
        their pointwise difference. ``workers``: processes that draw them at once (default: one per core, on
        Linux; :mod:`cableswing.io.figure_pool`)."""
        return draw(self.figures(Path(folder), converged), workers, FIRST_FIGURES)

    def figures(self, folder: Path, converged: Result | None = None) -> dict[str, Drawing]:
        """What :meth:`plot` draws into ``folder``, by file name, each ready to draw."""
        out = figures_to_draw(self.ds, folder)
        if converged is not None:
            ref_label = f"{converged.label()} (converged)"
            out[CONVERGED_FIGURE] = partial(
                plot_tensions_against, self.ds, converged.ds, folder / CONVERGED_FIGURE, self.label(), ref_label
            )
        return out

    def save(
        self,
        folder: str | Path | None = None,
        plots: bool | None = None,
        converged: Result | None = None,
        workers: int | None = None,
    ) -> list[Path]:
        """``result.nc`` (and the plots) as one folder: it appears whole or not at all, replacing the old one.

        ``folder`` defaults to the scenario's ``output.dir``, ``plots`` to its ``output.plots``;
        ``converged``: also converged.nc and tensions_vs_converged.png (:meth:`plot`); ``workers`` as there.
        """
        folder = self.scenario.output.dir if folder is None else folder
        with result_folder(folder) as tmp:  # refuses "" and the current folder
            names = [p.name for p in self.write(tmp, plots, converged, workers)]
        return [Path(folder) / name for name in names]

    def write(
        self, folder: Path, plots: bool | None = None, converged: Result | None = None, workers: int | None = None
    ) -> list[Path]:
        """``result.nc`` and, if ``plots`` (default: ``output.plots``), the plots into an existing ``folder``
        (and ``converged``'s, as in :meth:`save`); :meth:`save` wraps it in a results folder that appears whole.
        The plots are drawn by worker processes while this one writes the NetCDF files (``workers`` as in
        :meth:`plot`)."""
        plots = self.scenario.output.plots if plots is None else plots
        with FigurePool(self.figures(Path(folder), converged) if plots else {}, workers, FIRST_FIGURES) as pool:
            files = [write_netcdf(self.ds, folder / RESULT_FILE)]
            if converged is not None:
                files.append(write_netcdf(converged.ds, folder / CONVERGED_FILE))
            return files + pool.paths()


class Simulation:
    """One scenario's simulation, in phases: setup, statics, integrate, outputs (all four: :meth:`run`).

    Parameters
    ----------
    scenario : Scenario, str or dict
        What to simulate: a scenario, a case name or scenario file (``"paper-swing"``), or a scenario table.
    model : Model, optional
        The generated model, if already loaded (studies load it once per process).
    **solver
        Solver settings that override the scenario's (``rtol=1e-8``, ``method="dae"``, ...).
    """

    def __init__(self, scenario: Scenario | str | Path | dict, model: Model | None = None, **solver):
        scenario = as_scenario(scenario)
        unknown = [k for k in solver if k not in SOLVER_KEYS]
        if unknown:
            raise ScenarioError(unknown_key_message(f"solver.{unknown[0]}", SOLVER_KEYS))
        self.scenario = scenario.replace(**{f"solver.{k}": v for k, v in solver.items()}) if solver else scenario
        self._model = model
        if untuned_actuators(self.scenario):  # frequencies = "modes": filled in now, so that they can be read
            self.scenario = self.setup.scenario

    @cached_property
    def setup(self) -> ResolvedProblem:
        """The resolved problem: model, parameter vector, actuation, statics at l(0), solver path (computed once)."""
        return resolve(self.scenario, self._model)

    @property
    def model(self) -> Model:
        return self.setup.model

    def statics(self) -> StaticsResult:
        """The static equilibrium at the actuators' start positions."""
        s = self.setup
        l0, st = s.l0, s.statics
        z = np.zeros(s.model.n_q)
        u_end = np.asarray(s.model["cable_end_displacement"](st.q, z, l0, 0 * l0, 0 * l0, s.p)).ravel()
        pose = {k: float(st.q[s.model.q_names.index(k)]) for k in s.model.pose_names}
        rope = static_rope_tension(s.model, s.p, l0, st.tension, st.q)
        return StaticsResult(s.model.name, st.tension, u_end, pose, rope, self.scenario.model.breaking_loads())

    @cached_property
    def start(self) -> tuple[StaticState, np.ndarray]:
        """The static equilibrium at l(0) and the start velocities (computed once)."""
        return pipeline.start(self.setup)

    def integrate(self, progress: bool = False) -> Trajectory:
        """The trajectory on the output grid, from the static start."""
        st, qd0 = self.start
        return pipeline.run(self.setup, st, qd0, progress)

    def outputs(self, trajectory: Trajectory) -> Result:
        """The result of a trajectory: every derived quantity, the energy balance."""
        return Result(pipeline.dataset(self.setup, self.start[0], trajectory), self.scenario)

    def run(self, progress: bool = False, estimate_error: bool = False) -> Result:
        """All phases. A condensed run that finds a cable slack also runs the full model up to that time
        (:mod:`cableswing.analysis.slack_confirmation`): the error, or the result's warnings and its attribute
        ``slack_full_model``, say when the full model goes slack. ``estimate_error``: also run the refined
        companion (:mod:`cableswing.analysis.error_estimate`) and record ``error_estimate_N``."""
        t0 = time.perf_counter()
        res = self._run(progress)
        if estimate_error:
            t1 = time.perf_counter()
            companion = companion_scenario(self.scenario)
            estimate = error_estimate(self.scenario, res.ds, companion, pipeline.simulate(companion))
            # the estimate's cost beside the run's, both wall times of this process
            estimate["cost"] = {"run_wall_s": t1 - t0, "companion_wall_s": time.perf_counter() - t1}
            estimate["cost"]["ratio"] = estimate["cost"]["companion_wall_s"] / estimate["cost"]["run_wall_s"]
            res.ds.attrs["error_estimate_N"] = estimate["error_estimate_N"]
            res.ds.attrs["error_estimate"] = json.dumps(estimate)
        return res

    def _run(self, progress: bool) -> Result:
        if self.scenario.model.reduction != "condensed":
            return self.outputs(self.integrate(progress))
        try:
            res = self.outputs(self.integrate(progress))
        except SlackCableError as exc:
            note = slack_note(confirm_on_full_model(self.scenario, exc.time))
            raise SlackCableError(f"{exc}. {note}", time=exc.time, cable=exc.cable) from None
        res.ds.attrs["condensed_validity"] = json.dumps(self.condensed_validity(res))
        slack = json.loads(res.ds.attrs.get("slack", "{}"))
        if slack:
            res.ds.attrs["slack_full_model"] = json.dumps(confirm_on_full_model(self.scenario, slack["first_time_s"]))
        return res

    def condensed_validity(self, res: Result) -> dict:
        """A condensed result's estimated tension error against the full model, from the full model's modes
        and the run's own tensions (:mod:`cableswing.analysis.condensed_validity`); no full run."""
        return scenario_validity(self.scenario, res.ds, self.modes())

    def modes(self) -> ModalResult:
        """Undamped modes about the static state, actuators held."""
        s = self.setup
        return modal_analysis(s.model, s.p, s.l0)

    def sensitivities(
        self, parameters: Sequence[str], outputs: Sequence[str], mode: str = "forward", history: bool = False
    ) -> Sensitivities:
        """Exact derivatives of ``outputs`` with respect to ``parameters`` (names as in study ranges)."""
        return local_sensitivities(
            self.scenario, list(parameters), list(outputs), mode=mode, model=self.model, history=history
        )

    def converged(
        self, tolerance_N: float = TOLERANCE_N, say: Callable[[str], None] | None = None, cache: bool = True
    ) -> Result:
        """The same scenario on its measured converged model (:mod:`cableswing.analysis.converged`): the enriched
        basis refined in n and rtol until the tensions move less than ``tolerance_N``; its ``ds.attrs
        ["converged_reference"]`` says which n and rtol that took. ``res.compare(sim.converged())``,
        ``res.save(converged=...)``."""
        return Result.of_reference(converged_reference(self.scenario, tolerance_N, say, cache))

    def condensation_check(self, threshold_N: float = THRESHOLD_N, reference: str = "same") -> dict:
        """The condensed model's tension and pose differences from the full model on this scenario, and both
        models' platform frequencies; ``exceeds_threshold`` when the tensions differ by more than
        ``threshold_N`` (``reference="converged"``: against the converged model instead of the same basis and n).
        """
        return condensation_check(self.scenario, threshold_N, reference)

    def crosscheck(self, progress: bool = False) -> dict:
        """The ODE path against the DAE path: largest tension difference and the DAE's constraint drift."""
        m = self.scenario.model
        try:  # both methods on this model, as the solver paths have them
            for method in METHODS:
                check_combination(method=method, reduction=m.reduction, constraint=m.constraint)
        except ScenarioError as exc:
            hint = "; condensation-check sets the condensed model beside the full one" if m.reduction != "none" else ""
            raise ScenarioError(f"crosscheck compares one model's ODE and DAE paths: {exc}{hint}") from None
        # the DAE path runs IDAS, whatever integrator the ODE path is given
        paths = {"ode": {}, "dae": {"integrator": "auto"}}
        runs = {m: Simulation(self.scenario, self.model, method=m, **o).run(progress).ds for m, o in paths.items()}
        t_ode, t_dae = runs["ode"].tension.values, runs["dae"].tension.values
        return {
            "max_tension_difference_relative": float(np.abs(t_ode - t_dae).max() / np.abs(t_dae).max()),
            "dae_max_constraint_residual_m": float(np.abs(runs["dae"].constraint_residual.values).max()),
            **{m: {"wall_s": ds.attrs["solve_wall_s"], "n_steps": int(ds.attrs["n_steps"])} for m, ds in runs.items()},
        }
