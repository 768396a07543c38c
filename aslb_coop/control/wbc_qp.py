"""The cooperative whole-body QP over the paper's three ASLB agents, solved at control rate.

Variables ``x = [a_1 (6), a_2 (9), a_3 (9), W_r (6), W_l (6), F_r (3), F_l (3), tau (6)]``:
agent accelerations (body, right leg, left leg; eq. 28 coordinates of
:mod:`aslb_coop.robots.aslb.agents`), the interface wrenches the body applies on each leg at F_B
([N; N m], F_B axes), the ground forces on the feet (world frame [N]) and the six active
torques [N m] (right th0, th1, th3, left th0, th1, th3).

Constraints (fixed sparsity, values updated every tick):

* agent dynamics (28): ``M_1 a_1 + b_1 = -W_r - W_l`` and, per leg,
  ``M_i a_i + b_i = S tau_i + J_C,i' R' F_i + [I6; 0] W_i``;
* Laplacian consensus (26) on the node accelerations: every node sits at F_B with
  ``J_A = [I6 0]``, so ``a_1 = a_i[:6]`` (zero drift);
* per foot, stance: acceleration-level no-slip ``R J_C,i a_i = -drift_i - k_d v_foot,i``
  (world, with a Baumgarte damping k_d [1/s]); swing: ``F_i = 0``;
* friction pyramid (54)-(55) with a margin, inscribed in the Coulomb circle:
  ``|F_x|, |F_y| <= (1 - margin) mu F_z / sqrt(2)``;
  ``f_min <= F_z <= f_max`` in stance; ``|tau| <= tau_max``.

Cost: ``sum_k w_k |J_k x - r_k|^2`` over the weighted tasks (:class:`Task`) plus a small
diagonal regularisation. Solved by sparse ProxSuite, warm-started from the previous tick.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from aslb_coop.errors import InputError
from coop_common.qp import QpProblem, QpSettings, QpSolver

LEGS = ("right", "left")
A1, A2, A3 = slice(0, 6), slice(6, 15), slice(15, 24)
W = {"right": slice(24, 30), "left": slice(30, 36)}
F = {"right": slice(36, 39), "left": slice(39, 42)}
TAU = {"right": slice(42, 45), "left": slice(45, 48)}
A_LEG = {"right": A2, "left": A3}
NX = 48
N_EQ = 42
N_IN = 16


@dataclass
class WbcInputs:
    """Model terms at the measured state. ``M``/``b``: per agent (1, 2, 3) mass matrix and
    ``C v + G``; ``Jc_world[leg]`` (3 x 9): foot velocity (world) per leg-agent velocity,
    ``= R J_C,i``; ``Jc_body[leg]``: J_C,i (F_B axes); ``drift[leg]`` [m/s^2]: foot
    acceleration at zero agent acceleration (world); ``v_foot``, ``p_foot`` (world);
    ``R``: world <- F_B."""

    M: list[np.ndarray]
    b: list[np.ndarray]
    Jc_world: dict[str, np.ndarray]
    Jc_body: dict[str, np.ndarray]
    drift: dict[str, np.ndarray]
    v_foot: dict[str, np.ndarray]
    p_foot: dict[str, np.ndarray]
    R: np.ndarray


@dataclass
class Task:
    """One weighted least-squares task ``w |J x - r|^2``: J (m, 48), r (m,), w [-]."""

    J: np.ndarray
    r: np.ndarray
    w: float | np.ndarray


@dataclass
class WbcSettings:
    """mu [-], margin [-] on the pyramid, f_min/f_max [N], tau_max [N m], kd_slip [1/s],
    eps [-] ProxSuite absolute tolerance, reg [-] diagonal regularisation per variable group."""

    mu: float = 0.7
    margin: float = 0.2
    f_min: float = 1.0
    f_max: float = 200.0
    tau_max: float = 12.0
    kd_slip: float = 20.0
    eps: float = 1e-8
    max_iter: int = 200
    reg_a: float = 1e-6
    reg_w: float = 1e-7
    reg_f: float = 1e-5
    reg_tau: float = 1e-4


@dataclass
class WbcSolution:
    """x split by name; status; solve_ms [ms] (ProxSuite update + solve)."""

    x: np.ndarray
    ok: bool
    status: str
    solve_ms: float
    iterations: int

    @property
    def tau(self) -> np.ndarray:
        return self.x[42:48].copy()

    def force(self, leg: str) -> np.ndarray:
        return self.x[F[leg]].copy()

    def accel(self, agent: int) -> np.ndarray:
        return self.x[(A1, A2, A3)[agent - 1]].copy()

    def wrench(self, leg: str) -> np.ndarray:
        return self.x[W[leg]].copy()


def _pattern(mat: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """CSC structure of a boolean mask: (rows, cols) in CSC order, indices, indptr."""
    cols, rows = np.nonzero(mat.T)
    indptr = np.zeros(mat.shape[1] + 1, dtype=np.int64)
    np.add.at(indptr, cols + 1, 1)
    return rows, cols, rows.astype(np.int64), np.cumsum(indptr)


class _Csc:
    """A fixed-structure CSC matrix refilled from dense values (explicit zeros kept)."""

    def __init__(self, mask: np.ndarray) -> None:
        self.shape = mask.shape
        self.rows, self.cols, self.indices, self.indptr = _pattern(mask)

    def __call__(self, dense: np.ndarray) -> sp.csc_matrix:
        return sp.csc_matrix((dense[self.rows, self.cols], self.indices, self.indptr),
                             shape=self.shape)


def equality_mask() -> np.ndarray:
    m = np.zeros((N_EQ, NX), dtype=bool)
    m[0:6, A1] = True
    m[0:6, 24:36] = np.tile(np.eye(6, dtype=bool), 2)
    for r0, leg in ((6, "right"), (15, "left")):
        m[r0:r0 + 9, A_LEG[leg]] = True
        m[r0:r0 + 6, W[leg]] = np.eye(6, dtype=bool)
        m[r0:r0 + 9, F[leg]] = True
        m[r0 + 6:r0 + 9, TAU[leg]] = np.eye(3, dtype=bool)
    for r0, leg in ((24, "right"), (30, "left")):
        m[r0:r0 + 6, A1] = np.eye(6, dtype=bool)
        m[r0:r0 + 6, A_LEG[leg].start:A_LEG[leg].start + 6] = np.eye(6, dtype=bool)
    for r0, leg in ((36, "right"), (39, "left")):
        m[r0:r0 + 3, A_LEG[leg]] = True
        m[r0:r0 + 3, F[leg]] = np.eye(3, dtype=bool)
    return m


def dynamics_equalities(inp: WbcInputs) -> tuple[np.ndarray, np.ndarray]:
    """Rows 0..35: agent dynamics (28) and consensus (26), dense (36, 48) and rhs."""
    A = np.zeros((36, NX))
    b = np.zeros(36)
    A[0:6, A1] = inp.M[0]
    A[0:6, W["right"]] = np.eye(6)
    A[0:6, W["left"]] = np.eye(6)
    b[0:6] = -inp.b[0]
    S = np.vstack([np.zeros((6, 3)), np.eye(3)])
    for k, (r0, leg) in enumerate(((6, "right"), (15, "left"))):
        A[r0:r0 + 9, A_LEG[leg]] = inp.M[k + 1]
        A[r0:r0 + 6, W[leg]] = -np.eye(6)
        A[r0:r0 + 9, F[leg]] = -inp.Jc_body[leg].T @ inp.R.T
        A[r0:r0 + 9, TAU[leg]] = -S
        b[r0:r0 + 9] = -inp.b[k + 1]
    for r0, leg in ((24, "right"), (30, "left")):
        A[r0:r0 + 6, A1] = np.eye(6)
        A[r0:r0 + 6, A_LEG[leg].start:A_LEG[leg].start + 6] = -np.eye(6)
    return A, b


class CooperativeWbc:
    """The QP built once (structure), updated and warm-started every tick."""

    def __init__(self, settings: WbcSettings | None = None) -> None:
        self.s = settings or WbcSettings()
        if not (self.s.mu > 0 and 0 <= self.s.margin < 1 and self.s.tau_max > 0):
            raise InputError("whole-body QP needs mu > 0, 0 <= margin < 1, tau_max > 0")
        self.eq = _Csc(equality_mask())
        hm = np.eye(NX, dtype=bool)
        hm[0:24, 0:24] = True
        self.hcsc = _Csc(hm)
        cm = np.zeros((N_IN, NX), dtype=bool)
        for i, leg in enumerate(LEGS):
            cm[5 * i:5 * i + 5, F[leg]] = True
        cm[10:16, 42:48] = np.eye(6, dtype=bool)
        self.incsc = _Csc(cm)
        self.qp_settings = QpSettings(eps_abs=self.s.eps, eps_rel=0.0, max_iter=self.s.max_iter,
                                      eps_primal_inf=1e-10, eps_dual_inf=1e-10)
        self.qp: QpSolver | None = None
        self.reg = np.zeros(NX)
        self.reg[0:24] = self.s.reg_a
        self.reg[24:36] = self.s.reg_w
        self.reg[36:42] = self.s.reg_f
        self.reg[42:48] = self.s.reg_tau

    def inequalities(self, stance: dict[str, bool], f_max: dict[str, float] | None = None):
        """Friction pyramid (54)-(55) with margin, normal-force bounds, torque bounds."""
        # inner pyramid: |F_x|, |F_y| <= mu' F_z with mu' = (1 - margin) mu / sqrt(2) keeps the
        # tangential force inside the Coulomb circle too
        mu = (1.0 - self.s.margin) * self.s.mu / np.sqrt(2.0)
        C = np.zeros((N_IN, NX))
        lo = np.full(N_IN, -1e20)
        hi = np.zeros(N_IN)
        pyr = np.array([[1, 0, -mu], [-1, 0, -mu], [0, 1, -mu], [0, -1, -mu], [0, 0, 1]])
        for i, leg in enumerate(LEGS):
            C[5 * i:5 * i + 5, F[leg]] = pyr
            fm = self.s.f_max if f_max is None else f_max.get(leg, self.s.f_max)
            lo[5 * i + 4] = self.s.f_min if stance[leg] else 0.0
            hi[5 * i + 4] = max(fm, lo[5 * i + 4]) if stance[leg] else 0.0
        C[10:16, 42:48] = np.eye(6)
        lo[10:16], hi[10:16] = -self.s.tau_max, self.s.tau_max
        return C, lo, hi

    def equalities(self, inp: WbcInputs, stance: dict[str, bool]):
        A = np.zeros((N_EQ, NX))
        b = np.zeros(N_EQ)
        A[:36], b[:36] = dynamics_equalities(inp)
        for r0, leg in ((36, "right"), (39, "left")):
            if stance[leg]:
                A[r0:r0 + 3, A_LEG[leg]] = inp.Jc_world[leg]
                b[r0:r0 + 3] = -inp.drift[leg] - self.s.kd_slip * inp.v_foot[leg]
            else:
                A[r0:r0 + 3, F[leg]] = np.eye(3)
        return A, b

    def cost(self, tasks: list[Task]) -> tuple[np.ndarray, np.ndarray]:
        H = np.diag(self.reg.copy())
        g = np.zeros(NX)
        for t in tasks:
            w = np.broadcast_to(np.asarray(t.w, dtype=float), t.r.shape)
            Jw = t.J * w[:, None]
            H += Jw.T @ t.J
            g -= Jw.T @ t.r
        return H, g

    def solve(self, inp: WbcInputs, stance: dict[str, bool], tasks: list[Task],
              f_max: dict[str, float] | None = None) -> WbcSolution:
        """One tick: update values, warm-start, solve."""
        H, g = self.cost(tasks)
        A, b = self.equalities(inp, stance)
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
        return WbcSolution(res.x, ok, res.status, ms, int(res.iterations))

    def _build(self, H, g, A, b, C, lo, hi) -> QpSolver:
        """The persistent sparse solver on these values, warm-started from its second solve."""
        qp = QpSolver(QpProblem(H, g, A, b, C, lo, hi, name="whole-body QP"), "sparse",
                      self.qp_settings)
        qp.warm_start()
        return qp


__all__ = ["CooperativeWbc", "WbcInputs", "WbcSettings", "WbcSolution", "Task",
           "dynamics_equalities", "A1", "A2", "A3", "A_LEG", "F", "W", "TAU", "NX", "LEGS"]
