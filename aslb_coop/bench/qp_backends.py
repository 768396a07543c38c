"""Record the QPs a planner solves, and re-solve each with ProxSuite (dense, sparse) and OSQP.

Problem form (that of :class:`coop_common.qp.QpProblem`)::

    min 1/2 x'Hx + g'x   s.t.   A x = b,   l <= C x <= u

OSQP gets the same problem as ``l_all <= [A; C] x <= u_all`` with ``l = u = b`` on the equality
rows and ``P = triu(H)``, at eps_abs 1e-8 (``osqp``) and 1e-5 (``osqp_1e-5``), eps_rel 0,
polishing on; ProxSuite runs at the planner's own eps. Each backend is timed on setup + solve
(what a planner pays per QP, since every QP of a step is new) [us]; accuracy is measured
against the recorded solution.
"""

from __future__ import annotations

import sys
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.sparse as sp

from aslb_coop.bench.timing import time_calls
from coop_common.qp import SOLVED_STATUSES, QpProblem, QpResult, QpSolver, recording

_INF = 1e20


@dataclass
class RecordedQp:
    """One QP as the planner posed it, and what the planner's solver returned."""

    name: str  # the problem's name, "<module>.<function>"
    problem: QpProblem
    eps: float  # the planner's absolute tolerance
    x: np.ndarray
    status: str
    solve_ms: float


@dataclass
class QpRecorder:
    """What :func:`record_qps` captured."""

    qps: list[RecordedQp] = field(default_factory=list)


@contextmanager
def record_qps() -> Iterator[QpRecorder]:
    """Record every QP solved through :mod:`coop_common.qp` inside the block."""
    rec = QpRecorder()

    def hook(solver: QpSolver, res: QpResult) -> None:
        eps = solver.settings.eps_abs
        rec.qps.append(RecordedQp(solver.problem.name, solver.problem,
                                  1e-10 if eps is None else float(eps), np.array(res.x, float),
                                  res.status, res.solve_ms))

    with recording(hook):
        yield rec


def unpack(q: RecordedQp) -> dict[str, Any]:
    """(H, g, A, b, C, l, u, eps) of a recorded problem, dense arrays or None."""
    p = q.problem
    out: dict[str, Any] = {"H": p.H, "g": p.g, "A": p.A, "b": p.b, "C": p.C, "l": p.l, "u": p.u}
    for k in ("H", "A", "C"):
        if out[k] is not None and sp.issparse(out[k]):
            out[k] = out[k].toarray()
    out["eps"] = q.eps
    return out


@contextmanager
def _quiet_stdout() -> Iterator[None]:
    """Silence C-level writes to fd 1 (OSQP prints 'Polishing not needed' even when not verbose,
    which would corrupt ``--json`` output)."""
    import os

    sys.stdout.flush()
    saved = os.dup(1)
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        yield
    finally:
        os.dup2(saved, 1)
        os.close(saved)
        os.close(devnull)


def osqp_solve(p: dict[str, Any], eps: float = 1e-8, max_iter: int = 200000,
               time_limit: float = 2.0):
    """Setup + solve with OSQP (at most ``time_limit`` [s]); returns (x, status)."""
    import osqp

    n = p["g"].shape[0]
    blocks, lo, hi = [], [], []
    if p["A"] is not None and p["A"].shape[0]:
        blocks.append(p["A"])
        lo.append(p["b"])
        hi.append(p["b"])
    if p["C"] is not None and p["C"].shape[0]:
        blocks.append(p["C"])
        m = p["C"].shape[0]
        lo.append(np.full(m, -np.inf) if p["l"] is None else np.asarray(p["l"], float))
        hi.append(np.full(m, np.inf) if p["u"] is None else np.asarray(p["u"], float))
    A = sp.csc_matrix(np.vstack(blocks)) if blocks else sp.csc_matrix((0, n))
    lo_ = np.concatenate(lo) if lo else np.zeros(0)
    hi_ = np.concatenate(hi) if hi else np.zeros(0)
    lo_ = np.where(lo_ <= -_INF, -np.inf, lo_)
    hi_ = np.where(hi_ >= _INF, np.inf, hi_)
    solver = osqp.OSQP()
    with _quiet_stdout():
        solver.setup(sp.triu(sp.csc_matrix(p["H"]), format="csc"), np.asarray(p["g"], float), A,
                     lo_, hi_, eps_abs=eps, eps_rel=0.0, max_iter=max_iter, polishing=True,
                     verbose=False, time_limit=time_limit)
        res = solver.solve(raise_error=False)  # a failure is a status here, not an exception
    return np.asarray(res.x, float), str(res.info.status)


def proxsuite_solve(p: dict[str, Any], sparse: bool):
    """Setup + solve with ProxSuite through the planner's own settings; returns (x, status)."""
    from aslb_coop.walking.qp import solve_walking_qp

    r = solve_walking_qp(QpProblem(p["H"], p["g"], p["A"], p["b"], p["C"], p["l"], p["u"]),
                         backend="sparse" if sparse else "dense", eps=p["eps"])
    return r.x, r.status


def violation(p: dict[str, Any], x: np.ndarray) -> float:
    """Largest equality or inequality violation at ``x``."""
    v = 0.0
    if p["A"] is not None and p["A"].shape[0]:
        v = max(v, float(np.max(np.abs(p["A"] @ x - p["b"]))))
    if p["C"] is not None and p["C"].shape[0]:
        y = p["C"] @ x
        if p["l"] is not None:
            v = max(v, float(np.max(np.asarray(p["l"]) - y, initial=0.0)))
        if p["u"] is not None:
            v = max(v, float(np.max(y - np.asarray(p["u"]), initial=0.0)))
    return v


BACKENDS = {
    "proxqp_dense": lambda p: proxsuite_solve(p, False),
    "proxqp_sparse": lambda p: proxsuite_solve(p, True),
    "osqp": osqp_solve,  # eps 1e-8 + polishing: close to ProxSuite's accuracy
    "osqp_1e-5": lambda p: osqp_solve(p, eps=1e-5),  # a typical OSQP setting, + polishing
}


def _solved(status: str) -> bool:
    return status in SOLVED_STATUSES or status == "solved"


def compare(q: RecordedQp, repeats: int) -> dict[str, Any]:
    """Every backend on one recorded QP: median setup+solve [us], accuracy vs the recording."""
    p = unpack(q)
    obj = lambda x: float(0.5 * x @ p["H"] @ x + p["g"] @ x)  # noqa: E731
    ref = obj(q.x)
    out: dict[str, Any] = {"name": q.name, "n": int(p["g"].shape[0]),
                           "n_eq": 0 if p["A"] is None else int(p["A"].shape[0]),
                           "n_in": 0 if p["C"] is None else int(p["C"].shape[0]),
                           "planner_status": q.status, "planner_solve_ms": q.solve_ms}
    for name, fn in BACKENDS.items():
        got: list = []
        t = time_calls(lambda f=fn, acc=got: acc.append(f(p)), n=max(1, repeats), warmup=0)
        x, status = got[-1]
        solved = _solved(status) and _solved(q.status) and bool(np.all(np.isfinite(x)))
        out[name] = {"us": t.median_us, "status": status,
                     "max_dx": float(np.max(np.abs(x - q.x), initial=0.0)) if solved else None,
                     "objective_rel_err": abs(obj(x) - ref) / max(1.0, abs(ref)) if solved
                     else None,
                     "violation": violation(p, x) if solved else None}
    return out
