"""Assumed-mode trial functions of one cable and their integrals in closed form.

A trial function belongs to a *family* with a frequency parameter:

- ``sine``: U_k(xi) = sqrt(2) sin(w_k xi), w_k = (2k - 1) pi / 2 (docs/model.md section 3);
- ``linear``: U_0(xi) = xi, the static shape of a bar under an end load.

Every integral the cable energies need is derived by SymPy once per pair of
families with *symbolic* frequencies (a, b), in closed form, and only then
evaluated at the mode indices. So an integral is a function of the mode
indices, not a quadrature.

Examples
--------
>>> b = Basis(2, "paper")
>>> b.labels
('U1', 'U2')
>>> b.mass()
Matrix([
[1, 0],
[0, 1]])
>>> Basis(1, "enriched").stiffness()
Matrix([
[      1, sqrt(2)],
[sqrt(2), pi**2/4]])
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import sympy as sp

XI = sp.Symbol("xi", real=True)
_A, _B = sp.symbols("a b", positive=True)
_LO = sp.Symbol("xi_lo", real=True)

BASES = ("paper", "enriched")


def _shape(family: str, w: sp.Expr) -> sp.Expr:
    if family == "sine":
        return sp.sqrt(2) * sp.sin(w * XI)
    if family == "linear":
        return XI
    raise ValueError(f"unknown trial-function family {family!r}")


@cache
def _pair_integral(kind: str, fam_a: str, fam_b: str, same: bool) -> sp.Expr:
    """Closed form of a product integral over [0, 1] with symbolic frequencies a, b."""
    fa = _shape(fam_a, _A)
    fb = _shape(fam_b, _A if same else _B)
    if kind == "stiffness":
        fa, fb = sp.diff(fa, XI), sp.diff(fb, XI)
    return sp.simplify(sp.integrate(sp.expand(fa * fb), (XI, 0, 1), conds="none"))


@cache
def _single_integral(fam: str) -> sp.Expr:
    """Closed form of int_{xi_lo}^1 U(xi) dxi with symbolic frequency a."""
    return sp.simplify(sp.integrate(_shape(fam, _A), (XI, _LO, 1), conds="none"))


@dataclass(frozen=True)
class TrialFunction:
    """One trial function: its family and frequency (0 for the linear shape)."""

    family: str
    w: sp.Expr
    label: str

    def __call__(self, xi: sp.Expr) -> sp.Expr:
        return _shape(self.family, self.w).subs(XI, xi)


class Basis:
    """The trial functions of one cable.

    Parameters
    ----------
    n : int
        Number of sine modes (n >= 1).
    kind : {"paper", "enriched"}
        ``paper``: U_1..U_n. ``enriched``: U_0 = xi followed by U_1..U_n, so
        n + 1 functions. The first function of either basis is the one whose
        coordinate is eliminated by the cable's constraint (docs/model.md section 6).
    """

    def __init__(self, n: int, kind: str = "paper"):
        if not isinstance(n, int) or n < 1:
            raise ValueError(f"number of modes n must be an integer >= 1, got {n!r}")
        if kind not in BASES:
            raise ValueError(f"basis must be one of {BASES}, got {kind!r}")
        self.n, self.kind = n, kind
        funcs = [TrialFunction("linear", sp.Integer(0), "U0")] if kind == "enriched" else []
        funcs += [TrialFunction("sine", (2 * k - 1) * sp.pi / 2, f"U{k}") for k in range(1, n + 1)]
        self.functions = tuple(funcs)

    def __len__(self) -> int:
        return len(self.functions)

    @property
    def labels(self) -> tuple[str, ...]:
        return tuple(f.label for f in self.functions)

    def values(self, xi: sp.Expr) -> sp.Matrix:
        """Column of U_k(xi)."""
        return sp.Matrix([f(xi) for f in self.functions])

    def slopes(self, xi: sp.Expr) -> sp.Matrix:
        """Column of dU_k/dxi at xi."""
        return sp.Matrix([sp.diff(f(XI), XI).subs(XI, xi) for f in self.functions])

    def _pair_matrix(self, kind: str) -> sp.Matrix:
        def entry(fa: TrialFunction, fb: TrialFunction) -> sp.Expr:
            same = fa.family == fb.family and fa.w == fb.w
            expr = _pair_integral(kind, fa.family, fb.family, same)
            return sp.simplify(expr.subs({_A: fa.w, _B: fb.w}))

        fs = self.functions
        return sp.Matrix(len(fs), len(fs), lambda i, j: entry(fs[i], fs[j]))

    def mass(self) -> sp.Matrix:
        """int_0^1 U_a U_b dxi."""
        return self._pair_matrix("mass")

    def stiffness(self) -> sp.Matrix:
        """int_0^1 U_a' U_b' dxi."""
        return self._pair_matrix("stiffness")

    def tail_load(self, lo: sp.Expr) -> sp.Matrix:
        """int_lo^1 U_a dxi, a closed form in the lower limit (the moving gravity boundary)."""
        return sp.Matrix([_single_integral(f.family).subs({_A: f.w, _LO: lo}) for f in self.functions])

    def load(self) -> sp.Matrix:
        """int_0^1 U_a dxi (the load of a uniform acceleration)."""
        return self.tail_load(sp.Integer(0)).applyfunc(sp.simplify)
