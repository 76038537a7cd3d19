"""Figures from a synthetic result Dataset: files written, atomically, with the right content."""

import os
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from cableswing.io import figures
from cableswing.io import result_figures as plots

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def synthetic(m=4, modes=("U1", "U2", "U3"), n_t=401, t_end=20.0):
    """A result shaped like the solver's, with paper-like magnitudes."""
    t = np.linspace(0.0, t_end, n_t)
    w = 2 * np.pi * 0.1
    cable = np.arange(1, m + 1)
    sign = np.where(cable <= 2, 1.0, -1.0)
    tension = 3.0e4 + 2.0e3 * sign[None, :] * np.sin(w * t)[:, None]
    u_end = tension / (1.2e11 * 2.01e-4 / 7.19)
    k = np.arange(1, len(modes) + 1)
    q = (1e-3 / k)[None, None, :] * np.sin(np.pi * t)[:, None, None] * np.ones((1, m, 1))
    qd = (1e-3 / k)[None, None, :] * np.pi * np.cos(np.pi * t)[:, None, None] * np.ones((1, m, 1))
    data = {
        "tension": (("time", "cable"), tension),
        "l": (("time", "cable"), 0.2 * np.sin(w * t)[:, None] * (cable <= 2)[None, :]),
        "u_end": (("time", "cable"), u_end),
        "actuator_force": (("time", "cable"), -tension - 53.0),
        "q": (("time", "cable", "mode"), q),
        "qd": (("time", "cable", "mode"), qd),
        "x": ("time", np.zeros_like(t)),
        "y": ("time", np.zeros_like(t)),
        "z": ("time", -0.1 * np.sin(w * t)),
        "alpha": ("time", 0.02 * np.sin(w * t)),
        "beta": ("time", -0.02 * np.sin(w * t)),
        "gamma": ("time", np.zeros_like(t)),
        "energy": ("time", np.full_like(t, 1.0e5)),
    }
    return xr.Dataset(data, coords={"time": t, "cable": cable, "mode": list(modes)}, attrs={"case": "synthetic-swing"})


def png_size(path):
    data = Path(path).read_bytes()
    assert data[:8] == PNG_MAGIC
    return int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")


def test_plot_all_writes_four_pngs(tmp_path):
    paths = plots.plot_all(synthetic(), tmp_path / "figs")
    assert [p.name for p in paths] == ["tensions.png", "pose.png", "displacement.png", "phase_q11.png"]
    for p in paths:
        w, h = png_size(p)
        assert w > 600 and h > 400  # dpi 130 on an 8-inch-wide figure
    # nothing half-written or temporary left behind
    assert sorted(os.listdir(tmp_path / "figs")) == sorted(p.name for p in paths)


def test_each_function_returns_its_path(tmp_path):
    ds = synthetic()
    for fn, name in (
        (plots.plot_tensions, "a.png"),
        (plots.plot_pose, "b.png"),
        (plots.plot_displacement, "c.png"),
        (plots.plot_phase, "d.png"),
    ):
        out = fn(ds, tmp_path / name)
        assert out == tmp_path / name and out.stat().st_size > 10_000


def test_overwrite_replaces_file(tmp_path):
    path = tmp_path / "t.png"
    path.write_bytes(b"old")
    plots.plot_tensions(synthetic(), path)
    assert path.read_bytes()[:8] == PNG_MAGIC


def test_failed_render_leaves_no_temp_file(tmp_path, monkeypatch):
    def boom(*args, **kwargs):
        raise RuntimeError("disk full")

    from matplotlib.figure import Figure

    monkeypatch.setattr(Figure, "savefig", boom)
    with pytest.raises(RuntimeError):
        plots.plot_tensions(synthetic(), tmp_path / "t.png")
    assert os.listdir(tmp_path) == []


def test_missing_variable_is_named(tmp_path):
    ds = synthetic().drop_vars("u_end")
    with pytest.raises(KeyError, match="u_end"):
        plots.plot_displacement(ds, tmp_path / "d.png")


def test_phase_mode_choice(tmp_path):
    ds = synthetic(modes=("U0", "U1", "U2"))
    assert plots._mode_label(ds, None) == "U1"  # the paper's q_11 is the first sine mode
    assert plots._mode_label(synthetic(modes=("U2", "U3")), None) == "U2"
    with pytest.raises(KeyError, match="U9"):
        plots.plot_phase(ds, tmp_path / "p.png", mode="U9")
    plots.plot_phase(ds, tmp_path / "p.png", cable=3, mode="U2")


def test_case_name_from_attrs():
    assert figures.case_name(synthetic()) == "synthetic-swing"
    assert figures.case_name(xr.Dataset()) == ""


def test_no_global_backend_change():
    import matplotlib

    before = matplotlib.get_backend()
    figures.new_figure()
    assert matplotlib.get_backend() == before
