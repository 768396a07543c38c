"""Coupled forward dynamics of a split: all agents' eq. (28) + graph consensus as ONE QP.

Gauss's principle of least constraint on the stacked agent accelerations ``x = col{a_i}``::

    min_x  1/2 x^T H x + g^T x    H = diag{M_i}, g = col{h_i - tau_i}, h_i = C_i v_i + G_i - J^T f
    s.t.   A x = b                 acceleration-level Laplacian consensus of eq. (26)

For each link (parent node p, child node c, weight w) the consensus row block is
``sqrt(w) (acc_p - acc_c) = 0`` with ``acc_p = J_p a_parent + dJ_p v_parent`` (LOCAL spatial
acceleration of the parent-side node frame, drift from the relative motion) and ``acc_c = a_ff``
(the child's free-flyer acceleration).  Velocity consensus holds by construction of the agent
states (:meth:`CoopSplit.lumped_to_agents`); its residual is reported.

KKT: ``H x + g + A^T y = 0``.  The interface wrench of a cut, ``W = sqrt(w) y`` (6-vector
``[force N; torque N m]``), is the wrench the PARENT applies on the CHILD, expressed in the
interface frame (LOCAL, at the cut joint's placement on the parent body); the parent receives
``-W`` (action = minus reaction), i.e. eq. (28)'s ``J_A^T W_A`` terms with opposite signs.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
import pinocchio as pin
import scipy.sparse as sp

from aslb_coop.core.coupled_assembly import CoupledAssembly, csc_pattern
from aslb_coop.core.graph import CoopGraph
from aslb_coop.core.split import CoopSplit
from aslb_coop.errors import InputError, SolverError
from coop_common.qp import QpProblem, QpSettings, QpSolver


class SplitLike(Protocol):
    """What :class:`CoupledSolver` needs of a split: agents (``nv``, ``model``/``data`` of a
    parent, ``mass_pattern``, ``mass_matrix``, ``bias``), cuts, graph and the lumped maps.
    :class:`CoopSplit` is one; the ASLB's reduced split another."""

    agents: list[Any]
    cuts: list[Any]
    graph: CoopGraph

    @property
    def lumped_nq(self) -> int: ...

    @property
    def lumped_nv(self) -> int: ...

    def lumped_to_agents(self, q: np.ndarray, v: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
        ...

    def scatter_tangent(self, x: np.ndarray) -> list[np.ndarray]: ...

    def scatter_fext(self, fext: Any) -> Any: ...

    def gather_tangent(self, xs: list[np.ndarray]) -> np.ndarray: ...


METHODS = ("proxqp_sparse", "proxqp_dense", "kkt_sparse", "kkt_dense")


@dataclass
class CoupledDynamics:
    """Result of :func:`coupled_forward_dynamics`."""

    a: np.ndarray  # lumped ddq [m/s^2, rad/s^2]
    agent_accels: list[np.ndarray]  # per agent (free-flyer dofs first where present)
    wrenches: list[np.ndarray]  # per cut (split.cuts order): parent-on-child, interface frame
    solve_ms: float  # wall time of the solver call only [ms]
    status: str
    method: str
    consensus_residual: float  # max |A x - b| (acceleration level)
    velocity_residual: float  # max velocity-consensus mismatch at linked nodes [m/s, rad/s]


class _Pattern:
    """A fixed CSC sparsity pattern filled from a value vector in COO order."""

    def __init__(self, rows: np.ndarray, cols: np.ndarray, shape: tuple[int, int]) -> None:
        self.csc, where = csc_pattern(rows, cols, shape)
        self.perm = np.argsort(where)

    def fill(self, values: np.ndarray) -> sp.csc_matrix:
        self.csc.data[:] = values[self.perm]
        return self.csc


class _Fixed:
    """A CSC matrix whose values are written in place elsewhere (``.csc`` as :class:`_Pattern`)."""

    def __init__(self, csc: sp.csc_matrix) -> None:
        self.csc = csc


class CoupledSolver:
    """Build-then-solve: the QP structure of one split is built once (fixed CSC patterns, see
    :mod:`aslb_coop.core.coupled_assembly`), values written in place per state."""

    def __init__(self, split: SplitLike, method: str = "proxqp_sparse", eps: float = 1e-12):
        if method not in METHODS:
            raise InputError(f"unknown coupled-dynamics method '{method}' (choose {METHODS})")
        self.split, self.method, self.eps = split, method, eps
        self.off = np.cumsum([0] + [a.nv for a in split.agents])
        self.n = int(self.off[-1])
        self.neq = 6 * len(split.cuts)
        w = {(i, j): wt for i, j, wt in split.graph.links()}
        self.scale = [np.sqrt(w[(min(c.parent_node, c.child_node), max(c.parent_node,
                                                                         c.child_node))])
                      for c in split.cuts]
        self._sizes = (split.lumped_nq, split.lumped_nv, split.lumped_nv)
        self._y_scale = np.repeat(np.asarray(self.scale, dtype=float), 6)  # y -> wrenches
        self.assembly = CoupledAssembly(split, self.off, self.scale)
        self.H, self.A = _Fixed(self.assembly.H), _Fixed(self.assembly.A)
        self._a_col = np.repeat(np.arange(self.n), np.diff(self.A.csc.indptr))  # entry -> column
        self._qp: QpSolver | None = None
        self._problem: QpProblem | None = None
        hc, ac = self.H.csc.tocoo(), self.A.csc.tocoo()  # csc data order
        n = self.n
        self.KKT = _Pattern(np.concatenate([hc.row, ac.row + n, ac.col]),
                            np.concatenate([hc.col, ac.col, ac.row + n]),
                            (n + self.neq, n + self.neq))
        self._kkt_data = np.zeros(hc.nnz + 2 * ac.nnz)
        self._rhs = np.zeros(n + self.neq)

    # ----------------------------------------------------------------- assembly
    def _check(self, q, v, tau):
        """(q, v, tau) as flat float arrays; InputError on a wrong size or a non-finite entry."""
        out = [x if type(x) is np.ndarray and x.ndim == 1 and x.dtype == np.float64
               else np.asarray(x, dtype=float).ravel() for x in (q, v, tau)]
        for nm, x, n in zip(("q", "v", "tau"), out, self._sizes, strict=True):
            if x.shape != (n,):
                raise InputError(f"{nm} has size {x.size}, expected {n}")
        if not (np.isfinite(out[0]).all() and np.isfinite(out[1]).all()
                and np.isfinite(out[2]).all()):
            bad = next(nm for nm, x in zip(("q", "v", "tau"), out, strict=True)
                       if not np.isfinite(x).all())
            raise InputError(f"{bad} contains NaN or inf")
        return out

    def assemble(self, q, v, tau, fext=None):
        """Values of (H, g, A, b) at a lumped state; also the agent states. H, A (CSC) and g, b
        are the solver's own arrays, overwritten by the next call."""
        q, v, tau = self._check(q, v, tau)
        states = self.assembly.fill(q, v, tau, self.split.scatter_fext(fext))
        return self.H.csc, self.assembly.g, self.A.csc, self.assembly.b, states

    # ----------------------------------------------------------------- solve
    def _solve(self, H, g, A, b):
        n, neq = self.n, self.neq
        if n == 0:  # nothing moves (fixed base without joints)
            return np.zeros(0), np.zeros(neq), "solved"
        if self.method == "kkt_dense":
            kkt = np.block([[H.toarray(), A.toarray().T], [A.toarray(), np.zeros((neq, neq))]])
            sol = np.linalg.solve(kkt, np.concatenate([-g, b]))
            return sol[:n], sol[n:], "solved"
        if self.method == "kkt_sparse":
            from scipy.sparse.linalg import splu

            d, nh, na = self._kkt_data, H.nnz, A.nnz
            d[:nh], d[nh:nh + na], d[nh + na:] = H.data, A.data, A.data
            np.negative(g, out=self._rhs[:n])
            self._rhs[n:] = b
            sol = splu(self.KKT.fill(d)).solve(self._rhs)
            return sol[:n], sol[n:], "solved"
        if self._problem is None:  # H, g, A, b: the assembly's arrays, refilled in place
            self._problem = QpProblem(H, g, A, b, name="coupled dynamics QP")
        problem = self._problem
        if self._qp is None:
            backend = "dense" if self.method == "proxqp_dense" else "sparse"
            self._qp = QpSolver(problem, backend,
                                QpSettings(eps_abs=self.eps, eps_rel=0.0, max_iter=1000))
        elif self._qp.backend == "sparse":  # same CSC arrays, new values: sent as they are
            self._qp.update_values(H=H, g=g, A=A, b=b)
        else:
            self._qp.update(problem)
        res = self._qp.solve()
        if not res.ok:
            raise SolverError("coupled dynamics QP", res.status,
                              f"{res.iterations} iterations, eps_abs {self.eps:g}")
        return res.x, res.y, res.status

    def solve(self, q, v, tau, fext=None) -> CoupledDynamics:
        """Coupled forward dynamics at lumped state (q, v) and lumped torque ``tau`` [N m]."""
        H, g, A, b, states = self.assemble(q, v, tau, fext)
        t0 = time.perf_counter()
        x, y, status = self._solve(H, g, A, b)
        ms = 1e3 * (time.perf_counter() - t0)
        if not (np.isfinite(x).all() and np.isfinite(y).all()):
            raise SolverError("coupled dynamics QP", "nan", "non-finite solution")
        accels = [x[self.off[k]:self.off[k + 1]] for k in range(len(self.split.agents))]
        w_all = y * self._y_scale
        wrenches = [w_all[6 * k:6 * k + 6] for k in range(len(self.split.cuts))]
        cres = self._consensus_residual(A, x, b)
        return CoupledDynamics(
            a=self.assembly.gather(x, accels), agent_accels=accels, wrenches=wrenches,
            solve_ms=ms, status=status, method=self.method, consensus_residual=cres,
            velocity_residual=self.velocity_residual(states) if math.isnan(
                self.assembly.velocity_mismatch) else self.assembly.velocity_mismatch,
        )

    def _consensus_residual(self, A: sp.csc_matrix, x: np.ndarray, b: np.ndarray) -> float:
        """max |A x - b|, with A x summed in CSC order (the same numbers as ``A @ x``)."""
        if not self.neq:
            return 0.0
        ax = np.zeros(self.neq)
        np.add.at(ax, A.indices, A.data * x[self._a_col])
        return float(np.abs(ax - b).max())

    def velocity_residual(self, states) -> float:
        """max |J_p v_parent - v_ff| over the cuts (velocity consensus)."""
        worst = 0.0
        for cut in self.split.cuts:
            pa = self.split.agents[cut.parent_agent]
            qp_, vp_ = states[cut.parent_agent]
            vel = np.zeros(6)
            if pa.nv > 0:
                pin.forwardKinematics(pa.model, pa.data, qp_, vp_)
                vel = pin.getFrameVelocity(pa.model, pa.data, cut.parent_frame, pin.LOCAL).vector
            worst = max(worst, float(np.max(np.abs(vel - states[cut.child_agent][1][:6]))))
        return worst


def coupled_forward_dynamics(split: CoopSplit, q, v, tau, fext=None,
                             method: str = "proxqp_sparse") -> CoupledDynamics:
    """Lumped ddq, agent accelerations and interface wrenches from the cooperative QP.

    The solver (and its sparsity structure) is cached on the split per method.
    """
    cache = split.__dict__.setdefault("_coupled_solvers", {})
    if method not in cache:
        cache[method] = CoupledSolver(split, method)
    return cache[method].solve(q, v, tau, fext)
