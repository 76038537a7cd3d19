"""Geometric matching conditions between a cable's platform end and its joint (docs/model.md section 5).

g = 0 says the cable's end, at path position l + L + u(1), reaches the joint.
Both variants are written for one generic cable and the platform.

Examples
--------
>>> from cableswing.modeling.basis import Basis
>>> from cableswing.modeling.cable import Cable
>>> from cableswing.modeling.platform import Platform
>>> c, p = Cable(Basis(1), 1), Platform()
>>> linear(c, p)
alpha*joint_y - beta*joint_x + l + sqrt(2)*q_1 + z
"""

from __future__ import annotations

import sympy as sp

from .cable import Cable
from .platform import Platform

VARIANTS = ("linear", "exact")


def exit_point(cable: Cable) -> sp.Matrix:
    """P_i: where the cable leaves its last sheave, above the joint in the reference state."""
    return sp.Matrix([cable.bx, cable.by, cable.bz + cable.L - cable.s_exit])


def exact(cable: Cable, platform: Platform) -> sp.Expr:
    """l + L + u(1) - s_v - |r_c + R b - P| (the paper's eq. 10, hanging segment from P)."""
    b = sp.Matrix([cable.bx, cable.by, cable.bz])
    d = platform.joint_position(b) - exit_point(cable)
    return cable.l + cable.L + cable.end_displacement() - cable.s_exit - sp.sqrt((d.T * d)[0])


def linear(cable: Cable, platform: Platform) -> sp.Expr:
    """l + u(1) + z + alpha y_b - beta x_b (small angles and translations)."""
    return cable.l + cable.end_displacement() + platform.z + platform.alpha * cable.by - platform.beta * cable.bx


def constraint(variant: str, cable: Cable, platform: Platform) -> sp.Expr:
    if variant not in VARIANTS:
        raise ValueError(f"constraint variant must be one of {VARIANTS}, got {variant!r}")
    return {"linear": linear, "exact": exact}[variant](cable, platform)
