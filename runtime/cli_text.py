"""What the command line prints: a run's summary, its comparison with the converged model, a model's
description and a study's indices, each on stdout in the form the README shows (``cableswing.cli`` runs the
commands; this module only formats their results).
"""

from __future__ import annotations

import json
import sys

from .analysis.condensed_validity import validity_text
from .analysis.converged import converged_description
from .analysis.error_estimate import estimate_text
from .config.scenario import Scenario
from .simulation import Result
from .study import SHOWN, StudyResult


def say(line: str) -> None:
    """A progress line on stderr, where it does not mix with the results on stdout."""
    print(line, file=sys.stderr, flush=True)


def fmt_kn(xs) -> str:
    return " ".join(f"{x / 1e3:8.3f}" for x in xs)


def print_summary(sc: Scenario, res: Result) -> None:
    s = res.summary()
    ran = f"{s['method']} on {s['integrator']} ({s['integrator_choice']})"
    print(f"{sc.name}: {s['model']}, {ran}: {s['n_steps']} steps, {s['solve_wall_s']:.2f} s integration")
    print("cable              " + " ".join(f"{i:8d}" for i in range(1, len(s["tension_min_N"]) + 1)))
    print("static tension kN  " + fmt_kn(s["static_tension_N"]))
    print("min tension kN     " + fmt_kn(s["tension_min_N"]))
    print("max tension kN     " + fmt_kn(s["tension_max_N"]))
    if "rope_tension_max_N" in s:
        print("max rope tension kN" + fmt_kn(s["rope_tension_max_N"]))
        print("  at s m           " + " ".join(f"{x:8.3f}" for x in s["rope_tension_max_station_m"]))
    if "safety_factor_dynamic" in s:
        print("safety factor      " + " ".join(f"{x:8.3f}" for x in s["safety_factor_dynamic"]))
    if s["condensed_validity"]:
        print(f"condensed model: {validity_text(s['condensed_validity'])}")
    if s["error_estimate"]:
        print(estimate_text(s["error_estimate"]))
    for w in s["warnings"]:
        print(f"WARNING: {w}")
    print(
        f"peak roll {s['peak_roll_deg']:.3f} deg, peak pitch {s['peak_pitch_deg']:.3f} deg; "
        f"energy balance error {s['energy_balance']['relative']:.2e} of the work and energy variations"
    )


def print_converged(res: Result, converged: Result) -> None:
    d = res.compare(converged)["tension"]
    record = json.loads(converged.ds.attrs["converged_reference"])
    levels = ", ".join(f"n = {lv['n']} in {lv['wall_s']:.1f} s" for lv in record["levels"])
    print(f"converged model: {converged_description(record)} (levels run: {levels})")
    print(
        f"against the converged model ({converged.label()}): "
        f"max pointwise tension difference {d['max_N']:.4g} N ({d['relative_to_peak']:.2%} of the peak tension), "
        f"cable {d['cable']} at t = {d['time_s']:.4g} s"
    )


def model_text(d: dict) -> str:
    """A model description (Scenario.model_description) on one line."""
    return (
        f"{d['model']} (basis {d['basis']}, n = {d['n']}, constraint {d['constraint']}, reduction {d['reduction']}), "
        f"{d['method'].upper()} on {d['integrator']} ({d['integrator_choice']}) "
        f"at rtol {d['rtol']:g}, atol {d['atol']:g}"
    )


def print_study(res: StudyResult) -> None:
    s = res.summary()
    print(
        f"{s['method']} study: {s['runs']} runs, {s['failed']} failed; "
        f"{s['wall_s']:.1f} s on {s['backend']} ({s['runs_per_s']:.2f} runs/s)"
    )
    for f in s["failures"]:
        print(f"  run {f['run']} failed: {f['reason']}")
    if s["analysis"].get("note"):
        print(f"analysis: {s['analysis']['note']}")
    names = SHOWN[s["method"]]
    for out, o in s["indices"].items():
        print(f"{out} [{o['unit']}]")
        for par, values in o["parameters"].items():
            print(f"  {par:24s} " + "  ".join(f"{n} {index_text(values, n)}" for n in names))
    if s["model"] is not None:
        print(f"model: {model_text(s['model'])}")


def index_text(values: dict, name: str) -> str:
    conf = values.get(f"{name}_conf")
    return f"{values[name]:10.4g}" + (f" +- {conf:8.2g}" if conf is not None else "")
