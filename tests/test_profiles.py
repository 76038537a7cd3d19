"""Actuator profiles: values, derivatives by differentiation, breakpoints, validation."""

import math

import casadi as ca
import numpy as np
import pytest

from cableswing.config.actuation import (
    Actuation,
    actuation_from_config,
    default_groups,
    fig9_actuation,
    paper_actuation,
)
from cableswing.config.checks import ProfileError
from cableswing.config.profiles import Constant, Paper, Sine, profile_from_config


def lva(profile, t):
    return [float(x) for x in profile.function()(t)]


def fd_check(profile, times, h=1e-5):
    """Central differences of l and v against v and a from differentiation."""
    for t in times:
        lp, vp, _ = lva(profile, t + h)
        lm, vm, _ = lva(profile, t - h)
        _, v, a = lva(profile, t)
        assert v == pytest.approx((lp - lm) / (2 * h), rel=1e-6, abs=1e-9)
        assert a == pytest.approx((vp - vm) / (2 * h), rel=1e-5, abs=1e-8)


# -- paper -----------------------------------------------------------------


def test_paper_continuity_and_acceleration_jump():
    A, f, Ts = 0.2, 0.1, 1.0
    p = profile_from_config({"kind": "paper"})
    omega = 2 * math.pi * f
    J = 2 * A * omega / Ts**2
    eps = 1e-9
    l_lo, v_lo, a_lo = lva(p, Ts - eps)
    l_hi, v_hi, a_hi = lva(p, Ts + eps)
    assert l_lo == pytest.approx(J * Ts**3 / 6, abs=1e-9) and l_hi == pytest.approx(l_lo, abs=1e-9)
    # both sides: cubic gives J Ts^2/2, sine gives A omega; equal by the choice of J
    assert v_lo == pytest.approx(A * omega, rel=1e-7) and v_hi == pytest.approx(A * omega, rel=1e-7)
    # acceleration: J Ts from the cubic, -A omega^2 sin(0) = 0 from the sine
    assert a_lo == pytest.approx(J * Ts, rel=1e-6)
    assert a_hi == pytest.approx(0.0, abs=1e-7)
    assert a_hi - a_lo == pytest.approx(-2 * A * omega / Ts, rel=1e-6)
    assert p.breakpoints(20.0) == (1.0,)
    assert p.breakpoints(0.5) == ()


def test_paper_values_and_rest_start():
    p = Paper(amplitude=0.3, frequency=0.2, t_start=2.0)
    omega = 2 * math.pi * 0.2
    J = 2 * 0.3 * omega / 4.0
    assert lva(p, 0.0) == [0.0, 0.0, 0.0]
    assert lva(p, 1.0)[0] == pytest.approx(J / 6)
    assert lva(p, 5.0)[0] == pytest.approx(J * 8 / 6 + 0.3 * math.sin(omega * 3.0))
    fd_check(p, [0.3, 1.7, 2.5, 7.1])


# -- sine, constant, smooth_step --------------------------------------------


def test_sine_matches_formula_and_derivatives():
    p = profile_from_config({"kind": "sine", "amplitude": 0.01, "frequency": 0.5, "phase": 0.3, "offset": 0.02})
    for t in (0.0, 0.4, 1.3):
        l, v, a = lva(p, t)
        w = math.pi
        assert l == pytest.approx(0.02 + 0.01 * math.sin(w * t + 0.3))
        assert v == pytest.approx(0.01 * w * math.cos(w * t + 0.3))
        assert a == pytest.approx(-0.01 * w**2 * math.sin(w * t + 0.3))
    assert p.breakpoints(10.0) == ()


def test_constant():
    p = profile_from_config({"kind": "constant", "value": -0.05})
    assert lva(p, 3.0) == [-0.05, 0.0, 0.0]


