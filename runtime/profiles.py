"""Actuator motion profiles l(t) and their assignment to cables.

A profile is a CasADi expression of time; velocity and acceleration come
from differentiating it (``ca.jacobian``), so they can never disagree with
the position. Each profile also lists its *breakpoints*: times where its
acceleration or a higher derivative jumps, where an integrator should stop
and restart instead of stepping across.

Profiles are built from plain config dicts (the ``[actuators.NAME]`` tables
of a scenario file) with :func:`profile_from_config`; an :class:`Actuation`
maps actuators to cables and returns one CasADi function ``t -> (l, v, a)``
for all m cables.

Examples
--------
>>> act = paper_actuation()
>>> l, v, a = act.function()(1.0)
>>> [round(float(x), 6) for x in l.full().ravel()]
[0.041888, 0.041888, 0.0, 0.0]
"""

from __future__ import annotations

import ast
import csv
import math
import string
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, ClassVar, Mapping

import casadi as ca
import numpy as np


class ProfileError(ValueError):
    """A profile or actuation config is invalid; the message names the key."""


# ---------------------------------------------------------------------------
# small validation helpers (shared with scenario.py)
# ---------------------------------------------------------------------------

def _is_number(value: Any) -> bool:
    # bool is an int subclass; `amplitude = true` is a typo, not a number
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def check_number(key: str, value: Any, *, low: float | None = None, high: float | None = None,
                 low_open: bool = False, high_open: bool = False, error=ProfileError) -> float:
    """Return ``value`` as a finite float, or raise ``error`` naming ``key``.

    Parameters
    ----------
    key : str
        Full key name used in the message, e.g. ``"actuators.A.frequency"``.
    value : Any
        The value to check; ints are accepted and converted.
    low, high : float, optional
        Bounds; ``low_open``/``high_open`` make them strict.
    error : type
        Exception class to raise.

    Examples
    --------
    >>> check_number("frequency", 2, low=0, low_open=True)
    2.0
    """
    if not _is_number(value):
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


def unknown_key_message(key: str, allowed) -> str:
    """Message for an unknown key, with close matches and the allowed list.

    Examples
    --------
    >>> unknown_key_message("amplitdue", ["amplitude", "frequency"])
    "unknown key 'amplitdue'; did you mean 'amplitude'? Allowed: amplitude, frequency"
    """
    import difflib

    short = key.rsplit(".", 1)[-1]
    close = difflib.get_close_matches(short, list(allowed), n=3, cutoff=0.6)
    prefix = key[: len(key) - len(short)]
    hint = f"; did you mean {' or '.join(repr(prefix + c) for c in close)}?" if close else ""
    return f"unknown key {key!r}{hint} Allowed: {', '.join(allowed)}"


def _join(prefix: str, key: str) -> str:
    return f"{prefix}.{key}" if prefix else key


# ---------------------------------------------------------------------------
# profiles
# ---------------------------------------------------------------------------

class Profile:
    """Base class of actuator motion profiles (subclasses are frozen dataclasses).

    Subclasses set ``kind`` and implement :meth:`position`; they override
    :meth:`breakpoints` if any derivative of l jumps.

    Examples
    --------
    >>> p = SineProfile(amplitude=0.01, frequency=0.5)
    >>> l, v, a = p.function()(0.0)
    >>> round(float(v), 6)   # 0.01 * pi
    0.031416
    """

    kind: ClassVar[str] = ""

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


def _inside(times, t_end: float) -> tuple[float, ...]:
    return tuple(sorted({float(x) for x in times if 0.0 < x < t_end}))


@dataclass(frozen=True)
class PaperProfile(Profile):
    """The paper's profile: a constant-jerk start, then a sine (MODEL.md section 8).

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
    >>> p = PaperProfile()
    >>> p.breakpoints(20.0)
    (1.0,)
    >>> round(p.jerk, 6)     # 2 * 0.2 * 2 pi * 0.1 / 1^2
    0.251327
    """

    kind: ClassVar[str] = "paper"
    amplitude: float = 0.2
    frequency: float = 0.1
    t_start: float = 1.0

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
        return _inside([self.t_start], t_end)

    def describe(self):
        return self.config() | {"jerk": self.jerk, "acceleration_jump": -self.jerk * self.t_start}


