"""The scenario: everything one run needs, as typed, validated sections.

A scenario holds the model structure and parameters (:class:`ModelSection`),
which actuator drives which cable and how (``actuators``), the integrator
settings (:class:`SolverSection`), where results go (:class:`OutputSection`)
and the end time ``t_end``. Every key has a default, the paper's swing case
(docs/model.md section 8), so an empty table is that case.

Validation is strict: an unknown key, a wrong type or an impossible value
raises :class:`ScenarioError` naming the full key (``model.rho``), the value
and what is allowed. A scenario is never changed in place:
:meth:`Scenario.replace` and :meth:`Scenario.with_actuator` return a new one,
validated as a whole.

Examples
--------
>>> from cableswing.config.cases import load_case
>>> sc = load_case("paper-swing").replace(n=4, amplitude=0.3)
>>> sc.model.n, sc.actuators["A"]["amplitude"]
(4, 0.3)
>>> sc.replace(eta=-1.0)
Traceback (most recent call last):
...
cableswing.config.checks.ScenarioError: model.eta = -1.0: must be >= 0
"""

from __future__ import annotations

import copy
import dataclasses
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import tomli_w

from ..generated import model_name
from .actuation import Actuation, actuation_from_config, paper_actuation
from .checks import ScenarioError, check_keys, check_number, check_string, check_table
from .input_shapers import check_duration
from .integrator_choice import choose_integrator
from .model_section import ModelSection, resolve_model
from .parameters import parameter_vector
from .profiles import FROM_MODES, Profile
from .read_only import freeze
from .scenario_keys import TOP_KEYS, set_key
from .sections import OutputSection, SolverSection, resolve_output, resolve_solver

T_END = 20.0
#: a scenario's name names its results folder: a plain name, never a path
_PLAIN_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9._-]*")


