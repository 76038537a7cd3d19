"""The compiled Radau IIA integrator (core/radau.py, core/radau5.c) against independent solutions.

References:
- a stiff, lightly damped linear oscillator (modes at 2 Hz and 2 kHz, damping ratio 1e-3, forced at 5 Hz) and
  its closed-form solution: the error must follow the tolerance;
- paper-swing (short, n = 4, eta = 1e-4 s) integrated by CVODES (the runtime's other path) and by scipy's Radau
  on the same compiled right-hand side;
- failures come back as SolverError with the time and the reason.
"""

from __future__ import annotations

import dataclasses
import json
from types import SimpleNamespace

import casadi as ca
import numpy as np
import pytest

from cableswing import ScenarioError, Simulation, SolverError, load_case
from cableswing.core import radau
from cableswing.core.compiled import compiler
from cableswing.core.initial_state import initial_state
from cableswing.core.integration_loop import output_segments, run_chunks
from cableswing.core.ode import ode_problem
from cableswing.core.reduced_ode import independent, n_integrals, reduced_functions

pytestmark = pytest.mark.skipif(compiler() is None, reason="the Radau integrator needs a C compiler")

OMEGA = 2 * np.pi * np.array([2.0, 2000.0])  # rad/s
ZETA = 1e-3
FORCE = np.array([1.0, 1.0e3])  # m/s^2 amplitudes: both modes respond at about 1e-3 .. 1e-6 m
OMEGA_F = 2 * np.pi * 5.0  # rad/s
X0 = np.array([1e-3, 1e-6, 0.0, 2e-3])  # q, qd


def oscillator_exact(t: np.ndarray) -> np.ndarray:
    """q and qd of q'' + 2 zeta w q' + w^2 q = F sin(W t), from X0: the steady response plus free decay."""
    H = FORCE / (OMEGA**2 - OMEGA_F**2 + 2j * ZETA * OMEGA * OMEGA_F)  # q_p = Im(H e^{i W t})
    qp = lambda tt: np.imag(np.outer(np.exp(1j * OMEGA_F * tt), H))
    qpd = lambda tt: np.imag(np.outer(1j * OMEGA_F * np.exp(1j * OMEGA_F * tt), H))
    wd = OMEGA * np.sqrt(1 - ZETA**2)
    c1 = X0[:2] - qp(np.zeros(1))[0]
    c2 = (X0[2:] - qpd(np.zeros(1))[0] + ZETA * OMEGA * c1) / wd
    e = np.exp(-np.outer(t, ZETA * OMEGA))
    cs, sn = np.cos(np.outer(t, wd)), np.sin(np.outer(t, wd))
    q = e * (c1 * cs + c2 * sn) + qp(t)
    qd = e * ((-ZETA * OMEGA * c1 + wd * c2) * cs + (-ZETA * OMEGA * c2 - wd * c1) * sn) + qpd(t)
    return np.hstack([q, qd])


@pytest.fixture(scope="module")
def oscillator():
    """The oscillator in the runtime's form: the force as the "actuation" l(t), x = (q, qd, w) with w' = qd
    (so that w - w0 = q - q0 is exact too)."""
    t, x, p = ca.SX.sym("t"), ca.SX.sym("x", 6), ca.SX.sym("p", 1)
    l, v, a = (ca.SX.sym(k, 2) for k in "lva")
    q, qd = x[:2], x[2:4]
    xdot = ca.vertcat(qd, -2 * ZETA * OMEGA * qd - OMEGA**2 * q + l, qd)
    ode = ca.Function("osc_ode", [x, l, v, a, p], [xdot])
    jac = ca.Function("osc_jac", [x, l, v, a, p], [ca.jacobian(xdot, x)])
    force = ca.Function("osc_force", [t], [FORCE * ca.sin(OMEGA_F * t), ca.SX.zeros(2), ca.SX.zeros(2)])
    return radau.compile_integrator(radau.model_object("test_oscillator", ode, jac), force, 6, 1)


def _opts(rtol, atol, max_steps=100000, max_step=0.0):
    return SimpleNamespace(rtol=rtol, atol=atol, max_steps=max_steps, max_step=max_step)