@dataclass(frozen=True)
class SineProfile(Profile):
    """l = offset + A sin(2 pi f t + phase).

    Examples
    --------
    >>> round(float(SineProfile(amplitude=0.01, frequency=0.5).function()(0.5)[0]), 12)  # 0.01 sin(pi/2)
    0.01
    """

    kind: ClassVar[str] = "sine"
    amplitude: float = 0.01
    frequency: float = 0.5
    phase: float = 0.0
    offset: float = 0.0

    def position(self, t):
        return self.offset + self.amplitude * ca.sin(2.0 * math.pi * self.frequency * t + self.phase)


@dataclass(frozen=True)
class ConstantProfile(Profile):
    """l = value for all t (an actuator held still).

    Examples
    --------
    >>> float(ConstantProfile(0.05).function()(3.0)[0])
    0.05
    """

    kind: ClassVar[str] = "constant"
    value: float = 0.0

    def position(self, t):
        # `0 * t` keeps the expression a function of t, so jacobian has the right shape
        return self.value + 0.0 * t


@dataclass(frozen=True)
class SmoothStepProfile(Profile):
    """A C2 step of ``height`` between t0 and t0 + duration.

    l = 0 for t <= t0, l = height for t >= t0 + duration, and in between the
    quintic smoothstep height * (10 s^3 - 15 s^4 + 6 s^5), s = (t - t0) /
    duration, whose velocity and acceleration vanish at both ends. The jerk
    jumps at both ends, which are the breakpoints.

    Examples
    --------
    >>> p = SmoothStepProfile(height=0.1, t0=1.0, duration=2.0)
    >>> float(p.function()(2.0)[0])
    0.05
    >>> p.breakpoints(10.0)
    (1.0, 3.0)
    """

    kind: ClassVar[str] = "smooth_step"
    height: float = 0.0
    t0: float = 0.0
    duration: float = 1.0

    def position(self, t):
        s = (t - self.t0) / self.duration
        ramp = self.height * s**3 * (10.0 - 15.0 * s + 6.0 * s**2)
        return ca.if_else(t <= self.t0, 0.0 * t, ca.if_else(t >= self.t0 + self.duration, self.height + 0.0 * t, ramp))

    def breakpoints(self, t_end):
        return _inside([self.t0, self.t0 + self.duration], t_end)


@dataclass(frozen=True)
class TableProfile(Profile):
    """Tabulated l(t) interpolated by a C2 cubic spline.

    Interpolation: ``ca.interpolant(..., "bspline", ...)`` with its default
    not-a-knot algorithm, i.e. the cubic spline through every table point
    that is C2 (continuous velocity and acceleration) and whose third
    derivative is also continuous at the second and second-to-last points;
    a cubic polynomial is reproduced exactly. Outside [t_first, t_last] the
    end values are held: l is constant there and v = a = 0, so v and a jump
    at the table ends unless the table starts/ends at rest (end the table
    with a few flat rows, or start it at t = 0 and run past its end only if
    it ends at rest).

    Breakpoints: the table ends (v, a may jump) and, with
    ``knot_breakpoints`` (default true), every interior point where the
    spline's third derivative jumps (all but the first two and last two).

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
    >>> p = TableProfile(t=(0.0, 1.0, 2.0, 3.0), l=(0.0, 1.0, 8.0, 27.0))
    >>> round(float(p.function()(1.5)[0]), 12)    # t^3 is reproduced
    3.375
    """

    kind: ClassVar[str] = "table"
    t: tuple = ()
    l: tuple = ()
    file: str = ""
    knot_breakpoints: bool = True

    def __post_init__(self):
        if len(self.t) != len(self.l) or len(self.t) < 4:
            raise ProfileError(f"table {self.file!r}: needs at least 4 rows of (t, l), got {len(self.t)}")
        if np.any(np.diff(np.asarray(self.t, float)) <= 0):
            raise ProfileError(f"table {self.file!r}: column t must be strictly increasing")

    def position(self, t):
        tg = [float(x) for x in self.t]
        spline = ca.interpolant("table", "bspline", [tg], [float(x) for x in self.l])
        inside = spline(t)
        # CasADi's B-spline is 0 outside its grid; hold the end values instead
        return ca.if_else(t < tg[0], self.l[0] + 0.0 * t, ca.if_else(t > tg[-1], self.l[-1] + 0.0 * t, inside))

    def breakpoints(self, t_end):
        times = [self.t[0], self.t[-1]]
        if self.knot_breakpoints:
            times += list(self.t[2:-2])
        return _inside(times, t_end)

    def config(self):
        return {"kind": self.kind, "file": self.file, "knot_breakpoints": self.knot_breakpoints}

    def describe(self):
        return self.config() | {"rows": len(self.t), "t_first": float(self.t[0]), "t_last": float(self.t[-1]),
                                "interpolation": "cubic spline, not-a-knot (casadi bspline); end values held"}


