"""Motion-design goals: what the optimiser must reach, within which limits, at what cost; shipped like cases.

A goal file (TOML) holds:

- ``t_s``: the start-up time, s (the upper bound when ``objective.time`` > 0);
- ``[target.NAME]``: the steady motion of actuator NAME after t_s, a ``sine``
  or ``constant`` profile table, its clock started at t_s (l(t) =
  target(t - t_s)); an actuator without one holds its start position;
- ``[start.NAME]`` (optional): the steady motion the platform swings under at
  t = 0 (a stop manoeuvre); without it the platform starts at rest;
- ``free``: the actuators the optimiser moves (default: all);
- ``free_start``: true lets them start, at rest, from any position within the
  stroke (the rig set there before the start), false (default) from the
  scenario's l(0);
- ``[limits]``: ``jerk``, ``acceleration``, ``velocity`` (m/s^k, bounds on the
  magnitude), ``stroke = [low, high]`` (m), ``tension = [T_min, T_max]`` (N,
  default [0, inf]: never slack), ``residual`` (J, the largest residual
  energy, for minimum-time goals);
- ``[objective]``: weights of ``residual``, ``peak_tension``,
  ``tension_range``, ``time`` (docs/model.md, "Motion design");
- ``[design]``: rig parameters and target keys chosen with the motion, with their bounds
  (:mod:`cableswing.config.goal_design`);
- ``[robust]``: ``frequency``, a relative error of the natural frequencies: the residual is then the
  mean over the inner model and two with every frequency scaled by 1 -/+ it;
- ``[inner]``: the model optimised on, ``basis`` and ``n`` of the condensed model;
- ``[transcription]``: ``intervals`` (N, at most MAX_INTERVALS) and ``substeps``
  (RK4 steps per interval, at most MAX_SUBSTEPS): the size of the problem;
- ``[solver]`` (:class:`GoalSolverSection`): IPOPT's ``max_iter``, ``tol`` and ``hessian``; ``refinements``,
  how many times an optimum whose dense replay breaks a limit is re-solved before it is reported as failed.

Examples
--------
>>> "paper-swing-start" in list_goals()
True
>>> g = load_goal("paper-swing-start")
>>> g.t_s, g.limits.jerk, g.weights["residual"]
(2.0, 2.0, 1.0)
>>> try:
...     goal_from_dict({"t_s": 2.0, "limts": {}})
... except ScenarioError as exc:
...     print(str(exc)[:44])
unknown key 'limts'; did you mean 'limits'?
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

from .cases import parse_toml, read_toml
from .checks import (
    ScenarioError,
    check_boolean,
    check_choice,
    check_integer,
    check_keys,
    check_number,
    check_string,
    check_table,
    check_type,
)
from .goal_design import STEADY_OBJECTIVE, Design, check_goal_design, design_from_dict
from .model_section import BASES, MAX_MODES, section_defaults
from .profiles import Profile, profile_from_config

TOP_KEYS = ("name", "description", "t_s", "free", "target", "start", "limits", "objective", "inner")
TOP_KEYS += ("transcription", "solver", "free_start", "robust", "design")
#: robust.frequency: the relative error of every natural frequency the motion must also leave no ringing at;
#: up to a third, where the sampled models' tilt and bounce bands would overlap (2.2 and 5.3 Hz on paper-swing)
ROBUST_KEYS = {"frequency": 0.0}
MAX_FREQUENCY_ERROR = 1 / 3
LIMIT_KEYS = ("jerk", "acceleration", "velocity", "stroke", "tension", "residual")
OBJECTIVES = ("residual", "peak_tension", "tension_range", "time", STEADY_OBJECTIVE)
INNER_KEYS = {"basis": "enriched", "n": 1}
TRANSCRIPTION_KEYS = {"intervals": 40, "substeps": 6}
#: the largest transcription: the actuators' up-front check holds dense node matrices of 24 N^2 bytes and
#: solves linear programs on 6 N rows of N jerks (measured: 290 MB and 33 s at N = 1000, 6 s at 400, as
#: N^2 in memory); each substep adds one RK4 step of the plant to the interval function, differentiated
#: twice for the exact Hessian (measured on paper-swing: 3000 SX nodes per substep, 13 s and 300 MB to build
#: at 600 before any derivative)
MAX_INTERVALS, MAX_SUBSTEPS = 1000, 100
#: IPOPT counts its iterations in a C int
IPOPT_MAX_INT = 2**31 - 1
#: the most refinements: each is a whole IPOPT solve (44 s on paper-swing-min-time)
MAX_REFINEMENTS = 20
#: solver.hessian: IPOPT's hessian_approximation
HESSIANS = ("exact", "limited-memory")
#: target and start motions: the steady, periodic kinds
STEADY_KINDS = ("sine", "constant")


@dataclass(frozen=True)
class Limits:
    """The rig's limits (inf: none); stroke and tension as (low, high)."""

    jerk: float = math.inf
    acceleration: float = math.inf
    velocity: float = math.inf
    stroke: tuple = (-math.inf, math.inf)
    tension: tuple = (0.0, math.inf)
    residual: float = math.inf


