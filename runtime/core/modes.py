"""Small undamped oscillations about the static equilibrium, actuators held.

At fixed actuators (l = l0, v = a = 0) the equations M qdd = Q + G^T lam,
g(q) = 0 linearised about the static state (q0, lam0) are

    M0 dqdd = (dQ/dq + sum_i lam0_i d2g_i/dq2) dq + G0^T dlam,   G0 dq = 0.

With dq = T r, T a basis of the null space of G0 (G0 T = 0), the multiplier
drops out and the modes solve K w = omega^2 Mr w with

    Mr = T^T M0 T,   K = -T^T (dQ/dq + sum_i lam0_i H_i) T.

- Linear constraints: G is constant and H_i = 0, so T = Phi of the ODE
  reduction (q = Phi p1 + W l, ``reduced.Reduction``).
- Exact constraints: T spans the null space of G(q0), and lam0 * H_i adds
  the geometric stiffness of the taut hanging segments (the platform's sway
  and yaw pendulum modes).

The linear variant leaves x, y and yaw without stiffness (rigid-body
modes). They are not dropped but eliminated: having no stiffness they move
only to keep momentum (Mbb bdd = -Mba add), which leaves the mass
Maa - Mab Mbb^-1 Mba on the others. This gives the same nonzero
frequencies as the full problem without separating numerical zeros.

Velocity-dependent forces vanish at rest with v = 0, except damping, which
the undamped analysis leaves out.

Examples
--------
>>> import cableswing as cs
>>> m = cs.load_model(n=2, basis="paper")  # paper-swing names the paper basis
>>> res = modal_analysis(m, cs.load_case("paper-swing").parameter_values(m.parameters), [0, 0, 0, 0])
>>> res.labels[:3], res.frequencies_hz[:3].round(2).tolist()
(['tilt about x', 'tilt about y', 'bounce'], [2.34, 2.34, 5.59])
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np
import scipy.linalg as sla

from ..config.checks import ScenarioError
from .model import Model
from .reduced_ode import Reduction
from .statics import held_coordinates, static_equilibrium

#: label of a mode whose kinetic energy is mostly in this platform coordinate
POSE_LABELS = {
    "x": "sway x",
    "y": "sway y",
    "z": "bounce",
    "alpha": "tilt about x",
    "beta": "tilt about y",
    "gamma": "yaw",
}
#: eigenvalues this close (relative) are one degenerate eigenspace (symmetric layouts)
DEGENERATE_RTOL = 1e-7


@dataclass
class ModalResult:
    """Undamped modes about the static state ``q0`` (tensions ``tension``) at actuator positions ``l0``.

    ``shapes[:, k]`` is mode k in q, scaled so that its largest axial cable
    displacement or joint displacement is 1 (m per unit modal amplitude);
    ``platform_fraction[k]`` is the share of its kinetic energy in the
    platform.
    """

    model: Model
    p: np.ndarray
    l0: np.ndarray
    q0: np.ndarray
    tension: np.ndarray
    frequencies_hz: np.ndarray
    shapes: np.ndarray
    labels: list[str]
    platform_fraction: np.ndarray

    @property
    def joint_radius(self) -> float:
        """Largest joint distance from the centroid (m)."""
        return joint_radius(self.model, self.p)

    def cable_profiles(self, k: int, xi: np.ndarray) -> np.ndarray:
        """u_i(xi) of mode k along every cable: (len(xi), m)."""
        return cable_profiles(self.model, self.p, self.shapes[:, k], xi)

    def pose(self, k: int) -> np.ndarray:
        """Mode k's platform motion (x, y, z, alpha, beta, gamma)."""
        return _pose(self.model, self.shapes[:, k])

    def lowest(self, label: str) -> float:
        """Frequency in Hz of the lowest mode with this label."""
        hits = [f for f, lab in zip(self.frequencies_hz, self.labels) if lab == label]
        if not hits:
            raise KeyError(f"no mode labelled {label!r}; labels are {sorted(set(self.labels))}")
        return float(hits[0])


def _linearised_terms(model: Model) -> ca.Function:
    """(q, l, lam, p) -> M, dQ/dq + d(G^T lam)/dq, G at rest (qd = v = a = 0)."""
    key = "modal_terms"
    if key not in model.cache:
        n, m = model.n_q, model.m
        q, l, lam = ca.SX.sym("q", n), ca.SX.sym("l", m), ca.SX.sym("lam", m)
        p = ca.SX.sym("p", len(model.p_names))
        args = (q, ca.SX.zeros(n), l, ca.SX.zeros(m), ca.SX.zeros(m), p)
        G = model["constraint_jacobian"](*args)
        force = model["generalized_forces"](*args) + G.T @ lam
        model.cache[key] = ca.Function(key, [q, l, lam, p], [model["mass_matrix"](*args), ca.jacobian(force, q), G])
    return model.cache[key]


