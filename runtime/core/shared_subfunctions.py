"""Two CasADi-generated C units that call one copy of the subfunctions both contain.

CasADi's code generator writes every function a generated function calls into the same C file, as a static
function. The Radau library's right-hand side and Jacobian are compiled as two units side by side
(core/radau.py); both call the model's reduced terms (M, Q and what the right-hand side takes from them), so
each held its own copy: for paper n = 10, 6793 of the Jacobian unit's operations, 4.2 s of its 10.6 s of
compile time at -O1, on the compile's critical path. Here the copy in the second unit becomes a call to the
first unit's, which is the same code from the same CasADi function (the header comment CasADi writes above each
function names it and its signature, and the two definitions' text is equal but for CasADi's numbering of each
unit's constants), so the arithmetic is unchanged and only the compile is shorter.

Both units must be linked into the same shared library: the shared symbols are hidden, resolved at link time,
never between libraries.
"""

from __future__ import annotations

import re

#: CasADi's header comment and the static definition that follows it: name, signature, C name
_DEFINITION = re.compile(r"^/\* (\w+):(\(.*\)->\(.*\)) \*/\nstatic int (casadi_f\d+)\(", re.MULTILINE)
_SIGNATURE = "(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem)"
_NUMBERED = re.compile(r"\b(casadi_[sf])\d+\b")
#: subfunctions smaller than this many characters of C stay in both units: not worth a call across them
MIN_CHARS = 20000


def share(first: str, second: str, prefix: str, min_chars: int = MIN_CHARS) -> tuple[str, str]:
    """(first, second) with each subfunction defined in both (of at least ``min_chars`` characters of C in
    ``second``) kept in ``first`` only: exported from it under ``prefix`` + its name (hidden visibility), and in
    ``second`` a call to that. Sources with nothing to share come back unchanged."""
    ours = {m.group(1, 2): m for m in _DEFINITION.finditer(first)}
    shared = []
    for m in _DEFINITION.finditer(second):
        own = ours.get(m.group(1, 2))
        end = _body_end(second, m.start())
        if (
            own is not None
            and end - m.start() >= min_chars
            and _same(first[own.end() : _body_end(first, own.start())], second[m.end() : end])
        ):
            shared.append((own, m, end))
    for own, m, end in sorted(shared, key=lambda found: -found[1].start()):  # from the end: offsets stay valid
        symbol = prefix + own.group(1)
        stub = (
            f"/* {own.group(1)}: the first unit's */\nint {symbol}{_SIGNATURE};\n"
            f"static int {m.group(3)}{_SIGNATURE} {{\n  return {symbol}(arg, res, iw, w, mem);\n}}\n"
        )
        second = second[: m.start()] + stub + second[end:]
        first += (
            f'\n__attribute__((visibility("hidden"))) int {symbol}{_SIGNATURE} {{\n'
            f"  return {own.group(3)}(arg, res, iw, w, mem);\n}}\n"
        )
    return first, second


def _same(a: str, b: str) -> bool:
    """Whether two definitions' text is the same code: equal but for the numbers CasADi gives a unit's sparsity
    constants and subfunctions (two functions of one name and signature could otherwise differ)."""
    return _NUMBERED.sub(r"\1", a) == _NUMBERED.sub(r"\1", b)


def _body_end(src: str, start: int) -> int:
    """The offset just after the definition starting at ``start``: CasADi closes a function with a lone "}"."""
    end = src.find("\n}\n", start)
    if end < 0:
        raise ValueError("a generated function with no closing brace")
    return end + 3
