"""Motion design: an optimum known in closed form, the replay of an exported optimum, and refused goals."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import casadi as ca
import numpy as np
import pytest
from scipy.linalg import expm

import cableswing as cs
from cableswing.analysis.actuator_chain import shortest_time, solve_chain
from cableswing.analysis.dense_replay import ACCEPT, solve_within_limits
from cableswing.analysis.motion_ocp import (
    OptimizationError,
    Problem,
    Sample,
    interval_function,
    simulate_intervals,
    solve,
)
from cableswing.config.checks import ProfileError, ScenarioError
from cableswing.config.goals import GoalSolverSection, Limits, goal_from_dict
from cableswing.config.profiles import Spliced
from cableswing.core.motion_plant import Plant

OMEGA, K = 2 * math.pi * 1.3, 1.0e4  # the single mode: 1.3 Hz, spring stiffness N/m (unit mass)


def single_mode(omega: float = OMEGA) -> Plant:
    """x'' = -omega^2 (x - l): a unit mass on a spring whose other end the actuator moves; tension k (l - x) + 1e3."""
    x, l, v, a = ca.SX.sym("x", 2), ca.SX.sym("l", 1), ca.SX.sym("v", 1), ca.SX.sym("a", 1)
    ins = [x, l, v, a]
    ode = ca.Function("ode", ins, [ca.vertcat(x[1], -(omega**2) * (x[0] - l))])
    tension = ca.Function("tension", ins, [1e3 + K * (l - x[0])])
    W = np.diag([omega**2, 1.0])  # 1/2 dx^T W dx = the oscillation's energy (unit mass)
    A = np.array([[0.0, 1.0], [-(omega**2), 0.0]])
    return Plant(ode, tension, tension, W, A, np.zeros(2), ("x", "x_dot"), 1)


def exact_states(jerk: np.ndarray, T: float, samples: int = 1, omega: float = OMEGA) -> np.ndarray:
    """The oscillator's states (x, x_dot, l, v, a) under the piecewise-constant jerks from rest, ``samples``
    per interval after t = 0: exact (matrix exponential)."""
    # state (x, x_dot, l, v, a), input the jerk: exact zero-order-hold discretisation
    Ac = np.zeros((6, 6))
    Ac[0, 1], Ac[1, 0], Ac[1, 2] = 1.0, -(omega**2), omega**2
    Ac[2, 3], Ac[3, 4], Ac[4, 5] = 1.0, 1.0, 1.0
    Phi = expm(Ac * T / len(jerk) / samples)
    z, out = np.zeros(6), []
    for j in jerk:
        z[5] = j
        for _ in range(samples):
            z = Phi @ z
            out.append(z[:5].copy())
    return np.array(out)


def exact_end_state(jerk: np.ndarray, T: float) -> np.ndarray:
    """The oscillator's state at T under the piecewise-constant jerks, from rest: exact (matrix exponential)."""
    return exact_states(jerk, T)[-1]


def rest_to_rest(D=0.1, T=1.7, N=24, jerk=50.0) -> Problem:
    s0, s1 = np.zeros((1, 3)), np.array([[D, 0.0, 0.0]])
    lim = Limits(jerk=jerk)
    return Problem(
        single_mode(),
        np.zeros(2),
        s0,
        np.array([D, 0.0]),
        s1,
        T,
        [0],
        [lim],
        intervals=N,
        substeps=8,
        solver=GoalSolverSection(tol=1e-12),
    )


def test_rest_to_rest_single_mode_leaves_no_residual_energy():
    pb = rest_to_rest()
    guess = solve_chain(pb.s_start[0], pb.s_join[0], pb.t_s, pb.intervals, pb.limits[0])[None, :]
    naive = exact_end_state(guess[0], pb.t_s)
    naive_energy = pb.plant.energy(naive[:2] - pb.x_join)
    assert naive_energy > 1e-3 * pb.energy_scale()  # the least-norm jerk rings: the test can fail
    sol = solve(pb, guess)
    assert sol.success
    exact = exact_end_state(sol.jerk[:, 0], pb.t_s)
    np.testing.assert_allclose(exact[2:], [0.1, 0.0, 0.0], atol=1e-12)  # the target reached, l v a
    # the exact residual energy, not the transcription's: RK4 at h = T / 192 errs by ~1e-8 of the motion
    assert pb.plant.energy(exact[:2] - pb.x_join) < 1e-8 * naive_energy
    assert np.abs(sol.jerk).max() <= 50.0 * (1 + 1e-9)


