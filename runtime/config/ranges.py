"""Study parameters: names that address scenario values, and their ranges (``RANGES.toml``).

A study parameter is one number that sets one or more scenario values:

=====================================  ===============================================
name                                   sets
=====================================  ===============================================
``m_c``, ``g``, ``joint_radius``       that model value
``I_xx``, ``I_yy``, ``I_zz``           that diagonal entry of ``model.I_c``
``rho``, ``L``, ``E``, ``A``, ``eta``  that value of every cable
``rho_<i>`` ... ``eta_<i>``            that value of cable i only
``sheave_m``                           every sheave's mass on every cable
``sheave_m_<i>``                       every sheave's mass on cable i
``sheave_m_<i>_<j>``, ``sheave_s_<i>_<j>``  sheave j of cable i (mass, position)
``amplitude``, ``frequency``, ...      that profile key of every actuator having it
``actuators.<NAME>.<key>``             that profile key of actuator NAME
``actuators.<NAME>.base.<key>``        that key of the base of actuator NAME's shaped
                                       profile (its sine's amplitude, say)
=====================================  ===============================================

A name that sets several values (``E``, ``sheave_m``, ``amplitude``) sets
them all to the sampled number, so it is refused where the scenario's values
differ (use the per-cable names instead). Two parameters may not set the
same value (``E`` with ``E_1``).

A ranges file has one table per parameter, with either ``low`` and
``high`` (SI units, as the scenario) or ``relative`` (``0.1``: +-10 % about
the scenario's value)::

    [E]
    relative = 0.1
    [m_c]
    low = 1.08e4
    high = 1.32e4
    ["actuators.A.amplitude"]
    relative = 0.1

Examples
--------
>>> from cableswing.config.cases import load_case
>>> sc = load_case("paper-swing")
>>> ps = parse_ranges({"E_1": {"relative": 0.1}, "I_xx": {"low": 1.4e5, "high": 1.6e5}}, sc)
>>> [(p.name, round(p.low / 1e11, 3), round(p.high / 1e11, 3)) for p in ps][:1]
[('E_1', 1.08, 1.32)]
>>> changes(sc, ps, [1.3e11, 1.5e5])
{'model.E': [130000000000.0, 120000000000.0, 120000000000.0, 120000000000.0], 'model.I_c': [150000.0, 148000.0, 8000.0]}
"""

from __future__ import annotations

import copy
import difflib
import re
import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

from .checks import ScenarioError, check_number
from .model_section import PER_CABLE
from .profiles import NUMERIC_PROFILE_KEYS
from .scenario import Scenario

SCALARS = ("m_c", "g", "joint_radius")
INERTIA = {"I_xx": 0, "I_yy": 1, "I_zz": 2}
SHEAVE_KEYS = ("sheave_m", "sheave_s")
RANGE_KEYS = ("low", "high", "relative")


class RangesError(ScenarioError):
    """A study parameter or its range is invalid; the message names it, the value and what is allowed."""


@dataclass(frozen=True)
class StudyParameter:
    """One sampled number: its name, uniform range [low, high] and the scenario's value."""

    name: str
    low: float
    high: float
    nominal: float


def allowed_names(sc: Scenario) -> str:
    """The parameter names a study of ``sc`` may use, as one line for error messages."""
    per, per_i = ", ".join(PER_CABLE), ", ".join(f"{k}_<i>" for k in PER_CABLE)
    acts = ", ".join(sc.actuators)
    return (
        f"{', '.join(SCALARS)}, {', '.join(INERTIA)}; {per} (all cables) or {per_i} (cable i = 1..{sc.model.m}); "
        f"sheave_m, sheave_m_<i>, sheave_m_<i>_<j>, sheave_s_<i>_<j>; profile keys "
        f"({', '.join(NUMERIC_PROFILE_KEYS)}), actuators.<NAME>.<key> or actuators.<NAME>.base.<key> "
        f"(NAME: {acts})"
    )


# -- the values a name addresses ----------------------------------------------------------------
# A slot is (key, index): key is a dotted scenario key, index a tuple into its (nested) list value.


def _values(sc: Scenario) -> dict[str, Any]:
    """The scenario values study parameters can set, in the nested form their overrides take."""
    vals: dict[str, Any] = {f"model.{k}": float(getattr(sc.model, k)) for k in SCALARS}
    vals.update({f"model.{k}": sc.model.per_cable(k) for k in PER_CABLE})
    inertia = sc.model.I_c
    vals["model.I_c"] = copy.deepcopy(inertia) if isinstance(inertia[0], list) else [float(v) for v in inertia]
    vals["model.sheave_m"], vals["model.sheave_s"] = sc.model.sheave_masses(), sc.model.sheave_positions()
    for act, cfg in sc.actuators.items():
        vals.update({f"actuators.{act}.{k}": float(cfg[k]) for k in NUMERIC_PROFILE_KEYS if k in cfg})
        base = cfg.get("base") if isinstance(cfg.get("base"), dict) else {}  # a shaped profile's base table
        vals.update({f"actuators.{act}.base.{k}": float(base[k]) for k in NUMERIC_PROFILE_KEYS if k in base})
    return vals


