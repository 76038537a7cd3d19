#!/usr/bin/env python3
"""paper-swing-rig against the paper rig and a Latin-hypercube baseline on the same box and inner model.

    .venv/bin/python benchmarks/rig_design.py optimum --out results/rig-design   # the co-design and its replays
    .venv/bin/python benchmarks/rig_design.py lhs --points 64 --out results/rig-design

``optimum``: ``cableswing optimize``'s path (Optimization.run and save), then the optimized.toml replayed
on the inner model and on enriched n = 4, paper n = 10 and enriched n = 8 (full models): tension extremes
after t_s, the range on cables 1 and 2, the residual tilt and bounce (benchmarks/optimum_residual.py's
harmonic fit), the roll amplitude, the worst margin of every limit over the whole replay; the same for the
paper rig's optimum (``paper-swing-start``). ``lhs``: ``cs.Study(method="latin")`` over the goal's box of
(joint_radius, the amplitude of actuator A's sine), on the goal's inner (condensed) model; every point starts
with the same fixed smooth start, a ZVD shaper tuned once to the nominal rig's modes (as a study holds a
shaper while it varies the rig) shaping that point's sine. The best range on cables 1 and 2 after t_s among
the points that ran (never slack), stay under the tension limit and roll within the goal's band (peak |alpha|
after t_s), and that point once more with the shaper tuned to its own modes (``best_own_start``: the start
the direct baseline gave every point). Each writes ``<mode>.json`` into ``--out``.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

import cableswing as cs
from cableswing.analysis.study_backends import OK
from cableswing.config.cases import load_scenario
from cableswing.config.goals import load_goal
from cableswing.core.model import load_model
from cableswing.core.pipeline import simulate
from cableswing.core.shaper_tuning import tune_to_modes

sys.path.insert(0, str(Path(__file__).parent))
from optimum_residual import residual  # noqa: E402

GOAL, CASE = "paper-swing-rig", "paper-swing"
REPLAYS = (("enriched", 4), ("paper", 10), ("enriched", 8))
#: the paper rig's optimum today: the same start-up problem on the paper rig (joint radius 2.07 m, 0.2 m)
PAPER_GOAL = "paper-swing-start"


def after_ts(ds, t_s: float, f: float, roll_band) -> dict:
    """Tensions after t_s, the range on cables 1 and 2, residual tilt and bounce, roll amplitude and its margin."""
    t = ds.time.values
    k = t >= t_s
    ten, alpha = ds.tension.values[k], ds.alpha.values[k]
    amp = float((alpha.max() - alpha.min()) / 2)
    return {
        "tension_min_N": ten.min(0).tolist(),
        "tension_max_N": ten.max(0).tolist(),
        "range_cables_1_2_N": float((ten.max(0) - ten.min(0))[:2].max()),
        "residual_tilt_deg": float(np.degrees(np.abs(residual(t[k], alpha, f)).max())),
        "residual_bounce_mm": float(1e3 * np.abs(residual(t[k], ds.z.values[k], f)).max()),
        "roll_amplitude_deg": float(np.degrees(amp)),
        "roll_margin_rad": float(min(amp - roll_band[0], roll_band[1] - amp)),
    }


def limit_margins(ds, lim) -> dict:
    """Each limit's worst margin over the whole replay (>= 0: met)."""
    ten, l = ds.tension.values, ds.l.values
    return {
        "stroke_low_m": float(l.min() - lim.stroke[0]),
        "stroke_high_m": float(lim.stroke[1] - l.max()),
        "tension_low_N": float(ten.min() - lim.tension[0]),
        "tension_high_N": float(lim.tension[1] - ten.max()),
    }


def replayed(goal_name: str, out: Path, band) -> dict:
    """The goal's optimum (Optimization.run and save, timed) and its optimized.toml replayed on the inner model
    and the full models of REPLAYS."""
    goal = load_goal(goal_name)
    t0 = time.perf_counter()
    res = cs.Optimization(cs.load_case(CASE), goal=goal).run()
    wall = time.perf_counter() - t0
    report = res.save(out / goal_name, plots=False)
    sc = load_scenario(out / goal_name / "optimized.toml")
    replays = {"inner (condensed)": after_ts(simulate(sc), goal.t_s, 0.1, band)}
    for basis, n in REPLAYS:
        ds = simulate(sc.replace(reduction="none", basis=basis, n=n))
        replays[f"{basis} n = {n}"] = {**after_ts(ds, goal.t_s, 0.1, band), "margins": limit_margins(ds, goal.limits)}
    return {
        "command": f"cableswing optimize --case {CASE} --goal {goal_name}",
        "wall_s": wall,
        "design": res.design,
        "motion_design": report["solver"] | {"ipopt_wall_s": report["ipopt_wall_s"]},
        "dense_replay_worst_margin": report["dense_replay"]["worst_margin"],
        "replays": replays,
    }


