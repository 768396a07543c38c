"""The paper's three ASLB agents (Sec. 4.3-4.5) against the lumped closed-loop model."""

from __future__ import annotations

import json

import numpy as np
import pinocchio as pin
import pytest
import scipy.linalg as sla

from aslb_coop.errors import InputError
from aslb_coop.robots.aslb import closed_loop as cl
from aslb_coop.robots.aslb import kinematics as kin
from aslb_coop.robots.aslb.agents import AslbAgents
from aslb_coop.robots.aslb.certificate import certify_aslb, reference_wrenches
from aslb_coop.robots.aslb.export import write_aslb_split
from aslb_coop.robots.aslb.params import INITIAL_FEET, LEGS, PARAMS
from aslb_coop.robots.aslb.reduced import aslb_coupled_forward_dynamics

A23 = np.array([[0, 0, 1, 0], [0, 0, 0, 1], [1, 0, 0, 0], [0, 1, 0, 0]], dtype=float)


@pytest.fixture(scope="module")
def agents() -> AslbAgents:
    return AslbAgents.build()


def _state(rng):
    q = [pin.SE3ToXYZQUAT(pin.SE3.Random())]
    for leg in LEGS:
        q.append(kin.inverse_kinematics(INITIAL_FEET[leg] + rng.uniform(-0.04, 0.04, 3), leg))
    return np.concatenate(q), rng.standard_normal(12)


def _stack_map() -> np.ndarray:
    """P: lumped active velocity (12) -> stacked agent velocities (6 + 9 + 9)."""
    p = np.zeros((24, 12))
    p[0:6, 0:6] = p[6:12, 0:6] = p[15:21, 0:6] = np.eye(6)
    p[12:15, 6:9] = p[21:24, 9:12] = np.eye(3)
    return p


def test_sizes_and_adjacency_eq23(agents):
    assert agents.sizes == [6, 9, 9]
    assert [a.nq for a in agents.agents] == [7, 10, 10]
    np.testing.assert_array_equal(agents.graph.adjacency(), A23)
    np.testing.assert_array_equal(agents.graph.laplacian("paper"), np.eye(4) - A23)
    assert [a.nodes for a in agents.graph.agents] == [[0, 1], [2], [3]]


def test_agents_sum_to_lumped_dynamics(agents, rng):
    p = _stack_map()
    for _ in range(3):
        qa, va = _state(rng)
        dyn = cl.lumped_dynamics(qa, va)
        parts = [agents.agent_dynamics(k + 1, *s) for k, s in enumerate(agents.split_state(qa, va))]
        m = sla.block_diag(*[d.M for d in parts])
        c = sla.block_diag(*[d.C for d in parts])
        g = np.concatenate([d.G for d in parts])
        np.testing.assert_allclose(p.T @ m @ p, dyn.M, atol=1e-12)
        np.testing.assert_allclose(p.T @ c @ p, dyn.C, atol=1e-12)
        np.testing.assert_allclose(p.T @ g, dyn.G, atol=1e-12)
        for d in parts:
            assert np.min(np.linalg.eigvalsh(d.M)) > 0  # every M_i invertible (eq. 28)
        assert parts[0].S is None and parts[0].J_contact is None
        assert parts[1].S.shape == (9, 3) and parts[1].J_contact.shape == (3, 9)


@pytest.mark.parametrize("method", ["proxqp_sparse", "proxqp_dense", "kkt_sparse", "kkt_dense"])
def test_coupled_agents_reproduce_lumped_accelerations(agents, rng, method):
    for _ in range(4):
        qa, va = _state(rng)
        tau = rng.uniform(-2, 2, 6)
        f_b = {leg: rng.uniform(-20, 20, 3) for leg in LEGS}
        rot = pin.XYZQUATToSE3(qa[:7]).rotation
        f_w = {leg: rot @ f for leg, f in f_b.items()}
        res = aslb_coupled_forward_dynamics(agents, qa, va, tau, f_b, method=method)
        a_lumped = cl.lumped_forward_dynamics(qa, va, tau, f_w)
        assert np.max(np.abs(res.a - a_lumped)) <= 1e-8
        ddq = cl.constraint_forward_dynamics(qa, va, tau, f_w)
        dyn = cl.lumped_dynamics(qa, va)
        assert np.max(np.abs(dyn.T @ res.a + dyn.Tdot @ va - ddq)) <= 1e-8
        # duplicated roots move like the base (acceleration consensus, eq. 26)
        for k in (1, 2):
            np.testing.assert_allclose(res.agent_accels[k][:6], res.agent_accels[0], atol=1e-9)
        # interface wrenches: independent Newton-Euler balance of each leg (lumped RNEA)
        w_ref = reference_wrenches(qa, va, ddq, f_b)
        for leg in LEGS:
            np.testing.assert_allclose(res.wrenches[leg], w_ref[leg], atol=1e-8)


