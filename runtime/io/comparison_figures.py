"""Figures that set a result beside a reference result: tensions of both, and their pointwise difference.

Examples
--------
>>> import numpy as np, xarray as xr, tempfile
>>> t = np.linspace(0, 1, 11)
>>> a = xr.Dataset({"tension": (("time", "cable"), np.full((11, 2), 3.0e4))}, coords={"time": t, "cable": [1, 2]})
>>> b = a.copy(data={"tension": a.tension.values + 5.0})
>>> plot_tensions_against(a, b, Path(tempfile.mkdtemp()) / "t.png", "model", "reference").name
't.png'
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .figures import FONT, LINESTYLES, new_figure, require, save_figure, style_axes, titled


def plot_tensions_against(ds, ref, path, label: str, ref_label: str) -> Path:
    """Tensions of ``ds`` (thin lines) and ``ref`` (wide, pale) per cable in kN, and ``ds - ref`` in N below.

    Both results must share the time grid and the cables (the same scenario run by two models).
    """
    import matplotlib

    require(ds, "tension")
    require(ref, "tension")
    t = ds["time"].values
    if ds.tension.shape != ref.tension.shape or not np.allclose(t, ref["time"].values, rtol=0, atol=1e-9):
        raise ValueError(
            f"the two results do not share their time grid and cables: tension {ds.tension.shape} against "
            f"{ref.tension.shape}"
        )
    diff = ds.tension.values - ref.tension.values
    with matplotlib.rc_context(FONT):
        fig, (ax_t, ax_d) = new_figure(2, height=7.0)
        for k, c in enumerate(ds["cable"].values):
            color, ls = f"C{k}", LINESTYLES[k % len(LINESTYLES)]
            ax_t.plot(t, ds.tension.values[:, k] * 1e-3, color=color, lw=1.4, label=f"cable {int(c)}")
            ax_t.plot(t, ref.tension.values[:, k] * 1e-3, color=color, lw=2.4, alpha=0.45)
            # equal cables (symmetric rigs) lie on top of each other: dashes keep each one visible
            ax_d.plot(t, diff[:, k], color=color, lw=1.2, ls=ls, label=f"cable {int(c)}")
        style_axes(ax_t, "tension [kN]")
        style_axes(ax_d, "difference [N]")
        ax_t.set_title(f"thin: {label}; wide, pale: {ref_label}")
        ax_d.set_title(f"{label} minus converged: up to {np.abs(diff).max():.4g} N")
        ax_d.set_xlabel("time t [s]")
        fig.suptitle(titled("cable tensions against the converged model", ds))
        return save_figure(fig, path)
