"""The QP layer: problem data, a persistent ProxSuite solver, a result record.

Build-then-solve, in the style of qpsolvers' ``Problem``/``Solution``::

    min_x 1/2 x'Hx + g'x   s.t.   A x = b,   l <= C x <= u,   lb <= x <= ub

``QpSolver(problem)`` builds ProxSuite's sparse or dense QP once; :meth:`QpSolver.update`
changes values (same sizes), :meth:`QpSolver.solve` solves, warm-started from the previous
result once :meth:`QpSolver.warm_start` has been called.  :func:`solve_qp` is build + solve.
ProxSuite's statuses are kept as strings (``"PROXQP_SOLVED"``, ...); :func:`raise_for_status`
turns a failure into the caller's :class:`~coop_common.errors.SolverError` subclass.

Every solver built or updated is reported to the recorders of :func:`recording` (used by the
benchmarks to re-solve the problems a planner posed with other backends).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np
import scipy.sparse as sp

from coop_common.errors import SolverError

#: ProxSuite's infinity: bounds beyond it (and +-inf, NaN) are sent as +-INF
INF = 1e20
#: the ProxSuite status of a solved problem
SOLVED = "PROXQP_SOLVED"
STATUSES = ("PROXQP_SOLVED", "PROXQP_MAX_ITER_REACHED", "PROXQP_PRIMAL_INFEASIBLE",
            "PROXQP_DUAL_INFEASIBLE", "PROXQP_SOLVED_CLOSEST_PRIMAL_FEASIBLE", "PROXQP_NOT_RUN")


@dataclass
class QpProblem:
    """QP data; matrices dense arrays or ``scipy.sparse``; unused blocks ``None``."""

    H: Any
    g: np.ndarray
    A: Any = None
    b: np.ndarray | None = None
    C: Any = None
    l: np.ndarray | None = None  # noqa: E741
    u: np.ndarray | None = None
    lb: np.ndarray | None = None  # box bounds (ProxSuite's box constraints)
    ub: np.ndarray | None = None
    name: str = "QP"

    @property
    def n(self) -> int:
        return int(np.asarray(self.g).shape[0])

    @property
    def n_eq(self) -> int:
        return 0 if self.A is None else int(self.A.shape[0])

    @property
    def n_in(self) -> int:
        return 0 if self.C is None else int(self.C.shape[0])

    @property
    def has_box(self) -> bool:
        return self.lb is not None or self.ub is not None


@dataclass
class QpSettings:
    """ProxSuite settings; ``None`` keeps ProxSuite's default."""

    eps_abs: float | None = None
    eps_rel: float | None = None
    max_iter: int | None = None
    max_iter_in: int | None = None
    eps_primal_inf: float | None = None
    eps_dual_inf: float | None = None
    primal_infeasibility_solving: bool | None = None


@dataclass
class QpResult:
    """Solution of one QP: primal x, duals y (equalities) and z (inequalities, then box)."""

    x: np.ndarray
    y: np.ndarray
    z: np.ndarray
    status: str
    iterations: int
    setup_time_s: float  # build or update [s]
    solve_time_s: float  # solve call [s]
    objective: float
    primal_residual: float
    dual_residual: float

    @property
    def ok(self) -> bool:
        return self.status == SOLVED

    @property
    def solve_ms(self) -> float:
        """Setup + solve [ms]."""
        return 1e3 * (self.setup_time_s + self.solve_time_s)


@dataclass
class _Recorders:
    hooks: list[Callable[[QpSolver, QpResult], None]] = field(default_factory=list)


_RECORDERS = _Recorders()


@contextmanager
def recording(hook: Callable[[QpSolver, QpResult], None]) -> Iterator[None]:
    """Call ``hook(solver, result)`` after every :meth:`QpSolver.solve` inside the block."""
    _RECORDERS.hooks.append(hook)
    try:
        yield
    finally:
        _RECORDERS.hooks.remove(hook)


def _bounds(v, m: int, sign: float) -> np.ndarray:
    if v is None:
        return np.full(m, sign * INF)
    v = np.asarray(v, dtype=float)
    return np.where(np.isfinite(v), v, sign * INF)


