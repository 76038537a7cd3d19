"""The ``[model]`` section: the rig's structure and parameters, checked, with their defaults.

:class:`ModelSection` is the one place that says what a model key means and
what it defaults to (the paper's rig, docs/model.md section 8); its
methods give the per-cable and per-sheave values in the form the parameter
vector needs.

Examples
--------
>>> ms = resolve_model({"n": 4, "L": [7.0, 7.1, 7.2, 7.3]})
>>> ms.n, ms.per_cable("L")[3], ms.sheaves
(4, 7.3, (3, 3, 3, 3))
>>> [(ms.basis, ms.n) for ms in (resolve_model({}), resolve_model({"basis": "paper"}))]
[('enriched', 1), ('paper', 10)]
>>> resolve_model({"n": 0})
Traceback (most recent call last):
...
cableswing.config.checks.ScenarioError: model.n = 0: must be an integer from 1 to 1000
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import MISSING, dataclass, field, fields
from functools import lru_cache
from typing import Any

import numpy as np

from .checks import ScenarioError, check_choice, check_integer, check_keys, check_number, check_table, is_list
from .read_only import freeze
from .solver_paths import check_combination

BASES = ("paper", "enriched")
#: model.n where a scenario does not give it, by basis. The enriched basis holds the cables' static shape
#: exactly at any n, so n = 1 already has the platform frequencies right where the paper basis's are off
#: (`cableswing converge --case paper-swing --modes 1,10 --no-simulate` prints both against the exact values),
#: and it gives the converged tensions soonest: benchmarks/default_model.py times every basis, n and rtol on
#: paper-swing (20 s) against the converged model. The true errors on the shipped rigs are kept in
#: benchmarks/error_estimate_table.json (`true_N`): on paper-swing with eta = 1e-4 s, 0.94 N for enriched n = 1
#: and 3300 N for the paper basis at n = 10, its platform-frequency error drifting out of phase. The paper
#: basis keeps the paper's n = 10 (paper-swing reproduces the paper).
DEFAULT_N = {"enriched": 1, "paper": 10}
DEFAULT_BASIS = "enriched"
CONSTRAINTS = ("linear", "exact")
#: "condensed": the cables follow pose and l through their static response (core/condensed.py)
REDUCTIONS = ("none", "condensed")
#: joint_radius default; joints are spread evenly on this circle from 45 degrees
JOINT_RADIUS = 2.07
#: a sanity bound, far above any rig (the paper's has 4 cables; cable robots 6 to 12) and any generated model
#: (generation takes minutes at n = 100): beyond them the input is a typo, not a rig
MAX_CABLES, MAX_MODES, MAX_SHEAVES = 64, 1000, 64
#: per-cable scalar quantities: key -> (lower bound, open?)
PER_CABLE = {"rho": (0.0, True), "L": (0.0, True), "E": (0.0, True), "A": (0.0, True), "eta": (0.0, False)}


def section_defaults(cls: type) -> dict[str, Any]:
    """key -> default of a section dataclass, in field order (the keys its table may hold)."""
    return {f.name: (f.default_factory() if f.default is MISSING else f.default) for f in fields(cls)}


@dataclass(frozen=True)
class ModelSection:
    """The rig: structure (n, basis, constraint, cables, sheaves) and parameters, SI units.

    Per-cable keys (rho, L, E, A, eta) hold one number for all cables or a
    list with one per cable; sheave keys a list for every cable or one list
    per cable; ``I_c`` three diagonal entries or a 3 x 3 tensor; ``joints``
    None (evenly on the ``joint_radius`` circle) or m points [x, y, z].
    """

    n: int = DEFAULT_N["enriched"]  # modes per cable; if not given, DEFAULT_N of the basis
    basis: str = DEFAULT_BASIS  # "paper" | "enriched": enriched reaches the converged tensions soonest (DEFAULT_N)
    constraint: str = "linear"  # "linear" | "exact"
    cables: int = 4
    sheaves_per_cable: Any = 3
    rho: Any = 0.9753  # kg/m
    L: Any = 7.19  # m, material length
    E: Any = 1.2e11  # Pa (the paper's 1.2e5 MPa)
    A: Any = 2.01e-4  # m^2
    g: float = 10.0  # m/s^2
    m_c: float = 1.2e4  # kg
    I_c: Any = field(default_factory=lambda: [1.48e5, 1.48e5, 0.08e5])  # kg m^2, diagonal
    sheave_s: Any = field(default_factory=lambda: [2.0, 4.8, 5.42])  # m along the path from the actuator end
    sheave_m: Any = field(default_factory=lambda: [10.0, 10.0, 10.0])  # kg equivalent mass
    joint_radius: float = JOINT_RADIUS  # m
    joints: Any = None  # None: evenly on the joint_radius circle
    eta: Any = 0.0  # s, Kelvin-Voigt retardation time
    reduction: str = "none"  # "none" | "condensed"
    breaking_load: Any = None  # N, per cable; None: no safety factors are reported

    @property
    def m(self) -> int:
        """Number of cables."""
        return self.cables

    @property
    def sheaves(self) -> tuple[int, ...]:
        """Number of sheaves on each cable."""
        spc = self.sheaves_per_cable
        return tuple(spc) if is_list(spc) else (spc,) * self.m

    def per_cable(self, key: str) -> list[float]:
        """``rho``, ``L``, ``E``, ``A`` or ``eta`` for each cable (a list of m floats)."""
        if key not in PER_CABLE:
            raise ScenarioError(f"per_cable({key!r}): allowed keys are {', '.join(PER_CABLE)}")
        return [float(v) for v in _expand(getattr(self, key), self.m)]

    def breaking_loads(self) -> list[float] | None:
        """Each cable's minimum breaking load [N], or None where none is given."""
        return None if self.breaking_load is None else [float(v) for v in _expand(self.breaking_load, self.m)]

    def sheave_positions(self) -> list[list[float]]:
        """Sheave positions s_ij in m, one list per cable."""
        return self._sheave_lists(self.sheave_s)

    def sheave_masses(self) -> list[list[float]]:
        """Sheave equivalent masses m_ij in kg, one list per cable."""
        return self._sheave_lists(self.sheave_m)

    def _sheave_lists(self, value) -> list[list[float]]:
        if not is_list(value):
            return [[float(value)] * n for n in self.sheaves]
        if all(is_list(v) for v in value):
            return [[float(x) for x in v] for v in value]
        return [[float(x) for x in value] for _ in range(self.m)]

    @property
    def inertia(self) -> np.ndarray:
        """Platform inertia tensor I_c in body axes, 3x3, kg m^2."""
        value = self.I_c
        return np.array(value, float) if is_list(value[0]) else np.diag(np.array(value, float))

    @property
    def joint_positions(self) -> np.ndarray:
        """Joint positions b_i in the body frame, shape (m, 3), m."""
        return np.array(self.joints, float)

    def spec(self) -> dict:
        """The structural choices a generated model is keyed by."""
        return {"n": self.n, "basis": self.basis, "constraint": self.constraint, "sheaves": self.sheaves}


