"""Cooperative force QP (eq. 42-59) on the paper's first step with the real ASLB agents."""

from __future__ import annotations

import numpy as np
import pytest

from aslb_coop.walking.config import WalkConfig
from aslb_coop.walking.force_dynamics import dynamics_residual
from aslb_coop.walking.force_qp import friction_rows
from aslb_coop.walking.step import plan_step
from aslb_coop.walking.walk import initial_state


@pytest.fixture(scope="module")
def step1():
    from aslb_coop.robots.aslb.agents import AslbAgents

    cfg = WalkConfig()
    agents = AslbAgents.build()
    cons = agents.graph.consensus_matrix(6).toarray()
    sp = plan_step(cfg, agents, initial_state(cfg), np.asarray(cfg.u_ref), cons)
    return cfg, sp


def test_force_qp_solved_and_dynamics_hold(step1):
    cfg, sp = step1
    fs, p = sp.force, sp.problem
    assert fs.qp.ok
    # all 24 rows per interval (root rows in the QP, joint rows through the recovered torques)
    res = dynamics_residual(p, fs.x, fs.F, fs.W, fs.tau)
    assert res.max() <= 1e-6
    # Euler form written out once more for the body, eq. (45) with W_m = body-on-leg wrench
    for k in range(p.N):
        d = p.dyn[k][0]
        lhs = d.M @ (fs.x[k + 1, :6] - fs.x[k, :6]) / cfg.dt + d.C @ fs.x[k, :6] + d.G
        np.testing.assert_allclose(lhs, -(fs.W[k, 0] + fs.W[k, 1]), atol=1e-5)


def test_laplacian_coupling_and_contact(step1):
    cfg, sp = step1
    fs, p = sp.force, sp.problem
    # state consensus (26): legs' duplicated root = body velocity
    np.testing.assert_allclose(fs.x[:, 6:12], fs.x[:, 0:6], atol=1e-7)
    np.testing.assert_allclose(fs.x[:, 15:21], fs.x[:, 0:6], atol=1e-7)
    # wrench consensus: node 1 = node 3 (right), node 2 = node 4 (left)
    np.testing.assert_allclose(fs.W[:, 0], fs.W[:, 2], atol=1e-7)
    np.testing.assert_allclose(fs.W[:, 1], fs.W[:, 3], atol=1e-7)
    # no-slip (53) of the contact leg (agent 2 on step 1)
    assert p.contact == 2
    for k in range(p.N):
        v = p.dyn[k][1].J_contact @ fs.x[k, 6:15]
        assert np.abs(v).max() <= 1e-7
    np.testing.assert_allclose(fs.x[0, :6], np.zeros(6), atol=1e-9)  # u_B(0) = 0


def test_friction_pyramid(step1):
    cfg, sp = step1
    fs = sp.force
    viol = fs.F @ friction_rows(cfg.mu).T
    assert viol.max() <= 1e-8
    assert np.all(fs.F[:, 1] > 0)  # the ground pushes up
    c = 0.707 * cfg.mu
    assert np.all(np.abs(fs.F[:, 0]) <= c * fs.F[:, 1] + 1e-8)
    assert np.all(np.abs(fs.F[:, 2]) <= c * fs.F[:, 1] + 1e-8)


def test_weight_is_carried(step1):
    """Vertical impulse of the contact force ~ total weight x duration (body barely moves)."""
    from aslb_coop.robots.aslb.params import PARAMS

    cfg, sp = step1
    fs = sp.force
    u = fs.x[:, 0:3]
    dv_y = u[-1, 1] - u[0, 1]
    mg = PARAMS.total_mass * 9.81
    impulse = fs.F[:, 1].sum() * cfg.dt
    # linear momentum balance in y within the leg-momentum changes (loose: legs move)
    assert abs(impulse - mg * sp.problem.N * cfg.dt - PARAMS.total_mass * dv_y) < 0.35 * mg * \
        sp.problem.N * cfg.dt


def test_touchdown_row(step1):
    """Swing foot reaches the ground z = 0 at k = N+1 (Euler integration with R fixed)."""
    cfg, sp = step1
    fs, p = sp.force, sp.problem
    assert p.touchdown is not None
    row, pz, rs0 = p.touchdown
    sa = 5 - p.contact - 1
    z = pz + row @ rs0
    for k in range(p.N):
        z += cfg.dt * row @ fs.x[k, 0:3]
        z += cfg.dt * row @ (p.dyn[k][sa].J_contact[:, 6:9] @ fs.x[k, 6 + 9 * (sa - 1) + 6:
                                                                  6 + 9 * (sa - 1) + 9])
    assert abs(z) <= 1e-7


def test_solution_satisfies_lumped_robot_dynamics(step1):
    """Summed through the Laplacian coupling, the three agents are the whole robot: the QP's
    velocities, torques and contact force satisfy the Euler form of eq. (21) of the lumped
    closed-loop model (Pinocchio tree projected on the active joints, closed_loop.py)."""
    import pinocchio as pin

    from aslb_coop.robots.aslb.closed_loop import lumped_dynamics
    from aslb_coop.walking.walk import initial_state

    cfg, sp = step1
    fs, p = sp.force, sp.problem
    st = initial_state(cfg)
    rot = pin.Quaternion(st.base_quat[3], *st.base_quat[:3]).toRotationMatrix()

    def lumped_v(x):
        return np.r_[x[0:6], x[12:15], x[21:24]]

    for k in range(p.N):
        qa = np.r_[st.base_q, sp.theta_nom[2][k], sp.theta_nom[3][k]]
        dyn = lumped_dynamics(qa, lumped_v(p.x_nom[k]))
        v0, v1 = lumped_v(fs.x[k]), lumped_v(fs.x[k + 1])
        lhs = dyn.M @ (v1 - v0) + cfg.dt * (dyn.C @ v0 + dyn.G)
        rhs = cfg.dt * (dyn.S @ fs.tau[k] + dyn.J_feet["right"].T @ (rot @ fs.F[k]))
        assert np.abs(lhs - rhs).max() <= 1e-7


def test_failed_active_set_solve_falls_back_to_proxsuite(step1, monkeypatch):
    """A DAQP failure (e.g. dependent equality rows) is solved again by ProxSuite: the same
    plan to the tolerances, ProxSuite's status."""
    from aslb_coop.walking import force_qp

    cfg, sp = step1
    original = force_qp.solve_walking_qp

    def failing_daqp(problem, **kw):
        res = original(problem, **kw)
        if kw.get("backend") == "daqp":
            res.status = "DAQP_CYCLING"
        return res

    monkeypatch.setattr(force_qp, "solve_walking_qp", failing_daqp)
    fs = force_qp.solve_force(sp.problem)
    assert fs.qp.status == "PROXQP_SOLVED" and not fs.binding
    np.testing.assert_allclose(fs.x, sp.force.x, rtol=0, atol=1e-7)
    np.testing.assert_allclose(fs.F, sp.force.F, rtol=0, atol=1e-6)