@dataclass(frozen=True)
class GoalSolverSection:
    """A goal's ``[solver]``: IPOPT's options and the refinements; each value is checked when it is built, the
    refusal naming its key (``solver.tol``)."""

    max_iter: int = 300
    tol: float = 1e-8  # IPOPT's tol, on the scaled problem
    hessian: str = "exact"  # "exact" | "limited-memory"
    #: how many times an optimum whose dense replay breaks a limit is re-solved, with the limits at every
    #: substep and then tightened by the violation (measured: paper-swing-min-time needs 1 to 2)
    refinements: int = 4

    def __post_init__(self):
        checked = {
            "max_iter": check_integer("solver.max_iter", self.max_iter, high=IPOPT_MAX_INT),
            "tol": check_number("solver.tol", self.tol, low=0.0, low_open=True),
            "hessian": check_choice("solver.hessian", self.hessian, HESSIANS),
            "refinements": check_integer("solver.refinements", self.refinements, low=0, high=MAX_REFINEMENTS),
        }
        for key, value in checked.items():
            object.__setattr__(self, key, value)

    def ipopt_options(self) -> dict:
        """The options CasADi's IPOPT interface takes for them."""
        return {"ipopt.max_iter": self.max_iter, "ipopt.tol": self.tol, "ipopt.hessian_approximation": self.hessian}


@dataclass(frozen=True)
class Goal:
    """A validated goal; ``target`` and ``start`` map actuator names to profiles."""

    name: str
    t_s: float
    target: dict
    start: dict
    limits: Limits
    weights: dict
    free: tuple | None = None
    description: str = ""
    inner: dict = field(default_factory=lambda: dict(INNER_KEYS))
    intervals: int = 40
    substeps: int = 6
    solver: GoalSolverSection = field(default_factory=GoalSolverSection)
    free_start: bool = False
    robust: dict = field(default_factory=lambda: dict(ROBUST_KEYS))
    design: Design | None = None  # the rig parameters chosen with the motion (config/goal_design.py)


def _goals_dir():
    return resources.files(__package__) / "goals"


def list_goals() -> list[str]:
    """Names of the shipped goals."""
    return sorted(p.name[:-5] for p in _goals_dir().iterdir() if p.name.endswith(".toml"))


def load_goal(name_or_path: str | Path) -> Goal:
    """A shipped goal by name, or a goal TOML file."""
    text = str(name_or_path)
    if text in list_goals() and not Path(text).is_file():
        return goal_from_dict(parse_toml((_goals_dir() / f"{text}.toml").read_text(), f"goal {text!r}"), name=text)
    if Path(text).is_file():
        return goal_from_dict(read_toml(Path(text), f"goal file {text!r}"), Path(text).stem)
    close = difflib.get_close_matches(text, list_goals(), n=2)
    hint = f"; did you mean {' or '.join(map(repr, close))}?" if close else ""
    raise ScenarioError(f"--goal {text!r}: no such goal file or shipped goal{hint} Shipped: {', '.join(list_goals())}")


