"""DAQP backend of the QP layer: a dual active-set solver for small dense QPs.

DAQP takes ``blower <= [x; A x] <= bupper`` with the simple bounds first; equalities are rows
with sense ``ACTIVE | IMMUTABLE``. A warm start passes the previous solution's active set (the
nonzero multipliers) as the next solve's initial working set; a failure clears it.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from coop_common.qp_data import DAQP_STATUSES, QpProblem, QpSettings, finite_bounds

ACTIVE, IMMUTABLE = 1, 4


def _dense(M) -> np.ndarray:
    return np.ascontiguousarray(M.toarray() if sp.issparse(M) else M, dtype=float)


class DaqpBackend:
    """Buffers of one DAQP problem (``[box; A; C]``), updated in place between solves."""

    def __init__(self, problem: QpProblem, settings: QpSettings) -> None:
        import daqp

        self._solve = daqp.solve
        self.n, self.n_eq, self.n_in = problem.n, problem.n_eq, problem.n_in
        self.nb = problem.n if problem.has_box else 0
        self.kw: dict = {}
        self.configure(settings)
        nb, ne, ni = self.nb, self.n_eq, self.n_in
        self.bu = np.empty(nb + ne + ni)
        self.bl = np.empty(nb + ne + ni)
        self.sense = np.zeros(nb + ne + ni, dtype=np.intc)
        self.sense[nb:nb + ne] = ACTIVE | IMMUTABLE
        self.rows = np.zeros((ne + ni, self.n))
        self.warm = False
        self.H = self.g = None
        self.update(problem, None)

    def configure(self, settings: QpSettings) -> None:
        """DAQP's primal tolerance and iteration limit from ``eps_abs`` and ``max_iter``."""
        self.kw = {}
        if settings.eps_abs is not None:
            self.kw["primal_tol"] = settings.eps_abs
        if settings.max_iter is not None:
            self.kw["iter_limit"] = settings.max_iter

    def update(self, p: QpProblem, update_preconditioner: bool | None = None) -> None:
        nb, ne = self.nb, self.n_eq
        values: dict[str, np.ndarray | None] = {"H": _dense(p.H),
                                                "g": np.asarray(p.g, dtype=float)}
        if ne:
            values.update(A=_dense(p.A), b=p.b)
        if self.n_in:
            values.update(C=_dense(p.C), l=finite_bounds(p.l, self.n_in, -1.0),
                          u=finite_bounds(p.u, self.n_in, 1.0))
        if nb:
            values.update(lb=finite_bounds(p.lb, self.n, -1.0),
                          ub=finite_bounds(p.ub, self.n, 1.0))
        self.update_values(values, None)

    def update_values(self, v: dict, update_preconditioner: bool | None = None) -> None:
        """Copy the given entries into the buffers (a C without equalities is used as is)."""
        nb, ne = self.nb, self.n_eq
        if v.get("H") is not None:
            self.H = v["H"]
        if v.get("g") is not None:
            self.g = v["g"]
        if v.get("A") is not None:
            self.rows[:ne] = v["A"]
        if v.get("b") is not None:
            self.bu[nb:nb + ne] = v["b"]
            self.bl[nb:nb + ne] = v["b"]
        if v.get("C") is not None:
            if ne:
                self.rows[ne:] = v["C"]
            else:
                self.rows = v["C"]
        if v.get("l") is not None:
            self.bl[nb + ne:] = v["l"]
        if v.get("u") is not None:
            self.bu[nb + ne:] = v["u"]
        if v.get("lb") is not None:
            self.bl[:nb] = v["lb"]
        if v.get("ub") is not None:
            self.bu[:nb] = v["ub"]

    def warm_start(self) -> None:
        self.warm = True

    def solve(self) -> tuple:
        """(x, y, z, status, iterations, objective, primal residual, dual residual)."""
        x, fval, flag, info = self._solve(self.H, self.g, self.rows, self.bu, self.bl,
                                          self.sense, **self.kw)
        lam = info["lam"]
        nb, ne = self.nb, self.n_eq
        if self.warm:
            if flag == 1:
                self.sense[:nb] = lam[:nb] != 0.0
                self.sense[nb + ne:] = lam[nb + ne:] != 0.0
            else:
                self.sense[:nb] = 0
                self.sense[nb + ne:] = 0
        y = lam[nb:nb + ne]
        z = np.concatenate([lam[nb + ne:], lam[:nb]])
        return (x, y, z, DAQP_STATUSES.get(int(flag), f"DAQP_EXIT_{int(flag)}"),
                int(info["iterations"]), float(fval), float("nan"), float("nan"))

