"""Scenarios: defaults, cases, validation messages, parameter vector, overrides, TOML round trip."""

import dataclasses
import json
import math

import numpy as np
import pytest

import cableswing
from cableswing import ScenarioError, list_cases, load, load_case, load_scenario, scenario_from_dict
from cableswing.config.actuation import fig9_actuation, paper_actuation
from cableswing.config.model_section import default_joints
from cableswing.config.overrides import apply_overrides, parse_value
from cableswing.config.parameters import parameter_vector


def build(**sections):
    return scenario_from_dict(sections)


# -- defaults and cases --------------------------------------------------------


def test_defaults_are_the_papers():
    sc = scenario_from_dict({})
    m = sc.model
    # the basis and n that reach the converged tensions soonest (model_section.DEFAULT_N), not the paper's
    assert (m.n, m.basis, m.constraint, m.cables, m.reduction) == (1, "enriched", "linear", 4, "none")
    assert scenario_from_dict({"model": {"basis": "paper"}}).model.n == 10  # the paper's n with its basis
    assert m.E == 1.2e11 and m.A == 2.01e-4 and m.rho == 0.9753 and m.L == 7.19
    assert m.m_c == 1.2e4 and m.g == 10.0 and m.eta == 0.0
    assert np.allclose(sc.model.inertia, np.diag([1.48e5, 1.48e5, 8e3]))
    assert sc.model.sheave_positions() == [[2.0, 4.8, 5.42]] * 4 and sc.model.sheave_masses() == [[10.0] * 3] * 4
    a = 2.07 / math.sqrt(2)
    assert np.allclose(sc.model.joint_positions, [[a, a, 0], [-a, a, 0], [-a, -a, 0], [a, -a, 0]], rtol=1e-15, atol=0)
    assert sc.t_end == 20.0
    assert sc.to_dict()["solver"] == {
        "method": "ode",
        "rtol": 1e-6,
        "atol": 1e-9,
        "dt": 0.01,
        "start": "impulsive",
        "start_period": 0.0,
        "on_slack": "error",
        "max_steps": 100000,
        "max_step": 0.0,
        "scheme": "auto",
        "compiled": True,
        "baumgarte_w": 20.0,
        "baumgarte_zeta": 1.0,
        "max_samples": 1000000,
        "integrator": "auto",
    }
    assert sc.actuators == paper_actuation().config()
    assert (sc.output.dir, sc.output.plots) == ("results/scenario", True)


def test_cases():
    assert list_cases() == ["deep-shaft-stage", "koepe-hoist", "paper-fig9", "paper-swing"]
    swing = load_case("paper-swing")
    defaults = scenario_from_dict({}, name="paper-swing")
    # the case file spells out every default but the basis (and so n): it keeps the paper's model
    assert (swing.model.basis, swing.model.n) == ("paper", 10)
    assert swing.model == dataclasses.replace(defaults.model, basis="paper", n=10)
    assert swing.solver == defaults.solver
    assert swing.actuators == defaults.actuators and swing.t_end == 20.0
    assert swing.output.dir == "results/paper-swing"
    fig9 = load_case("paper-fig9")
    assert fig9.actuators == fig9_actuation().config() and fig9.t_end == 20.0
    assert fig9.model == swing.model  # the paper's rig and model
    l, v, _ = fig9.actuation().evaluate([0.5])
    assert np.allclose(l, 0.01) and fig9.actuation().breakpoints(20.0) == ()
    assert load("paper-fig9") == fig9
    with pytest.raises(ScenarioError, match="did you mean 'paper-swing'"):
        load_case("paper-swnig")


def test_model_spec_and_sheaves():
    sc = build(model={"n": 6, "basis": "enriched", "sheave_s": [[2.0], [2.0, 3.0], [1.0, 2.0, 3.0], [4.0]]})
    assert sc.model.sheaves == (1, 2, 3, 1)
    assert sc.model_spec() == {"n": 6, "basis": "enriched", "constraint": "linear", "sheaves": (1, 2, 3, 1)}
    assert sc.model.sheave_masses() == [[10.0], [10.0, 10.0], [10.0] * 3, [10.0]]


