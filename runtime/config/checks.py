"""The checks every configuration value goes through, and the project's error for a bad one.

Each check returns the clean value or raises :class:`ScenarioError` (or the
subclass given as ``error``) with a message that names the full key
(``model.rho``, ``actuators.A.frequency``), the value and what is allowed;
unknown keys get the close matches ("did you mean") and the allowed list.

Examples
--------
>>> check_number("solver.rtol", 1e-6, low=0.0, low_open=True)
1e-06
>>> check_choice("model.basis", "enriched", ("paper", "enriched"))
'enriched'
>>> unknown_key_message("model.bassis", ["n", "basis"])
"unknown key 'model.bassis'; did you mean 'model.basis'? Allowed: n, basis"
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Iterable, Mapping
from typing import Any

from ..errors import CableswingError


class ScenarioError(CableswingError, ValueError):
    """Invalid input: the message names the key, the value and what is allowed."""


class ProfileError(ScenarioError):
    """An actuator profile or the actuator map is invalid; the message names the key."""


def is_number(value: Any) -> bool:
    # bool is an int subclass; `amplitude = true` is a typo, not a number
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def is_list(value: Any) -> bool:
    return isinstance(value, (list, tuple))


def join_key(prefix: str, key: str) -> str:
    return f"{prefix}.{key}" if prefix else key


def check_number(
    key: str,
    value: Any,
    *,
    low: float | None = None,
    high: float | None = None,
    low_open: bool = False,
    high_open: bool = False,
    error: type = ScenarioError,
) -> float:
    """``value`` as a finite float within the bounds (``*_open``: strict), or ``error`` naming ``key``.

    Examples
    --------
    >>> check_number("frequency", 2, low=0, low_open=True)
    2.0
    """
    if not is_number(value):
        raise error(f"{key} = {value!r}: expected a number, got {type(value).__name__}")
    value = float(value)
    if not math.isfinite(value):
        raise error(f"{key} = {value!r}: must be a finite number")
    too_low = low is not None and (value < low or (low_open and value == low))
    too_high = high is not None and (value > high or (high_open and value == high))
    if too_low or too_high:
        raise error(f"{key} = {value!r}: must be {_range_text(low, high, low_open, high_open)}")
    return value


def _range_text(low, high, low_open, high_open) -> str:
    parts = []
    if low is not None:
        parts.append(f"{'>' if low_open else '>='} {low:g}")
    if high is not None:
        parts.append(f"{'<' if high_open else '<='} {high:g}")
    return " and ".join(parts)


def check_integer(key: str, value: Any, low: int = 1, error: type = ScenarioError, high: int | None = None) -> int:
    if not isinstance(value, int) or isinstance(value, bool):
        raise error(f"{key} = {value!r}: expected an integer, got {type(value).__name__}")
    if value < low or (high is not None and value > high):
        limits = f">= {low}" if high is None else f"from {low} to {high}"
        raise error(f"{key} = {value!r}: must be an integer {limits}")
    return value


def check_choice(key: str, value: Any, allowed: Iterable[str], error: type = ScenarioError) -> str:
    allowed = tuple(allowed)
    if value not in allowed:
        close = difflib.get_close_matches(str(value), allowed, n=1) if isinstance(value, str) else []
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        raise error(f"{key} = {value!r}{hint}: allowed values are {', '.join(map(repr, allowed))}")
    return value


def check_boolean(key: str, value: Any, error: type = ScenarioError) -> bool:
    if not isinstance(value, bool):
        raise error(f"{key} = {value!r}: expected true or false")
    return value


def check_type(key: str, value: Any, kind: type | tuple, what: str, error: type = ScenarioError):
    if not isinstance(value, kind):
        raise error(f"{key} = {value!r}: expected {what}, got {type(value).__name__}")
    return value


def check_string(key: str, value: Any, error: type = ScenarioError) -> str:
    return check_type(key, value, str, "a string", error)


def check_table(key: str, value: Any, error: type = ScenarioError) -> Mapping:
    return check_type(key, value, Mapping, "a table", error)


def unknown_key_message(key: str, allowed: Iterable[str]) -> str:
    """Message for an unknown key, with close matches and the allowed list."""
    allowed = list(allowed)
    short = key.rsplit(".", 1)[-1]
    close = difflib.get_close_matches(short, allowed, n=3, cutoff=0.6)
    prefix = key[: len(key) - len(short)]
    hint = f"; did you mean {' or '.join(repr(prefix + c) for c in close)}?" if close else ""
    return f"unknown key {key!r}{hint} Allowed: {', '.join(allowed)}"


def check_keys(section: str, table: Mapping, allowed: Iterable[str], error: type = ScenarioError) -> None:
    """Refuse any key of ``table`` not in ``allowed``; ``section`` prefixes it in the message."""
    allowed = list(allowed)
    for key in table:
        if key not in allowed:
            raise error(unknown_key_message(join_key(section, key), allowed))
