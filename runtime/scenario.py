"""Scenario files (TOML) and ``--set`` overrides.

A scenario fixes everything one run needs: the model structure and
parameters (``[model]``), which actuator drives which cable and how
(``[actuators]``), the integrator settings (``[solver]``), where results go
(``[output]``) and the end time ``t_end``. Every key has a default: the
paper's swing case (MODEL.md section 8), so an empty file is that case.

Validation is strict: an unknown key, a wrong type or an impossible value
raises :class:`ScenarioError` naming the full key (``model.rho``), the value
and what is allowed.

Examples
--------
>>> sc = load_case("paper-swing")
>>> sc.model_spec()
{'n': 10, 'basis': 'paper', 'constraint': 'linear', 'sheaves': (3, 3, 3, 3)}
>>> sc2 = apply_overrides(sc, ["n=4", "amplitude=0.3"])
>>> sc2.model["n"], sc2.actuators["A"]["amplitude"]
(4, 0.3)
"""

from __future__ import annotations

import copy
import difflib
import json
import math
import re
import tomllib
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any, Iterable, Mapping

import numpy as np

from .profiles import (NUMERIC_PROFILE_KEYS, PROFILE_KEYS, Actuation, ProfileError, actuation_from_config,
                       check_number, paper_actuation, unknown_key_message)


class ScenarioError(ValueError):
    """A scenario is invalid; the message names the key, the value and what is allowed."""


# ---------------------------------------------------------------------------
# defaults (the paper's case, MODEL.md section 8)
# ---------------------------------------------------------------------------

#: joint_radius default; joints are spread evenly on this circle from 45 degrees
JOINT_RADIUS = 2.07

MODEL_DEFAULTS: dict[str, Any] = {
    "n": 10,
    "basis": "paper",
    "constraint": "linear",
    "cables": 4,
    "sheaves_per_cable": 3,
    "rho": 0.9753,          # kg/m
    "L": 7.19,              # m
    "E": 1.2e11,            # Pa (the paper's 1.2e5 MPa)
    "A": 2.01e-4,           # m^2
    "g": 10.0,              # m/s^2
    "m_c": 1.2e4,           # kg
    "I_c": [1.48e5, 1.48e5, 0.08e5],  # kg m^2, diagonal
    "sheave_s": [2.0, 4.8, 5.42],     # m along the unrolled path from the actuator end
    "sheave_m": [10.0, 10.0, 10.0],   # kg equivalent mass
    "joint_radius": JOINT_RADIUS,     # m
    "joints": None,                   # None: evenly on the joint_radius circle
    "eta": 0.0,             # s, Kelvin-Voigt retardation time
}

SOLVER_DEFAULTS: dict[str, Any] = {
    "method": "ode",
    "rtol": 1e-6,
    "atol": 1e-9,
    "dt": 0.01,
    "start": "impulsive",
    "on_slack": "error",
    "max_steps": 100000,
    "max_step": 0.0,
    "scheme": "auto",       # CVODES: "bdf" | "adams" | "auto" (adams when eta = 0, else bdf)
    "compiled": True,       # evaluate the reduced ODE from compiled C
}

OUTPUT_DEFAULTS: dict[str, Any] = {"dir": None, "plots": True}  # dir None: results/<name>

TOP_KEYS = ("name", "description", "t_end", "model", "actuators", "solver", "output")
T_END = 20.0

BASES = ("paper", "enriched")
CONSTRAINTS = ("linear", "exact")
METHODS = ("ode", "dae")
STARTS = ("impulsive", "translate")
ON_SLACK = ("error", "record")
SCHEMES = ("auto", "bdf", "adams")

#: per-cable scalar quantities: key -> (lower bound, open?)
PER_CABLE = {"rho": (0.0, True), "L": (0.0, True), "E": (0.0, True), "A": (0.0, True), "eta": (0.0, False)}

#: keys `--set KEY=VALUE` may use without a section
FLAT_KEYS = (*MODEL_DEFAULTS, *SOLVER_DEFAULTS, "solver", "t_end", "name", *NUMERIC_PROFILE_KEYS)


# ---------------------------------------------------------------------------
# generic checks
# ---------------------------------------------------------------------------

def _number(key, value, **bounds) -> float:
    return check_number(key, value, error=ScenarioError, **bounds)


