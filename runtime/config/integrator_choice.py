"""Which integrator runs a scenario: ``solver.integrator = "auto"`` resolved, in one place.

Every run goes through :func:`choose_integrator` (the pipeline, the sensitivities, the command line's header
line, a result's attributes, a study's record), so what is recorded is what ran. A name given (``"cvodes"``,
``"radau"``) is kept; the DAE path runs IDAS; sensitivities and studies run CVODES (:data:`PURPOSES`).
Otherwise the rule of :func:`choose_integrator`, measured by benchmarks/integrator_choice.py (its table:
benchmarks/integrator_choice.json).

Examples
--------
>>> from cableswing.config.cases import load_case
>>> sc = load_case("paper-swing")
>>> choose_integrator(sc.model, sc.solver).describe()
'radau (auto: undamped, paper basis, fastest cable mode 2.06e+04 rad/s > 3e+03)'
>>> choose_integrator(sc.model, sc.solver, "sensitivities").describe()
'cvodes (auto: sensitivities run through CVODES)'
>>> long_rope = sc.replace(L=300.0, A=7.5e-4, rho=6.0, m_c=3e4)
>>> choose_integrator(long_rope.model, long_rope.solver).describe()
'cvodes (auto: undamped, paper basis, fastest cable mode 385 rad/s)'
>>> solver_path(sc.model, sc.solver)
SolverPath(method='ode', integrator='radau', reduction='none', constraint='linear', sensitivities='none')
>>> damped = long_rope.replace(eta=1e-4)
>>> choose_integrator(damped.model, damped.solver).describe()
'radau (auto: damped, eta = 0.0001 s)'
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .checks import ScenarioError
from .model_section import ModelSection
from .sections import SolverSection
from .solver_paths import SolverPath, check_combination

#: rad/s: undamped, on the paper basis, Radau above it and CVODES below it (:func:`choose_integrator`); the
#: measured cases lie at 385 rad/s (300 m rope, n = 10: CVODES faster) and 2.06e4 rad/s (the paper's rig,
#: n = 10: Radau faster)
STIFF_CABLE_MODE = 3e3
#: what the runs are for: one run; sensitivities (CVODES's forward and adjoint sweeps); a study's many runs,
#: where Radau would compile and link a library for every sample that changes the actuation, and the
#: condensed model's runs share CVODES's integrators (core/condensed_runs.py)
PURPOSES = ("run", "sensitivities", "study")


@dataclass(frozen=True)
class IntegratorChoice:
    """The integrator that runs (``"cvodes"``, ``"radau"`` or ``"idas"``) and why."""

    name: str
    reason: str

    def describe(self) -> str:
        return f"{self.name} ({self.reason})"


def fastest_cable_mode(model: ModelSection) -> float:
    """rad/s: the highest axial frequency a cable of the model carries, over the cables.

    Mode n of a fixed-free rod, (2 n - 1) pi c / (2 L) with c = sqrt(E A / rho): the basis functions are that
    rod's modes (the enriched basis adds the static shape, no higher frequency). The condensed model keeps
    no cable modes: 0.
    """
    if model.reduction == "condensed":
        return 0.0
    E, A, rho, L = (model.per_cable(k) for k in ("E", "A", "rho", "L"))
    return max((2 * model.n - 1) * math.pi / 2 * math.sqrt(e * a / r) / le for e, a, r, le in zip(E, A, rho, L))


def choose_integrator(model: ModelSection, solver: SolverSection, purpose: str = "run") -> IntegratorChoice:
    """The integrator of a run of this model with these solver settings, for ``purpose`` (:data:`PURPOSES`).

    "auto", measured (benchmarks/integrator_choice.json: paper-swing, 5 s, rtol 1e-6; integration wall time,
    the faster first; `.venv/bin/python benchmarks/integrator_choice.py` measures it again):
    Radau for damped cables, where CVODES runs BDF, which the lightly damped oscillating cable modes hold to
    low orders (paper n = 10 0.19 s against 0.94 s, enriched n = 8 0.35 against 1.31, enriched n = 1 0.027
    against 0.19); Radau for the condensed model (undamped 0.013 s against 0.040; damped the two are close,
    0.0089 against CVODES's 0.0074) and for the enriched basis at n = 1 (undamped 0.44 s against 0.63: its
    Newton matrix is 10 x 10); CVODES (Adams) for undamped cables of more modes, unless the basis is the
    paper's and its fastest cable mode is above :data:`STIFF_CABLE_MODE`: without the static shape in the
    basis, the start rings every cable mode, and Adams resolves that ringing for the whole run (paper n = 10
    on the paper's rig: Radau 4.9 s against 21 s; enriched n = 8 there: CVODES 39 s against 48; a 300 m
    rope, paper n = 10: CVODES 0.66 s against 1.1).
    """
    if solver.method == "dae":
        return IntegratorChoice("idas", "solver.method = 'dae'")
    if solver.integrator != "auto":
        return IntegratorChoice(solver.integrator, f"solver.integrator = {solver.integrator!r}")
    if purpose not in PURPOSES:
        raise ScenarioError(f"purpose = {purpose!r}: expected one of {', '.join(PURPOSES)}")
    if purpose == "sensitivities":
        return IntegratorChoice("cvodes", "auto: sensitivities run through CVODES")
    if purpose == "study":
        return IntegratorChoice("cvodes", "auto: a study, whose runs reuse CVODES's integrators")
    if model.reduction == "condensed":
        return IntegratorChoice("radau", "auto: condensed model")
    eta = max(model.per_cable("eta"))
    if eta > 0:
        return IntegratorChoice("radau", f"auto: damped, eta = {eta:g} s")
    if model.basis == "enriched" and model.n == 1:
        return IntegratorChoice("radau", "auto: undamped, enriched basis, n = 1")
    w = fastest_cable_mode(model)
    if model.basis == "paper" and w > STIFF_CABLE_MODE:
        return IntegratorChoice(
            "radau", f"auto: undamped, paper basis, fastest cable mode {w:.3g} rad/s > {STIFF_CABLE_MODE:.0e}"
        )
    return IntegratorChoice("cvodes", f"auto: undamped, {model.basis} basis, fastest cable mode {w:.3g} rad/s")


def solver_path(
    model: ModelSection, solver: SolverSection, purpose: str = "run", sensitivities: str = "none"
) -> SolverPath:
    """The row a run of this model with these solver settings takes, for ``purpose`` (``"run"``,
    ``"sensitivities"``, ``"study"``: :data:`~cableswing.config.integrator_choice.PURPOSES`)."""
    row = {
        "method": solver.method,
        "integrator": solver.integrator,
        "reduction": model.reduction,
        "constraint": model.constraint,
        "sensitivities": sensitivities,
    }
    check_combination(**row)
    row["integrator"] = choose_integrator(model, solver, purpose).name
    check_combination(**row)
    return SolverPath(**row)
