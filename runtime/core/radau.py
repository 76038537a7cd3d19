"""The reduced ODE integrated by Radau IIA (order 5, L-stable) in compiled C: runtime/core/radau5.c.

The integrator follows Hairer & Wanner's RADAU5: simplified Newton with the
Jacobian kept while Newton converges fast and the factorisations kept while
h changes little, the embedded error estimate filtered by (u1/h I - J)^-1,
the predictive (Gustafsson) step-size controller, dense output from the
collocation polynomial. It is written for x = (q, qd, w), q' = qd,
qd' = g(t, q, qd), w' = P(t, q, qd): the stage systems condense to size n_q
(see radau5.c), so paper n = 10 factorises 42 x 42 matrices rather than
86 x 86.

The library holds three parts, each CasADi-generated or hand-written C,
each compiled once into an object file cached by a hash of its source, the
compiler, the flags and the CasADi version (as runtime/compiled.py does), and
linked into one shared library: the model's reduced ODE and its Jacobian,
functions of (x, l, v, a, p) (0.76 MB of C for paper n = 10, compiled once per
model); the actuation profile t -> (l, v, a) (a few lines, once per profile);
radau5.c. One C call integrates a whole segment over its output grid, with no
Python in between. Where the model's functions have an SX form (the condensed
model's), what depends on the parameters alone is taken out of them
(:func:`split_parametric`) and evaluated once per run.

Tolerances are mapped as RADAU5 maps rtol, tol' = 0.1 tol^(2/3): its error
estimate is of order 3 against an order 5 solution, and with the mapping the
global error comes out close to rtol. RADAU5 maps atol to rtol' atol / rtol,
which grows as rtol shrinks (at atol 1e-9, rtol 1e-14 gives 4.6e-6, and
paper-swing's tensions go 10 N wrong); here atol is mapped by the same power
law, as a relative tolerance on a state of size ABS_SCALE:
atol' = ABS_SCALE 0.1 (atol / ABS_SCALE)^(2/3). Each internal tolerance then
depends on its own user tolerance alone and grows with it, and the mapping is
RADAU5's wherever atol / rtol = ABS_SCALE (the defaults).
"""

from __future__ import annotations

import ctypes
import hashlib
import os
import subprocess
import tempfile
import time as _time
from concurrent.futures import ThreadPoolExecutor
from functools import cache
from pathlib import Path

import casadi as ca
import numpy as np

from ..config.checks import ScenarioError
from .compiled import CompileError, cache_dir, compiler, digest_ok, write_digest
from .integration_loop import SolverError
from .model import Model
from .reduced_ode import independent, reduced_functions
from .shared_subfunctions import share

C_SOURCE = Path(__file__).with_name("radau5.c")
#: the generated Jacobian at CasADi's -O1 (compile time, see compiled.FLAGS; at -O0 the model's C compiles in
#: 3.0 s rather than 8.1 s but paper-swing's integration takes 21.7 s rather than 12.6 s); the right-hand side,
#: called 5 times a step, at -O2: one evaluation takes 16.6 us at -O3 against 21.8 us at -O1, and 11.17 us at
#: -O2 against 11.26 us at -O3 (benchmarks/radau_bench.py's piece costs, interleaved, two sittings), where paper
#: n = 10's 220 kB of C compile in 4.0 s at -O2, 5.2 s at -O3, 4.3 s at -O1; the integrator at -O3, which
#: vectorises the LU's row updates, and for this machine's own vector units where the compiler names them
#: (:func:`native_flags`): a real and a complex factorisation at nq = 42 take 122 us at -O3, 62 us with
#: -march=native (a dense 42 x 42 pair, quiet, this project's 2 GHz Xeon)
GEN_FLAGS = ("-O1", "-fPIC")
ODE_FLAGS = ("-O2", "-fPIC")
RADAU_FLAGS = ("-O3", "-fPIC")
#: RADAU5's defaults: at most NIT Newton iterations; keep J after a step whose Newton contraction was below THET.
#: Measured on paper-swing (n = 10, eta = 1e-4 s), THET 0.1 (Hairer & Wanner's advice for costly Jacobians, and
#: one costs 13 right-hand sides here) or NIT 10 change neither the steps (1776 .. 1786) nor the time.
NIT = 7
THET = 0.001
#: w (the work integrals) is in the Newton iteration (exactly, by the triangular block: no larger LU) and in the
#: error test, as in CVODES; WORK_SCALE already takes it out of step-size control: without it in the test,
#: 1777 steps, with it 1786 (paper-swing n = 10, eta = 1e-4 s)
FAILURES = {
    1: "too many steps (solver.max_steps = {max_steps} within one output interval)",
    2: "step size too small (h = {h:.3g} s): the error test or Newton's iteration keeps failing",
    3: "the Newton matrix was singular five times",
    4: "the right-hand side or its Jacobian is not finite (NaN or inf)",
    5: "bad input (no output times, or out of memory)",
}
#: the state size [SI units of each state] at which atol is mapped as a relative tolerance: the default solver's
#: atol / rtol (1e-9 / 1e-6), so that the defaults, and the converged model's 1e-11 / 1e-8, map as in RADAU5.
#: Measured on paper-swing (enriched n = 1, 2 s) against CVODES at rtol 1e-13: at atol 1e-9, rtol 1e-8, 1e-12 and
#: 1e-14 are 8.3e-3, 4.3e-3 and 4.1e-3 N from it (RADAU5's mapping: 2.1e-2, 0.76 and 10.5 N)
ABS_SCALE = 1e-3
STATS = ("steps", "accepted", "rejected", "jacobians", "lu", "rhs", "newton_iters", "solves", "newton_failures")


