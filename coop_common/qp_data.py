"""Data of the QP layer: the problem, the settings, the result, the solvers' statuses.

Statuses are kept exactly as the backend reports them, prefixed by its name (ProxSuite's
``"PROXQP_SOLVED"``, ``"PROXQP_MAX_ITER_REACHED"``, ...; DAQP's exit flags as
:data:`DAQP_STATUSES`); :attr:`QpResult.ok` holds for :data:`SOLVED_STATUSES` only.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

#: ProxSuite's infinity: bounds beyond it (and +-inf, NaN) are sent as +-INF
INF = 1e20
#: the ProxSuite status of a solved problem
SOLVED = "PROXQP_SOLVED"
STATUSES = ("PROXQP_SOLVED", "PROXQP_MAX_ITER_REACHED", "PROXQP_PRIMAL_INFEASIBLE",
            "PROXQP_DUAL_INFEASIBLE", "PROXQP_SOLVED_CLOSEST_PRIMAL_FEASIBLE", "PROXQP_NOT_RUN")
#: DAQP exit flags -> statuses
DAQP_STATUSES = {1: "DAQP_SOLVED", 2: "DAQP_SOFT_OPTIMAL", -1: "DAQP_PRIMAL_INFEASIBLE",
                 -2: "DAQP_CYCLING", -3: "DAQP_DUAL_INFEASIBLE", -4: "DAQP_MAX_ITER_REACHED",
                 -5: "DAQP_NONCONVEX", -6: "DAQP_OVERDETERMINED_INITIAL_ACTIVE_SET"}
#: the statuses of a solved problem, one per backend
SOLVED_STATUSES = frozenset({SOLVED, "DAQP_SOLVED"})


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
    """Solver settings; ``None`` keeps the backend's default (DAQP reads ``eps_abs`` as its
    primal tolerance and ``max_iter`` as its iteration limit)."""

    eps_abs: float | None = None
    eps_rel: float | None = None
    max_iter: int | None = None
    max_iter_in: int | None = None
    eps_primal_inf: float | None = None
    eps_dual_inf: float | None = None
    primal_infeasibility_solving: bool | None = None
    check_duality_gap: bool | None = None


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
        return self.status in SOLVED_STATUSES

    @property
    def solve_ms(self) -> float:
        """Setup + solve [ms]."""
        return 1e3 * (self.setup_time_s + self.solve_time_s)


def finite_bounds(v, m: int, sign: float) -> np.ndarray:
    """Bounds with +-inf and NaN (or ``None``: no bound) sent as +-:data:`INF`."""
    if v is None:
        return np.full(m, sign * INF)
    v = np.asarray(v, dtype=float)
    return np.where(np.isfinite(v), v, sign * INF)
