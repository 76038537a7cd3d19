"""A scenario resolved into the problem every driver solves: :func:`resolve`, one way for all of them.

A scenario is complete only once a model is loaded: a shaped profile with
``frequencies = "modes"`` takes the model's own mode frequencies, and which
integrator "auto" names depends on the model's section. :func:`resolve` does
it once, in this order, refusing before any integration: the solver path
(config/solver_paths.py), the model, the shapers tuned to its modes
(:mod:`cableswing.core.shaper_tuning`), the parameter vector and the
actuation, the sheaves kept on cable, the static equilibrium at l(0). The
simulation, the studies, the sweeps and the motion design all start from it
(through :func:`cableswing.core.pipeline.simulate` or directly), and the
integration dispatches on its path (:func:`integrator_function`).

Examples
--------
>>> from cableswing.config.cases import load_case
>>> pb = resolve(load_case("paper-swing").replace(n=2, t_end=0.5))
>>> pb.path.method, pb.path.integrator, [round(t) for t in pb.statics.tension]
('ode', 'radau', [30000, 30000, 30000, 30000])
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..config.actuation import Actuation
from ..config.checks import ScenarioError
from ..config.integrator_choice import IntegratorChoice, choose_integrator, solver_path
from ..config.scenario import Scenario
from ..config.solver_paths import SolverPath
from .condensed import integrate_condensed
from .dae import integrate_dae
from .integration_loop import Trajectory, output_grid
from .model import Model, load_model
from .ode import integrate_ode
from .shaper_tuning import tune_to_modes, untuned_actuators
from .statics import StaticState, static_equilibrium

#: the integration of each (method, reduction) of the solver paths; the integrator is the path's (opts.integrator)
INTEGRATIONS: dict[tuple[str, str], Callable[..., Trajectory]] = {
    ("ode", "none"): integrate_ode,
    ("ode", "condensed"): integrate_condensed,
    ("dae", "none"): integrate_dae,
}


@dataclass(frozen=True)
class ResolvedProblem:
    """A scenario with everything a run needs: its model, p, actuation, statics at l(0) and solver path.

    ``scenario`` has every ``frequencies = "modes"`` filled in; ``path`` is the row of
    :data:`~cableswing.config.solver_paths.SOLVER_PATHS` it runs on, ``choice`` why that integrator.
    """

    scenario: Scenario
    model: Model
    p: np.ndarray
    actuation: Actuation
    act: ca.Function
    statics: StaticState
    path: SolverPath
    choice: IntegratorChoice

    @property
    def breakpoints(self) -> tuple[float, ...]:
        return self.actuation.breakpoints(self.scenario.t_end)

    @property
    def l0(self) -> np.ndarray:
        """The actuator positions at t = 0 (m)."""
        return np.asarray(self.act(0.0)[0], float).ravel()


def resolve(
    scenario: Scenario, model: Model | None = None, purpose: str = "run", sensitivities: str = "none"
) -> ResolvedProblem:
    """The resolved problem of ``scenario`` on ``model`` (loaded unless given), for ``purpose`` (``"run"``,
    ``"sensitivities"``, ``"study"``: which integrator "auto" names) and ``sensitivities`` (``"none"``,
    ``"forward"``, ``"adjoint"``); ScenarioError naming the combination if the table has no such path."""
    path = solver_path(scenario.model, scenario.solver, purpose, sensitivities)
    model = model or load_model(**scenario.model_spec())
    if untuned_actuators(scenario):  # shaped profiles with frequencies = "modes": this model's own
        scenario = tune_to_modes(scenario, model)
    actuation = scenario.actuation()
    act = actuation.function()
    grid = output_grid(scenario.t_end, scenario.solver.dt)
    check_sheaves_stay_on_cable(scenario, np.asarray(act.map(len(grid))(grid)[0]).T)
    p = scenario.parameter_values(model.parameters)
    statics = static_equilibrium(model, p, np.asarray(act(0.0)[0], float).ravel())
    choice = choose_integrator(scenario.model, scenario.solver, purpose)
    return ResolvedProblem(scenario, model, p, actuation, act, statics, path, choice)


def check_sheaves_stay_on_cable(sc: Scenario, l: np.ndarray) -> None:
    """Every sheave must touch cable material (0 < s - l < L) over the whole motion."""
    L = sc.model.per_cable("L")
    for i, s in enumerate(sc.model.sheave_positions()):
        lo, hi = float(np.min(l[:, i])), float(np.max(l[:, i]))
        if min(s) - hi <= 0 or max(s) - lo >= L[i]:
            raise ScenarioError(
                f"cable {i + 1}: the actuator moves it by l in [{lo:.4g}, {hi:.4g}] m, which "
                f"pulls its end past a sheave (sheave_s = {s} m, L = {L[i]} m); reduce the "
                "amplitude or move the sheaves"
            )


def integrator_function(path: SolverPath) -> Callable[..., Trajectory]:
    """The integration of a solver path: ``fn(model, p, act, breaks, t_end, q0, qd0, opts, progress)``."""
    return INTEGRATIONS[path.method, path.reduction]
