"""The condensed model (``model.reduction = "condensed"``): cables in their static response to the platform.

Quasi-static condensation of the cables (Guyan reduction, with the whole
nonlinear platform kept): for a platform pose and actuator positions l, cable
i's modal coordinates are those of its static equilibrium under its
constraint U1_i^T q_i = -d_i, d_i = G_p,i pose + C_i l + g_i(0) (linear
constraints only). With the cable stiffness K_i = EA_i/L_i kappa and the
gravity load f_i(l_i) of the hanging segment,

    q_i = t_i d_i + B_i f_i(l),  t_i = -K_i^-1 U1_i / (U1_i^T K_i^-1 U1_i),  B_i = (I + t_i U1_i^T) K_i^-1.

t_i and B_i depend on the parameters only (K_i and U1_i are constant: this
is checked on the generated functions, :func:`check_structure`); they are
computed once per parameter vector, as the input ``c`` of every function
here, and not baked into the C. So q = T pose + t0(l), T = dq/dpose is
constant and t0 is affine in l except for the gravity load, whose boundary
xi_v = (s_v - l) / L moves with l; that term (2e-6 m of cable coordinate
per metre of l on paper-swing, against 1 for the end displacement) is kept
exactly, so the static state at t = 0 is the full model's, and qdd carries
its curvature: qd = T pose_d + J_l v, qdd = T pose_dd + J_l a + (dJ_l/dl v) v.

Lagrange's equations are projected on T (Galerkin): T^T M T pose_dd =
T^T (Q - M (J_l a + (dJ_l/dl v) v)). The state is x = (pose, pose_d, w): 12
states and the two work integrals of docs/model.md section 11. The tensions
are the projection on J_l, lam = -C^-T J_l^T (M qdd - Q), which is the
joint force of each cable in static equilibrium under all its loads,
d'Alembert's included (mode-acceleration recovery): lam_i = -k_i (d_i +
U1_i^T K_i^-1 f_i), k_i = 1 / (U1_i^T K_i^-1 U1_i). With that choice the
neglected cable forces (M qdd - Q - G^T lam, orthogonal to T and J_l) do no
work, so the energy balance holds as for the full model (measured 1e-7 of
the actuator work at rtol 1e-7). Linearised about the static state it gives
tilt 2.21734 Hz and bounce 5.31039 Hz on paper-swing (exact 2.21734, 5.31038).

What it neglects: the cables' own dynamics, that is the axial cable
vibration (the lowest cable mode of paper-swing is at 131.685 Hz), hence the
kilohertz content of the tensions at the actuation's break points: a jump of
acceleration rings the full model's cables, while the condensed tensions
jump at once to their quasi-static share of the cables' inertia. Measured on
paper-swing against the converged model (enriched n = 16, rtol 1e-10): 1.8 N
at the sample after the 1 s break, at any E (also with E x 1e4, where the
rest agrees to 0.05 N), and 3.1 N undamped after 20 s of the ringing the
full model keeps. The basis only enters through the static shape: the
enriched basis holds it exactly at any n (n = 1 suffices); the paper basis
is 2 % too stiff at n = 10, and its platform frequencies drift out of phase.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from ..config.checks import ScenarioError
from ..config.sections import SCHEMES, SolverSection
from ..config.solver_paths import check_combination
from . import radau
from .compiled import model_functions
from .integration_loop import Trajectory, integrator_options, output_segments, run_chunks
from .model import Model
from .ode import compiled_outputs
from .reduced_ode import SLACK_SCALE, WORK_SCALE, n_integrals
from .slack import CONDENSED_NOTE, assess, ode_advance

INPUTS = ("x", "l", "v", "a", "p", "c")
#: relative size of U1^T K^-1 U1 against |U1|^2 / |K| below which a cable's static response is refused
SINGULAR = 1e-12


def pose_indices(model: Model) -> list[int]:
    """Positions in q of the platform pose (x, y, z, alpha, beta, gamma)."""
    return [model.q_names.index(k) for k in model.pose_names]


def refuse_unless_condensable(model: Model, method: str = "ode") -> None:
    """ScenarioError unless the solver paths have the condensation for this model's constraint and ``method``."""
    check_combination(reduction="condensed", constraint=model.constraint, method=method)


