"""Quasi-static limit: a very slow actuator motion, and the platform follows rigid-cable kinematics.

Reference (linear constraints, l_i + u_i(1) + z + alpha y_i - beta x_i = 0):
actuator A pays cables 1, 2 out by l(t), B holds 3, 4. The pattern
(l, l, 0, 0) is bounce plus tilt about x, with no saddle part, so the four
equal tensions m_c g / 4 stay compatible and the cables keep the static
stretch u_i(1) of runtime/analysis/exact_references.py, with hanging length L - s_v + l_i (the
cable paid out hangs). Then

    z = -mean_i(l_i + u_i),   alpha = -sum_i y_i (l_i + u_i) / sum_i y_i^2,   beta = 0.

Tolerance: the motion is a smooth step of 0.2 m over T = 30 s, largest
acceleration 5.77 h / T^2 = 1.3e-3 m/s^2. The lag behind the quasi-static
pose is about l_dd / omega^2 (omega = 13.9 rad/s for tilt, 33 for bounce):
1e-5 m against 0.1 m of bounce and tilt at the joints, 1e-4 relative; the
platform's inertia adds I_xx alpha_dd / (4 a) ~ 11 N to the tensions, 4e-4
of 30 kN. Tolerances 1e-3 relative (pose, against its largest value) and
1e-3 (tensions) hold these with margin and fail for a stretch or
kinematics that is off by a percent. The enriched basis carries the
static stretch exactly at any n, so n = 2 suffices.
"""

from __future__ import annotations

import numpy as np

from cableswing import Simulation, load_case
from cableswing.analysis import exact_references as exact

T_MOVE = 30.0


def test_slow_motion_follows_rigid_cable_kinematics():
    sc = load_case("paper-swing").replace(
        n=2,
        basis="enriched",
        eta=1e-4,
        t_end=T_MOVE,
        dt=0.5,
        **{
            "actuators.A.kind": "smooth_step",
            "actuators.A.height": 0.2,
            "actuators.A.t0": 0,
            "actuators.A.duration": T_MOVE,
        },
    )
    ds = Simulation(sc).run().ds
    l = ds.l.values  # (time, cable)
    # the paper's cable (L, EA, rho) on g = 10, from the exit sheave at 5.42 m; m_c = 1.2e4 kg
    ref = exact.quasi_static_pose(l, sc.model.joint_positions, 7.19, 1.2e11 * 2.01e-4, 0.9753, 10.0, 5.42, 1.2e4)
    z, alpha, lam, u = ref["z"], ref["alpha"], ref["tension"], ref["u_end"]
    assert abs(l[-1, 0] - 0.2) < 1e-12 and np.abs(alpha).max() > 0.03  # it did move: 0.2 m, 2 degrees
    np.testing.assert_allclose(ds.z.values, z, atol=1e-3 * np.abs(z).max())
    np.testing.assert_allclose(ds.alpha.values, alpha, atol=1e-3 * np.abs(alpha).max())
    assert np.abs(ds.beta.values).max() < 1e-9
    np.testing.assert_allclose(ds.tension.values, lam, rtol=1e-3)
    # the stretch itself, not only the pose: u_end against the exact static stretch
    np.testing.assert_allclose(ds.u_end.values, u, rtol=1e-3)
