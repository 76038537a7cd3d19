"""Which actuator drives which cable: the actuator map and the l, v, a of every cable.

Built from the ``[actuators]`` table of a scenario (:func:`actuation_from_config`),
in the explicit form or the ``grouping`` shorthand, or from the paper's
cases (:func:`paper_actuation`, :func:`fig9_actuation`).

Examples
--------
>>> act = paper_actuation()
>>> l, v, a = act.function()(1.0)
>>> [round(float(x), 6) for x in l.full().ravel()]
[0.041888, 0.041888, 0.0, 0.0]
"""

from __future__ import annotations

import string
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import casadi as ca
import numpy as np

from .checks import ProfileError, unknown_key_message
from .profiles import Constant, Paper, Profile, Sine, profile_from_config


class Actuation:
    """Which actuator drives which cable, and the resulting l, v, a of every cable.

    Every cable 1..m must be driven by exactly one actuator. A cable no
    actuator covers is an error (there is no silent hold): give it an
    actuator with ``kind = "constant"`` to hold it.

    Parameters
    ----------
    profiles : dict of str -> Profile
        Actuator name -> its profile.
    cables : dict of str -> list of int
        Actuator name -> the 1-based cable numbers it drives.
    m : int
        Number of cables.

    Examples
    --------
    >>> act = Actuation({"A": Constant(0.1)}, {"A": [1, 2]}, m=2)
    >>> act.cable_actuator
    ('A', 'A')
    >>> act.function()(0.0)[0].full().ravel().tolist()
    [0.1, 0.1]
    """

    def __init__(self, profiles: Mapping[str, Profile], cables: Mapping[str, list[int]], m: int):
        if not isinstance(m, int) or isinstance(m, bool) or m < 1:
            raise ProfileError(f"m = {m!r}: the number of cables must be an integer >= 1")
        if set(profiles) != set(cables):
            raise ProfileError(f"actuators with a profile {sorted(profiles)} and with cables {sorted(cables)} differ")
        self.m = m
        self.profiles = dict(profiles)
        self.cables = {name: tuple(_check_cables(f"actuators.{name}.cables", c, m)) for name, c in cables.items()}
        self.cable_actuator = self._assign()
        self._function: ca.Function | None = None

    def _assign(self) -> tuple[str, ...]:
        owner: dict[int, str] = {}
        for name, cabs in self.cables.items():
            for c in cabs:
                if c in owner:
                    raise ProfileError(
                        f"cable {c} is driven by both actuator {owner[c]!r} and {name!r}; "
                        "each cable needs exactly one actuator"
                    )
                owner[c] = name
        missing = [c for c in range(1, self.m + 1) if c not in owner]
        if missing:
            raise ProfileError(
                f"cables {missing} are driven by no actuator; to hold them still add e.g. "
                f'[actuators.hold] cables = {missing}, kind = "constant", value = 0.0'
            )
        return tuple(owner[c] for c in range(1, self.m + 1))

    def profile_of(self, cable: int) -> Profile:
        """Profile driving the 1-based ``cable``."""
        return self.profiles[self.cable_actuator[cable - 1]]

    def function(self) -> ca.Function:
        """``ca.Function('actuation', [t], [l, v, a])``, each output an m-vector (m, 1)."""
        if self._function is None:
            self._function = self.function_of(self.profiles)
        return self._function

    def function_of(self, profiles: Mapping[str, Profile], params: ca.SX | None = None) -> ca.Function:
        """``t -> (l, v, a)`` with other ``profiles`` (by actuator) whose fields may be the symbols ``params``,
        which become a second input ``theta`` (for derivatives with respect to profile parameters)."""
        t = ca.SX.sym("t")
        per_actuator = {name: ca.SX(p.position(t)) for name, p in profiles.items()}
        l = ca.vertcat(*[per_actuator[name] for name in self.cable_actuator])
        v = ca.jacobian(l, t)
        a = ca.jacobian(v, t)
        ins, names = ([t], ["t"]) if params is None else ([t, params], ["t", "theta"])
        return ca.Function("actuation", ins, [l, v, a], names, ["l", "v", "a"])

    def evaluate(self, times) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """l, v, a at an array of times, each of shape (len(times), m).

        Examples
        --------
        >>> l, v, a = paper_actuation().evaluate([0.0, 0.5])
        >>> l.shape
        (2, 4)
        """
        times = np.atleast_1d(np.asarray(times, float))
        out = self.function().map(len(times))(times.reshape(1, -1))
        return tuple(np.asarray(x).T for x in out)

    def breakpoints(self, t_end: float) -> tuple[float, ...]:
        """Sorted union of the actuators' breakpoints in (0, t_end)."""
        return tuple(sorted({b for p in self.profiles.values() for b in p.breakpoints(t_end)}))

    def config(self) -> dict:
        """Explicit ``actuators`` table: name -> {cables, kind, parameters}."""
        return {name: {"cables": list(self.cables[name]), **p.config()} for name, p in self.profiles.items()}

    def describe(self) -> dict:
        """JSON-able description for result metadata."""
        return {
            "m": self.m,
            "cable_actuator": list(self.cable_actuator),
            "actuators": {
                name: {"cables": list(self.cables[name]), **p.describe()} for name, p in self.profiles.items()
            },
        }