def test_infeasible_tension_limits_report_ipopt_status():
    pb = rest_to_rest()
    pb.tension = (999.0, 1001.0)  # a 0.1 m move needs k * (l - x) ~ 1 kN of spring force
    guess = solve_chain(pb.s_start[0], pb.s_join[0], pb.t_s, pb.intervals, pb.limits[0])[None, :]
    with pytest.raises(OptimizationError, match="status 'Infeasible_Problem_Detected'"):
        solve(pb, guess)


def test_optimum_keeps_its_tension_band_between_the_nodes():
    pb = rest_to_rest(N=8)
    guess = solve_chain(pb.s_start[0], pb.s_join[0], pb.t_s, pb.intervals, pb.limits[0])[None, :]
    free = solve(pb, guess)
    # a band 20 % inside the unconstrained optimum's node tensions: active, so the peaks move between nodes
    pb.tension = (1e3 - 0.8 * (1e3 - free.tension.min()), 1e3 + 0.8 * (free.tension.max() - 1e3))

    def exact_tensions(sol):  # the closed-form motion, 50 samples per interval: nothing shared with CVODES
        z = exact_states(sol.jerk[:, 0], sol.t_s, 50)
        return 1e3 + K * (z[:, 2] - z[:, 0])

    with pytest.raises(OptimizationError, match=r"limits.tension\[0\] on cable 1 broken by [0-9.]+ N at t = "):
        solve_within_limits(pb, guess, ["A"], refinements=0)
    at_nodes = solve(pb, guess)
    assert exact_tensions(at_nodes).min() < pb.tension[0] - 1.0  # constrained at the nodes only: 7.9 N below
    refined, sol, rounds = solve_within_limits(pb, guess, ["A"], refinements=3)
    assert refined.dense and len(rounds) > 1
    ten, slack = exact_tensions(sol), ACCEPT * 1e3  # the margin's scale: the static tension
    assert pb.tension[0] - slack <= ten.min() and ten.max() <= pb.tension[1] + slack
    assert rounds[-1]["worst_margin"]["margin"] >= -slack


def test_robust_optimum_leaves_less_ringing_off_its_frequency():
    pb = rest_to_rest()
    guess = solve_chain(pb.s_start[0], pb.s_join[0], pb.t_s, pb.intervals, pb.limits[0])[None, :]
    plain = solve(pb, guess)
    pb.others = [Sample(single_mode(OMEGA * k), pb.x_join) for k in (0.95, 1.05)]
    robust = solve(pb, guess)

    def ringing(sol, k):  # the exact residual energy on a mode of frequency k * OMEGA: closed form
        z = exact_states(sol.jerk[:, 0], sol.t_s, 1, OMEGA * k)[-1]
        return 0.5 * ((OMEGA * k) ** 2 * (z[0] - 0.1) ** 2 + z[1] ** 2)

    for k in (0.97, 1.03):  # between the sampled models: 3 % off
        assert ringing(robust, k) < 0.1 * ringing(plain, k)
    assert ringing(robust, 1.0) < 1e-6 * pb.energy_scale()  # still (nearly) none on the nominal mode


def start_goal(**changes) -> dict:
    raw = {
        "t_s": 2.0,
        "free": ["A"],
        "target": {"A": {"kind": "sine", "amplitude": 0.2, "frequency": 0.1}, "B": {"kind": "constant"}},
        "limits": {"jerk": 2.0, "stroke": [-0.3, 0.3]},
        "transcription": {"intervals": 10, "substeps": 4},
    }
    for key, value in changes.items():
        section, _, sub = key.partition(".")
        if sub:
            raw.setdefault(section, {})[sub] = value
        else:
            raw[section] = value
    return raw