def _number(key, value, **bounds) -> float:
    return check_number(key, value, **bounds)


def resolve_model(raw: Mapping) -> ModelSection:
    """The ``[model]`` table, checked, with the defaults filled in."""
    defaults = section_defaults(ModelSection)
    check_keys("model", check_table("model", raw), defaults)
    cfg = {**defaults, **raw}
    basis = check_choice("model.basis", cfg["basis"], BASES)
    out: dict[str, Any] = {
        "n": check_integer("model.n", cfg["n"] if "n" in raw else DEFAULT_N[basis], high=MAX_MODES),
        "basis": basis,
        "constraint": check_choice("model.constraint", cfg["constraint"], CONSTRAINTS),
        "cables": check_integer("model.cables", cfg["cables"], high=MAX_CABLES),
        "reduction": check_choice("model.reduction", cfg["reduction"], REDUCTIONS),
    }
    check_combination(reduction=out["reduction"], constraint=out["constraint"])
    m = out["cables"]
    for key, (low, open_) in PER_CABLE.items():
        out[key] = _per_cable(f"model.{key}", cfg[key], m, low=low, low_open=open_)
    out["breaking_load"] = (
        None
        if cfg["breaking_load"] is None
        else _per_cable("model.breaking_load", cfg["breaking_load"], m, low=0.0, low_open=True)
    )
    # the taut-cable model hangs the platform on its cables: without gravity nothing loads them (statics singular)
    out["g"] = _number("model.g", cfg["g"], low=0.0, low_open=True)
    out["m_c"] = _number("model.m_c", cfg["m_c"], low=0.0, low_open=True)
    out["I_c"] = _inertia("model.I_c", cfg["I_c"])
    counts = _sheave_counts(raw, cfg, m)
    out["sheaves_per_cable"] = counts[0] if len(set(counts)) == 1 else list(counts)
    lengths = _expand(out["L"], m)
    out["sheave_s"] = _sheave_positions(cfg["sheave_s"], counts, lengths)
    sheave_m = cfg["sheave_m"] if "sheave_m" in raw else _default_sheave_masses(counts, defaults["sheave_m"])
    out["sheave_m"] = _sheave_masses(sheave_m, counts)
    out["joint_radius"] = _number("model.joint_radius", cfg["joint_radius"], low=0.0, low_open=True)
    out["joints"] = (
        _joints("model.joints", cfg["joints"], m)
        if cfg["joints"] is not None
        else default_joints(m, out["joint_radius"])
    )
    _check_taut_equilibrium(out["joints"])
    return ModelSection(**{key: freeze(out[key]) for key in defaults})


