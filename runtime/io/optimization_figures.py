"""Figures of a designed motion beside a reference one: tensions, platform pose, actuator forces.

Each function takes two result Datasets (the optimum and the reference, e.g.
the paper's profile) with their labels, writes one PNG atomically and
returns its path.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .figures import FONT, new_figure, require, save_figure, style_axes


def _versus(runs: dict, path, var: str, scale: float, ylabel: str, title: str) -> Path:
    """One panel per cable: ``var`` of every run in ``runs`` (label -> Dataset) against time."""
    import matplotlib

    first = next(iter(runs.values()))
    for ds in runs.values():
        require(ds, var)
    cables = first["cable"].values
    with matplotlib.rc_context(FONT):
        fig, axes = new_figure(len(cables), height=2.0 * len(cables) + 1.0)
        for ax, c in zip(axes, cables):
            for k, (label, ds) in enumerate(runs.items()):
                ax.plot(ds["time"].values, ds[var].sel(cable=c).values * scale, label=label, lw=1.2 if k else 1.6)
            style_axes(ax, f"cable {int(c)}", legend=c == cables[0])
        axes[0].set_title(ylabel)
        axes[-1].set_xlabel("time t [s]")
        fig.suptitle(title)
        return save_figure(fig, path)


def plot_tensions_versus(runs: dict, path) -> Path:
    """Cable tensions (kN) of each run."""
    return _versus(runs, path, "tension", 1e-3, "tension [kN]", "cable tensions: optimum and reference")


def plot_forces_versus(runs: dict, path) -> Path:
    """Actuator force on each cable (kN) of each run."""
    return _versus(runs, path, "actuator_force", 1e-3, "actuator force [kN]", "actuator forces: optimum and reference")


def plot_pose_versus(runs: dict, path) -> Path:
    """Roll alpha (deg) and heave z (mm) of each run."""
    import matplotlib

    with matplotlib.rc_context(FONT):
        fig, (ax_r, ax_z) = new_figure(2, height=6.0)
        for k, (label, ds) in enumerate(runs.items()):
            require(ds, "alpha", "z")
            t = ds["time"].values
            ax_r.plot(t, np.degrees(ds["alpha"].values), label=label, lw=1.2 if k else 1.6)
            ax_z.plot(t, ds["z"].values * 1e3, label=label, lw=1.2 if k else 1.6)
        style_axes(ax_r, "roll alpha [deg]")
        style_axes(ax_z, "heave z [mm]", legend=False)
        ax_z.set_xlabel("time t [s]")
        fig.suptitle("platform pose: optimum and reference")
        return save_figure(fig, path)


#: file name -> plotting function of (runs, path)
FIGURES = {
    "tensions_vs_reference.png": plot_tensions_versus,
    "pose_vs_reference.png": plot_pose_versus,
    "actuator_force_vs_reference.png": plot_forces_versus,
}


def plot_versus_all(runs: dict, folder) -> list[Path]:
    """Every figure of :data:`FIGURES` into ``folder``."""
    return [fn(runs, Path(folder) / name) for name, fn in FIGURES.items()]