class RadauError(SolverError):
    """The Radau integrator failed; ``t`` is where, ``reason`` why."""

    def __init__(self, t: float, reason: str):
        super().__init__(f"Radau IIA failed at t = {t:.9g} s: {reason}")
        self.t, self.reason = t, reason


def coefficients() -> np.ndarray:
    """Radau IIA's constants for radau5.c: T, T^-1, the eigenvalues of A^-1 (u1, alpha +- i beta), c1, c2, dd.

    A^-1 = T diag(u1, [[alpha, -beta], [beta, alpha]]) T^-1, with T's first column of unit length and the complex
    eigenvector scaled to end in 1 (RADAU5's normalisation). dd gives the error estimate's combination of the
    stages (Hairer & Wanner IV.8, (8.19)-(8.20)).
    """
    s6 = np.sqrt(6.0)
    c = np.array([(4 - s6) / 10, (4 + s6) / 10, 1.0])
    # A from the collocation conditions sum_j a_ij c_j^(k-1) = c_i^k / k
    V = np.vander(c, 3, increasing=True)
    A = (c[:, None] ** np.arange(1, 4) / np.arange(1, 4)) @ np.linalg.inv(V)
    lam, vec = np.linalg.eig(np.linalg.inv(A))
    real = int(np.argmin(np.abs(lam.imag)))
    cplx = int(np.argmax(lam.imag))
    vr = np.real(vec[:, real])
    vr = vr / np.linalg.norm(vr) * np.sign(vr[-1])
    vc = vec[:, cplx] / vec[-1, cplx]
    T = np.column_stack([vr, vc.real, -vc.imag])
    TI = np.linalg.inv(T)
    dd = np.array([-13 - 7 * s6, -13 + 7 * s6, -1.0]) / 3
    return np.concatenate([T.ravel(), TI.ravel(), [lam[real].real, lam[cplx].real, lam[cplx].imag], c[:2], dd])


def radau_tolerances(rtol: float, atol: float) -> tuple[float, float]:
    """The integrator's internal tolerances for the user's (rtol, atol); see the module's docstring.

    Each is an increasing function of its own user tolerance only: tightening rtol or atol never loosens either.
    """
    return _internal(rtol), ABS_SCALE * _internal(atol / ABS_SCALE)


def _internal(tol: float) -> float:
    """RADAU5's internal relative tolerance for a user's relative tolerance ``tol``."""
    return 0.1 * tol ** (2.0 / 3.0)


def model_functions(model: Model) -> tuple[ca.Function, ca.Function]:
    """(x, l, v, a, p) -> xdot and (x, l, v, a, p) -> dxdot/dx of the reduced ODE (CasADi, not compiled)."""
    fns = reduced_functions(model, compiled=False)
    ode, jx = fns["reduced_ode"], fns["reduced_ode_jac_x"]
    X = ode.mx_in()
    # CasADi's Jacobian takes the nominal output xdot as an input; where it does not use it (the models
    # generated so far), a zero keeps the right-hand side out of the Jacobian's C: paper n = 10, 751 -> 657 kB
    used = jx.sparsity_jac(jx.n_in() - 1, 0).nnz() > 0
    xdot = ode(*X) if used else ca.MX.zeros(ode.sparsity_out(0))
    return ode, ca.Function("reduced_ode_jac", X, [jx(*X, xdot)])


