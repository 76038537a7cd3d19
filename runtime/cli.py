"""The ``cableswing`` command line.

cableswing simulate  [SCENARIO | --case NAME] [--set key=value ...] [--out DIR] [--no-plots] [--compare-converged]
                     [--estimate-error]
cableswing statics   [SCENARIO | --case NAME] [--set ...] [--json]
cableswing crosscheck [SCENARIO | --case NAME] [--set ...] [--json]
cableswing modes     [SCENARIO | --case NAME] [--set ...] [--count K] [--json] [--out DIR]
cableswing amplitude-study [SCENARIO | --case NAME] [--amplitudes 0.05,0.1,...] [--set ...] [--out DIR] [--json]
cableswing converge  [SCENARIO | --case NAME] [--modes 1,2,4,...] [--basis paper,enriched] [--set ...]
                     [--out DIR] [--json] [--no-simulate]
cableswing study     [SCENARIO | --case NAME] [--set ...] --ranges RANGES --samples N
                     [--method sobol|morris|latin] [--outputs a,b] [--workers K] [--scheduler ADDR|local]
                     [--out DIR] [--resume] [--seed S]
cableswing sensitivity [SCENARIO | --case NAME] [--set ...] --params E,m_c,... [--outputs ...]
                     [--mode forward|adjoint] [--out DIR] [--json]
cableswing condensation-check [SCENARIO | --case NAME] [--set ...] [--threshold N] [--reference same|converged]
                     [--json]
cableswing reference [SCENARIO | --case NAME] [--set ...] [--tolerance N] [--budget S] [--rerun] [--into DIR]
                     [--json]
cableswing optimize  [SCENARIO | --case NAME] --goal GOAL.toml|NAME [--set ...] [--out DIR] [--no-plots]
cableswing cases
"""

from __future__ import annotations

import argparse
import json
import logging
import os
import sys
from contextlib import contextmanager
from pathlib import Path

from . import interrupts
from .analysis.amplitude_sweep import AMPLITUDES
from .analysis.condensation_check import REFERENCES, THRESHOLD_N
from .analysis.condensed_validity import validity_text
from .analysis.converged import BUDGET_S, TOLERANCE_N, converged_reference, ship_reference
from .analysis.convergence_sweep import MODES
from .analysis.global_sensitivity import RESULT_FILE
from .cli_prefetch import Prefetch
from .cli_text import fmt_kn, model_text, print_converged, print_study, print_summary, say
from .config.cases import list_cases, load_case, load_scenario
from .config.checks import ScenarioError
from .config.goals import list_goals
from .config.model_section import BASES
from .config.overrides import parse_overrides
from .config.scenario import Scenario
from .core.modes import to_dict as modes_to_dict
from .core.result_dataset import UNITS
from .errors import CableswingError
from .io.analysis_figures import plot_elasticities, plot_modes
from .io.result_folder import result_folder
from .io.results import write_netcdf
from .optimization import Optimization
from .simulation import Result, Simulation
from .study import Study
from .sweeps import AmplitudeStudy, ConvergenceStudy

log = logging.getLogger("cableswing")


def _scenario(args, **extra) -> Scenario:
    if args.scenario and args.case:
        raise ScenarioError("give a scenario file or --case, not both")
    sc = load_scenario(args.scenario) if args.scenario else load_case(args.case or "paper-swing")
    return sc.replace(**parse_overrides(args.set or []), **extra)


def cmd_simulate(args) -> int:
    sc = _scenario(args)
    out = Path(args.out or sc.output.dir)
    with result_folder(out) as tmp:  # checked and locked before the work, swapped in whole after it
        sim = Simulation(sc)
        plots = not args.no_plots and sc.output.plots
        early = Prefetch(sim.scenario, plots, args.compare_converged)
        res = sim.run(progress=True, estimate_error=args.estimate_error)
        ref = early.converged()  # joined here whatever was asked: the figure workers fork no thread mid-import
        converged = None
        if args.compare_converged:
            converged = Result.of_reference(ref) if ref is not None else sim.converged(say=say)
        names = [p.name for p in res.write(tmp, plots=plots, converged=converged)]
    print_summary(sc, res)
    if converged is not None:
        print_converged(res, converged)
    for name in names:
        print(f"wrote {out / name}")
    return 0