@dataclass(frozen=True)
class Scenario:
    """A fully resolved, validated scenario.

    Build one with :func:`cableswing.load_case`, :func:`cableswing.load_scenario`
    or :func:`scenario_from_dict`; change it with :meth:`replace` and
    :meth:`with_actuator`. ``actuators`` is the explicit table
    ``{NAME: {cables, kind, ...}}`` (plain data, read-only: a change in place
    raises TypeError); :meth:`actuation` gives the typed actuator map.

    Examples
    --------
    >>> sc = scenario_from_dict({"t_end": 5.0}, name="demo")
    >>> sc.output.dir, sc.model.sheaves, sc.model.m
    ('results/demo', (3, 3, 3, 3), 4)
    """

    name: str
    t_end: float
    model: ModelSection
    actuators: dict
    solver: SolverSection
    output: OutputSection
    description: str = ""
    base_dir: Path | None = field(default=None, compare=False, repr=False)
    raw: dict = field(default_factory=dict, compare=False, repr=False)

    def model_spec(self) -> dict:
        """The structural choices the generated model is keyed by."""
        return self.model.spec()

    def model_description(self, purpose: str = "run") -> dict:
        """Which model and solver settings this scenario runs for ``purpose`` ("run", "sensitivities", "study":
        which integrator "auto" picks, :func:`choose_integrator`): what studies and sensitivities print and record.

        >>> from cableswing.config.cases import load_case
        >>> d = load_case("paper-swing").model_description()
        >>> d["model"], d["reduction"], d["integrator"], d["rtol"]
        ('m4s3-paper-n10-linear', 'none', 'radau', 1e-06)
        """
        m, s = self.model, self.solver
        choice = choose_integrator(m, s, purpose)
        return {
            "model": model_name(**self.model_spec()),
            "basis": m.basis,
            "n": m.n,
            "constraint": m.constraint,
            "reduction": m.reduction,
            "method": s.method,
            "integrator": choice.name,
            "integrator_choice": choice.reason,
            "rtol": s.rtol,
            "atol": s.atol,
        }

    def parameter_values(self, entries: Sequence[Mapping]) -> np.ndarray:
        """The model's parameter vector for the manifest ``entries`` of its parameters (``Model.parameters``)."""
        return parameter_vector(self.model, entries)

    def actuation(self) -> Actuation:
        """The :class:`~cableswing.config.actuation.Actuation` of this scenario's actuators."""
        return actuation_from_config(self.actuators, self.model.m, self.base_dir)

    def replace(self, **changes: Any) -> Scenario:
        """A new scenario with ``changes`` applied, validated as a whole.

        Keys are those of ``--set``: any model or solver key (``n=10``,
        ``eta=1e-4``, ``rtol=1e-8``), ``solver`` (the method), ``t_end``,
        ``name``, a numeric profile key (``amplitude``: on every actuator
        that has it) or, through ``**{...}``, a dotted key
        (``**{"actuators.A.kind": "sine", "output.dir": "results/x"}``).

        Examples
        --------
        >>> from cableswing.config.cases import load_case
        >>> sc = load_case("paper-swing").replace(solver="dae", L=[7.0, 7.1, 7.2, 7.3], t_end=5)
        >>> sc.solver.method, sc.model.per_cable("L")[3], sc.t_end
        ('dae', 7.3, 5.0)
        """
        raw = copy.deepcopy(self.raw)
        for key, value in changes.items():
            set_key(raw, self.actuators, key.strip(), value)
        return scenario_from_dict(raw, name=self.name, base_dir=self.base_dir)

    def with_actuator(self, name: str, profile: Profile, cables: Sequence[int] | None = None) -> Scenario:
        """A new scenario in which actuator ``name`` runs ``profile`` (on ``cables``, default: the ones it drives).

        Examples
        --------
        >>> from cableswing.config.cases import load_case
        >>> from cableswing.config.profiles import Sine
        >>> sc = load_case("paper-swing").with_actuator("A", Sine(amplitude=0.05, frequency=0.5))
        >>> sc.actuators["A"]
        {'cables': [1, 2], 'kind': 'sine', 'amplitude': 0.05, 'frequency': 0.5, 'phase': 0.0, 'offset': 0.0}
        """
        if cables is None and name not in self.actuators:
            raise ScenarioError(f"actuator {name!r} is new: give its cables (actuators: {', '.join(self.actuators)})")
        raw = copy.deepcopy(self.raw)
        table = copy.deepcopy(self.actuators)
        table[name] = {"cables": list(cables if cables is not None else table[name]["cables"]), **profile.config()}
        raw["actuators"] = table
        return scenario_from_dict(raw, name=self.name, base_dir=self.base_dir)

    def to_dict(self) -> dict:
        """The full resolved scenario as plain data (JSON- and TOML-able); loading it gives this scenario."""
        return {
            "name": self.name,
            "description": self.description,
            "t_end": self.t_end,
            # an unset optional key (breaking_load, warn_error_N = None) is left out: TOML has no null
            "model": {k: v for k, v in dataclasses.asdict(self.model).items() if v is not None},
            "actuators": copy.deepcopy(self.actuators),
            "solver": dataclasses.asdict(self.solver),
            "output": {k: v for k, v in dataclasses.asdict(self.output).items() if v is not None},
        }

    def to_toml(self) -> str:
        """:meth:`to_dict` as a TOML document.

        Examples
        --------
        >>> import tomllib
        >>> from cableswing.config.cases import load_case
        >>> tomllib.loads(load_case("paper-fig9").to_toml())["actuators"]["1"]["kind"]
        'sine'
        """
        return tomli_w.dumps(self.to_dict())