def test_smooth_step_is_c2_at_both_ends():
    p = profile_from_config({"kind": "smooth_step", "height": 0.1, "t0": 1.0, "duration": 2.0})
    eps = 1e-7
    for t_edge, level in ((1.0, 0.0), (3.0, 0.1)):
        for t in (t_edge - eps, t_edge + eps):
            l, v, a = lva(p, t)
            assert l == pytest.approx(level, abs=1e-12)
            assert abs(v) < 1e-10 and abs(a) < 1e-5
    assert lva(p, 2.0)[0] == pytest.approx(0.05)
    # peak velocity of the quintic smoothstep: 15/8 h / duration at the middle
    assert lva(p, 2.0)[1] == pytest.approx(15 / 8 * 0.1 / 2.0)
    fd_check(p, [1.2, 2.0, 2.9])
    assert p.breakpoints(10.0) == (1.0, 3.0)
    assert p.breakpoints(2.0) == (1.0,)


# -- table -------------------------------------------------------------------


def cubic(t):
    return 0.02 * t**3 - 0.1 * t**2 + 0.05 * t + 0.01


def write_table(path, t, l):
    path.write_text("t,l\n" + "".join(f"{float(a)!r},{float(b)!r}\n" for a, b in zip(t, l)))


def test_table_matches_scipys_pchip_with_derivatives(tmp_path):
    """The CasADi expression against scipy's own evaluation of the same interpolant, l, v and a."""
    from scipy.interpolate import PchipInterpolator

    grid = np.array([0.0, 0.4, 1.0, 1.3, 2.1, 2.5, 3.2, 4.0])
    values = cubic(grid)
    write_table(tmp_path / "prof.csv", grid, values)
    p = profile_from_config({"kind": "table", "file": "prof.csv"}, base_dir=tmp_path)
    ref = PchipInterpolator(grid, values)
    for t in np.linspace(0.05, 3.95, 23):
        assert lva(p, t) == pytest.approx([float(ref(t)), float(ref(t, 1)), float(ref(t, 2))], abs=1e-10)


def test_table_cannot_overshoot_and_starts_at_rest(tmp_path):
    """A near-jump (rows at 1 and 1.001 s) is a steep ramp within the table's values; a flat start is at rest.
    The C2 spline this replaced overshot at the jump and started this table with v(0) = -0.28 m/s."""
    write_table(tmp_path / "jump.csv", np.array([0.0, 0.5, 1.0, 1.001, 2.0, 3.0]), np.array([0, 0, 0, 0.1, 0.1, 0.1]))
    p = profile_from_config({"kind": "table", "file": str(tmp_path / "jump.csv")})
    samples = np.array([lva(p, t) for t in np.linspace(0.0, 3.0, 3001)])
    assert samples[:, 0].min() >= 0.0 and samples[:, 0].max() <= 0.1 + 1e-15
    assert lva(p, 0.0) == [0.0, 0.0, 0.0] and lva(p, 2.5) == [pytest.approx(0.1, abs=1e-15), 0.0, 0.0]


def test_table_is_c1_at_rows_and_holds_ends(tmp_path):
    grid = np.array([0.0, 0.5, 0.7, 1.5, 2.0, 3.1])
    write_table(tmp_path / "s.csv", grid, np.sin(grid))
    p = profile_from_config({"kind": "table", "file": str(tmp_path / "s.csv")})
    eps = 1e-9
    for k in grid[1:-1]:
        lo, hi = np.array(lva(p, k - eps)), np.array(lva(p, k + eps))
        assert np.allclose(lo[:2], hi[:2], atol=1e-7)  # l and v continuous; a may jump (a break point)
    fd_check(p, np.linspace(0.1, 3.0, 7))
    for t in grid:  # interpolates the data
        assert lva(p, t + 0.0)[0] == pytest.approx(math.sin(t), abs=1e-12)
    assert lva(p, -1.0) == [pytest.approx(math.sin(0.0)), 0.0, 0.0]
    assert lva(p, 9.0) == [pytest.approx(math.sin(3.1)), 0.0, 0.0]
    # the ends (v may jump) and every row (the acceleration jumps)
    assert p.breakpoints(10.0) == (0.5, 0.7, 1.5, 2.0, 3.1)
    assert p.breakpoints(1.0) == (0.5, 0.7)
    q = profile_from_config({"kind": "table", "file": str(tmp_path / "s.csv"), "knot_breakpoints": False})
    assert q.breakpoints(10.0) == (3.1,)


