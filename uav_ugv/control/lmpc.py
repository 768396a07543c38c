"""Implicit (condensed) linear MPC of the quadcopter, paper Sec. 8.2, eq. (63), (66)-(70).

At every sample the model (60) is linearised at the current state and input (x_c, u_c) and
Euler-discretised with period dt:  dx_{m+1} = A dx_m + B du_m + c,  A = I + dt df/dx,
B = dt df/du, c = dt f(x_c, u_c)  (the printed (63) drops the drift c, which is not zero away
from hover).  dx_m = x_{k+m} - x_c, du = u - u_c; du is held after the control horizon Mu.

Cost (67), decision du (Mu x 4) and one slack s >= 0 of the approach constraints:
  sum_{m=1}^{M} |xref_m - x_m|^2_W + |dx_m|^2_Q + |du_m|^2_R + |xref_M - x_M|^2_Qs
  + rho s + rho_q s^2
with W = priority.state_error_weight(Qs) (79), Qs the DARE solution at hover (Fig. 18a).
Constraints: u_min <= u_c + du <= u_max (0 <= f <= 12 N) and, on every predicted state, the
approach constraint (``ApproachConstraint``).  The QP data come from one compiled CasADi call
(``lmpc_qp``); solved with a persistent dense ProxSuite QP of the QP layer
(:class:`coop_common.qp.QpSolver`, values updated in place).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

from coop_common.codegen import CompiledFunctions, bind, compile_functions
from coop_common.qp import QpProblem, QpSettings, QpSolver
from uav_ugv.control.lmpc_qp import BIG, TILT_FACES, lmpc_qp_function, parameter_size
from uav_ugv.control.priority import state_error_weight
from uav_ugv.vehicles.models import NUQ, NXQ, quad_linearization
from uav_ugv.vehicles.params import QuadParams


@dataclass(frozen=True)
class ApproachConstraint:
    """Platform approach funnel, on predicted states (soft, one slack), z down.

    h = z_dock - z >= clearance_min  (never below the platform surface);
    vz <= v_td + alpha h             (touchdown vertical speed <= v_td [m/s] at h = 0);
    h >= kappa |ex|, h >= kappa |ey| - b with (ex, ey) the horizontal offset from the docking
    point (descend only when above the platform; ``cone`` = False disables it).
    """

    v_td: float = 0.3
    alpha: float = 1.5
    kappa: float = 0.5
    b: float = 0.03
    clearance_min: float = 0.002


@dataclass
class LmpcConfig:
    """LMPC parameters of Fig. 18a (dt [s] is ours: 50 Hz)."""

    dt: float = 0.02
    horizon: int = 14
    control_horizon: int = 1
    q: float = 3.0
    r: float = 3.0
    rho: float = 100.0  # linear slack penalty (ProxQP misreports infeasibility at 1e4)
    rho_quad: float = 1e4  # quadratic slack penalty
    eps_abs: float = 1e-6
    max_iter: int = 100  # ProxSuite iterations: ~10 us each here, far below the 20 ms period
    constraint_steps: int = 5  # predicted steps (evenly spread) carrying the approach rows
    approach: ApproachConstraint = field(default_factory=ApproachConstraint)


@dataclass
class LmpcSolution:
    """u [N, N m] to apply, predicted states (M, 12), solve time [ms], status, slack."""

    u: np.ndarray
    x_pred: np.ndarray
    solve_ms: float
    ok: bool
    status: str
    slack: float
    cpu_ms: float = float("nan")  # thread CPU time of the solve (robust to a loaded machine)


def discretise(qp: QuadParams, x_c: np.ndarray, u_c: np.ndarray, dt: float):
    """(A, B, c) of the Euler discretisation at (x_c, u_c), eq. (63) with drift c."""
    f, a, b = quad_linearization(x_c, u_c, qp)
    return np.eye(NXQ) + dt * a, dt * b, dt * f


def heading_transform(yaw: float) -> np.ndarray:
    """T = blkdiag(Rz(yaw)^T, Rz(yaw)^T, I, I): world p, v -> heading-frame p, v."""
    c, s = np.cos(yaw), np.sin(yaw)
    rz_t = np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])
    t = np.eye(NXQ)
    t[0:3, 0:3] = rz_t
    t[3:6, 3:6] = rz_t
    return t


def paper_prediction(a: np.ndarray, b: np.ndarray, m: int):
    """F, H of eq. (69) and A^M, B_bar of eq. (70) exactly as printed (no drift)."""
    n, nu = b.shape
    pw = [np.eye(n)]
    for _ in range(m):
        pw.append(a @ pw[-1])
    f = np.vstack(pw[:m])
    h = np.zeros((m * n, m * nu))
    for i in range(2, m + 1):  # H_1 = 0; H_m = [A^(m-l-1) B], l = 1..m-1
        for ll in range(1, i):
            h[(i - 1) * n: i * n, (ll - 1) * nu: ll * nu] = pw[i - ll - 1] @ b
    bbar = np.hstack([pw[m - ll] @ b for ll in range(1, m + 1)])
    return f, h, pw[m], bbar


def prediction(a: np.ndarray, b: np.ndarray, c: np.ndarray, m: int, mu: int):
    """dx_{1..M} = G + Hb dU for dU = (du_0 .. du_{Mu-1}) held after Mu (condensed, (68)-(70))."""
    n, nu = b.shape
    if mu == 1:  # one matmul per step on [B c]
        bc = np.hstack([b, c[:, None]])
        out = np.empty((m, n, nu + 1))
        cur = bc
        out[0] = cur
        for i in range(1, m):
            cur = a @ cur + bc
            out[i] = cur
        return out[:, :, nu].reshape(-1), out[:, :, :nu].reshape(m * n, nu)
    hb = np.zeros((m * n, mu * nu))
    g = np.zeros(m * n)
    prev_g = np.zeros(n)
    prev_h = np.zeros((n, mu * nu))
    for i in range(m):
        j = min(i, mu - 1)
        cur_h = a @ prev_h
        cur_h[:, j * nu:(j + 1) * nu] += b
        cur_g = a @ prev_g + c
        hb[i * n:(i + 1) * n] = cur_h
        g[i * n:(i + 1) * n] = cur_g
        prev_h, prev_g = cur_h, cur_g
    return g, hb


def hover_dare(qp: QuadParams, cfg: LmpcConfig) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(P, A, B): DARE solution at hover for Q = q I, R = r I (Fig. 18a's Qs)."""
    a, b, _ = discretise(qp, np.zeros(NXQ), np.array([qp.hover_thrust, 0, 0, 0]), cfg.dt)
    p = scipy.linalg.solve_discrete_are(a, b, cfg.q * np.eye(NXQ), cfg.r * np.eye(NUQ))
    return p, a, b


