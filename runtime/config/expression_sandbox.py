"""The closed language of ``expression`` profiles: a formula in t, checked before it is evaluated.

Allowed: numbers, ``t``, ``pi``, ``e``, ``+ - * / **``, single comparisons
(for ``if_else``), and the functions of :data:`FUNCTIONS`. Attribute access,
other names, keyword arguments and anything containing ``__`` are refused
by :func:`parse_expression` before evaluation; :func:`evaluate_expression`
then runs the checked tree with empty ``__builtins__``.

Examples
--------
>>> import casadi as ca
>>> float(evaluate_expression("2*t + 1", ca.DM(3.0), "expr"))
7.0
>>> try:
...     parse_expression("__import__('os')", "expr")
... except ProfileError as exc:
...     print(str(exc).split(";")[0])
expr = "__import__('os')": '__' is not allowed
"""

from __future__ import annotations

import ast
import math

import casadi as ca

from .checks import ProfileError, is_number

FUNCTIONS = {
    "sin": ca.sin,
    "cos": ca.cos,
    "tan": ca.tan,
    "exp": ca.exp,
    "log": ca.log,
    "sqrt": ca.sqrt,
    "tanh": ca.tanh,
    "fabs": ca.fabs,
    "abs": ca.fabs,
    "fmin": ca.fmin,
    "fmax": ca.fmax,
    "if_else": ca.if_else,
}
CONSTANTS = {"pi": math.pi, "e": math.e}
_NODES = (
    ast.Expression,
    ast.BinOp,
    ast.UnaryOp,
    ast.Call,
    ast.Name,
    ast.Load,
    ast.Constant,
    ast.Compare,
    ast.Add,
    ast.Sub,
    ast.Mult,
    ast.Div,
    ast.Pow,
    ast.USub,
    ast.UAdd,
    ast.Lt,
    ast.LtE,
    ast.Gt,
    ast.GtE,
    ast.Eq,
    ast.NotEq,
)


def parse_expression(expr: str, key: str) -> ast.Expression:
    """Parse ``expr`` and check that it uses only arithmetic, t, and the allowed names."""
    allowed = sorted({"t", *CONSTANTS, *FUNCTIONS})
    if "__" in expr:
        raise ProfileError(
            f"{key} = {expr!r}: '__' is not allowed; use only t, numbers, + - * / ** and {', '.join(allowed)}"
        )
    try:
        tree = ast.parse(expr.strip(), mode="eval")
    except SyntaxError as exc:
        raise ProfileError(f"{key} = {expr!r}: not a valid expression ({exc.msg})") from None
    for node in ast.walk(tree):
        _check_node(node, expr, key, allowed)
    return tree


def _check_node(node: ast.AST, expr: str, key: str, allowed: list[str]) -> None:
    if not isinstance(node, _NODES):
        what = ast.unparse(node) if isinstance(node, ast.expr) else type(node).__name__
        raise ProfileError(
            f"{key} = {expr!r}: {what!r} ({type(node).__name__}) is not allowed; use only t, "
            f"numbers, + - * / **, single comparisons and {', '.join(allowed)}"
        )
    if isinstance(node, ast.Name) and node.id not in allowed:
        raise ProfileError(f"{key} = {expr!r}: name {node.id!r} is not allowed; allowed names: {', '.join(allowed)}")
    if isinstance(node, ast.Call) and (
        not isinstance(node.func, ast.Name) or node.func.id not in FUNCTIONS or node.keywords
    ):
        raise ProfileError(
            f"{key} = {expr!r}: only calls of {', '.join(sorted(FUNCTIONS))} with positional arguments are allowed"
        )
    if isinstance(node, ast.Constant) and not is_number(node.value):
        raise ProfileError(f"{key} = {expr!r}: constant {node.value!r} is not a real number")
    if isinstance(node, ast.Compare) and len(node.ops) != 1:
        # `0 < t < 1` would call bool() on a symbolic value
        raise ProfileError(f"{key} = {expr!r}: chained comparisons are not allowed; nest if_else instead")


class _FloatConstants(ast.NodeTransformer):
    # int ** int is exact in Python and can take forever (10**10**10); floats overflow fast
    def visit_Constant(self, node):
        return ast.copy_location(ast.Constant(float(node.value)), node)


def evaluate_expression(expr: str, t, key: str):
    """The value of the checked ``expr`` at ``t`` (a number or a CasADi expression)."""
    tree = _FloatConstants().visit(parse_expression(expr, key))
    namespace = {"__builtins__": {}, "t": t, **CONSTANTS, **FUNCTIONS}
    try:
        return eval(compile(ast.fix_missing_locations(tree), "<expr>", "eval"), namespace)  # noqa: S307 (checked AST)
    except (ArithmeticError, TypeError, RuntimeError) as exc:
        raise ProfileError(f"{key} = {expr!r}: cannot evaluate ({exc})") from None