class CableStatics:
    """The cables' static terms in SX: stiffness K (n_c x n_c), gravity load f(l), constraint rows U1."""

    def __init__(self, model: Model):
        n, m = model.n_q, model.m
        self.cables = [k for k in range(n) if k not in set(pose_indices(model))]
        self.q, self.l = ca.SX.sym("q", n), ca.SX.sym("l", m)
        self.p = ca.SX.sym("p", len(model.p_names))
        z, zm = ca.SX.zeros(n), ca.SX.zeros(m)
        Q = model["generalized_forces"](self.q, z, self.l, zm, zm, self.p)[self.cables]
        self.K = -ca.jacobian(Q, self.q[self.cables])
        self.coupling = ca.jacobian(Q, self.q[pose_indices(model)])
        self.f = ca.substitute(Q, self.q, z)
        self.G = model["constraint_jacobian"](z, z, zm, zm, zm, self.p)[:, self.cables]
        self.model = model


def check_structure(model: Model) -> None:
    """Refuse a model whose cable stiffness or constraint rows vary with q or l, or that couples cables.

    The condensation's matrices are constant only if they do not: true of the generated linear models
    (elastic energy quadratic, gravity linear in q), checked here rather than assumed.
    """
    s = CableStatics(model)
    ql = ca.vertcat(s.q, s.l)
    if ca.depends_on(s.K, ql) or ca.depends_on(s.G, ql) or ca.depends_on(s.coupling, ql):
        raise ScenarioError(f"model {model.name}: cable stiffness or constraint depends on q or l; cannot condense")
    if ca.depends_on(s.f, s.q):
        raise ScenarioError(f"model {model.name}: the cables' load at rest depends on q; cannot condense")
    if s.coupling.nnz() and not ca.is_equal(ca.simplify(s.coupling), ca.SX.zeros(s.coupling.shape)):
        raise ScenarioError(f"model {model.name}: cable forces depend on the pose; cannot condense")
    pattern = np.array(model["mass_matrix"].sparsity_out(0)) != 0
    blocks = [list(range(i * model.n_b, (i + 1) * model.n_b)) for i in range(model.m)] + [pose_indices(model)]
    if sum(pattern[np.ix_(b, b)].sum() for b in blocks) != pattern.sum():
        raise ScenarioError(f"model {model.name}: the mass matrix is not block diagonal (cables, platform)")


def statics_function(model: Model) -> ca.Function:
    """p -> (K, G_c): the cables' stiffness and constraint rows, numbers for one parameter vector."""
    key = "condensed_statics"
    if key not in model.cache:
        check_structure(model)
        s = CableStatics(model)
        model.cache[key] = ca.Function(key, [s.p], [s.K, s.G])
    return model.cache[key]


def data_size(model: Model) -> int:
    """Length of c: per cable, t_i (n_b) then B_i (n_b x n_b, column-major)."""
    return model.m * (model.n_b + model.n_b**2)


def data_function(model: Model) -> ca.Function:
    """p -> c, the static-response data (t_i, B_i per cable), differentiable in p (sensitivities, optimisers)."""
    key = "condensed_data"
    if key not in model.cache:
        p = ca.MX.sym("p", len(model.p_names))
        model.cache[key] = ca.Function(key, [p], [data_expressions(model, p)], ["p"], ["c"])
    return model.cache[key]


def data_expressions(model: Model, p):
    """c as an expression of p, MX or SX (SX: a rig design's plant, in which every input is SX)."""
    K, G = statics_function(model)(p)
    parts = []
    for i in range(model.m):
        b = model.cable_block(i)
        Ki, u = K[b, b], G[i, b].T
        Kinv = ca.solve(Ki, type(p).eye(model.n_b))
        t = -(Kinv @ u) / (u.T @ Kinv @ u)
        parts += [t, ca.vec(Kinv + t @ (u.T @ Kinv))]
    return ca.vertcat(*parts)


def condensation_data(model: Model, p) -> np.ndarray:
    """c for one parameter vector, computed once; ScenarioError where a cable's static response is singular."""
    refuse_unless_condensable(model)
    K, G = (np.asarray(x) for x in statics_function(model)(np.asarray(p, float)))
    for i in range(model.m):
        b = model.cable_block(i)
        Ki, u = K[b, b], G[i, b]
        scale = max(np.abs(Ki).max(), np.finfo(float).tiny)
        eig = np.linalg.eigvalsh(0.5 * (Ki + Ki.T) / scale)
        if eig.min() <= SINGULAR * eig.max() or not np.allclose(Ki, Ki.T, rtol=1e-12, atol=1e-12 * scale):
            raise ScenarioError(
                f"model.reduction = 'condensed': cable {i + 1}'s static response is singular: its stiffness "
                f"E A / L kappa has eigenvalues {(eig * scale).tolist()} (check E and A of cable {i + 1})"
            )
        if u @ np.linalg.solve(Ki, u) <= SINGULAR * (u @ u) / scale:
            raise ScenarioError(
                f"model.reduction = 'condensed': cable {i + 1}'s end displacement has no static response "
                f"(constraint row U1 = {u.tolist()})"
            )
    return np.asarray(data_function(model)(np.asarray(p, float))).ravel()


