"""The QP layer against closed forms: KKT solutions, bounds, warm starts, statuses, recording."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp

from coop_common.errors import SolverError
from coop_common.qp import (
    SOLVED,
    QpProblem,
    QpSettings,
    QpSolver,
    raise_for_status,
    recording,
    solve_qp,
)

SETTINGS = QpSettings(eps_abs=1e-10, eps_rel=0.0)


def _equality_qp(rng, n=6, m=2):
    m_ = rng.normal(size=(n, n))
    h = m_ @ m_.T + n * np.eye(n)
    g, a, b = rng.normal(size=n), rng.normal(size=(m, n)), rng.normal(size=m)
    kkt = np.block([[h, a.T], [a, np.zeros((m, m))]])
    sol = np.linalg.solve(kkt, np.r_[-g, b])
    return QpProblem(h, g, a, b), sol[:n], sol[n:]


@pytest.mark.parametrize("backend", ["dense", "sparse"])
def test_equality_qp_equals_the_kkt_solution(rng, backend):
    prob, x, y = _equality_qp(rng)
    if backend == "sparse":
        prob = QpProblem(sp.csc_matrix(prob.H), prob.g, sp.csc_matrix(prob.A), prob.b)
    res = solve_qp(prob, backend, SETTINGS)
    assert res.status == SOLVED and res.ok
    np.testing.assert_allclose(res.x, x, atol=1e-8)
    np.testing.assert_allclose(res.y, y, atol=1e-7)  # KKT: H x + g + A' y = 0
    assert res.setup_time_s > 0 and res.solve_time_s > 0 and res.iterations >= 0


@pytest.mark.parametrize("backend", ["dense", "sparse"])
def test_inequalities_and_infinite_bounds(backend):
    # min 1/2 |x - e1|^2 s.t. sum x = 1, x <= 0.6 (lower bounds -inf): x = [0.6, 0.2, 0.2]
    prob = QpProblem(np.eye(3), -np.array([1.0, 0.0, 0.0]), np.ones((1, 3)), np.ones(1),
                     np.eye(3), np.full(3, -np.inf), np.full(3, 0.6))
    res = solve_qp(prob, backend, SETTINGS)
    np.testing.assert_allclose(res.x, [0.6, 0.2, 0.2], atol=1e-8)
    assert res.z[0] > 0 and abs(res.z[1]) < 1e-8  # only the first bound is active


def test_box_bounds_and_warm_started_updates():
    # min 1/2 |x|^2 + g'x, 0 <= x <= 1: x = clip(-g, 0, 1)
    def prob(g):
        return QpProblem(np.eye(2), np.asarray(g, float), lb=np.zeros(2), ub=np.ones(2))

    solver = QpSolver(prob([1.0, 2.0]), "dense", SETTINGS)
    solver.warm_start()
    for g in ([1.0, 2.0], [-0.5, -3.0], [-0.25, 0.5]):
        solver.update(prob(g))
        res = solver.solve()
        np.testing.assert_allclose(res.x, np.clip(-np.asarray(g), 0, 1), atol=1e-8)


def test_infeasible_status_and_error():
    prob = QpProblem(np.eye(1), np.zeros(1), C=np.ones((2, 1)), l=np.array([1.0, -np.inf]),
                     u=np.array([np.inf, -1.0]), name="contradiction")
    res = solve_qp(prob, "dense", QpSettings(max_iter=200))
    assert res.status != SOLVED
    with pytest.raises(SolverError) as err:
        raise_for_status(res, prob.name)
    assert err.value.status == res.status and err.value.problem == "contradiction"


def test_recording_sees_every_solve_inside_the_block_only(rng):
    prob, _, _ = _equality_qp(rng)
    seen = []
    with recording(lambda solver, res: seen.append((solver.problem.name, res.status))):
        solve_qp(prob, "dense", SETTINGS)
        solve_qp(prob, "sparse", SETTINGS)
    solve_qp(prob, "dense", SETTINGS)
    assert seen == [("QP", SOLVED), ("QP", SOLVED)]


def test_unknown_backend_refused():
    with pytest.raises(ValueError):
        QpSolver(QpProblem(np.eye(1), np.zeros(1)), "osqp")
