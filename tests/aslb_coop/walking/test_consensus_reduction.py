"""The consensus rows solved in closed form give the full QP's minimiser (dense KKT reference)."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp

from aslb_coop.walking.consensus_reduction import consensus_reduction, nullspace_and_pinv


def _problem(rng, n=30):
    """A convex equality QP whose rows 0:4 act on columns 2:8 and rows 4:7 on 12:18 (the two
    blocks to reduce), and rows 7:10 couple everything."""
    m = rng.normal(size=(n, n))
    H = m @ m.T + np.eye(n)
    g = rng.normal(size=n)
    A = np.zeros((10, n))
    A[0:4, 2:8] = rng.normal(size=(4, 6))
    A[4:7, 12:18] = rng.normal(size=(3, 6))
    A[7:10] = rng.normal(size=(3, n))
    b = rng.normal(size=10)
    return H, g, A, b


def _kkt(H, g, A, b):
    n, m = H.shape[0], A.shape[0]
    K = np.block([[H, A.T], [A, np.zeros((m, m))]])
    return np.linalg.solve(K, np.r_[-g, b])[:n]


def test_reduced_qp_has_the_full_minimiser(rng):
    H, g, A, b = _problem(rng)
    red = consensus_reduction(sp.csc_matrix(A), b, [(0, 4), (4, 7)])
    C = np.zeros((0, H.shape[0]))
    hr, gr, ar, br, *_ = red.reduce(sp.csc_matrix(H), g, b, sp.csc_matrix(C), np.zeros(0),
                                    np.zeros(0))
    assert hr.shape == (30 - 7, 30 - 7) and ar.shape == (3, 30 - 7)
    np.testing.assert_array_equal(red.kept_rows, [7, 8, 9])
    xi = _kkt(hr.toarray(), gr, ar.toarray(), br)
    np.testing.assert_allclose(red.full(xi), _kkt(H, g, A, b), rtol=0, atol=1e-10)


def test_every_reduced_point_satisfies_the_solved_rows(rng):
    H, g, A, b = _problem(rng)
    red = consensus_reduction(sp.csc_matrix(A), b, [(0, 4), (4, 7)])
    for _ in range(3):
        x = red.full(rng.normal(size=red.T.shape[1]))
        np.testing.assert_allclose(A[:7] @ x, b[:7], rtol=0, atol=1e-12)
    # columns outside the blocks are the identity
    t = red.T.toarray()
    free = [j for j in range(30) if not (2 <= j < 8 or 12 <= j < 18)]
    assert np.all(np.count_nonzero(t[free], axis=1) == 1)


def test_nullspace_basis_is_orthonormal_and_memoised(rng):
    block = rng.normal(size=(4, 6))
    z, pinv = nullspace_and_pinv(block)
    np.testing.assert_allclose(z.T @ z, np.eye(2), atol=1e-12)
    np.testing.assert_allclose(block @ z, 0.0, atol=1e-12)
    np.testing.assert_allclose(block @ pinv, np.eye(4), atol=1e-12)
    assert nullspace_and_pinv(block.copy())[0] is z


def test_overlapping_blocks_are_refused(rng):
    A = np.zeros((4, 10))
    A[0:2, 0:5] = rng.normal(size=(2, 5))
    A[2:4, 3:8] = rng.normal(size=(2, 5))
    with pytest.raises(ValueError, match="overlap"):
        consensus_reduction(sp.csc_matrix(A), np.zeros(4), [(0, 2), (2, 4)])


def test_reduced_hessian_follows_the_values_of_h(rng):
    H, g, A, b = _problem(rng)
    C = sp.csc_matrix((0, 30))
    for scale in (1.0, 2.0, 1.0):
        red = consensus_reduction(sp.csc_matrix(A), b, [(0, 4), (4, 7)])
        hr = red.reduce(sp.csc_matrix(scale * H), g, b, C, np.zeros(0), np.zeros(0))[0]
        t = red.T.toarray()
        np.testing.assert_allclose(hr.toarray(), t.T @ (scale * H) @ t, rtol=0, atol=1e-12)