@pytest.mark.parametrize(
    "content, fragment",
    [
        ("t,l\n0,0\n1,1\n2,4\n", "at least 4"),
        ("t,l\n0,0\n1,1\n1,4\n3,9\n", "strictly increasing"),
        ("time,l\n0,0\n1,1\n2,4\n3,9\n", "header"),
        ("t,l\n0,0\n1,x\n2,4\n3,9\n", "row 3"),
    ],
)
def test_table_errors(tmp_path, content, fragment):
    (tmp_path / "bad.csv").write_text(content)
    with pytest.raises(ProfileError, match=fragment):
        profile_from_config({"kind": "table", "file": "bad.csv"}, base_dir=tmp_path, key_prefix="actuators.A")


def test_table_missing_file_names_key(tmp_path):
    with pytest.raises(ProfileError, match=r"actuators\.A\.file"):
        profile_from_config({"kind": "table", "file": "nope.csv"}, base_dir=tmp_path, key_prefix="actuators.A")


# -- expression --------------------------------------------------------------


def test_expression_matches_sine_and_fd():
    p = profile_from_config({"kind": "expression", "expr": "0.01*sin(pi*t)"})
    s = Sine(amplitude=0.01, frequency=0.5)
    for t in (0.0, 0.3, 1.7):
        assert lva(p, t) == pytest.approx(lva(s, t), abs=1e-15)
    q = profile_from_config(
        {
            "kind": "expression",
            "expr": "if_else(t < 1, t**3/6, 1/6 + (t-1)/2) + fmax(0, t-5)",
            "breakpoints": [1.0, 5.0, 30.0],
        }
    )
    assert lva(q, 2.0)[0] == pytest.approx(1 / 6 + 0.5)
    assert q.breakpoints(20.0) == (1.0, 5.0)
    fd_check(q, [0.5, 2.0, 6.0])


@pytest.mark.parametrize(
    "expr",
    [
        "__import__('os')",
        "t.__class__",
        "open('x')",
        "os.system('ls')",
        "t.real",
        "exec('1')",
        "[t for t in (1,)]",
        "lambda: t",
        "sin(t, x=1)",
        "0 < t < 1",
        "t and 1",
        "'text'",
        "1j*t",
        "foo(t)",
        "sin(t",
    ],
)
def test_expression_rejects_unsafe_or_invalid(expr):
    with pytest.raises(ProfileError, match=r"actuators\.A\.expr"):
        profile_from_config({"kind": "expression", "expr": expr}, key_prefix="actuators.A")


def test_expression_must_be_finite_at_start():
    with pytest.raises(ProfileError, match="finite"):
        profile_from_config({"kind": "expression", "expr": "sqrt(t)"})


# -- config validation -------------------------------------------------------


def test_unknown_key_names_it_and_lists_allowed():
    with pytest.raises(ProfileError) as err:
        profile_from_config({"kind": "paper", "amplitdue": 0.3}, key_prefix="actuators.A")
    msg = str(err.value)
    assert "actuators.A.amplitdue" in msg and "amplitude" in msg and "t_start" in msg


@pytest.mark.parametrize(
    "cfg, fragment",
    [
        ({"kind": "sinus"}, "kind"),
        ({}, "kind"),
        ({"kind": "paper", "frequency": 0}, "frequency = 0"),
        ({"kind": "paper", "t_start": -1.0}, "t_start"),
        ({"kind": "paper", "amplitude": float("nan")}, "finite"),
        ({"kind": "paper", "amplitude": "big"}, "expected a number"),
        ({"kind": "paper", "amplitude": True}, "expected a number"),
        ({"kind": "sine", "amplitude": 0.1}, "frequency is missing"),
        ({"kind": "smooth_step", "height": 1, "t0": 0, "duration": 0}, "duration"),
        ({"kind": "expression", "expr": "t", "breakpoints": "1"}, "breakpoints"),
    ],
)
def test_invalid_configs(cfg, fragment):
    with pytest.raises(ProfileError, match=fragment):
        profile_from_config(cfg)


def test_config_round_trip():
    for cfg in (
        {"kind": "paper", "amplitude": 0.3, "frequency": 0.2, "t_start": 0.5},
        {"kind": "sine", "amplitude": 0.1, "frequency": 1.0, "phase": 0.5, "offset": 0.0},
        {"kind": "expression", "expr": "t**2", "breakpoints": [1.0]},
    ):
        p = profile_from_config(cfg)
        assert p.config() == cfg
        assert profile_from_config(p.config()) == p