# Names an `expression` profile may use; everything else is rejected.
_EXPR_FUNCTIONS = {
    "sin": ca.sin, "cos": ca.cos, "tan": ca.tan, "exp": ca.exp, "log": ca.log, "sqrt": ca.sqrt,
    "tanh": ca.tanh, "fabs": ca.fabs, "abs": ca.fabs, "fmin": ca.fmin, "fmax": ca.fmax, "if_else": ca.if_else,
}
_EXPR_CONSTANTS = {"pi": math.pi, "e": math.e}
_EXPR_NODES = (ast.Expression, ast.BinOp, ast.UnaryOp, ast.Call, ast.Name, ast.Load, ast.Constant, ast.Compare,
               ast.Add, ast.Sub, ast.Mult, ast.Div, ast.Pow, ast.USub, ast.UAdd,
               ast.Lt, ast.LtE, ast.Gt, ast.GtE, ast.Eq, ast.NotEq)


def _parse_expression(expr: str, key: str) -> ast.Expression:
    """Parse ``expr`` and check it uses only arithmetic, t, and the allowed names."""
    allowed = sorted({"t", *_EXPR_CONSTANTS, *_EXPR_FUNCTIONS})
    if "__" in expr:
        raise ProfileError(f"{key} = {expr!r}: '__' is not allowed; use only t, numbers, + - * / ** "
                           f"and {', '.join(allowed)}")
    try:
        tree = ast.parse(expr.strip(), mode="eval")
    except SyntaxError as exc:
        raise ProfileError(f"{key} = {expr!r}: not a valid expression ({exc.msg})") from None
    for node in ast.walk(tree):
        if not isinstance(node, _EXPR_NODES):
            what = ast.unparse(node) if isinstance(node, ast.expr) else type(node).__name__
            raise ProfileError(f"{key} = {expr!r}: {what!r} ({type(node).__name__}) is not allowed; use only t, "
                               f"numbers, + - * / **, single comparisons and {', '.join(allowed)}")
        if isinstance(node, ast.Name) and node.id not in allowed:
            raise ProfileError(f"{key} = {expr!r}: name {node.id!r} is not allowed; allowed names: {', '.join(allowed)}")
        if isinstance(node, ast.Call) and (not isinstance(node.func, ast.Name) or node.func.id not in _EXPR_FUNCTIONS
                                           or node.keywords):
            raise ProfileError(f"{key} = {expr!r}: only calls of {', '.join(sorted(_EXPR_FUNCTIONS))} "
                               "with positional arguments are allowed")
        if isinstance(node, ast.Constant) and not _is_number(node.value):
            raise ProfileError(f"{key} = {expr!r}: constant {node.value!r} is not a real number")
        if isinstance(node, ast.Compare) and len(node.ops) != 1:
            # `0 < t < 1` would call bool() on a symbolic value
            raise ProfileError(f"{key} = {expr!r}: chained comparisons are not allowed; nest if_else instead")
    return tree


class _FloatConstants(ast.NodeTransformer):
    # int ** int is exact in Python and can take forever (10**10**10); floats overflow fast
    def visit_Constant(self, node):
        return ast.copy_location(ast.Constant(float(node.value)), node)


