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

import os
import tempfile
from pathlib import Path

import numpy as np

DPI = 130
FIGSIZE = (8.0, 4.8)
FONT = {"font.size": 11, "axes.titlesize": 12, "axes.labelsize": 11, "legend.fontsize": 10}
# symmetric cases put several curves on top of each other; dashes keep each one visible
LINESTYLES = ("-", "--", "-.", ":")


def case_name(ds) -> str:
    """The case name stored in the Dataset's attributes ("" if none).

    Looks at ``case``, ``name``, ``scenario`` in that order.

    Examples
    --------
    >>> import xarray as xr
    >>> case_name(xr.Dataset(attrs={"name": "paper-swing"}))
    'paper-swing'
    """
    for key in ("case", "name", "scenario"):
        value = ds.attrs.get(key)
        if isinstance(value, str) and value:
            return value
    return ""


def _title(figure: str, ds) -> str:
    name = case_name(ds)
    return f"{figure} - {name}" if name else figure


def _require(ds, *names: str) -> None:
    missing = [n for n in names if n not in ds.variables]
    if missing:
        raise KeyError(f"result Dataset lacks {', '.join(missing)} needed for this figure; "
                       f"it has {', '.join(sorted(map(str, ds.data_vars)))}")


def _new_figure(nrows: int = 1, height: float = FIGSIZE[1]):
    # Figure + Agg canvas: headless and leaves matplotlib's global backend alone
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(FIGSIZE[0], height), layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(nrows, 1, sharex=True, squeeze=False)[:, 0]
    return fig, axes