def goal_from_dict(raw: Mapping, name: str = "goal") -> Goal:
    """Validate a goal table (see the module docstring for its keys)."""
    raw = dict(check_table("goal", raw))
    check_keys("", raw, TOP_KEYS)
    t_s = check_number("t_s", raw.get("t_s", 2.0), low=0.0, low_open=True)
    weights = _section(raw, "objective", dict.fromkeys(OBJECTIVES, 0.0) | {"residual": 1.0})
    for key, w in weights.items():
        check_number(f"objective.{key}", w, low=0.0)
    if not any(weights.values()):
        raise ScenarioError(f"objective: every weight is 0; give one of {', '.join(OBJECTIVES)} a positive weight")
    solver = GoalSolverSection(**_section(raw, "solver", section_defaults(GoalSolverSection)))
    tr = _section(raw, "transcription", TRANSCRIPTION_KEYS)
    inner = _section(raw, "inner", INNER_KEYS)
    check_choice("inner.basis", inner["basis"], BASES)
    check_integer("inner.n", inner["n"], high=MAX_MODES)
    start, free_start = _start(raw)
    robust = _section(raw, "robust", ROBUST_KEYS)
    check_number("robust.frequency", robust["frequency"], low=0.0, high=MAX_FREQUENCY_ERROR)
    design = design_from_dict(raw.get("design"))
    check_goal_design(design, weights, robust, start)
    return Goal(
        name=check_string("name", raw.get("name", name)),
        description=check_string("description", raw.get("description", "")),
        t_s=t_s,
        target=_motions(raw, "target"),
        start=start,
        limits=_limits(check_table("limits", raw.get("limits", {}))),
        weights={k: float(v) for k, v in weights.items()},
        free=_free(raw.get("free")),
        inner=inner,
        intervals=check_integer("transcription.intervals", tr["intervals"], low=2, high=MAX_INTERVALS),
        substeps=check_integer("transcription.substeps", tr["substeps"], low=1, high=MAX_SUBSTEPS),
        solver=solver,
        free_start=free_start,
        robust={"frequency": float(robust["frequency"])},
        design=design,
    )


def _free(free) -> tuple | None:
    if free is None:
        return None
    check_type("free", free, list, "a list of actuator names")
    for k, f in enumerate(free):
        check_string(f"free[{k}]", f)
        if f in free[:k]:
            raise ScenarioError(f"free[{k}] = {f!r}: listed twice in free = {free!r}")
    return tuple(free)


def _start(raw: Mapping) -> tuple[dict, bool]:
    """The start motions and free_start: a start swing and a start at rest exclude each other."""
    start, free_start = _motions(raw, "start"), check_boolean("free_start", raw.get("free_start", False))
    if start and free_start:
        raise ScenarioError(
            f"free_start = true: the platform starts at rest, but [start.{next(iter(start))}] swings it at t = 0; "
            "allowed: one of the two (a stop goal starts from its swing, free_start = false)"
        )
    return start, free_start


def _section(raw: Mapping, name: str, defaults: Mapping) -> dict:
    table = check_table(name, raw.get(name, {}))
    check_keys(name, table, defaults)
    return {**defaults, **table}


def _motions(raw: Mapping, section: str) -> dict[str, Profile]:
    table = check_table(section, raw.get(section, {}))
    out = {}
    for act, cfg in table.items():
        key = f"{section}.{act}"
        kind = check_table(key, cfg).get("kind")
        check_choice(f"{key}.kind", kind, STEADY_KINDS)
        out[act] = profile_from_config(cfg, key_prefix=key)
    return out


def _limits(table: Mapping) -> Limits:
    check_keys("limits", table, LIMIT_KEYS)
    out = {}
    for key in ("jerk", "acceleration", "velocity", "residual"):
        if key in table:
            out[key] = check_number(f"limits.{key}", table[key], low=0.0, low_open=True)
    for key in ("stroke", "tension"):
        if key in table:
            pair = check_type(f"limits.{key}", table[key], list, "a list [low, high]")
            if len(pair) != 2:
                raise ScenarioError(f"limits.{key} = {pair!r}: expected two numbers [low, high]")
            lo, hi = (check_number(f"limits.{key}[{k}]", x) for k, x in enumerate(pair))
            if lo >= hi:
                raise ScenarioError(f"limits.{key} = {pair!r}: low must be below high")
            out[key] = (lo, hi)
    if "tension" in out and out["tension"][0] < 0:
        raise ScenarioError(f"limits.tension = {list(out['tension'])!r}: T_min must be >= 0 (a cable is never slack)")
    return Limits(**out)
