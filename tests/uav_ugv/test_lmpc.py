"""Implicit LMPC (68)-(70): prediction matrices vs explicit rollouts, DARE residual, bounds,
approach constraint."""

from __future__ import annotations

import numpy as np

from uav_ugv.control.lmpc import (
    Lmpc,
    LmpcConfig,
    discretise,
    hover_dare,
    paper_prediction,
    prediction,
)
from uav_ugv.vehicles import models
from uav_ugv.vehicles.params import QuadParams

QP = QuadParams.from_urdf()


def _lin(rng):
    x = rng.normal(scale=0.3, size=12)
    u = np.array([9.0, 0.05, -0.02, 0.01])
    return x, u, *discretise(QP, x, u, 0.02)


def test_paper_matrices_match_rollout(rng):
    _, _, a, b, _ = _lin(rng)
    m = 14
    f, h, am, bbar = paper_prediction(a, b, m)
    dx0 = rng.normal(size=12)
    du = rng.normal(size=(m, 4))
    xs = [dx0]
    for k in range(m):
        xs.append(a @ xs[-1] + b @ du[k])
    # (69): [dx_k .. dx_{k+M-1}] = F dx_k + H dU ; (70): dx_{k+M} = A^M dx_k + B_bar dU
    np.testing.assert_allclose(f @ dx0 + h @ du.ravel(), np.concatenate(xs[:m]), atol=1e-10)
    np.testing.assert_allclose(am @ dx0 + bbar @ du.ravel(), xs[m], atol=1e-10)


def test_condensed_prediction_with_drift_and_blocking(rng):
    for mu in (1, 3):
        _, _, a, b, c = _lin(rng)
        m = 14
        g, hb = prediction(a, b, c, m, mu)
        du = rng.normal(size=(mu, 4))
        x = np.zeros(12)
        out = []
        for k in range(m):
            x = a @ x + b @ du[min(k, mu - 1)] + c
            out.append(x)
        np.testing.assert_allclose(g + hb @ du.ravel(), np.concatenate(out), atol=1e-10)


def test_linear_prediction_matches_euler_of_nonlinear_model(rng):
    x, u, a, b, c = _lin(rng)
    dt = 0.02
    # one step: A dx + B du + c with dx = 0 equals x + dt f(x, u) - x exactly
    np.testing.assert_allclose(c, dt * models.quad_dynamics(x, u, QP), atol=1e-12)


def test_riccati_residual():
    cfg = LmpcConfig()
    p, a, b = hover_dare(QP, cfg)
    q, r = cfg.q * np.eye(12), cfg.r * np.eye(4)
    k = np.linalg.solve(r + b.T @ p @ b, b.T @ p @ a)
    res = a.T @ p @ a - p - a.T @ p @ b @ k + q
    assert np.abs(res).max() < 1e-8 * max(1.0, np.abs(p).max())
    assert np.all(np.linalg.eigvalsh(0.5 * (p + p.T)) > 0)
    assert np.all(np.abs(np.linalg.eigvals(a - b @ k)) < 1)  # stabilising


def test_bounds_and_approach_constraint():
    lm = Lmpc(QP)
    m = lm.cfg.horizon
    x = np.zeros(12)
    x[2] = -0.12  # 2 cm above the platform surface (z_dock = -0.1)
    x[5] = 0.8  # descending fast
    ref = np.zeros((m, 12))
    ref[:, 2] = 0.5  # a reference BELOW the platform
    dock = np.zeros((m, 3))
    dock[:, 2] = -0.1
    sol = lm.solve(x, np.array([QP.hover_thrust, 0, 0, 0]), ref, dock)
    assert sol.ok
    assert np.all(sol.u >= QP.u_min() - 1e-9) and np.all(sol.u <= QP.u_max() + 1e-9)
    assert sol.u[0] <= 12.0 + 1e-9
    z, vz = sol.x_pred[:, 2], sol.x_pred[:, 5]
    ap = lm.cfg.approach
    # the funnel cannot be met (too fast, too low): the slack takes it and it brakes at 12 N
    assert sol.slack > 0
    assert sol.u[0] == QP.f_max
    free = lm.solve(x, np.array([QP.hover_thrust, 0, 0, 0]), ref, None)
    assert free.x_pred[-1, 2] > z[-1]  # without the constraint it goes lower
    assert np.all(vz[1:] <= free.x_pred[1:, 5] + 1e-9)
    assert ap.v_td > 0


def test_tracking_drives_error_down():
    lm = Lmpc(QP)
    m = lm.cfg.horizon
    x = np.zeros(12)
    x[:3] = [0.3, -0.2, -1.0]
    u = np.array([QP.hover_thrust, 0, 0, 0])
    ref = np.zeros((m, 12))
    ref[:, 2] = -1.0
    for _ in range(400):
        sol = lm.solve(x, u, ref)
        u = sol.u
        assert np.all(np.isfinite(u))
        x = models.rk4(models.quad_dynamics, x, u, lm.cfg.dt, QP)
    np.testing.assert_allclose(x[:3], [0, 0, -1.0], atol=5e-3)


def _offset_under_unknown_force(moves: int, force: np.ndarray, steps: int = 100) -> float:
    """|x| [m] after ``steps`` closed-loop samples of hover at the origin with an external force
    the LMPC does not know (plant: RK4 of eq. (60))."""
    mpc = Lmpc(QP, LmpcConfig(control_horizon=moves))
    x, u = np.zeros(12), np.array([QP.hover_thrust, 0.0, 0.0, 0.0])
    x[2] = -1.0
    ref = np.zeros((mpc.cfg.horizon, 12))
    ref[:, 2] = -1.0
    for _ in range(steps):
        sol = mpc.solve(x, u, ref, None, cone=False)
        assert sol.ok
        u = sol.u
        x = models.rk4(models.quad_dynamics, x, u, mpc.cfg.dt, QP, force)
    return float(np.linalg.norm(x[:2]))


def test_more_moves_make_a_stiffer_horizontal_loop():
    """Why the governor flies a Mu = 3 LMPC over the pad: against a force it does not know
    (the force estimate's lag in gusts), more moves hold the position with a smaller offset
    than the paper's single held move."""
    f = np.array([0.5, 0.0, 0.0])  # [N]
    one, three = _offset_under_unknown_force(1, f), _offset_under_unknown_force(3, f)
    assert three < 0.75 * one