@dataclass(frozen=True)
class ExpressionProfile(Profile):
    """l(t) given as a formula string in ``t``, evaluated in a closed namespace.

    Allowed: numbers, t, pi, e, + - * / **, single comparisons (for
    ``if_else``), and sin, cos, tan, exp, log, sqrt, tanh, fabs/abs, fmin,
    fmax, if_else. Attribute access, other names, keyword arguments and
    anything containing ``__`` are rejected before evaluation; evaluation
    itself runs with empty ``__builtins__``. l, v and a must be finite at
    t = 0.

    Examples
    --------
    >>> p = ExpressionProfile(expr="0.01*sin(pi*t)")
    >>> round(float(p.function()(0.5)[0]), 6)
    0.01
    """

    kind: ClassVar[str] = "expression"
    expr: str = "0"
    breakpoints_: tuple = field(default=(), metadata={"key": "breakpoints"})

    def __post_init__(self):
        _parse_expression(self.expr, "expr")
        l, v, a = (float(x) for x in self.function()(0.0))
        if not all(math.isfinite(x) for x in (l, v, a)):
            raise ProfileError(f"expr = {self.expr!r}: l, v, a at t = 0 are {l}, {v}, {a}; they must be finite")

    def position(self, t):
        tree = _FloatConstants().visit(_parse_expression(self.expr, "expr"))
        namespace = {"__builtins__": {}, "t": t, **_EXPR_CONSTANTS, **_EXPR_FUNCTIONS}
        try:
            value = eval(compile(ast.fix_missing_locations(tree), "<expr>", "eval"), namespace)  # noqa: S307 (checked AST)
        except (ArithmeticError, TypeError, RuntimeError) as exc:
            raise ProfileError(f"expr = {self.expr!r}: cannot evaluate ({exc})") from None
        value = ca.SX(value) if _is_number(value) else value
        if value.shape != (1, 1):
            raise ProfileError(f"expr = {self.expr!r}: must be a scalar expression, got shape {value.shape}")
        return value + 0.0 * t

    def breakpoints(self, t_end):
        return _inside(self.breakpoints_, t_end)

    def config(self):
        return {"kind": self.kind, "expr": self.expr, "breakpoints": [float(x) for x in self.breakpoints_]}


# ---------------------------------------------------------------------------
# config -> profile
# ---------------------------------------------------------------------------

#: per kind: key -> (default, check); check(key, value) returns the clean value
def _positive(key, v):
    return check_number(key, v, low=0.0, low_open=True)


def _finite(key, v):
    return check_number(key, v)


def _string(key, v):
    if not isinstance(v, str) or not v.strip():
        raise ProfileError(f"{key} = {v!r}: expected a non-empty string")
    return v


def _boolean(key, v):
    if not isinstance(v, bool):
        raise ProfileError(f"{key} = {v!r}: expected true or false")
    return v


def _number_list(key, v):
    if not isinstance(v, (list, tuple)):
        raise ProfileError(f"{key} = {v!r}: expected a list of numbers")
    return tuple(check_number(f"{key}[{k}]", x) for k, x in enumerate(v))


_REQUIRED = object()

PROFILE_KEYS: dict[str, dict[str, tuple]] = {
    "paper": {"amplitude": (0.2, _finite), "frequency": (0.1, _positive), "t_start": (1.0, _positive)},
    "sine": {"amplitude": (_REQUIRED, _finite), "frequency": (_REQUIRED, _positive),
             "phase": (0.0, _finite), "offset": (0.0, _finite)},
    "constant": {"value": (0.0, _finite)},
    "smooth_step": {"height": (_REQUIRED, _finite), "t0": (_REQUIRED, _finite), "duration": (_REQUIRED, _positive)},
    "table": {"file": (_REQUIRED, _string), "knot_breakpoints": (True, _boolean)},
    "expression": {"expr": (_REQUIRED, _string), "breakpoints": ((), _number_list)},
}

#: numeric profile keys, the ones a flat `--set amplitude=...` may address
NUMERIC_PROFILE_KEYS = tuple(sorted({k for keys in PROFILE_KEYS.values()
                                     for k, (_, chk) in keys.items() if chk in (_finite, _positive)}))


