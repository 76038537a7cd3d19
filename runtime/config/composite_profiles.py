"""The composite kinds of actuator motion profile, built on another profile: shaped and spliced.

A shaped profile is a base profile convolved with an input shaper; a spliced
one is a tabulated start followed by another profile. Both may be given the
other profile as a config table, which :func:`profile_from_config` builds;
:mod:`cableswing.config.profiles` is their public face.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import ClassVar

import casadi as ca
import numpy as np

# the basic kinds are defined (so registered) before these, which build on them: KINDS lists them first
from .basic_profiles import Sine  # noqa: F401  (also the docstrings' examples use it)
from .checks import ProfileError, join_key
from .input_shapers import residual_vibration, shaper_impulses, steady_gain
from .profile_base import Profile, profile_from_config, times_inside
from .profile_checks import FROM_MODES, boolean, damping_ratios, frequencies, labels, shaper, string, table
from .profile_tables import read_columns, resolve_path


def _base_profile(key, v):
    """A shaped profile's base: a profile, or its config table (built by :func:`profile_from_config`)."""
    if isinstance(v, Profile):
        return v
    if not isinstance(v, Mapping):
        raise ProfileError(f"{key} = {v!r}: expected a profile (e.g. cs.profiles.Paper()) or a table with key 'kind'")
    return table(key, v)


@dataclass(frozen=True)
class Shaped(Profile):
    """A base motion convolved with a ZV or ZVD input shaper tuned to modes of the rig.

    l(t) = l_b(0) + (1 / g) sum_j A_j (l_b(t - t_j) - l_b(0)), with the base
    l_b held at l_b(0) before it starts (t < t_j) and the impulses (A_j, t_j)
    of :func:`~cableswing.config.input_shapers.shaper_impulses`: one shaper
    per frequency, convolved. A linear oscillator at a tuned frequency driven
    by l is left with no vibration from t_N, the last impulse, on (ZVD: also
    a zero derivative of that residual with respect to the frequency).

    The same steady swing: shaping a sine of frequency f_b multiplies it by
    the shaper's gain G = sum_j A_j exp(-i 2 pi f_b t_j), which shrinks its
    amplitude by |G| and delays it. With ``compensate`` (the default) the
    motion is divided by g = |G|, so the steady amplitude is the base's
    again; the delay, -arg(G) / (2 pi f_b) (for undamped shapers exactly half
    the shaper's duration), is left: a steady periodic swing delayed in time
    is the same swing. This keeps the shaper's guarantee exact (it holds for
    the convolution, and a scale factor leaves a zero residual zero), where
    shaping only a start envelope multiplied onto the sine would not be a
    convolution and would cancel the modes only approximately. f_b is the
    base's ``frequency`` (sine, paper); other bases end held or unknown, and
    are compensated at 0 Hz, where the gain is exactly 1 (nothing changes).

    Parameters
    ----------
    base : Profile
        The motion to shape (any kind but shaped).
    frequencies : tuple of float, or "modes"
        Hz, > 0, one shaper per frequency. "modes": the lowest frequencies of
        the modes labelled ``mode_labels``, filled in from the scenario's own
        modal analysis by :class:`cableswing.Simulation`.
    shaper : str
        "zv" or "zvd".
    damping : tuple of float
        Damping ratio of each mode in [0, 1); empty: all 0.
    mode_labels : tuple of str
        Which modes "modes" means.
    compensate : bool
        Keep the base's steady amplitude (see above).

    Examples
    --------
    >>> p = Shaped(base=Sine(amplitude=0.2, frequency=0.1), frequencies=(2.0,), shaper="zv")
    >>> p.impulses()[1].tolist(), p.breakpoints(10.0)
    ([0.0, 0.25], (0.25,))
    >>> round(float(p.function()(2.625)[0]), 12)   # 0.2 sin(2 pi 0.1 (t - 0.125)): amplitude kept, delayed
    0.2
    """

    kind: ClassVar[str] = "shaped"
    checks: ClassVar[dict] = {
        "base": _base_profile,
        "frequencies": frequencies,
        "shaper": shaper,
        "damping": damping_ratios,
        "mode_labels": labels,
        "compensate": boolean,
    }
    base: Profile
    frequencies: tuple | str
    shaper: str = "zvd"
    damping: tuple = ()
    mode_labels: tuple = ("tilt about x", "bounce")
    compensate: bool = True

    def __post_init__(self):
        super().__post_init__()
        if isinstance(self.base, Mapping):
            object.__setattr__(self, "base", profile_from_config(self.base, key_prefix="base"))
        if isinstance(self.base, Shaped):
            raise ProfileError("base.kind = 'shaped': shape once, with one frequency per mode, instead of twice")
        count = len(self.mode_labels) if self.frequencies == FROM_MODES else len(self.frequencies)
        if len(self.damping) not in (0, count):
            raise ProfileError(
                f"damping = {list(self.damping)!r}: give one damping ratio per frequency ({count}), or none for 0"
            )

    @classmethod
    def from_config(cls, values, base_dir, key_prefix):
        """The base built from its own table (its table file, if any, relative to ``base_dir``)."""
        values = values | {
            "base": profile_from_config(values["base"], base_dir, key_prefix=join_key(key_prefix, "base"))
        }
        return cls.built(key_prefix, **values)

    @property
    def tuned(self) -> bool:
        """Whether the frequencies are numbers (not yet "modes")."""
        return self.frequencies != FROM_MODES

    def impulses(self) -> tuple[np.ndarray, np.ndarray]:
        """The shaper's amplitudes A_j and times t_j (s)."""
        if not self.tuned:
            raise ProfileError(
                f"frequencies = {FROM_MODES!r} is filled in from the model's modes by cs.Simulation and "
                "cs.Optimization (and the commands that run them); outside them give the frequencies in Hz, e.g. "
                "frequencies = [2.2, 5.3]"
            )
        return shaper_impulses(self.shaper, self.frequencies, self.damping)

    @property
    def steady_frequency(self) -> float:
        """f_b, Hz: the base's ``frequency`` if it has one, else 0."""
        return float(getattr(self.base, "frequency", 0.0))

    def gain(self) -> complex:
        """The shaper's complex gain at the base's steady frequency."""
        return steady_gain(*self.impulses(), self.steady_frequency)

    def position(self, t):
        amp, times = self.impulses()
        start = float(self.base.function()(0.0)[0])
        scale = abs(self.gain()) if self.compensate else 1.0
        moved = [a * ca.if_else(t < tj, 0.0 * t, self.base.position(t - tj) - start) for a, tj in zip(amp, times)]
        return start + sum(moved) / scale

    def breakpoints(self, t_end):
        times = []
        for tj in self.impulses()[1]:
            times += [tj, *(tj + b for b in self.base.breakpoints(t_end - tj))] if tj < t_end else []
        return times_inside(times, t_end)

    def config(self):
        return {
            "kind": self.kind,
            "shaper": self.shaper,
            "frequencies": self.frequencies if not self.tuned else list(self.frequencies),
            "damping": list(self.damping),
            "mode_labels": list(self.mode_labels),
            "compensate": self.compensate,
            "base": self.base.config(),
        }

    def describe(self):
        out = self.config() | {"base": self.base.describe()}
        if not self.tuned:
            return out
        amp, times = self.impulses()
        gain, f_b = self.gain(), self.steady_frequency
        zeta = self.damping or (0.0,) * len(self.frequencies)
        return out | {
            "impulse_amplitudes": amp.tolist(),
            "impulse_times_s": times.tolist(),
            "duration_s": float(times[-1]),
            "steady_frequency_hz": f_b,
            "steady_gain": abs(gain),
            "steady_delay_s": float(-np.angle(gain) / (2 * math.pi * f_b)) if f_b > 0 else 0.0,
            "residual_vibration_ratio": [residual_vibration(amp, times, f, z) for f, z in zip(self.frequencies, zeta)],
        }


