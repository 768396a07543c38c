"""The governor feeds the disturbance estimate to both MPCs as a known force."""

from __future__ import annotations

import numpy as np
import pytest

from uav_ugv.control import lmpc, rti
from uav_ugv.control.governor import Governor
from uav_ugv.control.nmpc_problem import tilt_limit
from uav_ugv.landing.final_approach import LandingAux
from uav_ugv.vehicles import models
from uav_ugv.vehicles.params import QuadParams, RoverParams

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


def test_the_fine_lmpc_flies_only_over_the_pad():
    """Feet within ``fine_height`` and offset within ``fine_radius``: the Mu = 3 LMPC; higher
    or farther (and in the far phase): the paper's Mu = 1; once in, it leaves at twice that."""
    gov = Governor(QP, RP)
    assert gov.lmpc_fine.cfg.control_horizon == 3 and gov.lmpc.cfg.control_horizon == 1
    u0, x_r = np.array([QP.hover_thrust, 0, 0, 0]), np.zeros(5)

    def moves(t, dx, h):
        x_q = np.zeros(12)
        x_q[:3] = [dx, 0.0, -RP.dock_height - h]
        return gov.step(t, x_q, u0, x_r)[1].lmpc_moves

    assert moves(0.0, 0.05, 0.6) == 1  # near phase, but high
    assert moves(0.02, 0.05, 0.2) == 3  # over the pad
    assert moves(0.04, 0.25, 0.2) == 3  # drifted, within 2 fine_radius: stays
    assert moves(0.06, 0.35, 0.2) == 1  # beyond: back to Mu = 1
    assert moves(0.08, 4.0, 1.0) == 1  # far phase


def test_far_phase_without_any_plan_holds_its_altitude(monkeypatch):
    """Every NMPC trigger failing with the rover 18 m away (seed 2 run 39's geometry): the
    LMPC tracks a reference at most ``carrot_radius`` ahead, so it flies toward the rover
    within its tilt bound and never sinks below the approach height; tracking the rover
    itself asked the linear model for 0.95 rad at full thrust and hit the ground."""
    from uav_ugv.control.nmpc import nonfinite_solution
    from uav_ugv.sim import simulate
    from uav_ugv.world.scenarios import custom

    def failing(self, x_c, x_ref, d=None):
        sol = nonfinite_solution(x_c, self.u_hover, self.cfg.horizon, 0.0, 0.0)
        sol.status = "qp injected"
        return sol

    monkeypatch.setattr(rti.RtiNmpc, "solve", failing)
    res = simulate(custom((-2.46, 22.05, -3.35), (-4.20, 3.55, -2.19), 0.87, 0.0, 8.0))
    x = res.quad_state
    gap0 = np.hypot(*(x[0, :2] - res.rover_state[0, :2]))
    gap = np.hypot(*(x[-1, :2] - res.rover_state[-1, :2]))
    assert res.solver_failures["nmpc"] >= 20 and not res.crashed
    assert np.max(np.abs(x[:, 6:8])) <= QuadParams.from_urdf().tilt_max + 0.05
    assert np.max(x[:, 2]) <= -RoverParams().dock_height - 0.8  # >= 0.8 m above the pad
    assert gap < gap0 - 3.0  # and it closes in on the rover
