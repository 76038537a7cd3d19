"""The four shipped paper-swing goals, optimised and their optima replayed on two full models (issue 22's note).

    .venv/bin/python benchmarks/goal_replays.py [--goals paper-swing-start,...] [--out-dir results/goal-replays]
                                                [--reuse] [--dt S] [--json benchmarks/goal_replays.json]

For each goal this runs what ``cableswing optimize --case paper-swing --goal GOAL --no-plots --out DIR`` runs
(``cs.Optimization(...).check()``, ``.run()``, ``.write()`` into a results folder, through the Python API)
and records its wall time, IPOPT's status and iterations, the refinements and the worst margin of the dense
replay that ``optimize.json`` records (the inner model by CVODES, ``dense_replay.worst_margin``). It then
replays the saved ``optimized.toml`` with ``cs.Simulation`` on two full models (reduction none):

- paper basis, n = 10 (paper-swing's own model; its tilt is about 1 % stiffer than the inner model's),
- enriched basis, n = 8,

with the damping the scenario has (paper-swing: eta = 0, undamped), and computes per replay:

- the tension extremes per cable (kN) over the whole replay;
- the residual tilt (roll alpha, deg) and bounce (heave z, mm) after the manoeuvre, by the harmonic fit of
  ``optimum_residual.residual`` at the swing's 0.1 Hz: after t_s for the start goals, after the stop
  (t_pre + t_s) for the stop goal;
- the margin against the goal's ``[limits] tension`` (N, positive = inside), per cable and bound, over the
  window where the optimiser applies the band (the start-up [0, t_s]; for the stop, the stop
  [t_pre, t_pre + t_s]: the transcription constrains the tensions at its nodes over the manoeuvre only,
  runtime/analysis/motion_ocp.py and dense_replay.py) and over the whole replay;
- for the stop goal also the roll in the last 2 s (issue 22: at most 0.01 deg on enriched n = 8 undamped)
  and the steady roll amplitude of the swing before the stop.

The goals run fastest first and the JSON is rewritten (temp file + os.replace) after each goal, so that a
partial run leaves a valid file naming the goals that ran. ``--reuse`` takes an existing ``optimize.json``
and ``optimized.toml`` in the goal's folder instead of optimising again (its wall time then is the one the
report recorded, ``wall_s``, marked ``reused``).
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import shlex
import sys
import time
import traceback
from pathlib import Path

import numpy as np
from bench_common import ROOT, machine, say
from optimum_residual import residual

import cableswing as cs
from cableswing.io.result_folder import result_folder

#: fastest first (measured: 20 to 60 s each, paper-swing-min-time about 485 s on a loaded machine)
GOALS = ("paper-swing-start", "paper-swing-start-robust", "paper-swing-stop", "paper-swing-min-time")
CASE = "paper-swing"
#: the full models the optima are replayed on (name -> Scenario.replace keywords)
MODELS = {
    "paper n=10": {"basis": "paper", "n": 10, "reduction": "none"},
    "enriched n=8": {"basis": "enriched", "n": 8, "reduction": "none"},
}
FREQUENCY = 0.1  # Hz: the swing's, the harmonics the residual fit removes
LAST = 2.0  # s: the stop's check window at the end of its replay
JSON = ROOT / "benchmarks" / "goal_replays.json"


def optimize(goal: str, out: Path, reuse: bool) -> dict:
    """``cableswing optimize --case paper-swing --goal GOAL --no-plots --out OUT``; its facts from optimize.json."""
    command = f"cableswing optimize --case {CASE} --goal {goal} --no-plots --out {out}"
    report_file = out / "optimize.json"
    if reuse and report_file.is_file() and (out / "optimized.toml").is_file():
        rep, wall, reused = json.loads(report_file.read_text()), None, True
    else:
        tic = time.perf_counter()
        opt = cs.Optimization(cs.load_case(CASE), goal)
        opt.check()
        with result_folder(out) as tmp:
            opt.run().write(tmp, plots=False)
        wall, reused = time.perf_counter() - tic, False
        rep = json.loads(report_file.read_text())
    dense = rep["dense_replay"]
    return {
        "command": command,
        "reused": reused,
        "wall_s": wall if wall is not None else rep["wall_s"],  # check + run + write (the CLI's whole run)
        "run_wall_s": rep["wall_s"],  # Optimization.run: checks, inner model, orbit, IPOPT and its refinements
        "ipopt_wall_s": rep["ipopt_wall_s"],
        "status": rep["solver"]["status"],
        "success": rep["solver"]["success"],
        "iterations": rep["solver"]["iterations"],
        "iterations_per_round": [r["iterations"] for r in dense["rounds"]],
        "refinements": rep["solver"]["refinements"],
        "t_s": rep["t_s"],
        "t_pre": rep["replay"]["t_pre"],
        "objective": rep["objective"],
        "residual_energy_J": rep["residual_energy_J"],
        "robust_residual_J": rep["robust"]["residual_J"],
        "dense_replay_worst_margin": dense["worst_margin"],
        "dense_replay_note": dense["note"],
        "inner_model": rep["inner_model"],
        "inner_replay_tension_min_N": rep["replay"]["tension_min_N"],
        "inner_replay_tension_max_N": rep["replay"]["tension_max_N"],
    }


def band_margin(t: np.ndarray, ten: np.ndarray, band, window) -> dict:
    """The worst margin of the tensions (K, cables) against band = (lo, hi) over t in window (N, > 0 inside)."""
    lo, hi = band
    inside = (t >= window[0] - 1e-9) & (t <= window[1] + 1e-9)
    tw, T = t[inside], ten[inside]
    per = []
    for c in range(T.shape[1]):
        k_lo, k_hi = int(np.argmin(T[:, c])), int(np.argmax(T[:, c]))
        per.append(
            {
                "cable": c + 1,
                "low_N": float(T[k_lo, c] - lo),
                "t_low": float(tw[k_lo]),
                "high_N": float(hi - T[k_hi, c]),
                "t_high": float(tw[k_hi]),
            }
        )
    candidates = [
        {"margin_N": p[f"{b}_N"], "bound": b, "cable": p["cable"], "t": p[f"t_{b}"]}
        for p in per
        for b in ("low", "high")
    ]
    worst = min(candidates, key=lambda w: w["margin_N"])
    return {"window_s": [float(window[0]), float(window[1])], "worst": worst, "per_cable": per}


def replay(toml: Path, model: dict, opt: dict, band, dt: float | None = None) -> dict:
    """The optimum's scenario on a full model: tensions, residual tilt and bounce, margins (and the stop's roll);
    ``dt`` the output step the tensions are sampled at (None: the scenario's, 0.01 s on paper-swing)."""
    sc = cs.load_scenario(toml).replace(**model, **({"dt": dt} if dt else {}))
    tic = time.perf_counter()
    res = cs.Simulation(sc).run()
    wall = time.perf_counter() - tic
    ds = res.ds
    t, ten = ds.time.values, ds.tension.values
    alpha, z = ds.alpha.values, ds.z.values
    t_pre, t_s = opt["t_pre"], opt["t_s"]
    t_after = t_pre + t_s  # the manoeuvre's end: the start-up's t_s, or the stop's end after the swing
    after = t >= t_after - 1e-9
    out = {
        "model": {**model, "eta_s": sc.model.eta},
        "dt_s": sc.solver.dt,
        "integrator": ds.attrs.get("integrator", ""),
        "start": ds.attrs.get("start", ""),
        "t_end": float(t[-1]),
        "wall_s": wall,
        "tension_min_kN": (ten.min(0) / 1e3).tolist(),
        "tension_max_kN": (ten.max(0) / 1e3).tolist(),
        "tension_min_after_kN": (ten[after].min(0) / 1e3).tolist(),
        "tension_max_after_kN": (ten[after].max(0) / 1e3).tolist(),
        "residual_from_s": t_after,
        "residual_tilt_deg": float(np.degrees(np.abs(residual(t[after], alpha[after], FREQUENCY)).max())),
        "residual_bounce_mm": float(np.abs(residual(t[after], z[after], FREQUENCY)).max() * 1e3),
        "margin_band_window": band_margin(t, ten, band, (t_pre, t_after)),
        "margin_whole_replay": band_margin(t, ten, band, (0.0, float(t[-1]))),
    }
    if t_pre > 0:  # the stop: the swing before it, and the rest at the end
        pre, last = t <= t_pre + 1e-9, t >= t[-1] - LAST - 1e-9
        out["steady_roll_before_stop_deg"] = float(np.degrees(np.abs(alpha[pre]).max()))
        out["steady_roll_half_p2p_before_stop_deg"] = float(np.degrees(np.ptp(alpha[pre]) / 2))
        out["roll_last_2s_deg"] = float(np.degrees(np.abs(alpha[last]).max()))
        out["roll_last_2s_about_mean_deg"] = float(np.degrees(np.abs(alpha[last] - alpha[last].mean()).max()))
        out["heave_last_2s_about_mean_mm"] = float(np.abs(z[last] - z[last].mean()).max() * 1e3)
    return out


def write_json(path: Path, doc: dict) -> None:
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(doc, indent=1) + "\n")
    os.replace(tmp, path)


