"""Rig co-design (a goal's [design]): refusals before IPOPT, and the design's exact derivatives against central
differences of plants rebuilt from the changed scenario (the other path: nothing symbolic in theta)."""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest

import cableswing as cs
from cableswing.analysis.rig_design import (
    design_nlp,
    design_plant,
    design_problem,
    design_space,
    designed_targets,
    target_motion,
)
from cableswing.config.checks import ScenarioError
from cableswing.config.goal_design import check_design
from cableswing.config.goals import goal_from_dict, load_goal
from cableswing.config.ranges import apply_sample
from cableswing.core.model import load_model
from cableswing.core.motion_plant import PeriodicOrbitError, condensed_plant, motion_function, periodic_orbit
from tests.test_goal_refusals import no_ipopt  # noqa: F401  (the fixture)

RIG = "paper-swing-rig"


def rig_goal(**design) -> dict:
    """paper-swing-rig's table with its [design] replaced by ``design``."""
    import tomllib
    from importlib import resources

    raw = tomllib.loads((resources.files("cableswing.config") / "goals" / f"{RIG}.toml").read_text())
    raw["design"] = design
    return raw


@pytest.mark.parametrize(
    "design, phrases",
    [
        ({"joint_radus": [1.5, 3.2]}, ["design.joint_radus", "did you mean 'joint_radius'"]),
        ({"joint_radius": [3.2, 1.5]}, ["design.joint_radius = [3.2, 1.5]", "low < high"]),
        ({"joint_radius": [1.5]}, ["design.joint_radius = [1.5]", "two finite numbers"]),
        ({"joint_radius": [1.5, math.inf]}, ["design.joint_radius[1] = inf", "finite"]),
        ({"joint_radius": [-1.0, 3.2]}, ["design.joint_radius = [-1, 3.2]", "model.joint_radius", "> 0"]),
        ({"target": {"A": {"amplitude": [0.1, 0.4]}}}, ["design.target.A.amplitude = [0.1, 0.4]", "limits.stroke"]),
        ({"target": {"B": {"amplitude": [0.1, 0.2]}}}, ["design.target.B", "'constant' target"]),
        ({"target": {"A": {"frequency": [0.1, 0.2]}}}, ["design.target.A.frequency", "Allowed: amplitude"]),
        ({"steady": {"roll": [0.0, 1.0]}, "joint_radius": [1.5, 3.2]}, ["design.steady.roll", "roll_amplitude"]),
        ({}, ["design: no design variable"]),
    ],
)
def test_a_bad_design_is_refused_before_ipopt(no_ipopt, design, phrases):  # noqa: F811
    with pytest.raises(ScenarioError) as err:
        cs.Optimization(cs.load_case("paper-swing"), goal=goal_from_dict(rig_goal(**design), RIG))
    for phrase in phrases:
        assert phrase in str(err.value)


def test_a_designed_target_of_another_phase_is_refused(no_ipopt):  # noqa: F811
    raw = rig_goal(joint_radius=[1.5, 3.2], target={"A": {"amplitude": [0.1, 0.3]}})
    raw["target"]["A"]["phase"] = 0.5
    with pytest.raises(ScenarioError, match=r"target\.A\.phase = 0\.5: a designed target must be a sine of phase 0"):
        cs.Optimization(cs.load_case("paper-swing"), goal=goal_from_dict(raw, RIG))


def test_a_parameter_that_does_not_enter_the_model_is_refused(no_ipopt):  # noqa: F811
    joints = [[1.5, 1.5, 0.0], [-1.5, 1.5, 0.0], [-1.5, -1.5, 0.0], [1.5, -1.5, 0.0]]
    sc = cs.load_case("paper-swing").replace(joints=joints)
    with pytest.raises(ScenarioError, match=r"design\.joint_radius = \[1\.5, 3\.2\].*model\.joints explicitly"):
        cs.Optimization(sc, goal=RIG)


@pytest.mark.parametrize(
    "change, phrase",
    [
        ({"robust": {"frequency": 0.02}}, "robust.frequency = 0.02: not supported together with a [design]"),
        ({"objective": {"time": 1.0}}, "objective.time = 1: not supported together with a [design]"),
    ],
)
def test_what_a_design_does_not_combine_with_is_refused(change, phrase):
    with pytest.raises(ScenarioError) as err:
        goal_from_dict({**rig_goal(joint_radius=[1.5, 3.2]), **change})
    assert phrase in str(err.value)


def test_the_steady_band_objective_needs_a_design():
    raw = rig_goal()
    del raw["design"]
    with pytest.raises(ScenarioError, match="objective.steady_tension_range = 1: .* add a \\[design\\] section"):
        goal_from_dict(raw)


@pytest.fixture(scope="module")
def rig():
    """The design plant of paper-swing-rig at a design off its start, and what rebuilds it from the scenario."""
    sc = cs.load_case("paper-swing").replace(reduction="condensed", basis="enriched", n=1)
    model = load_model(**sc.model_spec())
    goal = load_goal(RIG)
    opt = cs.Optimization(cs.load_case("paper-swing"), goal=goal)
    params = check_design(goal.design, sc, dict(zip(opt.actuators.names, opt.actuators.targets)), goal.limits.stroke)
    space = design_space(params, goal.design, sc, model, opt.actuators.targets, opt.actuators.names)
    plant, base = design_plant(apply_sample(sc, params, space.start[:1]), model, space, [0.0, 0.0])
    return sc, model, opt, params, space, plant, base


