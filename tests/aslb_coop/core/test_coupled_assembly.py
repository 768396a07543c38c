"""The fixed-pattern assembly of the coupled QP equals a block assembly by ``sp.bmat``."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
import scipy.sparse as sp

from aslb_coop.core.coupled import CoupledSolver
from aslb_coop.core.coupled_assembly import csc_pattern
from aslb_coop.core.split import split_model
from aslb_coop.robots.loading import load_model
from tests.conftest import DATA

NESTED = ["left_hip_roll", "right_hip_roll", "torso_yaw", "shoulder", "left_knee", "elbow"]
CASES = [("biped3", None), ("humanoid_small", NESTED), ("ur5", None), ("talos", None)]


def bmat_assembly(s, solver, q, v, tau, fext=None):
    """(H, g, A, b, velocity mismatch) from the agents' own terms, stacked by sp.bmat."""
    states = s.lumped_to_agents(q, v)
    taus = s.scatter_tangent(tau)
    fexts = s.scatter_fext(fext)
    h = sp.block_diag([sp.csc_matrix(a.mass_matrix(qi)) for a, (qi, _) in
                       zip(s.agents, states, strict=True) if a.nv], format="csc")
    g = np.concatenate([a.bias(qi, vi, None if fexts is None else fexts[k]) - taus[k]
                        for k, (a, (qi, vi)) in enumerate(zip(s.agents, states, strict=True))])
    blocks, b, worst = [], [], 0.0
    for k, c in enumerate(s.cuts):
        row: list = [None] * len(s.agents)
        pa, (qp_, vp_) = s.agents[c.parent_agent], states[c.parent_agent]
        w = solver.scale[k]
        drift, vel = np.zeros(6), np.zeros(6)
        if pa.nv:
            row[c.parent_agent] = sp.csc_matrix(w * pa.node_jacobian(qp_, c.parent_node))
            pin.forwardKinematics(pa.model, pa.data, qp_, vp_, np.zeros(pa.nv))
            drift = pin.getFrameAcceleration(pa.model, pa.data, c.parent_frame, pin.LOCAL).vector
            vel = pin.getFrameVelocity(pa.model, pa.data, c.parent_frame, pin.LOCAL).vector
        row[c.child_agent] = sp.hstack([-w * sp.eye(6), sp.csc_matrix(
            (6, s.agents[c.child_agent].nv - 6))])
        for j, a in enumerate(s.agents):
            if row[j] is None:
                row[j] = sp.csc_matrix((6, a.nv))
        blocks.append(row)
        b.append(-w * drift)
        worst = max(worst, float(np.max(np.abs(vel - states[c.child_agent][1][:6]))))
    a_mat = sp.bmat(blocks, format="csc")
    return h, g, a_mat, np.concatenate(b), worst


@pytest.fixture(scope="module", params=CASES, ids=[c[0] for c in CASES])
def case(request):
    name, cuts = request.param
    path = DATA / f"{name}.urdf"
    model = load_model(path if path.exists() else name)
    return model, split_model(model, cuts)


def test_fixed_patterns_equal_bmat_assembly(case, rng):
    model, s = case
    solver = CoupledSolver(s)
    assert solver.assembly.fast
    h_csc, a_csc = solver.H.csc, solver.A.csc
    pattern = (h_csc.indices.copy(), h_csc.indptr.copy(), a_csc.indices.copy())
    for trial in range(3):
        q = pin.randomConfiguration(model, -np.ones(model.nq), np.ones(model.nq))
        v, tau = rng.normal(size=model.nv), rng.normal(size=model.nv)
        fext = None
        if trial == 2:
            fext = [pin.Force(rng.normal(size=6)) for _ in range(model.njoints)]
        h, g, a_mat, b, states = solver.assemble(q, v, tau, fext)
        vel = solver.assembly.velocity_mismatch
        h_ref, g_ref, a_ref, b_ref, vel_ref = bmat_assembly(s, solver, q, v, tau, fext)
        q2 = pin.randomConfiguration(model, -np.ones(model.nq), np.ones(model.nq))
        bmat_assembly(s, solver, q2, -v, tau)  # agents' data left at another state
        assert h is h_csc and a_mat is a_csc  # the same arrays, refilled
        np.testing.assert_array_equal(h.toarray(), h_ref.toarray())
        np.testing.assert_array_equal(g, g_ref)
        np.testing.assert_allclose(a_mat.toarray(), a_ref.toarray(), atol=1e-15, rtol=0)
        np.testing.assert_allclose(b, b_ref, atol=1e-12, rtol=1e-14)
        assert abs(vel - vel_ref) < 1e-12
        for (qi, vi), (qr, vr) in zip(states, s.lumped_to_agents(q, v), strict=True):
            np.testing.assert_array_equal(qi, qr)
            np.testing.assert_array_equal(vi, vr)
    assert np.array_equal(h_csc.indices, pattern[0]) and np.array_equal(h_csc.indptr, pattern[1])
    assert np.array_equal(a_csc.indices, pattern[2])


def test_csc_pattern_positions():
    rows, cols = np.array([2, 0, 1, 0]), np.array([0, 1, 1, 0])
    csc, where = csc_pattern(rows, cols, (3, 2))
    csc.data[where] = np.array([1.0, 2.0, 3.0, 4.0])
    np.testing.assert_array_equal(csc.toarray(), [[4.0, 2.0], [0.0, 3.0], [1.0, 0.0]])
    with pytest.raises(RuntimeError, match="duplicate"):
        csc_pattern(np.array([0, 0]), np.array([1, 1]), (2, 2))


def test_consensus_residual_is_max_abs_ax_minus_b(case, rng):
    model, s = case
    solver = CoupledSolver(s)
    q = pin.randomConfiguration(model, -np.ones(model.nq), np.ones(model.nq))
    res = solver.solve(q, rng.normal(size=model.nv), rng.normal(size=model.nv))
    x = np.concatenate(res.agent_accels)
    expected = float(np.max(np.abs(solver.A.csc @ x - solver.assembly.b)))
    assert res.consensus_residual == expected  # the same sums, in the same order
    assert res.consensus_residual < 1e-9
