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
        for k in range(self.f.n_in()):
            if not self.f.sparsity_in(k).is_dense():
                raise ValueError(f"{f.name()}: input {k} is sparse; BufferedCall takes dense inputs only")
        self.buffer, self.evaluate = self.f.buffer()
        self.outs = [np.zeros(int(self.f.nnz_out(k))) for k in range(self.f.n_out())]
        for k, out in enumerate(self.outs):
            self.buffer.set_res(k, memoryview(out))

    def __call__(self, *args) -> list[np.ndarray]:
        if len(args) != len(self.sizes):
            raise ValueError(f"{self.f.name()} takes {len(self.sizes)} inputs, got {len(args)}")
        held = []  # the buffer keeps pointers only: the arrays must live until the call
        for k, (arg, size) in enumerate(zip(args, self.sizes)):
            a = np.ascontiguousarray(arg, dtype=float).reshape(-1)
            if a.size != size:
                raise ValueError(f"{self.f.name()}: input {k} has {a.size} values, expected {size}")
            held.append(a)
            self.buffer.set_arg(k, memoryview(a))
        self.evaluate()
        return [out.copy() for out in self.outs]
