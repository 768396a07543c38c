"""The QP layer: problem data, a persistent solver behind one API, a result record.

Build-then-solve, in the style of qpsolvers' ``Problem``/``Solution``::

    min_x 1/2 x'Hx + g'x   s.t.   A x = b,   l <= C x <= u,   lb <= x <= ub

``QpSolver(problem, backend)`` builds the backend's solver once: ProxSuite's ``"dense"`` or
``"sparse"`` ProxQP, or ``"daqp"`` (dual active set, small dense QPs).  :meth:`QpSolver.update`
changes values from a new same-sized problem; :meth:`QpSolver.update_values` changes some values
in place without building one (the hot path of the controllers); :meth:`QpSolver.solve` solves,
warm-started from the previous result once :meth:`QpSolver.warm_start` has been called.
:func:`solve_qp` is build + solve.  Statuses are the backends' own (:mod:`coop_common.qp_data`);
:func:`raise_for_status` turns a failure into the caller's
:class:`~coop_common.errors.SolverError` subclass.

Every solve is reported to the recorders of :func:`recording` (used by the benchmarks to
re-solve the problems a planner posed with other backends).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from coop_common.errors import SolverError
from coop_common.qp_daqp import DaqpBackend
from coop_common.qp_data import (
    DAQP_STATUSES,
    INF,
    SOLVED,
    SOLVED_STATUSES,
    STATUSES,
    QpProblem,
    QpResult,
    QpSettings,
)
from coop_common.qp_proxsuite import ProxSuiteBackend

__all__ = ["BACKENDS", "DAQP_STATUSES", "INF", "SOLVED", "SOLVED_STATUSES", "STATUSES",
           "QpProblem", "QpResult", "QpSettings", "QpSolver", "raise_for_status", "recording",
           "solve_qp"]

BACKENDS = ("dense", "sparse", "daqp")
VALUE_NAMES = ("H", "g", "A", "b", "C", "l", "u", "lb", "ub")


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


class QpSolver:
    """A persistent QP solver (``backend`` one of :data:`BACKENDS`) built once from a problem."""

    def __init__(self, problem: QpProblem, backend: str = "dense",
                 settings: QpSettings | None = None, *,
                 compute_preconditioner: bool | None = None) -> None:
        if backend not in BACKENDS:
            raise ValueError(f"unknown QP backend '{backend}' (one of {', '.join(BACKENDS)})")
        self.backend = backend
        self.settings = settings or QpSettings()
        self.problem = problem
        self._warm = self._solved = False
        t0 = time.perf_counter()
        self._impl: ProxSuiteBackend | DaqpBackend = (
            DaqpBackend(problem, self.settings) if backend == "daqp" else
            ProxSuiteBackend(problem, self.settings, backend == "sparse", compute_preconditioner))
        self._setup_s = time.perf_counter() - t0

    def update(self, problem: QpProblem, *, update_preconditioner: bool | None = None) -> None:
        """New values of the same-sized problem (ProxSuite's default preconditioner update
        unless ``update_preconditioner`` is given)."""
        t0 = time.perf_counter()
        self.problem = problem
        self._impl.update(problem, update_preconditioner)
        self._setup_s = time.perf_counter() - t0

    def update_values(self, *, update_preconditioner: bool | None = None, **values) -> None:
        """Change the given entries of (H, g, A, b, C, l, u, lb, ub) in place; the others stay.

        Bounds come in pairs (``l`` with ``u``, ``lb`` with ``ub``: ProxSuite replaces a pair
        as a whole). No other checks and no copies where the backend can avoid them: dense
        arrays of the built sizes, bounds finite or +-:data:`INF` (the caller's buffers may be
        reused afterwards).
        """
        t0 = time.perf_counter()
        if ("l" in values) != ("u" in values) or ("lb" in values) != ("ub" in values):
            raise ValueError("QP bounds are updated in pairs: l with u, lb with ub")
        self._impl.update_values(values, update_preconditioner)
        if _RECORDERS.hooks:  # keep a snapshot for the recorders only
            unknown = set(values) - set(VALUE_NAMES)
            if unknown:
                raise ValueError(f"unknown QP values {sorted(unknown)}")
            snapshot: dict[str, Any] = {k: v.copy() if hasattr(v, "copy") else np.array(v)
                                        for k, v in values.items() if v is not None}
            self.problem = replace(self.problem, **snapshot)
        self._setup_s = time.perf_counter() - t0

    def configure(self, **settings) -> None:
        """Change settings (fields of :class:`QpSettings`) of the built solver."""
        self.settings = replace(self.settings, **settings)
        self._impl.configure(self.settings)

    def warm_start(self) -> None:
        """Start every later solve from the previous result (ProxSuite: from the second solve
        on, it needs a previous result first; DAQP: the previous active set)."""
        self._warm = True
        if self._solved or self.backend == "daqp":
            self._impl.warm_start()

    def solve(self) -> QpResult:
        """Solve the current problem."""
        t0 = time.perf_counter()
        x, y, z, status, it, obj, pri, dua = self._impl.solve()
        res = QpResult(x, y, z, status, it, self._setup_s, time.perf_counter() - t0, obj, pri,
                       dua)
        self._setup_s = 0.0
        if self._warm and not self._solved:
            self._impl.warm_start()
        self._solved = True
        if _RECORDERS.hooks:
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
    if not result.ok:
        raise error(problem, result.status, detail)
    if not np.all(np.isfinite(result.x)):
        raise error(problem, "nan", "non-finite solution")
    return result
