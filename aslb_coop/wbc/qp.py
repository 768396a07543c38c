"""The cooperative whole-body QP of any split, solved at control rate (one mechanism for every
robot; the variables are those of :class:`~aslb_coop.wbc.layout.WbcLayout`).

Equalities (fixed sparsity, values updated every tick):

* every agent's dynamics (28): ``M_i a_i + h_i = S_i tau + J_C,i' F_i - sum A_e,i' W_e``
  (``A_e`` the consensus rows of edge e: the parent receives ``-W``, the child ``+W``);
* the Laplacian consensus (26) of every edge, ``A a = b``;
* per contact, in stance, acceleration-level no-slip ``J a = -drift - k_d vel``
  (Baumgarte damping k_d [1/s]); in swing, zero force.

Inequalities: the friction pyramid of a point contact, inscribed in the Coulomb circle with a
margin, ``|F_x|, |F_y| <= (1 - margin) mu F_z / sqrt(2)`` (54)-(55); the contact wrench cone
of a rectangular sole (Caron, Pham & Nakamura 2015: friction, CoP inside the sole, yaw
torque); normal force bounds ``f_min <= F_z <= f_max`` in stance; torque limits.

Cost: ``sum_k w_k |J_k x - r_k|^2`` over :class:`Task` rows plus a diagonal regularisation
per variable group. Sparse ProxSuite through :mod:`coop_common.qp`, warm-started.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from aslb_coop.errors import InputError
from aslb_coop.wbc.layout import WbcLayout
from aslb_coop.wbc.terms import ModelTerms
from coop_common.qp import QpProblem, QpSettings, QpSolver


@dataclass
class Task:
    """One weighted least-squares task ``w |J x - r|^2``: J (m, n), r (m,), w [-]."""

    J: np.ndarray
    r: np.ndarray
    w: float | np.ndarray


@dataclass
class WbcSettings:
    """mu [-], margin [-] on the pyramid, f_min/f_max [N], tau_max [N m] (one bound, or one per
    torque), kd_slip [1/s], eps [-] ProxSuite absolute tolerance, reg_* [-] diagonal
    regularisation of the accelerations, wrenches, contact forces and torques."""

    mu: float = 0.7
    margin: float = 0.2
    f_min: float = 1.0
    f_max: float = 200.0
    tau_max: float | np.ndarray = 12.0
    kd_slip: float = 20.0
    eps: float = 1e-8
    max_iter: int = 200
    reg_a: float = 1e-6
    reg_w: float = 1e-7
    reg_f: float = 1e-5
    reg_tau: float = 1e-4


@dataclass
class WbcSolution:
    """``x`` with named views; status; ``solve_ms`` [ms] (ProxSuite update + solve)."""

    x: np.ndarray
    ok: bool
    status: str
    solve_ms: float
    iterations: int
    layout: WbcLayout

    @property
    def tau(self) -> np.ndarray:
        return self.x[self.layout.tau].copy()

    def force(self, contact: str) -> np.ndarray:
        return self.x[self.layout.force[contact]].copy()

    def accel(self, agent: int) -> np.ndarray:
        return self.x[self.layout.agent[agent]].copy()

    def wrench(self, cut: int) -> np.ndarray:
        return self.x[self.layout.wrench[cut]].copy()


class _Csc:
    """A fixed-structure CSC matrix refilled from dense values (explicit zeros kept)."""

    def __init__(self, mask: np.ndarray) -> None:
        self.shape = mask.shape
        cols, rows = np.nonzero(mask.T)
        indptr = np.zeros(mask.shape[1] + 1, dtype=np.int64)
        np.add.at(indptr, cols + 1, 1)
        self.rows, self.cols = rows, cols
        self.indices, self.indptr = rows.astype(np.int64), np.cumsum(indptr)

    def __call__(self, dense: np.ndarray) -> sp.csc_matrix:
        return sp.csc_matrix((dense[self.rows, self.cols], self.indices, self.indptr),
                             shape=self.shape)


def point_pyramid(mu_inner: float) -> np.ndarray:
    """(5, 3) rows ``C f <= 0`` (4 friction faces) and the normal force row ``f_z``."""
    m = mu_inner
    return np.array([[1, 0, -m], [-1, 0, -m], [0, 1, -m], [0, -1, -m], [0, 0, 1.0]])


def wrench_cone(mu: float, X: float, Y: float) -> np.ndarray:
    """(17, 6) rows ``C w <= 0`` of the contact wrench cone of a rectangular sole of half
    sizes X, Y [m] (Caron, Pham & Nakamura 2015, eq. 15) on ``w = [f; tau]`` in the sole
    frame, then the normal force row ``f_z``: 4 friction faces, 4 CoP rows, 8 yaw rows."""
    rows = [[1, 0, -mu, 0, 0, 0], [-1, 0, -mu, 0, 0, 0], [0, 1, -mu, 0, 0, 0],
            [0, -1, -mu, 0, 0, 0],
            [0, 0, -Y, 1, 0, 0], [0, 0, -Y, -1, 0, 0], [0, 0, -X, 0, 1, 0],
            [0, 0, -X, 0, -1, 0]]
    for s1 in (1, -1):
        for s2 in (1, -1):
            # tau_z >= -mu (X + Y) f_z + |Y f_x - mu tau_x| + |X f_y - mu tau_y|
            rows.append([s1 * Y, s2 * X, -mu * (X + Y), -s1 * mu, -s2 * mu, -1])
            # tau_z <= mu (X + Y) f_z - |Y f_x + mu tau_x| - |X f_y + mu tau_y|
            rows.append([s1 * Y, s2 * X, -mu * (X + Y), s1 * mu, s2 * mu, 1])
    rows.append([0, 0, 1, 0, 0, 0])
    return np.array(rows, dtype=float)


class CooperativeWbc:
    """The QP of one layout, built once (structure), updated and warm-started every tick."""

    def __init__(self, layout: WbcLayout, settings: WbcSettings | None = None) -> None:
        self.layout = lo = layout
        self.s = s = settings or WbcSettings()
        tau_max = np.broadcast_to(np.asarray(s.tau_max, dtype=float), (lo.n_tau,))
        if not (s.mu > 0 and 0 <= s.margin < 1 and np.all(tau_max > 0)):
            raise InputError("whole-body QP needs mu > 0, 0 <= margin < 1, tau_max > 0")
        self.tau_max = tau_max.copy()
        self.S = lo.tau_map()
        self.n_dyn = lo.n_a
        self.n_eq = lo.n_a + 6 * lo.n_cuts + lo.n_force
        self.in_rows = [5 if c.kind == "point" else 17 for c in lo.contacts]
        self.n_in = sum(self.in_rows) + lo.n_tau
        self.eq = _Csc(self._equality_mask())
        hm = np.eye(lo.n, dtype=bool)
        hm[:lo.n_a, :lo.n_a] = True
        f0, f1 = lo.f_start, lo.f_start + lo.n_force
        hm[f0:f1, f0:f1] = True
        self.h_mask = hm
        self.hcsc = _Csc(hm)
        self.incsc = _Csc(self._inequality_mask())
        self.qp_settings = QpSettings(eps_abs=s.eps, eps_rel=0.0, max_iter=s.max_iter,
                                      eps_primal_inf=1e-10, eps_dual_inf=1e-10)
        self.qp: QpSolver | None = None
        self.reg = np.zeros(lo.n)
        self.reg[:lo.n_a] = s.reg_a
        self.reg[lo.n_a:f0] = s.reg_w
        self.reg[f0:f1] = s.reg_f
        self.reg[lo.tau] = s.reg_tau
        mu = (1.0 - s.margin) * s.mu
        self.cones = [point_pyramid(mu / np.sqrt(2.0)) if c.kind == "point"
                      else wrench_cone(mu, c.half_length, c.half_width) for c in lo.contacts]

    # ------------------------------------------------------------------ structure
    def _equality_mask(self) -> np.ndarray:
        lo = self.layout
        m = np.zeros((self.n_eq, lo.n), dtype=bool)
        for sl in lo.agent:
            m[sl, sl] = True
        r0 = lo.n_a
        for e, (pa, ch) in enumerate(lo.cuts):
            w = lo.wrench[e]
            m[lo.agent[pa], w] = True
            m[lo.agent[ch].start:lo.agent[ch].start + 6, w] = True
            rows = slice(r0 + 6 * e, r0 + 6 * e + 6)
            m[rows, lo.agent[pa]] = True
            m[rows, lo.agent[ch].start:lo.agent[ch].start + 6] = True
        r = r0 + 6 * lo.n_cuts
        for c, k in zip(lo.contacts, lo.contact_agent, strict=True):
            f = lo.force[c.name]
            m[lo.agent[k], f] = True
            m[r:r + c.dim, lo.agent[k]] = True
            m[r:r + c.dim, f] = np.eye(c.dim, dtype=bool)
            r += c.dim
        m[:lo.n_a, lo.tau] = self.S != 0
        return m

    def _inequality_mask(self) -> np.ndarray:
        lo = self.layout
        m = np.zeros((self.n_in, lo.n), dtype=bool)
        r = 0
        for c, n in zip(lo.contacts, self.in_rows, strict=True):
            m[r:r + n, lo.force[c.name]] = True
            r += n
        m[r:, lo.tau] = np.eye(lo.n_tau, dtype=bool)
        return m

    # ------------------------------------------------------------------ values
    def dynamics_equalities(self, terms: ModelTerms) -> tuple[np.ndarray, np.ndarray]:
        """Rows of the agents' dynamics (28) and the consensus (26): dense and rhs."""
        lo = self.layout
        nd, nc = lo.n_a, 6 * lo.n_cuts
        A = np.zeros((nd + nc, lo.n))
        b = np.zeros(nd + nc)
        for k, sl in enumerate(lo.agent):
            A[sl, sl] = terms.M[k]
            b[sl] = -terms.h[k]
        A[:nd, lo.n_a:lo.n_a + nc] = terms.consensus_A.T
        for c, k in zip(terms.contacts, lo.contact_agent, strict=True):
            A[lo.agent[k], lo.force[c.name]] = -c.J.T
        A[:nd, lo.tau] = -self.S
        A[nd:, :lo.n_a] = terms.consensus_A
        b[nd:] = terms.consensus_b
        return A, b

    def equalities(self, terms: ModelTerms, stance: dict[str, bool]):
        lo = self.layout
        A = np.zeros((self.n_eq, lo.n))
        b = np.zeros(self.n_eq)
        r = lo.n_a + 6 * lo.n_cuts
        A[:r], b[:r] = self.dynamics_equalities(terms)
        for c, k in zip(terms.contacts, lo.contact_agent, strict=True):
            if stance[c.name]:
                A[r:r + c.dim, lo.agent[k]] = c.J
                b[r:r + c.dim] = -c.drift - self.s.kd_slip * c.vel
            else:
                A[r:r + c.dim, lo.force[c.name]] = np.eye(c.dim)
            r += c.dim
        return A, b

    def inequalities(self, stance: dict[str, bool], f_max: dict[str, float] | None = None):
        """Friction cones, normal-force bounds, torque bounds: (C, l, u)."""
        lo, s = self.layout, self.s
        C = np.zeros((self.n_in, lo.n))
        low = np.full(self.n_in, -1e20)
        up = np.zeros(self.n_in)
        r = 0
        for c, cone, n in zip(lo.contacts, self.cones, self.in_rows, strict=True):
            C[r:r + n, lo.force[c.name]] = cone
            fm = s.f_max if f_max is None else f_max.get(c.name, s.f_max)
            on = stance[c.name]
            low[r + n - 1] = s.f_min if on else 0.0
            up[r + n - 1] = max(fm, low[r + n - 1]) if on else 0.0
            r += n
        C[r:, lo.tau] = np.eye(lo.n_tau)
        low[r:], up[r:] = -self.tau_max, self.tau_max
        return C, low, up

    def cost(self, tasks: list[Task]) -> tuple[np.ndarray, np.ndarray]:
        H = np.diag(self.reg.copy())
        g = np.zeros(self.layout.n)
        if tasks:  # one stacked product: sum_k J_k' W_k J_k = J' W J
            J = np.vstack([t.J for t in tasks])
            r = np.concatenate([t.r for t in tasks])
            w = np.concatenate([np.broadcast_to(np.asarray(t.w, dtype=float), t.r.shape)
                                for t in tasks])
            Jw = J * w[:, None]
            H += Jw.T @ J
            g -= Jw.T @ r
        if np.any(H[~self.h_mask] != 0.0):
            raise InputError("a whole-body task couples accelerations with forces, wrenches "
                             "or torques; tasks act on accelerations, or on forces alone")
        return H, g

    # ------------------------------------------------------------------ solve
    def solve(self, terms: ModelTerms, stance: dict[str, bool], tasks: list[Task],
              f_max: dict[str, float] | None = None) -> WbcSolution:
        """One tick: update values, warm-start, solve."""
        H, g = self.cost(tasks)
        A, b = self.equalities(terms, stance)
        C, lo, hi = self.inequalities(stance, f_max)
        t0 = time.perf_counter()
        Hs, As, Cs = self.hcsc(H), self.eq(A), self.incsc(C)
        if self.qp is None:
            self.qp = self._build(Hs, g, As, b, Cs, lo, hi)
        else:
            self.qp.update_values(H=Hs, g=g, A=As, b=b, C=Cs, l=lo, u=hi,
                                  update_preconditioner=True)
        res = self.qp.solve()
        if not res.ok:  # a stale warm start can stall the solver: one cold restart
            self.qp = self._build(Hs, g, As, b, Cs, lo, hi)
            res = self.qp.solve()
        ms = 1e3 * (time.perf_counter() - t0)
        ok = res.ok and bool(np.all(np.isfinite(res.x)))
        return WbcSolution(res.x, ok, res.status, ms, int(res.iterations), self.layout)

    def _build(self, H, g, A, b, C, lo, hi) -> QpSolver:
        qp = QpSolver(QpProblem(H, g, A, b, C, lo, hi, name="whole-body QP"), "sparse",
                      self.qp_settings)
        qp.warm_start()
        return qp


__all__ = ["CooperativeWbc", "Task", "WbcSettings", "WbcSolution", "point_pyramid",
           "wrench_cone"]