def profile_from_config(cfg: Mapping[str, Any], base_dir: Path | None = None, *, key_prefix: str = "") -> Profile:
    """Build a :class:`Profile` from a config dict with key ``kind``.

    Parameters
    ----------
    cfg : mapping
        ``{"kind": ..., **parameters}``; see :data:`PROFILE_KEYS` for the
        keys of each kind and their defaults.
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
    >>> profile_from_config({"kind": "paper", "amplitude": 0.3})
    PaperProfile(amplitude=0.3, frequency=0.1, t_start=1.0)
    """
    if not isinstance(cfg, Mapping):
        raise ProfileError(f"{key_prefix or 'profile'} = {cfg!r}: expected a table with key 'kind'")
    kind = cfg.get("kind", _REQUIRED)
    if kind is _REQUIRED or kind not in PROFILE_KEYS:
        got = "missing" if kind is _REQUIRED else f"= {kind!r}"
        raise ProfileError(f"{_join(key_prefix, 'kind')} {got}: allowed kinds are {', '.join(PROFILE_KEYS)}")
    values = _check_profile_keys(kind, cfg, key_prefix)
    if kind == "table":
        return _table_profile(values, base_dir, key_prefix)
    if kind == "expression":
        return _expression_profile(values, key_prefix)
    cls = {"paper": PaperProfile, "sine": SineProfile, "constant": ConstantProfile,
           "smooth_step": SmoothStepProfile}[kind]
    return cls(**values)


def _check_profile_keys(kind: str, cfg: Mapping, key_prefix: str) -> dict:
    spec = PROFILE_KEYS[kind]
    for key in cfg:
        if key != "kind" and key not in spec:
            raise ProfileError(unknown_key_message(_join(key_prefix, key), ["kind", *spec])
                               + f" (for kind = {kind!r})")
    values = {}
    for key, (default, check) in spec.items():
        full = _join(key_prefix, key)
        if key not in cfg:
            if default is _REQUIRED:
                raise ProfileError(f"{full} is missing: kind {kind!r} needs {', '.join(k for k, (d, _) in spec.items() if d is _REQUIRED)}")
            values[key] = default
        else:
            values[key] = check(full, cfg[key])
    return values


def _table_profile(values: dict, base_dir: Path | None, key_prefix: str) -> TableProfile:
    key = _join(key_prefix, "file")
    path = Path(values["file"]).expanduser()
    if not path.is_absolute():
        path = (Path(base_dir) if base_dir is not None else Path.cwd()) / path
    path = path.resolve()
    t, l = read_table(path, key)
    try:
        return TableProfile(t=t, l=l, file=str(path), knot_breakpoints=values["knot_breakpoints"])
    except ProfileError as exc:
        raise ProfileError(f"{key}: {exc}") from None


def read_table(path: Path, key: str = "file") -> tuple[tuple[float, ...], tuple[float, ...]]:
    """Read a CSV with header ``t,l`` (extra whitespace allowed) into two tuples.

    Examples
    --------
    >>> import tempfile, os
    >>> f = os.path.join(tempfile.mkdtemp(), "p.csv")
    >>> _ = open(f, "w").write("t,l\\n0,0\\n1,1\\n2,4\\n3,9\\n")
    >>> read_table(Path(f))[1]
    (0.0, 1.0, 4.0, 9.0)
    """
    try:
        with open(path, newline="") as fh:
            rows = [r for r in csv.reader(fh) if r and any(c.strip() for c in r)]
    except OSError as exc:
        raise ProfileError(f"{key} = {str(path)!r}: cannot read ({exc.strerror})") from None
    header = [c.strip() for c in rows[0]] if rows else []
    if header != ["t", "l"]:
        raise ProfileError(f"{key} = {str(path)!r}: first row must be the header 't,l', got {','.join(header)!r}")
    t, l = [], []
    for lineno, row in enumerate(rows[1:], start=2):
        try:
            tv, lv = (float(c) for c in row)
        except ValueError:
            raise ProfileError(f"{key} = {str(path)!r}, row {lineno}: expected two numbers t,l, got {row!r}") from None
        if not (math.isfinite(tv) and math.isfinite(lv)):
            raise ProfileError(f"{key} = {str(path)!r}, row {lineno}: values must be finite, got {row!r}")
        t.append(tv)
        l.append(lv)
    if len(t) < 4:
        raise ProfileError(f"{key} = {str(path)!r}: needs at least 4 data rows, got {len(t)}")
    bad = [k for k in range(1, len(t)) if t[k] <= t[k - 1]]
    if bad:
        raise ProfileError(f"{key} = {str(path)!r}: t must be strictly increasing; row {bad[0] + 2} has t = {t[bad[0]]}"
                           f" after {t[bad[0] - 1]}")
    return tuple(t), tuple(l)