def _save(fig, path) -> Path:
    """Write ``fig`` to ``path`` via a temp file in the same directory, so no half-written PNG remains."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.stem}-", suffix=".png", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as fh:
            fig.savefig(fh, format="png", dpi=DPI)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def _style(ax, ylabel: str, legend: bool = True) -> None:
    ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.3)
    if legend:
        # outside the axes, so it never hides a curve
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)


def _per_cable(ax, ds, var: str, scale: float) -> None:
    t = ds["time"].values
    for k, c in enumerate(ds["cable"].values):
        ax.plot(t, ds[var].sel(cable=c).values * scale, label=f"cable {int(c)}", lw=1.6,
                ls=LINESTYLES[k % len(LINESTYLES)])


def _per_cable_figure(ds, path, var: str, scale: float, ylabel: str, title: str) -> Path:
    """One panel, one line per cable, of ``var`` times ``scale`` against time."""
    import matplotlib

    _require(ds, var)
    with matplotlib.rc_context(FONT):
        fig, (ax,) = _new_figure()
        _per_cable(ax, ds, var, scale)
        ax.set_xlabel("time t [s]")
        _style(ax, ylabel)
        fig.suptitle(_title(title, ds))
        return _save(fig, path)


def plot_tensions(ds, path) -> Path:
    """Cable tensions at the platform joints vs time, kN (the paper's Figure 7)."""
    return _per_cable_figure(ds, path, "tension", 1e-3, "tension [kN]", "Fig. 7: cable tensions")


def plot_pose(ds, path) -> Path:
    """Platform translations (mm) and rotations (degrees) vs time (the paper's Figure 6).

    Examples
    --------
    >>> # see the module example
    """
    import matplotlib

    _require(ds, "x", "y", "z", "alpha", "beta", "gamma")
    t = ds["time"].values
    with matplotlib.rc_context(FONT):
        fig, (ax_t, ax_r) = _new_figure(2, height=7.0)
        for k, var in enumerate(("x", "y", "z")):
            ax_t.plot(t, ds[var].values * 1e3, label=var, lw=1.6, ls=LINESTYLES[k])
        for k, (var, sym) in enumerate((("alpha", "\u03b1"), ("beta", "\u03b2"), ("gamma", "\u03b3"))):
            ax_r.plot(t, np.degrees(ds[var].values), label=f"{sym} ({var})", lw=1.6, ls=LINESTYLES[k])
        _style(ax_t, "translation [mm]")
        _style(ax_r, "rotation [deg]")
        ax_t.set_title("centroid translation x, y, z")
        ax_r.set_title("roll-pitch-yaw angles")
        ax_r.set_xlabel("time t [s]")
        fig.suptitle(_title("Fig. 6: platform pose", ds))
        return _save(fig, path)


def plot_displacement(ds, path) -> Path:
    """Axial displacement of each cable's platform end u_i(1, t), mm (the paper's Figure 8)."""
    return _per_cable_figure(ds, path, "u_end", 1e3, "end displacement u(1, t) [mm]",
                             "Fig. 8: cable end displacement")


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

    _require(ds, "q", "qd")
    label = _mode_label(ds, mode)
    q = ds["q"].sel(cable=cable, mode=label).values * 1e3
    qd = ds["qd"].sel(cable=cable, mode=label).values * 1e3
    with matplotlib.rc_context(FONT):
        fig, (ax,) = _new_figure(height=6.0)
        ax.plot(q, qd, lw=0.9, color="tab:blue", label="trajectory")
        ax.plot(q[:1], qd[:1], "o", color="tab:green", label=f"start t = {ds['time'].values[0]:g} s")
        ax.plot(q[-1:], qd[-1:], "s", color="tab:red", mfc="none", ms=9, label=f"end t = {ds['time'].values[-1]:g} s")
        ax.set_xlabel("q [mm]")
        _style(ax, "dq/dt [mm/s]")
        fig.suptitle(_title(f"Fig. 9: phase portrait of q_{cable}{label[1:]} (cable {cable}, mode {label})", ds))
        return _save(fig, path)


#: file name -> plotting function, in the order plot_all writes them
FIGURES = {"tensions.png": plot_tensions, "pose.png": plot_pose,
           "displacement.png": plot_displacement, "phase_q11.png": plot_phase}


def plot_all(ds, out_dir) -> list[Path]:
    """Write tensions.png, pose.png, displacement.png and phase_q11.png into ``out_dir``.

    Examples
    --------
    >>> # see the module example; returns the four paths
    """
    out_dir = Path(out_dir)
    return [fn(ds, out_dir / name) for name, fn in FIGURES.items()]


def _grid_figure(nrows: int, ncols: int, height: float, width: float = FIGSIZE[0]):
    """A Figure with an Agg canvas and an (nrows, ncols) array of axes."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(fig)
    return fig, fig.subplots(nrows, ncols, squeeze=False)


def plot_modes(res, path, count: int = 6) -> Path:
    """The lowest mode shapes: u_i(xi) along every cable (left) and the platform's motion (right).

    Parameters
    ----------
    res : cableswing.runtime.modes.ModalResult
    path : path-like
        PNG to write.
    count : int
        Number of modes, lowest first.
    """
    import matplotlib

    from .modes import POSE, cable_profiles, joint_radius

    model, xi = res.model, np.linspace(0.0, 1.0, 101)
    count = min(count, len(res.frequencies_hz))
    r = joint_radius(model, res.p)
    with matplotlib.rc_context(FONT):
        fig, axes = _grid_figure(count, 2, height=1.9 * count + 0.8, width=9.0)
        for k in range(count):
            shape = res.shapes[:, k]
            u = cable_profiles(model, res.p, shape, xi)
            ax_u, ax_p = axes[k]
            for i in range(model.m):
                ax_u.plot(xi, u[:, i], lw=1.5, ls=LINESTYLES[i % len(LINESTYLES)], label=f"cable {i + 1}")
            ax_u.set_ylabel("u [-]")
            ax_u.set_ylim(-1.1, 1.1)  # shapes are normalised; round-off in the pendulum modes stays flat
            ax_u.set_title(f"mode {k + 1}: {res.frequencies_hz[k]:.4g} Hz, {res.labels[k]}", loc="left")
            ax_u.grid(True, alpha=0.3)
            pose = shape[[model.q_names.index(n) for n in POSE]]
            # rotations times the joint radius: the joints' displacement, comparable with x, y, z
            ax_p.bar(range(6), pose * np.array([1, 1, 1, r, r, r]), color="tab:gray")
            ax_p.set_xticks(range(6), ["x", "y", "z", "r\u03b1", "r\u03b2", "r\u03b3"])
            ax_p.axhline(0.0, color="k", lw=0.6)
            ax_p.set_ylim(-1.05, 1.05)
            ax_p.grid(True, alpha=0.3, axis="y")
        axes[-1, 0].set_xlabel("xi = s / L (0: actuator, 1: platform)")
        axes[0, 0].legend(loc="lower left", fontsize=8, ncols=2)
        axes[0, 1].set_title("platform (r: joint radius)", loc="left")
        fig.suptitle(f"Lowest mode shapes - {model.name} (largest joint or cable displacement 1)")
        return _save(fig, path)


def plot_amplitude_study(rows, path, limit: float = 0.01) -> Path:
    """Linear against exact constraints vs actuator amplitude: relative differences, log scale, 1 % line."""
    import matplotlib

    from .sweeps import MEASURES

    ok = [r for r in rows if "relative_difference" in r]
    amp = np.array([r["amplitude_m"] for r in ok])
    with matplotlib.rc_context(FONT):
        fig, (ax,) = _new_figure()
        for k, key in enumerate((*MEASURES, "tension_pointwise")):
            ax.semilogy(amp, [r["relative_difference"][key] for r in ok], marker="o", lw=1.5,
                        ls=LINESTYLES[k % len(LINESTYLES)], label=key.replace("_", " "))
        ax.axhline(limit, color="k", lw=1.0, ls=":", label=f"{limit:.0%}")
        for r in rows:
            if r["errors"]:
                ax.axvline(r["amplitude_m"], color="tab:red", lw=0.8, alpha=0.5)
        ax.set_xlabel("actuator amplitude [m] (red lines: runs that failed)")
        _style(ax, "|linear - exact| / |exact|")
        fig.suptitle("Linear vs exact constraints (cable 1 tension, roll)")
        return _save(fig, path)


def plot_convergence_histories(study, path) -> Path:
    """u_end and tension of cable 1 vs time, one line per n, one column per basis."""
    import matplotlib

    runs = {k: r for k, r in study["runs"].items() if r.ds is not None}
    bases = sorted({b for b, _ in runs}, key=["paper", "enriched"].index)
    with matplotlib.rc_context(FONT):
        fig, axes = _grid_figure(2, len(bases), height=6.5, width=6.0 * len(bases))
        for j, basis in enumerate(bases):
            for n in sorted(n for b, n in runs if b == basis):
                ds = runs[basis, n].ds
                t = ds["time"].values
                axes[0, j].plot(t, ds.u_end.sel(cable=1).values * 1e3, lw=0.9, label=f"n = {n}")
                axes[1, j].plot(t, ds.tension.sel(cable=1).values * 1e-3, lw=0.9, label=f"n = {n}")
            axes[0, j].set_title(f"{basis} basis", loc="left")
            axes[1, j].set_xlabel("time t [s]")
            for ax, lab in zip(axes[:, j], ("u_end, cable 1 [mm]", "tension, cable 1 [kN]")):
                ax.set_ylabel(lab)
                ax.grid(True, alpha=0.3)
        axes[0, -1].legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
        fig.suptitle("Convergence in the number of modes: cable 1")
        return _save(fig, path)


def plot_convergence_errors(study, path) -> Path:
    """Relative errors vs n, both bases on one log plot: frequencies and stretch vs exact, range vs reference."""
    import matplotlib

    colors = {"tilt about x": "tab:blue", "bounce": "tab:orange", "cable": "tab:green",
              "static_stretch": "tab:purple", "tension_range": "tab:gray"}
    styles = {"paper": "-", "enriched": "--"}
    pts = study["points"]
    with matplotlib.rc_context(FONT):
        fig, (ax,) = _new_figure(height=5.5)
        for basis in styles:
            mine = [p for p in pts if p["basis"] == basis]
            for key, color in colors.items():
                xy = [(p["n"], p["relative_error"].get(key, np.nan)) for p in mine]
                xy = [(n, e) for n, e in xy if np.isfinite(e) and e > 0]
                if xy:
                    ax.loglog(*zip(*xy), color=color, ls=styles[basis], marker="o", ms=3.5,
                              label=f"{key.replace('_', ' ')}, {basis}")
        for lim in (1e-2, 1e-3):
            ax.axhline(lim, color="k", lw=0.8, ls=":")
        ax.set_xlabel("modes per cable n")
        _style(ax, "relative error")
        fig.suptitle(f"Errors vs exact (frequencies, stretch); tension range vs {study['tension_reference']}")
        return _save(fig, path)


def plot_elasticities(sens, path) -> Path:
    """Bar chart of d ln y / d ln theta: one panel per output, one bar per parameter."""
    E = sens.elasticities
    fig, axes = _new_figure(len(sens.outputs), height=1.2 + 1.6 * len(sens.outputs))
    pos = np.arange(len(sens.parameters))
    for ax, name, row in zip(axes, sens.outputs, E):
        ax.bar(pos, row, color=np.where(row >= 0, "tab:blue", "tab:red"))
        ax.axhline(0.0, color="k", lw=0.6)
        ax.set_title(f"{name} = {sens.values[sens.outputs.index(name)]:.5g}", fontsize=9)
        _style(ax, "d ln y / d ln p", legend=False)
    axes[-1].set_xticks(pos, sens.parameters, rotation=30, ha="right")
    fig.suptitle("Local sensitivities (elasticities), exact derivatives through CVODES")
    return _save(fig, path)
