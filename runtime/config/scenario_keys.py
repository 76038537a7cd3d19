"""Which scenario value a key of :meth:`Scenario.replace` (and so of ``--set``) addresses.

Flat keys: any ``model`` or ``solver`` key, ``solver`` (= ``solver.method``),
``t_end``, ``name``, and a numeric profile key (``amplitude``, ...), which
sets it on every actuator whose profile has it. Dotted keys address
anything: ``model.n``, ``output.dir``, ``actuators.A.amplitude``,
``actuators.A.kind`` (which keeps only the keys the new kind accepts),
``actuators.A.base.amplitude`` (the base motion of a shaped profile),
``actuators.grouping``.

Everything here edits the raw scenario table; the caller validates the
result as a whole, so the order of the changes does not matter.
"""

from __future__ import annotations

import copy
from collections.abc import Mapping
from typing import Any

from .checks import ScenarioError, unknown_key_message
from .model_section import ModelSection, section_defaults
from .profiles import NUMERIC_PROFILE_KEYS, PROFILE_KEYS
from .sections import SolverSection

TOP_KEYS = ("name", "description", "t_end", "model", "actuators", "solver", "output")
MODEL_KEYS = tuple(section_defaults(ModelSection))
SOLVER_KEYS = tuple(section_defaults(SolverSection))
#: keys a change may use without a section
FLAT_KEYS = (*MODEL_KEYS, *SOLVER_KEYS, "solver", "t_end", "name", *NUMERIC_PROFILE_KEYS)


def set_key(raw: dict, actuators: Mapping[str, Mapping], key: str, value: Any) -> None:
    """Set ``key`` to ``value`` in the raw table ``raw``; ``actuators`` is the resolved explicit table."""
    for path in _paths(raw, actuators, key):
        _set_path(raw, path, value, key)


def _paths(raw: dict, actuators: Mapping[str, Mapping], key: str) -> list[tuple[str, ...]]:
    if "." in key:
        return [_dotted_path(raw, actuators, key)]
    if key == "solver":
        return [("solver", "method")]
    if key in ("t_end", "name"):
        return [(key,)]
    if key in MODEL_KEYS:
        return [("model", key)]
    if key in SOLVER_KEYS:
        return [("solver", key)]
    if key in NUMERIC_PROFILE_KEYS:
        names = [n for n, cfg in actuators.items() if key in cfg]
        if not names:
            kinds = ", ".join(f"{n}: {cfg['kind']}" for n, cfg in actuators.items())
            raise ScenarioError(
                f"override {key!r}: no actuator's profile has key {key!r} (actuators {kinds}); "
                f"kinds with it: {', '.join(k for k, ks in PROFILE_KEYS.items() if key in ks)}"
            )
        _materialize_actuators(raw, actuators)
        return [("actuators", n, key) for n in names]
    raise ScenarioError(
        unknown_key_message(key, FLAT_KEYS) + ", or a dotted key such as model.n, output.dir, actuators.A.amplitude"
    )


def _dotted_path(raw: dict, actuators: Mapping[str, Mapping], key: str) -> tuple[str, ...]:
    path = tuple(key.split("."))
    section = path[0]
    if section in ("model", "solver", "output"):
        if len(path) != 2:
            raise ScenarioError(f"override {key!r}: expected {section}.KEY")
        return path  # an unknown KEY is reported by the validation, with close matches
    if section == "actuators":
        if len(path) < 2 or len(path) > 4 or (len(path) == 4 and path[2] != "base"):
            raise ScenarioError(
                f"override {key!r}: expected actuators.NAME.KEY, actuators.NAME.base.KEY (of a shaped "
                "profile), actuators.grouping or actuators.profile.KEY"
            )
        if path[1] not in ("grouping", "profile"):
            _materialize_actuators(raw, actuators)
        return path
    raise ScenarioError(unknown_key_message(key, TOP_KEYS))


def _materialize_actuators(raw: dict, actuators: Mapping[str, Mapping]) -> None:
    # editing one actuator needs the explicit form, whatever the file used
    current = raw.get("actuators")
    if not (isinstance(current, dict) and current and "grouping" not in current and "profile" not in current):
        raw["actuators"] = copy.deepcopy(dict(actuators))


def _drop_keys_of_other_kinds(table: dict) -> None:
    # after `actuators.A.kind=sine` the paper's t_start would be an unknown key
    kind = table.get("kind")
    accepted = PROFILE_KEYS.get(kind, {}) if isinstance(kind, str) else {}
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
    if path[0] == "actuators" and path[-1] == "kind" and len(path) in (3, 4):
        _drop_keys_of_other_kinds(node)
