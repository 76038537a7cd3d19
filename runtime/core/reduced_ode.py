"""The reduced ODE of the linear constraints (docs/model.md section 6), as functions of (x, l, v, a, p).

Coordinate partitioning: q = Phi(p) p1 + W(p) l, x = (p1, p1d). With
Mr = Phi^T M Phi and r = Phi^T (Q - M W a), the ODE is p1dd = Mr^-1 r.

Structure, and how it is used:

- M is block diagonal (cables, platform) and Phi is constant and sparse:
  each cable's dependent first mode is a combination of its own modes and
  the platform pose. Mr is therefore an arrow matrix: one dense block per
  cable (diagonal or small dense plus the sheaves' rank-ns update and the
  eliminated mode's rank one) and a 6 x 6 platform border. CasADi's sparse
  LDL factorises it numerically at each evaluation, with fill only in the
  border; nothing is inverted or factorised symbolically.
- The Jacobian is exact and formed by hand rather than by differentiating
  through the solve: d(Mr^-1 r) = Mr^-1 (dr - dMr acc). With
  K = d(r - Mr a_bar)/dx at a_bar = acc (SX, sparse), the lower block of
  the state Jacobian is Mr^-1 K, one factorisation for all columns. Measured
  on paper n = 10: 0.1 ms per Jacobian alone (0.18 ms per call inside CVODES,
  with the call and the copy into its matrix), against 1.5 ms (and 25 MB of C)
  for CasADi's own derivative of the solve.

The state is x = (p1, p1d, w), w the actuator work and the dissipated
energy. Every function here takes (x, l, v, a, p); :func:`reduced_functions`
returns them for one model, compiled when a C compiler is available.
"""

from __future__ import annotations

import casadi as ca

from ..config.checks import ScenarioError
from .compiled import model_functions
from .model import Model

INPUTS = ("x", "l", "v", "a", "p")
#: w holds WORK_SCALE times the energies [J]: CVODES's error test weighs a component by 1 / (rtol |w| + atol),
#: so scaled this far down the energies take no part in step-size control (as quadratures without error
#: control), and cost no steps; measured on paper-swing, eta = 0: unscaled, 1.14 M steps; scaled, 0.93 M.
#: Floating point keeps their relative precision.
WORK_SCALE = 1e-12
#: s_i = SLACK_SCALE * int_0^t max(0, -lam_i)^2 dt [N^2 s], one per cable: exactly 0 until cable i's tension is
#: negative at a point the integrator evaluates, so a slack cable is seen whatever the output step. Scaled, like
#: w, to take no part in step-size control (a tension of -1 mN still gives 1e-26, far above underflow).
SLACK_SCALE = 1e-20


def n_integrals(m: int) -> int:
    """States after (p1, p1d): the two energy integrals w and the m slack integrals s."""
    return 2 + m


class Reduction:
    """Coordinate partitioning of the linear constraints: q = Phi(p) p1 + W(p) l."""

    def __init__(self, model: Model, p: ca.SX):
        if model.constraint != "linear":
            raise ScenarioError(
                f"the ODE reduction needs the linear constraints; model {model.name} has "
                f"'{model.constraint}' constraints: use method 'dae'"
            )
        n, m = model.n_q, model.m
        z, zm = ca.SX.zeros(n), ca.SX.zeros(m)
        G = model["constraint_jacobian"](z, z, zm, zm, zm, p)
        l = ca.SX.sym("l", m)
        C = ca.jacobian(model["constraint"](z, z, l, zm, zm, p), l)
        dep = list(model.dependent)
        ind = [k for k in range(n) if k not in set(dep)]
        g0 = ca.vertcat(*[G[i, dep[i]] for i in range(m)])
        Phi, W = ca.SX(n, len(ind)), ca.SX(n, m)
        Phi[ind, :] = ca.SX.eye(len(ind))
        # G0 is diagonal: each constraint holds its own cable's first mode
        Phi[dep, :] = -G[:, ind] / ca.repmat(g0, 1, len(ind))
        W[dep, :] = -C / ca.repmat(g0, 1, m)
        self.dep, self.ind, self.g0, self.Phi, self.W = dep, ind, g0, Phi, W


class ReducedSymbols:
    """The reduced system in SX: q, qd, Mr, r and the accelerations' helpers, for one model."""

    def __init__(self, model: Model):
        m = model.m
        self.p = ca.SX.sym("p", len(model.p_names))
        red = Reduction(model, self.p)
        nr = len(red.ind)
        # x = (p1, p1d, w, s): w = (int sum_i F_i v_i dt, int 2 D dt), the energy balance's integrals, and s
        # the slack integrals are states rather than quadratures so that one evaluation (one factorisation
        # of Mr) gives them all
        self.x = ca.SX.sym("x", 2 * nr + n_integrals(m))
        self.l, self.v, self.a = (ca.SX.sym(k, m) for k in ("l", "v", "a"))
        p1, p1d = self.x[:nr], self.x[nr : 2 * nr]
        self.q = red.Phi @ p1 + red.W @ self.l
        self.qd = red.Phi @ p1d + red.W @ self.v
        args = (self.q, self.qd, self.l, self.v, self.a, self.p)
        self.M, self.Q = model["mass_matrix"](*args), model["generalized_forces"](*args)
        self.Mr = red.Phi.T @ self.M @ red.Phi
        self.r = red.Phi.T @ (self.Q - self.M @ (red.W @ self.a))
        self.red, self.nr, self.model = red, nr, model

    @property
    def inputs(self):
        return [self.x, self.l, self.v, self.a, self.p]

    def recover(self, p1dd):
        """(qdd, lam) from the reduced accelerations: lam from the dependent rows of M qdd = Q + G^T lam."""
        qdd = self.red.Phi @ p1dd + self.red.W @ self.a
        lam = (self.M @ qdd - self.Q)[self.red.dep] / self.red.g0
        return qdd, lam