@dataclass(frozen=True)
class Spliced(Profile):
    """A jerk-piecewise-constant start from a table of (t, l, v, a), then another profile from its last row.

    Between rows k and k + 1 the jerk is constant, j_k = (a_k+1 - a_k) / h_k,
    and l = l_k + v_k s + a_k s^2 / 2 + j_k s^3 / 6 (s = t - t_k): the exact
    motion of a triple integrator, C2 (l, v, a continuous), which is what the
    motion optimiser designs. The rows must be that motion (each row's l and v
    follow from the previous row's within 1e-9 of the motion's scale): a table
    that is not is refused, since its jerks would be another motion's. From the
    last row on, ``after`` (a profile table) runs with its clock started there:
    l(t) = after(t - t_last), which must start at the last row's (l, v, a).
    Before the first row the first l is held, or ``before`` (a profile table, on the run's own clock) runs,
    which must end at the first row's (l, v, a): the swing a stop manoeuvre starts from.

    Breakpoints: every row (the jerk jumps), before's own, and after's own, shifted.

    Examples
    --------
    >>> p = Spliced(t=(0.0, 1.0), l=(0.0, 1 / 6), v=(0.0, 0.5), a=(0.0, 1.0),
    ...                after={"kind": "expression", "expr": "1/6 + t/2 + t**2/2"})
    >>> [round(float(x), 6) for x in p.function()(0.5)]     # jerk 1 from rest
    [0.020833, 0.125, 0.5]
    >>> p.breakpoints(5.0)
    (1.0,)
    """

    kind: ClassVar[str] = "spliced"
    checks: ClassVar[dict] = {"file": string, "after": table, "before": table}
    t: tuple
    l: tuple
    v: tuple
    a: tuple
    after: dict = field(default_factory=dict, metadata={"required": True})
    file: str = field(default="", metadata={"required": True})
    before: dict | None = None

    def __post_init__(self):
        super().__post_init__()
        t, l, v, a = (np.asarray(x, float) for x in (self.t, self.l, self.v, self.a))
        if not len(t) == len(l) == len(v) == len(a):
            raise ProfileError(
                f"file {self.file!r}: the columns t, l, v, a have {len(t)}, {len(l)}, {len(v)}, {len(a)} rows; "
                "each needs one value per row"
            )
        if len(t) < 2:
            raise ProfileError(f"file {self.file!r}: needs at least 2 rows of (t, l, v, a), got {len(t)}")
        if np.any(np.diff(t) <= 0):
            raise ProfileError(f"file {self.file!r}: column t must be strictly increasing")
        h, j = np.diff(t), np.diff(a) / np.diff(t)
        l1, v1 = l[:-1] + v[:-1] * h + a[:-1] * h**2 / 2 + j * h**3 / 6, v[:-1] + a[:-1] * h + j * h**2 / 2
        scale = max(np.abs(l).max(), np.abs(v).max() * t[-1], np.abs(a).max() * t[-1] ** 2, 1e-12)
        bad = np.flatnonzero((np.abs(l1 - l[1:]) > 1e-9 * scale) | (np.abs(v1 - v[1:]) * t[-1] > 1e-9 * scale))
        if bad.size:
            raise ProfileError(
                f"file {self.file!r}, row {bad[0] + 3}: l, v do not follow from the row before at constant jerk "
                f"(expected l = {l1[bad[0]]!r}, v = {v1[bad[0]]!r}): the rows must be a triple integrator's motion"
            )
        end = [float(x) for x in self.after_profile().function()(0.0)]
        if not np.allclose(end, [l[-1], v[-1], a[-1]], rtol=1e-9, atol=1e-9 * scale):
            raise ProfileError(
                f"after: starts at (l, v, a) = {end}, but the table ends at {[l[-1], v[-1], a[-1]]}; "
                "the motion must be continuous in l, v and a"
            )
        if self.before is not None:
            first = [float(x) for x in self.before_profile().function()(t[0])]
            if not np.allclose(first, [l[0], v[0], a[0]], rtol=1e-9, atol=1e-9 * scale):
                raise ProfileError(
                    f"before: ends at (l, v, a) = {first} at t = {float(t[0])!r} s, but the table starts at "
                    f"{[float(l[0]), float(v[0]), float(a[0])]}; the motion must be continuous in l, v and a"
                )

    @classmethod
    def from_config(cls, values, base_dir, key_prefix):
        """The rows read from ``file`` (relative to ``base_dir``)."""
        key = join_key(key_prefix, "file")
        path = resolve_path(values["file"], base_dir)
        t, l, v, a = read_columns(path, key, ("t", "l", "v", "a"))
        return cls.built(key_prefix, t=t, l=l, v=v, a=a, after=values["after"], file=str(path), before=values["before"])

    def after_profile(self) -> Profile:
        return profile_from_config(self.after, key_prefix="after")

    def before_profile(self) -> Profile | None:
        return None if self.before is None else profile_from_config(self.before, key_prefix="before")

    def position(self, t):
        tg = np.asarray(self.t, float)
        l, v, a = (np.asarray(x, float) for x in (self.l, self.v, self.a))
        j = np.diff(a) / np.diff(tg)

        def by_interval(values):
            return ca.pw_const(t, ca.DM(tg[1:-1]), ca.DM(values))

        s = t - by_interval(tg[:-1])
        inside = by_interval(l[:-1]) + s * (
            by_interval(v[:-1]) + s * (by_interval(a[:-1]) / 2 + s * by_interval(j) / 6)
        )
        after = self.after_profile().position(t - tg[-1])
        before = l[0] + 0.0 * t if self.before is None else self.before_profile().position(t)
        return ca.if_else(t < tg[0], before, ca.if_else(t >= tg[-1], after, inside))

    def breakpoints(self, t_end):
        later = [self.t[-1] + b for b in self.after_profile().breakpoints(t_end - self.t[-1])]
        earlier = [] if self.before is None else self.before_profile().breakpoints(self.t[0])
        return times_inside([*earlier, *self.t, *later], t_end)

    def config(self):
        before = {} if self.before is None else {"before": dict(self.before)}
        return {"kind": self.kind, "file": self.file, "after": dict(self.after), **before}

    def describe(self):
        return self.config() | {
            "rows": len(self.t),
            "t_join": float(self.t[-1]),
            "interpolation": "jerk constant between rows (C2), then 'after' from the last row",
        }
