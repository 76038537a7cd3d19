#!/usr/bin/env python3
"""Direct collocation against the motion design's multiple shooting, on one goal and one plant.

    .venv/bin/python benchmarks/collocation_vs_shooting.py --out results/collocation

The problem: paper-swing-start from the l(0) its free-start optimum chose (so that both transcriptions
start from the same given state), the limits at the nodes, both from the actuators' least-norm jerks with
the plant's response (shooting) or at rest (collocation). Multiple shooting is motion_ocp.solve (N = 30
intervals, 6 RK4 substeps each, IPOPT's exact Hessian). Direct collocation
is built here on the same problem (its plant, start, steady swing to join, limits at the nodes, the same
piecewise-constant jerks): each of the N intervals split into ``--elements`` elements, each a Radau IIA
polynomial of degree ``--degree`` whose stage states are NLP variables, the collocation equations
constraints. Both optima are replayed by CVODES (analysis/dense_replay.py): the residual energy there is
what either transcription's error leaves. Writes ``collocation-<elements>x<degree>.json`` into ``--out``.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import time
from pathlib import Path
from types import SimpleNamespace

import casadi as ca
import numpy as np

import cableswing as cs
from cableswing.analysis.actuator_chain import node_states, solve_chain
from cableswing.analysis.dense_replay import dense_replay
from cableswing.analysis.motion_ocp import chain_function, solve

GOAL = "paper-swing-start"


def collocate(pb, elements: int, degree: int) -> dict:
    """Direct collocation of problem ``pb`` (motion_ocp.Problem, fixed start): its optimum and IPOPT's facts."""
    plant, N, n_act = pb.plant, pb.intervals, pb.plant.n_act
    tau = np.append(0.0, ca.collocation_points(degree, "radau"))
    C, D = np.zeros((degree + 1, degree + 1)), np.zeros(degree + 1)
    for j in range(degree + 1):  # Lagrange basis on tau: derivative matrix C and end weights D
        p = np.poly1d([1.0])
        for r in range(degree + 1):
            if r != j:
                p *= np.poly1d([1.0, -tau[r]]) / (tau[j] - tau[r])
        D[j] = p(1.0)
        dp = np.polyder(p)
        C[j] = [dp(t) for t in tau]
    opti = ca.Opti()
    jl = pb.limits[pb.free[0]].jerk
    U = opti.variable(len(pb.free), N)
    rows = {i: k for k, i in enumerate(pb.free)}
    jerk = ca.vertcat(*[jl * U[rows[i], :] if i in rows else ca.DM.zeros(1, N) for i in range(n_act)])
    h = pb.t_s / N
    S = opti.variable(3 * n_act, N + 1)
    opti.subject_to(ca.vec(S[:, 1:] - chain_function(n_act).map(N)(S[:, :N], jerk, ca.repmat(h, 1, N))) == 0)
    opti.subject_to(S[:, 0] == ca.DM(pb.s_start.ravel()))
    opti.subject_to(S[:, N] == ca.DM(pb.s_join.ravel()))
    scale = np.maximum(np.abs(pb.x_join - plant.x_static), np.abs(pb.x_start - plant.x_static)) + 1e-3
    he = h / elements
    xk = ca.DM(pb.x_start)
    nodes = [xk]
    for k in range(N):
        l0, v0, a0, jk = S[0::3, k], S[1::3, k], S[2::3, k], jerk[:, k]
        for e in range(elements):
            Xc = [ca.DM(plant.x_static) + ca.diag(ca.DM(scale)) @ opti.variable(plant.n_x) for _ in range(degree)]
            Z = [xk, *Xc]
            for j in range(1, degree + 1):
                t = e * he + tau[j] * he
                lva = (l0 + v0 * t + a0 * t**2 / 2 + jk * t**3 / 6, v0 + a0 * t + jk * t**2 / 2, a0 + jk * t)
                dz = sum(C[r][j] * Z[r] for r in range(degree + 1))
                opti.subject_to((dz - he * plant.ode(Z[j], *lva)) / ca.DM(scale) == 0)
            xk = sum(D[r] * Z[r] for r in range(degree + 1))
        nodes.append(xk)
    X = ca.horzcat(*nodes)
    lam = plant.tension.map(N + 1)(X, S[0::3, :], S[1::3, :], S[2::3, :])
    T_ref = float(np.abs(np.asarray(plant.tension(pb.x_start, *pb.s_start.T))).max())
    opti.subject_to(opti.bounded(-1, ca.vec(U), 1))
    opti.subject_to(opti.bounded(pb.tension[0] / T_ref, ca.vec(lam) / T_ref, pb.tension[1] / T_ref))
    lim = pb.limits[pb.free[0]]
    opti.subject_to(opti.bounded(lim.stroke[0], ca.vec(S[0::3, :]), lim.stroke[1]))
    # the guess as the shooting's: the actuators' least-norm motion to the target; the states at rest
    jg = np.array([solve_chain(pb.s_start[i], pb.s_join[i], pb.t_s, N, pb.limits[i]) for i in pb.free])
    opti.set_initial(U, jg / jl)
    full = np.zeros((n_act, N))
    full[pb.free] = jg
    opti.set_initial(S, np.vstack([node_states(pb.s_start[i], full[i], h).T for i in range(n_act)]))
    dx = X[:, N] - ca.DM(pb.x_join)
    opti.minimize(0.5 * ca.bilin(ca.DM(plant.W), dx, dx) / pb.energy_scale())
    opti.solver("ipopt", {"ipopt.tol": pb.solver.tol, "ipopt.print_level": 0, "print_time": False})
    print(f"collocation NLP built: {opti.nx} variables, {opti.ng} constraints", flush=True)
    t0 = time.perf_counter()
    sol = opti.solve()
    wall = time.perf_counter() - t0
    stats = opti.stats()
    s = np.asarray(sol.value(S)).T.reshape(N + 1, n_act, 3)
    x = np.asarray(sol.value(X)).T
    out = SimpleNamespace(t_s=pb.t_s, x=x, s=s, jerk=np.asarray(sol.value(jerk)).reshape(n_act, N).T)
    rep = dense_replay(pb, out)
    return {
        "elements_per_interval": elements,
        "degree": degree,
        "nlp_variables": int(opti.nx),
        "status": stats["return_status"],
        "iterations": int(stats["iter_count"]),
        "ipopt_wall_s": wall,
        "objective": float(sol.value(opti.f)),
        "residual_J_transcription": pb.plant.energy(x[-1] - pb.x_join),
        "residual_J_cvodes": rep.residual_J,
        "tension_range_N": [float(rep.tension.min()), float(rep.tension.max())],
    }


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default="results/collocation")
    ap.add_argument("--elements", type=int, default=1)
    ap.add_argument("--degree", type=int, default=3)
    args = ap.parse_args()
    res = cs.Optimization(cs.load_case("paper-swing"), goal=GOAL).run()
    # both transcriptions from the same fixed start, the free-start optimum's l(0), limits at the nodes
    pb = dataclasses.replace(
        res.problem, s_start=res.solution.s[0], x_start=res.solution.x[0], free_start=False, dense=False, backoff={}
    )
    N = pb.intervals
    guess = np.array(
        [
            solve_chain(pb.s_start[i], pb.s_join[i], pb.t_s, N, pb.limits[i]) if i in pb.free else np.zeros(N)
            for i in range(pb.plant.n_act)
        ]
    )
    t0 = time.perf_counter()
    sol = solve(pb, guess)
    rep = dense_replay(pb, sol)
    shooting = {
        "intervals": N,
        "substeps": pb.substeps,
        "nlp_variables": None,
        "status": sol.status,
        "iterations": sol.iterations,
        "ipopt_wall_s": sol.wall_s,
        "wall_s": time.perf_counter() - t0,
        "objective": sol.objective,
        "residual_J_transcription": sol.residual_J,
        "residual_J_cvodes": rep.residual_J,
        "tension_range_N": [float(rep.tension.min()), float(rep.tension.max())],
    }
    print(f"shooting: {json.dumps(shooting)}", flush=True)
    colloc = collocate(pb, args.elements, args.degree)
    result = {"goal": f"{GOAL} from l(0) = {pb.s_start[0, 0]:.6g} m", "shooting": shooting, "collocation": colloc}
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / f"collocation-{args.elements}x{args.degree}.json").write_text(json.dumps(result, indent=1))
    print(json.dumps(result, indent=1))


if __name__ == "__main__":
    main()