def _expression_profile(values: dict, key_prefix: str) -> ExpressionProfile:
    try:
        return ExpressionProfile(expr=values["expr"], breakpoints_=values["breakpoints"])
    except ProfileError as exc:
        # the profile names the key as bare `expr`; put it in context
        msg = str(exc)
        raise ProfileError(_join(key_prefix, msg) if key_prefix and msg.startswith("expr") else msg) from None


# ---------------------------------------------------------------------------
# actuators -> cables
# ---------------------------------------------------------------------------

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
    >>> act = Actuation({"A": ConstantProfile(0.1)}, {"A": [1, 2]}, m=2)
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
                    raise ProfileError(f"cable {c} is driven by both actuator {owner[c]!r} and {name!r}; "
                                       "each cable needs exactly one actuator")
                owner[c] = name
        missing = [c for c in range(1, self.m + 1) if c not in owner]
        if missing:
            raise ProfileError(f"cables {missing} are driven by no actuator; to hold them still add e.g. "
                               f"[actuators.hold] cables = {missing}, kind = \"constant\", value = 0.0")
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
        return {"m": self.m, "cable_actuator": list(self.cable_actuator),
                "actuators": {name: {"cables": list(self.cables[name]), **p.describe()}
                              for name, p in self.profiles.items()}}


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
            raise ProfileError(f"grouping = 'pairs' needs an even number of cables, got m = {m}; "
                               "use grouping = 'each' or list the actuators explicitly")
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
    profiles = {name: (PaperProfile() if name == "A" else ConstantProfile(0.0)) for name in groups}
    return Actuation(profiles, groups, m)


def fig9_actuation(m: int = 4) -> Actuation:
    """The paper's Figure 9 case: every cable its own actuator, l = 0.01 sin(pi t).

    Examples
    --------
    >>> fig9_actuation().profile_of(3)
    SineProfile(amplitude=0.01, frequency=0.5, phase=0.0, offset=0.0)
    """
    groups = default_groups(m, "each")
    return Actuation({name: SineProfile(amplitude=0.01, frequency=0.5) for name in groups}, groups, m)


def actuation_from_config(cfg: Mapping[str, Any], m: int, base_dir: Path | None = None,
                          *, key_prefix: str = "actuators") -> Actuation:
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
        profiles[name] = profile_from_config({k: v for k, v in sub.items() if k != "cables"}, base_dir,
                                             key_prefix=where)
    return Actuation(profiles, cables, m)


def _grouped_actuation(cfg: Mapping, m: int, base_dir: Path | None, key_prefix: str) -> Actuation:
    for key in cfg:
        if key not in ("grouping", "profile"):
            raise ProfileError(unknown_key_message(f"{key_prefix}.{key}", ["grouping", "profile"])
                               + " (with grouping, list no actuators; use the explicit form instead)")
    for key in ("grouping", "profile"):
        if key not in cfg:
            raise ProfileError(f"{key_prefix}.{key} is missing: the shorthand needs both grouping and profile")
    grouping = cfg["grouping"]
    if grouping not in ("pairs", "each"):
        raise ProfileError(f"{key_prefix}.grouping = {grouping!r}: allowed values are 'pairs', 'each'")
    groups = default_groups(m, grouping)
    profile = profile_from_config(cfg["profile"], base_dir, key_prefix=f"{key_prefix}.profile")
    return Actuation({name: profile for name in groups}, groups, m)
