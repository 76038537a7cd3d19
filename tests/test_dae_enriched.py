"""The DAE path (IDAS) with the enriched basis at n >= 8 and internal damping (docs/model.md sections 3, 6).

The enriched basis' xi is nearly a combination of the sines, so the modal accelerations, IDAS's algebraic
states, carry round-off of 2e-8 to 6e-8 m/s^2 (n = 8 to 12), above atol; IDAS's Newton test could not
pass and it stopped with IDA_CONV_FAIL (n = 8 at t = 5 s with the default tolerances; n = 8 and 12 within
the first second at rtol 1e-10, atol 1e-12).

Reference: the other solution path. With linear constraints the reduced ODE (CVODES) and the DAE describe
the same motion; at rtol 1e-10, atol 1e-12 their tensions agree to 5e-8 of the peak over 2 s (measured).
"""

from __future__ import annotations

import numpy as np
import pytest

from cableswing import Simulation, load_case
from cableswing.core.dae import algebraic_abstol, dae_problem
from cableswing.core.initial_state import consistent_accelerations

ENRICHED = {"basis": "enriched", "eta": 1e-4, "dt": 0.01}


def _case(**changes):
    return load_case("paper-swing").replace(**{**ENRICHED, **changes})


def simulate(sc):
    return Simulation(sc).run().ds


def test_dae_runs_past_the_old_failure_at_default_tolerances():
    ds = simulate(_case(n=8, t_end=5, solver="dae"))
    assert float(ds.time[-1]) == 5.0
    assert np.abs(ds.constraint_residual.values).max() < 1e-8


@pytest.mark.parametrize("n", [8, 12])
def test_dae_agrees_with_ode_at_tight_tolerances(n):
    """2 s cover the 1 s switch, where the tension jumps."""
    ode, dae = (simulate(_case(n=n, t_end=2, rtol=1e-10, atol=1e-12, solver=m)).tension.values for m in ("ode", "dae"))
    assert np.abs(dae - ode).max() / np.abs(ode).max() < 1e-6
    assert np.ptp(ode[:, 0]) > 1e3  # the motion is not trivial


@pytest.mark.parametrize("basis, raised", [("paper", False), ("enriched", True)])
def test_algebraic_tolerances_are_raised_only_above_round_off(basis, raised):
    """Default tolerances: the paper basis keeps atol on every algebraic state; the enriched basis raises
    the modal accelerations only, never the tensions."""
    sim = Simulation(_case(n=8, basis=basis, solver="dae"))
    s, (st, qd0) = sim.setup, sim.start
    opts = sim.scenario.solver
    l, v, a = (np.asarray(y).ravel() for y in s.act(0.0))
    qdd, lam = consistent_accelerations(s.model, s.p, st.q, qd0, l, v, a)
    tol = algebraic_abstol(
        s.model,
        dae_problem(s.model, s.act, opts),
        np.concatenate([st.q, qd0]),
        np.concatenate([qdd, lam]),
        np.concatenate([s.p, [0.0]]),
        opts.atol,
    )
    n, m = s.model.n_q, s.model.m
    assert np.all(tol[n:] == opts.atol)
    assert np.all(tol[m * s.model.n_b : n] == opts.atol)
    assert (tol[: m * s.model.n_b].max() > 10 * opts.atol) == raised
