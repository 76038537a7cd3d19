"""Goals that cannot be met, or ask for nothing, refused before IPOPT: from the command line and from Python.

Every case runs with CasADi's ``Opti.solve`` replaced by a guard, so a refusal that came from IPOPT (or
any case that reached it) fails the test instead of passing late: the guard, not a timing, says that no
optimisation ran.
"""

from __future__ import annotations

import math
import subprocess
import sys
from importlib import resources

import casadi as ca
import pytest

import cableswing as cs
from cableswing.config.checks import ScenarioError
from cableswing.config.goals import GoalSolverSection, goal_from_dict, load_goal
from tests.test_optimize import start_goal

GOAL = "paper-swing-start-coarse"
GUARDED_CLI = """
import sys, casadi
def never(*args, **kwargs):
    sys.stderr.write("IPOPT was called\\n")
    sys.exit(99)
casadi.Opti.solve = never
from cableswing.cli import main
sys.exit(main(sys.argv[1:]))
"""
SHAPED_A = {
    "cables": [1, 2],
    "kind": "shaped",
    "shaper": "zvd",
    "frequencies": "modes",
    "base": {"kind": "sine", "amplitude": 0.2, "frequency": 0.1},
}


@pytest.fixture
def no_ipopt(monkeypatch):
    def never(*args, **kwargs):
        raise AssertionError("IPOPT was called")

    monkeypatch.setattr(ca.Opti, "solve", never)


def optimize_cli(tmp_path, *args) -> subprocess.CompletedProcess:
    argv = [sys.executable, "-c", GUARDED_CLI, "optimize", "--case", "paper-swing", "--no-plots"]
    return subprocess.run([*argv, "--out", str(tmp_path / "out"), *args], capture_output=True, text=True, cwd=tmp_path)


def assert_refused(r: subprocess.CompletedProcess, tmp_path, *phrases) -> None:
    assert r.returncode == 2, r.stderr
    assert "Traceback" not in r.stderr and "IPOPT was called" not in r.stderr
    for phrase in phrases:
        assert phrase in r.stderr
    assert not (tmp_path / "out").exists()


def shipped_goal_text(name: str = GOAL) -> str:
    return (resources.files("cableswing.config") / "goals" / f"{name}.toml").read_text()


def goal_file(tmp_path, text: str, name: str = "goal.toml") -> str:
    path = tmp_path / name
    path.write_text(text)
    return str(path)


def coarse_goal(**changes) -> dict:
    """paper-swing-start-coarse as a table, with ``section.key`` changes."""
    return start_goal(**{"free_start": True, **changes})


def test_the_guard_sees_a_goal_that_reaches_ipopt(tmp_path):
    r = optimize_cli(tmp_path, "--goal", GOAL, "--set", "t_end=3")
    assert r.returncode == 99 and "IPOPT was called" in r.stderr


def test_t_end_within_the_start_up_is_refused(tmp_path):
    r = optimize_cli(tmp_path, "--goal", GOAL, "--set", "t_end=1")
    assert_refused(r, tmp_path, "t_end = 1 s", "t_end > the goal's t_s = 2 s")


def test_tension_band_beyond_the_static_tension_is_refused(tmp_path):
    static = cs.Simulation(cs.load_case("paper-swing")).statics().tension  # the full model's own statics
    text = shipped_goal_text()
    text = text.replace("stroke = [-0.3, 0.3]", "stroke = [-0.3, 0.3]\ntension = [1e6, 2e6]")
    r = optimize_cli(tmp_path, "--goal", goal_file(tmp_path, text))
    assert_refused(r, tmp_path, "limits.tension = [1e+06, 2e+06] N", "at rest in static equilibrium", "T_min <=")
    for T in static:
        assert f"{T:.6g}" in r.stderr


