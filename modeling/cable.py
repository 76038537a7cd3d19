"""One straightened cable with assumed axial modes, sliding over fixed sheaves.

docs/model.md sections 2 and 3. The cable's material coordinate xi in [0, 1] runs
from the actuator (xi = 0) to the platform joint (xi = 1); the actuator end
sits at path position l(t), sheave j at the fixed path position s_j, so the
material touching it is xi_j(t) = (s_j - l) / L. The last sheave is where the
hanging segment begins.

All symbols are generic (one cable); the rig instantiates the cable once per
cable with that cable's parameters.

Examples
--------
>>> from cableswing.modeling.basis import Basis
>>> c = Cable(Basis(2), n_sheaves=1)
>>> [str(s) for s in c.params]
['rho', 'L', 'E', 'A', 'eta', 'joint_x', 'joint_y', 'joint_z', 'sheave_s_1', 'sheave_m_1']
>>> c.end_displacement()
sqrt(2)*q_1 - sqrt(2)*q_2
"""

from __future__ import annotations

import sympy as sp

from .basis import Basis

#: name, unit, description of the per-cable parameters, in parameter-vector order
CABLE_PARAMETERS = (
    ("rho", "kg/m", "mass per unit length"),
    ("L", "m", "material length"),
    ("E", "Pa", "Young's modulus"),
    ("A", "m^2", "cross-section area"),
    ("eta", "s", "Kelvin-Voigt retardation time"),
    ("joint_x", "m", "joint position on the platform, body x"),
    ("joint_y", "m", "joint position on the platform, body y"),
    ("joint_z", "m", "joint position on the platform, body z"),
)
SHEAVE_PARAMETERS = (
    ("sheave_s", "m", "path position of the sheave from the actuator's rest position"),
    ("sheave_m", "kg", "equivalent mass of the sheave at its contact point"),
)


class Cable:
    """Energies of one cable in its generalized coordinates.

    Parameters
    ----------
    basis : Basis
        The trial functions.
    n_sheaves : int
        Number of sheaves (>= 1; the last one is where the cable leaves the
        head sheaves and hangs down to the platform).
    """

    def __init__(self, basis: Basis, n_sheaves: int):
        if n_sheaves < 1:
            raise ValueError(f"a cable needs at least one sheave (its exit point), got n_sheaves={n_sheaves}")
        self.basis, self.n_sheaves = basis, n_sheaves
        nb = len(basis)
        first = 0 if basis.kind == "enriched" else 1
        self.q = sp.Matrix(sp.symbols(f"q_{first}:{first + nb}", real=True))
        self.qd = sp.Matrix(sp.symbols(f"qd_{first}:{first + nb}", real=True))
        self.qdd = sp.Matrix(sp.symbols(f"qdd_{first}:{first + nb}", real=True))
        self.l, self.v, self.a = sp.symbols("l v a", real=True)
        self.g = sp.Symbol("g", positive=True)
        names = [p[0] for p in CABLE_PARAMETERS]
        (self.rho, self.L, self.E, self.A, self.eta, self.bx, self.by, self.bz) = sp.symbols(names, real=True)
        self.s = sp.symbols(f"sheave_s_1:{n_sheaves + 1}", real=True)
        self.m = sp.symbols(f"sheave_m_1:{n_sheaves + 1}", real=True)
        self.params = [self.rho, self.L, self.E, self.A, self.eta, self.bx, self.by, self.bz, *self.s, *self.m]

    @property
    def EA(self):
        return self.E * self.A

    @property
    def s_exit(self):
        """Path position of the last sheave, where the hanging segment begins."""
        return self.s[-1]

    def contact(self, j: int) -> sp.Expr:
        """Material coordinate in contact with sheave j (0-based) at the current l."""
        return (self.s[j] - self.l) / self.L

    def displacement(self, xi) -> sp.Expr:
        return (self.basis.values(xi).T * self.q)[0]

    def end_displacement(self) -> sp.Expr:
        return self.displacement(sp.Integer(1))

    def tension(self, xi) -> sp.Expr:
        """(EA/L)(u_xi + eta u_xi,t): axial force at material point xi."""
        slope = self.basis.slopes(xi).T
        return self.EA / self.L * ((slope * self.q)[0] + self.eta * (slope * self.qd)[0])

    def kinetic_energy(self) -> sp.Expr:
        mu, c = self.basis.mass(), self.basis.load()
        qd, v = self.qd, self.v
        uniform = self.rho * self.L * (v**2 + 2 * v * (c.T * qd)[0] + (qd.T * mu * qd)[0]) / 2
        sheaves = sum(mj * (v + (self.basis.values(self.contact(j)).T * qd)[0]) ** 2 / 2 for j, mj in enumerate(self.m))
        return uniform + sheaves

    def potential_energy(self) -> sp.Expr:
        """Elastic energy, and gravity on the hanging segment measured down from the exit point."""
        ks = self.basis.stiffness()
        elastic = self.EA / self.L * (self.q.T * ks * self.q)[0] / 2
        xi_v = self.contact(self.n_sheaves - 1)
        hanging = self.L * (1 - xi_v)
        # int_{xi_v}^1 (l + L xi - s_v) dxi = hanging**2 / (2 L); the u part by the closed-form tail load
        gravity = -self.rho * self.g * (hanging**2 / 2 + self.L * (self.basis.tail_load(xi_v).T * self.q)[0])
        return elastic + gravity

    def dissipation(self) -> sp.Expr:
        ks = self.basis.stiffness()
        return self.eta * self.EA / self.L * (self.qd.T * ks * self.qd)[0] / 2