def _generate(unit: str, functions: dict[str, ca.Function]) -> str:
    """C of the functions under the names radau5.c calls, inputs and outputs dense; ``unit`` prefixes
    CasADi's helper symbols, which are global: units linked together need different ones.

    Each is generated as one SX function: an MX wrapper around it costs a copy of every input and a densify
    of every output per call, 8 % of the condensed model's integration time (perf, paper-swing)."""
    cg = ca.CodeGenerator(f"{unit}.c", {"with_header": False})
    for name, f in functions.items():
        sym = ca.SX if f.is_a("SXFunction") else ca.MX  # split_parametric made SX what can be
        args = [sym.sym(f"i{k}", *f.size_in(k)) for k in range(f.n_in())]
        opts = {"cse": True} if sym is ca.SX else {}
        cg.add(ca.Function(name, args, [ca.densify(y) for y in f.call(args)], opts))
    return cg.dump()


def split_parametric(ode: ca.Function, jac: ca.Function) -> tuple[ca.Function, ca.Function, ca.Function]:
    """ode and jac with what depends on the parameters alone taken out: (ode, jac) of (x, l, v, a, k) and
    ``parameters``: p -> k = (p, the parametric subexpressions), evaluated once per run rather than at every call.

    The static shapes' and mode integrals' parameter terms (divisions by L, E A, ...) are in every right-hand
    side otherwise: the condensed model's right-hand side goes from 2125 to 2019 operations and its Jacobian from
    6177 to 5849, for 5 % of its integration time (enriched n = 1, paper-swing). Functions that SX cannot
    evaluate (the full model's reduced ODE, whose sparse LDL solve is MX only) come back as they are, with no
    ``parameters`` (k = p).
    """
    X = [ca.SX.sym(f"i{k}", *ode.size_in(k)) for k in range(ode.n_in())]
    try:
        xdot, J = ode.call(X)[0], jac.call(X)[0]
    except RuntimeError:
        return ode, jac, None
    p = X[4]
    exprs, symbols, values = ca.extract_parametric([xdot, J], p)
    k = ca.vertcat(p, *symbols)
    cse = {"cse": True}
    parameters = ca.Function("radau_parameters", [p], [ca.vertcat(p, *values)], ["p"], ["k"], cse)
    return (
        ca.Function(ode.name(), X[:4] + [k], [exprs[0]], cse),
        ca.Function(jac.name(), X[:4] + [k], [exprs[1]], cse),
        parameters,
    )


@cache
def native_flags(cc: str) -> tuple[tuple[str, ...], str]:
    """(flags, the target they resolve to) for compiling radau5.c for this machine: -march=native with
    -ffp-contract=off, so that the vector units change the speed and not the arithmetic (no fused multiply-adds:
    the same results as without); ((), "") where the compiler does not say what native is (it then could not
    key the cache by it, and the cache may be shared between machines)."""
    try:
        res = subprocess.run([cc, "-march=native", "-Q", "--help=target"], capture_output=True, text=True, timeout=30)
    except (OSError, subprocess.SubprocessError):
        return (), ""
    if res.returncode or "-march=" not in res.stdout:
        return (), ""
    return ("-march=native", "-ffp-contract=off"), res.stdout


def radau_object(cc: tuple, progress=None) -> Path:
    """radau5.c compiled for this machine (:func:`native_flags`), cached by the target too."""
    flags, target = native_flags(cc[0])
    return _cached_object(C_SOURCE.read_text(), RADAU_FLAGS + flags, "radau5", cc, progress, target)


def _cached_object(src: str, flags: tuple, stem: str, cc: tuple, progress=None, target: str = "") -> Path:
    """src compiled to an object file in the cache, named by a hash of src, the compiler, the flags and the
    ``target`` they resolve to."""
    key = hashlib.sha256("\0".join([src, cc[1], " ".join(flags), ca.__version__, target]).encode()).hexdigest()
    obj = cache_dir() / f"{stem}-{key[:20]}.o"
    if not digest_ok(obj):
        if progress and len(src) > 50000:
            progress(f"compiling {stem} ({len(src) // 1000} kB of C) into {obj.parent}")
        _run_cc([cc[0], *flags, "-c", "{src}", "-o", "{out}"], src, obj, cc[0])
    return obj