class CondensedSymbols:
    """The condensed system in SX: q(pose, l), its rates, the projected Mr and r, and the tensions."""

    def __init__(self, model: Model):
        m, n, nb = model.m, model.n_q, model.n_b
        self.p, self.c = ca.SX.sym("p", len(model.p_names)), ca.SX.sym("c", data_size(model))
        self.x = ca.SX.sym("x", 12 + n_integrals(m))
        self.l, self.v, self.a = (ca.SX.sym(k, m) for k in ("l", "v", "a"))
        pose, pose_d = self.x[:6], self.x[6:12]
        self.q = self.static_response(model, pose)
        self.T, Jl = ca.jacobian(self.q, pose), ca.jacobian(self.q, self.l)
        self.qd = self.T @ pose_d + Jl @ self.v
        bias = Jl @ self.a + ca.jtimes(Jl @ self.v, self.l, self.v)  # qdd = T pose_dd + bias
        self.model = model
        args = (self.q, self.qd, self.l, self.v, self.a, self.p)
        self.M, self.Q = model["mass_matrix"](*args), model["generalized_forces"](*args)
        # T^T M T by T's structure (pose rows I, cable i's rows t_i G_p,i; M block diagonal): 1687 -> 1559
        # operations for Mr and r, measured on enriched n = 1
        Gp = ca.jacobian(self.d, pose)
        self.Mr = self.M[self.pose, self.pose] + Gp.T @ ca.diag(self.cable_projection(self.M @ self.T_c)) @ Gp
        self.r = self.project(self.Q - self.M @ bias, Gp)
        zn, zm = ca.SX.zeros(n), ca.SX.zeros(m)
        C = ca.jacobian(model["constraint"](zn, zn, self.l, zm, zm, self.p), self.l)
        self.bias, self.Jl, self.C, self.model, self.n_b = bias, Jl, C, model, nb

    def static_response(self, model: Model, pose: ca.SX) -> ca.SX:
        """q with the cables in static equilibrium at this pose and l (the module docstring's formula)."""
        m, n, nb = model.m, model.n_q, model.n_b
        zm = ca.SX.zeros(m)
        q = ca.SX.zeros(n)
        q[pose_indices(model)] = pose
        d = model["constraint"](q, ca.SX.zeros(n), self.l, zm, zm, self.p)  # the cable coordinates are 0 in q yet
        s = CableStatics(model)
        f = ca.substitute(s.f, ca.vertcat(s.l, s.p), ca.vertcat(self.l, self.p))
        out, self.t = [None] * m, [None] * m
        for i in range(m):
            k = i * (nb + nb**2)
            t, B = self.c[k : k + nb], ca.reshape(self.c[k + nb : k + nb + nb**2], nb, nb)
            out[i], self.t[i] = t * d[i] + B @ f[i * nb : (i + 1) * nb], t
        self.cables = [k for k in range(n) if k not in set(pose_indices(model))]
        self.pose, self.d = pose_indices(model), d
        q[self.cables] = ca.vertcat(*out)
        # dq / dd_i: cable i's static shape in its own block (for the structured projections)
        self.T_c = ca.SX(n, m)
        for i in range(m):
            self.T_c[i * nb : (i + 1) * nb, i] = self.t[i]
        return q

    def cable_projection(self, y: ca.SX) -> ca.SX:
        """t_i^T y_i per cable: rows (cable blocks) of y projected on each cable's static shape."""
        nb = self.model.n_b
        rows = [self.t[i].T @ y[i * nb : (i + 1) * nb, i if y.shape[1] > 1 else 0] for i in range(len(self.t))]
        return ca.vertcat(*rows)

    def project(self, y: ca.SX, Gp: ca.SX) -> ca.SX:
        """T^T y: the pose rows plus G_p^T (t_i^T y_i)."""
        return y[self.pose] + Gp.T @ self.cable_projection(y)

    @property
    def inputs(self):
        return [self.x, self.l, self.v, self.a, self.p, self.c]

    def recover(self, acc):
        """(qdd, lam): the tensions from the projection on J_l, lam = -C^-T J_l^T (M qdd - Q)."""
        qdd = self.T @ acc + self.bias
        lam = -ca.solve(self.C.T, self.Jl.T @ (self.M @ qdd - self.Q))
        return qdd, lam


