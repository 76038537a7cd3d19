#!/usr/bin/env python3
"""Time to accuracy on paper-swing: integration wall time against the tension error, swept over rtol, as a PNG.

Three models, paper basis n = 10, enriched basis n = 8 and the condensed model (enriched n = 1), on CVODES and
on Radau, each at rtol 1e-4 .. 1e-9
(atol = 1e-3 rtol). Left: the error against the converged model (enriched n = 16, rtol 1e-10, run here), what
a user gets; right: against the same model at rtol 1e-10, the integrator's own error. The targets of
benchmarks/targets.py are marked where they belong.

    .venv/bin/python benchmarks/time_to_accuracy.py [--quick] [--eta 1e-4] [--png FILE]
    make bench ARGS="--cases 7"                   # the same, within the benchmark suite

Writes benchmarks/time_to_accuracy.png (results/time_to_accuracy-quick.png with --quick), prints the points
and writes them to results/time_to_accuracy[-quick].json.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

from bench import ROOT, say
from targets import CONDENSED, ROWS, shared_runs

from cableswing import CableswingError

MODELS = {
    "paper n=10": {},
    "enriched n=8": {"basis": "enriched", "n": 8},
    "condensed (enriched n=1)": {k: v for k, v in CONDENSED.items() if k != "rtol"},
}
INTEGRATORS = ("cvodes", "radau")
RTOLS = (1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9)
QUICK_RTOLS = (1e-5, 1e-6, 1e-7, 1e-8)


def points(t_end: float, eta: float, rtols, repeat: int) -> list[dict]:
    """One point per model, integrator and rtol that runs: integration wall [s], errors [N]."""
    runs = shared_runs(t_end, repeat)
    out = []
    for model, changes in MODELS.items():
        for integrator in INTEGRATORS:
            for rtol in rtols:
                c = {**changes, "eta": eta, "integrator": integrator, "rtol": rtol, "atol": 1e-3 * rtol}
                try:
                    r = runs.run(c, f"{model} {integrator}")
                except CableswingError as exc:
                    say(f"  [time to accuracy] {model}, {integrator}, rtol {rtol:g}: failed: {exc}")
                    continue
                err = runs.errors(c, r["tension"])
                out.append(
                    {"model": model, "integrator": integrator, "rtol": rtol, **err, "wall_s": r["integration_s"]}
                )
                say(
                    f"  [time to accuracy] {model:26} {integrator:7} rtol {rtol:<6g} {r['integration_s']:8.4f} s  "
                    f"{err['converged']:10.4g} N (converged)  {err['own']:10.4g} N (own)"
                )
    return out


def targets_for(eta: float) -> list[tuple]:
    """(panel, wall [s], error [N], label) of the targets at this eta; rows with the same limits (the condensed
    model on either integrator) share one mark, their labels joined."""
    marks: dict[tuple, list[str]] = {}
    for r in ROWS:
        if r.changes["eta"] == eta:
            panel = "converged" if r.against == "converged" else "own"
            marks.setdefault((panel, r.wall_s, r.error_N), []).append(r.label)
    return [(*key, _joined(labels)) for key, labels in marks.items()]


def _joined(labels: list[str]) -> str:
    """The labels of one mark: their common leading part once, then what differs ("..., Radau and CVODES")."""
    if len(labels) == 1:
        return labels[0]
    parts = [label.split(", ") for label in labels]
    k = 0
    while all(len(p) > k for p in parts) and len({p[k] for p in parts}) == 1:
        k += 1
    rest = [", ".join(p[k:]) or "CVODES" for p in parts]  # a row naming no integrator runs the default
    return ", ".join(parts[0][:k]) + ",\n" + " and ".join(rest)


def plot(pts: list[dict], t_end: float, eta: float, png: Path, load: tuple) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(13, 5.5), sharex=True)
    colours = dict(zip(MODELS, ("tab:blue", "tab:orange", "tab:green")))
    for ax, against, title in (
        (axes[0], "converged", "against the converged model (enriched n = 16, rtol 1e-10)"),
        (axes[1], "own", "against the same model at rtol 1e-10 (integration error)"),
    ):
        for model in MODELS:
            for integrator, style in zip(INTEGRATORS, ("-o", "--s")):
                line = [p for p in pts if p["model"] == model and p["integrator"] == integrator]
                if not line:
                    continue
                x, y = [p["wall_s"] for p in line], [max(p[against], 1e-6) for p in line]
                ax.plot(x, y, style, color=colours[model], label=f"{model}, {integrator}", ms=5)
                for p, xi, yi in zip(line, x, y):
                    ax.annotate(f"{p['rtol']:.0e}", (xi, yi), fontsize=6, xytext=(3, 3), textcoords="offset points")
        for panel, wall, err, label in targets_for(eta):
            if panel == against:
                # the target's region: at most this time and at most this error
                ax.fill_between([1e-9, wall], 1e-9, err, color="red", alpha=0.07, lw=0)
                ax.plot([wall], [err], "r*", ms=13)
                ax.annotate(f"target: {label}\n<= {wall:g} s, <= {err:g} N", (wall, err), fontsize=7, color="red",
                            ha="center", va="top", xytext=(0, -9), textcoords="offset points")  # fmt: skip
        ax.set(xscale="log", yscale="log", xlabel="integration wall time [s]", title=title)
        ax.set_ylabel("max |T - T_ref| over time and cables [N]")
        ax.grid(True, which="both", alpha=0.3)
        marks = [(w, e) for panel, w, e, _ in targets_for(eta) if panel == against]
        ys = [max(p[against], 1e-6) for p in pts] + [e for _, e in marks]
        ax.set_ylim(min(ys) / 3, max(ys) * 3)
    xs = [p["wall_s"] for p in pts] + [w for _, w, _, _ in targets_for(eta)]
    axes[0].set_xlim(min(xs) / 2, max(xs) * 2)
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=5, fontsize=8, frameon=False)
    rtols = sorted({p["rtol"] for p in pts})
    fig.suptitle(
        f"paper-swing, eta = {eta:.0e} s, t_end = {t_end:g} s: time to accuracy, rtol {rtols[-1]:.0e} .. "
        f"{rtols[0]:.0e} beside each point, atol = 1e-3 rtol (2 shared cores, load {load[0]:.1f} .. {load[1]:.1f}); "
        "shaded: a target's region",
        fontsize=9,
    )
    fig.tight_layout(rect=(0, 0.06, 1, 1))
    png.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(png, dpi=120)
    plt.close(fig)


def curve(args, png: Path | None = None, eta: float = 1e-4) -> dict:
    """Case 7 of bench.py: the points and the PNG."""
    t_end = 2.0 if args.quick else 20.0
    png = png or (ROOT / "results" / "time_to_accuracy-quick.png" if args.quick else Path(__file__).with_suffix(".png"))
    load0 = os.getloadavg()[0]
    pts = points(t_end, eta, QUICK_RTOLS if args.quick else RTOLS, args.repeat)
    plot(pts, t_end, eta, png, (load0, os.getloadavg()[0]))
    return {"t_end": t_end, "eta": eta, "png": str(png), "points": pts}


def print_curve(res: dict) -> None:
    say(f"\n== case 7: time to accuracy (paper-swing, eta = {res['eta']:g} s, t_end = {res['t_end']:g} s) ==")
    say(f"{'model':26} {'integrator':10} {'rtol':>7} {'integration [s]':>16} {'err conv [N]':>13} {'err own [N]':>12}")
    for p in res["points"]:
        say(
            f"{p['model']:26} {p['integrator']:10} {p['rtol']:>7g} {p['wall_s']:>16.4f} {p['converged']:>13.4g} "
            f"{p['own']:>12.4g}"
        )
    say(f"  plot: {res['png']}")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="t_end = 2 s, rtol 1e-5 .. 1e-8")
    ap.add_argument("--eta", type=float, default=1e-4, help="Kelvin-Voigt damping [s] of every cable")
    ap.add_argument("--repeat", type=int, default=3, help="runs of each point, the fastest counts (15 under 0.1 s)")
    ap.add_argument("--png", type=Path, default=None)
    args = ap.parse_args()
    res = curve(args, args.png, args.eta)
    print_curve(res)
    json_out = ROOT / "results" / ("time_to_accuracy-quick.json" if args.quick else "time_to_accuracy.json")
    json_out.parent.mkdir(parents=True, exist_ok=True)  # a fresh clone has no results/ yet
    json_out.write_text(json.dumps(res, indent=1))
    say(f"  points in {json_out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