def test_coefficients_diagonalise_radau_iia():
    c = radau.coefficients()
    T, TI = c[:9].reshape(3, 3), c[9:18].reshape(3, 3)
    s6 = np.sqrt(6.0)
    A = np.array(
        [[88 - 7 * s6, 296 - 169 * s6, -2 + 3 * s6], [296 + 169 * s6, 88 + 7 * s6, -2 - 3 * s6], [16 - s6, 16 + s6, 4]]
    ) / np.array([[360, 1800, 225], [1800, 360, 225], [36, 36, 36]])
    u1, al, be = c[18:21]
    L = np.array([[u1, 0, 0], [0, al, -be], [0, be, al]])
    assert np.allclose(TI @ np.linalg.inv(A) @ T, L, atol=1e-12)
    assert np.allclose(T @ TI, np.eye(3), atol=1e-14)


@pytest.mark.parametrize("rtol", [1e-6, 1e-9])
def test_stiff_oscillator_error_follows_tolerance(oscillator, rtol):
    tout = np.linspace(0.002, 0.2, 100)
    x0 = np.concatenate([X0, [0.0, 0.0]])
    Y, stats, _ = radau.solve_segment(oscillator, 2, [0.0], 0.0, tout, x0, _opts(rtol, 1e-3 * rtol))
    exact = oscillator_exact(tout)
    err = np.abs(Y[:, :4] - exact).max(0) / np.abs(exact).max(0)
    # global error after 400 periods of the fast mode: measured 26 rtol (1e-6) and 130 rtol (1e-9), the fast
    # velocity the worst; the slow mode is resolved far beyond its tolerance by the steps the fast one takes
    assert err.max() < 300 * rtol, err
    assert np.abs(Y[:, 4:] - (Y[:, :2] - X0[:2])).max() < 20 * rtol * np.abs(Y[:, :2]).max()
    assert stats["steps"] == stats["accepted"] + stats["rejected"] + stats["newton_failures"]
    assert stats["accepted"] > 0 and stats["lu"] <= stats["steps"] + 1


def test_stiff_oscillator_error_scales_with_tolerance(oscillator):
    tout = np.linspace(0.002, 0.2, 100)
    x0 = np.concatenate([X0, [0.0, 0.0]])
    errs = []
    for rtol in (1e-6, 1e-9):
        Y, _, _ = radau.solve_segment(oscillator, 2, [0.0], 0.0, tout, x0, _opts(rtol, 1e-3 * rtol))
        errs.append(np.abs(Y[:, :4] - oscillator_exact(tout)).max())
    assert errs[1] < errs[0] / 100


def test_failure_comes_back_with_time_and_reason(oscillator):
    tout = np.linspace(0.01, 0.5, 50)
    x0 = np.concatenate([X0, [0.0, 0.0]])
    with pytest.raises(SolverError, match=r"at t = [0-9.e-]+ s: too many steps \(solver.max_steps = 3") as e:
        radau.solve_segment(oscillator, 2, [0.0], 0.0, tout, x0, _opts(1e-8, 1e-11, max_steps=3))
    assert 0.0 <= e.value.t < 0.01


def test_bad_tolerance_is_refused_by_name():
    opts = SimpleNamespace(rtol=0.0, atol=1e-9, max_steps=10, max_step=0.0)
    with pytest.raises(ScenarioError, match=r"solver.rtol = 0.0"):
        radau.check_options(opts)


# --------------------------------------------------------------------------- paper-swing, short


def _swing(models, basis: str, n: int) -> SimpleNamespace:
    sc = load_case("paper-swing").replace(n=n, basis=basis, t_end=2, eta=1e-4)
    model = models(n, basis)
    p = sc.parameter_values(model.parameters)
    actuation = sc.actuation()
    act = actuation.function()
    st, qd0 = initial_state(model, p, act, "impulsive")
    ind = independent(model)
    x0 = np.concatenate([st.q[ind], qd0[ind], np.zeros(n_integrals(model.m))])
    opts = sc.solver
    grid, segs = output_segments(sc.t_end, opts.dt, actuation.breakpoints(sc.t_end))
    K = len(grid)
    l, v, a = act.map(K)(grid)
    post = reduced_functions(model)["reduced_outputs"].map(K)

    def tension(X):
        return np.asarray(post(X.T, l, v, a, ca.repmat(ca.DM(p), 1, K))[3]).T

    return SimpleNamespace(model=model, p=p, act=act, x0=x0, opts=opts, grid=grid, segs=segs, tension=tension)


