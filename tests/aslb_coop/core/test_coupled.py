"""Coupled QP forward dynamics vs Pinocchio ABA (accelerations) and RNEA (interface wrenches)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
import scipy.sparse as sp

from aslb_coop.core.coupled import METHODS, CoupledSolver, coupled_forward_dynamics
from aslb_coop.core.split import split_model
from aslb_coop.errors import InputError, SolverError
from aslb_coop.robots.loading import load_model
from tests.conftest import DATA  # noqa: E402

NESTED = ["left_hip_roll", "right_hip_roll", "torso_yaw", "shoulder", "left_knee", "elbow"]


def random_state(model, rng):
    lo = np.where(np.isfinite(model.lowerPositionLimit), model.lowerPositionLimit, -1.0)
    hi = np.where(np.isfinite(model.upperPositionLimit), model.upperPositionLimit, 1.0)
    q = pin.randomConfiguration(model, np.maximum(lo, -3.0), np.minimum(hi, 3.0))
    return q, rng.normal(size=model.nv), rng.normal(size=model.nv) * 5.0


def true_wrenches(model, q, v, a, fext=None):
    """Parent-on-child wrench of every joint, in its interface frame (RNEA of the subtree)."""
    d = model.createData()
    if fext is None:
        pin.rnea(model, d, q, v, a)
    else:
        pin.rnea(model, d, q, v, a, fext)
    out = {}
    for j in range(1, model.njoints):
        m_j = model.jointPlacements[j].inverse() * d.liMi[j]  # joint motion: child -> interface
        out[j] = m_j.act(d.f[j]).vector
    return out


CASES = [
    ("biped3", None),
    ("humanoid_small", NESTED),
    ("ur5", None),
]


@pytest.fixture(scope="module", params=CASES, ids=[c[0] for c in CASES])
def case(request):
    name, cuts = request.param
    model = load_model(DATA / f"{name}.urdf" if (DATA / f"{name}.urdf").exists() else name)
    return model, split_model(model, cuts)


@pytest.mark.parametrize("method", METHODS)
def test_matches_aba_and_rnea(case, method, rng):
    model, s = case
    d = model.createData()
    for trial in range(3):
        q, v, tau = random_state(model, rng)
        fext = None
        if trial == 2:  # external forces on some joints (LOCAL frames)
            fext = [pin.Force(rng.normal(size=6)) if j % 2 else pin.Force.Zero()
                    for j in range(model.njoints)]
        a_ref = pin.aba(model, d, q, v, tau) if fext is None else pin.aba(model, d, q, v, tau, fext)
        res = coupled_forward_dynamics(s, q, v, tau, fext, method=method)
        np.testing.assert_allclose(res.a, a_ref, atol=1e-9, rtol=0)
        w_ref = true_wrenches(model, q, v, a_ref, fext)
        for c, w in zip(s.cuts, res.wrenches, strict=True):
            np.testing.assert_allclose(w, w_ref[c.lumped_joint], atol=1e-9, rtol=0)
        assert res.consensus_residual < 1e-9 and res.velocity_residual < 1e-12
        assert res.status.lower().endswith("solved")


def test_each_agent_satisfies_eq28(case, rng):
    """M_i a_i + h_i = tau_i + sum_m J_A,m^T W_A,m with W = +wrench on child, -wrench on parent."""
    model, s = case
    q, v, tau = random_state(model, rng)
    res = coupled_forward_dynamics(s, q, v, tau)
    states = s.lumped_to_agents(q, v)
    taus = s.scatter_tangent(tau)
    for k, (a, (qi, vi)) in enumerate(zip(s.agents, states, strict=True)):
        if a.nv == 0:
            continue
        rhs = taus[k].copy()
        for c, w in zip(s.cuts, res.wrenches, strict=True):
            if c.child_agent == k:
                rhs += a.node_jacobian(qi, c.child_node).T @ w
            if c.parent_agent == k:
                rhs -= a.node_jacobian(qi, c.parent_node).T @ w  # action = minus reaction
        lhs = a.mass_matrix(qi) @ res.agent_accels[k] + a.bias(qi, vi)
        np.testing.assert_allclose(lhs, rhs, atol=1e-8)


def test_constraints_are_laplacian_consensus(case, rng):
    """A = B (node Jacobians), B = graph.consensus_matrix(6): the rows of eq. (26)."""
    model, s = case
    solver = CoupledSolver(s)
    q, v, tau = random_state(model, rng)
    _, _, a_mat, b, states = solver.assemble(q, v, tau)
    nn = s.graph.num_nodes
    jn = np.zeros((6 * nn, solver.n))
    for k, ag in enumerate(s.agents):
        for node in ag.nodes:
            jn[6 * node:6 * node + 6, solver.off[k]:solver.off[k + 1]] = ag.node_jacobian(
                states[k][0], node)
    bmat = s.graph.consensus_matrix(6).toarray()
    np.testing.assert_allclose(a_mat.toarray(), bmat @ jn, atol=1e-13)
    # b is minus the consensus of the drifts (finite difference of the node velocities)
    assert np.all(np.isfinite(b))


def test_build_once_then_update(rng):
    model = load_model(DATA / "biped3.urdf")
    s = split_model(model)
    solver = CoupledSolver(s, "proxqp_sparse")
    h_csc, a_csc = solver.H.csc, solver.A.csc
    nnz = (h_csc.nnz, a_csc.nnz)
    for _ in range(3):
        q, v, tau = random_state(model, rng)
        res = solver.solve(q, v, tau)
        np.testing.assert_allclose(res.a, pin.aba(model, model.createData(), q, v, tau), atol=1e-9)
    assert solver.H.csc is h_csc and (h_csc.nnz, a_csc.nnz) == nnz  # same structure, new values
    qp = solver._qp
    solver.solve(*random_state(model, rng))
    assert solver._qp is qp
    # H is block diagonal (agents uncoupled except through constraints) and symmetric
    assert abs(h_csc - h_csc.T).max() < 1e-12
    assert sp.issparse(h_csc)


def test_bad_inputs(rng):
    model = load_model(DATA / "biped3.urdf")
    s = split_model(model)
    q, v, tau = random_state(model, rng)
    v_bad = v.copy()
    v_bad[3] = np.nan
    with pytest.raises(InputError, match="NaN"):
        coupled_forward_dynamics(s, q, v_bad, tau)
    with pytest.raises(InputError, match="size"):
        coupled_forward_dynamics(s, q[:-1], v, tau)
    with pytest.raises(InputError, match="method"):
        coupled_forward_dynamics(s, q, v, tau, method="magic")


def test_solver_failure_raises(rng):
    model = load_model(DATA / "biped3.urdf")
    solver = CoupledSolver(split_model(model), "proxqp_sparse", eps=1e-30)  # unreachable
    with pytest.raises(SolverError, match="coupled dynamics QP"):
        solver.solve(*random_state(model, rng))