def symbolic_functions(model: Model) -> tuple[list[ca.Function], dict]:
    """condensed_ode, its Jacobian blocks, its reverse derivative and condensed_outputs (not compiled), all of
    (x, l, v, a, p, c)."""
    s = CondensedSymbols(model)
    # Mr is 6 x 6: solved symbolically (a few hundred operations), so that CasADi differentiates the whole
    # right-hand side itself
    acc = ca.solve(s.Mr, s.r)
    qdd, lam = s.recover(acc)
    force = model["actuator_force"](s.q, s.qd, s.l, s.v, s.a, s.p, qdd, lam)
    dissipation = model["dissipation"](s.q, s.qd, s.l, s.v, s.a, s.p)
    power = WORK_SCALE * ca.vertcat(ca.dot(force, s.v), 2 * dissipation)
    slack = SLACK_SCALE * ca.fmax(0, -lam) ** 2  # cableswing.core.slack
    xdot = ca.vertcat(s.x[6:12], acc, power, slack)
    # every generated function called on SX expands with its own sin and cos of the same angles: common
    # subexpression elimination takes the right-hand side from 2621 operations (80 sin and cos) to 2235 (28)
    cse = {"cse": True}
    ode = ca.Function("condensed_ode", s.inputs, [xdot], list(INPUTS), ["xdot"], cse)
    out = ca.SX.sym("out_xdot", xdot.sparsity())
    names = list(INPUTS) + ["out_xdot"]
    jx = [ca.jacobian(xdot, s.x)]
    jac_x = ca.Function("condensed_ode_jac_x", s.inputs + [out], jx, names, ["jac_xdot_x"], cse)
    ju, ju_names = [ca.jacobian(xdot, u) for u in s.inputs[1:]], [f"jac_xdot_{k}" for k in INPUTS[1:]]
    jac_u = ca.Function("condensed_ode_jac_u", s.inputs + [out], ju, names, ju_names, cse)
    recovered = [s.q, s.qd, qdd, lam]
    outputs = ca.Function("condensed_outputs", s.inputs, recovered, list(INPUTS), ["q", "qd", "qdd", "lam"], cse)
    # adj1_condensed_ode, the reverse derivative that CVODES's backward sweep (sensitivities) evaluates at
    # every step; without it CasADi forms it from the whole Jacobian, c's 14 x 440 block included (paper n = 10)
    functions = [ode, jac_x, jac_u, ode.reverse(1), outputs]
    return functions, {"condensed_ode": ("condensed_ode_jac_x", "condensed_ode_jac_u")}


def condensed_functions(model: Model, compiled: bool = True) -> dict[str, ca.Function]:
    """The condensed model's functions by name, built once per model (compiled when a C compiler is there).

    ``condensed_ode`` (x, l, v, a, p, c) -> xdot, x = (pose, pose_d, w); ``condensed_outputs`` -> (q, qd,
    qdd, lam); c from :func:`condensation_data`.
    """
    refuse_unless_condensable(model)

    def build():
        check_structure(model)
        return symbolic_functions(model)

    return model_functions(model, "condensed", build, compiled)


def condensed_problem(model: Model, actuation: ca.Function, c, compiled: bool = True, n_theta: int = 0) -> dict:
    """The CVODES problem with this run's actuation and data c (a constant); parameters (p, t0) as on the ODE path.

    For sensitivities, ``c = None`` makes c a parameter as well, and ``n_theta`` > 0 takes the actuation as
    ``(t, theta) -> (l, v, a)``: parameters (p, c, theta, t0), so that derivatives flow through c(p).
    """
    fns = condensed_functions(model, compiled=compiled)
    tau, t0, th = ca.MX.sym("tau"), ca.MX.sym("t0"), ca.MX.sym("theta", n_theta)
    x, p = ca.MX.sym("x", 12 + n_integrals(model.m)), ca.MX.sym("p", len(model.p_names))
    cs = ca.MX.sym("c", data_size(model)) if c is None else ca.MX(0, 1)
    l, v, a = actuation(tau + t0, th) if n_theta else actuation(tau + t0)
    ode = fns["condensed_ode"](x, l, v, a, p, cs if c is None else ca.DM(c))
    return {"t": tau, "x": x, "p": ca.vertcat(p, cs, th, t0), "ode": ode}


