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


def _box_qp(g):
    """min 1/2 |x|^2 + g'x, 0 <= x <= 1, and x0 + x1 <= 0.5 + ..."""
    return QpProblem(np.eye(2), np.asarray(g, float), C=np.array([[1.0, 1.0]]),
                     l=np.array([-np.inf]), u=np.array([0.5]), lb=np.zeros(2), ub=np.ones(2))


@pytest.mark.parametrize("backend", ["dense", "daqp"])
def test_update_values_in_place_equals_a_new_problem(backend):
    if backend == "daqp":
        pytest.importorskip("daqp")
    # x = clip(-g, 0, 1) while the row is slack; g = (-0.4, -0.4): the row binds, x = 0.25 each
    # warm-started ProxQP keeps stale multipliers of a row that became inactive unless the
    # duality gap is checked
    solver = QpSolver(_box_qp([-0.2, -0.1]), backend,
                      QpSettings(eps_abs=1e-10, eps_rel=0.0, check_duality_gap=True))
    solver.warm_start()
    np.testing.assert_allclose(solver.solve().x, [0.2, 0.1], atol=1e-8)
    solver.update_values(g=np.array([-0.4, -0.4]))
    res = solver.solve()
    assert res.ok
    np.testing.assert_allclose(res.x, [0.25, 0.25], atol=1e-8)
    with pytest.raises(ValueError, match="pairs"):
        solver.update_values(u=np.array([2.0]))
    solver.update_values(l=np.array([-1e20]), u=np.array([2.0]), lb=np.zeros(2),
                         ub=np.array([0.3, 1.0]))
    np.testing.assert_allclose(solver.solve().x, [0.3, 0.4], atol=1e-8)
    fresh = solve_qp(QpProblem(np.eye(2), np.array([-0.4, -0.4]), C=np.array([[1.0, 1.0]]),
                               l=np.array([-1e20]), u=np.array([2.0]), lb=np.zeros(2),
                               ub=np.array([0.3, 1.0])), backend, SETTINGS)
    np.testing.assert_allclose(fresh.x, [0.3, 0.4], atol=1e-8)


def test_daqp_statuses_are_exact():
    pytest.importorskip("daqp")
    # infeasible: x0 + x1 <= 0.5 with both x >= 0.4
    prob = QpProblem(np.eye(2), np.zeros(2), C=np.array([[1.0, 1.0]]), l=np.array([-1e20]),
                     u=np.array([0.5]), lb=np.full(2, 0.4), ub=np.ones(2))
    res = solve_qp(prob, "daqp", SETTINGS)
    assert res.status == "DAQP_PRIMAL_INFEASIBLE" and not res.ok
    with pytest.raises(SolverError, match="DAQP_PRIMAL_INFEASIBLE"):
        raise_for_status(res, "box QP")
    ok = solve_qp(_box_qp([-0.2, -0.1]), "daqp", SETTINGS)
    assert ok.status == "DAQP_SOLVED" and ok.ok


def test_daqp_equalities_and_duals_match_proxsuite(rng):
    pytest.importorskip("daqp")
    prob, x, y = _equality_qp(rng)
    res = solve_qp(prob, "daqp", SETTINGS)
    assert res.ok
    np.testing.assert_allclose(res.x, x, atol=1e-8)
    np.testing.assert_allclose(np.abs(res.y), np.abs(y), atol=1e-7)


def test_update_values_is_recorded():
    seen = []
    solver = QpSolver(_box_qp([-0.2, -0.1]), "dense", SETTINGS)
    with recording(lambda s, r: seen.append(s.problem.g.copy())):
        solver.update_values(g=np.array([-0.4, -0.4]))
        solver.solve()
    np.testing.assert_allclose(seen[0], [-0.4, -0.4])
    assert solver.problem.C is not None  # the entries not given stay
