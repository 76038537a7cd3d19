"""The one table of solver paths: the scenario, the sensitivities and the core's dispatch all go through it."""

from __future__ import annotations

import itertools

import pytest

import cableswing as cs
from cableswing.analysis.local_sensitivity import SensitivityError
from cableswing.config.solver_paths import KEYS, SOLVER_PATHS, check_combination
from cableswing.core.resolve import INTEGRATIONS, integrator_function, resolve

VALUES = {
    "method": ("ode", "dae"),
    "integrator": ("cvodes", "radau", "idas"),
    "reduction": ("none", "condensed"),
    "constraint": ("linear", "exact"),
    "sensitivities": ("none", "forward", "adjoint"),
}


@pytest.mark.parametrize("row", list(itertools.product(*VALUES.values())))
def test_a_combination_is_allowed_exactly_when_it_is_a_row(row):
    given = dict(zip(VALUES, row))
    if row in SOLVER_PATHS:
        check_combination(**given)
        return
    with pytest.raises(cs.ScenarioError) as err:
        check_combination(**given)
    pair, _, rest = str(err.value).partition(" is not a solver path")
    first, _, second = pair.partition(" with ")
    settings = {f"{KEYS[k]} = {v!r}": (k, v) for k, v in given.items()}
    # the refusal names two of the given settings that no row has together, and lists the rows of the first
    assert first in settings and second in settings, str(err.value)
    (a, va), (b, vb) = settings[first], settings[second]
    assert not any(getattr(r, a) == va and getattr(r, b) == vb for r in SOLVER_PATHS)
    rows = [r for r in SOLVER_PATHS if getattr(r, a) == va and (a == "sensitivities" or r.sensitivities == "none")]
    assert rest.partition(f"; the allowed ones for {first} are: ")[2].count(";") == len(rows) - 1


@pytest.mark.parametrize(
    "settings",
    [
        dict(method=m, integrator=i, reduction=r, constraint=c)
        for m, i, r, c in itertools.product(("ode", "dae"), ("auto", "cvodes", "radau"), *list(VALUES.values())[2:4])
    ],
)
def test_a_scenario_is_refused_exactly_where_the_table_has_no_path(settings):
    """Every scenario the table admits loads and resolves onto one of its rows; every other one is refused."""
    admitted = any(
        all(getattr(r, k) == v for k, v in settings.items() if not (k == "integrator" and v == "auto"))
        for r in SOLVER_PATHS
    )
    changes = {
        "solver": settings["method"],
        "integrator": settings["integrator"],
        "reduction": settings["reduction"],
        "constraint": settings["constraint"],
        "basis": "enriched",
        "n": 1,
        "t_end": 0.1,
    }
    if not admitted:
        with pytest.raises(cs.ScenarioError, match="is not a solver path"):
            cs.load_case("paper-swing").replace(**changes)
        return
    pb = resolve(cs.load_case("paper-swing").replace(**changes))
    assert pb.path in SOLVER_PATHS
    assert integrator_function(pb.path) is INTEGRATIONS[settings["method"], settings["reduction"]]


def test_sensitivities_refuse_through_the_table():
    sc = cs.load_case("paper-swing").replace(n=1, t_end=0.2)
    with pytest.raises(SensitivityError, match=r"^sensitivities = 'adjoint' with solver.method = 'dae' is not"):
        cs.Simulation(sc.replace(solver="dae")).sensitivities(["E"], ["peak_tension"], mode="adjoint")