def _reduction_matrix(model: Model, p) -> np.ndarray:
    """Phi of the linear variant's reduction q = Phi p1 + W l (constant, depends on p only)."""
    key = "modal_phi"
    if key not in model.cache:
        ps = ca.SX.sym("p", len(model.p_names))
        red = Reduction(model, ps)
        model.cache[key] = (ca.Function("phi", [ps], [red.Phi]), red.ind)
    phi, _ = model.cache[key]
    return np.asarray(phi(p))


def tangent_basis(model: Model, p, G: np.ndarray) -> np.ndarray:
    """Columns spanning the admissible displacements, G dq = 0."""
    if model.constraint == "linear":
        return _reduction_matrix(model, p)
    return sla.null_space(G)


def _symmetric(A: np.ndarray, what: str) -> np.ndarray:
    asym = np.abs(A - A.T).max() / max(np.abs(A).max(), 1e-300)
    if asym > 1e-8:
        raise ScenarioError(
            f"linearised {what} is not symmetric (relative asymmetry {asym:.1e}): "
            "the forces at rest are not conservative"
        )
    return 0.5 * (A + A.T)


def _condense(Mr, Kr, T, floating):
    """Eliminate the stiffness-free reduced coordinates ``floating`` (see the module docstring).

    Returns the mass and stiffness of the others and the map E from their
    amplitudes to all reduced amplitudes.
    """
    nr = Mr.shape[0]
    keep = np.setdiff1d(np.arange(nr), floating)
    if np.abs(Kr[np.ix_(floating, np.arange(nr))]).max(initial=0.0) > 1e-9 * np.abs(Kr).max():
        raise ScenarioError("a coordinate held in the statics (rigid-body motion) has stiffness in this model")
    E = np.zeros((nr, keep.size))
    E[keep, np.arange(keep.size)] = 1.0
    if floating.size:
        E[floating] = -np.linalg.solve(Mr[np.ix_(floating, floating)], Mr[np.ix_(floating, keep)])
    return E.T @ Mr @ E, Kr[np.ix_(keep, keep)], E


def _eig(K: np.ndarray, M: np.ndarray):
    """Generalised eigenpairs K v = omega^2 M v, lowest first.

    Solved as M v = (1/omega^2) K v: a symmetric eigensolver is accurate
    relative to the largest eigenvalue, and the inverse problem makes that
    the lowest mode, the one of interest (kilohertz cable modes next to a
    2 Hz tilt mode would otherwise cost it seven digits). Mass scaling first,
    so that light cable and heavy platform rows compare.
    """
    d = 1.0 / np.sqrt(np.diag(M))
    mu, V = sla.eigh(M * d[:, None] * d[None, :], K * d[:, None] * d[None, :])
    return 1.0 / mu[::-1], V[:, ::-1] * d[:, None]


def _localise(S: np.ndarray, w2: np.ndarray, mass: np.ndarray) -> np.ndarray:
    """Within each degenerate eigenspace pick the basis aligned with single coordinates of q.

    Any basis of a degenerate eigenspace is valid; eigh returns an arbitrary
    one, which would mix tilt about x with tilt about y. Pivoted QR on the
    rows weighted by sqrt(M_jj) (so that the heavy platform coordinates count
    by their kinetic energy) picks the coordinates of q that best separate
    the space; each returned shape is one
    in its own coordinate and zero in the others chosen, and the shapes come
    in the order of those coordinates (tilt about x before tilt about y).
    """
    S = S.copy()
    k = 0
    while k < len(w2):
        j = k + 1
        while j < len(w2) and abs(w2[j] - w2[k]) <= DEGENERATE_RTOL * max(abs(w2[k]), 1e-300):
            j += 1
        if j - k > 1:
            block = S[:, k:j]
            _, _, piv = sla.qr((block * np.sqrt(mass)[:, None]).T, pivoting=True, mode="economic")
            rows = np.sort(piv[: j - k])
            S[:, k:j] = block @ np.linalg.inv(block[rows, :])
        k = j
    return S


def joints(model: Model, p) -> np.ndarray:
    """Joint positions b_i in body axes from the parameter vector: (m, 3)."""
    return model.joint_positions(p)


def joint_radius(model: Model, p) -> float:
    """Largest joint distance from the centroid (m)."""
    return float(np.linalg.norm(joints(model, p), axis=1).max())


def _joint_displacement(model: Model, p, shape: np.ndarray) -> np.ndarray:
    """Linearised displacement of every joint, translation + rotation x b_i: (m, 3)."""
    pose = _pose(model, shape)
    return pose[:3] + np.cross(pose[3:], joints(model, p))


def cable_profiles(model: Model, p, shape: np.ndarray, xi: np.ndarray) -> np.ndarray:
    """Axial displacement u_i(xi) of every cable for the coordinates ``shape``: (len(xi), m).

    ``axial_displacement`` is linear in q, so a mode shape evaluates to the
    mode's u(xi) directly.
    """
    n, m = model.n_q, model.m
    f = model["axial_displacement"]
    zq, zm = np.zeros(n), np.zeros(m)
    return np.array([np.asarray(f(shape, zq, zm, zm, zm, p, x)).ravel() for x in xi])