def scenario_from_dict(raw: Mapping, *, name: str | None = None, base_dir: Path | None = None) -> Scenario:
    """Validate a scenario table and fill in the defaults.

    Parameters
    ----------
    raw : mapping
        Scenario content as parsed from TOML.
    name : str, optional
        Name to use when ``raw`` has no ``name`` (e.g. the file stem).
    base_dir : Path, optional
        Directory relative ``table`` profile files are resolved against.

    Examples
    --------
    >>> scenario_from_dict({"model": {"n": 4}}).model.n
    4
    """
    raw = copy.deepcopy(dict(check_table("scenario", raw)))
    check_keys("", raw, TOP_KEYS)
    name = _check_name(raw.get("name", name or "scenario"))
    t_end = check_number("t_end", raw.get("t_end", T_END), low=0.0, low_open=True)
    model = resolve_model(raw.get("model", {}))
    actuators = freeze(_resolve_actuators(raw.get("actuators"), model.m, base_dir))
    _check_shapers(actuators, t_end)
    solver = resolve_solver(raw.get("solver", {}), t_end, model.constraint, model.reduction)
    sc = Scenario(
        name=name,
        t_end=t_end,
        model=model,
        actuators=actuators,
        solver=solver,
        output=resolve_output(raw.get("output", {}), name),
        description=check_string("description", raw.get("description", "")),
        base_dir=base_dir,
        raw=freeze(raw),
    )
    if solver.start == "periodic":
        _check_periodic_start(sc)
    return sc


def _check_periodic_start(sc: Scenario) -> None:
    """A periodic start needs the linear constraint (its swing is found on the condensed model) and an
    actuation that is one period over [0, solver.start_period]: back at its (l, v, a) of t = 0."""
    period = sc.solver.start_period
    if sc.model.constraint != "linear":
        raise ScenarioError(
            f"solver.start = 'periodic' with model.constraint = {sc.model.constraint!r}: the steady swing is "
            "found on the condensed model, which needs the linear constraint; set model.constraint = 'linear'"
        )
    if any(cfg.get("frequencies") == FROM_MODES for cfg in sc.actuators.values()):
        return  # shaped to the modes: checked once tuned, as the shaper's duration is
    act = sc.actuation().function()
    x0, x1 = (np.concatenate([np.asarray(x, float).ravel() for x in act(t)]) for t in (0.0, period))
    m = sc.model.m
    scale = max(np.abs(x0[:m]).max(), np.abs(x0[m : 2 * m]).max() * period, np.abs(x0[2 * m :]).max() * period**2)
    tol = 1e-9 * max(scale, 1e-12) / np.repeat([1.0, period, period**2], m)
    bad = np.flatnonzero(np.abs(x1 - x0) > tol)
    if bad.size:
        k, c = divmod(int(bad[0]), m)
        what = ("l", "v", "a")[k]
        raise ScenarioError(
            f"solver.start_period = {period:g} s: the actuation is not periodic over it: cable {c + 1}'s {what} is "
            f"{x0[bad[0]]:.6g} at t = 0 and {x1[bad[0]]:.6g} at t = {period:g} s; allowed: the period of the "
            "motion the run starts swinging under (e.g. 1 / frequency of a sine)"
        )


def _check_name(name: Any) -> str:
    name = check_string("name", name)
    if not _PLAIN_NAME.fullmatch(name):
        raise ScenarioError(
            f"name = {name!r}: expected a plain name (letters, digits, '.', '_', '-', not "
            "starting with '.' or '-'); it names the results folder, so it may not be a path"
        )
    return name


def _resolve_actuators(raw, m: int, base_dir: Path | None) -> dict:
    if raw is None and m % 2:
        raise ScenarioError(
            f"no [actuators] given, and the default (the paper's pairs: A on cables 1, 2 runs the "
            f"paper profile, the other pairs hold) needs an even model.cables, got {m}; "
            "list the actuators in [actuators]"
        )
    if raw is None:
        return paper_actuation(m).config()
    return actuation_from_config(raw, m, base_dir).config()


def _check_shapers(actuators: dict, t_end: float) -> None:
    """Every shaped actuator's shaper ends before t_end (frequencies = "modes" is checked once filled in)."""
    for name, cfg in actuators.items():
        if cfg.get("kind") == "shaped" and cfg["frequencies"] != FROM_MODES:
            check_duration(f"actuators.{name}", cfg["shaper"], cfg["frequencies"], cfg["damping"], t_end)