def _get(vals: dict, slot):
    key, index = slot
    v = vals[key]
    for i in index:
        v = v[i]
    return v


def _set(vals: dict, slot, value: float) -> None:
    key, index = slot
    if not index:
        vals[key] = value
        return
    node = vals[key]
    for i in index[:-1]:
        node = node[i]
    node[index[-1]] = value


def _index(sc: Scenario, name: str, text: str, size: int, what: str) -> int:
    i = int(text)
    if not 1 <= i <= size:
        raise RangesError(f"study parameter {name!r}: {what} {i} does not exist; allowed 1..{size}")
    return i - 1


def _sheave_slots(sc: Scenario, name: str, key: str, rest: list[str]) -> list:
    counts = sc.model.sheaves
    if key == "sheave_s" and len(rest) != 2:
        raise RangesError(
            f"study parameter {name!r}: sheave positions are addressed one at a time, as "
            f"sheave_s_<i>_<j> (cable i = 1..{sc.model.m}, sheave j)"
        )
    cables = [_index(sc, name, rest[0], sc.model.m, "cable")] if rest else range(sc.model.m)
    if len(rest) == 2:
        c = cables[0]
        return [(f"model.{key}", (c, _index(sc, name, rest[1], counts[c], f"sheave of cable {c + 1}")))]
    return [(f"model.{key}", (c, j)) for c in cables for j in range(counts[c])]


def _profile_slots(sc: Scenario, name: str) -> list:
    if name.startswith("actuators."):
        vals = _values(sc)
        if name not in vals:
            keys = {a: [k.split(".", 2)[2] for k in vals if k.startswith(f"actuators.{a}.")] for a in sc.actuators}
            raise RangesError(
                f"study parameter {name!r}: no such numeric profile key; actuators and their keys: "
                + "; ".join(f"{a}: {', '.join(ks) or '-'}" for a, ks in keys.items())
            )
        return [(name, ())]
    slots = [(f"actuators.{a}.{name}", ()) for a, cfg in sc.actuators.items() if name in cfg]
    if not slots:
        raise RangesError(
            f"study parameter {name!r}: no actuator's profile has it (actuators: "
            + ", ".join(f"{a}: {c['kind']}" for a, c in sc.actuators.items())
            + ")"
        )
    return slots


def slots(sc: Scenario, name: str) -> list:
    """The scenario values parameter ``name`` sets, as (dotted key, index) pairs; refuses unknown names."""
    if not isinstance(name, str):
        raise RangesError(f"study parameter {name!r}: expected a name. Allowed: {allowed_names(sc)}")
    if name in SCALARS:
        if name == "joint_radius" and sc.raw.get("model", {}).get("joints") is not None:
            raise RangesError(
                "study parameter 'joint_radius': this scenario gives model.joints explicitly, so "
                "joint_radius has no effect; drop the explicit joints to vary it"
            )
        return [(f"model.{name}", ())]
    if name in INERTIA:
        k = INERTIA[name]
        return [("model.I_c", (k, k) if isinstance(sc.model.I_c[0], list) else (k,))]
    if name in NUMERIC_PROFILE_KEYS or name.startswith("actuators."):
        return _profile_slots(sc, name)
    for key in (*SHEAVE_KEYS, *PER_CABLE):
        m = re.fullmatch(rf"{key}((?:_\d+)*)", name)
        if m:
            rest = m[1].split("_")[1:]
            if key in SHEAVE_KEYS:
                return _sheave_slots(sc, name, key, rest)
            if len(rest) <= 1:
                cables = [_index(sc, name, rest[0], sc.model.m, "cable")] if rest else range(sc.model.m)
                return [(f"model.{key}", (c,)) for c in cables]
    close = difflib.get_close_matches(name, [*SCALARS, *INERTIA, *PER_CABLE, *SHEAVE_KEYS, *NUMERIC_PROFILE_KEYS], n=2)
    hint = f"; did you mean {' or '.join(map(repr, close))}?" if close else ""
    raise RangesError(f"unknown study parameter {name!r}{hint} Allowed forms: {allowed_names(sc)}")


def nominal(sc: Scenario, name: str) -> float:
    """The scenario's value of parameter ``name``; refuses a name whose values differ.

    Examples
    --------
    >>> from cableswing.config.cases import load_case
    >>> nominal(load_case("paper-swing"), "sheave_m"), nominal(load_case("paper-swing"), "I_zz")
    (10.0, 8000.0)
    """
    vals = _values(sc)
    found = [_get(vals, s) for s in slots(sc, name)]
    if len(set(found)) > 1:
        raise RangesError(
            f"study parameter {name!r}: the scenario's values differ ({found}); one study parameter "
            "sets them all to one number: address them one by one (e.g. E_1, sheave_m_1_2)"
        )
    return float(found[0])


# -- overrides for a sample ---------------------------------------------------------------------


