#!/usr/bin/env python3
"""Start-ups of paper-swing's steady motion compared on three models: tension ranges, residual ringing, forces.

Motions (each over ``--t-end`` s, undamped, eta = 0):

- ``paper``: the paper's profile (constant-jerk start over 1 s, then 0.2 m at 0.1 Hz);
- ``zvd``: the same paper profile ZVD-shaped for the tilt and bounce frequencies of the modes
  (``cs.Simulation(sc).modes()``) of the model of ``--tune-on`` (default: the condensed one, which an
  optimiser would use), designed once and replayed on every model as a practitioner would; its ramp
  shortened so that the shaped start ends at T_s (``--t-s``, 2 s): ramp plus the shaper's duration;
- every scenario TOML given on the command line (an ``optimized.toml``, say), with t_end and eta = 0
  set on top;

and the steady swing's own tension band: 0.2 sin(2 pi 0.1 t) (1 - exp(-(t / 5)^2)), a start so slow
that it rings nothing, run for ``--steady-t-end`` s, its band taken after ``--steady-from`` s (where
the envelope is 1 to 1e-7) and over the whole run.

Models: paper-swing with ``reduction = condensed`` (enriched basis, n = 1), the full paper basis n = 10
and the full enriched basis n = 8 (``--models`` picks). For each run: tension range per cable (whole
run and after T_s), residual tilt and bounce amplitudes after T_s
(:func:`cableswing.analysis.residual_oscillation.residual_oscillation`), the peak force of each
actuator (the sum over its cables of ``actuator_force``), and the wall time of the simulation at the
scenario's tolerances (rtol 1e-6, atol 1e-9; ``--rtol``, ``--atol``). Prints a table; ``--json FILE`` writes
everything, atomically, with the command line, the date and the load average (benchmarks/README.md quotes
``--json benchmarks/motion_compare.json``).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import numpy as np
from bench_common import write_record

import cableswing as cs
from cableswing.analysis.residual_oscillation import residual_oscillation

MODELS = {
    # the static cable shape is exact in the enriched basis at any n (README: n = 2, 4 give the same error)
    "condensed": {"reduction": "condensed", "basis": "enriched", "n": 1},
    "paper10": {"reduction": "none", "basis": "paper", "n": 10},
    "enriched8": {"reduction": "none", "basis": "enriched", "n": 8},
}
STEADY_EXPR = "0.2*sin(2*pi*0.1*t)*(1-exp(-(t/5)**2))"
TUNED_LABELS = ("tilt about x", "bounce")


def model_modes(base: cs.Scenario, model_changes: dict) -> dict:
    """label -> frequency (Hz) of the tuned modes of paper-swing on one model."""
    modes = cs.Simulation(base.replace(**model_changes)).modes()
    return {label: modes.lowest(label) for label in TUNED_LABELS}


def zvd_start(base: cs.Scenario, t_s: float, tuned_to: dict) -> tuple[cs.Scenario, dict]:
    """paper-swing with actuator A's paper profile ZVD-shaped to the modes ``tuned_to``, ending at t_s."""
    freqs = list(tuned_to.values())
    duration = sum(1.0 / f for f in freqs)  # a ZVD shaper lasts one period of its mode
    ramp = t_s - duration
    if ramp <= 0:
        raise SystemExit(f"--t-s {t_s}: shorter than the ZVD shaper itself ({duration:.3f} s)")
    paper = base.actuators["A"]
    shaped = cs.profiles.Shaped(
        base=cs.profiles.Paper(amplitude=paper["amplitude"], frequency=paper["frequency"], t_start=ramp),
        frequencies=tuple(freqs),
        shaper="zvd",
    )
    info = shaped.describe() | {"tuned_to": tuned_to, "startup_s": ramp + duration}
    return base.with_actuator("A", shaped).replace(name="zvd"), info


def run_one(sc: cs.Scenario, model_changes: dict, t_s: float, t_end: float) -> dict:
    sc = sc.replace(t_end=t_end, eta=0.0, **model_changes)  # model_changes: the model's and the tolerances
    sim = cs.Simulation(sc)
    start = time.perf_counter()
    res = sim.run()
    wall = time.perf_counter() - start
    ds = res.ds
    after = ds.time.values >= t_s
    tension = ds.tension.values
    force = {
        name: float(np.abs(ds.actuator_force.sel(cable=list(cfg["cables"])).values.sum(axis=1)).max())
        for name, cfg in sim.scenario.actuators.items()
    }
    residual = residual_oscillation(res, t_s, model=sim.model)["modes"]
    return {
        "model": ds.attrs["model"],
        "reduction": sc.model.reduction,
        "wall_s": wall,
        "n_steps": int(ds.attrs["n_steps"]),
        "tension_min_N": tension.min(0).tolist(),
        "tension_max_N": tension.max(0).tolist(),
        "tension_min_after_ts_N": tension[after].min(0).tolist(),
        "tension_max_after_ts_N": tension[after].max(0).tolist(),
        "residual_tilt_deg": residual["tilt about x"]["amplitude_deg"],
        "residual_bounce_m": residual["bounce"]["amplitude"],
        "residual": residual,
        "peak_actuator_force_N": force,
        "peak_roll_deg": res.summary()["peak_roll_deg"],
        "warnings": res.warnings(),
    }


