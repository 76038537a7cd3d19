"""The ``[solver]`` and ``[output]`` sections: integrator settings and where results go, with their defaults.

:class:`SolverSection` is also what the integrators take: the settings a
scenario file can hold are exactly the ones that reach CVODES and IDAS.

Examples
--------
>>> try:
...     resolve_solver({"rtoll": 1e-8}, t_end=20.0, constraint="linear")
... except ScenarioError as exc:
...     print(str(exc).split(";")[0])
unknown key 'solver.rtoll'
>>> resolve_solver({"rtol": 1e-8}, t_end=20.0, constraint="linear").rtol
1e-08
"""

from __future__ import annotations

import math
import sys
from collections.abc import Mapping
from dataclasses import dataclass

from .checks import (
    ScenarioError,
    check_boolean,
    check_choice,
    check_integer,
    check_keys,
    check_number,
    check_string,
    check_table,
)
from .model_section import section_defaults
from .solver_paths import check_combination, default_method

METHODS = ("ode", "dae")
#: the start: static equilibrium at l(0) with consistent velocities of least energy ("impulsive") or with the
#: platform moving with the actuators ("translate"); or the steady periodic swing of the actuation's first
#: solver.start_period seconds ("periodic")
STARTS = ("impulsive", "translate", "periodic")
ON_SLACK = ("error", "record")
SCHEMES = ("auto", "bdf", "adams", "adams-newton")
#: "auto": the faster one for the scenario (config/integrator_choice.py); CVODES for sensitivities
INTEGRATORS = ("auto", "cvodes", "radau")
#: the default output.warn_error_N as a share of the largest static joint tension
WARN_ERROR_SHARE = 1e-3


@dataclass(frozen=True)
class SolverSection:
    """How to integrate: path, tolerances, output step, start, and what to do when a cable goes slack."""

    method: str = "ode"  # "ode": CVODES on the reduced ODE; "dae": IDAS on the index-1 DAE
    rtol: float = 1e-6
    atol: float = 1e-9
    dt: float = 0.01  # s, output step
    start: str = "impulsive"  # "impulsive" | "translate" | "periodic" (docs/model.md section 7)
    start_period: float = 0.0  # s, start = "periodic": the period of the steady swing the run starts on
    on_slack: str = "error"  # "error" | "record"
    max_steps: int = 100000  # per output interval
    max_step: float = 0.0  # s, largest step the integrator may take; 0: no limit
    scheme: str = "auto"  # CVODES: "bdf" | "adams" | "adams-newton" | "auto" (adams when eta = 0, else bdf)
    integrator: str = "auto"  # ODE path: "auto" | "cvodes" | "radau" (Radau IIA, order 5, compiled C: core/radau.py)
    compiled: bool = True  # evaluate the reduced ODE from compiled C
    baumgarte_w: float = 20.0  # 1/s, DAE: natural frequency of Baumgarte's constraint stabilisation
    baumgarte_zeta: float = 1.0  # DAE: its damping ratio
    #: output samples t_end / dt + 1 at most: the result holds some 30 numbers per cable and sample, so a million
    #: samples of the paper's rig (n = 10) take about 1.3 GB in memory, before the NetCDF file is written
    max_samples: int = 1_000_000


@dataclass(frozen=True)
class OutputSection:
    """Where results go (``dir``; default results/<name>), whether plots are made, and the tension error [N]
    above which a result warns (``warn_error_N``)."""

    dir: str | None = None
    plots: bool = True
    #: N; None: WARN_ERROR_SHARE of the largest static joint tension (30 N on paper-swing, whose condensed model
    #: is measured 2 to 7 N off the full model; 100 N on a 40 t shaft stage, whose condensed model is 160 to 180 N off)
    warn_error_N: float | None = None

    def warn_threshold(self, static_tension_N) -> float:
        """``warn_error_N``, or its default for these static joint tensions [N]."""
        if self.warn_error_N is not None:
            return self.warn_error_N
        return WARN_ERROR_SHARE * float(max(abs(t) for t in static_tension_N))


def _output_step(dt, t_end: float) -> float:
    dt = check_number("solver.dt", dt, low=0.0, low_open=True)
    if dt > t_end:
        raise ScenarioError(
            f"solver.dt = {dt!r}: the output step must not exceed t_end = {t_end!r} s; shorten solver.dt or "
            "lengthen t_end"
        )
    return dt


