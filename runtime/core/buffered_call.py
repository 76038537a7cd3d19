"""A CasADi function called on numpy arrays through CasADi's buffer interface: no DM in or out.

Calling a CasADi function on a numpy array converts it element by element in Python (``DM_from_array``):
a map of the trivial x -> 2 x over 2001 samples of 18 states took 3.3 us a sample called on numpy, 0.33 on
a DM and 0.20 through buffers (measured in one process). That conversion, not the compiled code, was
most of the condensed model's recovery of tensions and u_end in a study (10 ms of a 37 ms run).

Arrays are read and written in CasADi's order, column-major: a (K, n) C-ordered array is the data of an
(n, K) matrix, such as a map over K samples takes and returns.

Examples
--------
>>> import casadi as ca, numpy as np
>>> x = ca.SX.sym("x", 2)
>>> f = BufferedCall(ca.Function("f", [x], [2 * x]).map("f_map", "serial", 3, [], []))
>>> f(np.arange(6.0).reshape(3, 2))[0].reshape(3, 2).tolist()
[[0.0, 2.0], [4.0, 6.0], [8.0, 10.0]]
"""

from __future__ import annotations

import casadi as ca
import numpy as np


class BufferedCall:
    """``f`` on dense numpy inputs; returns its outputs as new 1-D arrays of their nonzeros (column-major)."""

    def __init__(self, f: ca.Function):
        args = f.mx_in()
        # outputs written whole: a sparse output (an actuator's zero accelerations) is made dense first
        self.f = ca.Function(f.name(), args, [ca.densify(y) for y in f.call(args)])
        self.sizes = [int(self.f.nnz_in(k)) for k in range(self.f.n_in())]
        self.buffer, self.evaluate = self.f.buffer()
        self.outs = [np.zeros(int(self.f.nnz_out(k))) for k in range(self.f.n_out())]
        for k, out in enumerate(self.outs):
            self.buffer.set_res(k, memoryview(out))

    def __call__(self, *args) -> list[np.ndarray]:
        if len(args) != len(self.sizes):
            raise ValueError(f"{self.f.name()} takes {len(self.sizes)} inputs, got {len(args)}")
        held = [bind_input(self.buffer, self.f, k, arg) for k, arg in enumerate(args)]  # alive until the call
        self.evaluate()
        del held
        return [out.copy() for out in self.outs]


def bind_input(buffer, f: ca.Function, k: int, value) -> np.ndarray:
    """Set input ``k`` of ``f``'s buffer to ``value``, read in C order as the matrix's column-major data (a vector,
    or the (K, n) transpose of an (n, K) matrix); returns the array to keep alive until the call."""
    a = np.ascontiguousarray(value, dtype=float).reshape(-1)
    if a.size != f.nnz_in(k) or f.nnz_in(k) != f.numel_in(k):
        raise ValueError(f"{f.name()}: input {f.name_in(k)} has {a.size} values, expected {f.nnz_in(k)} (dense)")
    buffer.set_arg(k, memoryview(a))
    return a


def evaluate_named(f: ca.Function, args: dict, outputs) -> tuple[dict[str, np.ndarray], dict]:
    """``f(**args)`` through buffers, without wrapping ``f``: the dense ``outputs`` named as numpy arrays
    (rows, columns), and the statistics of this call (an integrator's steps).

    ``f.stats()`` keeps the previous ordinary call's statistics after a buffer call; the buffer's own are
    this call's. A DM of a condensed run's 18 x 1900 states took 3.4 ms to reach numpy, a tenth of the run.
    """
    buffer, evaluate = f.buffer()
    held = [bind_input(buffer, f, k, args[name]) for k, name in enumerate(f.name_in()) if name in args]
    out = {}
    for k, name in enumerate(f.name_out()):
        if name in outputs and f.nnz_out(k) == f.numel_out(k) > 0:
            out[name] = (k, np.zeros(f.nnz_out(k)))
            buffer.set_res(k, memoryview(out[name][1]))
    evaluate()
    del held
    return {name: a.reshape(f.size2_out(k), f.size1_out(k)).T for name, (k, a) in out.items()}, buffer.stats()