@pytest.mark.parametrize(
    "changes, message",
    [
        ({"t_s": 0.5, "limits.jerk": 0.5}, r"t_s = 0.5 s is too short for the limits \(limits.jerk binding\)"),
        ({"limits.stroke": [-0.1, 0.1]}, r"target.A.amplitude: the motion spans l in \[-0.2, 0.2\] m, beyond"),
        ({"limits.velocity": 0.05}, r"target.A: its steady motion needs velocity 0.1257, beyond limits.velocity"),
        ({"target": {"C": {"kind": "constant"}}}, r"target.C: the scenario has no actuator 'C'"),
        ({"limts": {}}, r"unknown key 'limts'; did you mean 'limits'"),
        ({"target": {"A": {"kind": "paper"}}}, r"target.A.kind = 'paper'.*allowed values are 'sine', 'constant'"),
        ({"limits.tension": [-1.0, 5e4]}, r"limits.tension = \[-1.0, 50000.0\]: T_min must be >= 0"),
        ({"objective": {"residual": 0.0}}, r"objective: every weight is 0"),
        ({"solver": {"refinements": -1}}, r"solver.refinements = -1: must be an integer from 0 to 20"),
        ({"robust": {"frequency": 0.5}}, r"robust.frequency = 0.5"),
        ({"robust": {"frequencies": 0.02}}, r"unknown key 'robust.frequencies'; did you mean 'robust.frequency'"),
        ({"solver": {"refinements": 2.0}}, r"solver.refinements = 2.0: expected an integer"),
    ],
)
def test_bad_goals_are_refused_before_work(changes, message):
    with pytest.raises(ScenarioError, match=message):  # when built, or by the checks that run() starts with
        cs.Optimization(cs.load_case("paper-swing"), goal=goal_from_dict(start_goal(**changes))).check()


def test_cli_names_an_unknown_goal():
    argv = [sys.executable, "-m", "cableswing.cli", "optimize", "--goal", "paper-swing-strat"]
    r = subprocess.run(argv, capture_output=True, text=True)
    assert r.returncode == 2
    assert "did you mean 'paper-swing-start'" in r.stderr and "Traceback" not in r.stderr


def test_spliced_profile_refuses_rows_that_are_not_one_motion():
    with pytest.raises(ProfileError, match="row 3: l, v do not follow"):
        Spliced(t=(0.0, 1.0), l=(0.0, 0.2), v=(0.0, 0.5), a=(0.0, 1.0), after={"kind": "constant", "value": 0.2})


def test_spliced_profile_refuses_a_before_that_does_not_end_at_its_first_row():
    sine = {"kind": "sine", "amplitude": 0.2, "frequency": 0.1}  # at t = 10 s: l = 0, v = 0.1257 m/s
    rows = {"t": (10.0, 11.0), "l": (0.0, 0.0), "v": (0.0, 0.0), "a": (0.0, 0.0)}
    with pytest.raises(ProfileError, match=r"before: ends at \(l, v, a\) = \[.*0.1256.*\] at t = 10.0 s, but the"):
        Spliced(**rows, after={"kind": "constant"}, before=sine)