def resolve_solver(raw: Mapping, t_end: float, constraint: str, reduction: str = "none") -> SolverSection:
    """The ``[solver]`` table, checked against ``t_end`` and the model's constraint and reduction, defaults filled
    in; an unset ``method`` is the first the solver paths admit (config/solver_paths.py: "ode" where it runs)."""
    defaults = section_defaults(SolverSection)
    check_keys("solver", check_table("solver", raw), defaults)
    cfg = {**defaults, **raw}
    if "method" not in raw:
        integrator = check_choice("solver.integrator", cfg["integrator"], INTEGRATORS)
        cfg["method"] = default_method(constraint, reduction, integrator)
    out = SolverSection(
        method=check_choice("solver.method", cfg["method"], METHODS),
        # below 10 machine epsilons no integrator can meet it (RADAU5 refuses rtol <= 10 uround)
        rtol=check_number("solver.rtol", cfg["rtol"], low=10 * sys.float_info.epsilon, high=1.0, high_open=True),
        atol=check_number("solver.atol", cfg["atol"], low=0.0, low_open=True),
        dt=_output_step(cfg["dt"], t_end),
        start=check_choice("solver.start", cfg["start"], STARTS),
        start_period=_start_period(cfg["start"], cfg["start_period"], t_end),
        on_slack=check_choice("solver.on_slack", cfg["on_slack"], ON_SLACK),
        max_steps=check_integer("solver.max_steps", cfg["max_steps"]),
        max_step=check_number("solver.max_step", cfg["max_step"], low=0.0),
        scheme=check_choice("solver.scheme", cfg["scheme"], SCHEMES),
        integrator=check_choice("solver.integrator", cfg["integrator"], INTEGRATORS),
        compiled=check_boolean("solver.compiled", cfg["compiled"]),
        baumgarte_w=check_number("solver.baumgarte_w", cfg["baumgarte_w"], low=0.0, low_open=True),
        baumgarte_zeta=check_number("solver.baumgarte_zeta", cfg["baumgarte_zeta"], low=0.0, low_open=True),
        max_samples=check_integer("solver.max_samples", cfg["max_samples"]),
    )
    _check_samples(out, t_end)
    check_combination(method=out.method, integrator=out.integrator, reduction=reduction, constraint=constraint)
    return out


def _start_period(start: str, period, t_end: float) -> float:
    """solver.start_period: in (0, t_end] with start = "periodic", and given only with it."""
    period = check_number("solver.start_period", period, low=0.0)
    if start != "periodic" and period != 0:
        raise ScenarioError(
            f"solver.start_period = {period!r} s with solver.start = {start!r}: a start period is for the periodic "
            "start only; set solver.start = 'periodic', or leave solver.start_period out"
        )
    if start == "periodic" and not 0 < period <= t_end:
        raise ScenarioError(
            f"solver.start_period = {period!r} s with solver.start = 'periodic': allowed: the period of the swing "
            f"the run starts on, 0 < start_period <= t_end = {t_end:g} s"
        )
    return period


def _check_samples(solver: SolverSection, t_end: float) -> None:
    samples = math.floor(t_end / solver.dt + 1e-9) + 2  # the last one at t_end
    if samples > solver.max_samples:
        raise ScenarioError(
            f"t_end = {t_end:g} s with solver.dt = {solver.dt:g} s gives {samples:.3g} output samples, more than "
            f"solver.max_samples = {solver.max_samples} (about {samples * 1.3e-3:.3g} MB of results for the paper's "
            "rig): raise solver.dt, shorten t_end, or raise solver.max_samples if the memory is there"
        )


def resolve_output(raw: Mapping, name: str) -> OutputSection:
    """The ``[output]`` table; ``dir`` defaults to results/<name>."""
    defaults = section_defaults(OutputSection)
    check_keys("output", check_table("output", raw), defaults)
    cfg = {**defaults, **raw}
    directory = f"results/{name}" if cfg["dir"] is None else check_string("output.dir", cfg["dir"])
    if not directory.strip():
        raise ScenarioError("output.dir = '': expected a directory path")
    warn = cfg["warn_error_N"]
    warn = None if warn is None else check_number("output.warn_error_N", warn, low=0.0, low_open=True)
    return OutputSection(dir=directory, plots=check_boolean("output.plots", cfg["plots"]), warn_error_N=warn)