@pytest.mark.parametrize("free_start", [False, True])
def test_a_band_holding_the_static_tension_is_kept_and_one_beside_it_refused(no_ipopt, free_start):
    sc = cs.load_case("paper-swing")
    T = float(max(cs.Simulation(sc).statics().tension))
    goal = coarse_goal(free_start=free_start, **{"limits.tension": [0.999 * T, 1.001 * T]})
    assert cs.Optimization(sc, goal=goal_from_dict(goal)).check() > 0
    goal = coarse_goal(free_start=free_start, **{"limits.tension": [1.01 * T, 2 * T]})
    with pytest.raises(ScenarioError, match=r"limits.tension = \[.*\] N: no motion meets it"):
        cs.Optimization(sc, goal=goal_from_dict(goal)).check()


def test_an_empty_goal_is_refused(tmp_path):
    r = optimize_cli(tmp_path, "--goal", goal_file(tmp_path, "t_s = 2.0\n"))
    assert_refused(r, tmp_path, "the goal asks for nothing", "[target.NAME]", "[start.NAME]")


@pytest.mark.parametrize(
    "changes, asks_for_something",
    [
        ({"target": {"A": {"kind": "constant", "value": 0.0}}}, False),
        ({"target": {"A": {"kind": "sine", "amplitude": 0.0, "frequency": 0.1}}}, False),
        ({"target": {"A": {"kind": "constant", "value": 0.1}}, "free_start": False}, True),
        ({"target": {"A": {"kind": "constant", "value": 0.1}}}, False),  # free_start: it starts there
    ],
)
def test_a_goal_to_stay_still_asks_for_nothing(no_ipopt, changes, asks_for_something):
    goal = goal_from_dict(coarse_goal(**changes))
    if asks_for_something:
        cs.Optimization(cs.load_case("paper-swing"), goal=goal)
    else:
        with pytest.raises(ScenarioError, match="the goal asks for nothing"):
            cs.Optimization(cs.load_case("paper-swing"), goal=goal)


def test_a_vanishing_start_up_time_is_refused_from_the_cli(tmp_path):
    text = shipped_goal_text().replace("t_s = 2.0", "t_s = 1e-300")
    r = optimize_cli(tmp_path, "--goal", goal_file(tmp_path, text))
    assert_refused(r, tmp_path, "t_s = 1e-300 s is too short for the limits", "needs at least")


@pytest.mark.parametrize("t_s", [1e-300, 1e-12, 0.01])
def test_a_start_up_too_short_names_the_bang_bang_time(no_ipopt, t_s):
    # from rest anywhere to the sine's (v, a) = (V, 0) at l = 0: jerk +J then -J, T = 2 sqrt(V / J)
    V, J = 0.2 * 2 * math.pi * 0.1, 2.0
    with pytest.raises(ScenarioError, match=rf"t_s = {t_s:g} s is too short") as info:
        cs.Optimization(cs.load_case("paper-swing"), goal=goal_from_dict(coarse_goal(t_s=t_s))).check()
    needed = float(str(info.value).split("needs at least ")[1].split(" s")[0])
    assert needed == pytest.approx(2 * math.sqrt(V / J), rel=2e-3)  # bisection to 1e-3, N = 10 nodes


def test_a_transcription_too_large_is_refused_from_the_cli(tmp_path):
    text = shipped_goal_text()
    text = text.replace("intervals = 10", "intervals = 100000")
    r = optimize_cli(tmp_path, "--goal", goal_file(tmp_path, text))
    assert_refused(r, tmp_path, "transcription.intervals = 100000", "from 2 to 1000")


@pytest.mark.parametrize(
    "changes, message",
    [
        ({"transcription.substeps": 10**6}, r"transcription.substeps = 1000000: must be an integer from 1 to 100"),
        ({"solver": {"max_iter": 10**12}}, r"solver.max_iter = 1000000000000: must be an integer from 1 to"),
        ({"inner": {"basis": "enrched"}}, r"inner.basis = 'enrched' \(did you mean 'enriched'\?\)"),
        ({"inner": {"n": 0}}, r"inner.n = 0: must be an integer from 1"),
        ({"free": ["A", "A"]}, r"free\[1\] = 'A': listed twice"),
        ({"t_s": math.nan}, r"t_s = nan: must be a finite number"),
        ({"limits.jerk": math.inf}, r"limits.jerk = inf: must be a finite number"),
        ({"objective": {"residual": -1.0}}, r"objective.residual = -1.0: must be >= 0"),
    ],
)
def test_hostile_goals_are_refused_before_work(no_ipopt, changes, message):
    with pytest.raises(ScenarioError, match=message):
        cs.Optimization(cs.load_case("paper-swing"), goal=goal_from_dict(coarse_goal(**changes)))