def optimum(out: Path, rigs: list[str]) -> dict:
    """The co-designed rig and the paper rig (``rigs``: which to run again; the others are kept from
    optimum.json in ``out``)."""
    band = load_goal(GOAL).design.steady["roll_amplitude"]
    old = out / "optimum.json"
    result = json.loads(old.read_text()) if old.exists() else {}
    for key, goal in (("co-designed", GOAL), ("paper rig", PAPER_GOAL)):
        if key.split()[0] in rigs or key not in result:
            result[key] = replayed(goal, out, band)
    return result


def lhs(out: Path, points: int, seed: int, resume: bool) -> dict:
    goal = load_goal(GOAL)
    (r_lo, r_hi), (a_lo, a_hi) = goal.design.bounds
    lo, hi = goal.design.steady["roll_amplitude"]
    shaped = {"kind": "shaped", "shaper": "zvd", "frequencies": "modes"}
    shaped["base"] = {"kind": "sine", "amplitude": 0.2, "frequency": 0.1}  # the nominal point: the paper rig's
    sc = cs.load_case(CASE).replace(
        reduction="condensed", **goal.inner, **{"actuators.A": {"cables": [1, 2], **shaped}}
    )
    ranges = {"joint_radius": {"low": r_lo, "high": r_hi}, "actuators.A.base.amplitude": {"low": a_lo, "high": a_hi}}
    after = f"tension_range_after:{goal.t_s:g}"
    outputs = (after, f"peak_roll_after:{goal.t_s:g}", "peak_tension")
    study = cs.Study(sc, ranges, method="latin", samples=points, outputs=outputs, seed=seed)
    t0 = time.perf_counter()
    res = study.run(out=out / "lhs-study", resume=resume, progress=False)  # study.nc kept beside lhs.json
    wall = time.perf_counter() - t0
    ds = res.ds
    rows = []
    for r in range(ds.sizes["run"]):
        y = {str(o): float(ds.Y.values[r, j]) for j, o in enumerate(ds.output.values)}
        radius, amp = (float(v) for v in ds.X.values[r])
        roll = y[f"peak_roll_after:{goal.t_s:g}"]
        rows.append(
            {
                "joint_radius": radius,
                "amplitude": amp,
                "ok": bool(ds.status.values[r] == OK),
                "reason": str(ds.reason.values[r]),
                "range_cables_1_2_N": max(y[f"{after}_1"], y[f"{after}_2"]),
                "tension_range_after_ts_N": [y[f"{after}_{i}"] for i in range(1, sc.model.m + 1)],
                "peak_roll_after_ts_deg": float(np.degrees(roll)),
                "roll_margin_rad": float(min(roll - lo, hi - roll)),
                "peak_tension_N": y["peak_tension"],
            }
        )
    # a failed run (slack cable: on_slack = "error") breaks the low tension limit; NaN margins compare False
    ok = [r for r in rows if r["ok"] and r["roll_margin_rad"] >= 0 and r["peak_tension_N"] <= goal.limits.tension[1]]
    best = min(ok, key=lambda r: r["range_cables_1_2_N"], default=None)
    summary = res.summary()
    # the fixed start rings where the radius moves the roll mode off the nominal rig's (2.2 Hz at 2.07 m): the
    # best point once more with the shaper tuned to its own modes, the start the direct baseline gave each point
    own = None
    if best is not None:
        point = sc.replace(joint_radius=best["joint_radius"], **{"actuators.A.base.amplitude": best["amplitude"]})
        own = after_ts(simulate(tune_to_modes(point, load_model(**point.model_spec()))), goal.t_s, 0.1, (lo, hi))
    return {
        "command": "cs.Study(method='latin') on the inner model, the ZVD-shaped sine tuned to the nominal rig",
        "points": points,
        "seed": seed,
        "wall_s": wall,
        "study_wall_s": summary["wall_s"],
        "failed": summary["failed"],
        "analysis": summary["analysis"],
        "model": summary["model"],
        "feasible": len(ok),
        "best": best,
        "best_own_start": own,
        "rows": rows,
    }


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("mode", choices=("optimum", "lhs"))
    ap.add_argument("--out", default="results/rig-design")
    ap.add_argument("--points", type=int, default=64)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--rigs", default="co-designed,paper", help="optimum: which rigs to run again")
    ap.add_argument("--resume", action="store_true", help="lhs: continue the study in --out/lhs-study")
    args = ap.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    result = (
        optimum(out, args.rigs.split(",")) if args.mode == "optimum" else lhs(out, args.points, args.seed, args.resume)
    )
    (out / f"{args.mode}.json").write_text(json.dumps(result, indent=1))
    print(json.dumps({k: v for k, v in result.items() if k != "rows"}, indent=1))


if __name__ == "__main__":
    main()
