"""The basic kinds of actuator motion profile: paper, sine, constant, smooth step, table and expression.

Each is a frozen dataclass whose fields are its parameters, with their
defaults; :mod:`cableswing.config.profiles` is their public face and
:mod:`cableswing.config.composite_profiles` builds on them.

Examples
--------
>>> Paper(amplitude=0.3).breakpoints(20.0)
(1.0,)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import ClassVar

import casadi as ca
import numpy as np

from .checks import ProfileError, is_number, join_key
from .expression_sandbox import evaluate_expression, parse_expression
from .profile_base import Profile, times_inside
from .profile_checks import boolean, finite, number_list, positive, string
from .profile_tables import read_table, resolve_path


@dataclass(frozen=True)
class Paper(Profile):
    """The paper's profile: a constant-jerk start, then a sine (docs/model.md section 8).

    For t < Ts: l = J t^3 / 6 with J = 2 A omega / Ts^2 and omega = 2 pi f;
    for t >= Ts: l = J Ts^3 / 6 + A sin(omega (t - Ts)). Position and velocity
    are continuous at Ts; the acceleration jumps from J Ts to 0 there.

    Parameters
    ----------
    amplitude : float
        A, m.
    frequency : float
        f, Hz (> 0).
    t_start : float
        Ts, s (> 0).

    Examples
    --------
    >>> p = Paper()
    >>> p.breakpoints(20.0)
    (1.0,)
    >>> round(p.jerk, 6)     # 2 * 0.2 * 2 pi * 0.1 / 1^2
    0.251327
    """

    kind: ClassVar[str] = "paper"
    checks: ClassVar[dict] = {"amplitude": finite, "frequency": positive, "t_start": positive}
    amplitude: float = 0.2
    frequency: float = 0.1
    t_start: float = 1.0

    def __post_init__(self):
        super().__post_init__()
        try:
            jerk = self.jerk
        except (ZeroDivisionError, OverflowError):
            jerk = math.inf
        if not math.isfinite(jerk):
            raise ProfileError(
                f"t_start = {self.t_start!r}: too short for amplitude {self.amplitude!r} and frequency "
                f"{self.frequency!r}: the start's jerk 2 A omega / t_start^2 is not a finite number"
            )

    @property
    def omega(self) -> float:
        return 2.0 * math.pi * self.frequency

    @property
    def jerk(self) -> float:
        """Constant jerk J of the start phase, m/s^3."""
        return 2.0 * self.amplitude * self.omega / self.t_start**2

    def position(self, t):
        ts, jerk = self.t_start, self.jerk
        start = jerk * t**3 / 6.0
        swing = jerk * ts**3 / 6.0 + self.amplitude * ca.sin(self.omega * (t - ts))
        return ca.if_else(t < ts, start, swing)

    def breakpoints(self, t_end):
        return times_inside([self.t_start], t_end)

    def describe(self):
        return self.config() | {"jerk": self.jerk, "acceleration_jump": -self.jerk * self.t_start}


@dataclass(frozen=True)
class Sine(Profile):
    """l = offset + A sin(2 pi f t + phase).

    Examples
    --------
    >>> round(float(Sine(amplitude=0.01, frequency=0.5).function()(0.5)[0]), 12)  # 0.01 sin(pi/2)
    0.01
    """

    kind: ClassVar[str] = "sine"
    checks: ClassVar[dict] = {"amplitude": finite, "frequency": positive, "phase": finite, "offset": finite}
    amplitude: float
    frequency: float
    phase: float = 0.0
    offset: float = 0.0

    def position(self, t):
        return self.offset + self.amplitude * ca.sin(2.0 * math.pi * self.frequency * t + self.phase)


@dataclass(frozen=True)
class Constant(Profile):
    """l = value for all t (an actuator held still).

    Examples
    --------
    >>> float(Constant(0.05).function()(3.0)[0])
    0.05
    """

    kind: ClassVar[str] = "constant"
    checks: ClassVar[dict] = {"value": finite}
    value: float = 0.0

    def position(self, t):
        # `0 * t` keeps the expression a function of t, so jacobian has the right shape
        return self.value + 0.0 * t


@dataclass(frozen=True)
class SmoothStep(Profile):
    """A C2 step of ``height`` between t0 and t0 + duration.

    l = 0 for t <= t0, l = height for t >= t0 + duration, and in between the
    quintic smoothstep height * (10 s^3 - 15 s^4 + 6 s^5), s = (t - t0) /
    duration, whose velocity and acceleration vanish at both ends. The jerk
    jumps at both ends, which are the breakpoints.

    Examples
    --------
    >>> p = SmoothStep(height=0.1, t0=1.0, duration=2.0)
    >>> float(p.function()(2.0)[0])
    0.05
    >>> p.breakpoints(10.0)
    (1.0, 3.0)
    """

    kind: ClassVar[str] = "smooth_step"
    checks: ClassVar[dict] = {"height": finite, "t0": finite, "duration": positive}
    height: float
    t0: float
    duration: float

    def position(self, t):
        s = (t - self.t0) / self.duration
        ramp = self.height * s**3 * (10.0 - 15.0 * s + 6.0 * s**2)
        return ca.if_else(t <= self.t0, 0.0 * t, ca.if_else(t >= self.t0 + self.duration, self.height + 0.0 * t, ramp))

    def breakpoints(self, t_end):
        return times_inside([self.t0, self.t0 + self.duration], t_end)


@dataclass(frozen=True)
class Table(Profile):
    """Tabulated l(t) interpolated by a monotone cubic (PCHIP), which cannot overshoot.

    Interpolation: the piecewise cubic Hermite interpolant of Fritsch and
    Carlson (scipy's ``PchipInterpolator`` gives the coefficients, a CasADi
    piecewise expression evaluates them): between two rows l stays within
    their values, so a near-jump (rows at t = 1 and 1.001) is a steep ramp,
    not a ringing spline (the C2 spline it replaces overshot there and gave a
    flat start v(0) = -0.28 m/s). It is C1: velocity continuous, the
    acceleration jumps at every row. End conditions: PCHIP's one-sided
    slopes, which are 0 where the table starts or ends flat, so a table
    that starts at rest starts with v = 0. Outside [t_first, t_last] the end
    values are held (v = a = 0 there).

    Breakpoints: the table ends (v may jump) and, with ``knot_breakpoints``
    (default true), every interior row, where the acceleration jumps.

    Parameters
    ----------
    t, l : tuple of float
        The table, t strictly increasing, at least 4 rows.
    file : str
        Source file (for metadata only).
    knot_breakpoints : bool
        Report the spline knots as breakpoints; turn off for long tables
        where restarting the integrator at every row would cost too much.

    Examples
    --------
    >>> p = Table(t=(0.0, 1.0, 1.001, 3.0), l=(0.0, 0.0, 0.1, 0.1))
    >>> [round(float(x), 6) for x in p.function()(0.0)]    # starts at rest
    [0.0, 0.0, 0.0]
    >>> round(float(p.function()(2.0)[0]), 12)             # no overshoot past the last value
    0.1
    """

    kind: ClassVar[str] = "table"
    checks: ClassVar[dict] = {"file": string, "knot_breakpoints": boolean}
    t: tuple
    l: tuple
    file: str = field(default="", metadata={"required": True})
    knot_breakpoints: bool = True

    def __post_init__(self):
        super().__post_init__()
        if len(self.t) != len(self.l) or len(self.t) < 4:
            raise ProfileError(f"table {self.file!r}: needs at least 4 rows of (t, l), got {len(self.t)}")
        if np.any(np.diff(np.asarray(self.t, float)) <= 0):
            raise ProfileError(f"table {self.file!r}: column t must be strictly increasing")

    @classmethod
    def from_config(cls, values, base_dir, key_prefix):
        """The table read from ``file`` (relative to ``base_dir``)."""
        key = join_key(key_prefix, "file")
        path = resolve_path(values["file"], base_dir)
        t, l = read_table(path, key)
        try:
            return cls(t=t, l=l, file=str(path), knot_breakpoints=values["knot_breakpoints"])
        except ProfileError as exc:
            raise ProfileError(f"{key}: {exc}") from None

    def position(self, t):
        from scipy.interpolate import PchipInterpolator

        tg = np.asarray(self.t, float)
        coef = PchipInterpolator(tg, np.asarray(self.l, float)).c  # (4, rows - 1), in powers of t - t_k

        def by_interval(values):  # piecewise constant in t: interval k starts at tg[k]
            return ca.pw_const(t, ca.DM(tg[1:-1]), ca.DM(values))

        s = t - by_interval(tg[:-1])
        inside = ((by_interval(coef[0]) * s + by_interval(coef[1])) * s + by_interval(coef[2])) * s + by_interval(
            coef[3]
        )
        return ca.if_else(t < tg[0], self.l[0] + 0.0 * t, ca.if_else(t > tg[-1], self.l[-1] + 0.0 * t, inside))

    def breakpoints(self, t_end):
        times = [self.t[0], self.t[-1]]
        if self.knot_breakpoints:
            times += list(self.t[1:-1])
        return times_inside(times, t_end)

    def config(self):
        return {"kind": self.kind, "file": self.file, "knot_breakpoints": self.knot_breakpoints}

    def describe(self):
        return self.config() | {
            "rows": len(self.t),
            "t_first": float(self.t[0]),
            "t_last": float(self.t[-1]),
            "interpolation": "monotone piecewise cubic Hermite (PCHIP), C1; end values held",
        }


@dataclass(frozen=True)
class Expression(Profile):
    """l(t) given as a formula string in ``t``, evaluated in a closed namespace.

    Allowed: numbers, t, pi, e, + - * / **, single comparisons (for
    ``if_else``), and sin, cos, tan, exp, log, sqrt, tanh, fabs/abs, fmin,
    fmax, if_else. Attribute access, other names, keyword arguments and
    anything containing ``__`` are rejected before evaluation; evaluation
    itself runs with empty ``__builtins__``. l, v and a must be finite at
    t = 0.

    Examples
    --------
    >>> p = Expression(expr="0.01*sin(pi*t)")
    >>> round(float(p.function()(0.5)[0]), 6)
    0.01
    """

    kind: ClassVar[str] = "expression"
    checks: ClassVar[dict] = {"expr": string, "breakpoints": number_list}
    expr: str
    breakpoints_: tuple = field(default=(), metadata={"key": "breakpoints"})

    def __post_init__(self):
        super().__post_init__()
        parse_expression(self.expr, "expr")
        l, v, a = (float(x) for x in self.function()(0.0))
        if not all(math.isfinite(x) for x in (l, v, a)):
            raise ProfileError(f"expr = {self.expr!r}: l, v, a at t = 0 are {l}, {v}, {a}; they must be finite")

    @classmethod
    def from_config(cls, values, base_dir, key_prefix):
        try:
            return cls(expr=values["expr"], breakpoints_=values["breakpoints"])
        except ProfileError as exc:
            # the profile names the key as bare `expr`; put it in context
            msg = str(exc)
            raise ProfileError(join_key(key_prefix, msg) if key_prefix and msg.startswith("expr") else msg) from None

    def position(self, t):
        value = evaluate_expression(self.expr, t, "expr")
        value = ca.SX(value) if is_number(value) else value
        if value.shape != (1, 1):
            raise ProfileError(f"expr = {self.expr!r}: must be a scalar expression, got shape {value.shape}")
        return value + 0.0 * t

    def breakpoints(self, t_end):
        return times_inside(self.breakpoints_, t_end)

    def config(self):
        return {"kind": self.kind, "expr": self.expr, "breakpoints": [float(x) for x in self.breakpoints_]}
