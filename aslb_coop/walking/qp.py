"""Thin ProxSuite wrapper: one call, one result record (status, timing, residuals)."""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

_INF = 1e20


@dataclass
class QpResult:
    """Solution of one QP. ``x`` is the primal solution [problem units]; ``solve_ms`` wall time."""

    x: np.ndarray
    status: str
    solve_ms: float
    iterations: int
    objective: float

    @property
    def ok(self) -> bool:
        return self.status == "PROXQP_SOLVED"


def _settings(qp, eps: float, max_iter: int, max_iter_in: int) -> None:
    qp.settings.eps_abs = eps
    qp.settings.eps_rel = 0.0
    qp.settings.max_iter = max_iter
    qp.settings.max_iter_in = max_iter_in  # bounds the time spent on an infeasible problem
    qp.settings.verbose = False
    qp.settings.primal_infeasibility_solving = False


def _bounds(l, u, m: int) -> tuple[np.ndarray, np.ndarray]:
    lo = np.full(m, -_INF) if l is None else np.where(np.isfinite(l), l, -_INF)
    hi = np.full(m, _INF) if u is None else np.where(np.isfinite(u), u, _INF)
    return np.asarray(lo, float), np.asarray(hi, float)


def solve_qp(
    H, g: np.ndarray, A=None, b=None, C=None, l=None, u=None,
    *, sparse: bool = False, eps: float = 1e-10, max_iter: int = 10000, max_iter_in: int = 100,
) -> QpResult:
    """min 1/2 x'Hx + g'x  s.t.  A x = b,  l <= C x <= u   (ProxSuite dense or sparse backend)."""
    from proxsuite import proxqp

    n = g.shape[0]
    n_eq = 0 if A is None else A.shape[0]
    n_in = 0 if C is None else C.shape[0]
    lo, hi = _bounds(l, u, n_in)
    t0 = time.perf_counter()
    if sparse:
        qp = proxqp.sparse.QP(n, n_eq, n_in)
        _settings(qp, eps, max_iter, max_iter_in)
        def cast(M):
            return None if M is None else sp.csc_matrix(M)

        qp.init(cast(H), g, cast(A), None if b is None else b, cast(C),
                lo if n_in else None, hi if n_in else None)
    else:
        qp = proxqp.dense.QP(n, n_eq, n_in)
        _settings(qp, eps, max_iter, max_iter_in)
        def dense(M):
            return None if M is None else (M.toarray() if sp.issparse(M) else M)

        qp.init(dense(H), g, dense(A), None if b is None else b, dense(C),
                lo if n_in else None, hi if n_in else None)
    qp.solve()
    ms = 1e3 * (time.perf_counter() - t0)
    st = str(qp.results.info.status).split(".")[-1]
    x = np.array(qp.results.x, dtype=float)
    return QpResult(x, st, ms, int(qp.results.info.iter), float(qp.results.info.objValue))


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
