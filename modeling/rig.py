"""The rig: m cables and a platform composed into one constrained system.

SymPy derives each *kind* of cable (one per number of sheaves) and the
platform once, with generic symbols; the rig then instantiates them in
CasADi once per cable with that cable's slice of the parameter vector. The
cables couple only through the constraints, so the mass matrix is block
diagonal: one block per cable, the 6 x 6 platform block last.

Coordinate order: q = (q_1, ..., q_m, x, y, z, alpha, beta, gamma) with
q_i the modal coordinates of cable i in basis order.

Parameter order: g, the platform's (m_c, I_xx, I_yy, I_zz, I_xy, I_xz,
I_yz), then per cable i: rho, L, E, A, eta, joint_x, joint_y, joint_z, its
sheave positions sheave_s_i_1.., and its sheave masses sheave_m_i_1.. .

Examples
--------
>>> spec = ModelSpec(n=2, basis="paper", constraint="linear", sheaves=(1, 1))
>>> spec.name
'm2s1-paper-n2-linear'
>>> Rig(spec).n_q
10
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import casadi as ca
import sympy as sp

from ..generated import model_name
from .basis import BASES, Basis
from .cable import CABLE_PARAMETERS, SHEAVE_PARAMETERS, Cable
from .constraints import VARIANTS, constraint
from .lagrange import LagrangeEquations, time_derivative
from .platform import PLATFORM_PARAMETERS, POSE, POSE_UNITS, Platform
from .sympy_to_casadi import matrix_to_casadi

GLOBAL_PARAMETERS = (("g", "m/s^2", "gravitational acceleration"),) + PLATFORM_PARAMETERS


@dataclass(frozen=True)
class ModelSpec:
    """The structural choices fixed at generation time.

    Parameters
    ----------
    n : int
        Number of sine modes per cable.
    basis : {"paper", "enriched"}
    constraint : {"linear", "exact"}
    sheaves : tuple of int
        Number of sheaves on each cable; its length is the number of cables m.
    """

    n: int = 10
    basis: str = "paper"
    constraint: str = "linear"
    sheaves: tuple[int, ...] = (3, 3, 3, 3)

    def __post_init__(self):
        object.__setattr__(self, "sheaves", tuple(self.sheaves))
        if not isinstance(self.n, int) or self.n < 1:
            raise ValueError(f"n (modes per cable) must be an integer >= 1, got {self.n!r}")
        if self.basis not in BASES:
            raise ValueError(f"basis must be one of {BASES}, got {self.basis!r}")
        if self.constraint not in VARIANTS:
            raise ValueError(f"constraint must be one of {VARIANTS}, got {self.constraint!r}")
        if len(self.sheaves) < 1 or any((not isinstance(s, int)) or s < 1 for s in self.sheaves):
            raise ValueError(f"sheaves must list at least one cable, each with >= 1 sheave, got {self.sheaves!r}")

    @property
    def m(self) -> int:
        return len(self.sheaves)

    @property
    def name(self) -> str:
        return model_name(self.n, self.basis, self.constraint, self.sheaves)


class CableModel:
    """Equations of one kind of cable, derived by SymPy and translated to one CasADi function.

    The function ``cable_terms`` takes (q, qd, qdd, pose, pose_d, l, v, a,
    p_cable, g, xi) and returns the cable's block of every system quantity.
    """

    OUTPUTS = (
        "M",
        "Q",
        "T",
        "V",
        "D",
        "F",
        "residual",
        "G_cable",
        "G_pose",
        "rate",
        "bias",
        "g_l",
        "u_end",
        "u_xi",
        "tension_xi",
    )

    def __init__(self, basis: Basis, n_sheaves: int, variant: str, platform: Platform):
        self.cable = c = Cable(basis, n_sheaves)
        self.platform = platform
        self.variant = variant
        self.xi = sp.Symbol("xi_at", real=True)
        self.eqs = LagrangeEquations(
            c.kinetic_energy(), c.potential_energy(), c.dissipation(), c.q, c.qd, [c.l], [c.v], [c.a]
        )

    def _constraint_terms(self):
        c, pf = self.cable, self.platform
        g = constraint(self.variant, c, pf)
        coords = list(c.q) + list(pf.pose)
        rates = list(c.qd) + list(pf.rate)
        g_cable = sp.Matrix([[sp.diff(g, x) for x in c.q]])
        g_pose = sp.Matrix([[sp.diff(g, x) for x in pf.pose]])
        g_l = sp.diff(g, c.l)
        rate = (g_cable * c.qd)[0] + (g_pose * pf.rate)[0] + g_l * c.v
        zeros = [sp.Integer(0)] * len(coords)
        bias = time_derivative(rate, coords, rates, zeros, [c.l], [c.v], [c.a])
        return g, g_cable, g_pose, rate, bias, g_l

    def expressions(self) -> dict[str, sp.Matrix]:
        c = self.cable
        g, g_cable, g_pose, rate, bias, g_l = self._constraint_terms()
        force = self.eqs.prescribed_force(0, c.qdd)
        col = lambda e: sp.Matrix([e])  # noqa: E731
        return {
            "M": self.eqs.mass_matrix(),
            "Q": self.eqs.forces(),
            "T": col(self.eqs.T),
            "V": col(self.eqs.V),
            "D": col(self.eqs.D),
            "F": col(force),
            "residual": col(g),
            "G_cable": g_cable,
            "G_pose": g_pose,
            "rate": col(rate),
            "bias": col(bias),
            "g_l": col(g_l),
            "u_end": col(c.end_displacement()),
            "u_xi": col(c.displacement(self.xi)),
            "tension_xi": col(c.tension(self.xi)),
        }

    def function(self) -> ca.Function:
        c, pf = self.cable, self.platform
        groups = [c.q, c.qd, c.qdd, pf.pose, pf.rate, [c.l], [c.v], [c.a], c.params, [c.g], [self.xi]]
        names = ["q", "qd", "qdd", "pose", "pose_d", "l", "v", "a", "p", "g", "xi"]
        syms, mapping = [], {}
        for name, group in zip(names, groups):
            s = ca.SX.sym(name, len(group))
            syms.append(s)
            mapping.update({sym: s[k] for k, sym in enumerate(group)})
        exprs = self.expressions()
        outs = [matrix_to_casadi(exprs[k], mapping) for k in self.OUTPUTS]
        return ca.Function(f"cable_terms_s{c.n_sheaves}", syms, outs, names, list(self.OUTPUTS))


class Rig:
    """The whole system for one ModelSpec: coordinates, parameters and CasADi functions."""

    #: standard inputs of every emitted function, in order; some functions append extras
    INPUTS = ("q", "qd", "l", "v", "a", "p")

    def __init__(self, spec: ModelSpec):
        self.spec = spec
        self.basis = Basis(spec.n, spec.basis)
        self.platform = Platform()

    @property
    def n_b(self) -> int:
        return len(self.basis)

    @property
    def n_q(self) -> int:
        return self.spec.m * self.n_b + 6

    def coordinates(self) -> list[dict]:
        out = [
            {"name": f"q_{i + 1}_{lab[1:]}", "unit": "m", "cable": i + 1, "mode": lab}
            for i in range(self.spec.m)
            for lab in self.basis.labels
        ]
        return out + [{"name": n, "unit": u} for n, u in zip(POSE, POSE_UNITS)]

    def parameters(self) -> list[dict]:
        # "quantity" (with "cable" and "sheave") is what the runtime maps a scenario value by; "name" is for people
        out = [{"name": n, "quantity": n, "unit": u, "description": d} for n, u, d in GLOBAL_PARAMETERS]
        for i, ns in enumerate(self.spec.sheaves, start=1):
            out += [
                {"name": f"{n}_{i}", "quantity": n, "unit": u, "description": d, "cable": i}
                for n, u, d in CABLE_PARAMETERS
            ]
            for n, u, d in SHEAVE_PARAMETERS:
                out += [
                    {"name": f"{n}_{i}_{j}", "quantity": n, "unit": u, "description": d, "cable": i, "sheave": j}
                    for j in range(1, ns + 1)
                ]
        return out

    def dependent_coordinates(self) -> list[int]:
        """Index in q of each cable's first modal coordinate, the one its constraint eliminates."""
        return [i * self.n_b for i in range(self.spec.m)]

    def _cable_param_slices(self) -> list[slice]:
        start, out = len(GLOBAL_PARAMETERS), []
        for ns in self.spec.sheaves:
            size = len(CABLE_PARAMETERS) + len(SHEAVE_PARAMETERS) * ns
            out.append(slice(start, start + size))
            start += size
        return out

    @cached_property
    def cable_functions(self) -> dict[int, ca.Function]:
        return {
            ns: CableModel(self.basis, ns, self.spec.constraint, self.platform).function()
            for ns in sorted(set(self.spec.sheaves))
        }

    @cached_property
    def platform_function(self) -> ca.Function:
        pf = self.platform
        eqs = LagrangeEquations(pf.kinetic_energy(), pf.potential_energy(), 0, pf.pose, pf.rate, [], [], [])
        syms = {
            "pose": ca.SX.sym("pose", 6),
            "pose_d": ca.SX.sym("pose_d", 6),
            "p": ca.SX.sym("p", len(pf.params)),
            "g": ca.SX.sym("g"),
        }
        mapping = {s: syms["pose"][k] for k, s in enumerate(pf.pose)}
        mapping |= {s: syms["pose_d"][k] for k, s in enumerate(pf.rate)}
        mapping |= {s: syms["p"][k] for k, s in enumerate(pf.params)}
        mapping[pf.g] = syms["g"]
        exprs = {"M": eqs.mass_matrix(), "Q": eqs.forces(), "T": sp.Matrix([eqs.T]), "V": sp.Matrix([eqs.V])}
        outs = [matrix_to_casadi(e, mapping) for e in exprs.values()]
        return ca.Function("platform_terms", list(syms.values()), outs, list(syms), list(exprs))

    @cached_property
    def symbols(self) -> dict[str, ca.SX]:
        m = self.spec.m
        return {
            "q": ca.SX.sym("q", self.n_q),
            "qd": ca.SX.sym("qd", self.n_q),
            "l": ca.SX.sym("l", m),
            "v": ca.SX.sym("v", m),
            "a": ca.SX.sym("a", m),
            "p": ca.SX.sym("p", len(self.parameters())),
            "qdd": ca.SX.sym("qdd", self.n_q),
            "lam": ca.SX.sym("lam", m),
            "xi": ca.SX.sym("xi"),
        }

    @cached_property
    def _terms(self) -> dict[str, list]:
        """Each cable's and the platform's outputs, called on the system symbols."""
        s, nb = self.symbols, self.n_b
        pose, pose_d = s["q"][-6:], s["qd"][-6:]
        g = s["p"][0]
        out: dict[str, list] = {k: [] for k in CableModel.OUTPUTS}
        for i, (ns, sl) in enumerate(zip(self.spec.sheaves, self._cable_param_slices())):
            blk = slice(i * nb, (i + 1) * nb)
            res = self.cable_functions[ns](
                s["q"][blk],
                s["qd"][blk],
                s["qdd"][blk],
                pose,
                pose_d,
                s["l"][i],
                s["v"][i],
                s["a"][i],
                s["p"][sl],
                g,
                s["xi"],
            )
            for k, r in zip(CableModel.OUTPUTS, res):
                out[k].append(r)
        plat = self.platform_function(pose, pose_d, s["p"][1 : len(GLOBAL_PARAMETERS)], g)
        out["platform"] = list(plat)
        return out

    def _jacobian(self) -> ca.SX:
        t, nb, m = self._terms, self.n_b, self.spec.m
        G = ca.SX(m, self.n_q)
        for i in range(m):
            G[i, i * nb : (i + 1) * nb] = t["G_cable"][i]
            G[i, -6:] = t["G_pose"][i]
        return G

    def outputs(self) -> dict[str, tuple[list[str], list[ca.SX], list[str]]]:
        """Each emitted function: (extra input names, outputs, output names)."""
        t = self._terms
        s = self.symbols
        M_p, Q_p, T_p, V_p = t["platform"]
        T = ca.sum1(ca.vertcat(*t["T"], T_p))
        V = ca.sum1(ca.vertcat(*t["V"], V_p))
        force = ca.vertcat(*t["F"]) - s["lam"] * ca.vertcat(*t["g_l"])
        return {
            "mass_matrix": ([], [ca.diagcat(*t["M"], M_p)], ["M"]),
            "generalized_forces": ([], [ca.vertcat(*t["Q"], Q_p)], ["Q"]),
            "constraint": ([], [ca.vertcat(*t["residual"])], ["g"]),
            "constraint_jacobian": ([], [self._jacobian()], ["G"]),
            "constraint_rate": ([], [ca.vertcat(*t["rate"])], ["g_dot"]),
            "constraint_acceleration_bias": ([], [ca.vertcat(*t["bias"])], ["gamma"]),
            "actuator_force": (["qdd", "lam"], [force], ["F"]),
            "energy": ([], [T, V, T + V], ["kinetic", "potential", "total"]),
            "dissipation": ([], [ca.sum1(ca.vertcat(*t["D"]))], ["D"]),
            "cable_end_displacement": ([], [ca.vertcat(*t["u_end"])], ["u_end"]),
            "axial_displacement": (["xi"], [ca.vertcat(*t["u_xi"])], ["u"]),
            "axial_tension": (["xi"], [ca.vertcat(*t["tension_xi"])], ["tension"]),
        }

    def functions(self) -> dict[str, ca.Function]:
        """The emitted CasADi functions, expanded to SX and with common sub-expressions merged."""
        s = self.symbols
        out = {}
        for name, (extra, exprs, onames) in self.outputs().items():
            inames = list(self.INPUTS) + extra
            exprs = [ca.cse(e) for e in exprs]
            out[name] = ca.Function(name, [s[k] for k in inames], exprs, inames, onames)
        return out
