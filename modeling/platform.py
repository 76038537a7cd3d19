"""The rigid platform: 6 DOF, roll-pitch-yaw angles about fixed axes (docs/model.md sections 2 and 4).

Examples
--------
>>> p = Platform()
>>> p.rotation().subs({p.alpha: 0, p.beta: 0, p.gamma: 0})
Matrix([
[1, 0, 0],
[0, 1, 0],
[0, 0, 1]])
"""

from __future__ import annotations

import sympy as sp

#: name, unit, description of the platform parameters, in parameter-vector order.
#: I_c is the inertia tensor in body axes about the centroid; I_xy etc. are its
#: off-diagonal *entries* (the tensor is symmetric), not products of inertia.
PLATFORM_PARAMETERS = (
    ("m_c", "kg", "platform mass"),
    ("I_xx", "kg m^2", "inertia tensor entry xx"),
    ("I_yy", "kg m^2", "inertia tensor entry yy"),
    ("I_zz", "kg m^2", "inertia tensor entry zz"),
    ("I_xy", "kg m^2", "inertia tensor entry xy (= yx)"),
    ("I_xz", "kg m^2", "inertia tensor entry xz (= zx)"),
    ("I_yz", "kg m^2", "inertia tensor entry yz (= zy)"),
)
POSE = ("x", "y", "z", "alpha", "beta", "gamma")
POSE_UNITS = ("m", "m", "m", "rad", "rad", "rad")


def _rx(a):
    return sp.Matrix([[1, 0, 0], [0, sp.cos(a), -sp.sin(a)], [0, sp.sin(a), sp.cos(a)]])


def _ry(b):
    return sp.Matrix([[sp.cos(b), 0, sp.sin(b)], [0, 1, 0], [-sp.sin(b), 0, sp.cos(b)]])


def _rz(c):
    return sp.Matrix([[sp.cos(c), -sp.sin(c), 0], [sp.sin(c), sp.cos(c), 0], [0, 0, 1]])


class Platform:
    """Kinetic and potential energy of the platform."""

    def __init__(self):
        self.pose = sp.Matrix(sp.symbols(POSE, real=True))
        self.rate = sp.Matrix(sp.symbols([f"{n}_d" for n in POSE], real=True))
        self.x, self.y, self.z, self.alpha, self.beta, self.gamma = self.pose
        self.g = sp.Symbol("g", positive=True)
        (self.m_c, self.Ixx, self.Iyy, self.Izz, self.Ixy, self.Ixz, self.Iyz) = sp.symbols(
            [p[0] for p in PLATFORM_PARAMETERS], real=True
        )
        self.params = [self.m_c, self.Ixx, self.Iyy, self.Izz, self.Ixy, self.Ixz, self.Iyz]

    def inertia(self) -> sp.Matrix:
        return sp.Matrix(
            [[self.Ixx, self.Ixy, self.Ixz], [self.Ixy, self.Iyy, self.Iyz], [self.Ixz, self.Iyz, self.Izz]]
        )

    def rotation(self) -> sp.Matrix:
        """R = Rx(alpha) Ry(beta) Rz(gamma), the paper's eq. (12)."""
        return _rx(self.alpha) * _ry(self.beta) * _rz(self.gamma)

    def rate_matrix(self) -> sp.Matrix:
        """E(theta) of the paper's eq. (6): body angular velocity = E theta_dot."""
        b, c = self.beta, self.gamma
        return sp.Matrix(
            [[sp.cos(b) * sp.cos(c), sp.sin(c), 0], [-sp.cos(b) * sp.sin(c), sp.cos(c), 0], [sp.sin(b), 0, 1]]
        )

    def angular_velocity(self) -> sp.Matrix:
        return self.rate_matrix() * self.rate[3:, 0]

    def kinetic_energy(self) -> sp.Expr:
        rd, w = self.rate[:3, 0], self.angular_velocity()
        return self.m_c * (rd.T * rd)[0] / 2 + (w.T * self.inertia() * w)[0] / 2

    def potential_energy(self) -> sp.Expr:
        return self.m_c * self.g * self.z

    def joint_position(self, b: sp.Matrix) -> sp.Matrix:
        """World position of a joint at body coordinates b."""
        return self.pose[:3, 0] + self.rotation() * b
