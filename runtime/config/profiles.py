"""Actuator motion profiles l(t): the kinds, their config keys and defaults, built from config tables.

A profile is a CasADi expression of time; velocity and acceleration come
from differentiating it (``ca.jacobian``), so they can never disagree with
the position. Each profile also lists its *breakpoints*: times where its
acceleration or a higher derivative jumps, where an integrator should stop
and restart instead of stepping across.

Profiles are frozen dataclasses whose fields are their parameters, with
their defaults: :data:`PROFILE_KEYS` (what a ``[actuators.NAME]`` table may
hold) is read off them. :func:`profile_from_config` builds one from such a
table; :mod:`cableswing.config.actuation` maps actuators to cables.

This module is the public face of the profiles; they live in
:mod:`~cableswing.config.profile_base` (the base class, the registry of
kinds, config tables read), :mod:`~cableswing.config.profile_checks` (the
checks of config values), :mod:`~cableswing.config.basic_profiles` and
:mod:`~cableswing.config.composite_profiles` (the kinds).

Examples
--------
>>> l, v, a = Sine(amplitude=0.01, frequency=0.5).function()(0.0)
>>> round(float(v), 6)   # 0.01 * pi
0.031416
>>> profile_from_config({"kind": "paper", "amplitude": 0.3})
Paper(amplitude=0.3, frequency=0.1, t_start=1.0)
"""

from __future__ import annotations

from .basic_profiles import (
    Constant,
    Expression,
    Paper,
    Sine,
    SmoothStep,
    Table,
)
from .composite_profiles import Shaped, Spliced
from .profile_base import KINDS, Profile, config_keys, profile_from_config
from .profile_checks import FROM_MODES, finite, positive

__all__ = [
    "Constant",
    "Expression",
    "FROM_MODES",
    "KINDS",
    "NUMERIC_PROFILE_KEYS",
    "PROFILE_KEYS",
    "Paper",
    "Profile",
    "Shaped",
    "Sine",
    "SmoothStep",
    "Spliced",
    "Table",
    "profile_from_config",
]

#: per kind: key -> (default, check)
PROFILE_KEYS: dict[str, dict[str, tuple]] = {kind: config_keys(cls) for kind, cls in KINDS.items()}

#: numeric profile keys, the ones a flat `--set amplitude=...` may address
NUMERIC_PROFILE_KEYS = tuple(
    sorted({k for keys in PROFILE_KEYS.values() for k, (_, chk) in keys.items() if chk in (finite, positive)})
)
