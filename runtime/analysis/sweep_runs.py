"""What the sweeps share: one recorded run, the measures they compare, and their JSON.

Both run one scenario many times with changes of :meth:`Scenario.replace`. A run that
fails (slack cable, sheave leaving the cable, solver failure) is recorded
with its reason and the sweep goes on.

Measures compared between runs (cable tensions at the joints, roll angle):

- ``tension_range``: max - min of cable 1's tension, the quantity the paper
  plots and a designer sizes for;
- ``tension_max``, ``tension_min``: its extremes;
- ``peak_roll``: max |alpha|;
- ``tension_pointwise``: max_t |T_a - T_b| / max_t T_b, which also counts any
  phase drift of the undamped oscillation, so it is the strictest.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field

import numpy as np

from ..config.checks import ScenarioError
from ..config.scenario import Scenario
from ..core.integration_loop import SlackCableError, SolverError
from ..core.pipeline import simulate
from ..errors import CableswingError

MEASURES = ("tension_range", "tension_max", "tension_min", "peak_roll")


class SweepError(CableswingError, RuntimeError):
    """Every run of a sweep failed: there is nothing to compare, and nothing is written."""


def check_sweep_values(key: str, values, check) -> list:
    """The sweep's values, each through ``check(key[k], value)``, refused when there are none or one repeats."""
    values = list(values) if isinstance(values, (list, tuple, np.ndarray)) else values
    if not isinstance(values, list) or not values:
        raise ScenarioError(f"{key} = {values!r}: give at least one value to sweep over")
    clean = [check(f"{key}[{k}]", v) for k, v in enumerate(values)]
    twice = sorted({v for v in clean if clean.count(v) > 1})
    if twice:
        raise ScenarioError(f"{key} = {values!r}: {twice[0]!r} is given twice; give each value once")
    return clean


def check_not_condensed(sc: Scenario, what: str) -> None:
    """Sweeps of the cable modes or of the constraints need the full model."""
    if sc.model.reduction == "condensed":
        raise ScenarioError(
            f"model.reduction = 'condensed': {what}, which the condensed model leaves out; "
            "run it on the full model (--set reduction=none)"
        )


def require_some_success(runs: list[Run], what: str) -> None:
    """Refuse a sweep in which every run failed, naming the first failure."""
    if runs and all(r.error for r in runs):
        raise SweepError(f"every run of the {what} failed ({len(runs)} runs); the first: {runs[0].error}")


@dataclass
class Run:
    """One run of a sweep: its changes to the scenario, and the result Dataset or the reason it failed."""

    changes: dict
    ds: object = None
    error: str | None = None
    wall_s: float = 0.0
    extra: dict = field(default_factory=dict)


def run_one(sc: Scenario, **changes) -> Run:
    """Simulate ``sc.replace(**changes)`` (resolved as every run is: shapers tuned to this run's own model);
    a failure is recorded, not raised."""
    try:
        ds = simulate(sc.replace(**changes))
    except (SlackCableError, SolverError, ValueError) as exc:
        return Run(changes, error=f"{type(exc).__name__}: {exc}")
    return Run(changes, ds, wall_s=float(ds.attrs["solve_wall_s"]))


def measures(ds, cable: int = 1) -> dict[str, float]:
    """The compared scalars of one result (see the module docstring)."""
    t = ds.tension.sel(cable=cable).values
    return {
        "tension_range": float(t.max() - t.min()),
        "tension_max": float(t.max()),
        "tension_min": float(t.min()),
        "peak_roll": float(np.abs(ds.alpha.values).max()),
    }


def relative_differences(ds, ref, cable: int = 1) -> dict[str, float]:
    """|measure(ds) - measure(ref)| / |measure(ref)| for every measure, and the pointwise tension difference."""
    a, b = measures(ds, cable), measures(ref, cable)
    out = {k: abs(a[k] - b[k]) / abs(b[k]) for k in MEASURES}
    ta, tb = ds.tension.sel(cable=cable).values, ref.tension.sel(cable=cable).values
    out["tension_pointwise"] = float(np.abs(ta - tb).max() / np.abs(tb).max())
    return out


def to_json(obj) -> str:
    """JSON of a study result without the Datasets."""

    def clean(x):
        if isinstance(x, dict):
            return {str(k): clean(v) for k, v in x.items() if k != "runs"}
        if isinstance(x, list):
            return [clean(v) for v in x]
        if isinstance(x, float) and not np.isfinite(x):
            return None
        return x

    return json.dumps(clean(obj), indent=1)