@pytest.fixture(scope="module")
def swing(models):
    return _swing(models, "paper", 4)


def _radau(s, rtol, atol):
    opts = dataclasses.replace(s.opts, rtol=rtol, atol=atol)
    return radau.run_segments(s.model, s.act, s.x0, s.p, s.grid, s.segs, opts)


def test_paper_swing_agrees_with_cvodes(swing):
    X, _, _, steps, stats = _radau(swing, 1e-8, 1e-11)
    opts = dataclasses.replace(swing.opts, rtol=1e-10, atol=1e-13)
    Xc, *_ = run_chunks(
        "cvodes", ode_problem(swing.model, swing.act), swing.x0, swing.p, swing.grid, swing.segs, opts, scheme="bdf"
    )
    T, Tc = swing.tension(X), swing.tension(Xc)
    assert np.ptp(Tc[:, 0]) > 1e3  # the motion is not trivial
    assert np.abs(T - Tc).max() < 1e-6 * np.abs(Tc).max()
    assert stats["steps"] == steps > 0 and stats["jacobians"] < stats["steps"]


def test_paper_swing_agrees_with_scipy_radau(swing):
    from scipy.integrate import solve_ivp

    X, *_ = _radau(swing, 1e-8, 1e-11)
    lib = radau.library(swing.model, swing.act)
    ode, jac = (ca.external(k, lib._name) for k in ("radau_ode", "radau_jac"))  # the library's own C
    f = lambda t, y: ode(y, *swing.act(t), swing.p).full().ravel()  # noqa: E731
    J = lambda t, y: jac(y, *swing.act(t), swing.p).full()  # noqa: E731
    x, Xs = swing.x0, [swing.x0]
    for t0, tout in swing.segs:
        sol = solve_ivp(f, (t0, t0 + tout[-1]), x, method="Radau", t_eval=t0 + tout, rtol=1e-8, atol=1e-11, jac=J)
        Xs += list(sol.y.T)
        x = sol.y[:, -1]
    T, Ts = swing.tension(X), swing.tension(np.array(Xs))
    assert np.abs(T - Ts).max() < 1e-6 * np.abs(Ts).max()


def test_paper_swing_failure_is_a_solver_error(swing):
    opts = dataclasses.replace(swing.opts, max_steps=2)
    with pytest.raises(SolverError, match=r"Radau IIA failed at t = .* s: too many steps"):
        radau.run_segments(swing.model, swing.act, swing.x0, swing.p, swing.grid, swing.segs, opts)


# --------------------------------------------------------------------------- the solver.integrator hook


def test_scenario_refuses_radau_where_it_does_not_run():
    with pytest.raises(ScenarioError, match=r"solver.integrator = 'radau' with solver.method = 'dae'"):
        load_case("paper-swing").replace(solver="dae", integrator="radau")
    with pytest.raises(ScenarioError, match=r"solver.integrator"):
        load_case("paper-swing").replace(integrator="rk4")
    with pytest.raises(ScenarioError, match=r"sensitivities run through CVODES"):
        Simulation(load_case("paper-swing").replace(integrator="radau", n=1)).sensitivities(["E"], ["peak_tension"])


def test_simulate_with_radau_matches_cvodes():
    case = load_case("paper-swing").replace(n=3, t_end=2, eta=1e-4, rtol=1e-9, atol=1e-12)
    ds = {k: Simulation(case, integrator=k).run().ds for k in ("cvodes", "radau")}
    a, b = ds["radau"].tension.values, ds["cvodes"].tension.values
    assert np.abs(a - b).max() < 1e-6 * np.abs(b).max()
    assert ds["radau"].attrs["n_steps"] < ds["cvodes"].attrs["n_steps"]