def _check_taut_equilibrium(joints: list[list[float]]) -> None:
    """Refuse a layout on which no static equilibrium has every cable taut.

    In the static state the cables hang vertically from their exit points, so their tensions T_i >= 0 must
    balance the weight and its moments: sum T_i = m_c g, sum T_i (x_i, y_i) = 0. That has a solution with
    every T_i > 0 exactly when the centroid lies strictly inside the convex hull of the joints seen from
    above (for two cables: strictly between them on their line). Solved as the linear programme "largest
    smallest tension" for a unit weight. Without this check Newton's method found no statics and said why
    only vaguely (collinear joints off the centroid, a joint on the hull's edge).
    """
    b = np.asarray(joints, float)[:, :2]
    shape = np.round(b / max(float(np.abs(b).max()), 1e-300), 12)  # the answer does not depend on the size
    if not _taut_layout(tuple(map(tuple, shape.tolist()))):
        raise ScenarioError(
            f"model.joints = {np.round(np.asarray(joints, float), 6).tolist()}: no static equilibrium has every "
            "cable taut, because the platform's centroid (x = y = 0) is not strictly inside the joints' outline "
            "seen from above (for two cables: strictly between them); move the joints around the centroid"
        )


# a study or a gradient validates the same layout, perhaps scaled (joint_radius), once per run: solved once per
# shape, the programme leaves each run's scenario checks the time that
# `.venv/bin/python benchmarks/study_bench.py --quick` prints as "apply_sample (scenario checks)" (ms per run)
@lru_cache(maxsize=64)
def _taut_layout(shape: tuple[tuple[float, float], ...]) -> bool:
    from scipy.optimize import linprog

    b = np.asarray(shape, float)
    m = len(b)
    A_eq = np.vstack([np.r_[np.ones(m), 0.0], np.c_[b.T, np.zeros(2)]])
    A_ub = np.c_[-np.eye(m), np.ones(m)]  # t <= T_i
    res = linprog(
        np.r_[np.zeros(m), -1.0],
        A_ub=A_ub,
        b_ub=np.zeros(m),
        A_eq=A_eq,
        b_eq=[1.0, 0.0, 0.0],
        bounds=[(0, None)] * m + [(0, 1)],
        method="highs",
    )
    return res.status == 0 and -res.fun >= 1e-9


def _expand(value, m: int) -> list:
    return list(value) if is_list(value) else [value] * m


def _per_cable(key: str, value, m: int, **bounds) -> float | list[float]:
    """One number for all cables, or a list with one per cable."""
    if is_list(value):
        if len(value) != m:
            raise ScenarioError(
                f"{key} = {list(value)!r}: expected one number for all cables or a list of "
                f"{m} (model.cables), got {len(value)} entries"
            )
        return [_number(f"{key}[{i}]", v, **bounds) for i, v in enumerate(value)]
    return _number(key, value, **bounds)


def _inertia(key: str, value) -> list:
    """Three positive diagonal entries, or a full symmetric positive definite 3x3."""
    if not is_list(value) or len(value) != 3:
        raise ScenarioError(f"{key} = {value!r}: expected 3 diagonal entries [xx, yy, zz] or a 3x3 nested list")
    if all(is_list(row) for row in value):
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
            raise ScenarioError(
                f"{key} = {rows!r}: the inertia tensor must be positive definite (eigenvalues {eig.tolist()})"
            )
        return rows
    if any(is_list(row) for row in value):
        raise ScenarioError(f"{key} = {value!r}: mix of numbers and rows; give [xx, yy, zz] or a 3x3 nested list")
    return [_number(f"{key}[{i}]", v, low=0.0, low_open=True) for i, v in enumerate(value)]


