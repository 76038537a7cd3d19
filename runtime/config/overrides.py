"""The ``--set KEY=VALUE`` language: text parsed into the keyword arguments of :meth:`Scenario.replace`.

The command line and Python take the same path: ``--set n=10 --set eta=1e-4``
is ``scenario.replace(n=10, eta=1e-4)``, so the two cannot disagree.

Examples
--------
>>> parse_overrides(["n=10", "model.basis=enriched", "L=[7.0, 7.1]"])
{'n': 10, 'model.basis': 'enriched', 'L': [7.0, 7.1]}
"""

from __future__ import annotations

import tomllib
from collections.abc import Iterable
from typing import Any

from .checks import ScenarioError
from .scenario import Scenario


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


def parse_overrides(overrides: Iterable[str]) -> dict[str, Any]:
    """``KEY=VALUE`` strings as a dict of parsed values (a later KEY wins, as a later ``--set`` does)."""
    out: dict[str, Any] = {}
    for item in overrides:
        key, sep, text = item.partition("=")
        key = key.strip()
        if not sep or not key:
            raise ScenarioError(f"override {item!r}: expected KEY=VALUE, e.g. n=10 or model.basis=enriched")
        out.pop(key, None)  # keep the order of the last mention
        out[key] = parse_value(text.strip())
    return out


def apply_overrides(scenario: Scenario, overrides: Iterable[str]) -> Scenario:
    """``scenario.replace`` with the parsed ``KEY=VALUE`` strings (the CLI's ``--set``).

    Examples
    --------
    >>> from cableswing.config.cases import load_case
    >>> load_case("paper-swing").replace(solver='dae', t_end=5).solver.method
    'dae'
    """
    return scenario.replace(**parse_overrides(overrides))
