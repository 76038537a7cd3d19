"""Local sensitivities of paper-swing: elasticities, agreement with central differences, and their cost.

    .venv/bin/python benchmarks/sensitivity_check.py [--set key=value ...] [--rtol 1e-9] [--json OUT]

Prints, for the peak tension and the peak roll angle, the elasticity with
respect to each parameter from the adjoint sweep (runtime/analysis/local_sensitivity.py) and
from central differences of the same simulation at relative steps 1e-4 and
2e-4 (the pair says whether the difference quotient is itself accurate), and
the cost: wall time of one simulation (compiled, model loaded) against that
of the gradient of one output with respect to all parameters.
"""

from __future__ import annotations

import argparse
import json
import time

from cableswing import load_case, load_model
from cableswing.analysis.local_sensitivity import central_differences, local_sensitivities
from cableswing.config.overrides import parse_overrides
from cableswing.core.pipeline import simulate

PARAMS = ["m_c", "I_xx", "E", "L", "rho", "sheave_m", "joint_radius", "amplitude"]
OUTPUTS = ["peak_tension", "peak_roll"]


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
    ap.add_argument("--json")
    args = ap.parse_args()
    sc = load_case("paper-swing").replace(**parse_overrides(["eta=1e-4", *args.set]))
    model = load_model(**sc.model_spec())
    simulate(sc.replace(t_end=0.1), model=model)  # loads and compiles
    tic = time.perf_counter()
    simulate(sc, model=model)
    t_sim = time.perf_counter() - tic
    tic = time.perf_counter()
    fast = local_sensitivities(sc, PARAMS, OUTPUTS[:1], mode="adjoint", model=model)
    t_grad = time.perf_counter() - tic
    tight = sc.replace(rtol=args.rtol, atol=args.rtol * 1e-3, max_steps=1000000)
    ad = local_sensitivities(tight, PARAMS, OUTPUTS, mode=args.mode, model=model)
    fd = {rel: central_differences(tight, PARAMS, OUTPUTS, rel, model) for rel in (1e-4, 2e-4)}
    el = lambda d: d * ad.theta[None, :] / ad.values[:, None]  # noqa: E731
    rows = []
    print(f"paper-swing {' '.join(['eta=1e-4', *args.set])}: rtol {args.rtol:g} for AD ({args.mode}) and FD")
    print(
        f"{'output':14s} {'parameter':13s} {'elasticity AD':>14s} {'FD 1e-4':>12s} {'FD 2e-4':>12s} "
        f"{'|AD-FD|/|FD|':>13s}"
    )
    for i, out in enumerate(OUTPUTS):
        for j, p in enumerate(PARAMS):
            a, f1, f2 = el(ad.derivatives)[i, j], el(fd[1e-4])[i, j], el(fd[2e-4])[i, j]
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
                    "fd_accurate": bool(ok),
                }
            )
            print(f"{out:14s} {p:13s} {a:14.6g} {f1:12.6g} {f2:12.6g} {rel:13.2e}{'' if ok else '  (FD inaccurate)'}")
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