def test_condensed_model_on_radau_matches_cvodes():
    """The condensed model's two integrators: the same equations, so the same tensions, pose and work."""
    case = load_case("paper-swing").replace(
        reduction="condensed", basis="enriched", n=1, t_end=3, eta=1e-4, rtol=1e-9, atol=1e-12
    )
    ds = {k: Simulation(case, integrator=k).run().ds for k in ("cvodes", "radau")}
    a, b = ds["radau"], ds["cvodes"]
    assert np.abs(a.tension.values - b.tension.values).max() < 1e-6 * np.abs(b.tension.values).max()
    assert np.abs(a.alpha.values - b.alpha.values).max() < 1e-6 * np.abs(b.alpha.values).max()
    assert np.abs(a.u_end.values - b.u_end.values).max() < 1e-6 * np.abs(b.u_end.values).max()
    assert json.loads(a.attrs["solver_stats"])["scheme"] == "radau5" != json.loads(b.attrs["solver_stats"])["scheme"]
    assert json.loads(a.attrs["energy_balance"])["relative"] < 1e-8  # the actuators' work is the energy gained


def test_condensed_library_evaluates_the_condensed_equations():
    """The library's compiled C (parameter-only terms taken out, evaluated once per run) against the condensed
    model's equations evaluated by CasADi, away from rest: the right-hand side and its Jacobian."""
    from cableswing.core import condensed

    sim = Simulation(load_case("paper-swing").replace(reduction="condensed", basis="enriched", n=1, t_end=0.1))
    model, act = sim.model, sim.setup.act
    ode, jac = condensed._radau_functions(model)
    lib = condensed.radau_library(model, act)
    p = np.concatenate([sim.setup.p, condensed.condensation_data(model, sim.setup.p)])
    k = radau.library_parameters(lib, p)
    assert k.size > p.size and lib.parameters is not None  # something was taken out
    c_ode, c_jac = (ca.external(name, lib._name) for name in ("radau_ode", "radau_jac"))
    rng = np.random.default_rng(7)
    for t in (0.3, 1.7):
        x = np.concatenate([1e-3 * rng.standard_normal(12), rng.standard_normal(ode.size1_in(0) - 12)])
        lva = act(t)
        f, J = np.asarray(ode(x, *lva, p)).ravel(), np.asarray(jac(x, *lva, p))
        assert np.abs(f[6:12]).max() > 1e-3  # accelerating: the check is not of zeros
        assert np.abs(np.asarray(c_ode(x, *lva, k)).ravel() - f).max() <= 1e-12 * np.abs(f).max()
        assert np.abs(np.asarray(c_jac(x, *lva, k)) - J).max() <= 1e-12 * np.abs(J).max()


@pytest.mark.parametrize("h", [1e-4, 5e-3, 5e-2])
@pytest.mark.parametrize("basis, n", [("paper", 4), ("enriched", 8)])
def test_condensed_stage_solves_equal_the_full_ones(models, basis, n, h):
    """radau5.c's size-n_q systems against numpy's full (c I - J) solves; enriched n = 8 at h = 5e-3 makes
    the real LU pivot (an error in applying the interchanges showed there and nowhere else)."""
    swing = _swing(models, basis, n)
    lib = radau.library(swing.model, swing.act)
    _, jac = radau.model_functions(swing.model)
    J = np.asarray(jac(swing.x0, *swing.act(0.5), swing.p))
    n, nq = J.shape[0], len(independent(swing.model))
    u1, alpha, beta = radau.coefficients()[18:21]
    b = np.random.default_rng(3).standard_normal(3 * n)
    out, p, x = b.copy(), radau.library_parameters(lib, swing.p), np.ascontiguousarray(swing.x0)
    ov = radau.option_vector(swing.opts)
    assert (
        lib.radau5_stage_solve(radau.ptr(p), nq, n - 2 * nq, 0.5, radau.ptr(x), radau.ptr(ov), h, radau.ptr(out)) == 0
    )
    real = np.linalg.solve(u1 / h * np.eye(n) - J, b[:n])
    cplx = np.linalg.solve((alpha + 1j * beta) / h * np.eye(n) - J, b[n : 2 * n] + 1j * b[2 * n :])
    assert np.abs(out[:n] - real).max() < 1e-10 * np.abs(real).max()
    assert np.abs(out[n : 2 * n] + 1j * out[2 * n :] - cplx).max() < 1e-10 * np.abs(cplx).max()
