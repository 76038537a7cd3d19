"""A goal's ``[design]`` section: rig parameters and target keys the optimiser chooses with the motion.

::

    [design]
    joint_radius = [1.5, 3.2]          # m: any study parameter name (config/ranges.py) with its bounds
    [design.target.A]
    amplitude = [0.1, 0.3]             # m: the target sine's amplitude
    [design.steady]
    roll_amplitude = [0.0677, 0.0691]  # rad: what the steady swing after t_s must keep

Rig parameters are the study parameters of :mod:`cableswing.config.ranges` (``joint_radius``, ``A``,
``sheave_m``, ``I_xx``, ...): the model takes them as inputs, so the optimiser differentiates through them.
The bounds are checked here for form (a list of two increasing finite numbers) and, against the scenario,
for what the model allows (each end is a valid scenario, :func:`check_design`); whether a parameter enters
the model at all is checked on the model (:mod:`cableswing.analysis.rig_design`).

Examples
--------
>>> d = design_from_dict({"joint_radius": [1.5, 3.2], "target": {"A": {"amplitude": [0.1, 0.3]}}})
>>> d.names
['joint_radius', 'target.A.amplitude']
>>> try:
...     design_from_dict({"joint_radius": [3.2, 1.5]})
... except ScenarioError as exc:
...     print(exc)
design.joint_radius = [3.2, 1.5]: expected two finite numbers [low, high] with low < high
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

from .checks import ScenarioError, check_keys, check_number, check_table, is_list, is_number
from .ranges import RangesError, parse_ranges
from .scenario import Scenario

#: target keys a design may free: a sine's amplitude (its frequency would change the swing's period, which
#: sets the steady orbit's transcription, and its phase and offset the join at t_s)
TARGET_KEYS = ("amplitude",)
#: what the steady swing after t_s must keep: the platform's roll amplitude, rad
STEADY_KEYS = ("roll_amplitude",)
#: the objective that needs a design: the narrowest tension band of the steady swing after t_s
STEADY_OBJECTIVE = "steady_tension_range"


@dataclass(frozen=True)
class Design:
    """Bounds (low, high) of the rig parameters, of the target keys per actuator, and of the steady swing."""

    parameters: dict = field(default_factory=dict)
    targets: dict = field(default_factory=dict)
    steady: dict = field(default_factory=dict)

    @property
    def names(self) -> list[str]:
        """The design variables: the rig parameters, then ``target.NAME.key``."""
        return list(self.parameters) + [f"target.{a}.{k}" for a, keys in self.targets.items() for k in keys]

    @property
    def bounds(self) -> list[tuple[float, float]]:
        return list(self.parameters.values()) + [b for keys in self.targets.values() for b in keys.values()]


def bounds_pair(key: str, value) -> tuple[float, float]:
    """``value`` as (low, high): a list of two finite numbers, low < high; ScenarioError naming ``key``."""
    if not is_list(value) or len(value) != 2 or not all(is_number(v) for v in value):
        raise ScenarioError(f"{key} = {value!r}: expected two finite numbers [low, high] with low < high")
    lo, hi = (check_number(f"{key}[{k}]", v) for k, v in enumerate(value))
    if not lo < hi:
        raise ScenarioError(f"{key} = {list(value)!r}: expected two finite numbers [low, high] with low < high")
    return lo, hi


def design_from_dict(table) -> Design | None:
    """The parsed ``[design]`` table (None: no design); form only, the scenario is checked by :func:`check_design`."""
    if table is None:
        return None
    table = dict(check_table("design", table))
    targets = {}
    for act, keys in check_table("design.target", table.pop("target", {})).items():
        keys = check_table(f"design.target.{act}", keys)
        check_keys(f"design.target.{act}", keys, TARGET_KEYS)
        targets[act] = {k: bounds_pair(f"design.target.{act}.{k}", v) for k, v in keys.items()}
    steady = check_table("design.steady", table.pop("steady", {}))
    check_keys("design.steady", steady, STEADY_KEYS)
    parameters = {name: bounds_pair(f"design.{name}", v) for name, v in table.items()}
    if not parameters and not targets:
        raise ScenarioError(
            "design: no design variable; give a rig parameter's bounds (e.g. joint_radius = [1.5, 3.2]) or a "
            "target key's ([design.target.A] amplitude = [0.1, 0.3])"
        )
    return Design(parameters, targets, {k: bounds_pair(f"design.steady.{k}", v) for k, v in steady.items()})


def check_goal_design(design: Design | None, weights: Mapping, robust: Mapping, start: Mapping) -> None:
    """What a design goal may not combine with; the design's objective needs a design."""
    if design is None:
        if weights.get(STEADY_OBJECTIVE, 0) > 0:
            raise ScenarioError(
                f"objective.{STEADY_OBJECTIVE} = {weights[STEADY_OBJECTIVE]:g}: the steady swing's tension band "
                "is an objective of a rig design only; add a [design] section or set it to 0"
            )
        return
    refusals = (
        (weights.get("time", 0) > 0, f"objective.time = {weights.get('time', 0):g}", "a fixed t_s (time = 0)"),
        (robust.get("frequency", 0) > 0, f"robust.frequency = {robust.get('frequency', 0):g}", "robust = 0"),
        (bool(start), f"[start.{next(iter(start), '')}]", "a start at rest (no [start] section)"),
    )
    for refused, key, allowed in refusals:
        if refused:
            raise ScenarioError(f"{key}: not supported together with a [design] section; allowed: {allowed}")


def check_design(design: Design, sc: Scenario, targets: Mapping, stroke: tuple) -> list:
    """The design's rig parameters as study parameters of ``sc`` (each bound a valid scenario); its target keys
    must be a sine's, within ``stroke``. ScenarioError naming ``design.KEY``."""
    params = []
    for name, (lo, hi) in design.parameters.items():
        try:
            params += parse_ranges({name: {"low": lo, "high": hi}}, sc)
        except RangesError as exc:
            raise ScenarioError(f"design.{name} = [{lo:g}, {hi:g}]: {exc}") from None
    for act, keys in design.targets.items():
        prof = targets.get(act)
        if prof is None or prof.kind != "sine":
            kind = "no target" if prof is None else f"a {prof.kind!r} target"
            raise ScenarioError(f"design.target.{act}: actuator {act!r} has {kind}; allowed: a [target.{act}] sine")
        if prof.phase != 0:  # the roll amplitude is read at the drive's peaks, the quarter periods of a phase-0 sine
            raise ScenarioError(
                f"target.{act}.phase = {prof.phase:g}: a designed target must be a sine of phase 0; allowed: 0"
            )
        lo, hi = keys["amplitude"]
        if lo <= 0 or prof.offset - hi < stroke[0] or prof.offset + hi > stroke[1]:
            raise ScenarioError(
                f"design.target.{act}.amplitude = [{lo:g}, {hi:g}] m: allowed are amplitudes > 0 whose swing about "
                f"the offset {prof.offset:g} m stays within limits.stroke = [{stroke[0]:g}, {stroke[1]:g}] m"
            )
    return params
