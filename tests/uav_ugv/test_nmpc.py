"""NMPC (64)-(65): transcription residuals, bounds, control horizon, warm start, solvers."""

from __future__ import annotations

import numpy as np
import pytest

from uav_ugv.control.nmpc import Nmpc, NmpcConfig
from uav_ugv.errors import ScenarioError
from uav_ugv.vehicles import models
from uav_ugv.vehicles.params import QuadParams

QP = QuadParams.from_urdf()


def _ref(x0=(5.0, 3.0), z=-1.0, m=10):
    ref = np.zeros((m, 12))
    ref[:, 0], ref[:, 1], ref[:, 2] = x0[0], x0[1], z
    return ref


@pytest.mark.parametrize("solver", ["ipopt", "sqpmethod"])
def test_plan_satisfies_euler_dynamics_and_bounds(solver):
    nm = Nmpc(QP, NmpcConfig(solver=solver))
    x0 = np.zeros(12)
    x0[2] = -1.0
    sol = nm.solve(x0, _ref())
    assert sol.ok, sol.status
    dt = nm.cfg.dt
    for k in range(nm.cfg.horizon):  # X_{k+1} = X_k + dt f(X_k, U_k)
        pred = sol.x_plan[k] + dt * models.quad_dynamics(sol.x_plan[k], sol.u_plan[k], QP)
        np.testing.assert_allclose(sol.x_plan[k + 1], pred, atol=1e-6)
    assert np.all(sol.u_plan >= QP.u_min() - 1e-6) and np.all(sol.u_plan <= QP.u_max() + 1e-6)
    assert np.all(np.abs(sol.x_plan[:, 6:8]) <= QP.tilt_max + 1e-6)
    assert np.all(sol.x_plan[:, 2] <= nm.z_max + 1e-6)
    # control horizon Mu = 3: inputs held after the third move
    np.testing.assert_allclose(sol.u_plan[3:], np.repeat(sol.u_plan[2:3], 7, axis=0))
    # it moves toward the reference ("creeps": the Q term keeps it short of it)
    assert 0 < sol.x_plan[-1, 0] < 5.0 and 0 < sol.x_plan[-1, 1] < 3.0


def test_warm_start_reuses_solution():
    nm = Nmpc(QP, NmpcConfig(solver="ipopt"))
    x0 = np.zeros(12)
    x0[2] = -1.0
    nm.solve(x0, _ref())
    it_cold = nm._solver.stats()["iter_count"]
    sol = nm.solve(x0, _ref())  # same problem, warm-started from the (shifted) previous plan
    assert sol.ok
    assert nm._solver.stats()["iter_count"] <= it_cold


def test_ipopt_and_sqp_agree():
    x0 = np.zeros(12)
    x0[2] = -1.0
    a = Nmpc(QP, NmpcConfig(solver="ipopt")).solve(x0, _ref())
    b = Nmpc(QP, NmpcConfig(solver="sqpmethod")).solve(x0, _ref())
    np.testing.assert_allclose(a.x_plan, b.x_plan, atol=2e-3)


def test_unknown_solver():
    with pytest.raises(ScenarioError):
        Nmpc(QP, NmpcConfig(solver="nope"))


def test_condensed_gauss_newton_matches_ipopt():
    x0 = np.zeros(12)
    x0[2] = -1.0
    a = Nmpc(QP, NmpcConfig(solver="ipopt")).solve(x0, _ref())
    b = Nmpc(QP, NmpcConfig(solver="gn-proxqp", gn_iters=30)).solve(x0, _ref())
    assert b.ok, b.status
    np.testing.assert_allclose(b.x_plan, a.x_plan, atol=1e-5)
    np.testing.assert_allclose(b.u_plan, a.u_plan, atol=1e-5)
    # and its plan is an exact Euler rollout of its inputs (single shooting)
    for k in range(10):
        pred = b.x_plan[k] + 0.1 * models.quad_dynamics(b.x_plan[k], b.u_plan[k], QP)
        np.testing.assert_allclose(b.x_plan[k + 1], pred, atol=1e-9)