def _integer(key, value, low: int = 1) -> int:
    if not isinstance(value, int) or isinstance(value, bool):
        raise ScenarioError(f"{key} = {value!r}: expected an integer, got {type(value).__name__}")
    if value < low:
        raise ScenarioError(f"{key} = {value!r}: must be an integer >= {low}")
    return value


def _choice(key, value, allowed) -> str:
    if value not in allowed:
        raise ScenarioError(f"{key} = {value!r}: allowed values are {', '.join(map(repr, allowed))}")
    return value


def _boolean(key, value) -> bool:
    if not isinstance(value, bool):
        raise ScenarioError(f"{key} = {value!r}: expected true or false")
    return value


def _of_type(key, value, kind, what: str):
    if not isinstance(value, kind):
        raise ScenarioError(f"{key} = {value!r}: expected {what}, got {type(value).__name__}")
    return value


def _string(key, value) -> str:
    return _of_type(key, value, str, "a string")


def _table(key, value) -> Mapping:
    return _of_type(key, value, Mapping, "a table")


def _check_keys(section: str, table: Mapping, allowed: Iterable[str]) -> None:
    allowed = list(allowed)
    for key in table:
        if key not in allowed:
            raise ScenarioError(unknown_key_message(f"{section}.{key}" if section else key, allowed))


def _is_list(value) -> bool:
    return isinstance(value, (list, tuple))


# ---------------------------------------------------------------------------
# [model]
# ---------------------------------------------------------------------------

def _resolve_model(raw: Mapping) -> dict:
    _check_keys("model", _table("model", raw), MODEL_DEFAULTS)
    cfg = {**MODEL_DEFAULTS, **raw}
    out: dict[str, Any] = {
        "n": _integer("model.n", cfg["n"]),
        "basis": _choice("model.basis", cfg["basis"], BASES),
        "constraint": _choice("model.constraint", cfg["constraint"], CONSTRAINTS),
        "cables": _integer("model.cables", cfg["cables"]),
    }
    m = out["cables"]
    for key, (low, open_) in PER_CABLE.items():
        out[key] = _per_cable(f"model.{key}", cfg[key], m, low=low, low_open=open_)
    out["g"] = _number("model.g", cfg["g"], low=0.0)
    out["m_c"] = _number("model.m_c", cfg["m_c"], low=0.0, low_open=True)
    out["I_c"] = _inertia("model.I_c", cfg["I_c"])
    counts = _sheave_counts(raw, cfg, m)
    out["sheaves_per_cable"] = counts[0] if len(set(counts)) == 1 else list(counts)
    lengths = _expand(out["L"], m)
    out["sheave_s"] = _sheave_positions(cfg["sheave_s"], counts, lengths)
    sheave_m = cfg["sheave_m"] if "sheave_m" in raw else _default_sheave_masses(counts)
    out["sheave_m"] = _sheave_masses(sheave_m, counts)
    out["joint_radius"] = _number("model.joint_radius", cfg["joint_radius"], low=0.0, low_open=True)
    out["joints"] = (_joints("model.joints", cfg["joints"], m) if cfg["joints"] is not None
                     else default_joints(m, out["joint_radius"]))
    return {key: out[key] for key in MODEL_DEFAULTS}


def _expand(value, m: int) -> list:
    return list(value) if _is_list(value) else [value] * m


def _per_cable(key: str, value, m: int, **bounds) -> float | list[float]:
    """One number for all cables, or a list with one per cable."""
    if _is_list(value):
        if len(value) != m:
            raise ScenarioError(f"{key} = {list(value)!r}: expected one number for all cables or a list of "
                                f"{m} (model.cables), got {len(value)} entries")
        return [_number(f"{key}[{i}]", v, **bounds) for i, v in enumerate(value)]
    return _number(key, value, **bounds)


def _inertia(key: str, value) -> list:
    """Three positive diagonal entries, or a full symmetric positive definite 3x3."""
    if not _is_list(value) or len(value) != 3:
        raise ScenarioError(f"{key} = {value!r}: expected 3 diagonal entries [xx, yy, zz] or a 3x3 nested list")
    if all(_is_list(row) for row in value):
        rows = []
        for r, row in enumerate(value):
            if len(row) != 3:
                raise ScenarioError(f"{key}[{r}] = {row!r}: each row of the 3x3 tensor needs 3 entries")
            rows.append([_number(f"{key}[{r}][{c}]", v) for c, v in enumerate(row)])
        mat = np.array(rows)
        scale = np.abs(mat).max()
        if not np.allclose(mat, mat.T, rtol=0.0, atol=1e-12 * scale):
            raise ScenarioError(f"{key} = {rows!r}: the inertia tensor must be symmetric")
        eig = np.linalg.eigvalsh(mat)
        if eig.min() <= 0.0:
            raise ScenarioError(f"{key} = {rows!r}: the inertia tensor must be positive definite "
                                f"(eigenvalues {eig.tolist()})")
        return rows
    if any(_is_list(row) for row in value):
        raise ScenarioError(f"{key} = {value!r}: mix of numbers and rows; give [xx, yy, zz] or a 3x3 nested list")
    return [_number(f"{key}[{i}]", v, low=0.0, low_open=True) for i, v in enumerate(value)]