def _label(model: Model, M: np.ndarray, shape: np.ndarray, cutoff: float = 0.5) -> tuple[str, float]:
    """Name of the platform coordinate holding most of the kinetic energy, or "cable"."""
    energy = shape * (M @ shape)
    total = energy.sum()
    pose_idx = np.arange(model.n_q - 6, model.n_q)
    frac = float(energy[pose_idx].sum() / total)
    if frac < cutoff:
        return "cable", frac
    return POSE_LABELS[model.q_names[pose_idx[np.argmax(energy[pose_idx])]]], frac


def _normalise(model: Model, p, shape: np.ndarray) -> np.ndarray:
    xi = np.linspace(0.0, 1.0, 21)
    scale = max(np.abs(cable_profiles(model, p, shape, xi)).max(), np.abs(_joint_displacement(model, p, shape)).max())
    # sign: the first coordinate of any size positive, so repeated runs give the same shapes
    lead = shape[np.argmax(np.abs(shape) > 1e-6 * np.abs(shape).max())]
    return shape / scale * np.sign(lead)


def modal_analysis(model: Model, p, l0, q0=None) -> ModalResult:
    """Frequencies (Hz, ascending), shapes and labels of the undamped modes about the static state at l0.

    Parameters
    ----------
    model : generated model (either constraint variant).
    p : parameter vector in the order of ``model.p_names``; damping is ignored.
    l0 : actuator positions, held fixed (m).
    q0 : starting guess for the statics.
    """
    p, l0 = np.asarray(p, float), np.asarray(l0, float)
    st = static_equilibrium(model, p, l0, q0=q0)
    M, dF, G = (np.asarray(x) for x in _linearised_terms(model)(st.q, l0, st.tension, p))
    T = tangent_basis(model, p, G)
    Mr = _symmetric(T.T @ M @ T, "mass matrix")
    Kr = _symmetric(-T.T @ dF @ T, "stiffness matrix")
    floating = _floating_columns(model, T)
    Mc, Kc, E = _condense(Mr, Kr, T, floating)
    w2, V = _eig(Kc, Mc)
    if w2.min() < -1e-9 * np.abs(w2).max():
        raise ScenarioError(f"the static state is unstable (omega^2 = {w2.min():.3e} 1/s^2)")
    S = _localise(T @ (E @ V), w2, np.diag(M))
    shapes = np.column_stack([_normalise(model, p, s) for s in S.T])
    labels, frac = zip(*(_label(model, M, s) for s in shapes.T))
    freq = np.sqrt(np.maximum(w2, 0.0)) / (2 * np.pi)
    return ModalResult(model, p, l0, st.q, st.tension, freq, shapes, list(labels), np.array(frac))


def _floating_columns(model: Model, T: np.ndarray) -> np.ndarray:
    """Reduced coordinates that are the held rigid-body coordinates (x, y, yaw of the linear variant)."""
    idx = [model.q_names.index(name) for name in held_coordinates(model)]
    cols = []
    for k in idx:
        hit = np.flatnonzero((np.abs(T[k]) == 1.0) & (np.count_nonzero(T, axis=0) == 1))
        cols += list(hit)
    return np.array(sorted(cols), int)


def to_dict(res: ModalResult, count: int | None = None) -> dict:
    """JSON-ready summary: frequencies, labels, platform motion and cable end displacement per mode."""
    model = res.model
    k = len(res.frequencies_hz) if count is None else min(count, len(res.frequencies_hz))
    modes = []
    for j in range(k):
        s = res.shapes[:, j]
        u_end = cable_profiles(model, res.p, s, np.array([1.0]))[0]
        modes.append(
            {
                "frequency_hz": float(res.frequencies_hz[j]),
                "label": res.labels[j],
                "platform_energy_fraction": float(res.platform_fraction[j]),
                "platform": dict(zip(model.pose_names, (float(v) for v in _pose(model, s)))),
                "u_end": u_end.tolist(),
            }
        )
    return {
        "model": model.name,
        "constraint": model.constraint,
        "l0": res.l0.tolist(),
        "static_tension_N": res.tension.tolist(),
        "frequencies_hz": res.frequencies_hz.tolist(),
        "labels": res.labels,
        "modes": modes,
        "units": {
            "frequency_hz": "Hz",
            "platform": "m, rad per unit modal amplitude",
            "u_end": "m per unit modal amplitude",
        },
        "note": "undamped, actuators held; rigid-body x, y, yaw of the linear variant removed",
    }


def _pose(model: Model, shape: np.ndarray) -> np.ndarray:
    return shape[[model.q_names.index(k) for k in model.pose_names]]
