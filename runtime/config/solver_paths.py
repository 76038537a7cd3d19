"""The solver paths: every allowed combination of method, integrator, reduction, constraint and sensitivities.

One table (:data:`SOLVER_PATHS`) says which combinations run; every refusal
of a combination comes from it (:func:`check_combination`), naming the
combination and listing the allowed ones, and :func:`solver_path` picks the
row a scenario runs on
(:func:`~cableswing.config.integrator_choice.solver_path`, "auto" resolved
by :func:`~cableswing.config.integrator_choice.choose_integrator`). The core
dispatches on the row (:func:`cableswing.core.resolve.integrator_function`),
so that the command line and Python go through the same table.

Examples
--------
>>> try:
...     check_combination(reduction="condensed", method="dae")
... except ScenarioError as exc:
...     print(str(exc).split(" (")[0])
model.reduction = 'condensed' with solver.method = 'dae' is not a solver path
"""

from __future__ import annotations

from typing import NamedTuple

from .checks import ScenarioError


class SolverPath(NamedTuple):
    """One row of :data:`SOLVER_PATHS`: what integrates, on which equations, with which derivatives."""

    method: str  # "ode": the reduced ODE; "dae": the index-1 DAE
    integrator: str  # "cvodes" | "radau" | "idas"
    reduction: str  # "none" | "condensed" (core/condensed.py)
    constraint: str  # "linear" | "exact"
    sensitivities: str  # "none" | "forward" | "adjoint" (analysis/local_sensitivity.py)


#: the solver paths, each line with the sensitivities it has; the ODE lines first, so that an unset
#: solver.method takes "ode" where it can
TABLE = (
    # method, integrator, reduction, constraint, sensitivities
    ("ode", "cvodes", "none", "linear", ("none", "forward", "adjoint")),
    ("ode", "radau", "none", "linear", ("none",)),
    ("ode", "cvodes", "condensed", "linear", ("none", "forward", "adjoint")),
    ("ode", "radau", "condensed", "linear", ("none",)),
    ("dae", "idas", "none", "linear", ("none",)),
    ("dae", "idas", "none", "exact", ("none",)),
)
#: every solver path there is, one per sensitivities value: the rows every check and the dispatch look up
SOLVER_PATHS = tuple(SolverPath(*row[:4], mode) for row in TABLE for mode in row[4])
#: each column's key, as a scenario (or the sensitivities' ``mode``) names it
KEYS = {
    "method": "solver.method",
    "integrator": "solver.integrator",
    "reduction": "model.reduction",
    "constraint": "model.constraint",
    "sensitivities": "sensitivities",
}
#: the order in which a refused pair is named: the most specific setting first
ORDER = ("reduction", "constraint", "sensitivities", "integrator", "method")
#: why a pair of settings has no path, where the table alone does not say
WHY = {
    frozenset({("method", "ode"), ("constraint", "exact")}): "the exact constraint has no ODE reduction: "
    "docs/model.md section 6",
    frozenset({("reduction", "condensed"), ("constraint", "exact")}): "only a constant constraint Jacobian "
    "gives an affine static response of the cables",
    frozenset({("reduction", "condensed"), ("method", "dae")}): "the condensed model keeps no constraint for a "
    "DAE to hold",
    frozenset({("integrator", "radau"), ("method", "dae")}): "Radau integrates the reduced ODE only; the DAE "
    "path, kept to cross-check it, runs IDAS",
    frozenset({("integrator", "cvodes"), ("method", "dae")}): "the DAE path runs IDAS",
}
for _mode in ("forward", "adjoint"):
    WHY[frozenset({("sensitivities", _mode), ("method", "dae")})] = (
        "sensitivities are computed through the reduced ODE (CVODES) only; both paths integrate the same equations"
    )
    WHY[frozenset({("sensitivities", _mode), ("constraint", "exact")})] = (
        "sensitivities are computed through the reduced ODE, which needs the linear constraint"
    )
    WHY[frozenset({("sensitivities", _mode), ("integrator", "radau")})] = (
        "sensitivities run through CVODES's forward and adjoint sweeps"
    )


def _matches(row: SolverPath, given: dict) -> bool:
    return all(getattr(row, k) == v for k, v in given.items())


def _setting(column: str, value: str) -> str:
    return f"{KEYS[column]} = {value!r}"


def check_combination(**given: str) -> None:
    """ScenarioError unless some row of :data:`SOLVER_PATHS` has these values (columns as keywords, None or
    ``integrator="auto"``: any); the error names a refused pair and lists the rows allowed for its first value."""
    given = {k: v for k, v in given.items() if v is not None and not (k == "integrator" and v == "auto")}
    unknown = set(given) - set(KEYS)
    if unknown:
        raise ValueError(f"solver path columns are {', '.join(KEYS)}, not {', '.join(sorted(unknown))}")
    if any(_matches(row, given) for row in SOLVER_PATHS):
        return
    cols = [k for k in ORDER if k in given]
    pairs = [(a, b) for i, a in enumerate(cols) for b in cols[i + 1 :]]
    first, second = next(
        ((a, b) for a, b in pairs if not any(_matches(r, {a: given[a], b: given[b]}) for r in SOLVER_PATHS)),
        (cols[0], cols[-1]),
    )
    why = WHY.get(frozenset({(first, given[first]), (second, given[second])}))
    head = f"{_setting(first, given[first])} with {_setting(second, given[second])} is not a solver path"
    raise ScenarioError(
        head + (f" ({why})" if why else "") + f"; the allowed ones for {_setting(first, given[first])} are: "
        f"{allowed(**{first: given[first]})}"
    )


def allowed(**given: str) -> str:
    """The rows with these values, as text: each row's other settings (sensitivities only where they differ)."""
    rows = [r for r in SOLVER_PATHS if _matches(r, given)]
    if not rows:
        return "none"
    shown = [k for k in KEYS if k not in given and (k != "sensitivities" or "sensitivities" in given)]
    if "sensitivities" not in given:
        rows = [r for r in rows if r.sensitivities == "none"]
    return "; ".join(", ".join(_setting(k, getattr(r, k)) for k in shown) for r in rows)


def default_method(constraint: str, reduction: str, integrator: str) -> str:
    """The method of a scenario that sets none: that of the first row that admits the rest (ODE where it can)."""
    given = {"constraint": constraint, "reduction": reduction, "integrator": integrator}
    check_combination(**given)
    given = {k: v for k, v in given.items() if not (k == "integrator" and v == "auto")}
    return next(r.method for r in SOLVER_PATHS if _matches(r, given))
