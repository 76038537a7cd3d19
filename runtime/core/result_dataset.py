"""A trajectory as a labelled xarray Dataset, with everything derived from it, and its energy balance.

Coordinates ``time`` [s], ``cable`` (1..m) and ``mode`` (basis labels);
variables listed in :data:`UNITS`. Everything derived from the trajectory
(end displacements, actuator forces, energies, constraint residuals) is
evaluated once over the whole grid with the generated functions mapped over
time, not point by point in Python.
"""

from __future__ import annotations

import json

import casadi as ca
import numpy as np
import xarray as xr

from .integration_loop import Trajectory
from .model import Model

UNITS = {
    "tension": "N",
    "l": "m",
    "v": "m/s",
    "x": "m",
    "y": "m",
    "z": "m",
    "alpha": "rad",
    "beta": "rad",
    "gamma": "rad",
    "q": "m",
    "qd": "m/s",
    "u_end": "m",
    "actuator_force": "N",
    "energy": "J",
    "kinetic_energy": "J",
    "potential_energy": "J",
    "actuator_power": "W",
    "dissipated_power": "W",
    "actuator_work": "J",
    "dissipated_work": "J",
    "constraint_residual": "m",
    "slack": "1",
}
DESCRIPTIONS = {
    "tension": "cable tension at the platform joint (Lagrange multiplier)",
    "l": "actuator position (pays cable out when positive)",
    "v": "actuator rate",
    "q": "modal coordinates",
    "qd": "modal rates",
    "u_end": "axial displacement of the cable's platform end",
    "actuator_force": "force the actuator applies along +l",
    "energy": "total mechanical energy E = T + V",
    "actuator_power": "sum_i F_i v_i",
    "dissipated_power": "2 D (Kelvin-Voigt)",
    "actuator_work": "int_0^t sum_i F_i v_i dt",
    "dissipated_work": "int_0^t 2 D dt",
    "constraint_residual": "g: geometric matching condition residual",
    "slack": "1: the cable was slack somewhere in the output interval ending here (tension < 0, taut model invalid)",
}


def _derived_function(model: Model, actuation: ca.Function) -> ca.Function:
    t, p = ca.SX.sym("t"), ca.SX.sym("p", len(model.p_names))
    q, qd, qdd = (ca.SX.sym(k, model.n_q) for k in ("q", "qd", "qdd"))
    lam = ca.SX.sym("lam", model.m)
    l, v, a = actuation(t)
    args = (q, qd, l, v, a, p)
    u_end = model["cable_end_displacement"](*args)
    force = model["actuator_force"](*args, qdd, lam)
    T, V, E = model["energy"](*args)
    D = model["dissipation"](*args)
    g = model["constraint"](*args)
    outs = [l, v, u_end, force, T, V, E, ca.dot(force, v), 2 * D, g]
    return ca.Function("derived", [t, q, qd, qdd, lam, p], outs)


def build_dataset(model: Model, p, actuation: ca.Function, tr: Trajectory, attrs: dict) -> xr.Dataset:
    K, m, nb = len(tr.time), model.m, model.n_b
    f = _derived_function(model, actuation).map(K)
    P = np.repeat(np.asarray(p, float)[:, None], K, axis=1)
    l, v, u_end, force, T, V, E, power, diss, g = (
        np.asarray(r).T for r in f(tr.time, tr.q.T, tr.qd.T, tr.qdd.T, tr.tension.T, P)
    )
    modal = lambda x: x[:, : m * nb].reshape(K, m, nb)  # noqa: E731
    tc, ct = ("time", "cable"), ("time", "cable", "mode")
    data = {
        "tension": (tc, tr.tension),
        "l": (tc, l),
        "v": (tc, v),
        "u_end": (tc, u_end),
        "actuator_force": (tc, force),
        "constraint_residual": (tc, g),
        "q": (ct, modal(tr.q)),
        "qd": (ct, modal(tr.qd)),
        "energy": ("time", E.ravel()),
        "kinetic_energy": ("time", T.ravel()),
        "potential_energy": ("time", V.ravel()),
        "actuator_power": ("time", power.ravel()),
        "dissipated_power": ("time", diss.ravel()),
        "actuator_work": ("time", tr.work[:, 0]),
        "dissipated_work": ("time", tr.work[:, 1]),
    }
    for name in model.pose_names:
        data[name] = ("time", tr.q[:, model.q_names.index(name)])
    stats = dict(tr.stats)
    slack = stats.pop("slack", None)
    data["slack"] = (tc, (slack["mask"] if slack else np.zeros((K, m), bool)).astype(np.int8))
    ds = xr.Dataset(
        data, coords={"time": tr.time, "cable": np.arange(1, m + 1), "mode": list(model.manifest["basis_functions"])}
    )
    for name, var in ds.data_vars.items():
        var.attrs["units"] = UNITS[name]
        if name in DESCRIPTIONS:
            var.attrs["long_name"] = DESCRIPTIONS[name]
    ds["time"].attrs["units"] = "s"
    ds.attrs.update({k: (json.dumps(v) if isinstance(v, (dict, list)) else v) for k, v in attrs.items()})
    ds.attrs.update(
        {
            "solve_wall_s": tr.wall_s,
            "n_steps": tr.n_steps,
            "method": tr.method,
            "model": model.name,
            "solver_stats": json.dumps(stats),
            "slack": json.dumps({k: v for k, v in slack.items() if k != "mask"} if slack else {}),
        }
    )
    return ds


def energy_balance(ds: xr.Dataset) -> dict:
    """E(t) - E(0) - W(t) + W_d(t), with W = int sum_i F_i v_i dt and W_d = int 2 D dt (both integrated by the
    solver along with the states), relative to the largest of the work and the kinetic and potential energy
    variations: a scale that vanishes only if nothing moves (the work alone is 0 when the actuators hold, and a
    jump of the platform would then go unseen)."""
    err = ds.energy.values - ds.energy.values[0] - ds.actuator_work.values + ds.dissipated_work.values
    variation = {k: float(np.ptp(ds[k].values)) for k in ("kinetic_energy", "potential_energy")}
    scale = max(float(np.abs(ds.actuator_work.values).max()), *variation.values())
    return {
        "max_error_J": float(np.abs(err).max()),
        "max_work_J": float(np.abs(ds.actuator_work.values).max()),
        "scale_J": scale,
        "relative": float(np.abs(err).max() / scale) if scale > 0 else 0.0,
    }
