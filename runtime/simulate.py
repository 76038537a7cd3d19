"""The main job: a scenario in, a result Dataset (and files and plots) out.

Examples
--------
>>> from cableswing.runtime.scenario import load_case, apply_overrides
>>> sc = apply_overrides(load_case("paper-swing"), ["n=2", "t_end=0.5", "eta=1e-4"])
>>> ds = simulate(sc)
>>> ds.tension.dims, round(float(ds.tension[0, 0]))
(('time', 'cable'), 30000)
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import xarray as xr

from .model import Model, load_model
from .results import build_dataset, energy_balance, write_netcdf
from .scenario import Scenario
from .solve import SolverOptions, initial_velocities, integrate
from .statics import static_equilibrium


def solver_options(sc: Scenario) -> SolverOptions:
    s = sc.solver
    return SolverOptions(method=s["method"], rtol=s["rtol"], atol=s["atol"], dt=s["dt"],
                         max_steps=s["max_steps"], max_step=s["max_step"], on_slack=s["on_slack"],
                         scheme=s["scheme"], compiled=s["compiled"])


def check_sheaves_stay_on_cable(sc: Scenario, l: np.ndarray) -> None:
    """Every sheave must touch cable material (0 < s - l < L) over the whole motion."""
    L = sc.per_cable("L")
    for i, s in enumerate(sc.sheave_positions()):
        lo, hi = float(np.min(l[:, i])), float(np.max(l[:, i]))
        if min(s) - hi <= 0 or max(s) - lo >= L[i]:
            raise ValueError(f"cable {i + 1}: the actuator moves it by l in [{lo:.4g}, {hi:.4g}] m, which "
                             f"pulls its end past a sheave (sheave_s = {s} m, L = {L[i]} m); reduce the "
                             "amplitude or move the sheaves")


def initial_state(model: Model, p, act, start: str):
    l0, v0, _ = (np.asarray(x).ravel() for x in act(0.0))
    st = static_equilibrium(model, p, l0)
    qd0 = initial_velocities(model, p, st.q, l0, v0, start)
    return st, qd0


def _progress_bar(t_end: float, enabled: bool):
    from tqdm import tqdm
    return tqdm(total=t_end, unit="s sim", disable=not enabled, leave=False, mininterval=0.5,
                bar_format="{l_bar}{bar}| {n:.1f}/{total:.1f} s simulated [{elapsed}<{remaining}]")


def simulate(sc: Scenario, model: Model | None = None, progress: bool = False) -> xr.Dataset:
    """Run a scenario: static equilibrium at t = 0, then integrate; returns the result Dataset."""
    model = model or load_model(**sc.model_spec())
    p = sc.parameter_values(model.p_names)
    actuation = sc.actuation()
    act = actuation.function()
    grid = np.arange(0.0, sc.t_end + 0.5 * sc.solver["dt"], sc.solver["dt"])
    check_sheaves_stay_on_cable(sc, np.asarray(act.map(len(grid))(grid)[0]).T)
    st, qd0 = initial_state(model, p, act, sc.solver["start"])
    opts = solver_options(sc)
    if progress:
        print(f"{sc.name}: {model.name}, {opts.method.upper()} ({'CVODES' if opts.method == 'ode' else 'IDAS'}), "
              f"t_end = {sc.t_end:g} s, rtol = {opts.rtol:g}", flush=True)
    with _progress_bar(sc.t_end, progress) as bar:
        tr = integrate(model, p, act, actuation.breakpoints(sc.t_end), sc.t_end, st.q, qd0, opts, bar)
    attrs = {"scenario": sc.to_dict(), "start": f"static equilibrium at l(0), {sc.solver['start']} velocities",
             "static_tension_N": st.tension.tolist(), "actuation": actuation.describe(),
             "title": f"cableswing result: {sc.name}", "case": sc.name}
    ds = build_dataset(model, p, act, tr, attrs)
    ds.attrs["energy_balance"] = json.dumps(energy_balance(ds))
    return ds


def summary(ds: xr.Dataset) -> dict:
    """Static and extreme tensions per cable, peak angles, cost: what the closing lines print."""
    t = ds.tension.values
    return {"model": ds.attrs["model"], "method": ds.attrs["method"],
            "static_tension_N": json.loads(ds.attrs["static_tension_N"]),
            "tension_min_N": t.min(0).tolist(), "tension_max_N": t.max(0).tolist(),
            "peak_roll_deg": float(np.degrees(np.abs(ds.alpha.values).max())),
            "peak_pitch_deg": float(np.degrees(np.abs(ds.beta.values).max())),
            "solve_wall_s": float(ds.attrs["solve_wall_s"]), "n_steps": int(ds.attrs["n_steps"]),
            "energy_balance": json.loads(ds.attrs["energy_balance"])}


def run_and_write(sc: Scenario, out: Path, plots: bool = True, progress: bool = True) -> tuple[xr.Dataset, list[Path]]:
    ds = simulate(sc, progress=progress)
    out = Path(out)
    files = [write_netcdf(ds, out / "result.nc")]
    if plots:
        from .plots import plot_all
        files += plot_all(ds, out)
    return ds, files
