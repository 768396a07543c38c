"""The governor feeds the disturbance estimate to both MPCs as a known force."""

from __future__ import annotations

import numpy as np
import pytest

from uav_ugv import lmpc, models, rti
from uav_ugv.governor import Governor
from uav_ugv.landing import LandingAux
from uav_ugv.nmpc_problem import tilt_limit
from uav_ugv.params import QuadParams, RoverParams

QP, RP = QuadParams.from_urdf(), RoverParams.from_urdf()
D_HAT = np.array([2.0, -1.5, 1.0])  # [N] sideways and pushing down: lowers the tilt bound


@pytest.fixture()
def calls(monkeypatch):
    """Every NMPC solve (its known force at the call, its solution) and LMPC solve (f_ext)."""
    out = {"nmpc": [], "lmpc": []}
    n_solve, l_solve = rti.RtiNmpc.solve, lmpc.Lmpc.solve

    def nmpc_spy(self, x_c, x_ref, d=None):
        sol = n_solve(self, x_c, x_ref, d)
        out["nmpc"].append((self.d.copy(), np.array(x_c), sol))
        return sol

    def lmpc_spy(self, *args, f_ext=None, **kw):
        out["lmpc"].append(None if f_ext is None else np.array(f_ext))
        return l_solve(self, *args, f_ext=f_ext, **kw)

    monkeypatch.setattr(rti.RtiNmpc, "solve", nmpc_spy)
    monkeypatch.setattr(lmpc.Lmpc, "solve", lmpc_spy)
    return out


def test_far_phase_gives_the_estimate_to_the_nmpc_and_the_lmpc(calls):
    gov = Governor(QP, RP)
    x_q = np.zeros(12)
    x_q[:3] = [-6.0, 3.0, -1.5]
    u, info = gov.step(0.0, x_q, np.array([QP.hover_thrust, 0, 0, 0]),
                       np.array([0.0, 0.0, 0.3, 0.5, 0.05]), LandingAux(d_hat=D_HAT))
    assert info.mode == 0 and info.fallback == "" and np.all(np.isfinite(u))
    (d_n, x_c, sol), = calls["nmpc"]
    assert sol.ok
    np.testing.assert_array_equal(d_n, D_HAT)
    np.testing.assert_array_equal(calls["lmpc"][0], D_HAT)
    # the plan is the Euler rollout of its inputs under the force (numpy model of eq. (60))
    roll = [x_c]
    for k in range(gov.cfg.nmpc.horizon):
        roll.append(roll[-1] + gov.cfg.nmpc.dt * models.quad_dynamics(
            roll[-1], sol.u_plan[k], QP, D_HAT))
    np.testing.assert_allclose(np.array(roll), sol.x_plan, atol=1e-9)
    # thrust within 0..12 N; tilt within what the thrust left by the force allows
    lim = tilt_limit(QP, D_HAT)
    assert lim == pytest.approx(np.arccos((QP.hover_thrust + D_HAT[2]) / QP.f_max))
    assert lim < QP.tilt_max
    assert np.all(sol.u_plan[:, 0] >= 0) and np.all(sol.u_plan[:, 0] <= QP.f_max + 1e-9)
    assert np.max(np.abs(sol.x_plan[1:, 6:8])) <= lim + 1e-3


def test_near_phase_gives_the_estimate_to_the_lmpc(calls):
    gov = Governor(QP, RP)
    x_q = np.zeros(12)
    x_q[:3] = [0.2, -0.1, -RP.dock_height - 0.5]
    _, info = gov.step(0.0, x_q, np.array([QP.hover_thrust, 0, 0, 0]),
                       np.array([0.0, 0.0, 0.0, 0.5, 0.0]), LandingAux(d_hat=D_HAT))
    assert info.mode == 1 and not calls["nmpc"]
    np.testing.assert_array_equal(calls["lmpc"][0], D_HAT)


def test_hover_brake_holds_a_known_force():
    """At rest, levelled at the tilt that holds d, the command's thrust vector is m g u3 + d
    (eq. (60) in equilibrium) and no torque; without d it levels the attitude."""
    from uav_ugv.governor import disturbance_tilt, hover_brake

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
