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
approach constraint (``ApproachConstraint``).  Solved with ProxSuite (dense).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

from coop_common.qp import QpProblem, QpSettings, QpSolver
from uav_ugv.models import NUQ, NXQ, quad_linearization
from uav_ugv.params import QuadParams
from uav_ugv.priority import state_error_weight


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
    """Implicit LMPC tracking a reference sequence (M, 12) with the approach constraint."""

    def __init__(self, qp: QuadParams, cfg: LmpcConfig | None = None,
                 priorities: dict[str, int] | None = None, a_ij: float = 1.0) -> None:
        self.qp, self.cfg = qp, cfg or LmpcConfig()
        self.qs, _, _ = hover_dare(qp, self.cfg)
        self.w = state_error_weight(self.qs, a_ij, priorities)
        m, mu = self.cfg.horizon, self.cfg.control_horizon
        wbar = np.kron(np.eye(m), self.w)
        wbar[-NXQ:, -NXQ:] += self.qs  # terminal state (70) weighted by Qs
        self.wbar = wbar
        self.qbar = self.cfg.q * np.eye(m * NXQ)
        self.wq = self.wbar + self.qbar
        counts = np.array([1] * (mu - 1) + [m - mu + 1], float)  # steps each du is applied
        self.rbar = self.cfg.r * np.kron(np.diag(counts), np.eye(NUQ))
        self.u_min, self.u_max = qp.u_min(), qp.u_max()
        self._make_coefs()
        self._qp: dict[int, QpSolver] = {}  # warm-started, by row count
        # default eps_primal_inf 1e-4 misreports feasible QPs
        self._settings = QpSettings(eps_abs=self.cfg.eps_abs, eps_primal_inf=1e-9,
                                    eps_dual_inf=1e-9)
        self.retries = 0  # cold re-solves after a failed warm-started solve

    def solve(self, x_c: np.ndarray, u_c: np.ndarray, x_ref: np.ndarray,
              dock: np.ndarray | None = None, cone: bool = True,
              f_ext: np.ndarray | None = None) -> LmpcSolution:
        """One LMPC step from (x_c, u_c) tracking ``x_ref`` (M, 12); ``dock`` (M, 3) the predicted
        docking points for the approach constraint (None: no constraint); ``f_ext`` [N] an
        estimated external force on the quad (inertial), held over the horizon."""
        t0, c0 = time.perf_counter(), time.thread_time()
        cfg, m, mu = self.cfg, self.cfg.horizon, self.cfg.control_horizon
        u_c = np.clip(u_c, self.u_min, self.u_max)
        a, b, c = discretise(self.qp, x_c, u_c, cfg.dt)
        if f_ext is not None:
            c = c.copy()
            c[3:6] += cfg.dt * np.asarray(f_ext) / self.qp.mass
        g, hb = prediction(a, b, c, m, mu)
        e0 = (x_ref - x_c).ravel() - g
        # Qs (DARE) is computed at yaw 0: express p and v in the current heading frame, where
        # the hover linearisation at yaw psi equals the one at yaw 0 (P_psi = T^T P_0 T)
        tr = heading_transform(x_c[8])
        hb_r = np.matmul(tr, hb.reshape(m, NXQ, -1)).reshape(hb.shape)
        g_r = (g.reshape(m, NXQ) @ tr.T).ravel()
        e0_r = (e0.reshape(m, NXQ) @ tr.T).ravel()
        nv = mu * NUQ
        hq = np.zeros((nv + 1, nv + 1))
        hq[:nv, :nv] = 2 * (hb_r.T @ (self.wq @ hb_r) + self.rbar)
        hq[nv, nv] = 2.0 * cfg.rho_quad
        gq = np.zeros(nv + 1)
        gq[:nv] = 2 * (-hb_r.T @ (self.wbar @ e0_r) + hb_r.T @ (self.qbar @ g_r))
        gq[nv] = cfg.rho
        rows, lo, hi = self._approach_rows(x_c, g, hb, dock, cone)
        lb = np.concatenate([np.tile(self.u_min - u_c, mu), [0.0]])
        ub = np.concatenate([np.tile(self.u_max - u_c, mu), [1e3]])
        n_in = rows.shape[0]
        qpsol = self._qp.get(n_in)
        problem = QpProblem(hq, gq, C=rows if n_in else None, l=lo, u=hi, lb=lb, ub=ub,
                            name="lmpc")
        if qpsol is None:
            qpsol = QpSolver(problem, "dense", self._settings, compute_preconditioner=False)
            qpsol.warm_start()  # from the second solve on
            self._qp[n_in] = qpsol
        else:
            qpsol.update(problem, update_preconditioner=False)
        res = qpsol.solve()
        z, status = res.x, res.status
        ok = bool(np.all(np.isfinite(z))) and "SOLVED" in status.upper()
        if not ok:  # ProxQP's infeasibility test misfires on some warm starts: retry cold
            res = QpSolver(problem, "dense", self._settings, compute_preconditioner=True).solve()
            z, status = res.x, res.status
            ok = bool(np.all(np.isfinite(z))) and "SOLVED" in status.upper()
            self.retries += 1
        if not ok:
            z = np.zeros(nv + 1)
        du = z[:nv]
        x_pred = (g + hb @ du).reshape(m, NXQ) + x_c
        u = np.clip(u_c + du[:NUQ], self.u_min, self.u_max)
        ms = 1e3 * (time.perf_counter() - t0)
        cpu = 1e3 * (time.thread_time() - c0)
        return LmpcSolution(u, x_pred, ms, ok, status, float(z[nv]), cpu)

    def _approach_rows(self, x_c, g, hb, dock, cone):
        """Rows C dx - s <= d of the approach constraint at the steps ``constraint_steps``."""
        nv = hb.shape[1]
        if dock is None:
            return np.zeros((0, nv + 1)), np.zeros(0), np.zeros(0)
        ap, m = self.cfg.approach, self.cfg.horizon
        steps = self._steps
        coef = self._coef_cone if cone else self._coef_base  # (r, 12)
        hb3 = hb.reshape(m, NXQ, nv)[steps]
        xs = (x_c + g.reshape(m, NXQ))[steps]  # predicted states at du = 0
        d = dock[steps]
        zd = d[:, 2:3]
        bound = [zd - ap.clearance_min, ap.v_td + ap.alpha * zd]
        if cone:
            for k in (0, 1):
                for sgn in (1.0, -1.0):  # kappa sgn (x_k - d_k) + z <= z_dock + b
                    bound.append(zd + ap.b + ap.kappa * sgn * d[:, k:k + 1])
        bound = np.hstack(bound)  # (steps, r)
        rows = np.matmul(coef, hb3).reshape(-1, nv)
        rhs = (bound - xs @ coef.T).ravel()
        rows = np.hstack([rows, -np.ones((rows.shape[0], 1))])
        return rows, np.full(rhs.shape, -1e20), rhs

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
