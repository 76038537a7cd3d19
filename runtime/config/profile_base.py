"""The base of actuator motion profiles: the :class:`Profile` class, the registry of kinds, config tables read.

A profile is a CasADi expression of time; velocity and acceleration come
from differentiating it. Each kind is a frozen dataclass subclass of
:class:`Profile` with a ``kind`` name; defining it adds it to :data:`KINDS`,
through which :func:`profile_from_config` builds a profile of any kind from
its config table. The kinds themselves are in
:mod:`cableswing.config.basic_profiles` and
:mod:`cableswing.config.composite_profiles`; :mod:`cableswing.config.profiles`
is the public face of them all.
"""

from __future__ import annotations

import functools
from collections.abc import Mapping
from dataclasses import MISSING, asdict, fields
from pathlib import Path
from typing import Any, ClassVar

import casadi as ca

from .checks import ProfileError, join_key, unknown_key_message

#: kind name -> profile class, in the order the classes are defined; filled by :meth:`Profile.__init_subclass__`
KINDS: dict[str, type[Profile]] = {}

#: the default of a config key that has none
REQUIRED = object()


class Profile:
    """Base class of actuator motion profiles (subclasses are frozen dataclasses).

    Subclasses set ``kind`` (which registers them in :data:`KINDS`) and
    implement :meth:`position`; they override :meth:`breakpoints` if any
    derivative of l jumps, and :meth:`from_config` if their config table is
    not just their fields.

    Examples
    --------
    >>> from dataclasses import dataclass
    >>> @dataclass(frozen=True)
    ... class Ramp(Profile):   # no kind: not registered
    ...     rate: float = 0.5
    ...     def position(self, t):
    ...         return self.rate * t
    >>> [float(x) for x in Ramp().function()(2.0)]   # l, v, a
    [1.0, 0.5, 0.0]
    """

    kind: ClassVar[str] = ""
    #: config key -> its check; defaults are the dataclass fields' own
    checks: ClassVar[dict] = {}

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        if cls.kind:
            if cls.kind in KINDS:
                raise TypeError(f"profile kind {cls.kind!r} is defined twice: {KINDS[cls.kind]} and {cls}")
            KINDS[cls.kind] = cls

    def __post_init__(self):
        # a profile built in Python (cs.profiles.Shaped(frequencies="modez")) gets the checks its config table
        # would; a field left at its default is the class's own value (a table's `file` is only metadata)
        for f in fields(self):
            key, value = f.metadata.get("key", f.name), getattr(self, f.name)
            if key in self.checks and not (f.default is not MISSING and value is f.default):
                object.__setattr__(self, f.name, self.checks[key](key, value))

    @classmethod
    def from_config(cls, values: dict, base_dir: Path | None, key_prefix: str) -> Profile:
        """Build one from its config table's checked ``values`` (key -> value, defaults filled in)."""
        return cls.built(key_prefix, **values)

    @classmethod
    def built(cls, key_prefix: str, /, **fields_) -> Profile:
        """``cls(**fields_)``, with ``key_prefix`` put in front of the key that a refusal names."""
        try:
            return cls(**fields_)
        except ProfileError as exc:  # the profile names its own field; put it in context
            raise ProfileError(join_key(key_prefix, str(exc)) if key_prefix else str(exc)) from None

    def position(self, t: ca.SX) -> ca.SX:
        """Actuator position l(t) in m as a scalar CasADi expression of ``t``."""
        raise NotImplementedError

    def breakpoints(self, t_end: float) -> tuple[float, ...]:
        """Times in (0, t_end) where the acceleration or a higher derivative jumps."""
        return ()

    def config(self) -> dict:
        """Config dict that :func:`profile_from_config` turns back into this profile."""
        out = {"kind": self.kind}
        out.update({k: (list(v) if isinstance(v, tuple) else v) for k, v in asdict(self).items()})
        return out

    def describe(self) -> dict:
        """JSON-able description for result metadata (the config plus derived facts)."""
        return self.config()

    def function(self) -> ca.Function:
        """CasADi function ``t -> (l, v, a)`` for this profile alone."""
        t = ca.SX.sym("t")
        l = ca.SX(self.position(t))
        v = ca.jacobian(l, t)
        a = ca.jacobian(v, t)
        return ca.Function(f"profile_{self.kind}", [t], [l, v, a], ["t"], ["l", "v", "a"])


def times_inside(times, t_end: float) -> tuple[float, ...]:
    """The distinct ``times`` in (0, t_end), sorted: a profile's breakpoints."""
    return tuple(sorted({float(x) for x in times if 0.0 < x < t_end}))


@functools.cache
def config_keys(cls: type[Profile]) -> dict[str, tuple]:
    """key -> (default or REQUIRED, check) of a profile class's config, from its fields: one source of defaults."""
    out = {}
    for f in fields(cls):
        key = f.metadata.get("key", f.name)
        if key in cls.checks:
            required = f.default is MISSING or f.metadata.get("required", False)
            out[key] = (REQUIRED if required else f.default, cls.checks[key])
    return out


def profile_from_config(cfg: Mapping[str, Any], base_dir: Path | None = None, *, key_prefix: str = "") -> Profile:
    """Build a :class:`Profile` from a config dict with key ``kind``.

    Parameters
    ----------
    cfg : mapping
        ``{"kind": ..., **parameters}``; see
        :data:`cableswing.config.profiles.PROFILE_KEYS` for the keys of each
        kind and their defaults.
    base_dir : Path, optional
        Directory that a relative ``table`` ``file`` is resolved against
        (default: the current directory).
    key_prefix : str
        Prefix for key names in error messages, e.g. ``"actuators.A"``.

    Raises
    ------
    ProfileError
        Unknown kind or key, missing required key, wrong type, non-finite
        or out-of-range value, unreadable table.

    Examples
    --------
    >>> import cableswing.config.profiles   # defines, so registers, every kind
    >>> profile_from_config({"kind": "paper", "amplitude": 0.3})
    Paper(amplitude=0.3, frequency=0.1, t_start=1.0)
    """
    if not isinstance(cfg, Mapping):
        raise ProfileError(f"{key_prefix or 'profile'} = {cfg!r}: expected a table with key 'kind'")
    kind = cfg.get("kind", REQUIRED)
    if kind is REQUIRED or not isinstance(kind, str) or kind not in KINDS:
        got = "missing" if kind is REQUIRED else f"= {kind!r}"
        raise ProfileError(f"{join_key(key_prefix, 'kind')} {got}: allowed kinds are {', '.join(KINDS)}")
    cls = KINDS[kind]
    return cls.from_config(_checked_values(cls, cfg, key_prefix), base_dir, key_prefix)


def _checked_values(cls: type[Profile], cfg: Mapping, key_prefix: str) -> dict:
    kind, spec = cls.kind, config_keys(cls)
    for key in cfg:
        if key != "kind" and key not in spec:
            raise ProfileError(
                unknown_key_message(join_key(key_prefix, key), ["kind", *spec]) + f" (for kind = {kind!r})"
            )
    values = {}
    for key, (default, check) in spec.items():
        full = join_key(key_prefix, key)
        if key not in cfg:
            if default is REQUIRED:
                raise ProfileError(
                    f"{full} is missing: kind {kind!r} needs "
                    f"{', '.join(k for k, (d, _) in spec.items() if d is REQUIRED)}"
                )
            values[key] = default
        else:
            values[key] = check(full, cfg[key])
    return values
