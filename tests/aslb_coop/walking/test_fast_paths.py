"""The walking step's fast paths give the same numbers as the plain constructions.

``walk_plans_3steps.npz`` holds the plans (force-QP trajectories, torques, nominal angles and
forces) of the first 3 steps of the walk with the gait defaults of that time (``SAVED_GAIT``),
saved before the fast paths existed; the plans must equal them to round-off (the contact QP's
cost is now summed per phase in one vectorised pass, a different order of the same sums) and
to the force QP's solver tolerance: the reference solved the full force QP to 1e-10, whose
result is itself up to ~4e-9 relative from the exact minimiser (measured against an active-set
solve); the force QP now runs with its consensus rows in closed form (DAQP), within 1e-9.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp

from aslb_coop.robots.aslb.agents import AslbAgents
from aslb_coop.walking import walk as walk_mod
from aslb_coop.walking.config import WalkConfig
from aslb_coop.walking.contact_jacobian import contact_jacobian
from aslb_coop.walking.force_qp import assemble
from aslb_coop.walking.sparse_rows import RowBuilder
from tests.conftest import DATA

REFERENCE = DATA / "walk_plans_3steps.npz"
#: the gait the reference was saved with (the paper's cost (36), the step-integral speed law)
SAVED_GAIT = dict(lipm_orbit=False, Nn_max=None, speed_gain=0.5, path_gain=0.0,
                  drift_anchor="origin")


@pytest.fixture(scope="module")
def plans():
    recorded = []
    original = walk_mod.plan_step

    def record(*args, **kwargs):
        sp_ = original(*args, **kwargs)
        recorded.append(sp_)
        return sp_

    walk_mod.plan_step = record
    try:
        walk_mod.walk(WalkConfig(**SAVED_GAIT), steps=3)
    finally:
        walk_mod.plan_step = original
    return recorded


def test_plans_equal_the_saved_ones(plans):
    ref = np.load(REFERENCE)
    assert len(plans) == 3
    for s, plan in enumerate(plans):
        fs, p = plan.force, plan.problem
        for name, arr in (("x", fs.x), ("F", fs.F), ("W", fs.W), ("tau", fs.tau),
                          ("qp_x", fs.qp.x), ("x_nom", p.x_nom), ("F_nom", p.F_nom),
                          ("W_nom", p.W_nom), ("dyn_res", np.array([fs.dynamics_residual])),
                          ("theta2", plan.theta_nom[2]), ("theta3", plan.theta_nom[3])):
            want = ref[f"step{s}_{name}"]
            scale = max(1.0, float(np.abs(want).max()))
            np.testing.assert_allclose(arr, want, rtol=0, atol=1e-8 * scale,
                                       err_msg=f"step {s} {name}")


def test_contact_jacobian_equals_agent_dynamics(plans, rng):
    agents = AslbAgents.build()
    p = plans[0].problem
    base_q = walk_mod.initial_state(WalkConfig()).base_q
    for leg in (2, 3):
        for k in range(p.N):
            q = np.r_[base_q, plans[0].theta_nom[leg][k]]
            v = rng.normal(size=9)
            np.testing.assert_array_equal(contact_jacobian(agents, leg, q),
                                          agents.agent_dynamics(leg, q, v).J_contact)
    with pytest.raises(ValueError, match="body"):
        contact_jacobian(agents, 1, base_q)


def _reference_hessian_gradient(p, nom):
    """H, g of the force QP's cost term by term (eq. 56-59), as a dict of entries."""
    n, size = p.N, 51 * p.N + 24
    hd: dict = {}
    g = np.zeros(size)

    def x(k, a=0):
        return 51 * k + (0, 6, 15)[a]

    def quad(idx, w, target):
        for i, t in zip(idx, target, strict=True):
            hd[(i, i)] = hd.get((i, i), 0.0) + 2 * w
            g[i] += 2 * w * (nom[i] - t)

    uref = np.broadcast_to(np.asarray(p.u_ref, float), (n + 1, 3))
    for k in range(1, n + 1):
        b = x(k)
        quad([b, b + 2], p.Qu, uref[k, [0, 2]])
        quad([b + 1], p.Qvert, uref[k, [1]])
        quad(range(b + 3, b + 6), p.Qomega, np.zeros(3))
    sa = 5 - p.contact - 1
    for k in range(n + 1):
        idx = np.arange(x(k, sa) + 6, x(k, sa) + 9)
        quad(idx, p.Qtrack, nom[idx])
    wq = p.Qw * p.dt**2
    for k in range(n):
        for a in (1, 2):
            for j in range(3):
                i0, i1 = x(k, a) + 6 + j, x(k + 1, a) + 6 + j
                dv = nom[i1] - nom[i0]
                for (r, c), v in (((i0, i0), 1), ((i1, i1), 1), ((i0, i1), -1), ((i1, i0), -1)):
                    hd[(r, c)] = hd.get((r, c), 0.0) + 2 * wq * v
                g[i0] += -2 * wq * dv
                g[i1] += 2 * wq * dv
    for i in range(size):
        hd[(i, i)] = hd.get((i, i), 0.0) + 2 * p.Qreg
    keys = np.array(list(hd.keys()))
    h = sp.csc_matrix((np.array(list(hd.values())), (keys[:, 0], keys[:, 1])), shape=(size,) * 2)
    return h, g


def test_cached_cost_equals_term_by_term(plans):
    for plan in plans:
        H, g, *_rest, nom = assemble(plan.problem)
        h_ref, g_ref = _reference_hessian_gradient(plan.problem, nom)
        np.testing.assert_array_equal(H.toarray(), h_ref.toarray())
        np.testing.assert_array_equal(g, g_ref)
        H.data[:] = 0.0  # the caller's copy: the cached matrix must not change
    H2, *_ = assemble(plans[0].problem)
    assert H2.nnz and np.all(H2.diagonal() > 0)


def test_row_builder_equals_per_block_filtering(rng):
    """Entries <= 1e-14 dropped as by filtering every block on its own, duplicates none."""
    rb = RowBuilder(14)
    ref_r, ref_c, ref_v, n = [], [], [], 0
    for m, (c0, c1) in ((3, (0, 7)), (2, (4, 9)), (4, (1, 10))):
        blocks = []
        for c in (c0, c1):
            blk = rng.normal(size=(m, 3))
            blk[0, 1] = 0.0
            blk[-1, 0] = 1e-15  # tiny: dropped
            blocks.append((c, blk))
            r, cc = np.nonzero(np.abs(blk) > 1e-14)
            ref_r.append(r + n)
            ref_c.append(cc + c)
            ref_v.append(blk[r, cc])
        rb.add(blocks, -1.0, np.arange(m, dtype=float), family=f"f{m}")
        n += m
    ref = sp.csc_matrix((np.concatenate(ref_v), (np.concatenate(ref_r), np.concatenate(ref_c))),
                        shape=(n, 14))
    got = rb.matrix()
    assert got.nnz == ref.nnz
    np.testing.assert_array_equal(got.toarray(), ref.toarray())
    lo, hi = rb.bounds()
    np.testing.assert_array_equal(lo, -np.ones(n))
    np.testing.assert_array_equal(hi, np.r_[np.arange(3.0), np.arange(2.0), np.arange(4.0)])
    np.testing.assert_array_equal(rb.family_rows("f2"), [3, 4])
