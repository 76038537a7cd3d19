"""Local sensitivities of paper-swing: elasticities, agreement with central differences, and their cost.

    .venv/bin/python benchmarks/sensitivity_check.py [--set key=value ...] [--rtol 1e-9] [--json OUT]
    .venv/bin/python benchmarks/sensitivity_check.py --cost [--reduction condensed] [--quick] [--no-check]

Prints, for the peak tension and the peak roll angle, the elasticity with
respect to each parameter from the adjoint sweep (runtime/analysis/local_sensitivity.py) and
from central differences of the same simulation at relative steps 1e-4 and
2e-4 (the pair says whether the difference quotient is itself accurate), and
the cost: wall time of one simulation (compiled, model loaded) against that
of the gradient of one output with respect to all parameters.

``--cost`` runs :func:`gradient_cost` alone, the gradient-cost row of
benchmarks/targets.py (case 6 of ``make bench``): its cost at the case's tolerance and its accuracy.
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from cableswing import load_case, load_model
from cableswing.analysis.local_sensitivity import central_differences, local_sensitivities
from cableswing.config.overrides import parse_overrides
from cableswing.core.pipeline import simulate

PARAMS = ["m_c", "I_xx", "E", "L", "rho", "sheave_m", "joint_radius", "amplitude"]
#: cable 1's peak, not the largest cable's: actuator A drives cables 1 and 2 alike, so their peaks tie to the
#: solver's noise and the largest one changes cable between perturbed runs (measured: under +-1e-4 of rho,
#: L or m_c), which the differences see as a jump and the derivative at the nominal argmax does not
OUTPUTS = ["peak_tension_1", "peak_roll"]
STEPS = (1e-4, 2e-4)


def _timed(fn, *args, **kwargs):
    tic = time.perf_counter()
    out = fn(*args, **kwargs)
    return out, time.perf_counter() - tic


def _tight(sc, rtol: float):
    return sc.replace(rtol=rtol, atol=rtol * 1e-3, max_steps=1000000)


def _fd_accuracy(derivatives: np.ndarray, fd: dict, theta: np.ndarray) -> dict:
    """Relative differences of AD from the differences at the first step, per entry: the largest over all
    entries, and over those where the two steps agree to 1e-5 (truncation and solver noise both small); the
    two steps' own largest disagreement says how far the differences themselves can be trusted. Entries
    with an elasticity near 0 (rho: 1e-4) have noisy differences, so the gradient's error is also given
    against its size: the largest elasticity difference over the largest elasticity (AD and FD alike)."""
    f1, f2 = fd[STEPS[0]], fd[STEPS[1]]
    steps = np.abs(f1 - f2) / np.abs(f1)
    rel = np.abs(derivatives - f1) / np.abs(f1)
    ok = steps <= 1e-5
    e_ad, e_fd, e_fd2 = (d * theta for d in (derivatives, f1, f2))
    return {
        "max_elasticity_diff_over_largest": float(np.abs(e_ad - e_fd).max() / np.abs(e_fd).max()),
        "fd_steps_elasticity_diff_over_largest": float(np.abs(e_fd - e_fd2).max() / np.abs(e_fd).max()),
        "max_rel_diff": float(rel.max()),
        "max_rel_diff_where_fd_accurate": float(rel[ok].max()) if ok.any() else None,
        "fd_accurate_entries": f"{int(ok.sum())}/{ok.size}",
        "fd_steps_max_rel_disagreement": float(steps.max()),
    }


def gradient_cost(reduction: str = "none", quick: bool = False, rtol: float = 1e-9, check: bool = True) -> dict:
    """The gradient-cost row: paper-swing, eta = 1e-4 s, the gradient of peak_tension w.r.t. :data:`PARAMS`.

    Simulation and adjoint gradient at the case's tolerance, timed in three alternating pairs after a short
    warm-up run of both (model loaded, libraries compiled), the fastest of each; their ratio is the cost in
    simulations. Accuracy: the largest
    relative difference of that gradient, and of the adjoint gradient at ``rtol``, from central differences
    at ``rtol`` (``check``; 32 runs at ``rtol``, the long part). ``quick``: n = 2, t_end = 2 s.
    """
    changes = {"eta": 1e-4, "reduction": reduction, **({"n": 2, "t_end": 2.0} if quick else {})}
    sc = load_case("paper-swing").replace(**changes)
    model = load_model(**sc.model_spec())
    warm = sc.replace(t_end=0.1)
    simulate(warm, model=model)
    local_sensitivities(warm, PARAMS, ["peak_tension"], mode="adjoint", model=model)
    # three alternating pairs, the fastest of each: one pair moved the ratio from 2.35 to 3.07 between two runs
    # of the same code (the simulation alone took 1.74 and 2.39 s), the machine's drift
    t_sim, t_grad = float("inf"), float("inf")
    for _ in range(3):
        ds, t = _timed(simulate, sc, model=model)
        t_sim = min(t_sim, t)
        fast, t = _timed(local_sensitivities, sc, PARAMS, ["peak_tension"], mode="adjoint", model=model)
        t_grad = min(t_grad, t)
    # checked as the peak of the cable that has it (the same derivative), see OUTPUTS
    check_output = f"peak_tension_{int(np.argmax(ds.tension.values.max(axis=0))) + 1}"
    out = {
        "case": f"paper-swing eta=1e-4 reduction={reduction}" + (" n=2 t_end=2 (quick)" if quick else ""),
        "parameters": PARAMS,
        "t_sim_s": t_sim,
        "t_grad_s": t_grad,
        "ratio": t_grad / t_sim,
        "wall": fast.wall_s,
        "gradient": fast.derivatives.ravel().tolist(),
    }
    if not check:
        return out
    tight = _tight(sc, rtol)
    ad = local_sensitivities(tight, PARAMS, [check_output], mode="adjoint", model=model)
    fd = {rel: central_differences(tight, PARAMS, ad.outputs, rel, model) for rel in STEPS}
    out.update(
        checked_as=check_output,
        fd_rtol=rtol,
        accuracy_at_case_rtol=_fd_accuracy(fast.derivatives, fd, fast.theta),
        accuracy_at_fd_rtol=_fd_accuracy(ad.derivatives, fd, fast.theta),
        elasticities_fd=(fd[STEPS[0]] * fast.theta / ad.values[:, None]).ravel().tolist(),
        elasticities_ad=ad.elasticities.ravel().tolist(),
    )
    return out


def compare(sc, model, mode: str, rtol: float) -> list[dict]:
    """Elasticities of :data:`OUTPUTS` from AD (``mode``) and from central differences, both at ``rtol``."""
    tight = _tight(sc, rtol)
    ad = local_sensitivities(tight, PARAMS, OUTPUTS, mode=mode, model=model)
    fd = {rel: central_differences(tight, PARAMS, OUTPUTS, rel, model) for rel in STEPS}
    el = lambda d: d * ad.theta[None, :] / ad.values[:, None]  # noqa: E731
    rows = []
    for i, out in enumerate(OUTPUTS):
        for j, p in enumerate(PARAMS):
            a, f1, f2 = el(ad.derivatives)[i, j], el(fd[STEPS[0]])[i, j], el(fd[STEPS[1]])[i, j]
            rel = abs(a - f1) / abs(f1) if f1 else float("nan")
            ok = abs(f1 - f2) <= 1e-5 * abs(f1)
            rows.append(
                {
                    "output": out,
                    "parameter": p,
                    "ad": a,
                    "fd_1e-4": f1,
                    "fd_2e-4": f2,
                    "rel_diff": rel,
                    "fd_accurate": ok,
                }
            )
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--set", action="append", default=[])
    ap.add_argument("--rtol", type=float, default=1e-9, help="for AD and differences alike (tight: accurate FD)")
    ap.add_argument(
        "--mode",
        choices=("adjoint", "forward"),
        default="adjoint",
        help="for the comparison with differences (the cost is always the adjoint's)",
    )
    ap.add_argument("--cost", action="store_true", help="only the gradient-cost row (gradient_cost)")
    ap.add_argument("--reduction", default="none", help="with --cost: model.reduction")
    ap.add_argument("--quick", action="store_true", help="with --cost: n = 2, t_end = 2 s")
    ap.add_argument("--no-check", action="store_true", help="with --cost: timing only, no differences")
    ap.add_argument("--json")
    args = ap.parse_args()
    if args.cost:
        res = gradient_cost(args.reduction, args.quick, args.rtol, check=not args.no_check)
        print(json.dumps(res, indent=1))
        if args.json:
            with open(args.json, "w") as fh:
                json.dump(res, fh, indent=1)
        return
    sc = load_case("paper-swing").replace(**parse_overrides(["eta=1e-4", *args.set]))
    model = load_model(**sc.model_spec())
    simulate(sc.replace(t_end=0.1), model=model)  # loads and compiles
    _, t_sim = _timed(simulate, sc, model=model)
    fast, t_grad = _timed(local_sensitivities, sc, PARAMS, OUTPUTS[:1], mode="adjoint", model=model)
    rows = compare(sc, model, args.mode, args.rtol)
    print(f"paper-swing {' '.join(['eta=1e-4', *args.set])}: rtol {args.rtol:g} for AD ({args.mode}) and FD")
    print(
        f"{'output':14s} {'parameter':13s} {'elasticity AD':>14s} {'FD 1e-4':>12s} {'FD 2e-4':>12s} "
        f"{'|AD-FD|/|FD|':>13s}"
    )
    for r in rows:
        print(
            f"{r['output']:14s} {r['parameter']:13s} {r['ad']:14.6g} {r['fd_1e-4']:12.6g} {r['fd_2e-4']:12.6g} "
            f"{r['rel_diff']:13.2e}{'' if r['fd_accurate'] else '  (FD inaccurate)'}"
        )
    print(
        f"cost at the case's rtol: one simulation {t_sim:.2f} s; gradient of peak_tension w.r.t. {len(PARAMS)} "
        f"parameters (adjoint, incl. its own forward run) {t_grad:.2f} s = {t_grad / t_sim:.1f} simulations "
        f"({fast.wall_s})"
    )
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"rows": rows, "t_sim_s": t_sim, "t_grad_s": t_grad, "wall": fast.wall_s}, fh, indent=1)


if __name__ == "__main__":
    main()