def _sheave_counts(raw: Mapping, cfg: Mapping, m: int) -> tuple[int, ...]:
    key = "model.sheaves_per_cable"
    if "sheaves_per_cable" not in raw and "sheave_s" in raw and _is_list(raw["sheave_s"]):
        # the positions say how many sheaves there are; don't make the user repeat it
        s = raw["sheave_s"]
        counts = [len(x) if _is_list(x) else None for x in s]
        if s and all(c is not None for c in counts):
            if len(counts) != m:
                raise ScenarioError(f"model.sheave_s: a list of lists needs one list per cable ({m}), got {len(counts)}")
            return tuple(counts)
        return (len(s),) * m
    value = cfg["sheaves_per_cable"]
    if _is_list(value):
        if len(value) != m:
            raise ScenarioError(f"{key} = {list(value)!r}: expected one integer or a list of {m} (model.cables)")
        return tuple(_integer(f"{key}[{i}]", v) for i, v in enumerate(value))
    return (_integer(key, value),) * m


def _per_cable_lists(key: str, value, counts: tuple[int, ...]) -> list[list]:
    """A flat list (same for every cable) or a list of per-cable lists, checked against counts."""
    m = len(counts)
    if not _is_list(value) or not value:
        raise ScenarioError(f"{key} = {value!r}: expected a list (same for all cables) or a list of {m} lists")
    nested = [_is_list(v) for v in value]
    if all(nested):
        if len(value) != m:
            raise ScenarioError(f"{key}: a list of lists needs one list per cable ({m}, model.cables), got {len(value)}")
        lists = [list(v) for v in value]
    elif any(nested):
        raise ScenarioError(f"{key} = {value!r}: mix of numbers and lists; give one flat list or one list per cable")
    else:
        lists = [list(value)] * m
    for i, (lst, n) in enumerate(zip(lists, counts), start=1):
        if len(lst) != n:
            raise ScenarioError(f"{key} = {value!r}: cable {i} has {n} sheaves (model.sheaves_per_cable) but "
                                f"{len(lst)} entries; give one entry per sheave")
    return lists


def _sheave_positions(value, counts, lengths) -> list:
    key = "model.sheave_s"
    lists = _per_cable_lists(key, value, counts)
    for i, (lst, length) in enumerate(zip(lists, lengths), start=1):
        for j, s in enumerate(lst):
            s = _number(f"{key} (cable {i}, sheave {j + 1})", s)
            if not 0.0 < s < length:
                raise ScenarioError(f"{key} = {value!r}: cable {i}, sheave {j + 1} at {s} m must lie in "
                                    f"(0, L) = (0, {length}) m")
            lst[j] = s
        if any(b <= a for a, b in zip(lst, lst[1:])):
            raise ScenarioError(f"{key} = {value!r}: cable {i}'s sheave positions must be strictly increasing")
    return _compact(lists)


def _default_sheave_masses(counts) -> list:
    return _compact([[MODEL_DEFAULTS["sheave_m"][0]] * n for n in counts])


def _sheave_masses(value, counts) -> list:
    key = "model.sheave_m"
    if not _is_list(value):
        # one mass for every sheave; resolved to lists so the result shows each sheave's mass
        return _compact([[_number(key, value, low=0.0)] * n for n in counts])
    lists = _per_cable_lists(key, value, counts)
    return _compact([[_number(f"{key} (cable {i}, sheave {j})", v, low=0.0) for j, v in enumerate(lst, start=1)]
                     for i, lst in enumerate(lists, start=1)])


def _compact(lists: list[list]) -> list:
    # the same list on every cable is written once, as the user would
    return list(lists[0]) if all(lst == lists[0] for lst in lists) else [list(x) for x in lists]