def _check_cables(key: str, cables: Any, m: int) -> list[int]:
    if not isinstance(cables, (list, tuple)) or not cables:
        raise ProfileError(f"{key} = {cables!r}: expected a non-empty list of cable numbers 1..{m}")
    for c in cables:
        if not isinstance(c, int) or isinstance(c, bool) or not 1 <= c <= m:
            raise ProfileError(f"{key} = {list(cables)!r}: cable numbers must be integers 1..{m}, got {c!r}")
    if len(set(cables)) != len(cables):
        raise ProfileError(f"{key} = {list(cables)!r}: a cable is listed twice")
    return list(cables)


def group_name(k: int) -> str:
    """Letter name of the k-th (0-based) pair: A..Z, then AA, AB, ...

    Examples
    --------
    >>> [group_name(k) for k in (0, 1, 25, 26)]
    ['A', 'B', 'Z', 'AA']
    """
    letters = string.ascii_uppercase
    name = ""
    k += 1
    while k:
        k, r = divmod(k - 1, 26)
        name = letters[r] + name
    return name


def default_groups(m: int, grouping: str) -> dict[str, list[int]]:
    """Actuator -> cables for the shorthand groupings.

    ``"pairs"``: A drives cables 1, 2; B drives 3, 4; ... (m must be even).
    ``"each"``: actuators "1".."m", each driving its own cable.

    Examples
    --------
    >>> default_groups(4, "pairs")
    {'A': [1, 2], 'B': [3, 4]}
    >>> default_groups(2, "each")
    {'1': [1], '2': [2]}
    """
    if grouping == "pairs":
        if m % 2:
            raise ProfileError(
                f"grouping = 'pairs' needs an even number of cables, got m = {m}; "
                "use grouping = 'each' or list the actuators explicitly"
            )
        return {group_name(k): [2 * k + 1, 2 * k + 2] for k in range(m // 2)}
    if grouping == "each":
        return {str(c): [c] for c in range(1, m + 1)}
    raise ProfileError(f"grouping = {grouping!r}: allowed values are 'pairs', 'each'")


def paper_actuation(m: int = 4) -> Actuation:
    """The paper's swing: actuator A (cables 1, 2) runs the paper profile, all other pairs hold l = 0.

    Examples
    --------
    >>> paper_actuation().cable_actuator
    ('A', 'A', 'B', 'B')
    """
    groups = default_groups(m, "pairs")
    profiles = {name: (Paper() if name == "A" else Constant(0.0)) for name in groups}
    return Actuation(profiles, groups, m)


def fig9_actuation(m: int = 4) -> Actuation:
    """The paper's Figure 9 case: every cable its own actuator, l = 0.01 sin(pi t).

    Examples
    --------
    >>> fig9_actuation().profile_of(3)
    Sine(amplitude=0.01, frequency=0.5, phase=0.0, offset=0.0)
    """
    groups = default_groups(m, "each")
    return Actuation({name: Sine(amplitude=0.01, frequency=0.5) for name in groups}, groups, m)


def actuation_from_config(
    cfg: Mapping[str, Any], m: int, base_dir: Path | None = None, *, key_prefix: str = "actuators"
) -> Actuation:
    """Build an :class:`Actuation` from an ``actuators`` table.

    Two forms are accepted:

    - explicit: ``{NAME: {"cables": [...], "kind": ..., **params}, ...}``;
    - shorthand: ``{"grouping": "pairs" | "each", "profile": {"kind": ..., ...}}``,
      the same profile for every group of :func:`default_groups`.

    Examples
    --------
    >>> cfg = {"A": {"cables": [1, 2], "kind": "paper", "amplitude": 0.2},
    ...        "B": {"cables": [3, 4], "kind": "constant"}}
    >>> actuation_from_config(cfg, 4).breakpoints(20.0)
    (1.0,)
    >>> actuation_from_config({"grouping": "each", "profile": {"kind": "constant"}}, 2).cable_actuator
    ('1', '2')
    """
    if not isinstance(cfg, Mapping) or not cfg:
        raise ProfileError(f"{key_prefix} = {cfg!r}: expected a table of actuators, or grouping + profile")
    if "grouping" in cfg or "profile" in cfg:
        return _grouped_actuation(cfg, m, base_dir, key_prefix)
    profiles, cables = {}, {}
    for name, sub in cfg.items():
        where = f"{key_prefix}.{name}"
        if not isinstance(sub, Mapping):
            raise ProfileError(f"{where} = {sub!r}: expected a table with keys cables, kind, ...")
        if "cables" not in sub:
            raise ProfileError(f"{where}.cables is missing: list the 1-based cables actuator {name!r} drives")
        cables[name] = _check_cables(f"{where}.cables", sub["cables"], m)
        profiles[name] = profile_from_config(
            {k: v for k, v in sub.items() if k != "cables"}, base_dir, key_prefix=where
        )
    return Actuation(profiles, cables, m)


def _grouped_actuation(cfg: Mapping, m: int, base_dir: Path | None, key_prefix: str) -> Actuation:
    for key in cfg:
        if key not in ("grouping", "profile"):
            raise ProfileError(
                unknown_key_message(f"{key_prefix}.{key}", ["grouping", "profile"])
                + " (with grouping, list no actuators; use the explicit form instead)"
            )
    for key in ("grouping", "profile"):
        if key not in cfg:
            raise ProfileError(f"{key_prefix}.{key} is missing: the shorthand needs both grouping and profile")
    grouping = cfg["grouping"]
    if grouping not in ("pairs", "each"):
        raise ProfileError(f"{key_prefix}.grouping = {grouping!r}: allowed values are 'pairs', 'each'")
    groups = default_groups(m, grouping)
    profile = profile_from_config(cfg["profile"], base_dir, key_prefix=f"{key_prefix}.profile")
    return Actuation({name: profile for name in groups}, groups, m)
