"""Two generated C units sharing one copy of a common subfunction give what CasADi's virtual machine gives.

The units are compiled with the system C compiler, linked into one library and called through
``casadi.external``; the reference is the same functions evaluated by CasADi itself.
"""

from __future__ import annotations

import subprocess

import casadi as ca
import numpy as np
import pytest

from cableswing.core.compiled import compiler
from cableswing.core.shared_subfunctions import share

pytestmark = pytest.mark.skipif(compiler() is None, reason="needs a C compiler")


def _units():
    x = ca.SX.sym("x", 3)
    common = ca.Function("common_terms", [x], [ca.vertcat(ca.sin(x[0]) * x[1], ca.exp(x[2]) + x[0] ** 2)])
    y = ca.MX.sym("y", 3)
    first = ca.Function("fa", [y], [common(y)[0] + 2 * common(y)[1]])
    second = ca.Function("fb", [y], [common(y) * y[0]])
    gen = {}
    for unit, f in (("unit_a", first), ("unit_b", second)):
        cg = ca.CodeGenerator(f"{unit}.c", {"with_header": False})
        cg.add(f)
        gen[unit] = cg.dump()
    return first, second, gen["unit_a"], gen["unit_b"]


def test_the_second_unit_calls_the_first_units_copy_and_computes_the_same(tmp_path):
    first, second, a, b = _units()
    a2, b2 = share(a, b, "shared_", min_chars=0)
    assert "common_terms" in b and b2.count("sin(") == 0 < b.count("sin(")  # the body left the second unit
    assert a2.startswith(a) and "shared_common_terms" in a2 and "shared_common_terms" in b2
    cc = compiler()[0]
    objs = []
    for name, src in (("a", a2), ("b", b2)):
        (tmp_path / f"{name}.c").write_text(src)
        subprocess.run(
            [cc, "-O1", "-fPIC", "-c", str(tmp_path / f"{name}.c"), "-o", str(tmp_path / f"{name}.o")], check=True
        )
        objs.append(str(tmp_path / f"{name}.o"))
    lib = str(tmp_path / "both.so")
    subprocess.run([cc, "-shared", *objs, "-o", lib, "-lm"], check=True)
    x0 = np.array([0.3, -1.2, 0.7])
    for f in (first, second):
        got = np.asarray(ca.external(f.name(), lib)(x0)).ravel()
        assert np.array_equal(got, np.asarray(f(x0)).ravel())


def test_sources_with_nothing_in_common_or_too_small_come_back_unchanged():
    _, _, a, b = _units()
    assert share(a, b, "shared_") == (a, b)  # the common subfunction is below the default size
    x = ca.SX.sym("x")
    cg = ca.CodeGenerator("other.c", {"with_header": False})
    cg.add(ca.Function("g", [x], [ca.cos(x)]))
    other = cg.dump()
    assert share(a, other, "shared_", min_chars=0) == (a, other)


def test_a_subfunction_of_the_same_name_and_signature_but_other_code_is_not_shared():
    x = ca.SX.sym("x", 3)
    y = ca.MX.sym("y", 3)
    units = []
    for unit, expr in (("unit_a", ca.sin(x[0]) * x[1]), ("unit_b", ca.cos(x[0]) * x[1])):
        common = ca.Function("common_terms", [x], [expr])  # one name and signature, two bodies
        cg = ca.CodeGenerator(f"{unit}.c", {"with_header": False})
        cg.add(ca.Function(f"f_{unit}", [y], [common(y) * y[2]]))
        units.append(cg.dump())
    assert all("common_terms" in u for u in units)
    assert share(*units, "shared_", min_chars=0) == tuple(units)
