"""Linear against exact constraints over a growing actuator amplitude: where the linearisation stops being good.

Both variants run on the DAE path (the exact one has no ODE reduction; the
same integrator for both keeps the comparison fair), with the measures of
:mod:`cableswing.analysis.sweep_runs`.
"""

from __future__ import annotations

from ..config.checks import check_number
from ..config.scenario import Scenario
from .sweep_runs import (
    check_not_condensed,
    check_sweep_values,
    measures,
    relative_differences,
    require_some_success,
    run_one,
)

#: m: the actuator amplitudes swept when none are given
AMPLITUDES = (0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.8, 1.0)


def check_amplitude_study(sc: Scenario, amplitudes, key: str = "amplitudes") -> list[float]:
    """The amplitudes (m, finite, > 0, none twice), checked with the scenario before any run."""
    amplitudes = check_sweep_values(key, amplitudes, lambda k, v: check_number(k, v, low=0.0, low_open=True))
    check_not_condensed(sc, "the amplitude study compares the linear and the exact constraints")
    sc.replace(amplitude=amplitudes[0])  # refused here, before any run, if no actuator has an amplitude
    return amplitudes


def amplitude_study(sc: Scenario, amplitudes, progress=print, key: str = "amplitudes") -> list[dict]:
    """paper-swing-like runs at each actuator amplitude with the linear and the exact constraints.

    Both variants use the DAE path (the exact one has no ODE reduction; the
    same integrator for both keeps the comparison fair). The amplitudes and
    the scenario are checked before any run (:func:`check_amplitude_study`); a
    study in which every run fails raises :class:`~cableswing.analysis.sweep_runs.SweepError`.
    """
    amplitudes = check_amplitude_study(sc, amplitudes, key)
    rows, all_runs = [], []
    for amp in amplitudes:
        # the study's own path for both variants: a scenario's ODE integrator (cvodes, radau) has no DAE row
        dae = {"solver": "dae", "integrator": "auto"}
        runs = {c: run_one(sc, amplitude=float(amp), constraint=c, **dae) for c in ("linear", "exact")}
        all_runs += runs.values()
        row = {
            "amplitude_m": float(amp),
            "errors": {c: r.error for c, r in runs.items() if r.error},
            "wall_s": {c: r.wall_s for c, r in runs.items()},
        }
        if not row["errors"]:
            row["relative_difference"] = relative_differences(runs["linear"].ds, runs["exact"].ds)
            row["linear"] = measures(runs["linear"].ds)
            row["exact"] = measures(runs["exact"].ds)
        rows.append(row)
        if progress:
            progress(_amplitude_line(row))
    require_some_success(all_runs, "amplitude study")
    return rows


def _amplitude_line(row: dict) -> str:
    if row["errors"]:
        return f"amplitude {row['amplitude_m']:5.2f} m: " + "; ".join(f"{c}: {e}" for c, e in row["errors"].items())
    d = row["relative_difference"]
    return (
        f"amplitude {row['amplitude_m']:5.2f} m: linear vs exact, tension range {d['tension_range']:.2e}, "
        f"max {d['tension_max']:.2e}, min {d['tension_min']:.2e}, peak roll {d['peak_roll']:.2e}, "
        f"pointwise tension {d['tension_pointwise']:.2e}"
    )


def first_departures(rows: list[dict], limit: float = 0.01) -> dict[str, float | None]:
    """Each measure's :func:`first_departure` (the measures of the first row that ran)."""
    measures = rows[0].get("relative_difference", {}) if rows else {}
    return {k: first_departure(rows, k, limit) for k in measures}


def first_departure(rows: list[dict], measure: str, limit: float = 0.01) -> float | None:
    """Smallest amplitude at which ``measure`` differs by more than ``limit`` (None: nowhere in the sweep)."""
    for row in rows:
        if "relative_difference" in row and row["relative_difference"][measure] > limit:
            return row["amplitude_m"]
    return None
