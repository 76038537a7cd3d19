"""Figures of the analyses: mode shapes, amplitude and convergence sweeps, local and global sensitivities.

Each takes the analysis's own result object or its plain-data summary and a PNG path.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .figures import FONT, LINESTYLES, grid_figure, new_figure, save_figure, style_axes


def plot_modes(res, path, count: int = 6) -> Path:
    """The lowest mode shapes: u_i(xi) along every cable (left) and the platform's motion (right).

    Parameters
    ----------
    res : cableswing.core.modes.ModalResult (or anything with its attributes and methods)
    path : path-like
        PNG to write.
    count : int
        Number of modes, lowest first.
    """
    import matplotlib

    model, xi = res.model, np.linspace(0.0, 1.0, 101)
    count = min(count, len(res.frequencies_hz))
    r = res.joint_radius
    with matplotlib.rc_context(FONT):
        fig, axes = grid_figure(count, 2, height=1.9 * count + 0.8, width=9.0)
        for k in range(count):
            u = res.cable_profiles(k, xi)
            ax_u, ax_p = axes[k]
            for i in range(model.m):
                ax_u.plot(xi, u[:, i], lw=1.5, ls=LINESTYLES[i % len(LINESTYLES)], label=f"cable {i + 1}")
            ax_u.set_ylabel("u [-]")
            ax_u.set_ylim(-1.1, 1.1)  # shapes are normalised; round-off in the pendulum modes stays flat
            ax_u.set_title(f"mode {k + 1}: {res.frequencies_hz[k]:.4g} Hz, {res.labels[k]}", loc="left")
            ax_u.grid(True, alpha=0.3)
            pose = res.pose(k)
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
        return save_figure(fig, path)


def plot_amplitude_study(rows, path, limit: float = 0.01) -> Path:
    """Linear against exact constraints vs actuator amplitude: relative differences, log scale, 1 % line."""
    import matplotlib

    ok = [r for r in rows if "relative_difference" in r]
    amp = np.array([r["amplitude_m"] for r in ok])
    with matplotlib.rc_context(FONT):
        fig, (ax,) = new_figure()
        for k, key in enumerate(ok[0]["relative_difference"] if ok else ()):
            ax.semilogy(
                amp,
                [r["relative_difference"][key] for r in ok],
                marker="o",
                lw=1.5,
                ls=LINESTYLES[k % len(LINESTYLES)],
                label=key.replace("_", " "),
            )
        ax.axhline(limit, color="k", lw=1.0, ls=":", label=f"{limit:.0%}")
        for r in rows:
            if r["errors"]:
                ax.axvline(r["amplitude_m"], color="tab:red", lw=0.8, alpha=0.5)
        ax.set_xlabel("actuator amplitude [m] (red lines: runs that failed)")
        style_axes(ax, "|linear - exact| / |exact|")
        fig.suptitle("Linear vs exact constraints (cable 1 tension, roll)")
        return save_figure(fig, path)


def plot_convergence_histories(study, path) -> Path:
    """u_end and tension of cable 1 vs time, one line per n, one column per basis."""
    import matplotlib

    runs = {k: r for k, r in study["runs"].items() if r.ds is not None}
    bases = sorted({b for b, _ in runs}, key=["paper", "enriched"].index)
    with matplotlib.rc_context(FONT):
        fig, axes = grid_figure(2, len(bases), height=6.5, width=6.0 * len(bases))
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
        return save_figure(fig, path)


def plot_convergence_errors(study, path) -> Path:
    """Relative errors vs n, both bases on one log plot: frequencies and stretch vs exact, range vs reference."""
    import matplotlib

    colors = {
        "tilt about x": "tab:blue",
        "bounce": "tab:orange",
        "cable": "tab:green",
        "static_stretch": "tab:purple",
        "tension_range": "tab:gray",
    }
    styles = {"paper": "-", "enriched": "--"}
    pts = study["points"]
    with matplotlib.rc_context(FONT):
        fig, (ax,) = new_figure(height=5.5)
        for basis in styles:
            mine = [p for p in pts if p["basis"] == basis]
            for key, color in colors.items():
                xy = [(p["n"], p["relative_error"].get(key, np.nan)) for p in mine]
                xy = [(n, e) for n, e in xy if np.isfinite(e) and e > 0]
                if xy:
                    ax.loglog(
                        *zip(*xy),
                        color=color,
                        ls=styles[basis],
                        marker="o",
                        ms=3.5,
                        label=f"{key.replace('_', ' ')}, {basis}",
                    )
        for lim in (1e-2, 1e-3):
            ax.axhline(lim, color="k", lw=0.8, ls=":")
        ax.set_xlabel("modes per cable n")
        style_axes(ax, "relative error")
        fig.suptitle(f"Errors vs exact (frequencies, stretch); tension range vs {study['tension_reference']}")
        return save_figure(fig, path)


def plot_elasticities(sens, path) -> Path:
    """Bar chart of d ln y / d ln theta: one panel per output, one bar per parameter."""
    E = sens.elasticities
    fig, axes = new_figure(len(sens.outputs), height=1.2 + 1.6 * len(sens.outputs))
    pos = np.arange(len(sens.parameters))
    for ax, name, row in zip(axes, sens.outputs, E):
        ax.bar(pos, row, color=np.where(row >= 0, "tab:blue", "tab:red"))
        ax.axhline(0.0, color="k", lw=0.6)
        ax.set_title(f"{name} = {sens.values[sens.outputs.index(name)]:.5g}", fontsize=9)
        style_axes(ax, "d ln y / d ln p", legend=False)
    axes[-1].set_xticks(pos, sens.parameters, rotation=30, ha="right")
    fig.suptitle("Local sensitivities (elasticities), exact derivatives through CVODES")
    return save_figure(fig, path)


def plot_study_indices(ds, path, runs: int, failed: int) -> Path:
    """Bar chart per output: S1 and ST with their confidence intervals, or Morris mu* and sigma."""
    import matplotlib

    sobol = ds.attrs["method"] == "sobol"
    names, label = (("S1", "ST"), "Sobol' index") if sobol else (("mu_star", "sigma"), "Morris mu*, sigma")
    x, w = np.arange(ds.sizes["parameter"]), 0.38
    with matplotlib.rc_context(FONT):
        fig, axes = new_figure(ds.sizes["output"], height=1.0 + 2.4 * ds.sizes["output"])
        for ax, out in zip(axes, ds.output.values):
            for k, name in enumerate(names):
                err = ds[f"{name}_conf"].sel(output=out).values if f"{name}_conf" in ds else None
                ax.bar(
                    x + (k - 0.5) * w,
                    ds[name].sel(output=out).values,
                    w,
                    yerr=err,
                    capsize=3,
                    label=name.replace("_star", "*"),
                )
            unit = str(ds.unit.sel(output=out).values)
            ax.set_title(f"{out}" + (f" [{unit}]" if unit and not sobol else ""))
            ax.set_ylabel(label)
            ax.grid(True, axis="y", alpha=0.3)
            ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
        axes[-1].set_xticks(x, list(ds.parameter.values), rotation=30, ha="right")
        title = "Sobol'" if sobol else "Morris"
        fig.suptitle(f"{title} study: {runs} runs, {failed} failed")
        return save_figure(fig, path)
