"""The parameter vector of a generated model, from a model section and the model's manifest.

The manifest lists the model's parameters in the order its functions take
them, each with its ``quantity`` (``rho``, ``sheave_s``, ``I_xy``, ...) and,
where it has one, its ``cable`` and ``sheave`` (1-based). This module maps
each entry to the scenario's value; it never builds a parameter name.

Examples
--------
>>> from cableswing.config.model_section import resolve_model
>>> entries = [{"quantity": "m_c"}, {"quantity": "L", "cable": 2}, {"quantity": "sheave_s", "cable": 1, "sheave": 3}]
>>> parameter_vector(resolve_model({"L": [7.0, 7.1, 7.2, 7.3]}), entries, strict=False).tolist()
[12000.0, 7.1, 5.42]
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence

import numpy as np

from .checks import ScenarioError, unknown_key_message
from .model_section import PER_CABLE, ModelSection

_INERTIA = {"I_xx": (0, 0), "I_yy": (1, 1), "I_zz": (2, 2), "I_xy": (0, 1), "I_xz": (0, 2), "I_yz": (1, 2)}
_JOINT = {"joint_x": 0, "joint_y": 1, "joint_z": 2}


def _quantities(ms: ModelSection) -> dict[str, Callable[[int, int], float]]:
    """quantity -> value(cable index, sheave index), 0-based."""
    inertia, joints = ms.inertia, ms.joint_positions
    sheave_s, sheave_m = ms.sheave_positions(), ms.sheave_masses()
    out: dict[str, Callable[[int, int], float]] = {"g": lambda i, j: ms.g, "m_c": lambda i, j: ms.m_c}
    out.update({q: (lambda i, j, rc=rc: inertia[rc]) for q, rc in _INERTIA.items()})
    per_cable = {q: ms.per_cable(q) for q in PER_CABLE}
    out.update({q: (lambda i, j, q=q: per_cable[q][i]) for q in PER_CABLE})
    out.update({q: (lambda i, j, k=k: joints[i, k]) for q, k in _JOINT.items()})
    out["sheave_s"] = lambda i, j: sheave_s[i][j]
    out["sheave_m"] = lambda i, j: sheave_m[i][j]
    return out


def parameter_vector(ms: ModelSection, entries: Sequence[Mapping], *, strict: bool = True) -> np.ndarray:
    """The values of the manifest parameter ``entries``, in their order.

    Parameters
    ----------
    ms : ModelSection
        The scenario's model section.
    entries : sequence of mapping
        The manifest's parameter entries: ``quantity``, optional ``cable`` and ``sheave``.
    strict : bool
        Also require the entries to cover exactly the scenario's cables and sheaves (a model
        generated for another topology is refused).

    Raises
    ------
    ScenarioError
        A quantity the scenario does not define, or a cable or sheave it does not have.
    """
    values = _quantities(ms)
    if strict:
        _check_topology(ms, entries)
    out = []
    for e in entries:
        q = e.get("quantity")
        if q not in values:
            raise ScenarioError(
                "model parameter "
                + unknown_key_message(str(q), list(values)).removeprefix("unknown key ")
                + ": the model was generated for other parameters than this runtime knows"
            )
        cable, sheave = e.get("cable", 1) - 1, e.get("sheave", 1) - 1
        if not (0 <= cable < ms.m and (("sheave" not in e) or 0 <= sheave < ms.sheaves[cable])):
            raise ScenarioError(
                f"model parameter {e.get('name', q)!r} (cable {cable + 1}, sheave {sheave + 1}) does "
                f"not exist in this scenario (m = {ms.m} cables, sheaves {ms.sheaves})"
            )
        out.append(float(values[q](cable, sheave)))
    return np.array(out, float)


def _check_topology(ms: ModelSection, entries: Sequence[Mapping]) -> None:
    sheaves = [0] * max([ms.m, *[e.get("cable", 0) for e in entries]])
    for e in entries:
        if "sheave" in e:
            sheaves[e["cable"] - 1] = max(sheaves[e["cable"] - 1], e["sheave"])
    if tuple(sheaves) != ms.sheaves:
        raise ScenarioError(
            f"the model has cables with {tuple(sheaves)} sheaves, this scenario {ms.sheaves} "
            "(model.cables, model.sheaves_per_cable): it was generated for another topology"
        )