def _mx_inputs(sym: ReducedSymbols):
    return [ca.MX.sym(k, s.sparsity()) for k, s in zip(INPUTS, sym.inputs)]


def _affine(y: ca.SX, a: ca.SX) -> tuple[ca.SX, ca.SX]:
    """(dy/da, y at a = 0) of a y affine in a; refused otherwise (the model's lam and actuator force are, being
    linear in the accelerations)."""
    dy = ca.jacobian(y, a)
    if ca.depends_on(dy, a):
        raise ValueError("the model's multipliers or actuator forces are not affine in the accelerations")
    return dy, ca.substitute(y, a, ca.SX.zeros(a.sparsity()))


def symbolic_functions(model: Model) -> tuple[list[ca.Function], dict]:
    """reduced_ode, its Jacobian blocks and reduced_outputs (not compiled)."""
    s = ReducedSymbols(model)
    nr, nx = s.nr, s.x.numel()
    a_bar = ca.SX.sym("a_bar", nr)
    u = ca.vertcat(s.l, s.v, s.a, s.p)
    resid = s.r - s.Mr @ a_bar
    qdd, lam = s.recover(a_bar)
    force = model["actuator_force"](s.q, s.qd, s.l, s.v, s.a, s.p, qdd, lam)
    dissipation = model["dissipation"](s.q, s.qd, s.l, s.v, s.a, s.p)
    work = WORK_SCALE * ca.vertcat(ca.dot(force, s.v), 2 * dissipation)
    power = ca.vertcat(work, SLACK_SCALE * ca.fmax(0, -lam) ** 2)
    terms = ca.Function("reduced_terms", s.inputs, [s.Mr, s.r, *_affine(lam, a_bar), *_affine(work, a_bar)])
    # separate functions, not one with several outputs: the state Jacobian (what CVODES asks for) computes
    # only its own blocks
    kx = ca.Function(
        "reduced_kx", s.inputs + [a_bar], [ca.jacobian(resid, s.x), ca.jacobian(power, s.x), ca.jacobian(power, a_bar)]
    )
    ku = ca.Function("reduced_ku", s.inputs + [a_bar], [ca.jacobian(resid, u), ca.jacobian(power, u)])
    post = ca.Function("reduced_post", s.inputs + [a_bar], [s.q, s.qd, qdd, lam])

    X = _mx_inputs(s)
    Mr, r, lam_a, lam_0, work_a, work_0 = terms(*X)
    acc = ca.solve(Mr, r, "ldl")
    # the rates from terms' own evaluation, lam and the work affine in the accelerations: a second SX function
    # of (x, acc) recomputed M's and Q's rows, 4.2k of the right-hand side's 11.3k lines of C (paper n = 10)
    lam_acc = lam_a @ acc + lam_0
    P = ca.vertcat(work_a @ acc + work_0, SLACK_SCALE * ca.fmax(0, -lam_acc) ** 2)
    q, qd, qdd_, lam_ = post(*X, acc)
    ode = ca.Function("reduced_ode", X, [ca.vertcat(X[0][nr : 2 * nr], acc, P)], list(INPUTS), ["xdot"])
    out_xdot = ca.MX.sym("out_xdot", ode.sparsity_out(0))
    Kx, Px, Pa = kx(*X, acc)
    Ax = ca.solve(Mr, Kx, "ldl")  # d acc / dx
    jx = ca.vertcat(ca.horzcat(ca.MX(nr, nr), ca.MX.eye(nr), ca.MX(nr, nx - 2 * nr)), Ax, Px + Pa @ Ax)
    Ku, Pu = ku(*X, acc)
    Au = ca.solve(Mr, Ku, "ldl")
    ju = ca.vertcat(ca.MX(nr, Ku.shape[1]), Au, Pu + Pa @ Au)
    sizes = [int(X[k].numel()) for k in range(1, 5)]
    offsets = [0] + list(ca.cumsum(ca.DM(sizes)).full().ravel().astype(int))
    blocks = [ju[:, offsets[k] : offsets[k + 1]] for k in range(4)]
    names_in = list(INPUTS) + ["out_xdot"]
    jac_x = ca.Function("reduced_ode_jac_x", X + [out_xdot], [jx], names_in, ["jac_xdot_x"])
    jac_u = ca.Function("reduced_ode_jac_u", X + [out_xdot], blocks, names_in, [f"jac_xdot_{k}" for k in INPUTS[1:]])
    outputs = ca.Function("reduced_outputs", X, [q, qd, qdd_, lam_], list(INPUTS), ["q", "qd", "qdd", "lam"])
    # adj1_reduced_ode: the reverse derivative (one adjoint direction), which CVODES's backward sweep evaluates
    # at every step; without it CasADi forms it from the whole Jacobian, 30 times the cost
    return [ode, jac_x, jac_u, ode.reverse(1), outputs], {"reduced_ode": ("reduced_ode_jac_x", "reduced_ode_jac_u")}


def independent(model: Model) -> list[int]:
    """Indices in q of the reduced coordinates p1 (all but the dependent ones)."""
    dep = set(model.dependent.tolist())
    return [k for k in range(model.n_q) if k not in dep]


def reduced_functions(model: Model, compiled: bool = True) -> dict[str, ca.Function]:
    """The reduced-ODE functions of a linear-constraint model, by name, built once per model.

    ``reduced_ode`` (x, l, v, a, p) -> xdot, with an exact Jacobian when compiled, x = (p1, p1d, w);
    ``reduced_outputs`` -> (q, qd, qdd, lam).
    """
    return model_functions(model, "reduced", lambda: symbolic_functions(model), compiled)