# -- actuation ---------------------------------------------------------------


def test_paper_actuation_function():
    act = paper_actuation()
    l, v, a = (np.asarray(x).ravel() for x in act.function()(0.5))
    p = lva(Paper(), 0.5)
    assert l.tolist() == pytest.approx([p[0], p[0], 0.0, 0.0])
    assert v.tolist() == pytest.approx([p[1], p[1], 0.0, 0.0])
    assert a.tolist() == pytest.approx([p[2], p[2], 0.0, 0.0])
    assert act.breakpoints(20.0) == (1.0,)
    assert act.describe()["actuators"]["A"]["kind"] == "paper"
    assert act.function().name() == "actuation"


def test_fig9_actuation_and_evaluate():
    act = fig9_actuation()
    l, v, a = act.evaluate([0.0, 0.5])
    assert l.shape == (2, 4)
    assert np.allclose(v[0], 0.01 * math.pi) and np.allclose(l[1], 0.01)
    assert act.cable_actuator == ("1", "2", "3", "4")


def test_actuation_rejects_undriven_and_doubly_driven_cables():
    with pytest.raises(ProfileError, match=r"cables \[3, 4\] are driven by no actuator.*constant"):
        Actuation({"A": Constant()}, {"A": [1, 2]}, m=4)
    with pytest.raises(ProfileError, match="cable 2 is driven by both"):
        Actuation({"A": Constant(), "B": Constant()}, {"A": [1, 2], "B": [2, 3]}, m=3)
    with pytest.raises(ProfileError, match=r"actuators\.A\.cables"):
        Actuation({"A": Constant()}, {"A": [0, 1]}, m=2)


def test_actuation_from_config_both_forms():
    explicit = actuation_from_config(
        {"A": {"cables": [1, 2], "kind": "paper", "amplitude": 0.2}, "B": {"cables": [3, 4], "kind": "constant"}}, m=4
    )
    assert explicit.config() == paper_actuation().config()
    grouped = actuation_from_config(
        {"grouping": "each", "profile": {"kind": "sine", "amplitude": 0.01, "frequency": 0.5}}, m=4
    )
    assert grouped.config() == fig9_actuation().config()
    with pytest.raises(ProfileError, match=r"actuators\.B\.cables is missing"):
        actuation_from_config({"B": {"kind": "constant"}}, m=2)


def test_default_groups():
    assert default_groups(6, "pairs") == {"A": [1, 2], "B": [3, 4], "C": [5, 6]}
    assert default_groups(3, "each") == {"1": [1], "2": [2], "3": [3]}
    with pytest.raises(ProfileError, match="even"):
        default_groups(3, "pairs")
    with pytest.raises(ProfileError, match="grouping"):
        default_groups(4, "triples")


def test_velocity_of_actuation_is_derivative_of_position():
    f = paper_actuation().function()
    h = 1e-6
    for t in (0.4, 3.3):
        lp, lm = (np.asarray(f(t + s)[0]).ravel() for s in (h, -h))
        v = np.asarray(f(t)[1]).ravel()
        assert np.allclose(v, (lp - lm) / (2 * h), rtol=1e-6, atol=1e-10)
    # symbolic evaluation still works (the solver calls it with MX)
    t = ca.MX.sym("t")
    assert f(t)[0].shape == (4, 1)


def test_every_profile_kind_has_one_name_the_public_one():
    """cs.profiles.Sine is the class itself, by its own name: no second name for any kind anywhere in the
    profile modules, and none bound by the registry's order."""
    import cableswing as cs
    from cableswing.config import basic_profiles, composite_profiles, profile_base, profiles

    public = ("Paper", "Sine", "Constant", "SmoothStep", "Table", "Expression", "Shaped", "Spliced")
    assert sorted(cls.__name__ for cls in profiles.KINDS.values()) == sorted(public)
    for cls in profiles.KINDS.values():
        assert getattr(cs.profiles, cls.__name__) is cls
        for module in (profiles, basic_profiles, composite_profiles, profile_base):
            assert [n for n, v in vars(module).items() if v is cls] in ([], [cls.__name__])