def _run_cc(cmd: list, src: str | None, out: Path, cc: str) -> None:
    out.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=out.parent, prefix=".build-") as tmp:
        c_file, tmp_out = Path(tmp) / "src.c", Path(tmp) / out.name
        if src is not None:
            c_file.write_text(src)
        res = subprocess.run(
            [str(c_file) if k == "{src}" else str(tmp_out) if k == "{out}" else k for k in cmd],
            capture_output=True,
            text=True,
        )
        if res.returncode != 0:
            raise CompileError(f"{cc} failed building {out.name}:\n{res.stderr[-2000:]}")
        os.replace(tmp_out, out)  # atomic: another process never sees half a file
    write_digest(out)  # checked before the file is used again (a damaged library would crash the process)


def _load(path: Path) -> ctypes.CDLL:
    lib = ctypes.CDLL(str(path))
    dp, ip = ctypes.POINTER(ctypes.c_double), ctypes.c_int
    lib.radau5_solve.restype = ctypes.c_int
    lib.radau5_solve.argtypes = [dp, ip, ip, ctypes.c_double, ip, dp, dp, dp, dp, ctypes.POINTER(ctypes.c_longlong), dp]
    lib.radau5_time.restype = ctypes.c_double  # benchmarks/radau_bench.py
    lib.radau5_time.argtypes = [ip, dp, ip, ip, ctypes.c_double, dp, dp, ip]
    lib.radau5_stage_solve.restype = ctypes.c_int  # tests/test_radau.py
    lib.radau5_stage_solve.argtypes = [dp, ip, ip, ctypes.c_double, dp, dp, ctypes.c_double, dp]
    return lib


def _compiler() -> tuple[str, str]:
    cc = compiler()
    if cc is None:
        raise CompileError(
            "solver.integrator = 'radau' needs a C compiler (set CC, or install gcc); "
            "use solver.integrator = 'cvodes' without one"
        )
    return cc


def model_object(name: str, ode: ca.Function, jac: ca.Function, progress=None) -> tuple[Path, ...]:
    """The model's part of the library (radau_ode, radau_jac) as cached object files: compiled once per
    model, however many actuation profiles they are linked with.

    The right-hand side and the Jacobian are two units, compiled side by side, radau5.c after the right-hand
    side; the Jacobian's unit calls the right-hand side's copy of the subfunctions both contain
    (:mod:`.shared_subfunctions`). For paper n = 10: the Jacobian's unit 6.2 s at -O1 beside the right-hand
    side's 4.0 s at -O2 and radau5.c's 1.8 s, where the Jacobian's unit with its own copy took 10.6 s and both
    as one unit 13 s."""
    cc = _compiler()
    ode_src, jac_src = share(
        _generate("radau_model_ode", {"radau_ode": ode}),
        _generate("radau_model_jac", {"radau_jac": jac}),
        "radau_shared_",
    )
    sources = [(jac_src, GEN_FLAGS, f"{name}_radau_jac"), (ode_src, ODE_FLAGS, f"{name}_radau_ode")]

    def build(k: int) -> Path:
        obj = _cached_object(*sources[k], cc, progress)
        if k == len(sources) - 1:
            radau_object(cc)  # shared by every model: cached once per machine
        return obj

    with ThreadPoolExecutor(max_workers=min(len(sources), os.cpu_count() or 1)) as pool:
        return tuple(pool.map(build, range(len(sources))))


def compile_integrator(
    model_objs: tuple[Path, ...], act: ca.Function, n_x: int, n_p: int, parameters: ca.Function | None = None
) -> ctypes.CDLL:
    """radau5.c, the model's object file and the actuation profile, linked into one library (cached), loaded.

    Parameters
    ----------
    model_objs : tuple of Path
        From :func:`model_object`: radau_ode and radau_jac, functions of (x, l, v, a, k). x must be
        (q, qd, w) with q' = qd and w' independent of w: radau5.c condenses its linear systems on that.
    act : casadi.Function
        t -> (l, v, a), the actuation; compiled alone (a few lines of C) and linked.
    n_x, n_p : int
        Sizes of x and of the parameter vector p.
    parameters : casadi.Function, optional
        p -> k, the functions' parameter vector (from :func:`split_parametric`); none: k = p.

    Returns
    -------
    ctypes.CDLL
        With ``n_x``, ``n_p`` and ``parameters`` as attributes (see :func:`library_parameters`).
    """
    cc = _compiler()
    objs = [
        *model_objs,
        _cached_object(_generate("radau_actuation", {"radau_act": act}), GEN_FLAGS, "radau_act", cc),
        radau_object(cc),
    ]
    key = hashlib.sha256("\0".join(o.name for o in objs).encode()).hexdigest()
    path = cache_dir() / f"{model_objs[0].name.split('-')[0].removesuffix('_jac')}-{key[:20]}.so"
    if not digest_ok(path):
        _run_cc([cc[0], "-shared", *map(str, objs), "-o", "{out}", "-lm"], None, path, cc[0])
    lib = _load(path)
    lib.n_x, lib.n_p, lib.parameters = n_x, n_p, parameters
    return lib