def test_contact_terms_match_kinematics(agents, rng):
    qa, va = _state(rng)
    dyn = cl.lumped_dynamics(qa, va)
    rot = pin.XYZQUATToSE3(qa[:7]).rotation
    for k, leg in ((2, "right"), (3, "left")):
        qi, vi = agents.split_state(qa, va)[k - 1]
        d = agents.agent_dynamics(k, qi, vi)
        np.testing.assert_allclose(d.r_foot, kin.foot_position(qi[7:], leg), atol=1e-12)
        np.testing.assert_allclose(d.J_contact[:, 6:], kin.foot_jacobian(qi[7:], leg),
                                   atol=1e-12)
        # world foot velocity of the lumped model, expressed in F_B
        np.testing.assert_allclose(d.J_contact @ vi, rot.T @ dyn.J_feet[leg] @ va, atol=1e-12)
        np.testing.assert_allclose(d.J_interface, np.eye(6, 9))


def test_hip_housings_move_from_body_to_legs(agents):
    lumped_base = cl.tree_model().inertias[1]
    total = agents.agents[0].model.inertias[1] + agents.agents[1].model.inertias[1] \
        + agents.agents[2].model.inertias[1]
    np.testing.assert_allclose(total.matrix(), lumped_base.matrix(), atol=1e-14)
    assert agents.agents[0].model.inertias[1].mass == pytest.approx(PARAMS.body.mass)


def test_certificate_and_cli(aslb_cli):
    cert = certify_aslb(samples=5, seed=3)
    assert cert.passed and cert.max_accel_error <= 1e-8 and cert.max_wrench_error <= 1e-8
    res = aslb_cli("check", "aslb", "--json", "--samples", "3")
    assert res.returncode == 0, res.stderr
    out = json.loads(res.stdout)
    assert [a["nv"] for a in out["agents"]] == [6, 9, 9]
    assert out["max_accel_error"] <= 1e-8


def test_written_agents_round_trip(agents, tmp_path, rng):
    out = write_aslb_split(tmp_path / "split")
    graph = json.loads((out / "graph.json").read_text())
    np.testing.assert_array_equal(np.array(graph["adjacency"]), A23)
    assert [a["nv"] for a in graph["agents"]] == [6, 9, 9]
    for ag in agents.agents:
        m = pin.buildModelFromUrdf(str(out / f"{ag.name}.urdf"), pin.JointModelFreeFlyer())
        q = pin.randomConfiguration(ag.model, -np.ones(ag.model.nq), np.ones(ag.model.nq))
        q[3:7] /= np.linalg.norm(q[3:7])
        v = rng.standard_normal(ag.model.nv)
        q2, v2 = pin.neutral(m), np.zeros(m.nv)
        q2[:7], v2[:6] = q[:7], v[:6]
        for j in range(2, ag.model.njoints):
            jm, jl = m.joints[m.getJointId(ag.model.names[j])], ag.model.joints[j]
            q2[jm.idx_q], v2[jm.idx_v] = q[jl.idx_q], v[jl.idx_v]
        assert m.nv == ag.model.nv
        h1 = pin.rnea(ag.model, ag.model.createData(), q, v, np.zeros(ag.model.nv))
        h2 = pin.rnea(m, m.createData(), q2, v2, np.zeros(m.nv))
        m1 = pin.crba(ag.model, ag.model.createData(), q)
        m2 = pin.crba(m, m.createData(), q2)
        perm = [0, 1, 2, 3, 4, 5] + [m.joints[m.getJointId(ag.model.names[j])].idx_v
                                     for j in range(2, ag.model.njoints)]
        np.testing.assert_allclose(np.triu(m2[np.ix_(perm, perm)]), np.triu(m1), atol=1e-10)
        np.testing.assert_allclose(h2[perm], h1, atol=1e-10)


def test_bad_agent_inputs(agents):
    with pytest.raises(InputError):
        agents.agent_dynamics(4, np.zeros(7), np.zeros(6))
    with pytest.raises(InputError):
        agents.agent_dynamics(2, np.zeros(7), np.zeros(6))
    qa, va = np.r_[0, 0, 0, 0, 0, 0, 1.0, np.zeros(6)], np.zeros(12)
    with pytest.raises(InputError):
        aslb_coupled_forward_dynamics(agents, qa, va, np.zeros(5))