def test_the_design_plant_is_the_rebuilt_plant_and_its_derivatives_are_central_differences(rig):
    sc, model, opt, params, space, plant, base = rig
    theta = np.array([2.9, 0.27])  # away from the start design, where p(theta) and c(p) are linearised
    x = np.r_[base.x_static + 1e-3 * np.arange(1, 13) / 12, theta]
    lva = (np.array([0.05, 0.0]), np.array([0.1, 0.0]), np.array([0.2, 0.0]))

    def rebuilt(radius):  # the other path: the scenario changed, its plant built with numbers only
        return condensed_plant(apply_sample(sc, params, [radius]), model, [0.0, 0.0])

    xs = ca.SX.sym("x", plant.n_x)
    out = ca.vertcat(plant.ode(xs, *lva)[:12], plant.tension(xs, *lva))
    J = np.asarray(ca.Function("J", [xs], [ca.jacobian(out, xs[12])])(x)).ravel()
    values = np.r_[np.asarray(plant.ode(x, *lva)).ravel()[:12], np.asarray(plant.tension(x, *lva)).ravel()]
    ref = rebuilt(theta[0])
    direct = np.r_[np.asarray(ref.ode(x[:12], *lva)).ravel(), np.asarray(ref.tension(x[:12], *lva)).ravel()]
    np.testing.assert_allclose(values, direct, rtol=1e-10, atol=1e-9)
    h = 1e-4 * theta[0]
    lo, hi = rebuilt(theta[0] - h), rebuilt(theta[0] + h)
    fd = [np.r_[np.asarray(p.ode(x[:12], *lva)).ravel(), np.asarray(p.tension(x[:12], *lva)).ravel()] for p in (lo, hi)]
    central = (fd[1] - fd[0]) / (2 * h)
    scale = np.abs(central).max()
    # central differences err by h^2 f''' / 6: measured below 1e-7 of the largest entry at h = 1e-4 radius
    np.testing.assert_allclose(J, central, atol=1e-6 * scale)
    assert np.abs(J).max() > 0.1 * scale  # the radius moves the tensions: the comparison is not of zeros


def test_the_target_amplitude_enters_the_motion_exactly(rig):
    _, _, opt, _, space, _, _ = rig
    m = target_motion(opt.actuators.targets, opt.actuators.names, space)
    theta = np.array([2.5, 0.25])
    for t in (0.0, 1.7, 4.0):
        got = [np.asarray(v).ravel() for v in m(t, theta)]
        want = [
            np.asarray(v).ravel()
            for v in motion_function(designed_targets(opt.actuators.targets, opt.actuators.names, space, theta))(t)
        ]
        w = 2 * math.pi * 0.1
        np.testing.assert_allclose(got[0][0], 0.25 * math.sin(w * t), atol=1e-15)
        for g, v in zip(got, want):
            np.testing.assert_allclose(g, v, atol=1e-15)


def test_a_rig_whose_tilt_is_a_harmonic_of_the_swing_is_refused(rig):
    """A joint radius that puts the tilt on a multiple of the swing's frequency: the orbit the designed rig's
    motion design joins is refused as resonant (tilt frequency proportional to the radius: 2.2 Hz)."""
    sc, model, opt, params, _, _, base = rig
    radius = 2.07 * 2.2 / 2.2173399  # the tilt of paper-swing's rig at 2.07 m, scaled to 2.2 Hz
    plant = condensed_plant(apply_sample(sc, params, [radius]), model, [0.0, 0.0])
    with pytest.raises(PeriodicOrbitError, match="resonance"):
        periodic_orbit(plant, motion_function(opt.actuators.targets), 10.0, plant.x_static)


def test_the_nlp_gradients_in_the_design_are_central_differences(rig):
    """The co-design NLP's objective and constraints (shooting through p(theta) and c(p), the orbit, the join,
    the roll): their exact derivatives in the design variables against central differences of the same
    functions, at the initial guess (a coarse transcription: the functions, not the optimum, are compared)."""
    sc, model, opt, params, _, _, _ = rig
    goal = goal_from_dict(
        rig_goal(
            joint_radius=[1.5, 3.2],
            target={"A": {"amplitude": [0.1, 0.3]}},
            steady={"roll_amplitude": [0.0678, 0.0691443]},
        )
        | {"transcription": {"intervals": 10, "substeps": 3}},
        RIG,
    )
    free = [opt.actuators.names.index(n) for n in opt.actuators.free]
    pb, guess = design_problem(
        sc,
        model,
        goal,
        params,
        opt.actuators.names,
        opt.actuators.targets,
        opt.actuators.s_start,
        free,
        opt.actuators.period,
    )
    opti, exprs, _ = design_nlp(pb, guess)
    z = exprs[-1]
    w0 = np.asarray(opti.debug.value(opti.x, opti.initial())).ravel()
    fg = ca.Function("fg", [opti.x], [ca.vertcat(opti.f, opti.g)])
    J = ca.Function("J", [opti.x], [ca.jacobian(ca.vertcat(opti.f, opti.g), opti.x)])
    cols = [int(k) for k in np.flatnonzero(np.asarray(ca.Function("i", [opti.x], [ca.jacobian(z, opti.x)])(w0)).any(0))]
    exact = np.asarray(J(w0))[:, cols]
    for k, col in enumerate(cols):
        h = 1e-6
        e = np.zeros_like(w0)
        e[col] = h
        central = (np.asarray(fg(w0 + e)).ravel() - np.asarray(fg(w0 - e)).ravel()) / (2 * h)
        scale = np.abs(central).max()
        assert scale > 0  # the design moves the NLP's functions: the comparison is not of zeros
        # measured on the shipped transcription: 8e-11 (radius) and 1e-11 (amplitude) of the column's largest
        # entry at h = 1e-5 of the box, 2e-10 and 1e-10 at 1e-6 (rounding); the objective is the epigraph hi - lo,
        # whose dependence on the design is through the orbit's tension rows compared here
        np.testing.assert_allclose(exact[:, k], central, atol=1e-6 * scale)