def library_parameters(lib: ctypes.CDLL, p) -> np.ndarray:
    """The parameter vector the library's C functions take, for the model's parameters ``p``."""
    if np.size(p) != lib.n_p:
        raise ScenarioError(f"p has {np.size(p)} values; the library's functions take {lib.n_p}")
    p = np.asarray(p, float).ravel()
    k = p if lib.parameters is None else np.asarray(lib.parameters(p)).ravel()
    return np.ascontiguousarray(k, float)


def library(model: Model, actuation: ca.Function, progress=None) -> ctypes.CDLL:
    """The compiled integrator of the model's reduced ODE with this actuation, from the cache or the C compiler."""
    return model_library(model, actuation, "reduced", lambda: model_functions(model), progress)


def model_library(model: Model, actuation: ca.Function, kind: str, functions, progress=None) -> ctypes.CDLL:
    """The compiled integrator of one of the model's ODEs (``kind``) with this actuation.

    ``functions() -> (ode, jac)``, functions of (x, l, v, a, p) in the form :func:`compile_integrator` takes,
    is called once per model and kind; its object file is linked with each actuation.
    """
    key = ("radau", kind, actuation.serialize())
    if key not in model.cache:
        part = ("radau_model", kind)
        if part not in model.cache:
            ode, jac = functions()
            n_x, n_p = ode.size1_in(0), ode.size1_in(4)
            ode, jac, parameters = split_parametric(ode, jac)
            stem = model.name.replace("-", "_") + ("" if kind == "reduced" else f"_{kind}")
            model.cache[part] = (model_object(stem, ode, jac, progress), n_x, n_p, parameters)
        obj, n_x, n_p, parameters = model.cache[part]
        model.cache[key] = compile_integrator(obj, actuation, int(n_x), int(n_p), parameters)
    return model.cache[key]


def ptr(a: np.ndarray):
    return a.ctypes.data_as(ctypes.POINTER(ctypes.c_double))


def check_options(opts) -> None:
    for key, low in (("rtol", 0.0), ("atol", 0.0)):
        value = getattr(opts, key)
        if not (np.isfinite(value) and value > low):
            raise ScenarioError(f"solver.{key} = {value!r}: the Radau integrator needs a finite number > 0")
    if not (isinstance(opts.max_steps, (int, np.integer)) and opts.max_steps >= 1):
        raise ScenarioError(f"solver.max_steps = {opts.max_steps!r}: expected an integer >= 1")
    if not (np.isfinite(opts.max_step) and opts.max_step >= 0):
        raise ScenarioError(f"solver.max_step = {opts.max_step!r}: expected a step in s >= 0 (0: no limit)")


def option_vector(opts, h0: float = 0.0) -> np.ndarray:
    """radau5.c's opt[]: internal tolerances, h limits, max_steps, Jacobian reuse, Newton iterations, constants."""
    rtol, atol = radau_tolerances(opts.rtol, opts.atol)
    return np.concatenate([[rtol, atol, opts.max_step, h0, opts.max_steps, THET, NIT], coefficients()])


def solve_segment(lib: ctypes.CDLL, nq: int, p, t0: float, tout, x0, opts, h0: float = 0.0):
    """Integrate one segment in one C call, starting afresh (no history) from ``x0`` at ``t0``.

    Parameters
    ----------
    lib : ctypes.CDLL
        From :func:`library` or :func:`compile_integrator`.
    nq : int
        Number of positions q in x = (q, qd, w).
    p : array_like
        The parameter vector.
    t0 : float
        Start time [s].
    tout : array_like
        Output times [s], increasing, all after t0; the last is the segment's end.
    x0 : array_like
        State at t0.
    opts : SolverOptions
        rtol, atol, max_steps (per output interval, as CVODES counts them), max_step [s] (0: none).
    h0 : float
        First step to try [s]; 0: RADAU5's 1e-6 s.

    Returns
    -------
    X : ndarray, shape (len(tout), len(x0))
        States at tout.
    stats : dict
        steps, accepted, rejected, jacobians, lu (pairs of real and complex factorisations), rhs,
        newton_iters, solves, newton_failures.
    h_next : float
        The step the controller proposes next [s].

    Raises
    ------
    RadauError
        (a SolverError) with the time reached and the reason.
    """
    tout = np.ascontiguousarray(tout, float)
    _check(lib, nq, t0, tout, x0, opts)
    return _solve(lib, nq, library_parameters(lib, p), t0, tout, x0, opts, h0)