def test_a_fixed_start_outside_the_stroke_is_refused(no_ipopt):
    sc = cs.load_case("paper-swing").replace(**{"actuators.A": {"cables": [1, 2], "kind": "constant", "value": 0.5}})
    with pytest.raises(ScenarioError, match=r"actuators.A: it starts at l\(0\) = 0.5 m, outside limits.stroke"):
        cs.Optimization(sc, goal=goal_from_dict(coarse_goal(free_start=False)))


def test_a_shaper_tuned_to_modes_is_filled_in_as_simulation_does(no_ipopt):
    sc = cs.load_case("paper-swing").replace(**{"actuators.A": SHAPED_A})
    opt = cs.Optimization(sc, goal=GOAL)
    tuned = cs.Simulation(sc).scenario.actuators["A"]["frequencies"]
    assert opt.scenario.actuators["A"]["frequencies"] == tuned
    assert len(tuned) == 2 and all(f > 0 for f in tuned)


@pytest.mark.parametrize("weight", [1e-300, 1e300])
def test_the_scale_of_the_weights_leaves_the_optimum_alone(weight):
    # only their ratios define the optimum: at weight 1 the coarse start leaves 5e-10 of the start gap's energy
    goal = goal_from_dict(coarse_goal(objective={"residual": weight}))
    res = cs.Optimization(cs.load_case("paper-swing").replace(t_end=3.0), goal=goal).run()
    assert res.solution.success
    assert res.solution.residual_J < 1e-6 * res.problem.energy_scale()


def test_a_stop_whose_swing_misses_the_tension_band_is_refused_before_ipopt(no_ipopt, tmp_path):
    text = shipped_goal_text("paper-swing-stop").replace("tension = [0.0, 1.0e5]", "tension = [1e6, 2e6]")
    opt = cs.Optimization(cs.load_case("paper-swing"), goal=goal_file(tmp_path, text))
    with pytest.raises(ScenarioError, match=r"limits.tension = \[1e\+06, 2e\+06\] N: .* swings under \[start.A\]"):
        opt.run()  # the tensions at t = 0 are known once the start's swing is


def test_a_goal_file_that_is_not_text_is_refused(tmp_path):
    path = tmp_path / "goal.toml"
    path.write_bytes(b"t_s = 2.0\n\xff\xfe\n")
    r = optimize_cli(tmp_path, "--goal", str(path))
    assert_refused(r, tmp_path, f"goal file {str(path)!r}: not UTF-8 text (byte 10)")


def test_a_start_swing_and_a_free_start_exclude_each_other():
    with pytest.raises(ScenarioError, match=r"free_start = true: the platform starts at rest, but \[start.A\]"):
        goal_from_dict(coarse_goal(start={"A": {"kind": "sine", "amplitude": 0.2, "frequency": 0.1}}))


@pytest.mark.parametrize(
    "changes, message",
    [
        ({"hessian": "exakt"}, r"solver.hessian = 'exakt' \(did you mean 'exact'\?\): allowed values are"),
        ({"tol": 0}, r"solver.tol = 0.0: must be > 0"),
        ({"max_iter": 0}, r"solver.max_iter = 0: must be an integer from 1 to"),
    ],
)
def test_the_solver_section_checks_its_values_when_built_in_python(changes, message):
    with pytest.raises(ScenarioError, match=message):
        GoalSolverSection(**changes)


def test_a_goal_without_a_solver_table_gets_the_sections_defaults():
    solver = load_goal(GOAL).solver  # the shipped goal has no [solver]
    assert solver == GoalSolverSection() and solver.ipopt_options()["ipopt.hessian_approximation"] == "exact"
    tuned = goal_from_dict(coarse_goal(solver={"tol": 1e-6})).solver
    assert (tuned.tol, tuned.max_iter) == (1e-6, GoalSolverSection().max_iter)
