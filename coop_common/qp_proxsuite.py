"""ProxSuite backend of the QP layer: a persistent dense or sparse ProxQP, warm-startable."""

from __future__ import annotations

from dataclasses import fields

import numpy as np
import scipy.sparse as sp

from coop_common.qp_data import QpProblem, QpSettings, finite_bounds


class ProxSuiteBackend:
    """ProxQP (``sparse`` True: ``proxqp.sparse``, else ``proxqp.dense``) built once."""

    def __init__(self, problem: QpProblem, settings: QpSettings, sparse: bool,
                 compute_preconditioner: bool | None = None) -> None:
        from proxsuite import proxqp

        self.sparse = sparse
        self._proxqp = proxqp
        n, n_eq, n_in = problem.n, problem.n_eq, problem.n_in
        kind = proxqp.sparse if sparse else proxqp.dense
        self.qp = kind.QP(n, n_eq, n_in, problem.has_box) if problem.has_box \
            else kind.QP(n, n_eq, n_in)
        self.configure(settings)
        self.qp.settings.verbose = False
        kw = {} if compute_preconditioner is None else \
            {"compute_preconditioner": compute_preconditioner}
        self.qp.init(*self._args(problem), **kw)
        self.results = self.qp.results

    def configure(self, settings: QpSettings) -> None:
        for f in fields(settings):
            value = getattr(settings, f.name)
            if value is not None:
                setattr(self.qp.settings, f.name, value)

    def _matrix(self, M):
        if M is None:
            return None
        if self.sparse:
            return sp.csc_matrix(M)
        return M.toarray() if sp.issparse(M) else M

    def _args(self, p: QpProblem) -> tuple:
        n_in = p.n_in
        args: tuple = (self._matrix(p.H), p.g, self._matrix(p.A), p.b, self._matrix(p.C),
                       finite_bounds(p.l, n_in, -1.0) if n_in else None,
                       finite_bounds(p.u, n_in, 1.0) if n_in else None)
        if p.has_box:
            args += (finite_bounds(p.lb, p.n, -1.0), finite_bounds(p.ub, p.n, 1.0))
        return args

    def update(self, problem: QpProblem, update_preconditioner: bool | None) -> None:
        kw = {} if update_preconditioner is None else \
            {"update_preconditioner": update_preconditioner}
        self.qp.update(*self._args(problem), **kw)

    def update_values(self, values: dict, update_preconditioner: bool | None) -> None:
        """ProxSuite's in-place update; ``None`` entries stay as they are."""
        v = values
        kw = {} if update_preconditioner is None else \
            {"update_preconditioner": update_preconditioner}
        if "lb" in v:  # the box: ProxSuite's dense overload with (l_box, u_box)
            self.qp.update(v.get("H"), v.get("g"), v.get("A"), v.get("b"), v.get("C"),
                           v.get("l"), v.get("u"), v["lb"], v["ub"], **kw)
        else:  # the sparse backend has no box overload: keywords of the given values only
            self.qp.update(**{k: x for k, x in v.items() if x is not None}, **kw)

    def warm_start(self) -> None:
        self.qp.settings.initial_guess = \
            self._proxqp.InitialGuess.WARM_START_WITH_PREVIOUS_RESULT

    def solve(self) -> tuple:
        """(x, y, z, status, iterations, objective, primal residual, dual residual)."""
        self.qp.solve()
        r, info = self.results, self.results.info
        return (np.array(r.x), np.array(r.y), np.array(r.z), info.status.name, info.iter,
                info.objValue, info.pri_res, info.dua_res)
