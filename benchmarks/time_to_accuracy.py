#!/usr/bin/env python3
"""Case 7 of ``make bench``, time to accuracy on paper-swing: integration wall time against the tension error.

Three models, paper basis n = 10, enriched basis n = 8 and the condensed model (enriched n = 1), on CVODES and
on Radau, each at rtol 1e-4 .. 1e-9 (atol = 1e-3 rtol). Left: the error against the converged model
(measured: n and rtol refined until it moves less than 1 N, ``reference_runs``), what a user gets; right:
against the same model at rtol 1e-10, the integrator's own error.

    .venv/bin/python benchmarks/time_to_accuracy.py [--quick] [--eta 1e-4] [--png FILE]
    make bench ARGS="--cases 7"                   # the same, within the benchmark suite

Writes benchmarks/time_to_accuracy.png (results/time_to_accuracy-quick.png with --quick), prints the points
and writes them beside the plot (time_to_accuracy.json).
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

from bench_common import HERE, ROOT, case_main, say
from reference_runs import CONDENSED_MODEL, shared_runs

from cableswing import CableswingError

MODELS = {
    "paper n=10": {},
    "enriched n=8": {"basis": "enriched", "n": 8},
    "condensed (enriched n=1)": CONDENSED_MODEL,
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


def plot(pts: list[dict], t_end: float, eta: float, png: Path, load: tuple) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(13, 5.5), sharex=True)
    colours = dict(zip(MODELS, ("tab:blue", "tab:orange", "tab:green")))
    for ax, against, title in (
        (axes[0], "converged", "against the measured converged model"),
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
        ax.set(xscale="log", yscale="log", xlabel="integration wall time [s]", title=title)
        ax.set_ylabel("max |T - T_ref| over time and cables [N]")
        ax.grid(True, which="both", alpha=0.3)
        ys = [max(p[against], 1e-6) for p in pts]
        ax.set_ylim(min(ys) / 3, max(ys) * 3)
    xs = [p["wall_s"] for p in pts]
    axes[0].set_xlim(min(xs) / 2, max(xs) * 2)
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=5, fontsize=8, frameon=False)
    rtols = sorted({p["rtol"] for p in pts})
    fig.suptitle(
        f"paper-swing, eta = {eta:.0e} s, t_end = {t_end:g} s: time to accuracy, rtol {rtols[-1]:.0e} .. "
        f"{rtols[0]:.0e} beside each point, atol = 1e-3 rtol (2 shared cores, load {load[0]:.1f} .. {load[1]:.1f})",
        fontsize=9,
    )
    fig.tight_layout(rect=(0, 0.06, 1, 1))
    png.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(png, dpi=120)
    plt.close(fig)


def add_arguments(ap) -> None:
    """No options of its own within bench.py (eta = 1e-4 s, the default PNG); see :func:`alone_arguments`."""


def alone_arguments(ap) -> None:
    """The options of this case run on its own."""
    ap.add_argument("--eta", type=float, default=1e-4, help="Kelvin-Voigt damping [s] of every cable")
    ap.add_argument("--png", type=Path, default=None, help="the plot (its JSON beside it)")


def run(args) -> dict:
    """The points and the PNG (``--eta`` and ``--png`` where given: :func:`alone_arguments`)."""
    eta, png = getattr(args, "eta", 1e-4), getattr(args, "png", None)
    t_end = 2.0 if args.quick else 20.0
    png = png or (ROOT / "results" / "time_to_accuracy-quick.png" if args.quick else HERE / "time_to_accuracy.png")
    load0 = os.getloadavg()[0]
    pts = points(t_end, eta, QUICK_RTOLS if args.quick else RTOLS, args.repeat)
    plot(pts, t_end, eta, png, (load0, os.getloadavg()[0]))
    return {"t_end": t_end, "eta": eta, "png": str(png), "points": pts}


def report(res: dict) -> None:
    say(f"\n== case 7: time to accuracy (paper-swing, eta = {res['eta']:g} s, t_end = {res['t_end']:g} s) ==")
    say(f"{'model':26} {'integrator':10} {'rtol':>7} {'integration [s]':>16} {'err conv [N]':>13} {'err own [N]':>12}")
    for p in res["points"]:
        say(
            f"{p['model']:26} {p['integrator']:10} {p['rtol']:>7g} {p['wall_s']:>16.4f} {p['converged']:>13.4g} "
            f"{p['own']:>12.4g}"
        )
    say(f"  plot: {res['png']}")


#: the case's fresh processes (none)
CHILDREN: dict = {}

if __name__ == "__main__":
    sys.exit(case_main(sys.modules[__name__], extra=alone_arguments))
