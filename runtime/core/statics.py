"""Static equilibrium: all velocities and accelerations zero (docs/model.md section 7).

Solves Q(q, 0, l, 0, 0, p) + G(q)^T lam = 0 and g(q, l, p) = 0 for q and the
tensions lam by Newton's method on the emitted functions. In the linear
variant the rigid-body coordinates x, y and gamma have no stiffness; they are
held at zero (their equations are dropped with them). Any other direction
without stiffness keeps its starting value (Newton steps by least squares).

Examples
--------
>>> from cableswing.core.model import load_model
>>> from cableswing.config.cases import load_case
>>> model = load_model(n=2, basis="paper")
>>> p = load_case("paper-swing").parameter_values(model.parameters)
>>> st = static_equilibrium(model, p, [0, 0, 0, 0])
>>> [round(t) for t in st.tension]
[30000, 30000, 30000, 30000]
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..errors import CableswingError
from .model import Model

HELD_LINEAR = ("x", "y", "gamma")


class StaticsError(CableswingError, RuntimeError):
    """Newton's method did not find the static equilibrium."""


@dataclass
class StaticState:
    q: np.ndarray
    tension: np.ndarray
    residual: float
    iterations: int


def residual_function(model: Model) -> ca.Function:
    key = "static_residual"
    if key not in model.cache:
        q, lam = ca.SX.sym("q", model.n_q), ca.SX.sym("lam", model.m)
        l, p = ca.SX.sym("l", model.m), ca.SX.sym("p", len(model.p_names))
        z0 = ca.SX.zeros(model.n_q)
        zm = ca.SX.zeros(model.m)
        Q = model["generalized_forces"](q, z0, l, zm, zm, p)
        G = model["constraint_jacobian"](q, z0, l, zm, zm, p)
        g = model["constraint"](q, z0, l, zm, zm, p)
        z = ca.vertcat(q, lam)
        r = ca.vertcat(Q + G.T @ lam, g)
        model.cache[key] = ca.Function(key, [z, l, p], [r, ca.jacobian(r, z)])
    return model.cache[key]


def scaled_lstsq(J: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Least squares after equilibrating rows and columns (forces in N, lengths in m, tensions of 1e4 N)."""

    def inv(x):
        return np.divide(1.0, x, out=np.ones_like(x), where=x > 0)

    rs = inv(np.abs(J).max(axis=1))
    Jr = J * rs[:, None]
    cs = inv(np.abs(Jr).max(axis=0))
    b = np.asarray(b)
    shape = (-1,) + (1,) * (b.ndim - 1)  # b may hold several right-hand sides as columns
    y, *_ = np.linalg.lstsq(Jr * cs[None, :], b * rs.reshape(shape), rcond=1e-10)
    return y * cs.reshape(shape)


def held_coordinates(model: Model) -> tuple[str, ...]:
    return HELD_LINEAR if model.constraint == "linear" else ()


def free_unknowns(model: Model, held: tuple[str, ...]) -> np.ndarray:
    """Indices into z = (q, lam) that Newton's method solves for: all but the held coordinates."""
    n = model.n_q
    return np.array([i for i, name in enumerate(model.q_names) if name not in held] + list(range(n, n + model.m)))


def static_equilibrium(
    model: Model, p, l, held: tuple[str, ...] | None = None, q0=None, tol: float = 1e-13, max_iter: int = 50
) -> StaticState:
    """Static equilibrium for actuator positions l and parameters p.

    Parameters
    ----------
    held : names of coordinates held at their value in ``q0`` (default: x, y,
        gamma for the linear variant, none for the exact one).
    tol : relative size of the last Newton step at which to stop.
    """
    held = held_coordinates(model) if held is None else held
    f = residual_function(model)
    n, m = model.n_q, model.m
    free = free_unknowns(model, held)
    z = np.zeros(n + m)
    if q0 is not None:
        z[:n] = q0
    l, p = np.asarray(l, float), np.asarray(p, float)
    scale = np.ones(n + m)
    for it in range(1, max_iter + 1):
        r, J = (np.asarray(x) for x in f(z, l, p))
        r = r.ravel()
        # least squares: directions without stiffness (a platform on two ropes turning about the
        # line through its joints; x, y, gamma of the exact variant before the cables carry load)
        # get no step, so they stay where q0 put them
        if not (np.all(np.isfinite(J)) and np.all(np.isfinite(r))):
            raise StaticsError(
                f"static equilibrium: the equations are not finite at Newton iteration {it}; " + _scale_hint(model, p)
            )
        try:
            step = scaled_lstsq(J[np.ix_(free, free)], -r[free])
        except np.linalg.LinAlgError:
            raise StaticsError(
                f"static equilibrium: Newton's linear system could not be solved at iteration {it}; "
                + _scale_hint(model, p)
            ) from None
        z[free] += step
        scale[free] = np.maximum(np.abs(z[free]), 1e-3)
        if np.max(np.abs(step) / scale[free]) < tol:
            r = np.asarray(f(z, l, p)[0]).ravel()
            return StaticState(z[:n].copy(), z[n:].copy(), float(np.max(np.abs(r[free]))), it)
    raise StaticsError(
        f"static equilibrium not found in {max_iter} Newton iterations "
        f"(last relative step {np.max(np.abs(step) / scale[free]):.2e}); " + _hint(model, p)
    )


def _scale_hint(model: Model, p) -> str:
    joints = model.joint_positions(p)
    big = [e["name"] for e, v in zip(model.parameters, p) if abs(v) > 1e100 or 0 < abs(v) < 1e-100]
    if big:
        return f"parameters far out of any physical range: {', '.join(big[:6])}"
    return (
        f"the joints are {float(np.abs(joints).max()):.3g} m from the centroid at most; a platform held at "
        "(nearly) one point has no stiffness against tilting: spread the joints (model.joint_radius, model.joints)"
    )


def _hint(model: Model, p) -> str:
    joints = model.joint_positions(p)[:, :2]
    size = max(float(np.abs(joints).max()), 1e-300)
    if model.m > 2 and np.linalg.matrix_rank(np.c_[np.ones(model.m), joints / size], tol=1e-9) < 3:
        return (
            "the joints lie on one line seen from above, so nothing holds the platform's rotation about it; "
            "spread them around the centroid (model.joints)"
        )
    return "check that every cable is taut (positive tension) for these parameters and l"
