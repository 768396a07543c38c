"""The hover-brake fallback: finite, inside the bounds, in equilibrium with a known force."""

from __future__ import annotations

import numpy as np

from uav_ugv.control.fallback import hover_brake
from uav_ugv.control.references import disturbance_tilt
from uav_ugv.vehicles import models
from uav_ugv.vehicles.params import QuadParams

QP = QuadParams.from_urdf()


def test_hover_brake_holds_a_known_force():
    """At rest, levelled at the tilt that holds d, the command's thrust vector is m g u3 + d
    (eq. (60) in equilibrium) and no torque; without d it levels the attitude."""
    d = np.array([3.0, -2.0, 0.5])
    x = np.zeros(12)
    x[8] = 0.7  # yaw
    x[6:8] = disturbance_tilt(np.array([x[8]]), d / QP.mass)[0]
    u = hover_brake(x, QP, d)
    thrust = u[0] * models.rot_zyx(x[6:9])[:, 2]
    np.testing.assert_allclose(thrust, QP.mass * QP.g * np.array([0, 0, 1.0]) + d, atol=1e-9)
    np.testing.assert_allclose(u[1:], 0.0, atol=1e-12)
    u0 = hover_brake(x, QP)  # force unknown: torques level the tilted quad
    assert u0[1] * x[6] < 0 and u0[2] * x[7] < 0
    x[3:6] = [1.0, 0.5, 0.8]  # moving and sinking: without horizontal braking all the thrust
    u_v = hover_brake(x, QP, d, brake_xy=False)  # goes into stopping the descent
    assert u_v[0] > u[0]
    x[6:8] = disturbance_tilt(np.array([x[8]]), d / QP.mass)[0]
    np.testing.assert_allclose(u_v[1:3], 0.0, atol=1e-12)  # holds the force's tilt


def test_hover_brake_is_finite_and_brakes():
    qp = QP
    x = np.zeros(12)
    x[3:6] = [2.0, -1.0, 1.5]  # moving, descending
    u = hover_brake(x, qp)
    assert np.all(np.isfinite(u)) and np.all(u >= qp.u_min()) and np.all(u <= qp.u_max())
    assert u[0] > qp.hover_thrust  # more thrust to stop the descent
    x[3:6] = np.nan
    assert np.all(np.isfinite(hover_brake(x, qp)))
