"""Compiled reduced ODE: same values as CasADi's virtual machine, exact hand-made Jacobian, cache, fallback."""

from __future__ import annotations

import logging
import os
import subprocess
import sys

import casadi as ca
import numpy as np
import pytest

from cableswing.core import compiled as comp
from cableswing.core.model import load_model
from cableswing.core.ode import ode_scheme
from cableswing.core.reduced_ode import reduced_functions, symbolic_functions

from .conftest import parameters


def _point(model, rng):
    fns = reduced_functions(model, compiled=False)
    nx = fns["reduced_ode"].size1_in(0)
    m = model.m
    return [
        rng.normal(size=nx) * 1e-3,
        rng.normal(size=m) * 0.05,
        rng.normal(size=m) * 0.1,
        rng.normal(size=m),
        parameters(model, rng, eta=1e-4),
    ]


def _jacobians(fns, args):
    """d xdot / dx and d xdot / dp by CasADi's AD through whatever reduced_ode is (its jac_ when compiled)."""
    X, P = ca.MX.sym("x", args[0].size), ca.MX.sym("p", args[4].size)
    U = [ca.MX.sym(k, a.size) for k, a in zip("lva", args[1:4])]
    y = fns["reduced_ode"](X, *U, P)
    J = ca.Function("J", [X, *U, P], [ca.jacobian(y, X), ca.jacobian(y, P)])
    return [np.asarray(j) for j in J(*args)]


@pytest.mark.parametrize("basis", ["paper", "enriched"])
def test_compiled_values_and_jacobian_match_the_virtual_machine(models, basis):
    """The VM path's Jacobian is CasADi's derivative of the LDL solve; the compiled one is Mr^-1 K (reduced.py):
    two different formulas of the same derivative, so they agree to round-off (1e-9 of the largest entry)."""
    model = models(3, basis)
    rng = np.random.default_rng(4)
    vm, cc = reduced_functions(model, compiled=False), reduced_functions(model, compiled=True)
    args = _point(model, rng)
    for name in ("reduced_ode", "reduced_outputs"):
        a, b = vm[name](*args), cc[name](*args)
        for u, w in zip(a if isinstance(a, tuple) else [a], b if isinstance(b, tuple) else [b]):
            assert np.allclose(np.asarray(u), np.asarray(w), rtol=1e-12, atol=1e-12 * np.abs(np.asarray(u)).max())
    for jv, jc in zip(_jacobians(vm, args), _jacobians(cc, args)):
        assert np.abs(jv - jc).max() <= 1e-9 * np.abs(jv).max()


def test_compiled_jacobian_matches_finite_differences(models):
    """Independent of AD: central differences, step 1e-6 of each state's scale; truncation O(h^2) ~ 1e-10."""
    model = models(2)
    rng = np.random.default_rng(5)
    f = reduced_functions(model, compiled=True)["reduced_ode"]
    args = _point(model, rng)
    J = _jacobians({"reduced_ode": f}, args)[0]
    x = args[0]
    for k in rng.choice(x.size, 6, replace=False):
        h = 1e-6 * max(abs(x[k]), 1e-3)
        xp, xm = x.copy(), x.copy()
        xp[k] += h
        xm[k] -= h
        col = (np.asarray(f(xp, *args[1:])) - np.asarray(f(xm, *args[1:]))).ravel() / (2 * h)
        assert np.abs(col - J[:, k]).max() <= 1e-6 * np.abs(J).max()


def _small(model):
    """reduced_ode alone, without its Jacobian blocks and reverse derivative: 50 kB of C for n = 1 where the
    whole library is 470 kB, and the cache's logic is the same: the three cache tests took 140 s, now 17 s (load 5)."""
    functions, _ = symbolic_functions(model)
    return [f for f in functions if f.name() == "reduced_ode"]


def test_library_is_cached_by_source_hash(models, tmp_path, monkeypatch, caplog):
    monkeypatch.setenv("CABLESWING_CACHE", str(tmp_path))
    functions = _small(models(1))
    with caplog.at_level(logging.INFO, logger="cableswing"):
        comp.compile_functions("t1", functions)
        comp.compile_functions("t1", functions)
    libs = list(tmp_path.glob("t1-*.so"))
    assert len(libs) == 1 and len([r for r in caplog.records if "compiling" in r.message]) == 1  # once, then found
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # no half-built leftovers


@pytest.mark.parametrize("damage", ["truncate", "digest"])
def test_a_damaged_cached_library_is_rebuilt_not_loaded(models, tmp_path, monkeypatch, damage):
    """A truncated .so, loaded, kills the process with a bus error: its digest is checked first."""
    monkeypatch.setenv("CABLESWING_CACHE", str(tmp_path))
    functions = _small(models(1))
    # built in another process: this one must not have the library mapped when it is damaged
    code = (
        "from cableswing.core import compiled as c, model as m, reduced_ode as r\n"
        "f, _ = r.symbolic_functions(m.load_model(1, 'paper', 'linear'))\n"
        "c.compile_functions('t2', [g for g in f if g.name() == 'reduced_ode'])\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True, env=dict(os.environ, CABLESWING_CACHE=str(tmp_path)))
    (lib,) = tmp_path.glob("t2-*.so")
    good = lib.read_bytes()
    if damage == "truncate":
        lib.write_bytes(good[: len(good) // 3])
    else:
        lib.with_name(lib.name + ".sha256").unlink()
    fns = comp.compile_functions("t2", functions)
    assert lib.read_bytes() == good and "reduced_ode" in fns
    x = np.zeros(fns["reduced_ode"].size1_in(0))
    assert np.all(np.isfinite(np.asarray(fns["reduced_ode"](x, *_point(models(1), np.random.default_rng(0))[1:]))))


def test_without_a_compiler_the_functions_run_in_the_vm_and_say_so(models, monkeypatch):
    monkeypatch.setenv("CABLESWING_NO_COMPILE", "1")
    comp.compiler.cache_clear()
    comp._warn_no_compiler.cache_clear()
    try:
        model = load_model(1, "paper", "linear")  # a fresh model: its cache holds no compiled functions
        with pytest.warns(RuntimeWarning, match="no C compiler"):
            fns = reduced_functions(model, compiled=True)
        assert fns["reduced_ode"].class_name() != "External"
    finally:
        comp.compiler.cache_clear()


def test_compile_error_names_the_library(tmp_path, monkeypatch):
    monkeypatch.setenv("CABLESWING_CACHE", str(tmp_path))
    with pytest.raises(comp.CompileError, match="broken"):
        comp._build("this is not C", tmp_path / "broken.so", comp.compiler()[0])
    assert not list(tmp_path.iterdir())  # nothing half-written


def test_scheme_is_adams_only_without_damping(models):
    model = models(2)
    assert ode_scheme(model, parameters(model, eta=0.0)) == "adams"
    assert ode_scheme(model, parameters(model, eta=1e-4)) == "bdf"
    assert ode_scheme(model, parameters(model, eta=0.0), "bdf") == "bdf"
    with pytest.raises(ValueError, match="solver.scheme"):
        ode_scheme(model, parameters(model), "rk4")


def test_compiled_and_vm_simulations_agree():
    """Adams needs no Jacobian, so both runs take the same steps on the same values up to round-off."""
    from cableswing import Simulation, load_case

    sc = load_case("paper-swing").replace(n=2, t_end=1.5, eta=1e-05, scheme="adams")
    a = Simulation(sc).run().ds.tension.values
    b = Simulation(sc.replace(compiled=False)).run().ds.tension.values
    assert np.abs(a - b).max() <= 1e-8 * np.abs(a).max()
