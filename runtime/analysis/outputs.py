"""Named scalar outputs of a result Dataset, for sensitivity studies.

Each name maps a result Dataset (see :mod:`cableswing.core.result_dataset`) to
one number. All definitions are over the *output grid samples*
``ds.time`` (step ``solver.dt``, both ends included), not over the
integrator's internal steps: a peak is the largest sampled value, an RMS the
root mean square of the samples. A derivative version of an output must
differentiate exactly these definitions (e.g. a peak at the sample where
it is attained).

================  =========  =========================================================
name              unit       definition (T_i(t_k): tension of cable i at sample k)
================  =========  =========================================================
peak_tension      N          max_k max_i T_i(t_k)
peak_tension_<i>  N          max_k T_i(t_k)
tension_range     N          max_i (max_k T_i(t_k) - min_k T_i(t_k)): the largest swing
                             of any one cable's tension
tension_range_<i> N          max_k T_i(t_k) - min_k T_i(t_k)
peak_roll         rad        max_k |alpha(t_k)|
peak_pitch        rad        max_k |beta(t_k)|
rms_u_end         m          max_i sqrt(mean_k u_end_i(t_k)^2): the largest per-cable
                             RMS of the platform-end axial displacement (measured from
                             the unstretched cable, so it includes the static stretch)
rms_u_end_<i>     m          sqrt(mean_k u_end_i(t_k)^2)
tension_at:<t>    N          shorthand for tension_at:<t>_1 .. tension_at:<t>_m
tension_at:<t>_i  N          T_i(t), linearly interpolated between the two samples
                             around t (exact when t is a sample); 0 <= t <= t_end
tension_range_after:<t>  N   shorthand for tension_range_after:<t>_1 .. _m
tension_range_after:<t>_i N  max_{t_k >= t} T_i(t_k) - min_{t_k >= t} T_i(t_k): the
                             band after a settling time; 0 <= t < t_end
peak_roll_after:<t>  rad     max_{t_k >= t} |alpha(t_k)|; 0 <= t < t_end
================  =========  =========================================================

Cables are numbered from 1, as the Dataset's ``cable`` coordinate.

Examples
--------
>>> import numpy as np, xarray as xr
>>> t = np.array([0.0, 0.5, 1.0])
>>> ds = xr.Dataset({"tension": (("time", "cable"), [[3.0, 4.0], [5.0, 4.5], [2.0, 4.0]])},
...                 coords={"time": t, "cable": [1, 2]})
>>> expand_outputs(["peak_tension", "tension_at:0.25"], m=2, t_end=1.0)
['peak_tension', 'tension_at:0.25_1', 'tension_at:0.25_2']
>>> evaluate_outputs(ds, ["peak_tension", "tension_range_2", "tension_at:0.25_1"]).tolist()
[5.0, 0.5, 4.0]
>>> evaluate_outputs(ds, ["tension_range_after:0.5_1", "tension_range_after:0.5_2"]).tolist()
[3.0, 0.5]
"""

from __future__ import annotations

import re
from collections.abc import Callable, Iterable
from dataclasses import dataclass

import numpy as np
import xarray as xr

from ..config.checks import ScenarioError


class OutputError(ScenarioError):
    """An output name is unknown or out of range; the message lists the allowed names."""


def _per_cable_peak(ds: xr.Dataset) -> np.ndarray:
    return ds.tension.values.max(axis=0)


def _per_cable_range(ds: xr.Dataset) -> np.ndarray:
    t = ds.tension.values
    return t.max(axis=0) - t.min(axis=0)


def _per_cable_rms_u_end(ds: xr.Dataset) -> np.ndarray:
    u = ds.u_end.values
    return np.sqrt(np.mean(u * u, axis=0))


@dataclass(frozen=True)
class Output:
    """One output family: a per-cable vector (``per_cable``) or one scalar, from a Dataset."""

    unit: str
    description: str
    compute: Callable[[xr.Dataset], np.ndarray | float]
    per_cable: bool


#: the output families; a per-cable family answers NAME (max over cables) and NAME_<i>
OUTPUTS: dict[str, Output] = {
    "peak_tension": Output("N", "largest sampled tension", _per_cable_peak, True),
    "tension_range": Output("N", "max - min of the sampled tension", _per_cable_range, True),
    "rms_u_end": Output("m", "RMS of the sampled end displacement u_end", _per_cable_rms_u_end, True),
    "peak_roll": Output("rad", "largest sampled |alpha|", lambda ds: float(np.abs(ds.alpha.values).max()), False),
    "peak_pitch": Output("rad", "largest sampled |beta|", lambda ds: float(np.abs(ds.beta.values).max()), False),
}
TENSION_AT = "tension_at"
#: the families of the samples at and after a time t (a settling time): (unit, per cable)
AFTER = {"tension_range_after": ("N", True), "peak_roll_after": ("rad", False)}
#: the families with a time in their name
TIMED = (TENSION_AT, *AFTER)

_SUFFIX = re.compile(r"(?P<base>[a-z_]+?)_(?P<cable>\d+)")
_AT = re.compile(rf"(?P<family>{'|'.join(TIMED)}):(?P<t>[^_]+)(?:_(?P<cable>\d+))?")


def allowed_outputs(m: int | None = None) -> str:
    """The output names this module understands, as one line for error messages."""
    cables = f"1..{m}" if m else "1..m"
    names = [f"{k}, {k}_<i>" if o.per_cable else k for k, o in OUTPUTS.items()]
    timed = [f"{k}:<t>, {k}:<t>_<i>" if k == TENSION_AT or AFTER[k][1] else f"{k}:<t>" for k in TIMED]
    return f"{', '.join(names)}, {', '.join(timed)} (i = cable {cables}, t in s)"