def test_default_joints_other_m():
    j = np.array(default_joints(6, 1.0))
    assert np.allclose(np.hypot(j[:, 0], j[:, 1]), 1.0)
    assert np.degrees(np.arctan2(j[0, 1], j[0, 0])) == pytest.approx(45.0)
    assert np.degrees(np.arctan2(j[1, 1], j[1, 0])) == pytest.approx(105.0)


# -- validation ----------------------------------------------------------------


@pytest.mark.parametrize(
    "sections, fragments",
    [
        ({"model": {"rhoo": 1.0}}, ["model.rhoo", "did you mean 'model.rho'"]),
        ({"solvr": {}}, ["'solvr'", "'solver'"]),
        ({"solver": {"rtoll": 1e-6}}, ["solver.rtoll", "solver.rtol"]),
        ({"output": {"plot": True}}, ["output.plot", "output.plots"]),
        ({"model": {"n": 0}}, ["model.n = 0", "from 1 to 1000"]),
        ({"model": {"n": 2.5}}, ["model.n = 2.5", "integer"]),
        ({"model": {"L": -1.0}}, ["model.L = -1.0", "> 0"]),
        ({"model": {"m_c": 0}}, ["model.m_c = 0", "> 0"]),
        ({"model": {"E": float("inf")}}, ["model.E", "finite"]),
        ({"model": {"rho": "heavy"}}, ["model.rho", "'heavy'", "expected a number"]),
        ({"model": {"eta": -1e-4}}, ["model.eta", ">= 0"]),
        ({"model": {"L": [7.0, 7.1]}}, ["model.L", "list of 4", "got 2"]),
        ({"model": {"sheave_s": [2.0, 1.0, 5.0]}}, ["model.sheave_s", "strictly increasing"]),
        ({"model": {"sheave_s": [2.0, 4.8, 7.5]}}, ["model.sheave_s", "(0, L) = (0, 7.19)"]),
        ({"model": {"sheave_s": [0.0, 4.8, 5.0]}}, ["model.sheave_s", "(0, L)"]),
        ({"model": {"sheaves_per_cable": 2}}, ["model.sheave_s", "2 sheaves", "3 entries"]),
        ({"model": {"I_c": [[1.0, 2.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]}}, ["model.I_c", "symmetric"]),
        ({"model": {"I_c": [[1.0, 2.0, 0.0], [2.0, 1.0, 0.0], [0.0, 0.0, 1.0]]}}, ["model.I_c", "positive definite"]),
        ({"model": {"I_c": [1.0, -1.0, 1.0]}}, ["model.I_c[1]", "> 0"]),
        ({"model": {"joints": [[0, 0, 0]]}}, ["model.joints", "4"]),
        ({"model": {"basis": "legendre"}}, ["model.basis = 'legendre'", "'paper', 'enriched'"]),
        (
            {"model": {"constraint": "exact"}, "solver": {"method": "ode"}},
            ["model.constraint = 'exact' with solver.method = 'ode' is not a solver path", "solver.method = 'dae'"],
        ),
        ({"model": {"cables": 3}}, ["actuators", "even"]),
        ({"solver": {"dt": 0.0}}, ["solver.dt = 0.0", "> 0"]),
        ({"solver": {"start": "cold"}}, ["solver.start = 'cold'", "'impulsive', 'translate', 'periodic'"]),
        ({"solver": {"start_period": 10.0}}, ["solver.start_period = 10.0 s with solver.start = 'impulsive'"]),
        ({"solver": {"start": "periodic"}}, ["solver.start_period = 0.0 s", "0 < start_period <= t_end = 20 s"]),
        ({"solver": {"start": "periodic", "start_period": -1.0}}, ["solver.start_period = -1.0", ">= 0"]),
        (
            {
                "solver": {"start": "periodic", "start_period": 5.0},
                "actuators": {
                    "A": {"cables": [1, 2], "kind": "sine", "amplitude": 0.2, "frequency": 0.1},
                    "B": {"cables": [3, 4], "kind": "constant"},
                },
            },
            [
                "solver.start_period = 5 s: the actuation is not periodic",
                "cable 1's v is 0.125664 at t = 0 and -0.125664 at t = 5 s",
            ],
        ),
        (
            {"solver": {"start": "periodic", "start_period": 10.0}},
            ["solver.start_period = 10 s: the actuation is not periodic", "cable 1's"],
        ),
        ({"t_end": -1}, ["t_end = -1", "> 0"]),
        (
            {"actuators": {"A": {"cables": [1, 2], "kind": "paper", "amplitde": 1.0}}},
            ["actuators.A.amplitde", "actuators.A.amplitude"],
        ),
        ({"actuators": {"A": {"cables": [1, 2], "kind": "paper"}}}, ["[3, 4]", "constant"]),
    ],
)
def test_errors_name_the_key(sections, fragments):
    with pytest.raises(ScenarioError) as err:
        scenario_from_dict(sections)
    for fragment in fragments:
        assert fragment in str(err.value)


def test_scenario_error_is_value_error():
    assert issubclass(ScenarioError, ValueError)


def _entries(*quantities):
    return [{"quantity": q} for q in quantities]


def test_full_inertia_tensor_accepted():
    sc = build(model={"I_c": [[1.5e5, 100.0, -200.0], [100.0, 1.4e5, 50.0], [-200.0, 50.0, 8e3]]})
    p = parameter_vector(sc.model, _entries("I_xy", "I_xz", "I_yz", "I_xx", "I_yy", "I_zz"), strict=False)
    assert p.tolist() == [100.0, -200.0, 50.0, 1.5e5, 1.4e5, 8e3]


# -- parameter vector ------------------------------------------------------------


def test_parameter_values_follow_the_manifest(models):
    """Every model parameter maps to the scenario value its manifest entry names, in the manifest's order."""
    sc = build(
        model={
            "cables": 2,
            "L": [7.0, 7.5],
            "sheave_s": [[2.0, 4.0], [3.0]],
            "sheave_m": [[1.0, 2.0], [3.0]],
            "joints": [[1.0, 0.5, -0.1], [-1.0, -0.5, 0.2]],
            "eta": [1e-4, 2e-4],
        }
    )
    entries = [{"quantity": q} for q in ("g", "m_c", "I_xx", "I_yy", "I_zz", "I_xy", "I_xz", "I_yz")]
    for i, ns in ((1, 2), (2, 1)):
        entries += [{"quantity": q, "cable": i} for q in ("rho", "L", "E", "A", "eta", "joint_x", "joint_y", "joint_z")]
        entries += [
            {"quantity": q, "cable": i, "sheave": j} for q in ("sheave_s", "sheave_m") for j in range(1, ns + 1)
        ]
    expected = [
        10.0,
        1.2e4,
        1.48e5,
        1.48e5,
        8e3,
        0.0,
        0.0,
        0.0,
        0.9753,
        7.0,
        1.2e11,
        2.01e-4,
        1e-4,
        1.0,
        0.5,
        -0.1,
        2.0,
        4.0,
        1.0,
        2.0,
        0.9753,
        7.5,
        1.2e11,
        2.01e-4,
        2e-4,
        -1.0,
        -0.5,
        0.2,
        3.0,
        3.0,
    ]
    assert sc.parameter_values(entries).tolist() == expected
    assert sc.parameter_values(entries[::-1]).tolist() == expected[::-1]
    model = models(2, "paper", "linear", (3, 3, 3, 3))
    values = load_case("paper-swing").parameter_values(model.parameters)
    by_name = dict(zip(model.p_names, values))
    assert (by_name["L_3"], by_name["sheave_s_2_3"], by_name["joint_y_4"]) == (7.19, 5.42, -2.07 / math.sqrt(2))


def test_parameter_values_errors(models):
    sc = load_case("paper-swing")
    with pytest.raises(ScenarioError, match="sheave 4"):
        parameter_vector(sc.model, [{"quantity": "sheave_s", "cable": 1, "sheave": 4}], strict=False)
    with pytest.raises(ScenarioError, match="another topology"):
        sc.parameter_values(models(2, "paper", "linear", (1, 1)).parameters)
    with pytest.raises(ScenarioError, match="did you mean 'rho'"):
        parameter_vector(sc.model, [{"quantity": "rhoo", "cable": 1}], strict=False)


# -- overrides -------------------------------------------------------------------


def test_overrides_from_the_brief():
    sc = load_case("paper-swing").replace(
        n=10,
        basis="enriched",
        eta=0.0001,
        solver="dae",
        rtol=1e-08,
        t_end=5,
        m_c=13000,
        E=130000000000.0,
        L=[7.0, 7.1, 7.2, 7.3],
        amplitude=0.3,
    )
    assert sc.model.basis == "enriched" and sc.model.eta == 1e-4 and sc.model.m_c == 13000.0
    assert sc.model.E == 1.3e11 and sc.model.per_cable("L") == [7.0, 7.1, 7.2, 7.3]
    assert sc.solver.method == "dae" and sc.solver.rtol == 1e-8 and sc.t_end == 5.0
    assert sc.actuators["A"]["amplitude"] == 0.3 and "amplitude" not in sc.actuators["B"]
    assert parameter_vector(sc.model, [{"quantity": "L", "cable": 4}], strict=False).tolist() == [7.3]


def test_overrides_dotted_and_order_free():
    base = load_case("paper-swing")
    sc = base.replace(
        solver="dae",
        dt=0.05,
        **{"model.constraint": "exact", "model.n": 3, "actuators.A.t_start": 2, "output.plots": False},
    )
    assert sc.model.constraint == "exact" and sc.model.n == 3 and sc.actuators["A"]["t_start"] == 2.0
    assert sc.output.plots is False and sc.solver.dt == 0.05
    assert base.model.n == 10  # the original is untouched
    sc = base.replace(**{"actuators.B.kind": "sine", "actuators.B.amplitude": 0.01, "actuators.B.frequency": 1})
    assert sc.actuators["B"] == {
        "cables": [3, 4],
        "kind": "sine",
        "amplitude": 0.01,
        "frequency": 1.0,
        "phase": 0.0,
        "offset": 0.0,
    }


def test_overrides_on_grouped_case():
    fig9 = load_case("paper-fig9")
    assert all(cfg["amplitude"] == 0.02 for cfg in fig9.replace(amplitude=0.02).actuators.values())
    sc = fig9.replace(**{"actuators.profile.frequency": 1.0})
    assert all(cfg["frequency"] == 1.0 for cfg in sc.actuators.values())
    sc = fig9.replace(**{"actuators.2.amplitude": 0.05})
    assert sc.actuators["2"]["amplitude"] == 0.05 and sc.actuators["1"]["amplitude"] == 0.01


def test_name_override_moves_default_output_dir():
    assert load_case("paper-swing").replace(name="trial").output.dir == "results/trial"


@pytest.mark.parametrize(
    "override, fragment",
    [
        ("rhoo=1", "did you mean 'rho'"),
        ("model.rhoo=1", "model.rhoo"),
        ("modle.n=3", "'modle.n'"),
        ("height=0.1", "no actuator's profile has key 'height'"),
        ("t_start=0", "actuators.A.t_start = 0"),
        ("n=ten", "model.n = 'ten'"),
        ("nonsense", "KEY=VALUE"),
        ("L=[7.0, 7.1]", "model.L"),
    ],
)
def test_override_errors(override, fragment):
    with pytest.raises(ScenarioError) as err:
        apply_overrides(load_case("paper-swing"), [override])
    assert fragment in str(err.value)


def test_an_unset_method_is_the_first_the_solver_paths_admit():
    sc = load_case("paper-swing")
    assert sc.solver.method == "ode" and apply_overrides(sc, ["constraint=exact"]).solver.method == "dae"
    with pytest.raises(ScenarioError) as err:
        apply_overrides(sc, ["constraint=exact", "solver=ode"])
    assert str(err.value).startswith("model.constraint = 'exact' with solver.method = 'ode' is not a solver path")
    assert "the allowed ones for model.constraint = 'exact' are: solver.method = 'dae'" in str(err.value)


def test_parse_value():
    assert parse_value("10") == 10 and isinstance(parse_value("10"), int)
    assert parse_value("1e-4") == 1e-4 and parse_value(".5") == 0.5
    assert parse_value("[7.0,7.1]") == [7.0, 7.1] and parse_value("true") is True
    assert parse_value("enriched") == "enriched" and parse_value('"a b"') == "a b"


# -- files and round trip --------------------------------------------------------


def test_load_scenario_file_and_relative_table(tmp_path):
    (tmp_path / "prof.csv").write_text("t,l\n0,0\n1,0.01\n2,0.02\n3,0.02\n")
    (tmp_path / "mine.toml").write_text(
        't_end = 3.0\n[model]\nn = 4\n[actuators.A]\ncables = [1, 2, 3, 4]\nkind = "table"\nfile = "prof.csv"\n'
    )
    sc = load_scenario(tmp_path / "mine.toml")
    assert sc.name == "mine" and sc.output.dir == "results/mine"
    assert sc.actuators["A"]["file"] == str((tmp_path / "prof.csv").resolve())
    l, _, _ = sc.actuation().evaluate([1.0])
    assert np.allclose(l, 0.01)


def test_load_scenario_errors(tmp_path):
    with pytest.raises(ScenarioError, match="cannot read"):
        load_scenario(tmp_path / "missing.toml")
    (tmp_path / "bad.toml").write_text("t_end = = 3\n")
    with pytest.raises(ScenarioError, match="invalid TOML"):
        load_scenario(tmp_path / "bad.toml")


@pytest.mark.parametrize("case", ["paper-swing", "paper-fig9"])
def test_toml_round_trip(tmp_path, case):
    sc = load_case(case).replace(
        L=[7.0, 7.1, 7.2, 7.3],
        I_c=[[2.0, 0.1, 0], [0.1, 2.0, 0], [0, 0, 1.0]],
        **{"model.sheave_s": [[1.0, 2.0], [1.5], [2.0, 3.0, 4.0], [5.0]]},
    )
    path = tmp_path / "out.toml"
    path.write_text(sc.to_toml())
    again = load_scenario(path)
    assert again.to_dict() == sc.to_dict() and again == sc
    json.dumps(sc.to_dict())  # JSON-able too


def test_names_are_plain_names():
    with pytest.raises(ScenarioError, match="plain name"):
        load_case("paper-swing").replace(name="../../escape")


def test_with_actuator_checks_the_profile():
    Sine = cableswing.profiles.Sine
    # a profile is checked when it is built, before any scenario holds it
    with pytest.raises(ScenarioError, match=r"^frequency = -1.0: must be > 0"):
        Sine(amplitude=0.05, frequency=-1.0)
    with pytest.raises(ScenarioError, match="give its cables"):
        load_case("paper-swing").with_actuator("C", Sine(amplitude=0.05, frequency=1.0))


def test_scalar_sheave_mass_and_inferred_sheave_count():
    sc = build(model={"sheave_s": [[1.0, 2.0], [1.5], [2.0, 3.0, 4.0], [5.0]], "sheave_m": 7.0})
    assert sc.model.sheaves == (2, 1, 3, 1) and sc.model.sheaves_per_cable == [2, 1, 3, 1]
    assert sc.model.sheave_masses() == [[7.0, 7.0], [7.0], [7.0] * 3, [7.0]]
    with pytest.raises(ScenarioError, match="cable 2 has 1 sheaves"):
        build(model={"sheave_s": [[1.0, 2.0], [1.5], [2.0, 3.0, 4.0], [5.0]], "sheave_m": [1.0, 2.0]})
