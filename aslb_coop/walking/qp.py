"""ProxSuite settings of the walking QPs, and constraint violations of a solution."""

from __future__ import annotations

import numpy as np

from coop_common.qp import QpProblem, QpResult, QpSettings, QpSolver, solve_qp


def walking_settings(eps: float = 1e-10, max_iter: int = 10000,
                     max_iter_in: int = 100) -> QpSettings:
    """Absolute tolerance ``eps``, no relative one; ``max_iter_in`` bounds the time spent on an
    infeasible problem."""
    return QpSettings(eps_abs=eps, eps_rel=0.0, max_iter=max_iter, max_iter_in=max_iter_in,
                      primal_infeasibility_solving=False)


def solve_walking_qp(problem: QpProblem, *, backend: str = "dense", eps: float = 1e-10,
                     max_iter: int = 10000, max_iter_in: int = 100) -> QpResult:
    """Build and solve one walking QP with the QP layer's ``backend`` ("dense" / "sparse":
    ProxSuite, "daqp")."""
    return solve_qp(problem, backend, walking_settings(eps, max_iter, max_iter_in))


_REUSED: dict[tuple, QpSolver] = {}


def solve_reused_qp(problem: QpProblem, *, eps: float = 1e-10, max_iter: int = 10000,
                    max_iter_in: int = 100) -> QpResult:
    """:func:`solve_walking_qp` (dense) on a ProxSuite QP built once per problem size and
    settings, then updated with the new values (a cold start each time: the same solution)."""
    key = (problem.n, problem.n_eq, problem.n_in, problem.has_box, eps, max_iter, max_iter_in)
    solver = _REUSED.get(key)
    if solver is None:
        solver = QpSolver(problem, "dense", walking_settings(eps, max_iter, max_iter_in))
        _REUSED[key] = solver
    else:
        solver.update(problem)
    return solver.solve()


def violation(M, x: np.ndarray, lo=None, hi=None) -> np.ndarray:
    """Per-row violation of lo <= M x <= hi (0 where satisfied) [row units]."""
    if M is None or M.shape[0] == 0:
        return np.zeros(0)
    y = M @ x
    v = np.zeros_like(y)
    if lo is not None:
        v = np.maximum(v, np.asarray(lo) - y)
    if hi is not None:
        v = np.maximum(v, y - np.asarray(hi))
    return v