def steady_band(base: cs.Scenario, model_changes: dict, t_end: float, t_from: float) -> dict:
    sc = base.replace(t_end=t_end, eta=0.0, **model_changes)
    sc = sc.replace(**{"actuators.A": {"cables": [1, 2], "kind": "expression", "expr": STEADY_EXPR}})
    start = time.perf_counter()
    res = cs.Simulation(sc).run()
    wall = time.perf_counter() - start
    ds = res.ds
    tension, late = ds.tension.values, ds.time.values >= t_from
    return {
        "model": ds.attrs["model"],
        "reduction": sc.model.reduction,
        "wall_s": wall,
        "t_end": t_end,
        "band_from_s": t_from,
        "tension_min_N": tension[late].min(0).tolist(),
        "tension_max_N": tension[late].max(0).tolist(),
        "tension_min_whole_run_N": tension.min(0).tolist(),
        "tension_max_whole_run_N": tension.max(0).tolist(),
        "roll_amplitude_deg": float(np.degrees(np.ptp(ds.alpha.values[late])) / 2),
    }


def kn(values) -> str:
    return " ".join(f"{v / 1e3:5.1f}" for v in values)


def print_table(runs: dict, steady: dict, t_s: float) -> None:
    print(f"\nStart-ups over the runs; residuals after T_s = {t_s:g} s; tensions in kN, cables 1..4")
    head = f"{'motion':<12} {'model':<10} {'T range whole run (min..max per cable)':<52} "
    print(head + f"{'T range after T_s':<52} {'tilt [deg]':>10} {'bounce [mm]':>11} {'F_A [kN]':>9} {'wall [s]':>8}")
    for (motion, model), r in runs.items():
        whole = f"{kn(r['tension_min_N'])} .. {kn(r['tension_max_N'])}"
        late = f"{kn(r['tension_min_after_ts_N'])} .. {kn(r['tension_max_after_ts_N'])}"
        force = r["peak_actuator_force_N"].get("A", float("nan")) / 1e3
        print(
            f"{motion:<12} {model:<10} {whole:<52} {late:<52} {r['residual_tilt_deg']:10.2e} "
            f"{1e3 * r['residual_bounce_m']:11.2e} {force:9.2f} {r['wall_s']:8.1f}"
        )
    for model, s in steady.items():
        print(
            f"steady band, {model}: {kn(s['tension_min_N'])} .. {kn(s['tension_max_N'])} kN for t >= "
            f"{s['band_from_s']:g} s (whole run {kn(s['tension_min_whole_run_N'])} .. "
            f"{kn(s['tension_max_whole_run_N'])}); roll amplitude {s['roll_amplitude_deg']:.2f} deg; "
            f"wall {s['wall_s']:.1f} s"
        )


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenarios", nargs="*", type=Path, help="more start-ups: scenario TOML files (optimized.toml)")
    ap.add_argument("--models", default=",".join(MODELS), help=f"comma list of {', '.join(MODELS)}")
    ap.add_argument("--motions", default="paper,zvd", help="built-in start-ups to run: paper, zvd (or none)")
    ap.add_argument("--tune-on", default="condensed", help="the model whose modes the ZVD shaper is tuned to")
    ap.add_argument("--t-s", type=float, default=2.0, help="start-up time T_s [s]: residuals after it")
    ap.add_argument("--t-end", type=float, default=20.0)
    ap.add_argument("--steady-t-end", type=float, default=40.0, help="0: do not measure the steady band")
    ap.add_argument("--steady-from", type=float, default=20.0)
    ap.add_argument("--rtol", type=float, default=1e-6, help="integrator tolerances (the scenario's by default)")
    ap.add_argument("--atol", type=float, default=1e-9)
    ap.add_argument("--json", type=Path, help="write every number here")
    args = ap.parse_args(argv)
    load_start = os.getloadavg()
    models = [m for m in args.models.split(",") if m]
    unknown = [m for m in models if m not in MODELS]
    if unknown or args.tune_on not in MODELS:
        ap.error(f"--models {unknown} / --tune-on {args.tune_on!r}: allowed {', '.join(MODELS)}")
    base = cs.load_case("paper-swing").replace(rtol=args.rtol, atol=args.atol)
    modes = {model: model_modes(base, MODELS[model]) for model in dict.fromkeys([args.tune_on, *models])}
    print("mode frequencies [Hz] per model:", json.dumps(modes))
    motions, info = {}, {}
    wanted = [m for m in args.motions.split(",") if m and m != "none"]
    if "paper" in wanted:
        motions["paper"] = base
    if "zvd" in wanted:
        motions["zvd"], info["zvd"] = zvd_start(base, args.t_s, modes[args.tune_on])
        print("ZVD start:", json.dumps(info["zvd"], indent=1))
    for path in args.scenarios:
        motions[path.stem] = cs.load_scenario(path).replace(rtol=args.rtol, atol=args.atol)
    for model in models:  # load and compile every model first, so no wall time below includes that
        cs.Simulation(base.replace(t_end=0.05, **MODELS[model])).run()
    runs, steady = {}, {}
    for motion, sc in motions.items():
        for model in models:
            runs[motion, model] = run_one(sc, MODELS[model], args.t_s, args.t_end)
            print(f"{motion} on {model}: done in {runs[motion, model]['wall_s']:.1f} s", flush=True)
    if args.steady_t_end > 0:
        for model in models:
            steady[model] = steady_band(base, MODELS[model], args.steady_t_end, args.steady_from)
    print_table(runs, steady, args.t_s)
    if args.json:
        out = {
            "t_s": args.t_s,
            "t_end": args.t_end,
            "steady_expression": STEADY_EXPR,
            "shapers": info,
            "mode_frequencies_hz": modes,
            "runs": {f"{motion}/{model}": r for (motion, model), r in runs.items()},
            "steady_band": steady,
            "rtol": args.rtol,
            "atol": args.atol,
            "note": "wall times on a shared machine; undamped (eta = 0)",
        }
        write_record(args.json, out, load_start)
        print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
