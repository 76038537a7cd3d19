"""Lagrange's equations of the first kind for a rheonomic system.

The system has free coordinates q (speeds qd) and prescribed coordinates l
(the actuator positions, rates v and accelerations a). The total time
derivative of any f(q, qd, l, v) is

    df/dt = f_q qd + f_qd qdd + f_l v + f_v a,

which is all the Euler-Lagrange operator needs.

Examples
--------
A mass on a spring whose support moves by l(t):

>>> import sympy as sp
>>> x, xd, l, v, a, m, k = sp.symbols("x xd l v a m k")
>>> eq = LagrangeEquations(m * xd**2 / 2, k * (x - l)**2 / 2, 0, [x], [xd], [l], [v], [a])
>>> eq.mass_matrix()
Matrix([[m]])
>>> sp.simplify(eq.forces()[0])
k*(l - x)
"""

from __future__ import annotations

from collections.abc import Sequence

import sympy as sp


def time_derivative(f: sp.Expr, q, qd, qdd, l, v, a) -> sp.Expr:
    """Total time derivative of f(q, qd, l, v) with qdd the accelerations."""
    terms = [sp.diff(f, x) * xd for x, xd in zip(q, qd)]
    terms += [sp.diff(f, x) * xd for x, xd in zip(qd, qdd)]
    terms += [sp.diff(f, x) * xd for x, xd in zip(l, v)]
    terms += [sp.diff(f, x) * xd for x, xd in zip(v, a)]
    return sp.Add(*terms)


class LagrangeEquations:
    """M(q, l) qdd = Q(q, qd, l, v, a) + G^T lambda, from T, V and Rayleigh's D.

    Parameters
    ----------
    T, V, D : sympy expressions
        Kinetic energy (a function of q, qd, l, v), potential energy
        (q, l) and the Rayleigh dissipation function (q, qd).
    q, qd : sequences of symbols
        Free coordinates and their rates.
    l, v, a : sequences of symbols
        Prescribed coordinates, their rates and accelerations.
    """

    def __init__(self, T, V, D, q: Sequence, qd: Sequence, l: Sequence, v: Sequence, a: Sequence):
        self.T, self.V, self.D = sp.sympify(T), sp.sympify(V), sp.sympify(D)
        self.q, self.qd, self.l, self.v, self.a = (list(s) for s in (q, qd, l, v, a))
        self.L = self.T - self.V
        self._pq = [sp.diff(self.L, x) for x in self.qd]

    def mass_matrix(self) -> sp.Matrix:
        """d2T / dqd dqd."""
        return sp.Matrix([[sp.diff(p, y) for y in self.qd] for p in self._pq])

    def forces(self) -> sp.Matrix:
        """Everything of the equations of motion but M qdd and G^T lambda, on the right-hand side."""
        zero_qdd = [sp.Integer(0)] * len(self.q)
        out = []
        for x, xd, p in zip(self.q, self.qd, self._pq):
            dp_dt = time_derivative(p, self.q, self.qd, zero_qdd, self.l, self.v, self.a)
            out.append(-dp_dt + sp.diff(self.L, x) - sp.diff(self.D, xd))
        return sp.Matrix(out)

    def prescribed_force(self, j: int, qdd: Sequence) -> sp.Expr:
        """d/dt dL/dv_j - dL/dl_j + dD/dv_j: the force that keeps l_j on its path (before constraint forces)."""
        lj, vj = self.l[j], self.v[j]
        p = sp.diff(self.L, vj)
        dp_dt = time_derivative(p, self.q, self.qd, qdd, self.l, self.v, self.a)
        return dp_dt - sp.diff(self.L, lj) + sp.diff(self.D, vj)