def _joints(key: str, value, m: int) -> list[list[float]]:
    if not _is_list(value) or len(value) != m:
        raise ScenarioError(f"{key} = {value!r}: expected {m} (model.cables) joints [x, y, z] in m")
    out = []
    for i, b in enumerate(value, start=1):
        if not _is_list(b) or len(b) != 3:
            raise ScenarioError(f"{key}: joint {i} = {b!r}: expected [x, y, z] in m (body frame)")
        out.append([_number(f"{key} (joint {i})", v) for v in b])
    return out


def default_joints(m: int, radius: float = JOINT_RADIUS) -> list[list[float]]:
    """Joints evenly spaced on a circle of ``radius`` in the z = 0 plane, the first at 45 degrees.

    For m = 4 this is the paper's layout b1 = (a, a, 0), b2 = (-a, a, 0),
    b3 = (-a, -a, 0), b4 = (a, -a, 0), a = radius / sqrt(2).

    Examples
    --------
    >>> [round(v, 4) for v in default_joints(4)[1]]
    [-1.4637, 1.4637, 0.0]
    """
    angles = math.pi / 4 + 2 * math.pi * np.arange(m) / m
    return [[_on_circle(radius, math.cos(a)), _on_circle(radius, math.sin(a)), 0.0] for a in angles]


def _on_circle(radius: float, unit: float) -> float:
    # snap cos/sin of multiples of 45 degrees so the paper's layout is exactly +-radius/sqrt(2), 0, +-radius
    for exact, value in ((0.0, 0.0), (math.sqrt(0.5), radius / math.sqrt(2.0)), (1.0, radius)):
        if abs(abs(unit) - exact) < 1e-12:
            return math.copysign(value, unit) if value else 0.0
    return radius * unit


# ---------------------------------------------------------------------------
# [solver], [output], [actuators]
# ---------------------------------------------------------------------------

def _resolve_solver(raw: Mapping, t_end: float, constraint: str) -> dict:
    _check_keys("solver", _table("solver", raw), SOLVER_DEFAULTS)
    cfg = {**SOLVER_DEFAULTS, **raw}
    out = {
        "method": _choice("solver.method", cfg["method"], METHODS),
        "rtol": _number("solver.rtol", cfg["rtol"], low=0.0, high=1.0, low_open=True, high_open=True),
        "atol": _number("solver.atol", cfg["atol"], low=0.0, low_open=True),
        "dt": _number("solver.dt", cfg["dt"], low=0.0, high=t_end, low_open=True),
        "start": _choice("solver.start", cfg["start"], STARTS),
        "on_slack": _choice("solver.on_slack", cfg["on_slack"], ON_SLACK),
        "max_steps": _integer("solver.max_steps", cfg["max_steps"]),
        "max_step": _number("solver.max_step", cfg["max_step"], low=0.0),
        "scheme": _choice("solver.scheme", cfg["scheme"], SCHEMES),
        "compiled": _boolean("solver.compiled", cfg["compiled"]),
    }
    if out["method"] == "ode" and constraint == "exact":
        raise ScenarioError("solver.method = 'ode' needs model.constraint = 'linear': the exact constraint has no "
                            "ODE reduction (MODEL.md section 6); set solver.method = 'dae'")
    return out


def _resolve_output(raw: Mapping, name: str) -> dict:
    _check_keys("output", _table("output", raw), OUTPUT_DEFAULTS)
    cfg = {**OUTPUT_DEFAULTS, **raw}
    directory = f"results/{name}" if cfg["dir"] is None else _string("output.dir", cfg["dir"])
    if not directory.strip():
        raise ScenarioError("output.dir = '': expected a directory path")
    return {"dir": directory, "plots": _boolean("output.plots", cfg["plots"])}


def _resolve_actuators(raw, m: int, base_dir: Path | None) -> dict:
    if raw is None and m % 2:
        raise ScenarioError(f"no [actuators] given, and the default (the paper's pairs: A on cables 1, 2 runs the "
                            f"paper profile, the other pairs hold) needs an even model.cables, got {m}; "
                            "list the actuators in [actuators]")
    try:
        if raw is None:
            return paper_actuation(m).config()
        return actuation_from_config(raw, m, base_dir).config()
    except ProfileError as exc:
        raise ScenarioError(str(exc)) from None


# ---------------------------------------------------------------------------
# the scenario
# ---------------------------------------------------------------------------