def table(doc: dict) -> None:
    say("")
    say(f"{'goal':26s} {'wall s':>7s} {'status':16s} {'it':>4s} {'dense margin':>22s}")
    for g, r in doc["goals"].items():
        o = r.get("optimize")
        if not o:
            say(f"{g:26s} failed: {r.get('error', '?')[:80]}")
            continue
        m = o["dense_replay_worst_margin"]
        dm = f"{m['margin']:.4g} {m['unit']} ({m['limit']} {m['at']})" if m else "-"
        say(f"{g:26s} {o['wall_s']:7.1f} {o['status']:16s} {o['iterations']:4d} {dm}")
    say("")
    hdr = f"{'goal':26s} {'model':13s} {'T min kN (per cable)':30s} {'T max kN (per cable)':30s}"
    say(hdr + f" {'tilt deg':>9s} {'bounce mm':>9s} {'margin N (band)':>16s} {'margin N (all)':>15s} {'wall s':>6s}")
    for g, r in doc["goals"].items():
        for name, p in r.get("replays", {}).items():
            if "error" in p:
                say(f"{g:26s} {name:13s} failed: {p['error'][:80]}")
                continue
            mb, ma = p["margin_band_window"]["worst"], p["margin_whole_replay"]["worst"]
            say(
                f"{g:26s} {name:13s} {' '.join(f'{x:7.3f}' for x in p['tension_min_kN']):30s} "
                f"{' '.join(f'{x:7.3f}' for x in p['tension_max_kN']):30s} {p['residual_tilt_deg']:9.2e} "
                f"{p['residual_bounce_mm']:9.2e} {mb['margin_N']:16.2f} {ma['margin_N']:15.2f} {p['wall_s']:6.0f}"
            )
            if "roll_last_2s_deg" in p:
                say(
                    f"{'':26s} {'':13s} stop: roll last 2 s {p['roll_last_2s_deg']:.3e} deg, steady roll before "
                    f"{p['steady_roll_before_stop_deg']:.3f} deg"
                )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--goals", default=",".join(GOALS), help="comma-separated shipped goals (run in this order)")
    ap.add_argument("--out-dir", default="results/goal-replays", help="the optimize folders, one per goal")
    ap.add_argument("--reuse", action="store_true", help="take an existing optimize.json instead of optimising")
    ap.add_argument("--json", default=str(JSON), help="where the numbers go")
    ap.add_argument("--dt", type=float, default=None, help="the replays' output step [s] (default: the scenario's)")
    args = ap.parse_args()
    goals = [g.strip() for g in args.goals.split(",") if g.strip()]
    unknown = [g for g in goals if g not in cs.list_goals()]
    if unknown:
        raise SystemExit(f"--goals: unknown {unknown}; shipped: {', '.join(cs.list_goals())}")
    out_dir, path = Path(args.out_dir), Path(args.json)
    doc = {
        "command": " ".join(shlex.quote(a) for a in [".venv/bin/python", *sys.argv]),
        "date": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
        "machine": machine(),
        "case": CASE,
        "models": MODELS,
        "damping": "as the scenario has it: paper-swing is undamped, eta = 0 (the model's eta_s in each replay)",
        "band_window": "the goal's [limits] tension applies over the manoeuvre: [0, t_s] for the start goals, "
        "[t_pre, t_pre + t_s] for the stop; margin_whole_replay is the same band over the whole replay",
        "residual": f"harmonic fit (optimum_residual.residual, harmonics 0..8 of {FREQUENCY} Hz) after t_pre + t_s",
        "replay_dt_s": args.dt or "the scenario's (paper-swing: 0.01 s); the tension extremes are sampled on it",
        "goals_requested": goals,
        "goals_done": [],
        "goals": {},
    }
    for goal in goals:
        say(f"{goal}: optimising ...")
        rec = doc["goals"][goal] = {}
        try:
            rec["optimize"] = optimize(goal, out_dir / goal, args.reuse)
        except Exception as exc:  # a failed goal is recorded, and the others still run
            rec["error"] = f"{type(exc).__name__}: {exc}"
            rec["traceback"] = traceback.format_exc()
            say(f"  failed: {rec['error']}")
            write_json(path, doc)
            continue
        o = rec["optimize"]
        say(f"  {o['status']}, {o['iterations']} iterations, {o['wall_s']:.1f} s")
        band = cs.load_goal(goal).limits.tension
        rec["tension_band_N"] = list(band)
        rec["replays"] = {}
        for name, model in MODELS.items():
            say(f"  replay on {name} ...")
            try:
                rec["replays"][name] = replay(out_dir / goal / "optimized.toml", model, o, band, args.dt)
                say(f"    {rec['replays'][name]['wall_s']:.0f} s")
            except Exception as exc:
                rec["replays"][name] = {"error": f"{type(exc).__name__}: {exc}", "traceback": traceback.format_exc()}
                say(f"    failed: {rec['replays'][name]['error']}")
            doc["loadavg_now"] = os.getloadavg()
            write_json(path, doc)
        doc["goals_done"].append(goal)
        doc["loadavg_now"] = os.getloadavg()
        write_json(path, doc)
    doc["loadavg_end"] = os.getloadavg()
    doc["finished"] = datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds")
    write_json(path, doc)
    table(doc)


if __name__ == "__main__":
    main()