def changes(sc: Scenario, params: Sequence[StudyParameter], x: Sequence[float]) -> dict[str, Any]:
    """The :meth:`Scenario.replace` changes that give the scenario the parameter values ``x`` (one per parameter)."""
    vals = _values(sc)
    touched: list[str] = []
    for p, value in zip(params, x, strict=True):
        for slot in slots(sc, p.name):
            _set(vals, slot, float(value))
            touched += [slot[0]] if slot[0] not in touched else []
    return {key: vals[key] for key in touched}


def apply_sample(sc: Scenario, params: Sequence[StudyParameter], x: Sequence[float]) -> Scenario:
    """The scenario with the parameter values ``x`` (validated as any scenario)."""
    return sc.replace(**changes(sc, params, x))


# -- ranges -------------------------------------------------------------------------------------


def _bounds(sc: Scenario, name: str, spec: Any) -> tuple[float, float, float]:
    where = f"ranges [{name}]"
    if not isinstance(spec, Mapping):
        raise RangesError(f"{where} = {spec!r}: expected a table with low and high, or relative")
    unknown = [k for k in spec if k not in RANGE_KEYS]
    if unknown:
        raise RangesError(f"{where}: unknown key {unknown[0]!r}; allowed: low and high, or relative")
    nom = nominal(sc, name)
    if "relative" in spec:
        if "low" in spec or "high" in spec:
            raise RangesError(f"{where}: give low and high, or relative, not both")
        r = check_number(f"{where} relative", spec["relative"], low=0.0, low_open=True, error=RangesError)
        if nom == 0.0:
            raise RangesError(
                f"{where} relative = {r:g}: the scenario value is 0, so a relative range is empty; give low and high"
            )
        low, high = sorted((nom * (1 - r), nom * (1 + r)))
    elif "low" in spec and "high" in spec:
        low = check_number(f"{where} low", spec["low"], error=RangesError)
        high = check_number(f"{where} high", spec["high"], error=RangesError)
    else:
        raise RangesError(f"{where}: expected low and high, or relative (e.g. relative = 0.1 for +-10 %)")
    if not low < high:
        raise RangesError(f"{where}: low = {low:g} >= high = {high:g}; need low < high")
    return low, high, nom


def _check_disjoint(sc: Scenario, names: Sequence[str]) -> None:
    owner: dict = {}
    for name in names:
        for slot in slots(sc, name):
            if slot in owner:
                raise RangesError(
                    f"study parameters {owner[slot]!r} and {name!r} both set {slot[0]} "
                    f"{[i + 1 for i in slot[1]] or ''}; keep one of them"
                )
            owner[slot] = name


def _check_corners(sc: Scenario, params: Sequence[StudyParameter]) -> None:
    # the scenario's own validation is the one authority on allowed values; a uniform range is
    # allowed when both its ends are (the checks are intervals), each tried with the others nominal
    base = [p.nominal for p in params]
    for k, p in enumerate(params):
        for end in ("low", "high"):
            x = list(base)
            x[k] = getattr(p, end)
            try:
                apply_sample(sc, params, x)
            except ScenarioError as exc:
                raise RangesError(f"ranges [{p.name}] {end} = {x[k]:g} is not allowed: {exc}") from None


def parse_ranges(table: Mapping, sc: Scenario) -> list[StudyParameter]:
    """Validate a parsed ranges table against a scenario; the parameters in the table's order."""
    if not isinstance(table, Mapping) or not table:
        raise RangesError(f"ranges: expected one table per parameter, e.g. [E] relative = 0.1; got {table!r}")
    _check_disjoint(sc, list(table))
    params = [StudyParameter(name, *_bounds(sc, name, spec)) for name, spec in table.items()]
    _check_corners(sc, params)
    return params


def shipped_ranges() -> list[str]:
    """Names of the ranges files shipped with the cases (``cases/ranges/NAME.toml``).

    Examples
    --------
    >>> shipped_ranges()
    ['paper-swing']
    """
    folder = resources.files(__package__) / "cases" / "ranges"
    return sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".toml"))


def load_ranges(path: str | Path, sc: Scenario) -> list[StudyParameter]:
    """Read and validate a ranges TOML file (see the module docstring), or a shipped one by name.

    Examples
    --------
    >>> from cableswing.config.cases import load_case
    >>> [p.name for p in load_ranges("paper-swing", load_case("paper-swing"))][:3]
    ['m_c', 'I_xx', 'E']
    """
    path = Path(path)
    if not path.exists() and str(path) in shipped_ranges():
        path = resources.files(__package__) / "cases" / "ranges" / f"{path}.toml"
    try:
        table = tomllib.loads(path.read_text(encoding="utf-8"))
    except UnicodeDecodeError as exc:
        raise RangesError(
            f"ranges file {str(path)!r}: not UTF-8 text (byte {exc.start}); TOML files are UTF-8"
        ) from None
    except OSError as exc:
        raise RangesError(
            f"ranges file {str(path)!r}: cannot read ({exc.strerror}); shipped ranges: {', '.join(shipped_ranges())}"
        ) from None
    except tomllib.TOMLDecodeError as exc:
        raise RangesError(f"ranges file {str(path)!r}: invalid TOML ({exc})") from None
    try:
        return parse_ranges(table, sc)
    except RangesError as exc:
        raise RangesError(f"ranges file {str(path)!r}: {exc}") from None