@dataclass
class Scenario:
    """A fully resolved, validated scenario.

    Build one with :func:`load_case`, :func:`load_scenario` or
    :func:`scenario_from_dict`; change it with :func:`apply_overrides`.
    ``model``, ``solver``, ``output`` hold every key (defaults filled in);
    ``actuators`` is always the explicit form ``{NAME: {cables, kind, ...}}``.

    Examples
    --------
    >>> sc = scenario_from_dict({"t_end": 5.0}, name="demo")
    >>> sc.output["dir"], sc.sheaves, sc.m
    ('results/demo', (3, 3, 3, 3), 4)
    """

    name: str
    t_end: float
    model: dict
    actuators: dict
    solver: dict
    output: dict
    description: str = ""
    base_dir: Path | None = field(default=None, compare=False, repr=False)
    raw: dict = field(default_factory=dict, compare=False, repr=False)

    # -- structure ---------------------------------------------------------
    @property
    def m(self) -> int:
        """Number of cables."""
        return self.model["cables"]

    @property
    def sheaves(self) -> tuple[int, ...]:
        """Number of sheaves on each cable."""
        spc = self.model["sheaves_per_cable"]
        return tuple(spc) if _is_list(spc) else (spc,) * self.m

    def model_spec(self) -> dict:
        """The structural choices the generated model is keyed by."""
        return {"n": self.model["n"], "basis": self.model["basis"], "constraint": self.model["constraint"],
                "sheaves": self.sheaves}

    # -- per-cable values --------------------------------------------------
    def per_cable(self, key: str) -> list[float]:
        """``rho``, ``L``, ``E``, ``A`` or ``eta`` for each cable (a list of m floats)."""
        if key not in PER_CABLE:
            raise ScenarioError(f"per_cable({key!r}): allowed keys are {', '.join(PER_CABLE)}")
        return [float(v) for v in _expand(self.model[key], self.m)]

    def sheave_positions(self) -> list[list[float]]:
        """Sheave positions s_ij in m, one list per cable."""
        return self._sheave_lists("sheave_s")

    def sheave_masses(self) -> list[list[float]]:
        """Sheave equivalent masses m_ij in kg, one list per cable."""
        return self._sheave_lists("sheave_m")

    def _sheave_lists(self, key) -> list[list[float]]:
        value = self.model[key]
        if not _is_list(value):
            return [[float(value)] * n for n in self.sheaves]
        if all(_is_list(v) for v in value):
            return [[float(x) for x in v] for v in value]
        return [[float(x) for x in value] for _ in range(self.m)]

    @property
    def inertia(self) -> np.ndarray:
        """Platform inertia tensor I_c in body axes, 3x3, kg m^2."""
        value = self.model["I_c"]
        return np.array(value, float) if _is_list(value[0]) else np.diag(np.array(value, float))

    @property
    def joint_positions(self) -> np.ndarray:
        """Joint positions b_i in the body frame, shape (m, 3), m."""
        return np.array(self.model["joints"], float)

    # -- parameter vector --------------------------------------------------
    def parameter_dict(self) -> dict[str, float]:
        """Every model parameter by its generated-model name, in the canonical order.

        Order: g, m_c, I_xx, I_yy, I_zz, I_xy, I_xz, I_yz, then per cable i:
        rho_i, L_i, E_i, A_i, eta_i, joint_x_i, joint_y_i, joint_z_i,
        sheave_s_i_1.., sheave_m_i_1.. . I_xy etc. are tensor entries.

        Examples
        --------
        >>> list(load_case("paper-swing").parameter_dict())[:9]
        ['g', 'm_c', 'I_xx', 'I_yy', 'I_zz', 'I_xy', 'I_xz', 'I_yz', 'rho_1']
        """
        inertia = self.inertia
        out = {"g": float(self.model["g"]), "m_c": float(self.model["m_c"]),
               "I_xx": inertia[0, 0], "I_yy": inertia[1, 1], "I_zz": inertia[2, 2],
               "I_xy": inertia[0, 1], "I_xz": inertia[0, 2], "I_yz": inertia[1, 2]}
        per = {key: self.per_cable(key) for key in PER_CABLE}
        joints, s_lists, m_lists = self.joint_positions, self.sheave_positions(), self.sheave_masses()
        for i in range(1, self.m + 1):
            for key in PER_CABLE:
                out[f"{key}_{i}"] = per[key][i - 1]
            for axis, value in zip("xyz", joints[i - 1]):
                out[f"joint_{axis}_{i}"] = float(value)
            out.update({f"sheave_s_{i}_{j}": s for j, s in enumerate(s_lists[i - 1], start=1)})
            out.update({f"sheave_m_{i}_{j}": v for j, v in enumerate(m_lists[i - 1], start=1)})
        return {k: float(v) for k, v in out.items()}

    def parameter_names(self) -> list[str]:
        """Names of :meth:`parameter_dict`, in the canonical order."""
        return list(self.parameter_dict())

    def parameter_values(self, names: list[str], *, strict: bool = True) -> np.ndarray:
        """The model's parameter vector, in the order of ``names``.

        Parameters
        ----------
        names : list of str
            Ordered parameter names of the generated model.
        strict : bool
            Also fail if the scenario has parameters ``names`` lacks (the
            model was generated for another topology).

        Raises
        ------
        ScenarioError
            A name the scenario does not define (or, if strict, one it
            defines that ``names`` lacks).

        Examples
        --------
        >>> sc = load_case("paper-swing")
        >>> sc.parameter_values(["m_c", "L_2"], strict=False).tolist()
        [12000.0, 7.19]
        """
        values = self.parameter_dict()
        unknown = [n for n in names if n not in values]
        if unknown:
            close = difflib.get_close_matches(unknown[0], list(values), n=3)
            hint = f" (did you mean {', '.join(close)}?)" if close else ""
            raise ScenarioError(f"parameter {unknown[0]!r}{hint} is not defined by this scenario "
                                f"(m = {self.m} cables, sheaves {self.sheaves}); unknown: {unknown}")
        if strict:
            missing = [n for n in values if n not in set(names)]
            if missing:
                raise ScenarioError(f"the model lacks parameters {missing} this scenario defines: it was generated "
                                    f"for another topology than m = {self.m}, sheaves {self.sheaves}")
        return np.array([values[n] for n in names], float)

    # -- actuation ---------------------------------------------------------
    def actuation(self) -> Actuation:
        """The :class:`Actuation` of this scenario's actuators."""
        return actuation_from_config(self.actuators, self.m, self.base_dir)

    # -- export ------------------------------------------------------------
    def to_dict(self) -> dict:
        """The full resolved scenario as plain data (JSON- and TOML-able); loading it gives this scenario."""
        return copy.deepcopy({"name": self.name, "description": self.description, "t_end": self.t_end,
                              "model": self.model, "actuators": self.actuators, "solver": self.solver,
                              "output": self.output})

    def to_toml(self) -> str:
        """:meth:`to_dict` as a TOML document.

        Examples
        --------
        >>> text = load_case("paper-fig9").to_toml()
        >>> tomllib.loads(text)["actuators"]["1"]["kind"]
        'sine'
        """
        return dump_toml(self.to_dict())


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
    >>> scenario_from_dict({"model": {"n": 4}}).model["n"]
    4
    """
    raw = copy.deepcopy(dict(_table("scenario", raw)))
    _check_keys("", raw, TOP_KEYS)
    name = _string("name", raw.get("name", name or "scenario"))
    if not name.strip():
        raise ScenarioError("name = '': expected a non-empty name")
    t_end = _number("t_end", raw.get("t_end", T_END), low=0.0, low_open=True)
    model = _resolve_model(raw.get("model", {}))
    return Scenario(
        name=name, t_end=t_end, model=model,
        actuators=_resolve_actuators(raw.get("actuators"), model["cables"], base_dir),
        solver=_resolve_solver(raw.get("solver", {}), t_end, model["constraint"]),
        output=_resolve_output(raw.get("output", {}), name),
        description=_string("description", raw.get("description", "")),
        base_dir=base_dir, raw=raw,
    )


# ---------------------------------------------------------------------------
# files and named cases
# ---------------------------------------------------------------------------

def _cases_dir():
    return resources.files(__package__) / "cases"


def list_cases() -> list[str]:
    """Names of the shipped cases.

    Examples
    --------
    >>> list_cases()
    ['paper-fig9', 'paper-swing']
    """
    return sorted(p.name[:-5] for p in _cases_dir().iterdir() if p.name.endswith(".toml"))


def load_case(name: str) -> Scenario:
    """Load a shipped case by name (see :func:`list_cases`).

    Examples
    --------
    >>> load_case("paper-fig9").actuators["4"]["frequency"]
    0.5
    """
    cases = list_cases()
    if name not in cases:
        close = difflib.get_close_matches(name, cases, n=2)
        hint = f"; did you mean {' or '.join(map(repr, close))}?" if close else ""
        raise ScenarioError(f"unknown case {name!r}{hint} Available: {', '.join(cases)}")
    resource = _cases_dir() / f"{name}.toml"
    raw = _parse_toml(resource.read_text(), f"case {name!r}")
    with resources.as_file(resource) as path:
        return scenario_from_dict(raw, name=name, base_dir=Path(path).parent)


def load_scenario(path: str | Path) -> Scenario:
    """Load a scenario TOML file; its ``name`` defaults to the file stem.

    Relative ``table`` profile files are resolved against the file's directory.

    Examples
    --------
    >>> import tempfile, os
    >>> f = os.path.join(tempfile.mkdtemp(), "short.toml")
    >>> _ = open(f, "w").write("t_end = 2.0\\n[model]\\nn = 3\\n")
    >>> sc = load_scenario(f)
    >>> sc.name, sc.t_end, sc.model["n"]
    ('short', 2.0, 3)
    """
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise ScenarioError(f"scenario file {str(path)!r}: cannot read ({exc.strerror})") from None
    return scenario_from_dict(_parse_toml(text, f"scenario file {str(path)!r}"), name=path.stem,
                              base_dir=path.resolve().parent)


def load(case_or_path: str | Path) -> Scenario:
    """A case name (see :func:`list_cases`) or the path of a TOML file.

    Examples
    --------
    >>> load("paper-swing").name
    'paper-swing'
    """
    text = str(case_or_path)
    if text in list_cases() and not Path(text).is_file():
        return load_case(text)
    if Path(text).suffix == ".toml" or Path(text).is_file():
        return load_scenario(text)
    return load_case(text)  # raises with the list of cases


def _parse_toml(text: str, where: str) -> dict:
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"{where}: invalid TOML ({exc})") from None


# ---------------------------------------------------------------------------
# --set overrides
# ---------------------------------------------------------------------------

def parse_value(text: str) -> Any:
    """Parse an override value as a TOML value, else a float, else a bare string.

    Examples
    --------
    >>> parse_value("[7.0, 7.1]"), parse_value("1e-4"), parse_value(".5"), parse_value("enriched")
    ([7.0, 7.1], 0.0001, 0.5, 'enriched')
    """
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        pass
    try:
        return float(text)  # TOML refuses ".5" and "5."; people type them
    except ValueError:
        return text.strip()


def apply_overrides(scenario: Scenario, overrides: Iterable[str]) -> Scenario:
    """A new scenario with ``KEY=VALUE`` overrides applied (the CLI's ``--set``).

    Keys: any ``model`` or ``solver`` key, ``solver`` (= ``solver.method``),
    ``t_end``, ``name``; a numeric profile key (``amplitude``, ``frequency``,
    ``t_start``, ``phase``, ``offset``, ``value``, ``height``, ``t0``,
    ``duration``) sets it on every actuator whose profile has it; dotted
    keys address anything: ``model.n``, ``output.dir``,
    ``actuators.A.amplitude``, ``actuators.A.kind`` (keeps only the keys the
    new kind accepts), ``actuators.grouping``. Values are parsed by
    :func:`parse_value`. The result is validated as a whole, so the order of
    overrides does not matter.

    Examples
    --------
    >>> sc = apply_overrides(load_case("paper-swing"), ["solver=dae", "L=[7.0,7.1,7.2,7.3]", "t_end=5"])
    >>> sc.solver["method"], sc.per_cable("L")[3], sc.t_end
    ('dae', 7.3, 5.0)
    """
    raw = copy.deepcopy(scenario.raw)
    for item in overrides:
        key, sep, text = item.partition("=")
        key = key.strip()
        if not sep or not key:
            raise ScenarioError(f"override {item!r}: expected KEY=VALUE, e.g. n=10 or model.basis=enriched")
        value = parse_value(text.strip())
        for path in _override_paths(scenario, raw, key):
            _set_path(raw, path, value, key)
    return scenario_from_dict(raw, name=scenario.name, base_dir=scenario.base_dir)


def _override_paths(scenario: Scenario, raw: dict, key: str) -> list[tuple[str, ...]]:
    if "." in key:
        return [_dotted_path(scenario, raw, key)]
    if key == "solver":
        return [("solver", "method")]
    if key in ("t_end", "name"):
        return [(key,)]
    if key in MODEL_DEFAULTS:
        return [("model", key)]
    if key in SOLVER_DEFAULTS:
        return [("solver", key)]
    if key in NUMERIC_PROFILE_KEYS:
        names = [n for n, cfg in scenario.actuators.items() if key in cfg]
        if not names:
            kinds = ", ".join(f"{n}: {cfg['kind']}" for n, cfg in scenario.actuators.items())
            raise ScenarioError(f"override {key!r}: no actuator's profile has key {key!r} (actuators {kinds}); "
                                f"kinds with it: {', '.join(k for k, ks in PROFILE_KEYS.items() if key in ks)}")
        _materialize_actuators(scenario, raw)
        return [("actuators", n, key) for n in names]
    raise ScenarioError(unknown_key_message(key, FLAT_KEYS) + ", or a dotted key such as model.n, "
                        "output.dir, actuators.A.amplitude")


def _dotted_path(scenario: Scenario, raw: dict, key: str) -> tuple[str, ...]:
    path = tuple(key.split("."))
    section = path[0]
    if section in ("model", "solver", "output"):
        if len(path) != 2:
            raise ScenarioError(f"override {key!r}: expected {section}.KEY")
        return path  # an unknown KEY is reported by the validation, with close matches
    if section == "actuators":
        if len(path) < 2 or len(path) > 3:
            raise ScenarioError(f"override {key!r}: expected actuators.NAME.KEY, actuators.grouping or "
                                "actuators.profile.KEY")
        if path[1] not in ("grouping", "profile"):
            _materialize_actuators(scenario, raw)
        return path
    raise ScenarioError(unknown_key_message(key, TOP_KEYS))


def _materialize_actuators(scenario: Scenario, raw: dict) -> None:
    # editing one actuator needs the explicit form, whatever the file used
    current = raw.get("actuators")
    if not (isinstance(current, dict) and current and "grouping" not in current and "profile" not in current):
        raw["actuators"] = copy.deepcopy(scenario.actuators)


def _drop_keys_of_other_kinds(table: dict) -> None:
    # after `actuators.A.kind=sine` the paper's t_start would be an unknown key
    accepted = PROFILE_KEYS.get(table.get("kind"), {})
    for k in [k for k in table if k not in accepted and k not in ("kind", "cables")]:
        del table[k]


def _set_path(raw: dict, path: tuple[str, ...], value: Any, key: str) -> None:
    node = raw
    for part in path[:-1]:
        child = node.setdefault(part, {})
        if not isinstance(child, dict):
            raise ScenarioError(f"override {key!r}: {part!r} holds {child!r}, not a table")
        node = child
    node[path[-1]] = value
    if path[0] == "actuators" and path[-1] == "kind" and len(path) == 3:
        _drop_keys_of_other_kinds(node)


# ---------------------------------------------------------------------------
# TOML writer (tomllib only reads)
# ---------------------------------------------------------------------------

_BARE_KEY = re.compile(r"[A-Za-z0-9_-]+")


def _toml_key(key: str) -> str:
    return key if _BARE_KEY.fullmatch(key) else json.dumps(key)


def _toml_value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            raise ScenarioError(f"cannot write non-finite number {value!r} to TOML")
        return repr(value)  # shortest round-tripping form; '1e-06' is valid TOML
    if isinstance(value, str):
        return json.dumps(value)  # JSON string escapes are valid TOML basic-string escapes
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    if isinstance(value, Mapping):
        return "{ " + ", ".join(f"{_toml_key(k)} = {_toml_value(v)}" for k, v in value.items()) + " }"
    raise ScenarioError(f"cannot write {type(value).__name__} {value!r} to TOML")


def dump_toml(data: Mapping, _prefix: str = "") -> str:
    """Write nested dicts as TOML: scalars first, then one ``[table]`` per sub-dict.

    Examples
    --------
    >>> print(dump_toml({"t_end": 5.0, "model": {"n": 3}}))
    t_end = 5.0
    <BLANKLINE>
    [model]
    n = 3
    <BLANKLINE>
    """
    lines = [f"{_toml_key(k)} = {_toml_value(v)}" for k, v in data.items() if not isinstance(v, Mapping)]
    text = "\n".join(lines) + ("\n" if lines else "")
    for k, v in data.items():
        if isinstance(v, Mapping):
            name = f"{_prefix}.{_toml_key(k)}" if _prefix else _toml_key(k)
            scalars = any(not isinstance(x, Mapping) for x in v.values()) or not v
            header = f"\n[{name}]\n" if scalars else ""
            text += header + dump_toml(v, name)
    return text