def _unknown(name: str, m: int | None, why: str = "unknown output") -> OutputError:
    import difflib

    close = difflib.get_close_matches(name, [*OUTPUTS, *TIMED], n=2)
    hint = f"; did you mean {' or '.join(map(repr, close))}?" if close else ""
    return OutputError(f"{why} {name!r}{hint} Allowed: {allowed_outputs(m)}")


def _cable(name: str, text: str | None, m: int) -> int | None:
    if text is None:
        return None
    i = int(text)
    if not 1 <= i <= m:
        raise _unknown(name, m, f"cable {i} is out of range (1..{m}) in output")
    return i


def _time(name: str, text: str, t_end: float | None, before_end: bool = False) -> float:
    # ``before_end``: an output over the samples after t needs at least one interval of them, so t < t_end
    try:
        t = float(text)
    except ValueError:
        raise _unknown(name, None, f"time {text!r} is not a number in output") from None
    past = t_end is not None and (t >= t_end if before_end else t > t_end)
    if not np.isfinite(t) or t < 0 or past:
        op = "<" if before_end else "<="
        limit = f"0 <= t {op} t_end = {t_end:g} s" if t_end is not None else f"0 <= t {op} t_end"
        raise OutputError(f"output {name!r}: time t = {text} s is outside the simulated interval; allowed: {limit}")
    return t


def parse_output(name: str, m: int, t_end: float | None = None) -> tuple[str, int | None, float | None]:
    """Split an output name into (family, cable or None, time or None), checking it.

    Raises
    ------
    OutputError
        Unknown family, cable outside 1..m, or a time outside [0, t_end] ([0, t_end) for the ``*_after``
        families), or a cable given to a family that has none (``peak_roll_after:<t>``).

    Examples
    --------
    >>> parse_output("peak_tension_3", m=4), parse_output("tension_at:2.5_1", m=4, t_end=20.0)
    (('peak_tension', 3, None), ('tension_at', 1, 2.5))
    """
    if not isinstance(name, str):
        raise OutputError(f"output {name!r}: expected a name (str). Allowed: {allowed_outputs(m)}")
    at = _AT.fullmatch(name)
    if at:
        family = at["family"]
        if at["cable"] is not None and family in AFTER and not AFTER[family][1]:
            raise _unknown(name, m, f"{family} is one value for the platform, not per cable: no cable in output")
        return family, _cable(name, at["cable"], m), _time(name, at["t"], t_end, before_end=family in AFTER)
    if name in OUTPUTS:
        return name, None, None
    suffixed = _SUFFIX.fullmatch(name)
    if suffixed and suffixed["base"] in OUTPUTS and OUTPUTS[suffixed["base"]].per_cable:
        return suffixed["base"], _cable(name, suffixed["cable"], m), None
    raise _unknown(name, m)


def expand_outputs(names: Iterable[str], m: int, t_end: float | None = None) -> list[str]:
    """Check output names and expand ``tension_at:<t>`` and ``tension_range_after:<t>`` into one name per
    cable; duplicates are refused."""
    out: list[str] = []
    for name in names:
        family, cable, _ = parse_output(name, m, t_end)
        per_cable = family == TENSION_AT or (family in AFTER and AFTER[family][1])
        out += [f"{name}_{i}" for i in range(1, m + 1)] if per_cable and cable is None else [name]
    dup = sorted({n for n in out if out.count(n) > 1})
    if dup:
        raise OutputError(f"outputs {dup} are asked for more than once")
    if not out:
        raise OutputError(f"no outputs asked for. Allowed: {allowed_outputs(m)}")
    return out


def evaluate_outputs(ds: xr.Dataset, names: Iterable[str]) -> np.ndarray:
    """The outputs ``names`` (already expanded, see :func:`expand_outputs`) of one result, as floats."""
    m, t_end = ds.sizes["cable"], float(ds.time.values[-1])
    values, cache = [], {}
    for name in names:
        family, cable, t = parse_output(name, m, t_end)
        if family == TENSION_AT:
            if cable is None:
                raise OutputError(f"output {name!r} stands for one value per cable: expand it with expand_outputs")
            values.append(float(np.interp(t, ds.time.values, ds.tension.values[:, cable - 1])))
            continue
        if family in AFTER:
            values.append(_after(ds, name, family, cable, t))
            continue
        if family not in cache:  # a family is computed once for all its cables
            cache[family] = OUTPUTS[family].compute(ds)
        vec = cache[family]
        values.append(
            float(vec) if not OUTPUTS[family].per_cable else float(np.max(vec) if cable is None else vec[cable - 1])
        )
    return np.array(values, float)


def _after(ds: xr.Dataset, name: str, family: str, cable: int | None, t: float) -> float:
    # a sample that lands on t up to rounding (the grid is k * dt) is at t, not before it
    k = ds.time.values >= t - 1e-9 * max(1.0, abs(t))
    if family == "peak_roll_after":
        return float(np.abs(ds.alpha.values[k]).max())
    if cable is None:
        raise OutputError(f"output {name!r} stands for one value per cable: expand it with expand_outputs")
    ten = ds.tension.values[k, cable - 1]
    return float(ten.max() - ten.min())


def output_unit(name: str) -> str:
    """The SI unit of an output name.

    Examples
    --------
    >>> output_unit("peak_roll"), output_unit("tension_at:3_2"), output_unit("peak_roll_after:2")
    ('rad', 'N', 'rad')
    """
    family, _, _ = parse_output(name, m=10**6)
    return "N" if family == TENSION_AT else AFTER[family][0] if family in AFTER else OUTPUTS[family].unit