def _check(lib: ctypes.CDLL, nq: int, t0: float, tout: np.ndarray, x0, opts) -> None:
    check_options(opts)
    x0 = np.asarray(x0, float)
    if tout.ndim != 1 or tout.size == 0 or tout[0] <= t0 or np.any(np.diff(tout) <= 0):
        raise ScenarioError(f"tout = {tout!r}: expected increasing output times after t0 = {t0!r} s")
    if x0.shape != (lib.n_x,) or not 0 <= lib.n_x - 2 * nq:
        raise ScenarioError(
            f"x0 has shape {x0.shape} and nq = {nq}: the library integrates x of size {lib.n_x} "
            "= (q, qd, w) with 2 nq <= size"
        )


def _solve(lib: ctypes.CDLL, nq: int, k: np.ndarray, t0: float, tout: np.ndarray, x0, opts, h0: float = 0.0):
    """:func:`solve_segment` on checked input, with the library's parameter vector ``k``."""
    y = np.array(x0, float)
    n = y.size
    yout = np.zeros((tout.size, n))
    st = (ctypes.c_longlong * len(STATS))()
    info = np.zeros(3)
    ov = option_vector(opts, h0)
    rc = lib.radau5_solve(
        ptr(k), nq, n - 2 * nq, float(t0), tout.size, ptr(tout), ptr(y), ptr(yout), ptr(ov), st, ptr(info)
    )
    stats = dict(zip(STATS, (int(v) for v in st)))
    if rc:
        raise RadauError(float(info[0]), FAILURES[rc].format(max_steps=opts.max_steps, h=info[2]))
    return yout, stats, float(info[1])


def run_segments(model: Model, actuation: ca.Function, x0, p, grid, segs, opts, progress=None):
    """Integrate the reduced ODE segment by segment, each started afresh from the state reached.

    Parameters
    ----------
    model : Model
        A linear-constraint model (the reduced ODE).
    actuation : casadi.Function
        t -> (l, v, a); compiled into the integrator's right-hand side.
    x0 : array_like
        (p1, p1d, w) at t = 0.
    p : array_like
        The model's parameter vector.
    grid, segs
        The output grid and the segments (start, output times relative to it) from ``integration_loop.output_segments``:
        segments end at every break point of the actuation.
    opts : SolverOptions
        rtol, atol, max_steps, max_step.
    progress : tqdm-like, optional
        Updated with the simulated seconds of each segment.

    Returns
    -------
    tuple
        What the CVODES path (integration_loop.run_chunks) returns: (states on the grid (K, n_x), None,
        wall time [s] of the C calls, steps, statistics as in :func:`solve_segment`, summed).
    """
    return run_library(library(model, actuation), len(independent(model)), x0, p, grid, segs, opts, progress)


def run_library(lib: ctypes.CDLL, nq: int, x0, p, grid, segs, opts, progress=None):
    """:func:`run_segments` on a library of any ODE in the form x = (q, qd, w) with ``nq`` positions (the reduced
    ODE's, or the condensed model's from :func:`cableswing.core.condensed.radau_library`)."""
    x = np.asarray(x0, float)
    xs, stats = [x], dict.fromkeys(STATS, 0)
    tic = _time.perf_counter()
    k = library_parameters(lib, p)  # in the wall time: once per run
    wall = _time.perf_counter() - tic
    for t0, tout in segs:
        times = np.round(t0 + np.asarray(tout), 12)
        _check(lib, nq, t0, times, x, opts)
        tic = _time.perf_counter()
        # afresh, from RADAU5's first step: starting from the previous segment's last step instead saves
        # 4 of 1787 steps (paper-swing n = 10, eta = 1e-4 s)
        X, st, _ = _solve(lib, nq, k, t0, times, x, opts)
        wall += _time.perf_counter() - tic
        for name, v in st.items():
            stats[name] += v
        xs += list(X[np.isin(times, grid)])
        x = X[-1]
        if progress is not None:
            progress.update(float(tout[-1]))
    return np.array(xs), None, wall, stats["steps"], stats
