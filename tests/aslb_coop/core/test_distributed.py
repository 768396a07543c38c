"""Distributed divide-and-conquer solve vs Pinocchio ABA (accelerations), RNEA (interface
wrenches) and the coupled KKT solve (every agent's acceleration, same conventions)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from aslb_coop.bench.chain import chain_split
from aslb_coop.core.certificate import certify, finite_limits, interface_wrenches
from aslb_coop.core.coupled import CoupledSolver
from aslb_coop.core.distributed import (
    DistributedSolver,
    distributed_forward_dynamics,
    local_gravity,
)
from aslb_coop.core.split import split_model
from aslb_coop.errors import InputError
from aslb_coop.robots.loading import load_model

DATA = Path(__file__).parents[2] / "data"
TOL = 1e-10
NESTED = ["left_hip_roll", "right_hip_roll", "torso_yaw", "shoulder", "left_knee", "elbow"]


@pytest.mark.parametrize("robot", ["bolt", "solo12", "talos", "g1", "panda"])
def test_certificate_robots_to_1e10(robot):
    cert = certify(robot, samples=4, seed=3, method="distributed", tol=TOL)
    assert cert.method == "distributed"
    assert cert.passed, (cert.max_accel_error, cert.max_wrench_error)
    assert cert.max_consensus_residual < TOL


def _compare(model, split, rng, trials=4):
    """Distributed vs ABA, RNEA wrenches and the KKT agent accelerations at random states."""
    solver = DistributedSolver(split)
    kkt = CoupledSolver(split, "kkt_dense")
    data = model.createData()
    lo, hi = finite_limits(model)
    for trial in range(trials):
        q = pin.randomConfiguration(model, lo, hi)
        v, tau = rng.normal(size=model.nv), 5.0 * rng.normal(size=model.nv)
        fext = None
        if trial == 3:  # external forces on every other joint (LOCAL frames)
            fext = [pin.Force(rng.normal(size=6)) if j % 2 else pin.Force.Zero()
                    for j in range(model.njoints)]
        a_ref = (pin.aba(model, data, q, v, tau) if fext is None else
                 pin.aba(model, data, q, v, tau, fext))
        res = solver.solve(q, v, tau, fext)
        tol = TOL * max(1.0, float(np.max(np.abs(a_ref))) / 100.0)  # long chains: 1e3 rad/s^2
        np.testing.assert_allclose(res.a, a_ref, atol=tol, rtol=0)
        w_ref = interface_wrenches(model, q, v, a_ref, fext)
        for c, w in zip(split.cuts, res.wrenches, strict=True):
            np.testing.assert_allclose(w, w_ref[c.lumped_joint], atol=tol, rtol=0)
        ref = kkt.solve(q, v, tau, fext)
        for x, y in zip(ref.agent_accels, res.agent_accels, strict=True):
            np.testing.assert_allclose(y, x, atol=10 * tol, rtol=0)
        assert res.consensus_residual < tol
    return solver


def test_nested_agents_condense_onto_their_roots(rng):
    """Agents with both a parent and children (Schur complement on their joint block)."""
    model = load_model(DATA / "humanoid_small.urdf")
    solver = _compare(model, split_model(model, NESTED), rng)
    assert "generic" in [a.role for a in solver.agents]


def test_serial_chain_of_agents(rng):
    """A 24-link chain in 4 agents: roots below joints of other agents (kinematics sent down)."""
    split = chain_split(24, 4)
    solver = _compare(split.model, split, rng)
    assert [a.role for a in solver.agents] == ["generic", "generic", "generic", "leaf"]
    assert solver.needs_fk


def test_fixed_base_root_with_joints_and_prismatic_cut(rng):
    """panda cut inside the arm (root agent with joints) and at a prismatic finger (the
    regulariser needs a mass there)."""
    model = load_model("panda")
    solver = _compare(model, split_model(model, ["panda_joint4", "panda_finger_joint1"]), rng)
    assert solver.agents[0].role == "generic"
    assert any(a.ie_mass > 0 for a in solver.agents)


def test_floating_bodies_with_external_forces(rng):
    """bolt: the free-body root and its leaves, with forces on the base and the legs."""
    model = load_model("bolt")
    _compare(model, split_model(model), rng)


def test_each_agent_satisfies_eq28(rng):
    """M_i a_i + h_i = tau_i + J_A^T W (child side) - J_A^T W (parent side), agent by agent."""
    model = load_model("bolt")
    split = split_model(model)
    q = pin.randomConfiguration(model, *finite_limits(model))
    v, tau = rng.normal(size=model.nv), rng.normal(size=model.nv)
    res = distributed_forward_dynamics(split, q, v, tau)
    taus = split.scatter_tangent(tau)
    for k, (a, (qi, vi)) in enumerate(zip(split.agents, split.lumped_to_agents(q, v),
                                          strict=True)):
        rhs = taus[k].copy()
        for c, w in zip(split.cuts, res.wrenches, strict=True):
            if c.child_agent == k:
                rhs += a.node_jacobian(qi, c.child_node).T @ w
            if c.parent_agent == k:
                rhs -= a.node_jacobian(qi, c.parent_node).T @ w
        lhs = a.mass_matrix(qi) @ res.agent_accels[k] + a.bias(qi, vi)
        np.testing.assert_allclose(lhs, rhs, atol=1e-9)


def test_local_gravity_matches_rotation():
    quat = pin.Quaternion(pin.SE3.Random().rotation)
    g = np.array([0.3, -0.2, -9.81])
    ref = quat.toRotationMatrix().T @ g
    np.testing.assert_allclose(local_gravity(quat.coeffs(), g)[:3], ref, atol=1e-14)


def test_bad_sizes_are_input_errors():
    model = load_model("bolt")
    solver = DistributedSolver(split_model(model))
    with pytest.raises(InputError, match="sizes"):
        solver.solve(np.zeros(3), np.zeros(model.nv), np.zeros(model.nv))


def test_aslb_reduced_agents(rng):
    """The 5R-reduced ASLB agents: closed-loop reference (certificate) and the coupled QP."""
    from aslb_coop.robots.aslb.agents import AslbAgents
    from aslb_coop.robots.aslb.certificate import certify_aslb
    from aslb_coop.robots.aslb.kinematics import inverse_kinematics
    from aslb_coop.robots.aslb.params import INITIAL_FEET, LEGS
    from aslb_coop.robots.aslb.reduced import aslb_coupled_forward_dynamics

    cert = certify_aslb(samples=4, seed=2, tol=TOL, method="distributed")
    assert cert.passed and cert.method == "distributed", (cert.max_accel_error,
                                                          cert.max_wrench_error)
    agents = AslbAgents.build()
    q = np.concatenate([pin.SE3ToXYZQUAT(pin.SE3.Random())]
                       + [inverse_kinematics(INITIAL_FEET[leg] + 0.02, leg) for leg in LEGS])
    v, tau = rng.normal(size=12), rng.normal(size=6)
    forces = {leg: rng.normal(scale=10.0, size=3) for leg in LEGS}
    ref = aslb_coupled_forward_dynamics(agents, q, v, tau, forces, method="kkt_dense")
    res = aslb_coupled_forward_dynamics(agents, q, v, tau, forces, method="distributed")
    np.testing.assert_allclose(res.a, ref.a, atol=1e-9)
    for leg in LEGS:
        np.testing.assert_allclose(res.wrenches[leg], ref.wrenches[leg], atol=1e-9)
    assert res.consensus_residual <= 1e-9  # recomputed by Pinocchio on the solution


def test_consensus_residual_is_a_real_check(rng):
    """The residual recomputes each parent node's acceleration with Pinocchio from the solved
    accelerations: exact solutions pass, a child root acceleration off by 1e-3 is caught."""
    from aslb_coop.core.condense import CondensedSolver, node_accelerations
    from aslb_coop.robots.aslb.agents import AslbAgents
    from aslb_coop.robots.aslb.kinematics import inverse_kinematics
    from aslb_coop.robots.aslb.params import INITIAL_FEET, LEGS
    from aslb_coop.robots.aslb.reduced import ReducedSplit

    split = ReducedSplit(AslbAgents.build())
    q = np.concatenate([pin.SE3ToXYZQUAT(pin.SE3.Random())]
                       + [inverse_kinematics(INITIAL_FEET[leg] + 0.01, leg) for leg in LEGS])
    v = rng.normal(size=12)
    res = CondensedSolver(split).solve(q, v, np.r_[np.zeros(6), rng.normal(size=6)])
    assert res.consensus_residual <= 1e-9
    states = split.lumped_to_agents(q, v)
    bad = [a.copy() for a in res.agent_accels]
    bad[2][3] += 1e-3
    worst = max(float(np.abs(n - c).max()) for n, c in node_accelerations(split, states, bad))
    assert abs(worst - 1e-3) < 1e-9


def test_cli_check_distributed(aslb_cli):
    import json

    res = aslb_cli("check", "bolt", "--method", "distributed", "--samples", "3", "--json")
    assert res.returncode == 0, res.stderr
    cert = json.loads(res.stdout)
    assert cert["passed"] and cert["method"] == "distributed"
    assert cert["max_accel_error"] < TOL and cert["max_wrench_error"] < TOL


@pytest.mark.parametrize("robot", ["bolt", "talos"])
def test_condensed_solver_on_a_pinocchio_split_equals_aba(robot, rng):
    """The protocol-only path (mass_matrix, bias, frame Jacobians; what the ASLB's reduced
    agents use) on an ordinary split: same accelerations as ABA, same wrenches as RNEA."""
    from aslb_coop.core.condense import CondensedSolver

    model = load_model(robot)
    split = split_model(model)
    solver, data = CondensedSolver(split), model.createData()
    lo, hi = finite_limits(model)
    pin.seed(3)
    for _ in range(3):
        q = pin.randomConfiguration(model, lo, hi)
        v, tau = rng.normal(size=model.nv), rng.normal(size=model.nv)
        a_ref = pin.aba(model, data, q, v, tau)
        res = solver.solve(q, v, tau)
        np.testing.assert_allclose(res.a, a_ref, atol=TOL)
        w_ref = interface_wrenches(model, q, v, a_ref)
        for c, w in zip(split.cuts, res.wrenches, strict=True):
            np.testing.assert_allclose(w, w_ref[c.lumped_joint], atol=TOL)
