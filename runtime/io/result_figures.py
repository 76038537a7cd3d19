"""Figures of a result Dataset: the paper's Figures 6 to 9.

Every function takes the result ``xarray.Dataset`` (coordinates ``time``,
``cable``, ``mode``; variables ``tension``, ``x``..``gamma``, ``u_end``,
``q``, ``qd``, ...), writes one PNG atomically (temp file, then
``os.replace``) and returns its path. Rendering uses matplotlib's Agg
canvas directly on a ``Figure``: no pyplot, no GUI, and no change to the
global backend of whoever imports this module.

Examples
--------
>>> import numpy as np, xarray as xr, tempfile
>>> t = np.linspace(0, 1, 11)
>>> ds = xr.Dataset({"tension": (("time", "cable"), np.full((11, 2), 3.0e4))},
...                 coords={"time": t, "cable": [1, 2]}, attrs={"case": "demo"})
>>> plot_tensions(ds, Path(tempfile.mkdtemp()) / "t.png").name
't.png'
"""

from __future__ import annotations

import json
from functools import partial
from pathlib import Path

import numpy as np

from .figure_pool import Drawing, draw
from .figures import FONT, LINESTYLES, new_figure, require, save_figure, style_axes, titled


def _per_cable(ax, ds, var: str, scale: float) -> None:
    t = ds["time"].values
    for k, c in enumerate(ds["cable"].values):
        ax.plot(
            t, ds[var].sel(cable=c).values * scale, label=f"cable {int(c)}", lw=1.6, ls=LINESTYLES[k % len(LINESTYLES)]
        )


def _slack_spans(ax, ds) -> None:
    """Shade the output intervals in which a cable was slack (the result's ``slack`` attribute)."""
    slack = json.loads(ds.attrs.get("slack", "{}") or "{}")
    spans = sorted({tuple(s) for cable_spans in slack.get("intervals", {}).values() for s in cable_spans})
    for j, (a, b) in enumerate(spans):
        ax.axvspan(a, b, color="tab:red", alpha=0.2, lw=0, label="a cable slack" if j == 0 else None)


def _per_cable_figure(ds, path, var: str, scale: float, ylabel: str, title: str, slack: bool = False) -> Path:
    """One panel, one line per cable, of ``var`` times ``scale`` against time (``slack``: shade slack spans)."""
    import matplotlib

    require(ds, var)
    with matplotlib.rc_context(FONT):
        fig, (ax,) = new_figure()
        _per_cable(ax, ds, var, scale)
        if slack:
            _slack_spans(ax, ds)
        ax.set_xlabel("time t [s]")
        style_axes(ax, ylabel)
        fig.suptitle(titled(title, ds))
        return save_figure(fig, path)


def plot_tensions(ds, path) -> Path:
    """Cable tensions at the platform joints vs time, kN (the paper's Figure 7)."""
    return _per_cable_figure(ds, path, "tension", 1e-3, "tension [kN]", "Fig. 7: cable tensions", slack=True)


def plot_pose(ds, path) -> Path:
    """Platform translations (mm) and rotations (degrees) vs time (the paper's Figure 6).

    Examples
    --------
    >>> # see the module example
    """
    import matplotlib

    require(ds, "x", "y", "z", "alpha", "beta", "gamma")
    t = ds["time"].values
    with matplotlib.rc_context(FONT):
        fig, (ax_t, ax_r) = new_figure(2, height=7.0)
        for k, var in enumerate(("x", "y", "z")):
            ax_t.plot(t, ds[var].values * 1e3, label=var, lw=1.6, ls=LINESTYLES[k])
        for k, (var, sym) in enumerate((("alpha", "\u03b1"), ("beta", "\u03b2"), ("gamma", "\u03b3"))):
            ax_r.plot(t, np.degrees(ds[var].values), label=f"{sym} ({var})", lw=1.6, ls=LINESTYLES[k])
        style_axes(ax_t, "translation [mm]")
        style_axes(ax_r, "rotation [deg]")
        ax_t.set_title("centroid translation x, y, z")
        ax_r.set_title("roll-pitch-yaw angles")
        ax_r.set_xlabel("time t [s]")
        fig.suptitle(titled("Fig. 6: platform pose", ds))
        return save_figure(fig, path)


def plot_displacement(ds, path) -> Path:
    """Axial displacement of each cable's platform end u_i(1, t), mm (the paper's Figure 8)."""
    return _per_cable_figure(ds, path, "u_end", 1e3, "end displacement u(1, t) [mm]", "Fig. 8: cable end displacement")


