"""cableswing: dynamics of heavy platforms swung by driven, axially vibrating cables.

The public API. A scenario (:func:`load_case`, :func:`load_scenario`,
changed with :meth:`Scenario.replace`) goes into a :class:`Simulation`
(statics, modes, integration, sensitivities), a :class:`Study` (global
sensitivity indices), an :class:`AmplitudeStudy` or :class:`ConvergenceStudy`
(sweeps) or an :class:`Optimization` (motion design); results save and plot
themselves.

Examples
--------
>>> import cableswing as cs
>>> sc = cs.load_case("paper-swing").replace(n=2, t_end=0.2, eta=1e-4)
>>> sc = sc.with_actuator("A", cs.profiles.Sine(amplitude=0.05, frequency=0.2))
>>> res = cs.Simulation(sc).run()
>>> res.ds.tension.sizes["cable"]
4

The runtime in layers, each importing only those below it (checked by tests/test_layers.py):
``settings`` < ``config`` < ``io`` < ``core`` < ``analysis`` < the drivers
(``simulation``, ``study``, ``optimization``, ``sweeps``) < ``cli``; ``modeling`` (SymPy) writes ``generated``,
which the runtime reads.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING

from . import settings  # noqa: F401  (sets OPENBLAS_NUM_THREADS before CasADi's LAPACK plugin loads)

#: public name -> the module that defines it. Loaded on first use, so that `python -m cableswing.modeling...`
#: (which imports this package first) does not load the runtime: the model stage needs none of it.
_EXPORTS = {
    "Sensitivities": "analysis.local_sensitivity",
    "ModalResult": "core.modes",
    "profiles": "config.profiles",
    "list_cases": "config.cases",
    "load": "config.cases",
    "load_case": "config.cases",
    "load_scenario": "config.cases",
    "ProfileError": "config.checks",
    "ScenarioError": "config.checks",
    "Scenario": "config.scenario",
    "scenario_from_dict": "config.scenario",
    "SlackCableError": "core.integration_loop",
    "SolverError": "core.integration_loop",
    "CorruptModelError": "core.model",
    "Model": "core.model",
    "ModelNotFoundError": "core.model",
    "load_model": "core.model",
    "ResultFolderError": "io.result_folder",
    "CableswingError": "errors",
    "StaticsError": "core.statics",
    "CompileError": "core.compiled",
    "Result": "simulation",
    "Simulation": "simulation",
    "StaticsResult": "simulation",
    "Study": "study",
    "StudyResult": "study",
    "Optimization": "optimization",
    "OptimizationResult": "optimization",
    "OptimizationError": "analysis.motion_ocp",
    "AmplitudeStudy": "sweeps",
    "AmplitudeStudyResult": "sweeps",
    "ConvergenceStudy": "sweeps",
    "ConvergenceStudyResult": "sweeps",
    "list_goals": "config.goals",
    "load_goal": "config.goals",
}
__all__ = sorted(_EXPORTS)


def __getattr__(name: str):
    if name not in _EXPORTS:
        raise AttributeError(f"module 'cableswing' has no attribute {name!r}")
    module = importlib.import_module(f".{_EXPORTS[name]}", __name__)
    value = module if name == "profiles" else getattr(module, name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *__all__})


if TYPE_CHECKING:
    from .analysis.local_sensitivity import Sensitivities
    from .analysis.motion_ocp import OptimizationError
    from .config import profiles
    from .config.cases import list_cases, load, load_case, load_scenario
    from .config.checks import ProfileError, ScenarioError
    from .config.goals import list_goals, load_goal
    from .config.scenario import Scenario, scenario_from_dict
    from .core.compiled import CompileError
    from .core.integration_loop import SlackCableError, SolverError
    from .core.model import CorruptModelError, Model, ModelNotFoundError, load_model
    from .core.modes import ModalResult
    from .core.statics import StaticsError
    from .errors import CableswingError
    from .io.result_folder import ResultFolderError
    from .optimization import Optimization, OptimizationResult
    from .simulation import Result, Simulation, StaticsResult
    from .study import Study, StudyResult
    from .sweeps import AmplitudeStudy, AmplitudeStudyResult, ConvergenceStudy, ConvergenceStudyResult