class Lmpc:
    """Implicit LMPC tracking a reference sequence (M, 12) with the approach constraint.

    Built once: the QP data of a step come from one compiled CasADi call (``lmpc_qp``) written
    into preallocated buffers, and a persistent dense ProxSuite QP is updated in place and
    warm-started through the QP layer (no per-step array allocation before the returned
    solution but the solver's result)."""

    def __init__(self, qp: QuadParams, cfg: LmpcConfig | None = None,
                 priorities: dict[str, int] | None = None, a_ij: float = 1.0,
                 compile: bool = True) -> None:
        self.qp, self.cfg = qp, cfg or LmpcConfig()
        self.qs, _, _ = hover_dare(qp, self.cfg)
        self.w = state_error_weight(self.qs, a_ij, priorities)
        cfg, m, mu = self.cfg, self.cfg.horizon, self.cfg.control_horizon
        counts = np.array([1] * (mu - 1) + [m - mu + 1], float)  # steps each du is applied
        self.rbar = cfg.r * np.kron(np.diag(counts), np.eye(NUQ))
        self.u_min, self.u_max = qp.u_min(), qp.u_max()
        self._make_coefs()
        self.d = np.zeros(3)  # known external force [N] (world NED), see set_disturbance
        fn = lmpc_qp_function(qp, cfg.dt, m, mu, self.w, self.qs, cfg.q, self.rbar, cfg.rho,
                              cfg.rho_quad, self._coef_cone, self._steps, cfg.approach)
        self.code = (compile_functions([fn], "uav_ugv_lmpc") if compile
                     else CompiledFunctions({fn.name(): fn}, False, reason="compile off"))
        nv, nr = mu * NUQ + 1, (self._coef_cone.shape[0] + TILT_FACES) * self._steps.size
        self.nv, self.n_rows = nv, nr
        self._p = np.zeros(parameter_size(m))
        self._out = [np.zeros((nv, nv)), np.zeros(nv), np.zeros((nr, nv)), np.zeros(nr),
                     np.zeros(nv), np.zeros(nv), np.zeros(m * NXQ), np.zeros((m * NXQ, nv - 1))]
        self._lo = np.full(nr, -BIG)
        # the buffers keep CasADi's pointers alive
        self._buf, self._eval = bind(self.code["lmpc_qp"], [self._p], self._out)
        self._xp = np.zeros(m * NXQ)
        self._uc, self._u = np.zeros(NUQ), np.zeros(NUQ)
        # default eps_primal_inf 1e-4 misreports feasible QPs; without the duality-gap check
        # stale warm-start multipliers pass
        self._settings = QpSettings(eps_abs=cfg.eps_abs, eps_primal_inf=1e-9,
                                    eps_dual_inf=1e-9, max_iter=cfg.max_iter,
                                    max_iter_in=cfg.max_iter, check_duality_gap=True)
        self._solver: QpSolver | None = None
        self.retries = 0  # cold re-solves after a failed warm-started solve
        self.qp_calls = 0  # QP solves (cold re-solves not counted)

    def _problem(self) -> QpProblem:
        hq, gq, rows, hi, lb, ub = self._out[:6]
        return QpProblem(hq, gq, C=rows, l=self._lo, u=hi, lb=lb, ub=ub, name="lmpc")

    def set_disturbance(self, d: np.ndarray | None) -> None:
        """Known constant external force d [N] (world NED) used when ``solve`` gets none."""
        self.d = np.zeros(3) if d is None else np.array(d, float).reshape(3)

    def solve(self, x_c: np.ndarray, u_c: np.ndarray, x_ref: np.ndarray,
              dock: np.ndarray | None = None, cone: bool = True,
              f_ext: np.ndarray | None = None) -> LmpcSolution:
        """One LMPC step from (x_c, u_c) tracking ``x_ref`` (M, 12); ``dock`` (M, 3) the predicted
        docking points for the approach constraint (None: no constraint); ``f_ext`` [N] a known
        external force on the quad (inertial), held over the horizon (default: the one of
        ``set_disturbance``).  Non-finite inputs return at once, before any solver call:
        ok False, status "nonfinite-input", u = hover thrust, x_pred = x_c repeated."""
        t0, c0 = time.perf_counter(), time.thread_time()
        m = self.cfg.horizon
        d = self.d if f_ext is None else f_ext
        p, n = self._p, NXQ * m
        p[0:12] = x_c
        p[12:16] = u_c
        p[16:16 + n] = x_ref.reshape(-1)  # row ravel of (M, 12) == column-major vec of (12, M)
        if dock is not None:
            p[16 + n:16 + n + 3 * m] = dock.reshape(-1)
        p[16 + n + 3 * m:19 + n + 3 * m] = d
        p[-2], p[-1] = float(dock is not None), float(cone)
        if not math.isfinite(p.sum()):  # NaN / inf anywhere in the inputs (no temporary array)
            u = np.array([self.qp.hover_thrust, 0.0, 0.0, 0.0])
            return LmpcSolution(u, np.tile(np.asarray(x_c, float), (m, 1)),
                                1e3 * (time.perf_counter() - t0), False, "nonfinite-input",
                                0.0, 1e3 * (time.thread_time() - c0))
        self._eval()
        hq, gq, rows, hi, lb, ub, g, hb = self._out
        qpsol = self._solver
        if qpsol is None:
            qpsol = self._solver = QpSolver(self._problem(), "dense", self._settings,
                                            compute_preconditioner=False)
            qpsol.warm_start()  # from the second solve on
        else:
            qpsol.update_values(H=hq, g=gq, C=rows, l=self._lo, u=hi, lb=lb, ub=ub,
                                update_preconditioner=False)
        res = qpsol.solve()
        self.qp_calls += 1
        z = res.x
        ok = res.ok and bool(np.isfinite(z).all())
        status = "ok"
        if not ok:  # ProxQP's infeasibility test misfires on some warm starts: retry cold
            res = QpSolver(self._problem(), "dense", self._settings,
                           compute_preconditioner=True).solve()
            z = res.x
            ok = res.ok and bool(np.isfinite(z).all())
            status = "ok" if ok else res.status
            self.retries += 1
        if not ok:
            z = np.zeros(self.nv)
        du = z[:-1]
        np.dot(hb, du, out=self._xp)
        self._xp += g
        x_pred = self._xp.reshape(m, NXQ)
        x_pred += x_c
        np.clip(u_c, self.u_min, self.u_max, out=self._uc)
        np.add(self._uc, du[:NUQ], out=self._u)
        np.clip(self._u, self.u_min, self.u_max, out=self._u)
        ms = 1e3 * (time.perf_counter() - t0)
        cpu = 1e3 * (time.thread_time() - c0)
        return LmpcSolution(self._u.copy(), x_pred.copy(), ms, ok, status, float(z[-1]), cpu)

    def _make_coefs(self) -> None:
        ap = self.cfg.approach
        base = np.zeros((2, NXQ))
        base[0, 2] = 1.0  # z <= z_dock - clearance_min
        base[1, 5], base[1, 2] = 1.0, ap.alpha  # vz + alpha z <= v_td + alpha z_dock
        cone = np.zeros((4, NXQ))
        for r, (k, sgn) in enumerate([(0, 1.0), (0, -1.0), (1, 1.0), (1, -1.0)]):
            cone[r, k], cone[r, 2] = ap.kappa * sgn, 1.0
        self._coef_base = base
        self._coef_cone = np.vstack([base, cone])
        m = self.cfg.horizon
        self._steps = np.unique(
            np.linspace(0, m - 1, min(self.cfg.constraint_steps, m)).round()).astype(int)