class QpSolver:
    """A persistent ProxSuite QP (``backend`` "sparse" or "dense") built once from a problem."""

    def __init__(self, problem: QpProblem, backend: str = "dense",
                 settings: QpSettings | None = None, *,
                 compute_preconditioner: bool | None = None) -> None:
        from proxsuite import proxqp

        if backend not in ("sparse", "dense"):
            raise ValueError(f"unknown QP backend '{backend}' (sparse or dense)")
        self.backend = backend
        self.settings = settings or QpSettings()
        self.problem = problem
        self._warm = self._solved = False
        t0 = time.perf_counter()
        n, n_eq, n_in = problem.n, problem.n_eq, problem.n_in
        if backend == "sparse":
            self._qp = proxqp.sparse.QP(n, n_eq, n_in, problem.has_box) if problem.has_box \
                else proxqp.sparse.QP(n, n_eq, n_in)
        else:
            self._qp = proxqp.dense.QP(n, n_eq, n_in, problem.has_box) if problem.has_box \
                else proxqp.dense.QP(n, n_eq, n_in)
        for f in fields(self.settings):
            value = getattr(self.settings, f.name)
            if value is not None:
                setattr(self._qp.settings, f.name, value)
        self._qp.settings.verbose = False
        kw = {} if compute_preconditioner is None else \
            {"compute_preconditioner": compute_preconditioner}
        self._qp.init(*self._args(problem), **kw)
        self._setup_s = time.perf_counter() - t0

    def _matrix(self, M):
        if M is None:
            return None
        if self.backend == "sparse":
            return sp.csc_matrix(M)
        return M.toarray() if sp.issparse(M) else M

    def _args(self, p: QpProblem) -> tuple:
        n_in = p.n_in
        args: tuple = (self._matrix(p.H), p.g, self._matrix(p.A), p.b, self._matrix(p.C),
                       _bounds(p.l, n_in, -1.0) if n_in else None,
                       _bounds(p.u, n_in, 1.0) if n_in else None)
        if p.has_box:
            args += (_bounds(p.lb, p.n, -1.0), _bounds(p.ub, p.n, 1.0))
        return args

    def update(self, problem: QpProblem, *, update_preconditioner: bool | None = None) -> None:
        """New values of the same-sized problem (ProxSuite's default preconditioner update
        unless ``update_preconditioner`` is given)."""
        t0 = time.perf_counter()
        self.problem = problem
        kw = {} if update_preconditioner is None else \
            {"update_preconditioner": update_preconditioner}
        self._qp.update(*self._args(problem), **kw)
        self._setup_s = time.perf_counter() - t0

    def update_values(self, *, update_preconditioner: bool | None = None, **values) -> None:
        """Change the given entries of (H, g, A, b, C, l, u) in place; the others stay. Sent to
        ProxSuite as they are (no conversion, no copy): arrays of the built sizes, CSC matrices
        of the built patterns for the sparse backend, bounds finite or +-:data:`INF`."""
        t0 = time.perf_counter()
        kw = {} if update_preconditioner is None else \
            {"update_preconditioner": update_preconditioner}
        for key, value in values.items():
            setattr(self.problem, key, value)
        self._qp.update(**values, **kw)
        self._setup_s = time.perf_counter() - t0

    def warm_start(self) -> None:
        """Start every later solve from the previous result (from the second solve on: ProxSuite
        needs a previous result first)."""
        self._warm = True
        if self._solved:
            self._set_warm()

    def _set_warm(self) -> None:
        from proxsuite import proxqp

        self._qp.settings.initial_guess = proxqp.InitialGuess.WARM_START_WITH_PREVIOUS_RESULT

    def solve(self) -> QpResult:
        """Solve the current problem."""
        t0 = time.perf_counter()
        self._qp.solve()
        solve_s = time.perf_counter() - t0
        r = self._qp.results
        res = QpResult(
            x=np.array(r.x, dtype=float), y=np.array(r.y, dtype=float),
            z=np.array(r.z, dtype=float), status=str(r.info.status).split(".")[-1],
            iterations=int(r.info.iter), setup_time_s=self._setup_s, solve_time_s=solve_s,
            objective=float(r.info.objValue), primal_residual=float(r.info.pri_res),
            dual_residual=float(r.info.dua_res))
        self._setup_s = 0.0
        if self._warm and not self._solved:
            self._set_warm()
        self._solved = True
        for hook in list(_RECORDERS.hooks):
            hook(self, res)
        return res


def solve_qp(problem: QpProblem, backend: str = "dense",
             settings: QpSettings | None = None) -> QpResult:
    """Build and solve ``problem`` once."""
    return QpSolver(problem, backend, settings).solve()


def raise_for_status(result: QpResult, problem: str, error: type[SolverError] = SolverError,
                     detail: str = "") -> QpResult:
    """``result`` if solved with a finite solution, else ``error(problem, status, detail)``."""
    if result.status != SOLVED:
        raise error(problem, result.status, detail)
    if not np.all(np.isfinite(result.x)):
        raise error(problem, "nan", "non-finite solution")
    return result
