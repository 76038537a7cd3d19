"""Translate SymPy expressions into CasADi SX graphs.

A structural walk with memoisation: a sub-expression that SymPy shares is
built once, so the SX graph keeps SymPy's common sub-expressions; CasADi's
``cse`` then merges what is left. Only the operations the model uses are
translated; anything else is an error rather than a silent approximation.

Examples
--------
>>> import casadi as ca, sympy as sp
>>> x = sp.Symbol("x")
>>> X = ca.SX.sym("x")
>>> to_casadi([sp.sin(x)**2 + sp.sqrt(x) / 2], {x: X})[0]
SX((sq(sin(x))+(0.5*sqrt(x))))
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping

import casadi as ca
import sympy as sp

_FUNCTIONS = {
    sp.sin: ca.sin,
    sp.cos: ca.cos,
    sp.tan: ca.tan,
    sp.exp: ca.exp,
    sp.log: ca.log,
    sp.Abs: ca.fabs,
    sp.atan: ca.atan,
    sp.asin: ca.asin,
    sp.acos: ca.acos,
}


class _Translator:
    def __init__(self, symbols: Mapping[sp.Symbol, ca.SX]):
        self.memo: dict[sp.Basic, ca.SX] = dict(symbols)

    def __call__(self, e: sp.Basic) -> ca.SX:
        hit = self.memo.get(e)
        if hit is not None:
            return hit
        out = self._build(e)
        self.memo[e] = out
        return out

    def _build(self, e: sp.Basic) -> ca.SX:
        if e.is_Number or isinstance(e, sp.NumberSymbol):
            return ca.SX(float(e))
        if e.is_Symbol:
            raise KeyError(f"symbol {e} has no CasADi counterpart")
        if e.is_Add:
            return _fold(ca.plus, [self(a) for a in e.args])
        if e.is_Mul:
            return _fold(ca.times, [self(a) for a in e.args])
        if e.is_Pow:
            return self._pow(*e.args)
        fn = _FUNCTIONS.get(e.func)
        if fn is not None:
            return fn(*[self(a) for a in e.args])
        raise NotImplementedError(f"no CasADi translation for {e.func.__name__}: {e}")

    def _pow(self, base: sp.Basic, exp: sp.Basic) -> ca.SX:
        b = self(base)
        if exp == sp.S.Half:
            return ca.sqrt(b)
        if exp == -sp.S.Half:
            return 1 / ca.sqrt(b)
        if exp.is_Integer:
            k = int(exp)
            if k == -1:
                return 1 / b
            if k == 2:
                return b * b
            return b**k
        return b ** self(exp)


def _fold(op, items: list[ca.SX]) -> ca.SX:
    out = items[0]
    for x in items[1:]:
        out = op(out, x)
    return out


def to_casadi(exprs: Iterable[sp.Basic], symbols: Mapping[sp.Symbol, ca.SX]) -> list[ca.SX]:
    """Translate each expression, with ``symbols`` naming the CasADi counterpart of every free symbol."""
    t = _Translator(symbols)
    return [t(sp.sympify(e)) for e in exprs]


def matrix_to_casadi(m: sp.Matrix, symbols: Mapping[sp.Symbol, ca.SX]) -> ca.SX:
    """Translate a SymPy matrix entry by entry; structural zeros stay structural."""
    rows, cols = m.shape
    out = ca.SX(rows, cols)
    t = _Translator(symbols)
    for i in range(rows):
        for j in range(cols):
            if m[i, j] != 0:
                out[i, j] = t(m[i, j])
    return out