def cmd_statics(args) -> int:
    res = Simulation(_scenario(args)).statics().to_dict()
    if args.json:
        print(json.dumps(res, indent=1))
    else:
        for i, (t, u, r) in enumerate(zip(res["tension"], res["u_end"], res["rope_tension_max_N"]), start=1):
            print(
                f"cable {i}: tension {t:12.3f} N at the joint, {r:12.3f} N above the exit sheave, "
                f"end displacement {u * 1e3:8.4f} mm"
            )
        print("pose: " + ", ".join(f"{k} = {v:.4e}" for k, v in res["pose"].items()))
    return 0


def cmd_crosscheck(args) -> int:
    res = Simulation(_scenario(args)).crosscheck(progress=True)
    if args.json:
        print(json.dumps(res, indent=1))
    else:
        print(
            f"ODE vs DAE: max tension difference {res['max_tension_difference_relative']:.3e} of the peak "
            f"tension; DAE constraint residual up to {res['dae_max_constraint_residual_m']:.3e} m"
        )
        for k in ("ode", "dae"):
            print(f"  {k}: {res[k]['n_steps']} steps, {res[k]['wall_s']:.2f} s")
    return 0


def cmd_modes(args) -> int:
    sim = Simulation(_scenario(args))
    with _folder(args.out) as tmp:
        res = sim.modes()
        files = [plot_modes(res, tmp / "modes.png", count=min(args.count, 8)).name] if args.out else []
    if args.json:
        print(json.dumps(modes_to_dict(res, args.count), indent=1))
        return 0
    l0 = res.l0.tolist()
    print(f"{res.model.name}: undamped modes about the static state at l = {l0} m, actuators held")
    print(" mode   frequency [Hz]  label          platform share of kinetic energy")
    for k in range(min(args.count, len(res.frequencies_hz))):
        print(f"{k + 1:5d} {res.frequencies_hz[k]:16.6f}  {res.labels[k]:14s} {res.platform_fraction[k]:6.3f}")
    for f in files:
        print(f"wrote {Path(args.out) / f}")
    return 0


@contextmanager
def _folder(out: str | Path | None):
    """The results folder of a command (checked and locked before the work, swapped in whole after it);
    None: nothing is written."""
    if out is None:
        yield None
        return
    with result_folder(Path(out)) as tmp:
        yield tmp