def test_exported_optimum_replays_the_optimisers_tensions(tmp_path, monkeypatch):
    """An IPOPT optimisation on paper-swing, then its replay by the simulate path at rtol 1e-10: 22 s in the
    suite, the optimisation being what is exported and replayed."""
    replayed = []
    run = cs.Simulation.run
    monkeypatch.setattr(
        cs.Simulation, "run", lambda sim, *a, **k: replayed.append(sim.scenario.name) or run(sim, *a, **k)
    )
    sc = cs.load_case("paper-swing").replace(t_end=4.0, rtol=1e-10, atol=1e-13)
    opt = cs.Optimization(sc, goal=goal_from_dict(start_goal()))
    res = opt.run()
    sol, pb = res.solution, res.problem
    assert sol.success and sol.residual_J < 1e-6 * pb.energy_scale()
    # the transcription's own error: RK4 at h against h / 2 on the optimum's jerks (Richardson: 16/15 of it)
    F2 = interval_function(pb.plant, pb.plant.n_act, 2 * pb.substeps)
    S = sol.s.reshape(len(sol.times), -1).T
    X2 = simulate_intervals(F2, pb.x_start, S, sol.jerk.T, sol.t_s / pb.intervals)
    ten2 = np.array([np.asarray(pb.plant.tension(X2[:, k], *sol.s[k].T)).ravel() for k in range(len(sol.times))])
    rk_error = 16 / 15 * np.abs(ten2 - sol.tension).max()
    report = res.save(tmp_path / "opt", plots=False)
    assert (tmp_path / "opt" / "optimized.toml").is_file()
    assert replayed == ["paper-swing-goal", "paper-swing"]  # the replay and the reference, both by cs.Simulation
    figures = res.plot(tmp_path / "figures")
    assert figures and all(f.parent == tmp_path / "figures" and f.stat().st_size > 10_000 for f in figures)
    assert report["replay"]["node_tension_difference_N"] <= 1.5 * rk_error + 1e-3
    # the replay is the normal simulate path on the written scenario
    replay = cs.Simulation(cs.load_scenario(tmp_path / "opt" / "optimized.toml")).run().ds
    assert json.loads(replay.attrs["actuation"])["actuators"]["A"]["kind"] == "spliced"


@pytest.mark.parametrize("name", cs.list_goals())
def test_shipped_goals_pass_their_checks_on_paper_swing(name):
    opt = cs.Optimization(cs.load_case("paper-swing"), goal=name)
    # the shortest start the actuators' limits alone allow is below the goal's t_s
    assert 0 < opt.check() <= opt.goal.t_s


@pytest.mark.parametrize("jerk", [2.0, 0.5])
def test_shortest_start_from_a_free_position_is_bang_bang(jerk):
    # from rest anywhere to (v, a) = (V, 0): jerk +J then -J for T/2 each, V = J (T/2)^2, so T = 2 sqrt(V / J)
    V = 0.2 * 2 * math.pi * 0.1
    lim = Limits(jerk=jerk, stroke=(-0.3, 0.3))
    T = shortest_time([0.0, 0.0, 0.0], [0.0, V, 0.0], 30, lim, 10.0, free_l0=True, rel=1e-5)
    assert T == pytest.approx(2 * math.sqrt(V / jerk), rel=1e-4)


def test_building_an_optimization_solves_nothing(monkeypatch):
    import cableswing.optimization as optimization

    def never(*args, **kwargs):
        raise AssertionError("a linear programme was solved")

    for name in ("solve_chain", "shortest_time", "rest_statics", "resolve"):
        monkeypatch.setattr(optimization, name, never)
    # a start-up too short for the jerk limit: the linear programmes find it, in check(), not when built
    opt = cs.Optimization(cs.load_case("paper-swing"), goal=goal_from_dict(start_goal(t_s=0.5, **{"limits.jerk": 0.5})))
    assert opt.actuators.names == ["A", "B"] and opt.actuators.free == ["A"]
    with pytest.raises(AssertionError, match="a linear programme was solved"):
        opt.run()  # run() starts with the checks


def test_run_refuses_an_unreachable_goal_before_ipopt(monkeypatch):
    def never(*args, **kwargs):
        raise AssertionError("IPOPT was called")

    monkeypatch.setattr(ca.Opti, "solve", never)
    opt = cs.Optimization(cs.load_case("paper-swing"), goal=goal_from_dict(start_goal(t_s=0.5, **{"limits.jerk": 0.5})))
    with pytest.raises(ScenarioError, match=r"t_s = 0.5 s is too short for the limits"):
        opt.run()