def _mode_label(ds, mode: str | None) -> str:
    labels = [str(m) for m in ds["mode"].values]
    if mode is None:
        # q_11 in the paper is the first *sine* mode; the enriched basis puts U0 before it
        return "U1" if "U1" in labels else labels[0]
    if mode not in labels:
        raise KeyError(f"mode {mode!r} is not in the result; modes are {', '.join(labels)}")
    return mode


def plot_phase(ds, path, *, cable: int = 1, mode: str | None = None) -> Path:
    """Phase portrait of one modal coordinate, q vs its rate (the paper's Figure 9, q_11).

    Parameters
    ----------
    ds : xarray.Dataset
        Result with ``q`` and ``qd`` over (time, cable, mode).
    path : path-like
        PNG to write.
    cable : int
        1-based cable number (default 1).
    mode : str, optional
        Mode label; default ``"U1"`` (the first sine mode) or the first label.

    Examples
    --------
    >>> # see the module example
    """
    import matplotlib

    require(ds, "q", "qd")
    label = _mode_label(ds, mode)
    q = ds["q"].sel(cable=cable, mode=label).values * 1e3
    qd = ds["qd"].sel(cable=cable, mode=label).values * 1e3
    with matplotlib.rc_context(FONT):
        fig, (ax,) = new_figure(height=6.0)
        ax.plot(q, qd, lw=0.9, color="tab:blue", label="trajectory")
        ax.plot(q[:1], qd[:1], "o", color="tab:green", label=f"start t = {ds['time'].values[0]:g} s")
        ax.plot(q[-1:], qd[-1:], "s", color="tab:red", mfc="none", ms=9, label=f"end t = {ds['time'].values[-1]:g} s")
        ax.set_xlabel("q [mm]")
        style_axes(ax, "dq/dt [mm/s]")
        fig.suptitle(titled(f"Fig. 9: phase portrait of q_{cable}{label[1:]} (cable {cable}, mode {label})", ds))
        return save_figure(fig, path)


#: file name -> plotting function, in the order plot_all writes them
FIGURES = {
    "tensions.png": plot_tensions,
    "pose.png": plot_pose,
    "displacement.png": plot_displacement,
    "phase_q11.png": plot_phase,
}


def plot_rope_tension(ds, path) -> Path:
    """The tension along each rope: its envelope over the run against the material position s, the static
    tension beside it, and the largest tension marked (docs/model.md section 12)."""
    import matplotlib

    require(ds, "rope_tension_envelope_max", "rope_tension_envelope_min", "station_s", "rope_tension_max")
    with matplotlib.rc_context(FONT):
        fig, (ax,) = new_figure()
        for k, c in enumerate(ds["cable"].values):
            s = ds.station_s.sel(cable=c).values
            line = ax.plot(
                s,
                ds.rope_tension_envelope_max.sel(cable=c).values * 1e-3,
                lw=1.6,
                ls=LINESTYLES[k % len(LINESTYLES)],
                label=f"cable {int(c)}: max, min over the run",
            )[0]
            ax.plot(
                s,
                ds.rope_tension_envelope_min.sel(cable=c).values * 1e-3,
                lw=1.2,
                color=line.get_color(),
                ls=LINESTYLES[k % len(LINESTYLES)],
            )
            ax.plot(
                float(ds.rope_tension_max_station.sel(cable=c)),
                float(ds.rope_tension_max.sel(cable=c)) * 1e-3,
                "o",
                color=line.get_color(),
            )
        ax.set_xlabel("material position s from the actuator end [m] (the joint at s = L)")
        style_axes(ax, "rope tension [kN]")
        fig.suptitle(titled("tension along the ropes (dots: the largest)", ds))
        return save_figure(fig, path)


#: the slowest of the figures (two panels; CPU of the demo's: 0.89 s against 0.46 to 0.55 s for the others,
#: constrained layout 60 % of it), which the figure workers start first
SLOWEST = ("pose.png",)


def figures_to_draw(ds, out_dir) -> dict[str, Drawing]:
    """The figures :func:`plot_all` writes into ``out_dir``, by file name, each ready to draw."""
    out_dir = Path(out_dir)
    drawn = {name: partial(fn, ds, out_dir / name) for name, fn in FIGURES.items()}
    if "rope_tension_envelope_max" in ds:
        drawn["rope_tension.png"] = partial(plot_rope_tension, ds, out_dir / "rope_tension.png")
    return drawn


def plot_all(ds, out_dir, workers: int | None = None) -> list[Path]:
    """Write tensions.png, pose.png, displacement.png, phase_q11.png and, for a result with the rope's tension
    field, rope_tension.png into ``out_dir``; ``workers``: processes that draw them at once (default: one per
    core, on Linux; :mod:`cableswing.io.figure_pool`).

    Examples
    --------
    >>> # see the module example; returns the paths
    """
    return draw(figures_to_draw(ds, out_dir), workers, first=SLOWEST)