def _floats(option: str, text: str) -> list[float]:
    try:
        return [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise ScenarioError(f"{option} = {text!r}: expected comma-separated numbers, e.g. 0.1,0.2,0.5") from None


def _ints(option: str, text: str) -> list[int]:
    try:
        return [int(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise ScenarioError(f"{option} = {text!r}: expected comma-separated integers, e.g. 1,2,4,8") from None


def cmd_amplitude_study(args) -> int:
    sc = _scenario(args)
    study = AmplitudeStudy(sc, _floats("--amplitudes", args.amplitudes), key="--amplitudes", overrides=args.set or [])
    res, out, files = _run_sweep(study, args)
    if not args.json:
        for k, v in res.first_departures().items():
            print(f"{k}: first over 1 % at amplitude {v if v is not None else 'none in the sweep'} m")
        print("wrote " + ", ".join(str(out / f.name) for f in files))
    return 0


def _run_sweep(study, args):
    """Run a sweep driver into its folder (whole or not at all); with --json, print its record.
    Returns (result, folder, files written)."""
    out = Path(args.out or study.folder)
    with _folder(out) as tmp:
        res = study.run(progress=None if args.json else print)
        files = res.write(tmp)
    if args.json:
        print(res.to_json())
    return res, out, files


def cmd_converge(args) -> int:
    sc = _scenario(args)
    ns, bases = _ints("--modes", args.modes), args.basis.split(",")
    study = ConvergenceStudy(
        sc, ns, bases, simulate=not args.no_simulate, keys=("--modes", "--basis"), overrides=args.set or []
    )
    _, out, files = _run_sweep(study, args)
    if not args.json:
        for f in files:
            print(f"wrote {out / f.name}")
    return 0


def cmd_study(args) -> int:
    sc = _scenario(args)
    out = Path(args.out or f"{sc.output.dir}-{args.method}")
    outputs = [o.strip() for o in args.outputs.split(",") if o.strip()]
    study = Study(sc, args.ranges, args.method, args.samples, outputs, seed=args.seed)
    try:
        res = study.run(workers=args.workers, scheduler=args.scheduler, out=out, resume=args.resume)
    except KeyboardInterrupt:
        print(
            f"cableswing: interrupted; the finished runs are in {out / RESULT_FILE}: rerun with --resume to continue",
            file=sys.stderr,
        )
        return 130
    print_study(res)
    for f in res.files():
        print(f"wrote {f}")
    return 0


def cmd_sensitivity(args) -> int:
    sc = _scenario(args)
    names = [x.strip() for x in args.params.split(",") if x.strip()]
    outputs = [x.strip() for x in args.outputs.split(",") if x.strip()]
    out = Path(args.out or f"{sc.output.dir}-sensitivity")
    with _folder(out) as tmp:
        res = Simulation(sc).sensitivities(names, outputs, mode=args.mode, history=args.history)
        files = [
            write_netcdf(res.to_dataset(), tmp / "sensitivity.nc"),
            plot_elasticities(res, tmp / "elasticities.png"),
        ]
    files = [out / f.name for f in files]
    if args.json:
        print(
            json.dumps(
                {
                    "parameters": res.parameters,
                    "theta": res.theta.tolist(),
                    "outputs": res.outputs,
                    "values": res.values.tolist(),
                    "derivatives": res.derivatives.tolist(),
                    "elasticities": res.elasticities.tolist(),
                    "mode": args.mode,
                    "wall_s": res.wall_s,
                    "model": res.model,
                },
                indent=1,
            )
        )
        return 0
    print(
        f"{sc.name}: exact derivatives ({args.mode} sensitivities through CVODES), "
        f"{res.wall_s['derivatives_s']:.1f} s for the derivatives"
    )
    print(f"model: {model_text(res.model)}")
    print(f"{'output':22s} {'value':>12s}  " + " ".join(f"{p:>12s}" for p in res.parameters))
    for i, name in enumerate(res.outputs):
        print(
            f"{name:22s} {res.values[i]:12.5g}  " + " ".join(f"{d:12.4g}" for d in res.derivatives[i]) + "   d y / d p"
        )
        print(f"{'':22s} {'':12s}  " + " ".join(f"{e:12.4f}" for e in res.elasticities[i]) + "   d ln y / d ln p")
    for f in files:
        print(f"wrote {f}")
    return 0


def cmd_condensation_check(args) -> int:
    res = Simulation(_scenario(args)).condensation_check(args.threshold, args.reference)
    if args.json:
        print(json.dumps(res, indent=1))
        return 0
    for key in ("condensed", "full"):
        r = res[key]
        print(f"{key:9s}: {model_text(r)}; {r['solve_wall_s']:.3f} s integration")
    d, pose = res["tension"], res["pose"]
    print(
        f"max tension difference {d['max_N']:.4g} N ({d['relative_to_peak']:.2e} of the peak tension), "
        f"cable {d['cable']} at t = {d['time_s']:.6g} s; a priori (as a condensed run reports it): "
        + validity_text(res["a_priori"])
    )
    print("max pose difference: " + ", ".join(f"{k} {v:.3e} {UNITS[k]}" for k, v in pose.items()))
    f = res["platform_frequencies_hz"]
    print("platform frequencies [Hz]: condensed " + " ".join(f"{x:.6f}" for x in f["condensed"]))
    print("                           full      " + " ".join(f"{x:.6f}" for x in f["full"]))
    for w in res["warnings"]:
        print(f"WARNING: {w}")
    return 0


def cmd_reference(args) -> int:
    sc = _scenario(args)
    ref = converged_reference(sc, args.tolerance, say, cache=not args.rerun, budget_s=args.budget)
    if args.into:
        print(f"wrote {ship_reference(ref, sc, args.into)}", file=sys.stderr)
    print(json.dumps(ref.record(), indent=1) if args.json else f"converged model: {ref.describe()}")
    return 0


def _reference_parser(sub) -> None:
    s = sub.add_parser("reference", help="measure a scenario's converged model: n and rtol refined until it converges")
    _common(s)
    s.add_argument("--tolerance", type=float, default=TOLERANCE_N, help="N: stop when the tensions move less")
    s.add_argument("--budget", type=float, default=BUDGET_S, help="s: do not start a level that would pass it")
    s.add_argument("--rerun", action="store_true", help="measure again, also where a reference is kept")
    s.add_argument("--into", type=Path, help="also write it, compressed, into this folder (make references)")
    s.add_argument("--json", action="store_true")
    s.set_defaults(func=cmd_reference)


def _condensation_check_parser(sub) -> None:
    s = sub.add_parser(
        "condensation-check", help="the condensed model (reduction=condensed) against the full model on a scenario"
    )
    _common(s)
    s.add_argument("--threshold", type=float, default=THRESHOLD_N, help="N: warn above this tension difference")
    s.add_argument(
        "--reference",
        choices=REFERENCES,
        default="same",
        help="same: the full model on the scenario's basis and n; converged: the converged model",
    )
    s.add_argument("--json", action="store_true")
    s.set_defaults(func=cmd_condensation_check)


def cmd_optimize(args) -> int:
    sc = _scenario(args)
    opt = Optimization(sc, args.goal)  # the goal is checked against the scenario and the motions' limits here
    opt.check()  # and its linear programmes and statics solved, before the folder is taken (run() reuses them)
    out = Path(args.out or f"results/{sc.name}-{opt.goal.name}")
    with result_folder(out) as tmp:
        rep = opt.run().write(tmp, plots=not args.no_plots)
    s = rep["solver"]
    print(f"{opt.goal.name} on {sc.name}: IPOPT {s['status']}, {s['iterations']} iterations, {rep['wall_s']:.1f} s")
    print(f"residual oscillation energy {rep['residual_energy_J']:.3e} J (start gap {rep['start_gap_energy_J']:.3e} J)")
    r = rep["replay"]
    print("cable              " + " ".join(f"{i:8d}" for i in range(1, len(r["tension_min_N"]) + 1)))
    print("min tension kN     " + fmt_kn(r["tension_min_N"]))
    print("max tension kN     " + fmt_kn(r["tension_max_N"]))
    print(f"wrote {out} (optimized.toml replays it: cableswing simulate {out / 'optimized.toml'})")
    return 0


def cmd_cases(args) -> int:
    for name in list_cases():
        print(f"{name:14s} {load_case(name).description}")
    return 0


def _positive_int(text: str) -> int:
    if not (text.strip().isdigit() and int(text) >= 1):
        raise argparse.ArgumentTypeError(f"{text!r}: expected a whole number >= 1")
    return int(text)


def _folder_name(text: str) -> str:
    if not text.strip():
        raise argparse.ArgumentTypeError(f"{text!r}: give a folder, e.g. --out results/NAME")
    return text


def _common(p: argparse.ArgumentParser) -> None:
    p.add_argument("scenario", nargs="?", help="scenario TOML file")
    p.add_argument("--case", help=f"a named case: {', '.join(list_cases())}")
    p.add_argument(
        "--set",
        action="append",
        metavar="KEY=VALUE",
        help="override a scenario key, e.g. --set n=10 --set solver=dae (repeatable)",
    )


def _analysis(sub, name: str, func, help_text: str, out_help: str) -> argparse.ArgumentParser:
    """A subcommand with the scenario options, --json and --out."""
    s = sub.add_parser(name, help=help_text)
    _common(s)
    s.add_argument("--json", action="store_true")
    s.add_argument("--out", type=_folder_name, help=out_help)
    s.set_defaults(func=func)
    return s


def parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="cableswing", description="Dynamics of platforms swung by driven cables.")
    sub = ap.add_subparsers(dest="command", required=True)
    s = sub.add_parser("simulate", help="simulate a scenario; result.nc and plots in --out")
    _common(s)
    s.add_argument("--out", type=_folder_name, help="output folder (default: the scenario's output.dir)")
    s.add_argument("--no-plots", action="store_true")
    s.add_argument(
        "--compare-converged",
        action="store_true",
        help="also measure the converged model (enriched basis, n and rtol refined until the tensions move < 1 N): "
        "converged.nc, tensions_vs_converged.png",
    )
    s.add_argument(
        "--estimate-error",
        action="store_true",
        help="also run a refined companion (enriched, full, 2n; 2 from the paper basis, n if condensed; rtol / 10): "
        "error_estimate_N in the summary and result.nc",
    )
    s.set_defaults(func=cmd_simulate)
    s = sub.add_parser("statics", help="static equilibrium: tension and end displacement per cable")
    _common(s)
    s.add_argument("--json", action="store_true")
    s.set_defaults(func=cmd_statics)
    s = sub.add_parser("crosscheck", help="ODE (CVODES) against DAE (IDAS): tension difference and drift")
    _common(s)
    s.add_argument("--json", action="store_true")
    s.set_defaults(func=cmd_crosscheck)
    s = _analysis(
        sub,
        "modes",
        cmd_modes,
        "undamped small-oscillation frequencies and mode shapes, actuators held",
        "folder for modes.png (the lowest mode shapes)",
    )
    s.add_argument("--count", type=_positive_int, default=12, help="modes to list (JSON: frequencies_hz has all)")
    s = _analysis(
        sub,
        "amplitude-study",
        cmd_amplitude_study,
        "linear vs exact constraints over growing actuator amplitude (DAE)",
        "folder for amplitude_study.png and .json",
    )
    s.add_argument("--amplitudes", default=",".join(map(str, AMPLITUDES)), help="m, comma-separated")
    s = _analysis(
        sub,
        "converge",
        cmd_converge,
        "convergence in the number of modes: runs, frequencies, stretch",
        "folder for the plots and convergence.json",
    )
    s.add_argument("--modes", default=",".join(map(str, MODES)), help="n values, comma-separated")
    s.add_argument("--basis", default=",".join(BASES), help="paper, enriched or both")
    s.add_argument("--no-simulate", action="store_true", help="frequencies and stretch only, no time runs")
    s = sub.add_parser("study", help="global sensitivity (Sobol' or Morris) or a Latin hypercube over parameter ranges")
    _common(s)
    s.add_argument(
        "--ranges", required=True, help="ranges TOML file ([NAME] low/high or relative), or a shipped one: paper-swing"
    )
    s.add_argument("--method", choices=("sobol", "morris", "latin"), default="sobol")
    s.add_argument(
        "--samples",
        type=int,
        required=True,
        help="Sobol' base samples N (N (k + 2) runs), Morris trajectories (N (k + 1) runs) or Latin-hypercube "
        "points (N runs, no indices)",
    )
    s.add_argument(
        "--outputs",
        default="peak_tension",
        help="comma-separated outputs: peak_tension[_i], tension_range[_i], peak_roll, peak_pitch, "
        "rms_u_end[_i], tension_at:T[_i], tension_range_after:T[_i], peak_roll_after:T (default peak_tension)",
    )
    s.add_argument("--workers", type=int, default=1, help="local worker processes (or Dask LocalCluster workers)")
    s.add_argument("--scheduler", help="Dask scheduler address tcp://host:port, or 'local' for a local cluster")
    s.add_argument("--out", type=_folder_name, help="output folder (default: the scenario's output.dir + '-METHOD')")
    s.add_argument("--resume", action="store_true", help="continue the study in --out after an interruption")
    s.add_argument("--seed", type=int, default=0, help="sampling and bootstrap seed")
    s.set_defaults(func=cmd_study)
    s = sub.add_parser("sensitivity", help="local sensitivities: exact derivatives and elasticities of outputs")
    _common(s)
    s.add_argument(
        "--params",
        required=True,
        help="comma-separated parameters: E, E_1, m_c, I_xx, L, rho, sheave_m, "
        "joint_radius, amplitude, actuators.A.amplitude, ...",
    )
    s.add_argument("--outputs", default="peak_tension,peak_roll", help="comma-separated outputs (as for study)")
    s.add_argument(
        "--mode",
        choices=("forward", "adjoint"),
        default="forward",
        help="forward: one sensitivity per parameter; adjoint: one backward sweep per output",
    )
    s.add_argument(
        "--history",
        action="store_true",
        help="also write d tension / d p on the whole output grid (forward mode) to sensitivity.nc",
    )
    s.add_argument("--out", type=_folder_name, help="folder for sensitivity.nc and elasticities.png")
    s.add_argument("--json", action="store_true")
    s.set_defaults(func=cmd_sensitivity)
    _condensation_check_parser(sub)
    _reference_parser(sub)
    s = sub.add_parser("optimize", help="design the actuators' start-up motion for a goal; optimized.toml in --out")
    _common(s)
    s.add_argument("--goal", required=True, help=f"goal TOML file, or a shipped goal: {', '.join(list_goals())}")
    s.add_argument("--out", type=_folder_name, help="output folder (default: results/SCENARIO-GOAL)")
    s.add_argument("--no-plots", action="store_true")
    s.set_defaults(func=cmd_optimize)
    s = sub.add_parser("cases", help="list the named cases")
    s.set_defaults(func=cmd_cases)
    return ap


ERRORS = (CableswingError,)


def main(argv=None) -> int:
    """Run the command line ``argv`` (default: ``sys.argv[1:]``); the exit status."""
    try:
        return _run_command(argv)
    except KeyboardInterrupt:
        print(interrupts.MESSAGE, file=sys.stderr)
        return 130


def _run_command(argv) -> int:
    try:
        args = parser().parse_args(argv)
        logging.basicConfig(level=logging.INFO, format="cableswing: %(message)s", stream=sys.stderr)
        return args.func(args)
    except ERRORS as exc:
        if interrupts.pressed():  # the failure is the interrupt's doing (CasADi reports one as a failed solve)
            raise KeyboardInterrupt from None
        print(f"cableswing: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:
        # the reader (`| head`) has gone: say nothing more, and keep Python from failing on the flush at exit
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141


if __name__ == "__main__":
    sys.exit(main())
