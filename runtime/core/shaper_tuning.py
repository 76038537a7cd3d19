"""Input shapers tuned to a scenario's own modes: ``frequencies = "modes"`` filled in from the modal analysis.

The config layer cannot run a modal analysis, so a shaped profile may say
``frequencies = "modes"`` and name the modes by label (``mode_labels``,
default tilt about x and bounce); :func:`tune_to_modes` replaces that by the
lowest frequencies with those labels, from the undamped modes about the
static state at the actuators' start positions (what
:meth:`cableswing.Simulation.modes` computes), and returns the scenario with
numbers in it, which then replays without this step.

Examples
--------
>>> import cableswing as cs
>>> sc = cs.load_case("paper-swing").replace(n=2, **{"actuators.A": {
...     "cables": [1, 2], "kind": "shaped", "frequencies": "modes", "base": {"kind": "paper"}}})
>>> tuned = tune_to_modes(sc, cs.load_model(**sc.model_spec()))
>>> [round(f, 2) for f in tuned.actuators["A"]["frequencies"]]
[2.34, 5.59]
"""

from __future__ import annotations

import numpy as np

from ..config.checks import ScenarioError
from ..config.profiles import FROM_MODES
from ..config.scenario import Scenario
from .model import Model
from .modes import ModalResult, modal_analysis


def untuned_actuators(scenario: Scenario) -> list[str]:
    """Names of the actuators whose shaped profile asks for the model's mode frequencies."""
    return [
        name
        for name, cfg in scenario.actuators.items()
        if cfg.get("kind") == "shaped" and cfg.get("frequencies") == FROM_MODES
    ]


def tune_to_modes(scenario: Scenario, model: Model, modal: ModalResult | None = None) -> Scenario:
    """``scenario`` with every ``frequencies = "modes"`` replaced by the labelled modes' frequencies (Hz).

    ``modal`` (the modes of ``scenario`` on ``model``) is computed if not given.
    """
    names = untuned_actuators(scenario)
    if not names:
        return scenario
    modal = modal or scenario_modes(scenario, model)
    changes = {}
    for name in names:
        labels = scenario.actuators[name]["mode_labels"]
        changes[f"actuators.{name}.frequencies"] = [_lowest(modal, label, name) for label in labels]
    return scenario.replace(**changes)


def scenario_modes(scenario: Scenario, model: Model) -> ModalResult:
    """The modes about the statics at the start positions; a shaped profile starts where its base does."""
    held = scenario.replace(
        **{
            f"actuators.{name}": {"cables": scenario.actuators[name]["cables"], **scenario.actuators[name]["base"]}
            for name in untuned_actuators(scenario)
        }
    )
    l0 = held.actuation().evaluate([0.0])[0][0]
    return modal_analysis(model, scenario.parameter_values(model.parameters), np.asarray(l0))


def _lowest(modal: ModalResult, label: str, actuator: str) -> float:
    try:
        return modal.lowest(label)
    except KeyError:
        raise ScenarioError(
            f"actuators.{actuator}.mode_labels: no mode of this model is labelled {label!r}; "
            f"its labels are {', '.join(sorted(set(modal.labels)))}"
        ) from None