def condensed_scheme(scheme: str = "auto") -> str:
    """CVODES's scheme for the condensed model: "auto" is Adams with Newton's iterations, damped or not.

    Without the cable modes nothing is stiff (Kelvin-Voigt damping of the platform modes through the
    cables' static stretch is eta omega / 2 = 2e-3 of critical at eta = 1e-4 s), so Adams' higher orders
    win over BDF; on 14 states Newton's iterations (the exact Jacobian, a 14 x 14 LU) cost less than
    fixed-point ones. Measured on paper-swing, rtol 1e-7, atol 1e-12, eta = 1e-4 s: Adams-Newton 2011
    steps, 7.6 ms; Adams fixed-point 3021 steps, 11.5 ms; BDF 3741 steps, 14 ms; undamped, Adams-Newton
    8.8 ms, fixed-point 15 ms.
    """
    if scheme not in SCHEMES:
        raise ValueError(f"solver.scheme must be one of {SCHEMES}, got {scheme!r}")
    return "adams-newton" if scheme == "auto" else scheme


def integrate_condensed(
    model: Model, p, actuation: ca.Function, breaks, t_end: float, q0, qd0, opts: SolverSection, progress=None
) -> Trajectory:
    """The condensed model from the full model's start (q0, qd0): its pose and pose rates; Trajectory of full q."""
    refuse_unless_condensable(model, opts.method)
    p = np.asarray(p, float)
    c = condensation_data(model, p)
    compiled = compiled_outputs(opts)  # on Radau, neither the CVODES problem nor the outputs (1.2 MB of C)
    dae = condensed_problem(model, actuation, c, compiled)
    pose = pose_indices(model)
    x0 = np.concatenate([np.asarray(q0)[pose], np.asarray(qd0)[pose], np.zeros(n_integrals(model.m))])
    # one chunk between break points: every restart costs the multistep method its order, and a run of a few
    # thousand steps needs no progress bar
    grid, segs = output_segments(t_end, opts.dt, breaks, chunk=t_end)
    scheme = condensed_scheme(opts.scheme)
    if opts.integrator == "radau":
        lib = radau_library(model, actuation)
        X, _, wall, steps, stats = radau.run_library(lib, 6, x0, np.concatenate([p, c]), grid, segs, opts, progress)
        stats.update(scheme="radau5", reduction="condensed")
    else:
        X, _, wall, steps, stats = run_chunks("cvodes", dae, x0, p, grid, segs, opts, progress, scheme=scheme)
        stats.update(scheme=scheme, reduction="condensed")
    work, slack = X[:, 12:14] / WORK_SCALE, X[:, 14:] / SLACK_SCALE
    K = len(grid)
    l, v, a = actuation.map(K)(grid)
    outputs = condensed_functions(model, compiled=compiled)["condensed_outputs"]
    P, Cm = ca.repmat(ca.DM(p), 1, K), ca.repmat(ca.DM(c), 1, K)
    q, qd, qdd, lam = (np.asarray(r).T for r in outputs.map(K)(X.T, l, v, a, P, Cm))
    tr = Trajectory(grid, q, qd, qdd, lam, wall, steps, "ode", stats, work, slack)

    def tension(t, x):
        return np.asarray(outputs(x, *actuation(t), p, c)[3]).ravel()

    # the first slack time is bisected on CVODES, whichever integrator ran
    advance = ode_advance(dae, integrator_options(opts, "cvodes", scheme), p, tension, 14)
    assess(tr, opts.on_slack, X, advance, CONDENSED_NOTE)
    return tr


def radau_library(model: Model, actuation: ca.Function):
    """The Radau IIA library of the condensed model with this actuation; its parameter vector is (p, c).

    x = (pose, pose_d, w) is the form radau5.c integrates (q' = qd, w' independent of w), with 6 positions.
    Measured on paper-swing (enriched n = 1, 20 s, in one process), against the converged model: Radau at rtol
    1e-6 took 8.2 ms for 1.87 N (eta = 1e-4 s) and 9.3 ms for 3.67 N undamped; CVODES at rtol 2e-7, 15.1 ms
    for 1.83 N and 18.1 ms for 2.70 N.
    """
    return radau.model_library(model, actuation, "condensed", lambda: _radau_functions(model))


def _radau_functions(model: Model) -> tuple[ca.Function, ca.Function]:
    """condensed_ode and its Jacobian as functions of (x, l, v, a, (p, c)), uncompiled."""
    fns = condensed_functions(model, compiled=False)
    ode, jac_x = fns["condensed_ode"], fns["condensed_ode_jac_x"]
    x, l, v, a, p, c = ode.mx_in()
    pc = ca.MX.sym("pc", p.numel() + c.numel())
    args = [x, l, v, a, pc[: p.numel()], pc[p.numel() :]]
    xdot = ode(*args)
    f = ca.Function("condensed_ode_pc", [x, l, v, a, pc], [xdot])
    return f, ca.Function("condensed_jac_pc", [x, l, v, a, pc], [jac_x(*args, xdot)])