def _sheave_counts(raw: Mapping, cfg: Mapping, m: int) -> tuple[int, ...]:
    key = "model.sheaves_per_cable"
    if "sheaves_per_cable" not in raw and "sheave_s" in raw and is_list(raw["sheave_s"]):
        # the positions say how many sheaves there are; don't make the user repeat it
        s = raw["sheave_s"]
        counts = [len(x) if is_list(x) else None for x in s]
        if s and all(c is not None for c in counts):
            if len(counts) != m:
                raise ScenarioError(
                    f"model.sheave_s: a list of lists needs one list per cable ({m}), got {len(counts)}"
                )
            return tuple(counts)
        return (len(s),) * m
    value = cfg["sheaves_per_cable"]
    if is_list(value):
        if len(value) != m:
            raise ScenarioError(f"{key} = {list(value)!r}: expected one integer or a list of {m} (model.cables)")
        return tuple(check_integer(f"{key}[{i}]", v, high=MAX_SHEAVES) for i, v in enumerate(value))
    return (check_integer(key, value, high=MAX_SHEAVES),) * m


def _per_cable_lists(key: str, value, counts: tuple[int, ...]) -> list[list]:
    """A flat list (same for every cable) or a list of per-cable lists, checked against counts."""
    m = len(counts)
    if not is_list(value) or not value:
        raise ScenarioError(f"{key} = {value!r}: expected a list (same for all cables) or a list of {m} lists")
    nested = [is_list(v) for v in value]
    if all(nested):
        if len(value) != m:
            raise ScenarioError(
                f"{key}: a list of lists needs one list per cable ({m}, model.cables), got {len(value)}"
            )
        lists = [list(v) for v in value]
    elif any(nested):
        raise ScenarioError(f"{key} = {value!r}: mix of numbers and lists; give one flat list or one list per cable")
    else:
        lists = [list(value)] * m
    for i, (lst, n) in enumerate(zip(lists, counts), start=1):
        if len(lst) != n:
            raise ScenarioError(
                f"{key} = {value!r}: cable {i} has {n} sheaves (model.sheaves_per_cable) but "
                f"{len(lst)} entries; give one entry per sheave"
            )
    return lists


def _sheave_positions(value, counts, lengths) -> list:
    key = "model.sheave_s"
    lists = _per_cable_lists(key, value, counts)
    for i, (lst, length) in enumerate(zip(lists, lengths), start=1):
        for j, s in enumerate(lst):
            s = _number(f"{key} (cable {i}, sheave {j + 1})", s)
            if not 0.0 < s < length:
                raise ScenarioError(
                    f"{key} = {value!r}: cable {i}, sheave {j + 1} at {s} m must lie in (0, L) = (0, {length}) m"
                )
            lst[j] = s
        if any(b <= a for a, b in zip(lst, lst[1:])):
            raise ScenarioError(f"{key} = {value!r}: cable {i}'s sheave positions must be strictly increasing")
    return _compact(lists)


def _default_sheave_masses(counts, default: list) -> list:
    return _compact([[default[0]] * n for n in counts])


def _sheave_masses(value, counts) -> list:
    key = "model.sheave_m"
    if not is_list(value):
        # one mass for every sheave; resolved to lists so the result shows each sheave's mass
        return _compact([[_number(key, value, low=0.0)] * n for n in counts])
    lists = _per_cable_lists(key, value, counts)
    return _compact(
        [
            [_number(f"{key} (cable {i}, sheave {j})", v, low=0.0) for j, v in enumerate(lst, start=1)]
            for i, lst in enumerate(lists, start=1)
        ]
    )


def _compact(lists: list[list]) -> list:
    # the same list on every cable is written once, as the user would
    return list(lists[0]) if all(lst == lists[0] for lst in lists) else [list(x) for x in lists]


def _joints(key: str, value, m: int) -> list[list[float]]:
    if not is_list(value) or len(value) != m:
        raise ScenarioError(f"{key} = {value!r}: expected {m} (model.cables) joints [x, y, z] in m")
    out = []
    for i, b in enumerate(value, start=1):
        if not is_list(b) or len(b) != 3:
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
