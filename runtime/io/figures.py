"""What every figure of cableswing shares: size, fonts, line styles, a headless canvas, atomic saving.

The figures themselves are in :mod:`cableswing.io.result_figures` (a
simulation's tensions, pose, displacement, phase portrait) and
:mod:`cableswing.io.analysis_figures` (modes, studies, sensitivities).
"""

from __future__ import annotations

from pathlib import Path

from .atomic import atomic_path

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


def titled(figure: str, ds) -> str:
    name = case_name(ds)
    return f"{figure} - {name}" if name else figure


def require(ds, *names: str) -> None:
    missing = [n for n in names if n not in ds.variables]
    if missing:
        raise KeyError(
            f"result Dataset lacks {', '.join(missing)} needed for this figure; "
            f"it has {', '.join(sorted(map(str, ds.data_vars)))}"
        )


def new_figure(nrows: int = 1, height: float = FIGSIZE[1]):
    # Figure + Agg canvas: headless and leaves matplotlib's global backend alone
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(FIGSIZE[0], height), layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(nrows, 1, sharex=True, squeeze=False)[:, 0]
    return fig, axes


def save_figure(fig, path) -> Path:
    """Write ``fig`` to ``path`` as PNG, atomically."""
    path = Path(path)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", dpi=DPI)
    return path


def style_axes(ax, ylabel: str, legend: bool = True) -> None:
    ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.3)
    if legend:
        # outside the axes, so it never hides a curve
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)


def grid_figure(nrows: int, ncols: int, height: float, width: float = FIGSIZE[0]):
    """A Figure with an Agg canvas and an (nrows, ncols) array of axes."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(fig)
    return fig, fig.subplots(nrows, ncols, squeeze=False)
